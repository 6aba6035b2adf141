//! What no mesh may have, whatever its quality (docs/method.md, "Mesh invariants"): two nodes
//! of one part at one place, an element edge in three or more elements, an inverted element, or
//! an element edge shorter than 0.05 × size where the CAD does not force it.

use super::QuadMesh;
use crate::geometry::model::Face;
use glam::DVec3;
use std::collections::HashMap;

/// An element edge shorter than this share of the element size is a defect ...
pub const SHORT_EDGE: f64 = 0.05;
/// ... and two nodes of one part nearer than this share of it are one place.
pub const SAME_PLACE: f64 = 1e-3;

/// The defects of one mesh: a count of each kind and the first few, described.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Defects {
    pub duplicate_nodes: usize,
    pub overused_edges: usize,
    pub inverted: usize,
    pub short_edges: usize,
    pub examples: Vec<String>,
}

impl Defects {
    pub fn is_empty(&self) -> bool {
        self.duplicate_nodes + self.overused_edges + self.inverted + self.short_edges == 0
    }

    fn note(&mut self, what: impl FnOnce() -> String) {
        if self.examples.len() < 8 {
            self.examples.push(what());
        }
    }
}

impl std::fmt::Display for Defects {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} duplicate nodes, {} edges in 3+ elements, {} inverted, {} short edges",
            self.duplicate_nodes, self.overused_edges, self.inverted, self.short_edges
        )?;
        for e in &self.examples {
            write!(f, "; {e}")?;
        }
        Ok(())
    }
}

