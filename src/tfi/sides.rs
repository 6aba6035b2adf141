//! Corner picking → four logical sides (pseudo-edges), or three for the tri-primitive split.

use crate::geometry::model::Face;
use crate::geometry::param::{sample_loops, Chain, SampledLoop};
use glam::DVec3;

/// A vertex whose interior angle is below this is a corner candidate; above it, a vertex joins
/// its two edges into one side.
pub const CORNER_MAX_DEG: f64 = 150.0;

/// A vertex whose interior angle is below this is a clear corner: a map cannot leave it
/// inside a side.
pub const CLEAR_DEG: f64 = 135.0;
/// A vertex whose interior angle is above this turns inward: a concave corner.
pub const CONCAVE_DEG: f64 = 200.0;
/// A map's corner whose interior angle is above this is no corner (its sides run on in line),
/// when the loop had other vertices to choose.
pub const SMOOTH_CORNER_DEG: f64 = 150.0;
/// A side that turns inward by more than this within a quarter of its length has a concave
/// corner in it (a fillet); an arc side turning evenly (an annulus's inner arc: 45°) has not.
pub const CONCAVE_TURN_DEG: f64 = 60.0;

/// The logical sides of a mappable face, in the face's (u,v) space.
#[derive(Clone, Debug)]
pub enum Sides {
    /// Coons sides: P bottom (A→B), Q top (D→C), R left (A→D), S right (B→C).
    Four {
        corners: [usize; 4],
        p: Chain,
        q: Chain,
        r: Chain,
        s: Chain,
    },
    /// Three sides in loop order, side k from corner k to corner k+1.
    Three {
        corners: [usize; 3],
        sides: [Chain; 3],
    },
}

/// What corner picking found on a face.
#[derive(Clone, Debug)]
pub struct Analysis {
    /// The outer loop, counter-clockwise in (u,v).
    pub outer: SampledLoop,
    /// Number of inner loops.
    pub holes: usize,
    /// The inner loops (holes), counter-clockwise in (u,v) like the outer loop.
    pub inner: Vec<SampledLoop>,
    /// The sides of the outer loop alone: `sides` when the face has no hole; for a face with
    /// holes, the four sides a washer layout maps (`face::washer`), when its outer loop has
    /// four clear corners (or they were given).
    pub host: Result<Sides, String>,
    /// Why a map of `sides` would fold: a clear corner, or one turning inward, left inside a
    /// side (the face is then no map's; blocks may still split it along its sides).
    pub folds: Option<String>,
    /// Interior angle in degrees at each loop vertex of the outer loop.
    pub angles: Vec<f64>,
    /// 3D diagonal of the boundary's bounding box: the face size for tolerances.
    pub size: f64,
    pub sides: Result<Sides, String>,
}

/// Interior angle (degrees) at every vertex of a counter-clockwise loop, in the tangent plane.
pub fn vertex_angles(face: &Face, lp: &SampledLoop) -> Vec<f64> {
    let n = lp.pts.len();
    lp.vertex_at
        .iter()
        .map(|&vi| {
            let prev = lp.pts[(vi + n - 1) % n];
            let here = lp.pts[vi];
            let t_in = match prev.seg {
                Some((e, ta, tb)) => {
                    let c = &face.edges[e].curve;
                    c.eval(tb) - c.eval(tb - 0.01 * (tb - ta))
                }
                None => here.p - prev.p,
            };
            let t_out = match here.seg {
                Some((e, ta, tb)) => {
                    let c = &face.edges[e].curve;
                    c.eval(ta + 0.01 * (tb - ta)) - c.eval(ta)
                }
                None => lp.pts[(vi + 1) % n].p - here.p,
            };
            let nrm = face.surface.normal(here.uv);
            let flat = |v: DVec3| v - nrm * v.dot(nrm);
            let (a, b) = (flat(t_out), -flat(t_in));
            let ang = a.cross(b).dot(nrm).atan2(a.dot(b)).to_degrees();
            if ang < 0.0 {
                ang + 360.0
            } else {
                ang
            }
        })
        .collect()
}

