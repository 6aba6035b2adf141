//! Polygon O-grids: a face whose outer loop turns in three, or five to seven, convex corners
//! (a door's outline, a rounded triangle) gets a ring of blocks along its loop, one per side,
//! round an inner polygon of its corners' turn middles moved inward, and the inner polygon is
//! split at its sides' middles and its centre into as many quads (docs/method.md, "Polygon
//! O-grids"). Four corners are the O-grid's ([`super::o_grid`]).

use super::turning::{cut_points, cuts_inside, inner_corners, min_radius, turning};
use super::{Layout, Split};
use crate::geometry::model::Face;
use crate::geometry::param::SampledLoop;
use crate::tfi::sides::vertex_angles;
use glam::DVec2;

/// Loop vertices or edges turning by more than this (degrees) belong to a corner.
const TURNING_DEG: f64 = 8.0;
/// A run of turning elements turning by at least this much (degrees) is a corner; the sides
/// between corners turn less.
const CORNER_DEG: f64 = 25.0;
/// The most corners split round one centre (its quads' angles there are 360° / n).
const MOST: usize = 7;
/// Every corner of the inner polygon's quads (at the centre, the sides' middles and the
/// polygon's corners) within these (degrees): a quad's elements take its corners' angles,
/// and the default limits fail them under 45° and over 135°.
const KITE_DEG: (f64, f64) = (50.0, 130.0);

/// The loop's corners by turning: each a run of consecutive vertices and edges that turn,
/// given as the loop vertex whose turn middle is the run's (the vertex itself, or the start
/// of the edge that turns), with the run's turning (radians). None when a run is too long to
/// have one middle (three elements or more), or turns the other way (a concave corner).
pub(super) fn corners(face: &Face, lp: &SampledLoop) -> Option<Vec<(usize, f64)>> {
    let angles = vertex_angles(face, lp);
    let (at, along) = turning(face, lp, &angles);
    let nv = at.len();
    if nv == 0 {
        return None;
    }
    let small = TURNING_DEG.to_radians();
    // elements in loop order: vertex k is 2k, edge k (vertex k to k + 1) is 2k + 1
    let turn = |e: usize| {
        if e.is_multiple_of(2) {
            at[e / 2]
        } else {
            along[e / 2]
        }
    };
    let ne = 2 * nv;
    // start the walk at an element that does not turn
    let start = (0..ne).find(|&e| turn(e).abs() <= small)?;
    let mut out = vec![];
    let mut run: Vec<usize> = vec![];
    for j in 1..=ne {
        let e = (start + j) % ne;
        if turn(e).abs() > small && j < ne {
            run.push(e);
            continue;
        }
        if !run.is_empty() {
            let total: f64 = run.iter().map(|&e| turn(e)).sum();
            if total.abs() >= CORNER_DEG.to_radians() {
                if total < 0.0 || run.len() > 3 {
                    return None;
                }
                // the vertex whose two edges and itself hold the run
                let v = match run[..] {
                    [e] if e % 2 == 0 => e / 2,
                    [e] => e / 2,
                    [a, _] if a % 2 == 0 => a / 2,
                    [_, b] => b / 2,
                    [_, b, _] => b / 2,
                    _ => return None,
                };
                out.push((v, total));
            }
            run.clear();
        }
    }
    Some(out)
}

/// The polygon O-grid of a face without holes whose loop has three or five to seven corners
/// by turning: the turn middles, the inner polygon, the ring's depth.
pub(super) fn plan(
    face: &Face,
    outer: SampledLoop,
    size: f64,
    may_cut: &dyn Fn(usize) -> bool,
) -> Option<(Layout, Split)> {
    let cs = corners(face, &outer)?;
    let n = cs.len();
    if n < 3 || n == 4 || n > MOST {
        return None;
    }
    let angles = vertex_angles(face, &outer);
    let (at_v, _) = turning(face, &outer, &angles);
    let np = outer.pts.len();
    let p_at = |(m, f): (usize, f64)| outer.pts[m].p.lerp(outer.pts[(m + 1) % np].p, f);
    let (at, cut_edges) = cut_points(face, &outer, &at_v, cs.iter().map(|c| c.0), may_cut)?;
    let side = (0..n)
        .map(|k| p_at(at[k]).distance(p_at(at[(k + 1) % n])))
        .fold(f64::INFINITY, f64::min);
    if 0.2 * side < size {
        return None;
    }
    let depth = size.max(0.5 * min_radius(face, &outer)).min(0.2 * side);
    let inner_uv = inner_corners(face, &outer, &at, depth);
    // the inner polygon convex and counter-clockwise, every cut inside the face
    let convex = (0..n).all(|k| {
        let (a, b, c) = (inner_uv[k], inner_uv[(k + 1) % n], inner_uv[(k + 2) % n]);
        (b - a).perp_dot(c - b) > 0.0
    });
    let inside = cuts_inside(&outer, &at, &inner_uv);
    (convex && inside && kites_fair(face, &inner_uv)).then_some((
        Layout::Polygon {
            corners: cs.iter().map(|c| c.0).collect(),
            depth,
            cut_edges,
        },
        Split {
            outer,
            hole: None,
            inner_holes: vec![],
            inner_uv,
            at,
        },
    ))
}

/// Whether the quads the inner polygon `inner` is split into (at its sides' middles and its
/// centre, as `blocks::inner_blocks` splits it) have every corner within [`KITE_DEG`], the
/// angles measured on the surface.
fn kites_fair(face: &Face, inner: &[DVec2]) -> bool {
    let n = inner.len();
    let surf = face.surface.as_ref();
    let centre = inner.iter().sum::<DVec2>() / n as f64;
    let mid = |k: usize| inner[k].lerp(inner[(k + 1) % n], 0.5);
    let angle = |at: DVec2, a: DVec2, b: DVec2| {
        let d = surf.derivs(at);
        let t = |w: DVec2| d.su * w.x + d.sv * w.y;
        t(a - at).angle_between(t(b - at)).to_degrees()
    };
    (0..n).all(|k| {
        let prev = mid((k + n - 1) % n);
        let quad = [inner[k], mid(k), centre, prev];
        (0..4).all(|c| {
            let a = angle(quad[c], quad[(c + 3) % 4], quad[(c + 1) % 4]);
            (KITE_DEG.0..=KITE_DEG.1).contains(&a)
        })
    })
}
