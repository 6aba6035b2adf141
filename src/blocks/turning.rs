//! The boundary's turning: corners that split it evenly, the middle of a fillet's turn, inward
//! directions and radii (docs/method.md, "Blocks").

use crate::geometry::geom::FaceSurface;
use crate::geometry::model::Face;
use crate::geometry::param::{inside_polygon, sample_loops, SampledLoop};
use crate::tfi::sides::vertex_angles;
use glam::{DVec2, DVec3};

/// A vertex whose interior angle is within this of 180° is no corner for the decomposition.
pub(super) const SMOOTH_DEG: f64 = 30.0;
/// Loops with more vertices than this are not searched for the best four corners.
pub(super) const MAX_SEARCH: usize = 48;

/// Signed turning (radians, left positive) at loop sample `i`, in the tangent plane, and the
/// mean length of the two segments beside it.
fn sample_turn(face: &Face, lp: &SampledLoop, i: usize) -> (f64, f64) {
    let n = lp.pts.len();
    let (a, b, c) = (lp.pts[(i + n - 1) % n], lp.pts[i], lp.pts[(i + 1) % n]);
    let nrm = face.surface.normal(b.uv);
    let (t0, t1) = (b.p - a.p, c.p - b.p);
    (
        t0.cross(t1).dot(nrm).atan2(t0.dot(t1)),
        0.5 * (t0.length() + t1.length()),
    )
}

/// The turning at each vertex (radians, left positive) of its interior angle (degrees).
fn at_vertices(angles: &[f64]) -> Vec<f64> {
    angles.iter().map(|a| (180.0 - a).to_radians()).collect()
}

/// Signed turning (radians, left positive) of a counter-clockwise loop: at each vertex and
/// along each edge (the sum of the turning between its samples), in the tangent plane.
pub(super) fn turning(face: &Face, lp: &SampledLoop, angles: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = lp.pts.len();
    let nv = lp.vertex_at.len();
    let at_vertex = at_vertices(angles);
    let mut along = vec![0.0; nv];
    for (k, turn) in along.iter_mut().enumerate() {
        let (s, e) = (lp.vertex_at[k], lp.vertex_at[(k + 1) % nv]);
        let len = (e + n - s) % n;
        for j in 1..len {
            *turn += sample_turn(face, lp, (s + j) % n).0;
        }
    }
    (at_vertex, along)
}

/// Every choice of four vertices that split the loop into sides, with its cost: the sum of
/// squares of each side's turning (a corner's own turning counted half to each of its sides)
/// less 90°; best first.
pub(super) fn four_sets(at_vertex: &[f64], along: &[f64]) -> Vec<([usize; 4], f64)> {
    let nv = at_vertex.len();
    if !(4..=MAX_SEARCH).contains(&nv) {
        return vec![];
    }
    // side from corner i to corner j (cyclic): edges i..j-1, vertices i+1..j-1, half of i and j
    let (mut pe, mut pv) = (vec![0.0; 2 * nv + 1], vec![0.0; 2 * nv + 1]);
    for k in 0..2 * nv {
        pe[k + 1] = pe[k] + along[k % nv];
        pv[k + 1] = pv[k] + at_vertex[k % nv];
    }
    let side = |i: usize, j: usize| {
        let j = if j <= i { j + nv } else { j };
        pe[j] - pe[i] + pv[j] - pv[i + 1] + 0.5 * (at_vertex[i] + at_vertex[j % nv])
    };
    let quarter = std::f64::consts::FRAC_PI_2;
    let mut all = vec![];
    for a in 0..nv {
        for b in a + 1..nv {
            for c in b + 1..nv {
                for d in c + 1..nv {
                    let cs = [a, b, c, d];
                    let cost: f64 = (0..4)
                        .map(|k| (side(cs[k], cs[(k + 1) % 4]) - quarter).powi(2))
                        .sum();
                    all.push((cs, cost));
                }
            }
        }
    }
    all.sort_by(|x, y| x.1.total_cmp(&y.1));
    all
}

/// The loop sample where the turning round vertex `v` (its two edges and itself) is half done:
/// the middle of a fillet arc beside the vertex, or the vertex itself for a sharp corner.
/// Returned as the sample starting the segment it lies in and the fraction along that segment:
/// each sample's turning is spread over half a segment either side, so mirror-image fillets
/// get mirror-image middles.
pub(super) fn turn_middle(
    face: &Face,
    lp: &SampledLoop,
    at_vertex: &[f64],
    v: usize,
) -> (usize, f64) {
    let n = lp.pts.len();
    let nv = lp.vertex_at.len();
    let (s, e) = (lp.vertex_at[(v + nv - 1) % nv], lp.vertex_at[(v + 1) % nv]);
    let len = (e + n - s) % n;
    let mut acc = vec![0.0; len + 1];
    for j in 1..len {
        let i = (s + j) % n;
        let mut turn = sample_turn(face, lp, i).0;
        if i == lp.vertex_at[v] {
            turn = at_vertex[v];
        }
        acc[j] = acc[j - 1] + turn;
    }
    acc[len] = acc[len - 1];
    let half = 0.5 * acc[len];
    // the first sample whose turning reaches the half; the half falls in its spread
    let Some(j) = (1..len).find(|&j| acc[j] >= half) else {
        return (s, 0.0);
    };
    let turn = acc[j] - acc[j - 1];
    let x = if turn.abs() > 0.0 {
        j as f64 - 0.5 + (half - acc[j - 1]) / turn
    } else {
        j as f64
    };
    if lp.vertex_at.contains(&((s + j) % n)) {
        // a sharp corner takes the whole turn at its vertex
        return ((s + j) % n, 0.0);
    }
    let k = x.floor().clamp(0.0, (len - 1) as f64);
    ((s + k as usize) % n, (x - k).clamp(0.0, 1.0))
}