/// The most a chain of a counter-clockwise loop turns to the right (inward) within any stretch
/// of a quarter of its length, in the surface's tangent planes (radians; 0 when it never does):
/// a concave corner turns that much in a short stretch, a side that is an arc (the inner arc
/// of an annulus) turns evenly along its whole length.
fn inward_turn(face: &Face, chain: &Chain) -> f64 {
    let pts = &chain.pts;
    let n = pts.len();
    if n < 3 {
        return 0.0;
    }
    // the right turn at each inner sample, and where it is along the chain
    let turns: Vec<(f64, f64)> = (1..n - 1)
        .map(|k| {
            let (a, b, c) = (pts[k - 1].p, pts[k].p, pts[k + 1].p);
            let nrm = face.surface.normal(pts[k].uv);
            let (t0, t1) = (b - a, c - b);
            (-(t0.cross(t1).dot(nrm).atan2(t0.dot(t1))), chain.arc[k])
        })
        .collect();
    let window = 0.25 * chain.length();
    let (mut lo, mut sum, mut most) = (0, 0.0f64, 0.0f64);
    for hi in 0..turns.len() {
        sum += turns[hi].0;
        while turns[hi].1 - turns[lo].1 > window {
            sum -= turns[lo].0;
            lo += 1;
        }
        most = most.max(sum);
    }
    most
}

/// Pick corners from the interior angles: the four closest to 90° among the candidates, or a
/// three-sided face when exactly three vertices are clear corners.
pub fn pick_corners(angles: &[f64]) -> Result<Vec<usize>, String> {
    let nv = angles.len();
    let mut cand: Vec<usize> = (0..nv).filter(|&k| angles[k] < CORNER_MAX_DEG).collect();
    let by_closeness = |v: &mut Vec<usize>| {
        v.sort_by(|&a, &b| {
            (angles[a] - 90.0)
                .abs()
                .total_cmp(&(angles[b] - 90.0).abs())
        })
    };
    if cand.len() == 3 {
        return Ok(cand);
    }
    if cand.len() < 3 {
        if nv < 3 {
            return Err(format!(
                "{nv} {} on the outer loop and no clear corners, cannot be mapped (give the corners or split the face)",
                if nv == 1 { "vertex" } else { "vertices" }
            ));
        }
        if nv == 3 {
            return Ok(vec![0, 1, 2]);
        }
        cand = (0..nv).collect();
    }
    by_closeness(&mut cand);
    cand.truncate(4);
    cand.sort_unstable();
    Ok(cand)
}

/// Sample the face boundary, find its outer loop and corners, and build its logical sides.
pub fn analyse(face: &Face, corners: Option<&[usize]>) -> Analysis {
    let mut loops = sample_loops(face);
    let mut size: f64 = 0.0;
    if !loops.is_empty() {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for lp in &loops {
            for p in &lp.pts {
                lo = lo.min(p.p);
                hi = hi.max(p.p);
            }
        }
        size = (hi - lo).length();
    }
    // the outer loop encloses the largest (u,v) area; every other loop is a hole
    let outer_idx = (0..loops.len())
        .max_by(|&a, &b| loops[a].area.abs().total_cmp(&loops[b].area.abs()))
        .unwrap_or(0);
    let holes = loops.len().saturating_sub(1);
    if loops.is_empty() {
        return Analysis {
            outer: SampledLoop {
                pts: vec![],
                vertex_at: vec![],
                edges: vec![],
                area: 0.0,
                max_deviation: 0.0,
                closes: false,
            },
            holes: 0,
            inner: vec![],
            angles: vec![],
            size: 0.0,
            sides: Err("the face has no boundary loop".into()),
            host: Err("the face has no boundary loop".into()),
            folds: None,
        };
    }
    let mut outer = loops.swap_remove(outer_idx);
    // a block's own corners, in the loop's vertex numbering (which reversing changes)
    let mut own = face.corners.map(|c| c.to_vec());
    if outer.area < 0.0 {
        outer = outer.reversed();
        let ne = outer.vertex_at.len();
        if let Some(c) = own.as_mut() {
            c.iter_mut().for_each(|v| *v = (ne - *v) % ne);
        }
    }
    let corners = corners.or(own.as_deref());
    let angles = vertex_angles(face, &outer);
    let gap = gap_tolerance(size, face.tolerance);
    let sides = build_sides(&outer, &angles, holes, (size, gap), corners);
    let host = if holes == 0 {
        sides.clone()
    } else {
        let clear = angles.iter().filter(|&&a| a < CORNER_MAX_DEG).count();
        if corners.is_some() || clear == 4 {
            build_sides(&outer, &angles, 0, (size, gap), corners)
        } else {
            Err(format!(
                "its outer loop has {clear} clear corners, not four"
            ))
        }
    };
    let inner = loops
        .into_iter()
        .map(|l| if l.area < 0.0 { l.reversed() } else { l })
        .collect();
    let mut an = Analysis {
        outer,
        holes,
        inner,
        angles,
        size,
        sides,
        host,
        folds: None,
    };
    an.folds = folds(face, &an, corners);
    an
}

