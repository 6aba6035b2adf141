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
/// the nodes: smallest and largest.
pub(super) fn to_mid(
    mesh: &mut QuadMesh,
    faces: &[&Face],
    looks: &[Look],
    sheet: &Sheet,
) -> [f64; 2] {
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
    let moves: Vec<(DVec3, f64)> = {
        use rayon::prelude::*;
        (0..n)
            .into_par_iter()
            .map(|i| {
                let p = mesh.nodes[i];
                let normals: Vec<(usize, DVec3)> = on[i]
                    .iter()
                    .map(|&k| (k, normal_at(faces[k], &looks[k], p, mesh, i)))
                    .collect();
                let t = normals
                    .iter()
                    .filter_map(|&(k, nk)| {
                        let cands = sheet.opposite[k].iter().copied();
                        opposite_of(looks, cands, p, nk, reach, pad).map(|x| x.0)
                    })
                    .fold(f64::INFINITY, f64::min);
                let t = if t.is_finite() { t } else { t_mean };
                let dirs: Vec<DVec3> = normals.iter().map(|x| x.1).collect();
                (inward(&dirs, 0.5 * t), t)
            })
            .collect()
    };
    let mut range = [f64::INFINITY, 0.0f64];
    for (i, &(o, t)) in moves.iter().enumerate() {
        mesh.nodes[i] += o;
        range = [range[0].min(t), range[1].max(t)];
    }
    for w in &mut mesh.welds {
        w.position += moves[w.node].0;
    }
    mesh.quality.clear();
    mesh.distortion.clear();
    range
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
    match distinct.as_slice() {
        [] => DVec3::ZERO,
        [n] => -h * *n,
        [a, b] => -h * (*a + *b) / (1.0 + a.dot(*b)).max(1e-3),
        [a, b, c, ..] => {
            let m = DMat3::from_cols(*a, *b, *c).transpose();
            if m.determinant().abs() < 1e-6 {
                -h * (*a + *b) / (1.0 + a.dot(*b)).max(1e-3)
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
