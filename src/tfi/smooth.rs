//! Constrained smoothing of a structured grid after the exact snap (docs/method.md,
//! "Constrained smoothing"): interior nodes near the welds whose nodes were dragged move in the
//! face's (u,v), so they stay on the surface; boundary nodes and weld nodes never move; a move is
//! taken only when it raises the worst distortion D of the four quads round the node, so the
//! face's min D never falls and no element inverts.

use crate::geometry::geom::FaceSurface;
use crate::mesh::quality::quad_quality;
use crate::tfi::grid::Grid;
use glam::{DVec2, DVec3};
use serde::Serialize;

/// What a smoothing did, for the report.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SmoothStats {
    pub sweeps: usize,
    /// Nodes in the smoothed region, and how many moved at least once.
    pub region: usize,
    pub moved: usize,
    /// Worst distortion D over the region's quads, before and after.
    pub min_distortion_before: f64,
    pub min_distortion_after: f64,
    /// Worst scaled Jacobian over the region's quads, before and after.
    pub min_scaled_jacobian_before: f64,
    pub min_scaled_jacobian_after: f64,
}

/// The smoothing problem on one grid.
pub struct Smoother<'a> {
    pub grid: &'a mut Grid,
    pub surf: &'a dyn FaceSurface,
    /// +1 when the face's outside is the surface normal's side.
    pub outward: f64,
    /// Nodes that never move (weld nodes); boundary nodes never move either.
    pub fixed: &'a [bool],
}

impl Smoother<'_> {
    /// The quads (by their lower-left corner) round node (i, j).
    fn quads_round(&self, i: usize, j: usize) -> [(usize, usize); 4] {
        [(i - 1, j - 1), (i, j - 1), (i, j), (i - 1, j)]
    }

    /// Worst scaled Jacobian of the quads round the region's nodes.
    fn region_min_sj(&self, region: &[(usize, usize)]) -> f64 {
        let g = &self.grid;
        region
            .iter()
            .flat_map(|&(i, j)| self.quads_round(i, j))
            .map(|(a, b)| {
                let q = [(a, b), (a + 1, b), (a + 1, b + 1), (a, b + 1)]
                    .map(|(x, y)| g.xyz[g.idx(x, y)]);
                let up = g.nrm[g.idx(a, b)] * self.outward;
                quad_quality(&q, Some(up)).scaled_jacobian
            })
            .fold(1.0, f64::min)
    }

    /// Distortion D of the quad with lower-left corner (a, b), node `k` taken at `p`.
    fn distortion(&self, (a, b): (usize, usize), k: usize, p: DVec3, up: DVec3) -> f64 {
        let g = &self.grid;
        let q = [(a, b), (a + 1, b), (a + 1, b + 1), (a, b + 1)].map(|(x, y)| {
            let idx = g.idx(x, y);
            if idx == k {
                p
            } else {
                g.xyz[idx]
            }
        });
        quad_quality(&q, Some(up)).distortion
    }

    /// Worst D round node (i, j) with the node at `p`.
    fn local_min(&self, i: usize, j: usize, p: DVec3, up: DVec3) -> f64 {
        let k = self.grid.idx(i, j);
        self.quads_round(i, j)
            .iter()
            .map(|&c| self.distortion(c, k, p, up))
            .fold(f64::INFINITY, f64::min)
    }

    /// Where node (i, j) would go in (u,v): the isoparametric Laplacian, half the sum of its
    /// four edge neighbours less a quarter of its four diagonal ones (the node that makes the
    /// bilinear patch of its eight neighbours regular). Measured against the plain and the
    /// length-weighted mean of the edge neighbours and a local search maximising D, it raised
    /// min D most on every fixture (docs/method.md, "Constrained smoothing").
    fn target(&self, i: usize, j: usize) -> DVec2 {
        let g = &self.grid;
        let at = |x: usize, y: usize| g.uv[g.idx(x, y)];
        let edges = at(i - 1, j) + at(i + 1, j) + at(i, j - 1) + at(i, j + 1);
        let diagonals = at(i - 1, j - 1) + at(i + 1, j - 1) + at(i + 1, j + 1) + at(i - 1, j + 1);
        edges * 0.5 - diagonals * 0.25
    }

    /// Smooth the interior nodes within `rings` of the `seeds` (grid node indices) for `sweeps`
    /// Gauss-Seidel sweeps; each move is tried whole, then halved, and kept only if it raises
    /// the local worst D.
    pub fn smooth_near(&mut self, seeds: &[usize], rings: usize, sweeps: usize) -> SmoothStats {
        let (m, n) = (self.grid.m, self.grid.n);
        let mut region: Vec<(usize, usize)> = vec![];
        let mut seen = vec![false; self.grid.xyz.len()];
        for &s in seeds {
            let (ci, cj) = (s % (m + 1), s / (m + 1));
            for j in cj.saturating_sub(rings).max(1)..=(cj + rings).min(n.saturating_sub(1)) {
                for i in ci.saturating_sub(rings).max(1)..=(ci + rings).min(m.saturating_sub(1)) {
                    let k = self.grid.idx(i, j);
                    if !seen[k] && !self.fixed[k] {
                        seen[k] = true;
                        region.push((i, j));
                    }
                }
            }
        }
        region.sort_unstable_by_key(|&(i, j)| (j, i));
        let quads_min = |s: &Self| {
            region
                .iter()
                .map(|&(i, j)| {
                    let k = s.grid.idx(i, j);
                    s.local_min(i, j, s.grid.xyz[k], s.up(k))
                })
                .fold(f64::INFINITY, f64::min)
        };
        let before = quads_min(self);
        let sj_before = self.region_min_sj(&region);
        let mut moved = vec![false; region.len()];
        let mut done = 0;
        for _ in 0..sweeps {
            let mut any = false;
            for (r, &(i, j)) in region.iter().enumerate() {
                if self.relax(i, j) {
                    moved[r] = true;
                    any = true;
                }
            }
            done += 1;
            if !any {
                break;
            }
        }
        SmoothStats {
            sweeps: done,
            region: region.len(),
            moved: moved.iter().filter(|&&b| b).count(),
            min_distortion_before: if region.is_empty() { 1.0 } else { before },
            min_distortion_after: if region.is_empty() {
                1.0
            } else {
                quads_min(self)
            },
            min_scaled_jacobian_before: sj_before,
            min_scaled_jacobian_after: self.region_min_sj(&region),
        }
    }

    fn up(&self, k: usize) -> DVec3 {
        self.grid.nrm[k] * self.outward
    }

    /// Move node (i, j) toward its target if that raises the worst D round it.
    fn relax(&mut self, i: usize, j: usize) -> bool {
        let k = self.grid.idx(i, j);
        let up = self.up(k);
        let now = self.local_min(i, j, self.grid.xyz[k], up);
        let from = self.grid.uv[k];
        let to = self.target(i, j);
        for step in [1.0, 0.5, 0.25] {
            let uv = from + (to - from) * step;
            let p = self.surf.eval(uv);
            let d = self.local_min(i, j, p, up);
            if d > now + 1e-12 {
                self.grid.uv[k] = uv;
                self.grid.xyz[k] = p;
                self.grid.nrm[k] = self.surf.normal(uv);
                return true;
            }
        }
        false
    }
}