/// A 3D tangent direction `d` at `uv` expressed in (u,v) (least squares on Su, Sv).
pub(super) fn to_uv(surface: &dyn FaceSurface, uv: DVec2, d: DVec3) -> DVec2 {
    let sp = surface.derivs(uv);
    let (e, f, g) = (sp.su.dot(sp.su), sp.su.dot(sp.sv), sp.sv.dot(sp.sv));
    let (a, b) = (sp.su.dot(d), sp.sv.dot(d));
    let det = e * g - f * f;
    if det.abs() < 1e-300 {
        return DVec2::ZERO;
    }
    DVec2::new((g * a - f * b) / det, (e * b - f * a) / det)
}

/// The inward unit normal of a counter-clockwise loop at sample `i`, in 3D.
pub(super) fn inward(face: &Face, lp: &SampledLoop, i: usize) -> DVec3 {
    let n = lp.pts.len();
    let t = (lp.pts[(i + 1) % n].p - lp.pts[(i + n - 1) % n].p).normalize_or_zero();
    face.surface
        .normal(lp.pts[i].uv)
        .cross(t)
        .normalize_or_zero()
}

/// Smallest radius of curvature of a loop (from its samples), infinite for a polygon.
pub(super) fn min_radius(face: &Face, lp: &SampledLoop) -> f64 {
    let n = lp.pts.len();
    let vertex: std::collections::HashSet<usize> = lp.vertex_at.iter().copied().collect();
    (0..n)
        .filter(|i| !vertex.contains(i))
        .map(|i| {
            let (turn, len) = sample_turn(face, lp, i);
            len / turn.abs().max(1e-300)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The loop edge whose samples hold sample `m`.
pub(super) fn edge_of(lp: &SampledLoop, m: usize) -> Option<usize> {
    let n = lp.pts.len();
    let nv = lp.vertex_at.len();
    (0..nv).find(|&k| {
        let (a, b) = (lp.vertex_at[k], lp.vertex_at[(k + 1) % nv]);
        (m + n - a) % n < (b + n - a) % n.max(1) || b == a
    })
}

/// The loop's point at sample `m` and fraction `f` of the way to the next sample, in (u,v).
pub(super) fn uv_on(lp: &SampledLoop, (m, f): (usize, f64)) -> DVec2 {
    lp.pts[m].uv.lerp(lp.pts[(m + 1) % lp.pts.len()].uv, f)
}

/// Where the cut from each of the `corners` (loop vertices) meets the loop, its turn middle
/// (sample, fraction), and how many of them fall inside an edge (a fillet's middle). None when
/// such an edge may not be cut: a neighbour's side would end inside the fillet.
pub(super) fn cut_points(
    face: &Face,
    lp: &SampledLoop,
    at_vertex: &[f64],
    corners: impl IntoIterator<Item = usize>,
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<(Vec<(usize, f64)>, usize)> {
    let at: Vec<(usize, f64)> = corners
        .into_iter()
        .map(|v| turn_middle(face, lp, at_vertex, v))
        .collect();
    let cut_edges = edges_cut(lp, &at, may_cut)?;
    Some((at, cut_edges))
}

/// How many of the points `at` (sample, fraction) fall inside an edge rather than on a loop
/// vertex; None when such an edge may not be cut.
pub(super) fn edges_cut(
    lp: &SampledLoop,
    at: &[(usize, f64)],
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<usize> {
    let mut cut = 0;
    for &(m, frac) in at {
        if frac > 0.0 || !lp.vertex_at.contains(&m) {
            if !may_cut(lp.edges[edge_of(lp, m)?].edge) {
                return None;
            }
            cut += 1;
        }
    }
    Some(cut)
}

/// The inner polygon of an O-grid: each cut point moved `depth` inward, in (u,v).
pub(super) fn inner_corners(
    face: &Face,
    lp: &SampledLoop,
    at: &[(usize, f64)],
    depth: f64,
) -> Vec<DVec2> {
    at.iter()
        .map(|&(m, f)| {
            let uv = uv_on(lp, (m, f));
            uv + depth * to_uv(face.surface.as_ref(), uv, inward(face, lp, m))
        })
        .collect()
}

/// Whether every cut (from the loop at `at[k]` to `inner[k]`) and every side of the inner
/// polygon keeps inside the loop.
pub(super) fn cuts_inside(lp: &SampledLoop, at: &[(usize, f64)], inner: &[DVec2]) -> bool {
    let poly: Vec<DVec2> = lp.pts.iter().map(|b| b.uv).collect();
    let n = inner.len();
    (0..n).all(|k| {
        cut_inside(&poly, &[], uv_on(lp, at[k]), inner[k])
            && cut_inside(&poly, &[], inner[k], inner[(k + 1) % n])
    })
}

/// Does the open segment a→b keep inside the region (outer polygon, minus the holes)?
pub(super) fn cut_inside(outer: &[DVec2], holes: &[&[DVec2]], a: DVec2, b: DVec2) -> bool {
    (1..32).all(|k| {
        let p = a.lerp(b, k as f64 / 32.0);
        inside_polygon(outer, p) && holes.iter().all(|h| !inside_polygon(h, p))
    })
}

/// The outer loop counter-clockwise and the holes clockwise in (u,v).
pub(super) fn oriented_loops(face: &Face) -> Option<(SampledLoop, Vec<SampledLoop>)> {
    let mut loops = sample_loops(face);
    if loops.is_empty() || loops.iter().any(|l| !l.closes) {
        return None;
    }
    let k =
        (0..loops.len()).max_by(|&a, &b| loops[a].area.abs().total_cmp(&loops[b].area.abs()))?;
    let mut outer = loops.swap_remove(k);
    if outer.area < 0.0 {
        outer = outer.reversed();
    }
    let holes = loops
        .into_iter()
        .map(|h| if h.area > 0.0 { h.reversed() } else { h })
        .collect();
    Some((outer, holes))
}

/// Corner sets this close (squared radians) to the best are as good: an O-grid takes the first
/// of them whose cuts are apart (`smooth_corner_sets`).
pub(super) const CORNER_SLACK: f64 = 1e-3;

/// Of corner sets sorted best first, the best and those within [`CORNER_SLACK`] of it. The
/// best is kept whatever its cost: a degenerate loop's costs are NaN, and nothing compares
/// as good as NaN (an empty list had panicked on three CAx-IF files).
fn as_good(sorted: &[([usize; 4], f64)]) -> Vec<[usize; 4]> {
    let Some(&(_, best)) = sorted.first() else {
        return vec![];
    };
    sorted
        .iter()
        .enumerate()
        .take_while(|(k, s)| *k == 0 || s.1 <= best + CORNER_SLACK)
        .map(|(_, s)| s.0)
        .collect()
}

/// Corners by turning, when they are needed: the choices of four vertices as good as the best
/// (best first), with each vertex's turning; None when the face's own corners serve (at least
/// four vertices with no smooth one among the best four), no good four exist, or the loop
/// turns back by more than [`SMOOTH_DEG`] at a vertex or along an edge. A rounded
/// rectangle of lines and arcs has several equal choices ([0, 2, 4, 6], [1, 3, 5, 7], but also
/// [2, 4, 6, 7], whose last two cut the same arc at its middle).
pub(super) fn smooth_corner_sets(
    face: &Face,
    lp: &SampledLoop,
) -> Option<(Vec<[usize; 4]>, Vec<f64>)> {
    let angles = vertex_angles(face, lp);
    let (at, along) = turning(face, lp, &angles);
    // a loop that turns back (an L's inner corner) has no inner block to ring
    let back = -SMOOTH_DEG.to_radians();
    if at.iter().chain(&along).any(|&t| t < back) {
        return None;
    }
    let (at, sets) = if angles.len() == 4 {
        // four vertices are the only four: the turning along the edges cannot choose others
        (at_vertices(&angles), vec![[0, 1, 2, 3]])
    } else {
        let sets = as_good(&four_sets(&at, &along));
        if sets.is_empty() {
            return None;
        }
        (at, sets)
    };
    let smooth = sets[0]
        .iter()
        .any(|&v| (angles[v] - 180.0).abs() < SMOOTH_DEG);
    smooth.then_some((sets, at))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn as_good_keeps_the_best_and_its_ties_even_when_costs_are_nan() {
        let sets = [
            ([0, 2, 4, 6], 0.0),
            ([1, 3, 5, 7], 5e-4),
            ([2, 4, 6, 7], 0.2),
        ];
        assert_eq!(as_good(&sets), vec![[0, 2, 4, 6], [1, 3, 5, 7]]);
        let nan = [([0, 1, 2, 3], f64::NAN), ([0, 1, 2, 4], f64::NAN)];
        assert_eq!(as_good(&nan), vec![[0, 1, 2, 3]]);
        assert!(as_good(&[]).is_empty());
    }
}
