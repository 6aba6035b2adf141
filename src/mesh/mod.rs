//! The mesh and what measures it: [`QuadMesh`] (nodes, (u,v), outward normals, quads wound
//! counter-clockwise seen from outside, and the triangles of faces filled by the triangle
//! fallback, wound the same way), the structured [`Grid`] a patch's TFI fills, the quality
//! metrics ([`quality`]) and the pictures' colour map ([`colour`]).

pub mod colour;
pub mod invariants;
pub mod quality;
pub mod relax;

use crate::util::unionfind::UnionFind;
use glam::{DVec2, DVec3};
use quality::{quad_quality, tri_quality, QuadQuality, TriQuality};
use std::borrow::Cow;
use std::ops::Range;

/// A structured grid of (m+1) × (n+1) nodes, row-major with i along s fastest.
#[derive(Clone, Debug)]
pub struct Grid {
    pub m: usize,
    pub n: usize,
    pub uv: Vec<DVec2>,
    pub xyz: Vec<DVec3>,
    /// Unit surface normal (of the parametrisation) at each node.
    pub nrm: Vec<DVec3>,
}

impl Grid {
    #[inline]
    pub fn idx(&self, i: usize, j: usize) -> usize {
        j * (self.m + 1) + i
    }
}

/// The nodes and quads of one face within a [`QuadMesh`].
#[derive(Clone, Debug)]
pub struct Block {
    pub face: usize,
    /// The part of an assembly the face belongs to (0 for one part).
    pub part: usize,
    pub name: String,
    pub nodes: Range<usize>,
    pub quads: Range<usize>,
    /// Triangles of a face that could not be mapped (the triangle fallback); empty otherwise.
    pub tris: Range<usize>,
}

/// A weld that sits on a node.
#[derive(Clone, Debug)]
pub struct WeldNode {
    pub id: String,
    pub node: usize,
    /// The weld's projected position on the surface.
    pub position: DVec3,
}

/// A connector element between two nodes on different sheets (a spot weld's), for the
/// decks: CWELD / RBE2 / CBAR, Abaqus CONN3D2 / *MPC / B31, line cells elsewhere.
#[derive(Clone, Debug, PartialEq)]
pub struct Connector {
    /// The weld's id.
    pub id: String,
    pub a: usize,
    pub b: usize,
    /// The weld's diameter, model units.
    pub diameter: f64,
}

/// The distinct diameters of `cs`, sorted: one weld or bar property each.
pub fn connector_diameters(cs: &[Connector]) -> Vec<f64> {
    let mut d: Vec<f64> = cs.iter().map(|c| c.diameter).collect();
    d.sort_by(f64::total_cmp);
    d.dedup();
    d
}

/// A quad mesh of one or more faces.
#[derive(Clone, Debug, Default)]
pub struct QuadMesh {
    pub nodes: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    pub uv: Vec<DVec2>,
    pub quads: Vec<[usize; 4]>,
    /// Triangles (the triangle fallback), ids after the quads' in every solver deck.
    pub tris: Vec<[usize; 3]>,
    pub blocks: Vec<Block>,
    pub welds: Vec<WeldNode>,
    /// Per-quad quality when a caller keeps it (the pipeline does not: it summarises it).
    pub quality: Vec<QuadQuality>,
    /// Per-quad distortion D as f32, kept by the pipeline for the glTF colours (4 bytes a
    /// quad; empty when not computed, or no longer valid).
    pub distortion: Vec<f32>,
    /// Connectors between the sheets of an assembly (empty for one part).
    pub connectors: Vec<Connector>,
    /// Per node, the thickness a tapered sheet's mid-surface measured there (docs/method.md,
    /// "Sheet solids"), for the decks' nodal thickness; NaN for the nodes of other parts, empty
    /// when no part is a tapered sheet.
    pub thickness: Vec<f64>,
}

