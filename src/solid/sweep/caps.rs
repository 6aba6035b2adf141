//! Which two faces of a solid a sweep runs between (docs/method.md, "Sweeps"): the caps. Every
//! other face must be a linking face, 4-sided without a hole; whether the linking faces really
//! run from one cap to the other is told by their meshes ([`super::columns`]).

use crate::blocks::shared_edge_pairs;
use crate::cad::welds::Weld;
use crate::geometry::model::Face;
use crate::geometry::param::sample_loops;
use crate::shell::assign_welds;
use crate::tfi::sides::{analyse, Sides};
use glam::DVec3;

/// Pairs of caps tried, nearest in area first, when the faces leave a choice.
const MOST_PAIRS: usize = 16;

/// A sweep's source and target, indices into the solid's faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Caps {
    pub source: usize,
    pub target: usize,
}

/// Why `face` cannot be a linking face (None when it can: 4-sided, no hole).
pub fn not_linking(face: &Face) -> Option<String> {
    let an = analyse(face, None);
    if an.holes > 0 {
        return Some(format!("{} has {} hole(s)", face.label(), an.holes));
    }
    match &an.sides {
        Ok(Sides::Four { .. }) => None,
        Ok(Sides::Three { .. }) => Some(format!("{} has 3 corners, not 4", face.label())),
        Err(e) => Some(format!("{}: {e}", face.label())),
    }
}

/// The area of a face's outer loop, by its samples (Newell): enough to tell congruent caps.
fn loop_area(face: &Face) -> f64 {
    let loops = sample_loops(face);
    let Some(lp) = loops
        .iter()
        .max_by(|a, b| a.area.abs().total_cmp(&b.area.abs()))
    else {
        return 0.0;
    };
    let n = lp.pts.len();
    let c = lp.pts.iter().map(|b| b.p).sum::<glam::DVec3>() / n.max(1) as f64;
    (0..n)
        .map(|k| (lp.pts[k].p - c).cross(lp.pts[(k + 1) % n].p - c))
        .sum::<glam::DVec3>()
        .length()
        * 0.5
}

/// Whether `faces` are a closed shell: every edge used by its face's loops another face's
/// too (`paired`: face and edge), or a seam of its own face (used twice).
fn closed(
    faces: &[&Face],
    paired: &std::collections::HashSet<(usize, usize)>,
) -> std::result::Result<(), String> {
    for (k, f) in faces.iter().enumerate() {
        let used: Vec<usize> = f.loops.iter().flatten().map(|le| le.edge).collect();
        let open = used
            .iter()
            .find(|&&e| !paired.contains(&(k, e)) && used.iter().filter(|&&x| x == e).count() < 2);
        if let Some(e) = open {
            return Err(format!(
                "no sweep: its faces are no closed shell ({} has edge {e} on no other face)",
                f.label()
            ));
        }
    }
    Ok(())
}

/// The caps of a sweep through `faces`, or why there are none. `source` (a face index of the
/// file, as `inspect` prints it) fixes the source. Otherwise the faces that cannot be linking
/// faces are the caps; where that leaves a choice, the target is the face sharing no edge with
/// the source whose area is nearest the source's. The cap with more points on it is the source
/// (the target's nodes are the source's carried across: a point there is not on a node).
pub fn choose_caps(
    faces: &[&Face],
    points: &[Weld],
    source: Option<usize>,
) -> std::result::Result<Caps, String> {
    let n = faces.len();
    if n < 3 {
        return Err(format!(
            "has {n} faces; a sweep needs two caps and a linking face"
        ));
    }
    let why: Vec<Option<String>> = {
        use rayon::prelude::*;
        faces.par_iter().map(|f| not_linking(f)).collect()
    };
    let mut touch = vec![vec![false; n]; n];
    let mut paired: std::collections::HashSet<(usize, usize)> = Default::default();
    for ((a, ea), (b, eb)) in shared_edge_pairs(faces) {
        touch[a][b] = true;
        touch[b][a] = true;
        paired.extend([(a, ea), (b, eb)]);
    }
    closed(faces, &paired)?;
    let caps: Vec<usize> = (0..n).filter(|&k| why[k].is_some()).collect();
    // every other face must be a linking face
    let viable = |s: usize, t: usize| {
        s != t && !touch[s][t] && (0..n).all(|k| k == s || k == t || why[k].is_none())
    };
    let fixed = match source {
        Some(id) => Some(
            faces
                .iter()
                .position(|f| f.index == id)
                .ok_or_else(|| format!("--source {id} is not one of its faces"))?,
        ),
        None => None,
    };
    let pairs: Vec<(usize, usize)> = match (fixed, caps.as_slice()) {
        (_, [a, b, c, ..]) => {
            let list = [a, b, c].map(|&k| why[k].clone().unwrap_or_default());
            return Err(format!(
                "no sweep: {} faces cannot be linking faces (a sweep has two caps): {}",
                caps.len(),
                list.join("; ")
            ));
        }
        (Some(s), _) => (0..n).filter(|&t| viable(s, t)).map(|t| (s, t)).collect(),
        (None, [a, b]) => vec![(*a, *b)],
        (None, [a]) => (0..n).filter(|&t| viable(*a, t)).map(|t| (*a, t)).collect(),
        (None, []) => (0..n)
            .flat_map(|s| (s + 1..n).map(move |t| (s, t)))
            .filter(|&(s, t)| viable(s, t))
            .collect(),
    };
    let area: Vec<f64> = faces.iter().map(|f| loop_area(f)).collect();
    let misfit =
        |&(s, t): &(usize, usize)| (area[s] - area[t]).abs() / area[s].max(area[t]).max(1e-300);
    let mut pairs = pairs;
    pairs.sort_by(|a, b| misfit(a).total_cmp(&misfit(b)));
    // the walls must run in rows from the one cap to the other: the first pair whose do
    let found = pairs.iter().take(MOST_PAIRS).copied().find(|&(s, t)| {
        rows(
            faces,
            Caps {
                source: s,
                target: t,
            },
        )
        .is_some()
    });
    let Some((s, t)) = found else {
        return Err(match (fixed, caps.as_slice()) {
            (None, [a, b]) if touch[*a][*b] => format!(
                "no sweep: its caps {} and {} share an edge",
                faces[*a].label(),
                faces[*b].label()
            ),
            (Some(s), _) => format!(
                "no sweep from {}: no face opposite it with the others 4-sided and in rows between",
                faces[s].label()
            ),
            (None, [a, b]) => format!(
                "no sweep: its walls do not run in rows of 4-sided faces from {} to {}",
                faces[*a].label(),
                faces[*b].label()
            ),
            _ => "no sweep: no two faces with every other face 4-sided and in rows between them"
                .into(),
        });
    };
    if fixed.is_some() || points.is_empty() {
        return Ok(Caps {
            source: s,
            target: t,
        });
    }
    let per = assign_welds(faces, points);
    Ok(if per[t].len() > per[s].len() {
        Caps {
            source: t,
            target: s,
        }
    } else {
        Caps {
            source: s,
            target: t,
        }
    })
}

