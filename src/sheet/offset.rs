//! A skin's mesh moved onto the mid-surface: each node half the local thickness inward
//! (docs/method.md, "Sheet solids"). For offset skins this is exact: the mid-surface of two
//! surfaces t apart is either one offset by t/2, and the normals are the same.

use super::recognise::{opposite_of, outward, Look, Sheet};
use crate::geometry::geom::project;
use crate::geometry::model::Face;
use crate::mesh::QuadMesh;
use glam::{DMat3, DVec3};
use std::collections::HashMap;

/// Normals this close (cosine) are one: the skin is smooth there.
const SAME: f64 = 0.9994;

/// Move the nodes of `mesh` (a skin of `sheet`, meshed from `faces`' faces, which `looks`
/// are) half the local thickness inward, welds with them. Returns the thickness measured at
/// each node.
pub(super) fn to_mid(
    mesh: &mut QuadMesh,
    faces: &[&Face],
    looks: &[Look],
    sheet: &Sheet,
) -> Vec<f64> {
    let by_index: HashMap<usize, usize> = faces
        .iter()
        .enumerate()
        .map(|(k, f)| (f.index, k))
        .collect();
    // the faces each node is on (their index into `faces`)
    let n = mesh.nodes.len();
    let mut on: Vec<Vec<usize>> = vec![vec![]; n];
    for b in &mesh.blocks {
        let Some(&k) = by_index.get(&b.face) else {
            continue;
        };
        let corners = mesh.quads[b.quads.clone()]
            .iter()
            .flatten()
            .chain(mesh.tris[b.tris.clone()].iter().flatten());
        for &i in corners {
            if !on[i].contains(&k) {
                on[i].push(k);
            }
        }
    }
    let [_, t_mean, t_max] = sheet.thickness;
    let reach = 2.0 * t_max;
    let pad = 1e-9 * (1.0 + t_max);
    // each node's normals and the thickness across from it (none where the opposite's foot
    // falls outside its trim, as it may at the sheet's edge)
    // in runs of consecutive nodes (a block's rows), each search starting from the foot the
    // node before found on that face
    let measured: Vec<(Vec<DVec3>, f64)> = {
        use rayon::prelude::*;
        let idx: Vec<usize> = (0..n).collect();
        idx.par_chunks(256)
            .flat_map_iter(|run| {
                let mut hints = vec![None; looks.len()];
                run.iter()
                    .map(|&i| {
                        let p = mesh.nodes[i];
                        let normals: Vec<(usize, DVec3)> = on[i]
                            .iter()
                            .map(|&k| (k, normal_at(faces[k], &looks[k], p, mesh, i)))
                            .collect();
                        let t = normals
                            .iter()
                            .filter_map(|&(k, nk)| {
                                let cands = sheet.opposite[k].iter().copied();
                                let h = Some(hints.as_mut_slice());
                                opposite_of(looks, cands, (p, nk), reach, pad, h).map(|x| x.0)
                            })
                            .fold(f64::NAN, f64::min);
                        (normals.into_iter().map(|x| x.1).collect(), t)
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let ts = filled(mesh, measured.iter().map(|m| m.1).collect(), t_mean);
    let mut moves: Vec<DVec3> = measured
        .iter()
        .zip(&ts)
        .map(|((dirs, _), &t)| inward(dirs, 0.5 * t))
        .collect();
    along_strips(mesh, looks, sheet, &mut moves);
    for (node, o) in mesh.nodes.iter_mut().zip(&moves) {
        *node += *o;
    }
    for w in &mut mesh.welds {
        w.position += moves[w.node];
    }
    mesh.quality.clear();
    mesh.distortion.clear();
    ts
}

/// A node on the skin's free boundary, where it meets a strip, moves within that strip: its
/// move is projected back onto the strip's surface. Where the skins are not parallel (a
/// tapered sheet's edge) the skin's normal leans out of the strip, and the node would leave
/// the solid.
fn along_strips(mesh: &QuadMesh, looks: &[Look], sheet: &Sheet, moves: &mut [DVec3]) {
    let tol = 1e-3 * sheet.thickness[0];
    let mut edge: Vec<usize> = mesh.boundary_edges().into_iter().flatten().collect();
    edge.sort_unstable();
    edge.dedup();
    for i in edge {
        let p = mesh.nodes[i];
        for &k in sheet
            .strips
            .iter()
            .filter(|&&k| looks[k].box_meets(p, p, tol))
        {
            let surf = looks[k].face.surface.as_ref();
            let Some(uv) = looks[k].lattice().nearest(surf, p) else {
                continue;
            };
            let q = surf.eval(uv);
            if q.distance(p) > tol {
                continue;
            }
            // what the move takes it off the strip, less what it was off before
            let pr = project(surf, p + moves[i], uv);
            let back = (pr.point - (p + moves[i])) - (q - p);
            if back.length() <= 0.5 * moves[i].length() {
                moves[i] += back;
            }
            break;
        }
    }
}

/// The thickness at every node: a node that measured none takes the mean of its measured
/// neighbours' (along the elements' edges, a ring more at each pass), `mean` where no
/// neighbour within a few rings measured one.
fn filled(mesh: &QuadMesh, mut ts: Vec<f64>, mean: f64) -> Vec<f64> {
    if ts.iter().all(|t| !t.is_nan()) {
        return ts;
    }
    let mut next: Vec<Vec<usize>> = vec![vec![]; ts.len()];
    let rings = mesh
        .quads
        .iter()
        .map(|q| q.as_slice())
        .chain(mesh.tris.iter().map(|t| t.as_slice()));
    for ring in rings {
        for (k, &a) in ring.iter().enumerate() {
            let b = ring[(k + 1) % ring.len()];
            next[a].push(b);
            next[b].push(a);
        }
    }
    for _ in 0..4 {
        let now = ts.clone();
        for (i, t) in ts.iter_mut().enumerate().filter(|x| x.1.is_nan()) {
            let known: Vec<f64> = next[i]
                .iter()
                .map(|&j| now[j])
                .filter(|x| !x.is_nan())
                .collect();
            if !known.is_empty() {
                *t = known.iter().sum::<f64>() / known.len() as f64;
            }
        }
    }
    ts.into_iter()
        .map(|t| if t.is_nan() { mean } else { t })
        .collect()
}

/// The outward normal of `face` at the mesh's node `i` (at `p`): from the node's own (u,v)
/// when that is the face's, else from the face's lattice.
fn normal_at(face: &Face, look: &Look, p: DVec3, mesh: &QuadMesh, i: usize) -> DVec3 {
    let surf = face.surface.as_ref();
    let tol = 1e-7 * (1.0 + p.length()) + 2.0 * face.tolerance;
    let pr = project(surf, p, mesh.uv[i]);
    if pr.distance <= tol {
        return outward(face, pr.uv);
    }
    if let Some((uv, _)) = look.foot(p) {
        return outward(face, uv);
    }
    mesh.normals[i]
}

/// The move that puts a node `h` inside every face it is on: along the normal on a smooth
/// skin, to where the offsets of both faces meet on a crease, of all three at a corner.
fn inward(normals: &[DVec3], h: f64) -> DVec3 {
    let mut distinct: Vec<DVec3> = vec![];
    for &n in normals {
        if !distinct.iter().any(|d| d.dot(n) > SAME) {
            distinct.push(n);
        }
    }
    let crease = |a: DVec3, b: DVec3| -h * (a + b) / (1.0 + a.dot(b)).max(1e-3);
    match distinct.as_slice() {
        [] => DVec3::ZERO,
        [n] => -h * *n,
        [a, b] => crease(*a, *b),
        [a, b, c, ..] => {
            let m = DMat3::from_cols(*a, *b, *c).transpose();
            if m.determinant().abs() < 1e-6 {
                crease(*a, *b)
            } else {
                m.inverse() * DVec3::splat(-h)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::inward;
    use glam::DVec3;

    #[test]
    fn a_crease_moves_to_where_both_offsets_meet() {
        // a 90° crease: h from both planes
        let o = inward(&[DVec3::Z, DVec3::X], 0.5);
        assert!((o.dot(DVec3::Z) + 0.5).abs() < 1e-12 && (o.dot(DVec3::X) + 0.5).abs() < 1e-12);
        // a box corner: h from all three
        let o = inward(&[DVec3::Z, DVec3::X, DVec3::Y], 0.5);
        assert!((o - DVec3::splat(-0.5)).length() < 1e-12);
        // a smooth node: along its normal
        let n = DVec3::new(0.0, 0.6, 0.8);
        assert!((inward(&[n, n * 1.0], 2.0) + 2.0 * n).length() < 1e-12);
    }
}