/// Why a map of the face's picked sides would fold (a clear corner, or one turning inward,
/// left inside a side), None when it would not or the corners were given.
fn folds(face: &Face, an: &Analysis, corners: Option<&[usize]>) -> Option<String> {
    let Ok(sides) = &an.host else {
        return None;
    };
    if corners.is_some() {
        return None;
    }
    // the sides in the loop's own direction (Q and R run against it)
    let (cs, chains): (Vec<usize>, Vec<Chain>) = match sides {
        Sides::Four {
            corners,
            p,
            q,
            r,
            s,
        } => (
            corners.to_vec(),
            vec![p.clone(), s.clone(), q.reversed(), r.reversed()],
        ),
        Sides::Three { corners, sides } => (corners.to_vec(), sides.to_vec()),
    };
    let angles = &an.angles;
    let nv = angles.len();
    // of five vertices or more, four real corners would have been found: a map on a smooth
    // one puts two of its sides in line at a corner quad (the bottom of a pan whose corner
    // arcs are too short for an O-grid: 8 % failing, where the fill has 0.8 %)
    if nv >= 5 && cs.len() == 4 {
        if let Some(&v) = cs.iter().find(|&&v| angles[v] > SMOOTH_CORNER_DEG) {
            return Some(format!(
                "no four real corners (vertex {v} at {:.0}°), cannot be mapped",
                angles[v]
            ));
        }
    }
    let inside: Vec<usize> = (0..nv).filter(|v| !cs.contains(v)).collect();
    if let Some(&v) = inside.iter().find(|&&v| angles[v] < CLEAR_DEG) {
        return Some(format!(
            "{} clear corners (vertex {v} at {:.0}°), cannot be mapped",
            cs.len() + inside.iter().filter(|&&v| angles[v] < CLEAR_DEG).count(),
            angles[v]
        ));
    }
    if let Some(&v) = inside.iter().find(|&&v| angles[v] > CONCAVE_DEG) {
        return Some(format!(
            "a concave corner (vertex {v} at {:.0}°), cannot be mapped",
            angles[v]
        ));
    }
    for (k, c) in chains.iter().enumerate() {
        let turn = inward_turn(face, c);
        if turn > CONCAVE_TURN_DEG.to_radians() {
            return Some(format!(
                "side {} turns inward by {:.0}° in a quarter of its length (a concave corner), cannot be mapped",
                k + 1,
                turn.to_degrees()
            ));
        }
    }
    None
}

/// How many times the file's stated tolerance an edge may lie off its surface: exporters
/// write edges a little beyond their own figure (the boundary is then meshed on the surface,
/// its nodes projected, as OpenCASCADE's ShapeFix projects such edges).
pub const FILE_GAPS: f64 = 10.0;

/// The largest distance between a face's boundary and its surface that is mapped: a
/// thousandth of the face, or [`FILE_GAPS`] times the file's tolerance when that is more, but
/// never a twentieth of the face (files state up to 1 mm, on faces of 1 mm).
pub fn gap_tolerance(size: f64, file_tolerance: f64) -> f64 {
    (1e-3 * size).max((FILE_GAPS * file_tolerance).min(0.05 * size))
}

