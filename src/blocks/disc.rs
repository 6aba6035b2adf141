//! The O-grid of a round face (docs/method.md, "Blocks"): a loop of fewer than four vertices,
//! none of them a corner (a disc bounded by one circle, a sphere cap, an ellipse of two arcs).
//! Its four ring blocks meet the loop at the quarter points of its turning, from its first
//! vertex; the inner block is the square those points make, moved inward.

use super::turning::{edges_cut, inner_corners, SMOOTH_DEG};
use super::{Layout, Split};
use crate::geometry::model::Face;
use crate::geometry::param::SampledLoop;
use crate::tfi::sides::vertex_angles;

/// The disc's layout, or None when the loop has a corner or four vertices, is too small for
/// a ring of blocks at `size`, or a quarter point falls on an edge that may not be cut.
pub(super) fn disc(
    face: &Face,
    outer: SampledLoop,
    size: f64,
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<(Layout, Split)> {
    let nv = outer.vertex_at.len();
    let angles = vertex_angles(face, &outer);
    if !(1..4).contains(&nv) || angles.iter().any(|a| (a - 180.0).abs() >= SMOOTH_DEG) {
        return None;
    }
    let n = outer.pts.len();
    let start = outer.vertex_at[0];
    // turning in (u,v) and length summed from the first vertex: on a sphere cap the turning
    // on the surface is less than a whole turn by the curvature inside (none at a hemisphere).
    // A sample's turn spreads over the half segments either side of it, so turn[j] is the
    // turning up to half a segment past sample j (the first vertex's own second half first).
    let uv = |j: usize| outer.pts[(start + j) % n].uv;
    let turn_at = |j: usize| {
        let (t0, t1) = (uv(j + n) - uv(j + n - 1), uv(j + 1) - uv(j));
        t0.perp_dot(t1).atan2(t0.dot(t1))
    };
    let (mut turn, mut length) = (vec![0.5 * turn_at(0); n + 1], 0.0);
    for j in 1..=n {
        turn[j] = turn[j - 1] + turn_at(j);
        length += outer.pts[(start + j - 1) % n]
            .p
            .distance(outer.pts[(start + j) % n].p);
    }
    let total = turn[n] - turn[0];
    if (total - std::f64::consts::TAU).abs() > 0.25 * std::f64::consts::TAU {
        return None;
    }
    let mut at = vec![(start, 0.0)];
    for q in 1..4 {
        let goal = total * q as f64 / 4.0;
        let j = (1..=n).find(|&j| turn[j] >= goal)?;
        let x = j as f64 - 0.5 + (goal - turn[j - 1]) / (turn[j] - turn[j - 1]).max(1e-300);
        let k = x.floor().clamp(0.0, (n - 1) as f64);
        let f = (x - k).clamp(0.0, 1.0);
        // a quarter point within a thousandth of a segment of a sample is that sample (a
        // vertex there is the corner, not a cut beside it)
        at.push(match f {
            f if f < 1e-3 => ((start + k as usize) % n, 0.0),
            f if f > 1.0 - 1e-3 => ((start + k as usize + 1) % n, 0.0),
            f => ((start + k as usize) % n, f),
        });
    }
    let cut_edges = edges_cut(&outer, &at, may_cut)?;
    let quarter = length / 4.0;
    if 0.25 * quarter < size {
        return None;
    }
    let depth = size
        .max(0.5 * length / std::f64::consts::TAU)
        .min(0.25 * quarter);
    let inner_uv = inner_corners(face, &outer, &at, depth);
    super::four_round(Layout::Disc { depth, cut_edges }, outer, at, inner_uv)
}
