//! The welds of a filled face (docs/method.md, "Faces that cannot be mapped"): a weld beside
//! the boundary slides a node of the face's own edge onto its foot, then each weld takes the
//! boundary node beside it or becomes a node of its own.

use super::{Boundary, Node};
use crate::cad::welds::Weld;
use crate::error::Result;
use crate::geometry::geom::{project, FaceSurface};
use crate::geometry::model::Face;
use crate::geometry::param::unwrap_near;
use crate::report::WeldSkips;
use glam::{DVec2, DVec3};

impl Boundary {
    /// A weld within `reach` of the boundary but farther than that from its nodes: the node of
    /// the segment beside it nearer its foot slides along its edge onto the foot, when the edge
    /// is the face's own and the node no loop vertex, and the foot lies between the node's
    /// neighbours (a quarter of the way from either at least). The weld then takes a boundary
    /// node at its foot, as a map's side gives it one, not a node of its own so near the
    /// boundary that the elements between were slivers (corners of 16°).
    pub(super) fn slide_to_welds(&mut self, face: &Face, welds: &[Weld], reach: f64) {
        let surf: &dyn FaceSurface = face.surface.as_ref();
        let mut slid = vec![false; self.nodes.len()];
        for w in welds {
            let near = self
                .nodes
                .iter()
                .map(|n| n.p.distance(w.point))
                .fold(f64::INFINITY, f64::min);
            if near <= reach {
                continue;
            }
            // the nearest boundary segment: (distance, its nodes, the fraction along it)
            let mut best: Option<(f64, usize, usize, f64)> = None;
            for &[i, j] in &self.constraints {
                let (a, b) = (self.nodes[i].p, self.nodes[j].p);
                let d = b - a;
                let t = ((w.point - a).dot(d) / d.length_squared().max(f64::MIN_POSITIVE))
                    .clamp(0.0, 1.0);
                let dist = w.point.distance(a + d * t);
                if best.is_none_or(|b| dist < b.0) {
                    best = Some((dist, i, j, t));
                }
            }
            let Some((dist, i, j, t)) = best else {
                continue;
            };
            let k = if t < 0.5 { i } else { j };
            let (li, e, own) = self.edge_of[k];
            if dist > reach || !own || slid[k] || self.vertices.contains(&k) {
                continue;
            }
            let r = &self.ranges[li];
            let prev = if k == r.start { r.end - 1 } else { k - 1 };
            let next = if k + 1 == r.end { r.start } else { k + 1 };
            let lp = &self.loops[li];
            let ne = lp.vertex_at.len();
            let chain = lp.chain(e, (e + 1) % ne);
            let (uv, p) = chain.exact_at(chain.nearest_fraction(w.point), surf, Some(face));
            let (a, b) = (self.nodes[prev].p, self.nodes[next].p);
            let along = (p - a).dot(b - a) / (b - a).length_squared().max(f64::MIN_POSITIVE);
            if !(0.25..=0.75).contains(&along) || p.distance(w.point) > reach {
                continue;
            }
            self.nodes[k] = Node { uv, p };
            slid[k] = true;
        }
    }
}

/// A weld of the face and its vertex.
pub(in crate::face) struct FillWeld {
    /// Index into the face's welds.
    pub(super) weld: usize,
    /// Its vertex in the nodes.
    pub(super) vertex: usize,
    /// Its position: its boundary node's, or its projection onto the surface.
    pub(super) point: DVec3,
    pub(super) offset: f64,
    /// It took the boundary node beside it (nearer than [`ON_BOUNDARY`] × size).
    pub(super) on_boundary: bool,
}

/// Project each weld; one on a boundary node (within `tol[0]`, or `tol[1]` of the boundary's
/// nodes) takes it, the others are appended to `nodes`.
pub(super) fn place_welds(
    surf: &dyn FaceSurface,
    welds: &[Weld],
    nodes: &mut Vec<Node>,
    [tol, snap]: [f64; 2],
    weld_tol: f64,
    skips: &mut WeldSkips,
) -> Result<Vec<FillWeld>> {
    let boundary = nodes.len();
    let mut placed = vec![];
    for (k, w) in welds.iter().enumerate() {
        let hint = nodes[..boundary]
            .iter()
            .min_by(|a, b| a.p.distance(w.point).total_cmp(&b.p.distance(w.point)))
            .map(|n| n.uv)
            .unwrap_or(DVec2::ZERO);
        let pr = project(surf, w.point, hint);
        if pr.distance > weld_tol {
            skips.bad(w, crate::face::welds::off_surface(pr.distance, weld_tol))?;
            continue;
        }
        let beside = (0..boundary)
            .map(|i| (nodes[i].p.distance(pr.point), i))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .filter(|&(d, _)| d <= snap.max(tol));
        // on a node already (the boundary's, or an earlier weld's), or beside a boundary node:
        // it is the weld's node
        let on = nodes.iter().position(|n| n.p.distance(pr.point) <= tol);
        let vertex = match on.or(beside.map(|(_, i)| i)) {
            Some(i) => i,
            None => {
                nodes.push(Node {
                    uv: unwrap_near(surf, pr.uv, hint),
                    p: pr.point,
                });
                nodes.len() - 1
            }
        };
        let on_boundary = vertex < boundary && nodes[vertex].p.distance(pr.point) > tol;
        let point = if vertex < boundary && !on_boundary {
            nodes[vertex].p
        } else {
            pr.point
        };
        placed.push(FillWeld {
            weld: k,
            vertex,
            point,
            offset: pr.distance,
            on_boundary,
        });
    }
    Ok(placed)
}
