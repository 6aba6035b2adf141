//! Welds to faces: each weld goes to the face it projects onto (inside the outer loop) with
//! the smallest offset; a weld on none goes to the face whose boundary it is nearest to,
//! which then reports it.

use crate::cad::welds::Weld;
use crate::geometry::geom::project;
use crate::geometry::model::Face;
use crate::geometry::param::inside_polygon;
use crate::mesh::WeldNode;
use glam::{DVec2, DVec3};

/// A face's outer loop in (u,v) and in 3D, sampled once for locating many welds.
struct Outline {
    uv: Vec<DVec2>,
    xyz: Vec<DVec3>,
}

impl Outline {
    fn of(face: &Face) -> Option<Outline> {
        let lp = crate::geometry::param::sample_loops(face)
            .into_iter()
            .max_by(|a, b| a.area.abs().total_cmp(&b.area.abs()))?;
        Some(Outline {
            uv: lp.pts.iter().map(|b| b.uv).collect(),
            xyz: lp.pts.iter().map(|b| b.p).collect(),
        })
    }

    /// Distance from `p` to the face: its projection onto the surface if that falls inside the
    /// outer loop in (u,v), else None.
    fn offset(&self, face: &Face, p: DVec3) -> Option<f64> {
        let poly = &self.uv;
        let surf = face.surface.as_ref();
        // seed from the boundary samples and the inside of the loop's (u,v) box
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for q in poly {
            lo = lo.min(*q);
            hi = hi.max(*q);
        }
        let n = 12;
        let seed = (0..=n)
            .flat_map(|i| (0..=n).map(move |j| (i, j)))
            .map(|(i, j)| lo + (hi - lo) * DVec2::new(i as f64 / n as f64, j as f64 / n as f64))
            .filter(|uv| inside_polygon(poly, *uv))
            .chain(poly.iter().copied())
            .min_by(|a, b| {
                surf.eval(*a)
                    .distance_squared(p)
                    .total_cmp(&surf.eval(*b).distance_squared(p))
            })?;
        let pr = project(surf, p, seed);
        let uv = crate::geometry::param::unwrap_near(surf, pr.uv, seed);
        inside_polygon(poly, uv).then_some(pr.distance)
    }
}

/// The face `p` projects onto inside its outer loop with the smallest offset, and the offset.
fn nearest_inside(faces: &[&Face], outlines: &[Option<Outline>], p: DVec3) -> Option<(usize, f64)> {
    faces
        .iter()
        .zip(outlines)
        .enumerate()
        .filter_map(|(k, (f, o))| o.as_ref()?.offset(f, p).map(|d| (k, d)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// Give each weld to the face it projects onto (inside) with the smallest offset; a weld on
/// none goes to the face whose boundary it is nearest to, which then reports it. Each face's
/// outline is sampled once, however many welds there are.
pub fn assign_welds(faces: &[&Face], welds: &[Weld]) -> Vec<Vec<Weld>> {
    let mut out = vec![Vec::new(); faces.len()];
    if faces.len() == 1 {
        out[0] = welds.to_vec();
        return out;
    }
    if welds.is_empty() {
        return out;
    }
    let outlines: Vec<Option<Outline>> = {
        use rayon::prelude::*;
        faces.par_iter().map(|f| Outline::of(f)).collect()
    };
    for w in welds {
        let inside = nearest_inside(faces, &outlines, w.point);
        let nearest = || {
            outlines
                .iter()
                .enumerate()
                .filter_map(|(k, o)| {
                    let d = o
                        .as_ref()?
                        .xyz
                        .iter()
                        .map(|q| q.distance(w.point))
                        .fold(f64::INFINITY, f64::min);
                    Some((k, d))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
        };
        if let Some((k, _)) = inside.or_else(nearest) {
            out[k].push(w.clone());
        }
    }
    out
}

/// The welds of `welds` that lie on the faces `keep` picks among `faces` (each weld to its face
/// as [`assign_welds`] decides over all of them), and how many lie on the others.
pub fn welds_on_selected(
    faces: &[&Face],
    welds: &[Weld],
    keep: impl Fn(&Face) -> bool,
) -> (Vec<Weld>, usize) {
    let per_face = assign_welds(faces, welds);
    let mut kept = vec![];
    for (f, fw) in faces.iter().zip(per_face) {
        if keep(f) {
            kept.extend(fw);
        }
    }
    let left = welds.len() - kept.len();
    (kept, left)
}

/// Each weld's nearest node of `nodes` (a plain mesh honours no weld), with the weld's
/// projection onto the face [`assign_welds`] gives it.
pub fn nearest_nodes(faces: &[&Face], points: &[Weld], nodes: &[DVec3]) -> Vec<WeldNode> {
    let mut out = vec![];
    for (f, pts) in faces.iter().zip(assign_welds(faces, points)) {
        let surf = f.surface.as_ref();
        for w in pts {
            let hint = surf.global_nearest(w.point).unwrap_or_default();
            let at = project(surf, w.point, hint).point;
            let node = (0..nodes.len())
                .min_by(|&a, &b| nodes[a].distance(at).total_cmp(&nodes[b].distance(at)));
            if let Some(node) = node {
                out.push(WeldNode {
                    id: w.id.clone(),
                    node,
                    position: at,
                });
            }
        }
    }
    out
}

/// Each weld's distance to `faces`: the smallest offset of a projection inside a face's
/// outer loop, None when it projects inside none.
pub fn weld_offsets(faces: &[&Face], welds: &[Weld]) -> Vec<Option<f64>> {
    use rayon::prelude::*;
    let outlines: Vec<Option<Outline>> = faces.par_iter().map(|f| Outline::of(f)).collect();
    welds
        .par_iter()
        .map(|w| nearest_inside(faces, &outlines, w.point).map(|(_, d)| d))
        .collect()
}