/// The linking faces' sides along the sweep, row by row: the faces with a side on the source
/// are the first row, those with a side on the first row's far sides the next, and so on to
/// the target. Each side by its middle and its end nearer the source; each row's one chain for
/// the shell plan, so that every wall has the same layers, and a point on one wall puts a
/// layer through all. None when the rows leave a linking face out or do not end on the
/// target.
pub fn rows(faces: &[&Face], caps: Caps) -> Option<Vec<Vec<[DVec3; 2]>>> {
    use crate::tfi::sides::{analyse, Sides};
    let mut ring: Vec<DVec3> = sample_loops(faces[caps.source])
        .iter()
        .flat_map(|l| l.pts.iter().map(|b| b.p))
        .collect();
    let scale = ring.iter().fold(0.0f64, |a, p| a.max(p.length())).max(1.0);
    let tol = 1e-6 * scale;
    let sides: Vec<Option<[crate::geometry::param::Chain; 4]>> = faces
        .iter()
        .enumerate()
        .map(|(k, f)| {
            if k == caps.source || k == caps.target {
                return None;
            }
            match analyse(f, None).sides {
                Ok(Sides::Four { p, q, r, s, .. }) => Some([p, q, r, s]),
                _ => None,
            }
        })
        .collect();
    let mut done = vec![false; faces.len()];
    let mut rows = vec![];
    let mut last: Vec<DVec3> = vec![];
    for _ in 0..faces.len() {
        let on = |pts: &[DVec3], p: DVec3| pts.iter().any(|q| q.distance(p) <= tol);
        let mut row = vec![];
        let mut next: Vec<DVec3> = vec![];
        let mut tops: Vec<DVec3> = vec![];
        for (k, four) in sides.iter().enumerate() {
            let Some(four) = four else { continue };
            if done[k] {
                continue;
            }
            let ends = |c: &crate::geometry::param::Chain| (c.point_at(0.0).p, c.point_at(1.0).p);
            let Some(bottom) = (0..4).find(|&i| {
                let (a, b) = ends(&four[i]);
                on(&ring, a) && on(&ring, b)
            }) else {
                continue;
            };
            done[k] = true;
            let top = bottom ^ 1;
            next.extend(four[top].pts.iter().map(|b| b.p));
            tops.extend([four[top].point_at(0.0).p, four[top].point_at(1.0).p]);
            for c in &four[if bottom < 2 { 2..4 } else { 0..2 }] {
                let (a, b) = ends(c);
                let from = if on(&ring, a) { a } else { b };
                row.push([c.point_at(0.5).p, from]);
            }
        }
        if row.is_empty() {
            break;
        }
        rows.push(row);
        ring = next;
        last = tops;
    }
    let target: Vec<DVec3> = sample_loops(faces[caps.target])
        .iter()
        .flat_map(|l| l.pts.iter().map(|b| b.p))
        .collect();
    let linked = (0..faces.len()).all(|k| k == caps.source || k == caps.target || done[k]);
    let ends_on_target = !last.is_empty()
        && last
            .iter()
            .all(|p| target.iter().any(|q| q.distance(*p) <= tol));
    (linked && ends_on_target).then_some(rows)
}
