//! The interior of a hex block by 3-D transfinite interpolation from its six wall grids: the
//! Boolean sum of the three one-directional interpolants (faces − edges + corners), with
//! per-node weights (ξ, η, ζ) blended from the node fractions along the block's twelve edges.
//! Wall nodes are the face meshes' own; interior nodes are not projected anywhere.
//! docs/method.md, "Solids".

use super::skin::BoxGrid;
use glam::DVec3;
use rayon::prelude::*;

/// Fixed-point sweeps of the per-node weights: the blend moves each weight by the product of
/// two others' change, so a few sweeps settle it to round-off on any block worth meshing.
const SWEEPS: usize = 8;

/// Arc-length fractions of the nodes along a polyline.
fn fractions(pts: &[DVec3]) -> Vec<f64> {
    let mut acc = vec![0.0; pts.len()];
    for k in 1..pts.len() {
        acc[k] = acc[k - 1] + pts[k].distance(pts[k - 1]);
    }
    let total = acc.last().copied().unwrap_or(0.0);
    let n = pts.len().saturating_sub(1).max(1) as f64;
    acc.iter()
        .enumerate()
        .map(|(k, &a)| if total > 0.0 { a / total } else { k as f64 / n })
        .collect()
}

/// The positions of a box whose wall positions are `wall(i, j, k)`: every node, walls
/// included, in [`BoxGrid::idx`] order.
pub fn interior(g: &BoxGrid, wall: &(dyn Fn(usize, usize, usize) -> DVec3 + Sync)) -> Vec<DVec3> {
    let [l, m, n] = g.counts;
    // the twelve edges: along ξ at (j, k) ∈ {0, M} × {0, N}, along η at (i, k), along ζ at (i, j)
    let ex: [Vec<DVec3>; 4] =
        [(0, 0), (m, 0), (0, n), (m, n)].map(|(j, k)| (0..=l).map(|i| wall(i, j, k)).collect());
    let ey: [Vec<DVec3>; 4] =
        [(0, 0), (l, 0), (0, n), (l, n)].map(|(i, k)| (0..=m).map(|j| wall(i, j, k)).collect());
    let ez: [Vec<DVec3>; 4] =
        [(0, 0), (l, 0), (0, m), (l, m)].map(|(i, j)| (0..=n).map(|k| wall(i, j, k)).collect());
    let (fx, fy, fz) = (
        ex.each_ref().map(|e| fractions(e)),
        ey.each_ref().map(|e| fractions(e)),
        ez.each_ref().map(|e| fractions(e)),
    );
    // bilinear blend of four values at (a, b) ∈ {0,1}², in the order 00, 10, 01, 11
    let blend = |v: [f64; 4], a: f64, b: f64| {
        (1.0 - a) * (1.0 - b) * v[0] + a * (1.0 - b) * v[1] + (1.0 - a) * b * v[2] + a * b * v[3]
    };
    let blend3 = |v: [DVec3; 4], a: f64, b: f64| {
        v[0] * ((1.0 - a) * (1.0 - b))
            + v[1] * (a * (1.0 - b))
            + v[2] * ((1.0 - a) * b)
            + v[3] * (a * b)
    };
    let corner = |i: usize, j: usize, k: usize| wall(i * l, j * m, k * n);
    let cs: [DVec3; 8] = std::array::from_fn(|c| corner(c & 1, (c >> 1) & 1, (c >> 2) & 1));
    let mut out = vec![DVec3::ZERO; g.len()];
    out.par_chunks_mut((l + 1) * (m + 1))
        .enumerate()
        .for_each(|(k, slab)| {
            for j in 0..=m {
                for i in 0..=l {
                    let at = j * (l + 1) + i;
                    if g.ids[g.idx(i, j, k)].is_some() {
                        slab[at] = wall(i, j, k);
                        continue;
                    }
                    let (ax, ay, az) = (
                        fx.each_ref().map(|f| f[i]),
                        fy.each_ref().map(|f| f[j]),
                        fz.each_ref().map(|f| f[k]),
                    );
                    let (mut x, mut y, mut z) = (
                        i as f64 / l as f64,
                        j as f64 / m as f64,
                        k as f64 / n as f64,
                    );
                    for _ in 0..SWEEPS {
                        x = blend(ax, y, z);
                        y = blend(ay, x, z);
                        z = blend(az, x, y);
                    }
                    let faces = wall(0, j, k) * (1.0 - x)
                        + wall(l, j, k) * x
                        + wall(i, 0, k) * (1.0 - y)
                        + wall(i, m, k) * y
                        + wall(i, j, 0) * (1.0 - z)
                        + wall(i, j, n) * z;
                    let edges = blend3(ex.each_ref().map(|e| e[i]), y, z)
                        + blend3(ey.each_ref().map(|e| e[j]), x, z)
                        + blend3(ez.each_ref().map(|e| e[k]), x, y);
                    let corners = blend3([cs[0], cs[1], cs[2], cs[3]], x, y) * (1.0 - z)
                        + blend3([cs[4], cs[5], cs[6], cs[7]], x, y) * z;
                    slab[at] = faces - edges + corners;
                }
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn full_box(counts: [usize; 3]) -> BoxGrid {
        let mut g = BoxGrid {
            counts,
            ids: vec![],
        };
        let [l, m, n] = counts;
        g.ids = (0..g.len())
            .map(|at| {
                let i = at % (l + 1);
                let j = (at / (l + 1)) % (m + 1);
                let k = at / ((l + 1) * (m + 1));
                (i == 0 || j == 0 || k == 0 || i == l || j == m || k == n).then_some(at)
            })
            .collect();
        g
    }

    /// A trilinear map is reproduced exactly: TFI's Boolean sum is exact on it.
    #[test]
    fn trilinear_blocks_are_reproduced() {
        let g = full_box([4, 3, 5]);
        let map = |i: usize, j: usize, k: usize| {
            let (x, y, z) = (i as f64 / 4.0, j as f64 / 3.0, k as f64 / 5.0);
            DVec3::new(
                2.0 * x + 0.3 * y * z,
                1.5 * y + 0.2 * x * y,
                3.0 * z + 0.1 * x * z,
            )
        };
        let got = interior(&g, &map);
        for k in 0..=5 {
            for j in 0..=3 {
                for i in 0..=4 {
                    let d = got[g.idx(i, j, k)].distance(map(i, j, k));
                    assert!(d < 1e-12, "({i},{j},{k}) off by {d}");
                }
            }
        }
    }

    /// Graded edges grade the interior alike: a box whose ξ-edges are all graded by the same
    /// fractions has its interior planes at those fractions.
    #[test]
    fn graded_edges_grade_the_interior() {
        let g = full_box([5, 2, 2]);
        let f = [0.0, 0.05, 0.2, 0.45, 0.75, 1.0];
        let map = |i: usize, j: usize, k: usize| DVec3::new(f[i] * 10.0, j as f64, k as f64);
        let got = interior(&g, &map);
        for i in 0..=5 {
            let p = got[g.idx(i, 1, 1)];
            assert!((p.x - f[i] * 10.0).abs() < 1e-12, "{i}: {p}");
        }
    }
}