impl QuadMesh {
    /// Append another mesh (a face's) with its indices shifted.
    pub fn append(&mut self, other: QuadMesh) {
        if self.nodes.is_empty() && self.quads.is_empty() && self.blocks.is_empty() {
            *self = other;
            return;
        }
        let n0 = self.nodes.len();
        let q0 = self.quads.len();
        let t0 = self.tris.len();
        if !self.thickness.is_empty() || !other.thickness.is_empty() {
            let theirs = other.nodes.len();
            self.thickness.resize(n0, f64::NAN);
            if other.thickness.is_empty() {
                self.thickness.resize(n0 + theirs, f64::NAN);
            } else {
                self.thickness.extend(&other.thickness);
            }
        }
        self.tris
            .extend(other.tris.into_iter().map(|t| t.map(|k| k + n0)));
        self.nodes.extend(other.nodes);
        self.normals.extend(other.normals);
        self.uv.extend(other.uv);
        self.quads
            .extend(other.quads.into_iter().map(|q| q.map(|k| k + n0)));
        self.blocks.extend(other.blocks.into_iter().map(|b| Block {
            nodes: b.nodes.start + n0..b.nodes.end + n0,
            quads: b.quads.start + q0..b.quads.end + q0,
            tris: b.tris.start + t0..b.tris.end + t0,
            ..b
        }));
        self.welds.extend(other.welds.into_iter().map(|w| WeldNode {
            node: w.node + n0,
            ..w
        }));
        self.connectors
            .extend(other.connectors.into_iter().map(|c| Connector {
                a: c.a + n0,
                b: c.b + n0,
                ..c
            }));
        // keep the caches only while they cover every quad
        if self.quality.len() + other.quality.len() == self.quads.len() {
            self.quality.extend(other.quality);
        } else {
            self.quality.clear();
        }
        if self.distortion.len() + other.distortion.len() == self.quads.len() {
            self.distortion.extend(other.distortion);
        } else {
            self.distortion.clear();
        }
    }

    /// Nodes that carry a weld, sorted, each once (two welds at one spot share a node).
    pub fn weld_node_ids(&self) -> Vec<usize> {
        let mut ids: Vec<usize> = self.welds.iter().map(|w| w.node).collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }

    /// `W1=73 W2=61 ...`: which weld sits on which 1-based node id, for deck comments.
    pub fn weld_node_list(&self) -> String {
        self.welds
            .iter()
            .map(|w| format!("{}={}", w.id, w.node + 1))
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Corner positions of quad `k`.
    #[inline]
    pub fn quad_points(&self, k: usize) -> [DVec3; 4] {
        self.quads[k].map(|i| self.nodes[i])
    }

    /// Total area (two triangles per quad, split along the shorter diagonal, plus triangles).
    pub fn area(&self) -> f64 {
        let tris: f64 = self
            .tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.nodes[i]);
                0.5 * (b - a).cross(c - a).length()
            })
            .sum();
        tris + (0..self.quads.len())
            .map(|k| {
                let [a, b, c, d] = self.quad_points(k);
                let t1 = 0.5 * ((b - a).cross(c - a).length() + (c - a).cross(d - a).length());
                let t2 = 0.5 * ((b - a).cross(d - a).length() + (c - b).cross(d - b).length());
                t1.min(t2)
            })
            .sum::<f64>()
    }
}

/// Group points that lie within `tol` of each other (transitively): for each point, the index
/// of its group's first point. A sweep over x-sorted points with union-find, O(n log n).
pub fn coincident(points: &[DVec3], tol: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].x.total_cmp(&points[b].x));
    // the root of a group is its smallest index
    let mut groups = UnionFind::new(points.len());
    for k in 0..order.len() {
        let pk = points[order[k]];
        for &j in order[..k].iter().rev() {
            let pj = points[j];
            if pk.x - pj.x > tol {
                break;
            }
            if pj.distance(pk) <= tol {
                groups.union(j, order[k], false);
            }
        }
    }
    (0..points.len()).map(|i| groups.find(i).0).collect()
}

