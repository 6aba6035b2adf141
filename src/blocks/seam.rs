//! A seam for a face that goes round a periodic surface with none (docs/method.md, "Seams").
//!
//! OpenCASCADE writes a band of a cylinder as one loop: the two circles joined by a seam edge
//! run up and back down. Other exporters write the two circles as two loops and no seam; the
//! loops then wind round the surface instead of closing in (u,v), and the face is neither a
//! rectangle nor a face with a hole. Here such a face gets the seam OpenCASCADE's ShapeFix would
//! add: a straight line in (u,v) between a vertex of each loop (the pair nearest in the periodic
//! direction, so the grid is not sheared), and one loop of both circles and the seam both ways.

use super::curves::UvPath;
use crate::geometry::model::{Edge, Face, LoopEdge};
use crate::geometry::param::{sample_loops, unwrap_near, SampledLoop};
use glam::DVec2;
use std::sync::Arc;

/// The start vertex of a loop edge, in the face's vertex list.
fn start(face: &Face, le: LoopEdge) -> usize {
    let (a, b) = face.edges[le.edge].vertices;
    if le.forward {
        a
    } else {
        b
    }
}

/// How far a sampled loop goes round in u and in v (unwrapped, so a whole period when it winds).
fn winding(l: &SampledLoop) -> DVec2 {
    let n = l.pts.len();
    let mut w = DVec2::ZERO;
    for k in 0..n {
        let (a, b) = (l.pts[k].uv, l.pts[(k + 1) % n].uv);
        if k + 1 < n {
            w += b - a;
        }
    }
    w
}

/// The face with a seam when it is a band round a periodic surface given as two winding loops
/// and no seam; None for any other face.
pub fn seamed(face: &Face) -> Option<Face> {
    if face.loops.len() != 2 {
        return None;
    }
    let (pu, pv) = face.surface.periods();
    if pu.is_none() && pv.is_none() {
        return None;
    }
    let loops = sample_loops(face);
    if loops.iter().any(|l| l.closes || l.pts.is_empty()) {
        return None;
    }
    // the direction both loops wind round, a whole period each
    let (wa, wb) = (winding(&loops[0]), winding(&loops[1]));
    let dir = [(0usize, pu), (1, pv)].into_iter().find_map(|(d, p)| {
        let p = p?;
        let turns = |w: DVec2| (w[d] / p).abs();
        ((turns(wa) - 1.0).abs() < 0.05 && (turns(wb) - 1.0).abs() < 0.05).then_some((d, p))
    })?;
    let (d, period) = dir;
    // the pair of vertices (one of each loop) nearest in the periodic direction
    let at = |l: &SampledLoop, k: usize| l.pts[l.vertex_at[k]].uv;
    let mut best: Option<(f64, usize, usize)> = None;
    for i in 0..loops[0].vertex_at.len() {
        for j in 0..loops[1].vertex_at.len() {
            let (a, b) = (at(&loops[0], i), at(&loops[1], j));
            let gap = {
                let x = (b[d] - a[d]).rem_euclid(period);
                x.min(period - x)
            };
            if best.is_none_or(|(g, _, _)| gap < g - 1e-12) {
                best = Some((gap, i, j));
            }
        }
    }
    let (_, i, j) = best?;
    let a = at(&loops[0], i);
    let b = unwrap_near(face.surface.as_ref(), at(&loops[1], j), a);
    if (b - a).length() < 1e-12 {
        return None;
    }
    let rotate = |lp: &[LoopEdge], k: usize| -> Vec<LoopEdge> {
        lp[k..].iter().chain(&lp[..k]).copied().collect()
    };
    let first = rotate(&face.loops[0], i);
    let mut second = rotate(&face.loops[1], j);
    // round the band one way along the first loop and back the other way along the second
    if wa[d].signum() == wb[d].signum() {
        second = second
            .iter()
            .rev()
            .map(|le| LoopEdge {
                edge: le.edge,
                forward: !le.forward,
            })
            .collect();
    }
    let (va, vb) = (start(face, first[0]), start(face, second[0]));
    let mut edges = face.edges.clone();
    let seam = edges.len();
    edges.push(Edge {
        curve: Arc::new(UvPath {
            surface: face.surface.clone(),
            pts: vec![a, b],
        }),
        vertices: (va, vb),
    });
    // the first loop ends where it started (va), the seam climbs to vb, the second loop runs
    // from vb round to vb, and the seam comes back down
    let mut lp = first;
    lp.push(LoopEdge {
        edge: seam,
        forward: true,
    });
    lp.extend(second);
    lp.push(LoopEdge {
        edge: seam,
        forward: false,
    });
    Some(Face {
        edges,
        loops: vec![lp],
        sampled: Default::default(),
        ..face.clone()
    })
}
