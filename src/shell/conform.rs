//! What makes a shell's faces meet node for node beyond the plan (docs/method.md, "Faces
//! that cannot be mapped", "In a shell"): a face to fill gets an even loop from a
//! neighbour's chain, faces the plan could not count are filled to their neighbours' nodes
//! where they do not fit them, and nodes beside another face's vertex node move onto it.

use super::{guarded, plan, FaceResult};
use crate::error::Error;
use crate::face::fill;
use crate::geometry::model::Face;
use crate::mesh::QuadMesh;
use crate::options::{Fallback, MeshOptions};
use crate::report::FaceReport;
use crate::tfi::counts::fill_size;
use glam::DVec3;

/// A face the shell plan could not count with its neighbours (3-sided: the tri-primitive
/// split takes counts of its own; a side shared only in part, [`plan::PARTIAL_SIDE`]) whose
/// mesh does not have its meshed neighbours' nodes along their shared edges is filled
/// instead, to their nodes. The larger of such faces are checked first and, where they fit,
/// kept for the smaller to fit: a corner blend that is a triangle had 2 elements along a side
/// whose neighbour had 3, a crack.
pub(super) fn refill_misfits(
    faces: &[&Face],
    results: &mut [FaceResult],
    opts: &MeshOptions,
) -> Misfits {
    use crate::report::FaceLayout;
    let mut kept = Misfits::default();
    if opts.fallback == Fallback::None || faces.len() < 2 {
        return kept;
    }
    let unplanned = |r: &FaceResult| {
        matches!(r, Ok((_, rep)) if rep.layout == Some(FaceLayout::TriSplit)
            || rep.warnings.iter().any(|w| w.starts_with(plan::PARTIAL_SIDE)))
    };
    let mut todo: Vec<usize> = (0..faces.len())
        .filter(|&k| unplanned(&results[k]))
        .collect();
    if todo.is_empty() {
        return kept;
    }
    let mut fixed: Vec<[DVec3; 2]> = vec![];
    for (k, r) in results.iter().enumerate() {
        if let (Ok((m, _)), false) = (r, todo.contains(&k)) {
            fixed.extend(m.boundary_segments());
        }
    }
    let quads = |r: &FaceResult| r.as_ref().map_or(0, |(m, _)| m.quads.len());
    todo.sort_by_key(|&k| std::cmp::Reverse(quads(&results[k])));
    for k in todo {
        let Ok((m, _)) = &results[k] else { continue };
        let Ok(size) = fill_size(opts, faces[k]) else {
            continue;
        };
        // a face that cannot be checked (a panic inside is that face's) is kept as it is
        let fits = guarded(faces[k], || {
            Ok(fill::fits_neighbours(faces[k], m, &fixed, size))
        });
        if fits.unwrap_or(true) {
            fixed.extend(m.boundary_segments());
        } else {
            let own = std::mem::replace(
                &mut results[k],
                Err(Error::Unmappable {
                    face: faces[k].label(),
                    what: "its neighbours' nodes do not fit its own counts (3-sided, or a side shared in part)".into(),
                }),
            );
            if let Ok(own) = own {
                kept.insert(k, own);
            }
        }
    }
    kept
}

/// The meshes of the faces [`refill_misfits`] sent to the fill, by face: a face the fill
/// cannot mesh keeps its own (not conforming there, as its warning says).
pub(super) type Misfits = std::collections::HashMap<usize, (QuadMesh, FaceReport)>;

/// Times the shell is planned again for a filled face's odd loop.
pub(super) const PARITY_ROUNDS: usize = 6;

/// For the first loop of a face to fill that its mapped neighbours close with an odd count, or
/// with fewer segments than a fill needs (no all-quad fill can mesh it), a chain count that
/// much more: a neighbour's side along one of the loop's edges, as
/// `MeshOptions::chain_counts` names it (a side's middle point), and the count its pair had
/// plus what the loop lacks. None when every such loop is fine or has no such side left.
pub(super) fn parity_bump(
    faces: &[&Face],
    results: &[FaceResult],
    opts: &MeshOptions,
) -> Option<(DVec3, usize)> {
    use crate::tfi::sides::{analyse, Sides};
    if opts.fallback != Fallback::Quad || faces.len() < 2 {
        return None;
    }
    let to_fill: Vec<usize> = (0..faces.len())
        .filter(|&k| matches!(results[k], Err(Error::Unmappable { .. })))
        .collect();
    if to_fill.is_empty() {
        return None;
    }
    // the mapped faces' boundary segments, with the face each is of
    let mut segments: Vec<(usize, [DVec3; 2])> = vec![];
    for (k, r) in results.iter().enumerate() {
        if let Ok((m, _)) = r {
            segments.extend(m.boundary_segments().into_iter().map(|s| (k, s)));
        }
    }
    // and the fills before each face to fill, as they will be made (in face order)
    let mut fixed: Vec<[DVec3; 2]> = segments.iter().map(|s| s.1).collect();
    let scale = faces
        .iter()
        .flat_map(|f| f.vertices.iter())
        .fold(0.0f64, |a, p| a.max(p.length()))
        .max(1.0);
    let taken = |p: DVec3| {
        opts.chain_counts
            .iter()
            .any(|c| c.0.distance(p) <= 1e-9 * scale)
    };
    for k in to_fill {
        let Ok(size) = fill_size(opts, faces[k]) else {
            continue;
        };
        let odd = guarded(faces[k], || Ok(fill::short_loops(faces[k], &fixed, size)));
        for (lp, more) in odd.unwrap_or_default() {
            for m in lp {
                // the mapped face whose boundary passes nearest the edge's middle
                let near = segments
                    .iter()
                    .min_by(|a, b| seg_distance(m, a.1).total_cmp(&seg_distance(m, b.1)));
                let Some(&(j, _)) = near else { continue };
                let Ok((_, rep)) = &results[j] else { continue };
                let an = analyse(faces[j], opts.corners.as_deref());
                let Ok(Sides::Four { p, q, r, s, .. }) = &an.sides else {
                    continue;
                };
                let sides = [p, q, r, s];
                let on = (0..4).min_by(|&a, &b| {
                    let d = |i: usize| {
                        sides[i]
                            .point_at(sides[i].nearest_fraction(m))
                            .p
                            .distance(m)
                    };
                    d(a).total_cmp(&d(b))
                });
                let Some(pair) = on.map(|i| i / 2) else {
                    continue;
                };
                let mid = sides[2 * pair].point_at(0.5).p;
                if taken(mid) || rep.counts.len() != 2 {
                    continue;
                }
                return Some((mid, rep.counts[pair] + more));
            }
        }
        let made = guarded(faces[k], || {
            Ok(fill::boundary_segments(faces[k], &fixed, size))
        });
        fixed.extend(made.ok().flatten().unwrap_or_default());
    }
    None
}