/// One face's mesh from one or more structured grids. Boundary nodes of the grids that
/// coincide (a seam, or the spokes of a tri-primitive split) become one node. The maps take
/// each grid's node to the mesh's; an empty map is the identity (one grid and no seam).
/// `outward` is +1 when the face's outside is the surface normal's side, −1 otherwise.
pub fn from_grids(
    face: usize,
    name: &str,
    grids: Vec<Grid>,
    outward: f64,
    tol: f64,
) -> (QuadMesh, Vec<Vec<usize>>) {
    // candidates for merging: boundary nodes of every grid
    let mut cands: Vec<(usize, usize)> = Vec::new(); // (grid, local index)
    for (g, grid) in grids.iter().enumerate() {
        let (m, n) = (grid.m, grid.n);
        for j in 0..=n {
            for i in 0..=m {
                if i == 0 || j == 0 || i == m || j == n {
                    cands.push((g, grid.idx(i, j)));
                }
            }
        }
    }
    // coincident candidates map to the earliest (grid, index) of their group
    let pts: Vec<DVec3> = cands.iter().map(|c| grids[c.0].xyz[c.1]).collect();
    let mut rep: std::collections::HashMap<(usize, usize), (usize, usize)> =
        std::collections::HashMap::new();
    for (k, r) in coincident(&pts, tol).into_iter().enumerate() {
        if r != k {
            rep.insert(cands[k], cands[r]);
        }
    }
    let mut mesh = QuadMesh::default();
    let mut maps: Vec<Vec<usize>> = Vec::with_capacity(grids.len());
    if grids.len() == 1 && rep.is_empty() {
        // one grid and no seam: its arrays become the mesh's as they are
        let grid = grids.into_iter().next().unwrap_or_else(|| unreachable!());
        use rayon::prelude::*;
        let (m, n) = (grid.m, grid.n);
        mesh.quads = (0..m * n)
            .into_par_iter()
            .with_min_len(4096)
            .map(|k| {
                let (i, j) = (k % m, k / m);
                let (a, b, c, d) = (
                    grid.idx(i, j),
                    grid.idx(i + 1, j),
                    grid.idx(i + 1, j + 1),
                    grid.idx(i, j + 1),
                );
                if outward >= 0.0 {
                    [a, b, c, d]
                } else {
                    [a, d, c, b]
                }
            })
            .collect();
        let count = grid.xyz.len();
        mesh.nodes = grid.xyz;
        mesh.uv = grid.uv;
        mesh.normals = grid.nrm;
        if outward < 0.0 {
            mesh.normals.par_iter_mut().for_each(|v| *v = -*v);
        }
        mesh.blocks.push(Block {
            face,
            part: 0,
            name: name.to_string(),
            nodes: 0..count,
            quads: 0..mesh.quads.len(),
            tris: 0..0,
        });
        maps.push(vec![]);
        return (mesh, maps);
    }
    for (g, grid) in grids.iter().enumerate() {
        let mut map = vec![usize::MAX; grid.xyz.len()];
        for l in 0..grid.xyz.len() {
            map[l] = match rep.get(&(g, l)) {
                // the representative comes earlier in (grid, index) order, so it has its index
                Some(&(rg, rl)) if rg < g => maps[rg][rl],
                Some(&(_, rl)) if rl < l => map[rl],
                _ => {
                    mesh.nodes.push(grid.xyz[l]);
                    mesh.uv.push(grid.uv[l]);
                    mesh.normals.push(grid.nrm[l] * outward);
                    mesh.nodes.len() - 1
                }
            };
        }
        for j in 0..grid.n {
            for i in 0..grid.m {
                let a = map[grid.idx(i, j)];
                let b = map[grid.idx(i + 1, j)];
                let c = map[grid.idx(i + 1, j + 1)];
                let d = map[grid.idx(i, j + 1)];
                mesh.quads.push(if outward >= 0.0 {
                    [a, b, c, d]
                } else {
                    [a, d, c, b]
                });
            }
        }
        maps.push(map);
    }
    mesh.blocks.push(Block {
        face,
        part: 0,
        name: name.to_string(),
        nodes: 0..mesh.nodes.len(),
        quads: 0..mesh.quads.len(),
        tris: 0..0,
    });
    (mesh, maps)
}

