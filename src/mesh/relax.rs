//! Smoothing of any quad mesh on its surface (the washers, the all-quad fill): chosen nodes
//! move in (u,v) toward the mean of their edge neighbours, and a move is kept only when it
//! raises the worst element round the node, so no element gets worse and none inverts
//! (docs/method.md, "Washers").

use super::invariants::turned_over;
use super::quality::{quad_quality, METRICS};
use super::QuadMesh;
use crate::geometry::geom::FaceSurface;
use glam::{DVec2, DVec3};

/// A node's first search step, as a fraction of its mean edge in (u,v).
const START_REACH: f64 = 0.25;
/// The step of a resting node looked at again because a neighbour moved.
const REOPEN_REACH: f64 = 0.0625;
/// A node whose step falls under this rests.
const MIN_REACH: f64 = 0.02;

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
    let (quads, near) = around(mesh, movable);
    // the worst score of the quads `qs` round `v` with `v` at `p`; None as soon as one is no
    // better than `floor` (the move would not be taken: the rest need not be scored)
    let worst_above = |mesh: &QuadMesh, qs: &[usize], v: usize, p: DVec3, floor: f64| {
        let mut w = f64::INFINITY;
        for &qi in qs {
            let q = mesh.quads[qi];
            let pts = q.map(|i| if i == v { p } else { mesh.nodes[i] });
            let up: DVec3 = q.iter().map(|&i| mesh.normals[i]).sum();
            w = w.min(score(&pts, up));
            if w <= floor {
                return None;
            }
        }
        Some(w)
    };
    let worst = |mesh: &QuadMesh, qs: &[usize], v: usize, p: DVec3| {
        worst_above(mesh, qs, v, p, f64::NEG_INFINITY).unwrap_or(f64::NEG_INFINITY)
    };
    let mut moved = vec![false; movable.len()];
    // each node searches with its own step, a fraction of its mean edge in (u,v): halved when
    // no try improves, until under MIN_REACH, when the node rests. A resting node is looked
    // at again only when a node of its quads has moved since (`stamp`, the move's number),
    // with a step of REOPEN_REACH: its search would find what it found then otherwise
    let mut stamp = vec![0u64; mesh.nodes.len()];
    let mut moves = 0u64;
    let mut rest: Vec<Option<u64>> = vec![None; movable.len()];
    let mut reach = vec![START_REACH; movable.len()];
    for _ in 0..sweeps {
        let mut active = false;
        for (s, &v) in movable.iter().enumerate() {
            if near[s].is_empty() {
                continue;
            }
            if let Some(at) = rest[s] {
                let unchanged = quads[s]
                    .iter()
                    .all(|&qi| mesh.quads[qi].iter().all(|&i| stamp[i] <= at));
                if unchanged {
                    continue;
                }
                rest[s] = None;
                reach[s] = REOPEN_REACH;
            }
            active = true;
            let now = worst(mesh, &quads[s], v, mesh.nodes[v]);
            let from = mesh.uv[v];
            let mean = near[s].iter().map(|&k| mesh.uv[k]).sum::<DVec2>() / near[s].len() as f64;
            let edge = near[s]
                .iter()
                .map(|&k| mesh.uv[k].distance(from))
                .sum::<f64>()
                / near[s].len() as f64;
            // toward the mean of the neighbours, or a step in one of eight directions
            let h = reach[s] * edge;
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
                let floor = best.map_or(now + 1e-9, |b| b.0.max(now + 1e-9));
                if let Some(w) = worst_above(mesh, &quads[s], v, p, floor) {
                    best = Some((w, uv, p));
                }
            }
            if let Some((_, uv, p)) = best {
                put(mesh, surf, v, uv, p);
                moved[s] = true;
                moves += 1;
                stamp[v] = moves;
            } else {
                reach[s] *= 0.5;
                if reach[s] < MIN_REACH {
                    rest[s] = Some(moves);
                }
            }
        }
        if !active {
            break;
        }
    }
    moved.iter().filter(|&&m| m).count()
}