/// Check `m` meshed at `size`. `short_ok(a, b)` says whether an edge from a to b may be short
/// (it lies on a short CAD edge: [`short_cad_edges`]).
pub fn check(m: &QuadMesh, size: f64, short_ok: &dyn Fn(DVec3, DVec3) -> bool) -> Defects {
    let mut d = Defects::default();
    let elements = || {
        m.quads
            .iter()
            .map(|q| &q[..])
            .chain(m.tris.iter().map(|t| &t[..]))
    };
    // edges and the elements on them
    let mut uses: HashMap<(usize, usize), u32> = HashMap::new();
    for e in elements() {
        for k in 0..e.len() {
            let (a, b) = (e[k], e[(k + 1) % e.len()]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let mut edges: Vec<_> = uses.into_iter().collect();
    edges.sort_unstable();
    for &((a, b), n) in &edges {
        if n >= 3 {
            d.overused_edges += 1;
            d.note(|| format!("edge {a}-{b} in {n} elements"));
        }
        let (pa, pb) = (m.nodes[a], m.nodes[b]);
        let l = pa.distance(pb);
        if l < SHORT_EDGE * size && !short_ok(pa, pb) {
            d.short_edges += 1;
            d.note(|| format!("edge {a}-{b} {l:.2e} long at {pa:.3}"));
        }
    }
    // inverted: a corner turning against the nodes' outward normals
    for (k, e) in elements().enumerate() {
        let r: DVec3 = e
            .iter()
            .map(|&i| m.normals.get(i).copied().unwrap_or(DVec3::ZERO))
            .sum();
        let p: Vec<DVec3> = e.iter().map(|&i| m.nodes[i]).collect();
        let n = p.len();
        let up = if r.length() > 0.0 {
            r
        } else {
            (p[2] - p[0]).cross(p[n - 1] - p[1])
        };
        if turned_over(&p, up) {
            d.inverted += 1;
            d.note(|| format!("element {k} inverted at {:.3}", p[0]));
        }
    }
    duplicates(m, size, &mut d);
    d
}

/// Whether the polygon `p` (an element's corners in order) turns against `up` at a corner, or
/// is flat there: the corner's cross vector (eqn 22's det J there) does not point along `up`.
pub fn turned_over(p: &[DVec3], up: DVec3) -> bool {
    let n = p.len();
    (0..n).any(|i| {
        let (prev, at, next) = (p[(i + n - 1) % n], p[i], p[(i + 1) % n]);
        (next - at).cross(prev - at).dot(up) <= 0.0
    })
}

/// Nodes of one part's elements at one place: each part's nodes grouped by
/// [`super::coincident`], every node besides its group's first a duplicate.
fn duplicates(m: &QuadMesh, size: f64, d: &mut Defects) {
    // the part of each node an element uses (0 without blocks)
    let mut part = vec![usize::MAX; m.nodes.len()];
    for &i in m.quads.iter().flatten().chain(m.tris.iter().flatten()) {
        part[i] = 0;
    }
    for b in &m.blocks {
        let used = m.quads[b.quads.clone()]
            .iter()
            .flatten()
            .chain(m.tris[b.tris.clone()].iter().flatten());
        for &i in used {
            part[i] = b.part;
        }
    }
    let mut by_part: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (i, &k) in part.iter().enumerate().filter(|(_, &k)| k != usize::MAX) {
        by_part.entry(k).or_default().push(i);
    }
    for ids in by_part.values() {
        let pts: Vec<DVec3> = ids.iter().map(|&i| m.nodes[i]).collect();
        for (k, r) in super::coincident(&pts, SAME_PLACE * size)
            .into_iter()
            .enumerate()
        {
            if r != k {
                d.duplicate_nodes += 1;
                d.note(|| format!("nodes {} and {} at {:.3}", ids[r], ids[k], pts[k]));
            }
        }
    }
}

/// The rule for [`check`] from the CAD: an edge may be short when both its ends lie on one CAD
/// edge whose ends are nearer than twice the short length (a short CAD edge), or it joins a
/// short edge's two vertices.
pub fn short_cad_edges<'a>(
    faces: impl IntoIterator<Item = &'a Face>,
    size: f64,
) -> impl Fn(DVec3, DVec3) -> bool {
    let tol = SAME_PLACE * size;
    let short: Vec<(
        std::sync::Arc<dyn crate::geometry::geom::EdgeCurve>,
        DVec3,
        DVec3,
    )> = faces
        .into_iter()
        .flat_map(|f| {
            f.edges.iter().filter_map(|e| {
                let (a, b) = (f.vertices[e.vertices.0], f.vertices[e.vertices.1]);
                (e.vertices.0 != e.vertices.1 && a.distance(b) < 2.0 * SHORT_EDGE * size)
                    .then(|| (e.curve.clone(), a, b))
            })
        })
        .collect();
    move |p: DVec3, q: DVec3| {
        short.iter().any(|(c, a, b)| {
            let on = |x: DVec3| {
                x.distance(*a) <= tol
                    || x.distance(*b) <= tol
                    || c.nearest_param(x, None)
                        .is_some_and(|t| c.eval(t).distance(x) <= tol)
            };
            on(p) && on(q)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Block;

    fn square(n: usize) -> QuadMesh {
        let mut m = QuadMesh::default();
        for j in 0..=n {
            for i in 0..=n {
                m.nodes.push(DVec3::new(i as f64, j as f64, 0.0));
                m.normals.push(DVec3::Z);
            }
        }
        let id = |i: usize, j: usize| j * (n + 1) + i;
        for j in 0..n {
            for i in 0..n {
                m.quads
                    .push([id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        m.blocks.push(Block {
            face: 0,
            part: 0,
            name: "F".into(),
            nodes: 0..m.nodes.len(),
            quads: 0..m.quads.len(),
            tris: 0..0,
        });
        m
    }

    const NO: &dyn Fn(DVec3, DVec3) -> bool = &|_, _| false;

    #[test]
    fn a_plain_grid_has_none() {
        let d = check(&square(4), 1.0, NO);
        assert!(d.is_empty(), "{d}");
    }

    #[test]
    fn each_defect_is_counted() {
        // a row squashed to 0.01 thick: 5 short edges (and no inversion)
        let mut m = square(4);
        for i in 0..5 {
            m.nodes[5 + i].y = 0.01;
        }
        let d = check(&m, 1.0, NO);
        assert_eq!((d.short_edges, d.inverted), (5, 0), "{d}");
        assert!(check(&m, 1.0, &|_, _| true).is_empty());
        // a node pushed across its neighbour folds two quads
        let mut m = square(4);
        m.nodes[6].x = 2.5;
        let d = check(&m, 1.0, NO);
        assert!(d.inverted >= 1 && d.duplicate_nodes == 0, "{d}");
        // two copies of a quad over it: each of its four edges in three elements or more
        let mut m = square(2);
        let q = m.quads[0];
        m.quads.push(q);
        m.quads.push(q);
        m.blocks[0].quads = 0..m.quads.len();
        assert_eq!(check(&m, 1.0, NO).overused_edges, 4);
        // a second node on top of node 4, used by a quad
        let mut m = square(2);
        m.nodes.push(m.nodes[4] + DVec3::splat(1e-5));
        m.normals.push(DVec3::Z);
        m.quads[3][0] = 9;
        let d = check(&m, 1.0, NO);
        assert_eq!(d.duplicate_nodes, 1, "{d}");
    }
}