fn build_sides(
    outer: &SampledLoop,
    angles: &[f64],
    holes: usize,
    (size, dev_tol): (f64, f64),
    corners: Option<&[usize]>,
) -> Result<Sides, String> {
    if holes > 0 {
        return Err(format!(
            "{holes} hole{}, cannot be mapped",
            if holes == 1 { "" } else { "s" }
        ));
    }
    if !outer.closes {
        return Err(
            "the outer loop winds around the periodic surface without a seam, cannot be mapped"
                .into(),
        );
    }
    if outer.area.abs()
        <= 1e-12
            * (1.0
                + outer
                    .pts
                    .iter()
                    .map(|p| p.uv.length_squared())
                    .fold(0.0, f64::max))
        || size <= 0.0
    {
        return Err("degenerate face (zero area), cannot be mapped".into());
    }
    if outer.max_deviation > dev_tol {
        return Err(format!(
            "its boundary is {:.3e} away from its surface (tolerance {:.1e}), cannot be mapped",
            outer.max_deviation, dev_tol
        ));
    }
    let nv = angles.len();
    let cs: Vec<usize> = match corners {
        Some(c) => {
            if c.len() != 4 && c.len() != 3 {
                return Err(format!(
                    "corners takes 3 or 4 vertex indices, got {}",
                    c.len()
                ));
            }
            if let Some(&bad) = c.iter().find(|&&k| k >= nv) {
                return Err(format!(
                    "corners: vertex {bad} does not exist (the outer loop has {nv} vertices, 0..{})",
                    nv.saturating_sub(1)
                ));
            }
            let mut c = c.to_vec();
            c.sort_unstable();
            c.dedup();
            if c.len() < 3 {
                return Err("corners names the same vertex twice".into());
            }
            c
        }
        None => pick_corners(angles)?,
    };
    let mut cs = cs;
    if cs.len() == 4 {
        // P/Q is the longer pair of opposite sides, so counts read (along, across)
        let l = |a: usize, b: usize| outer.chain(cs[a], cs[b % 4]).length();
        if l(1, 2) + l(3, 4) > (l(0, 1) + l(2, 3)) * (1.0 + 1e-9) {
            cs.rotate_left(1);
        }
    }
    let chain = |a: usize, b: usize| outer.chain(cs[a], cs[b % cs.len()]);
    for k in 0..cs.len() {
        if chain(k, k + 1).length() <= 1e-9 * size {
            return Err("a side has zero length (degenerate face), cannot be mapped".into());
        }
    }
    if cs.len() == 4 {
        Ok(Sides::Four {
            corners: [cs[0], cs[1], cs[2], cs[3]],
            p: chain(0, 1),
            s: chain(1, 2),
            q: chain(2, 3).reversed(),
            r: chain(3, 4).reversed(),
        })
    } else {
        Ok(Sides::Three {
            corners: [cs[0], cs[1], cs[2]],
            sides: [chain(0, 1), chain(1, 2), chain(2, 3)],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_right_angles_pick_all() {
        assert_eq!(
            pick_corners(&[90.0, 90.0, 90.0, 90.0]).unwrap(),
            vec![0, 1, 2, 3]
        );
    }

    #[test]
    fn nearly_straight_vertices_join_sides() {
        let a = [90.0, 172.0, 90.0, 90.0, 175.0, 90.0];
        assert_eq!(pick_corners(&a).unwrap(), vec![0, 2, 3, 5]);
    }

    #[test]
    fn three_clear_corners_make_a_triangle() {
        assert_eq!(pick_corners(&[60.0, 60.0, 60.0]).unwrap(), vec![0, 1, 2]);
        assert_eq!(
            pick_corners(&[60.0, 180.0, 60.0, 60.0]).unwrap(),
            vec![0, 2, 3]
        );
    }

    #[test]
    fn a_lone_vertex_is_not_mappable() {
        assert!(pick_corners(&[180.0]).is_err());
        assert!(pick_corners(&[180.0, 180.0]).is_err());
    }
}