impl QuadMesh {
    /// Element edges used by one element only (the mesh's free boundary), as sorted node pairs.
    /// Each edge is counted at its smaller node, which has a few (a map takes the rare rest):
    /// linear in the elements, no sort of all the edges.
    pub fn boundary_edges(&self) -> Vec<[usize; 2]> {
        const FREE: u32 = u32::MAX;
        let n = self.nodes.len();
        let sides = self
            .quads
            .iter()
            .flat_map(|q| (0..4).map(move |k| (q[k], q[(k + 1) % 4])))
            .chain(
                self.tris
                    .iter()
                    .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3]))),
            );
        let mut other = vec![[FREE; 4]; n];
        let mut count = vec![[0u8; 4]; n];
        let mut spill: std::collections::HashMap<(usize, usize), usize> = Default::default();
        for (a, b) in sides {
            let (a, b) = (a.min(b), a.max(b));
            let slots = &mut other[a];
            match slots.iter().position(|&x| x == b as u32 || x == FREE) {
                Some(k) if b < FREE as usize => {
                    slots[k] = b as u32;
                    count[a][k] = count[a][k].saturating_add(1);
                }
                _ => *spill.entry((a, b)).or_default() += 1,
            }
        }
        let mut out: Vec<[usize; 2]> = (0..n)
            .flat_map(|a| {
                let (o, c) = (other[a], count[a]);
                (0..4)
                    .filter(move |&k| o[k] != FREE && c[k] == 1)
                    .map(move |k| [a, o[k] as usize])
            })
            .chain(spill.iter().filter(|e| *e.1 == 1).map(|e| [e.0 .0, e.0 .1]))
            .collect();
        out.sort_unstable();
        out
    }

    /// Make coincident boundary nodes of different faces one node (a shared CAD edge meshed
    /// from both sides). Returns old → new node index; quads, welds and blocks are remapped.
    pub fn merge_coincident_boundary(&mut self, tol: f64) -> Vec<usize> {
        let n = self.nodes.len();
        // boundary nodes: on an edge used by one element only
        let on_boundary = self.on_boundary();
        let cands: Vec<usize> = (0..n).filter(|&i| on_boundary[i]).collect();
        let pts: Vec<DVec3> = cands.iter().map(|&i| self.nodes[i]).collect();
        let mut rep: Vec<usize> = (0..n).collect();
        for (k, r) in coincident(&pts, tol).into_iter().enumerate() {
            rep[cands[k]] = cands[r];
        }
        // new indices in order of the groups' first (lowest) node; roots come before members
        let roots = rep;
        let mut map = vec![usize::MAX; n];
        let mut next = 0;
        for (i, &r) in roots.iter().enumerate() {
            map[i] = if r == i {
                next += 1;
                next - 1
            } else {
                map[r]
            };
        }
        if next == n {
            return map;
        }
        let mut nodes = vec![DVec3::ZERO; next];
        let mut normals = vec![DVec3::ZERO; next];
        let mut uv = vec![DVec2::ZERO; next];
        for i in (0..n).rev() {
            // the first (lowest) index of a group wins: written last
            nodes[map[i]] = self.nodes[i];
            normals[map[i]] = self.normals[i];
            uv[map[i]] = self.uv[i];
        }
        self.nodes = nodes;
        self.normals = normals;
        self.uv = uv;
        for q in &mut self.quads {
            *q = q.map(|i| map[i]);
        }
        for t in &mut self.tris {
            *t = t.map(|i| map[i]);
        }
        for w in &mut self.welds {
            w.node = map[w.node];
        }
        for b in &mut self.blocks {
            // a block's own nodes are no longer one range: keep the span it touches
            let (lo, hi) = self.quads[b.quads.clone()]
                .iter()
                .flatten()
                .chain(self.tris[b.tris.clone()].iter().flatten())
                .fold((usize::MAX, 0), |(lo, hi), &i| (lo.min(i), hi.max(i + 1)));
            b.nodes = if lo <= hi { lo..hi } else { 0..0 };
        }
        map
    }
}

