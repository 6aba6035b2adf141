//! Smoothing of any quad mesh on its surface (the washers, the all-quad fill): chosen nodes
//! move in (u,v) toward the mean of their edge neighbours, and a move is kept only when it
//! raises the worst element round the node, so no element gets worse and none inverts
//! (docs/method.md, "Washers").

use super::quality::{quad_quality, METRICS};
use super::QuadMesh;
use crate::geometry::geom::FaceSurface;
use glam::{DVec2, DVec3};

/// One element's score for smoothing: its worst metric measured against the metric's default
/// limit, 1 at the limit (value / limit where a small value is bad, 2 − value / limit where a
/// big one is), so that no move trades one metric below its limit for another; ≤ 0 inverted.
pub fn score(q: &[DVec3; 4], up: DVec3) -> f64 {
    let v = quad_quality(q, Some(up)).values();
    METRICS
        .iter()
        .zip(v)
        .map(|(m, x)| {
            if m.big_is_bad {
                2.0 - x / m.default_limit
            } else {
                x / m.default_limit
            }
        })
        .fold(f64::INFINITY, f64::min)
}

/// Smooth the nodes `movable` of `mesh` (its nodes on `surf`, outward normals in the mesh)
/// for at most `sweeps` Gauss-Seidel sweeps. Returns how many nodes moved at least once.
pub fn relax(
    mesh: &mut QuadMesh,
    movable: &[usize],
    surf: &dyn FaceSurface,
    sweeps: usize,
) -> usize {
    let n = mesh.nodes.len();
    let mut slot = vec![usize::MAX; n];
    for (k, &v) in movable.iter().enumerate() {
        slot[v] = k;
    }
    // the quads round each movable node, and its edge neighbours
    let mut quads: Vec<Vec<usize>> = vec![vec![]; movable.len()];
    let mut near: Vec<Vec<usize>> = vec![vec![]; movable.len()];
    for (qi, q) in mesh.quads.iter().enumerate() {
        for c in 0..4 {
            let s = slot[q[c]];
            if s == usize::MAX {
                continue;
            }
            quads[s].push(qi);
            for nb in [q[(c + 1) % 4], q[(c + 3) % 4]] {
                if !near[s].contains(&nb) {
                    near[s].push(nb);
                }
            }
        }
    }
    let worst = |mesh: &QuadMesh, qs: &[usize], v: usize, p: DVec3| {
        qs.iter()
            .map(|&qi| {
                let q = mesh.quads[qi];
                let pts = q.map(|i| if i == v { p } else { mesh.nodes[i] });
                let up: DVec3 = q.iter().map(|&i| mesh.normals[i]).sum();
                score(&pts, up)
            })
            .fold(f64::INFINITY, f64::min)
    };
    let mut moved = vec![false; movable.len()];
    // a step of the local search, as a fraction of the node's mean edge in (u,v)
    let mut reach = 0.25;
    for _ in 0..sweeps {
        let mut any = false;
        for (s, &v) in movable.iter().enumerate() {
            if near[s].is_empty() {
                continue;
            }
            let now = worst(mesh, &quads[s], v, mesh.nodes[v]);
            let from = mesh.uv[v];
            let mean = near[s].iter().map(|&k| mesh.uv[k]).sum::<DVec2>() / near[s].len() as f64;
            let edge = near[s]
                .iter()
                .map(|&k| mesh.uv[k].distance(from))
                .sum::<f64>()
                / near[s].len() as f64;
            // toward the mean of the neighbours, or a step in one of eight directions
            let h = reach * edge;
            let tries = [1.0, 0.5, 0.25]
                .into_iter()
                .map(|f| from + (mean - from) * f)
                .chain((0..8).map(|k| {
                    let a = k as f64 * std::f64::consts::FRAC_PI_4;
                    from + DVec2::new(a.cos(), a.sin()) * h
                }));
            let mut best: Option<(f64, DVec2, DVec3)> = None;
            for uv in tries {
                let p = surf.eval(uv);
                let w = worst(mesh, &quads[s], v, p);
                if w > now + 1e-9 && best.is_none_or(|b| w > b.0) {
                    best = Some((w, uv, p));
                }
            }
            if let Some((_, uv, p)) = best {
                let up = mesh.normals[v];
                mesh.uv[v] = uv;
                mesh.nodes[v] = p;
                let nrm = surf.normal(uv);
                mesh.normals[v] = if nrm.dot(up) < 0.0 { -nrm } else { nrm };
                moved[s] = true;
                any = true;
            }
        }
        if !any {
            if reach < 0.02 {
                break;
            }
            reach *= 0.5;
        }
    }
    moved.iter().filter(|&&m| m).count()
}
