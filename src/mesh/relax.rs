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

/// Whether quad `q` of `mesh` turns against its nodes' normals at a corner (or is flat there).
fn tangled(mesh: &QuadMesh, q: &[usize; 4]) -> bool {
    let up: DVec3 = q.iter().map(|&i| mesh.normals[i]).sum();
    let p = q.map(|i| mesh.nodes[i]);
    (0..4).any(|c| {
        let (prev, at, next) = (p[(c + 3) % 4], p[c], p[(c + 1) % 4]);
        (next - at).cross(prev - at).dot(up) <= 0.0
    })
}

/// Untangle before smoothing: while quads are inverted, the movable nodes of each and of the
/// quads round it go to the mean of their edge neighbours in (u,v), unguarded (a tangle has
/// no good element to keep), at most `rounds` times. Returns the quads still inverted.
pub fn untangle(
    mesh: &mut QuadMesh,
    movable: &[usize],
    surf: &dyn FaceSurface,
    rounds: usize,
) -> usize {
    let n = mesh.nodes.len();
    let mut free = vec![false; n];
    for &v in movable {
        free[v] = true;
    }
    let mut near: Vec<Vec<usize>> = vec![vec![]; n];
    let mut quads_at: Vec<Vec<usize>> = vec![vec![]; n];
    for (qi, q) in mesh.quads.iter().enumerate() {
        for c in 0..4 {
            quads_at[q[c]].push(qi);
            for nb in [q[(c + 1) % 4], q[(c + 3) % 4]] {
                if !near[q[c]].contains(&nb) {
                    near[q[c]].push(nb);
                }
            }
        }
    }
    let bad = |mesh: &QuadMesh| -> Vec<usize> {
        (0..mesh.quads.len())
            .filter(|&k| tangled(mesh, &mesh.quads[k]))
            .collect()
    };
    let mut inverted = bad(mesh);
    for _ in 0..rounds {
        if inverted.is_empty() {
            break;
        }
        // the tangle's nodes and one ring round them
        let mut pick = vec![false; n];
        for &k in &inverted {
            for &v in &mesh.quads[k] {
                for &qi in &quads_at[v] {
                    for &w in &mesh.quads[qi] {
                        pick[w] = free[w];
                    }
                }
            }
        }
        let snapshot = mesh.uv.clone();
        for v in (0..n).filter(|&v| pick[v] && !near[v].is_empty()) {
            let uv = near[v].iter().map(|&k| snapshot[k]).sum::<DVec2>() / near[v].len() as f64;
            let up = mesh.normals[v];
            mesh.uv[v] = uv;
            mesh.nodes[v] = surf.eval(uv);
            let nrm = surf.normal(uv);
            mesh.normals[v] = if nrm.dot(up) < 0.0 { -nrm } else { nrm };
        }
        inverted = bad(mesh);
    }
    inverted.len()
}

/// The last guard of any face's mesh: its inverted quads untangled and smoothed, moving only
/// nodes off the mesh's free boundary that are no weld's, near the tangle. Returns the quads
/// that were inverted (0: the mesh is untouched).
pub fn repair(mesh: &mut QuadMesh, surf: &dyn FaceSurface) -> usize {
    let before = mesh.quads.iter().filter(|q| tangled(mesh, q)).count();
    if before == 0 {
        return 0;
    }
    let mut fixed = vec![false; mesh.nodes.len()];
    for [a, b] in mesh.boundary_edges() {
        fixed[a] = true;
        fixed[b] = true;
    }
    for w in &mesh.welds {
        fixed[w.node] = true;
    }
    // the tangle's quads and two rings round them
    let mut near = vec![false; mesh.nodes.len()];
    for q in mesh.quads.iter().filter(|q| tangled(mesh, q)) {
        for &v in q {
            near[v] = true;
        }
    }
    for _ in 0..2 {
        let grow: Vec<usize> = mesh
            .quads
            .iter()
            .filter(|q| q.iter().any(|&v| near[v]))
            .flatten()
            .copied()
            .collect();
        for v in grow {
            near[v] = true;
        }
    }
    let movable: Vec<usize> = (0..mesh.nodes.len())
        .filter(|&v| near[v] && !fixed[v])
        .collect();
    untangle(mesh, &movable, surf, 20);
    relax(mesh, &movable, surf, 30);
    mesh.quality.clear();
    mesh.distortion.clear();
    before
}