impl QuadMesh {
    /// Nodes not on the mesh's free boundary (an edge used by one element only).
    pub fn free_interior_nodes(&self) -> Vec<usize> {
        let on_boundary = self.on_boundary();
        (0..self.nodes.len()).filter(|&i| !on_boundary[i]).collect()
    }

    /// Per node, whether it is on the mesh's free boundary.
    pub fn on_boundary(&self) -> Vec<bool> {
        let mut on = vec![false; self.nodes.len()];
        for [a, b] in self.boundary_edges() {
            on[a] = true;
            on[b] = true;
        }
        on
    }

    /// The free boundary's edges as their end points (what a neighbour meshed later conforms
    /// to).
    pub fn boundary_segments(&self) -> Vec<[DVec3; 2]> {
        let b = self.boundary_edges();
        b.into_iter()
            .map(|[a, b]| [self.nodes[a], self.nodes[b]])
            .collect()
    }

    /// Quality of every quad, oriented by the outward normals (in parallel).
    pub fn quad_quality(&self) -> Vec<QuadQuality> {
        use rayon::prelude::*;
        (0..self.quads.len())
            .into_par_iter()
            .with_min_len(1024)
            .map(|k| self.quality_of(k))
            .collect()
    }

    /// The quality summary of every quad against `limits` and D of each, computed in
    /// parallel without keeping the quads' qualities ([`crate::mesh::quality::summarise_quads`]).
    pub fn quality_summary(
        &self,
        limits: &crate::mesh::quality::Limits,
    ) -> (crate::mesh::quality::QualitySummary, Vec<f32>) {
        crate::mesh::quality::summarise_quads(self.quads.len(), |k| self.quality_of(k), limits)
    }

    /// The quality summary of the quads `range` alone (a face's block).
    pub fn quads_summary(
        &self,
        range: Range<usize>,
        limits: &crate::mesh::quality::Limits,
    ) -> crate::mesh::quality::QualitySummary {
        let start = range.start;
        crate::mesh::quality::summarise_quads(range.len(), |k| self.quality_of(start + k), limits).0
    }

    /// Quality of quad `k`, oriented by its nodes' outward normals.
    pub(crate) fn quality_of(&self, k: usize) -> QuadQuality {
        quad_quality(&self.quad_points(k), self.quad_reference(k))
    }

    /// The sum of quad `k`'s nodes' normals (its outward side), None where they cancel.
    fn quad_reference(&self, k: usize) -> Option<DVec3> {
        let r = self.quads[k]
            .iter()
            .map(|&i| self.normals.get(i).copied().unwrap_or(DVec3::ZERO))
            .sum::<DVec3>();
        (r.length() > 0.0).then_some(r)
    }