/// Distance from `p` to the segment `s`.
fn seg_distance(p: DVec3, s: [DVec3; 2]) -> f64 {
    let d = s[1] - s[0];
    let t = ((p - s[0]).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
    p.distance(s[0] + t * d)
}
/// A face's boundary node within `close` of a CAD vertex that another face has a node on,
/// where its own face has none, moves onto the vertex. Two pieces' ends of one chain within
/// the sliver distance are one node ([`crate::tfi::seeding::merge_with_solo`]), at one face's
/// vertex; the other face's node sat beside its own vertex, 0.03 mm off at size 5 (a crack).
pub(super) fn snap_to_vertices(mesh: &mut QuadMesh, faces: &[&Face], close: f64) {
    use rustc_hash::FxHashMap;
    let tol = 1e-3 * close;
    let cell = |p: DVec3| (p / close).floor().as_ivec3();
    let boundary = mesh.on_boundary();
    let mut grid: FxHashMap<glam::IVec3, Vec<usize>> = FxHashMap::default();
    for (i, &p) in mesh.nodes.iter().enumerate().filter(|&(i, _)| boundary[i]) {
        grid.entry(cell(p)).or_default().push(i);
    }
    let block_of: Vec<usize> = {
        let mut out = vec![usize::MAX; mesh.nodes.len()];
        for (b, blk) in mesh.blocks.iter().enumerate() {
            out[blk.nodes.clone()].fill(b);
        }
        out
    };
    let mut vertices: Vec<DVec3> = faces
        .iter()
        .flat_map(|f| f.vertices.iter().copied())
        .collect();
    vertices.sort_by(|a, b| {
        a.to_array()
            .partial_cmp(&b.to_array())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    vertices.dedup_by(|a, b| a.distance(*b) <= tol);
    let mut by_cell: FxHashMap<glam::IVec3, Vec<DVec3>> = FxHashMap::default();
    for &v in &vertices {
        by_cell.entry(cell(v)).or_default().push(v);
    }
    let around = |c: glam::IVec3| {
        (-1..=1).flat_map(move |dx| {
            (-1..=1).flat_map(move |dy| (-1..=1).map(move |dz| c + glam::IVec3::new(dx, dy, dz)))
        })
    };
    let at_vertex = |p: DVec3| {
        around(cell(p))
            .filter_map(|c| by_cell.get(&c))
            .any(|vs| vs.iter().any(|v| v.distance(p) <= tol))
    };
    let mut moves = vec![];
    for &v in &vertices {
        let near: Vec<usize> = around(cell(v))
            .filter_map(|c| grid.get(&c))
            .flatten()
            .copied()
            .filter(|&i| mesh.nodes[i].distance(v) <= close)
            .collect();
        let on: Vec<usize> = near
            .iter()
            .copied()
            .filter(|&i| mesh.nodes[i].distance(v) <= tol)
            .collect();
        if on.is_empty() {
            continue;
        }
        // a face's nearest node only: two of one face moved onto the vertex would collapse
        // the element edge between them
        let nearest = |i: usize| {
            near.iter()
                .filter(|&&j| block_of[j] == block_of[i])
                .all(|&j| mesh.nodes[j].distance(v) >= mesh.nodes[i].distance(v))
        };
        for &i in &near {
            let p = mesh.nodes[i];
            let own = on.iter().any(|&j| block_of[j] == block_of[i]);
            if p.distance(v) > tol && !own && !at_vertex(p) && nearest(i) {
                moves.push((i, v));
            }
        }
    }
    for (i, v) in moves {
        mesh.nodes[i] = v;
    }
}