/// The quads round each of `nodes` and its edge neighbours, in the order of `nodes`.
fn around(mesh: &QuadMesh, nodes: &[usize]) -> (Vec<Vec<usize>>, Vec<Vec<usize>>) {
    let mut slot = vec![usize::MAX; mesh.nodes.len()];
    for (k, &v) in nodes.iter().enumerate() {
        slot[v] = k;
    }
    let mut quads: Vec<Vec<usize>> = vec![vec![]; nodes.len()];
    let mut near: Vec<Vec<usize>> = vec![vec![]; nodes.len()];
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
    (quads, near)
}

/// Node `v` moved to `uv` (`p` on the surface), its normal kept on its side.
fn put(mesh: &mut QuadMesh, surf: &dyn FaceSurface, v: usize, uv: DVec2, p: DVec3) {
    let up = mesh.normals[v];
    mesh.uv[v] = uv;
    mesh.nodes[v] = p;
    let nrm = surf.normal(uv);
    mesh.normals[v] = if nrm.dot(up) < 0.0 { -nrm } else { nrm };
}

/// The quads of `mesh` turned over at a corner against their nodes' normals.
pub fn tangled(mesh: &QuadMesh) -> Vec<usize> {
    (0..mesh.quads.len())
        .filter(|&k| {
            let q = mesh.quads[k];
            let up: DVec3 = q.iter().map(|&i| mesh.normals[i]).sum();
            turned_over(&q.map(|i| mesh.nodes[i]), up)
        })
        .collect()
}

/// `mark` grown by `rings` rings: the nodes of every quad with a marked node.
pub fn grow(mesh: &QuadMesh, mark: &mut [bool], rings: usize) {
    for _ in 0..rings {
        let more: Vec<usize> = mesh
            .quads
            .iter()
            .filter(|q| q.iter().any(|&v| mark[v]))
            .flatten()
            .copied()
            .collect();
        for v in more {
            mark[v] = true;
        }
    }
}

/// The nodes of the quads `qs`, marked.
fn marked(mesh: &QuadMesh, qs: &[usize]) -> Vec<bool> {
    let mut mark = vec![false; mesh.nodes.len()];
    for &k in qs {
        for &v in &mesh.quads[k] {
            mark[v] = true;
        }
    }
    mark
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
    let (_, near) = around(mesh, movable);
    let mut inverted = tangled(mesh);
    for _ in 0..rounds {
        if inverted.is_empty() {
            break;
        }
        // the tangle's nodes and one ring round them
        let mut pick = marked(mesh, &inverted);
        grow(mesh, &mut pick, 1);
        let snapshot = mesh.uv.clone();
        for (s, &v) in movable.iter().enumerate() {
            if pick[v] && !near[s].is_empty() {
                let uv = near[s].iter().map(|&k| snapshot[k]).sum::<DVec2>() / near[s].len() as f64;
                put(mesh, surf, v, uv, surf.eval(uv));
            }
        }
        inverted = tangled(mesh);
    }
    inverted.len()
}

/// The last guard of any face's mesh: its inverted quads untangled and smoothed, moving only
/// nodes off the mesh's free boundary that are no weld's, near the tangle. Returns the quads
/// that were inverted (0: the mesh is untouched).
pub fn repair(mesh: &mut QuadMesh, surf: &dyn FaceSurface) -> usize {
    let inverted = tangled(mesh);
    if inverted.is_empty() {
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
    let mut near = marked(mesh, &inverted);
    grow(mesh, &mut near, 2);
    let movable: Vec<usize> = (0..mesh.nodes.len())
        .filter(|&v| near[v] && !fixed[v])
        .collect();
    untangle(mesh, &movable, surf, 20);
    relax(mesh, &movable, surf, 30);
    mesh.quality.clear();
    mesh.distortion.clear();
    inverted.len()
}