    /// Distortion D of every quad, for the glTF colours: a kept quality's (a hex skin sets its
    /// own), else the kept D (borrowed), else computed alone, in parallel.
    pub fn quad_distortions(&self) -> Cow<'_, [f32]> {
        if self.quality.len() == self.quads.len() {
            return Cow::Owned(self.quality.iter().map(|q| q.distortion as f32).collect());
        }
        if self.distortion.len() == self.quads.len() {
            return Cow::Borrowed(&self.distortion);
        }
        use rayon::prelude::*;
        Cow::Owned(
            (0..self.quads.len())
                .into_par_iter()
                .with_min_len(1024)
                .map(|k| {
                    crate::mesh::quality::quad_distortion(
                        &self.quad_points(k),
                        self.quad_reference(k),
                    ) as f32
                })
                .collect(),
        )
    }

    /// Compute and keep the quality of every quad ([`QuadMesh::quality`] then borrows it).
    pub fn compute_quality(&mut self) {
        self.quality = self.quad_quality();
    }

    /// The quad quality kept in the mesh, or computed now if it has none.
    pub fn quality(&self) -> Cow<'_, [QuadQuality]> {
        if self.quality.len() == self.quads.len() {
            Cow::Borrowed(&self.quality)
        } else {
            Cow::Owned(self.quad_quality())
        }
    }

    /// Quality of every triangle, oriented by the outward normals.
    pub fn tri_quality(&self) -> Vec<TriQuality> {
        self.tris
            .iter()
            .map(|t| {
                let up = t.iter().map(|&i| self.normals[i]).sum::<DVec3>();
                tri_quality(&t.map(|i| self.nodes[i]), Some(up))
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The free edges by a plain count of every edge, sorted.
    fn counted(m: &QuadMesh) -> Vec<[usize; 2]> {
        let mut all: std::collections::BTreeMap<[usize; 2], usize> = Default::default();
        let quads = m
            .quads
            .iter()
            .flat_map(|q| (0..4).map(move |k| (q[k], q[(k + 1) % 4])));
        let tris = m
            .tris
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])));
        for (a, b) in quads.chain(tris) {
            *all.entry([a.min(b), a.max(b)]).or_default() += 1;
        }
        all.into_iter().filter(|e| e.1 == 1).map(|e| e.0).collect()
    }

    /// The streamed summary is the kept one's, the percentiles to f32, and D is every quad's
    /// (160k quads: more chunks than one window, so the tails' gate is shut on some).
    #[test]
    fn quality_summary_matches_the_summary_of_every_quad() {
        let mut m = QuadMesh::default();
        let n = 400;
        for j in 0..=n {
            for i in 0..=n {
                // a wavy, sheared sheet: every metric varies
                let (x, y) = (i as f64 + 0.3 * j as f64, j as f64);
                m.nodes
                    .push(DVec3::new(x, y, 0.4 * (0.5 * x).sin() * (0.3 * y).cos()));
                m.normals.push(DVec3::Z);
            }
        }
        for j in 0..n {
            for i in 0..n {
                let a = j * (n + 1) + i;
                m.quads.push([a, a + 1, a + n + 2, a + n + 1]);
            }
        }
        let limits = crate::mesh::quality::Limits::default();
        let all = m.quad_quality();
        // each metric on its own, from the kept qualities, as the hex summaries do it
        let want: Vec<crate::mesh::quality::MetricSummary> = crate::mesh::quality::METRICS
            .iter()
            .zip(limits.0)
            .map(|(d, l)| {
                crate::mesh::quality::summarise_metric(d, all.iter().map(d.of_quad).collect(), l)
            })
            .collect();
        let failing_any = all.iter().filter(|q| !limits.passes(q)).count();
        let (got, d) = m.quality_summary(&limits);
        assert_eq!((got.elements, got.failing_any), (all.len(), failing_any));
        for ((k, g), w) in got.metrics.iter().zip(&want) {
            assert_eq!((g.min, g.max, g.failing), (w.min, w.max, w.failing), "{k}");
            assert!(
                (g.mean - w.mean).abs() <= 1e-12 * w.mean.abs().max(1.0),
                "{k}"
            );
            assert_eq!(g.percentile, w.percentile as f32 as f64, "{k}");
        }
        assert!(d.iter().zip(&all).all(|(d, q)| *d == q.distortion as f32));
    }

    #[test]
    fn boundary_edges_of_a_grid_and_a_fan() {
        // a 3 × 2 grid of quads: 10 free edges round it
        let mut m = QuadMesh {
            nodes: vec![DVec3::ZERO; 12],
            ..Default::default()
        };
        for j in 0..2 {
            for i in 0..3 {
                let a = 4 * j + i;
                m.quads.push([a, a + 1, a + 5, a + 4]);
            }
        }
        assert_eq!(m.boundary_edges().len(), 10);
        assert_eq!(m.boundary_edges(), counted(&m));
        // a fan of 9 triangles round node 0: more edges at one node than its slots hold
        let f = QuadMesh {
            nodes: vec![DVec3::ZERO; 11],
            tris: (1..10).map(|k| [0, k, k + 1]).collect(),
            ..Default::default()
        };
        assert_eq!(f.boundary_edges(), counted(&f));
        assert_eq!(f.boundary_edges().len(), 11);
    }
}
