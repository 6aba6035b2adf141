//! Block faces built from a face: its vertices and edges, the cuts, and loops of both.

use super::curves::{Trimmed, UvPath};
use crate::geometry::geom::project;
use crate::geometry::model::{Edge, Face, LoopEdge};
use crate::geometry::param::SampledLoop;
use glam::{DVec2, DVec3};
use std::sync::Arc;

/// A point where a loop edge is cut: the edge's index in the loop, the curve's parameter
/// there and the point in (u,v).
#[derive(Clone, Copy, Debug)]
pub(super) struct Mark {
    pub k: usize,
    pub t: f64,
    pub uv: DVec2,
}

impl Mark {
    /// The mark a fraction `f` of the way from loop sample `m` to the next (inside an edge).
    pub fn at_sample(lp: &SampledLoop, m: usize, f: f64) -> Option<Mark> {
        let n = lp.pts.len();
        let nv = lp.vertex_at.len();
        let k = (0..nv).find(|&k| {
            let (a, b) = (lp.vertex_at[k], lp.vertex_at[(k + 1) % nv]);
            let span = match (b + n - a) % n {
                0 => n,
                s => s,
            };
            (m + n - a) % n < span
        })?;
        let (_, ta, tb) = lp.pts[m].seg?;
        Some(Mark {
            k,
            t: ta + (tb - ta) * f,
            uv: lp.pts[m].uv.lerp(lp.pts[(m + 1) % n].uv, f),
        })
    }
}

impl Mark {
    /// The mark at arc fraction `f` of `side`, a chain of the loop `lp` (None at its last
    /// sample, or off the loop's edges).
    pub fn on_side(lp: &SampledLoop, side: &crate::geometry::param::Chain, f: f64) -> Option<Mark> {
        let bp = side.point_at(f);
        let (e, t, _) = bp.seg?;
        let k = lp.edges.iter().position(|le| le.edge == e)?;
        Some(Mark { k, t, uv: bp.uv })
    }

    /// Where on the face this mark cuts: the face's edge index and the point.
    pub fn edge_cut(&self, face: &Face, lp: &SampledLoop) -> (usize, DVec3) {
        let e = lp.edges[self.k].edge;
        (e, face.edges[e].curve.eval(self.t))
    }
}

/// One end of a cut on a long side: a loop vertex of the face, or a point inside an edge.
#[derive(Clone, Copy, Debug)]
pub(super) enum End {
    Vertex(usize),
    Mark(Mark),
}

/// A cut across the strip: where it meets P and Q (their arc fractions) and how.
#[derive(Clone, Copy, Debug)]
pub(super) struct Cut {
    pub p: f64,
    pub q: f64,
    pub(super) on_p: End,
    pub(super) on_q: End,
}

/// The pieces of a cut loop from the one at `a` up to (not including) the one at `z`, cyclic.
pub(super) fn between(pieces: &[LoopEdge], a: usize, z: usize) -> Vec<LoopEdge> {
    let np = pieces.len();
    let len = (z + np - a) % np;
    (0..len).map(|k| pieces[(a + k) % np]).collect()
}

/// The vertices of a loop of `nv` strictly after vertex `a` and before `b`, cyclic.
pub(super) fn inside(nv: usize, a: usize, b: usize) -> Vec<usize> {
    let len = (b + nv - a) % nv;
    (1..len).map(|k| (a + k) % nv).collect()
}

/// Where a piece of a cut loop starts: its (u,v), vertex, and the mark or loop vertex it is.
#[derive(Clone, Copy, Debug)]
pub(super) struct Start {
    pub uv: DVec2,
    pub vertex: usize,
    pub mark: Option<usize>,
    pub loop_vertex: Option<usize>,
}

/// A point of a cut loop before it is cut: a loop vertex, or a mark by its index.
#[derive(Clone, Copy, Debug)]
pub(super) enum At {
    Vertex(usize),
    Mark(usize),
}

/// The piece of a cut loop that starts at `at`.
pub(super) fn start_of(starts: &[Start], at: At) -> Option<usize> {
    starts.iter().position(|st| match at {
        At::Vertex(v) => st.loop_vertex == Some(v),
        At::Mark(j) => st.mark == Some(j),
    })
}

/// Vertices and edges of a face's blocks: the face's own, plus the cuts.
pub(super) struct Builder<'a> {
    face: &'a Face,
    vertices: Vec<DVec3>,
    edges: Vec<Edge>,
}

impl<'a> Builder<'a> {
    pub(super) fn new(face: &'a Face) -> Builder<'a> {
        Builder {
            face,
            vertices: face.vertices.clone(),
            edges: face.edges.clone(),
        }
    }

    pub(super) fn vertex(&mut self, uv: DVec2) -> usize {
        self.vertices.push(self.face.surface.eval(uv));
        self.vertices.len() - 1
    }

    /// A straight cut from (uv, vertex) to (uv, vertex): its edge index.
    pub(super) fn cut(&mut self, a: (DVec2, usize), b: (DVec2, usize)) -> usize {
        self.path(vec![a.0, b.0], a.1, b.1)
    }

    /// A cut along a (u,v) polyline between two vertices: its edge index.
    pub(super) fn path(&mut self, pts: Vec<DVec2>, a: usize, b: usize) -> usize {
        self.edges.push(Edge {
            curve: Arc::new(UvPath {
                surface: self.face.surface.clone(),
                pts,
            }),
            vertices: (a, b),
        });
        self.edges.len() - 1
    }

    /// The loop's edges cut at `marks`: the pieces in loop order, and where each starts.
    pub(super) fn cut_loop(
        &mut self,
        lp: &SampledLoop,
        marks: &[Mark],
    ) -> (Vec<LoopEdge>, Vec<Start>) {
        let n = lp.pts.len();
        let nv = lp.vertex_at.len();
        let (mut pieces, mut starts) = (vec![], vec![]);
        for k in 0..nv {
            let le = lp.edges[k];
            let s0 = lp.vertex_at[k];
            let last = (lp.vertex_at[(k + 1) % nv] + n - 1) % n;
            let v0 = self.face.loop_edge_ends(le).0;
            let whole = Start {
                uv: lp.pts[s0].uv,
                vertex: v0,
                mark: None,
                loop_vertex: Some(k),
            };
            // loop-direction parameters of the edge's ends
            let (Some(ta), Some(tb)) = (lp.pts[s0].seg.map(|s| s.1), lp.pts[last].seg.map(|s| s.2))
            else {
                pieces.push(le);
                starts.push(whole);
                continue;
            };
            let along = |t: f64| (t - ta) / (tb - ta);
            let mut inside: Vec<usize> = (0..marks.len())
                .filter(|&m| {
                    marks[m].k == k && along(marks[m].t) > 1e-9 && along(marks[m].t) < 1.0 - 1e-9
                })
                .collect();
            inside.sort_by(|&a, &b| along(marks[a].t).total_cmp(&along(marks[b].t)));
            inside.dedup_by(|a, b| (along(marks[*a].t) - along(marks[*b].t)).abs() < 1e-9);
            if inside.is_empty() {
                pieces.push(le);
                starts.push(whole);
                continue;
            }
            let mut ts = vec![ta];
            ts.extend(inside.iter().map(|&m| marks[m].t));
            ts.push(tb);
            let mut verts = vec![v0];
            for &m in &inside {
                self.vertices
                    .push(self.face.edges[le.edge].curve.eval(marks[m].t));
                verts.push(self.vertices.len() - 1);
            }
            verts.push(self.face.loop_edge_ends(le).1);
            let curve = self.face.edges[le.edge].curve.clone();
            for j in 0..=inside.len() {
                let (va, vb) = (verts[j], verts[j + 1]);
                // the piece in the curve's own direction
                let vertices = if le.forward { (va, vb) } else { (vb, va) };
                self.edges.push(Edge {
                    curve: Arc::new(Trimmed {
                        curve: curve.clone(),
                        lo: ts[j].min(ts[j + 1]),
                        hi: ts[j].max(ts[j + 1]),
                    }),
                    vertices,
                });
                pieces.push(LoopEdge {
                    edge: self.edges.len() - 1,
                    forward: le.forward,
                });
                starts.push(if j == 0 {
                    whole
                } else {
                    let m = inside[j - 1];
                    // the mark's (u,v) on the curve, not on the chord between its samples (a
                    // cut from it would start a sagitta off the vertex: 5e-3 on a dome of 25)
                    let p = self.vertices[va];
                    let uv = project(self.face.surface.as_ref(), p, marks[m].uv).uv;
                    Start {
                        uv,
                        vertex: va,
                        mark: Some(m),
                        loop_vertex: None,
                    }
                });
            }
        }
        (pieces, starts)
    }

    /// Block `k` of `n`: its loop made of `sides`, the four runs of edges between its corners.
    pub(super) fn block(&self, sides: [Vec<LoopEdge>; 4], k: usize, n: usize) -> Face {
        let mut corners = [0; 4];
        for j in 1..4 {
            corners[j] = corners[j - 1] + sides[j - 1].len();
        }
        Face {
            vertices: self.vertices.clone(),
            edges: self.edges.clone(),
            loops: vec![sides.concat()],
            block: Some((k, n)),
            corners: Some(corners),
            sampled: Default::default(),
            ..self.face.clone()
        }
    }
}

/// The loop edges of `lp` from its vertex `a` to its vertex `b` (cyclic).
pub(super) fn run(lp: &SampledLoop, a: usize, b: usize) -> Vec<LoopEdge> {
    let nv = lp.edges.len();
    let len = (b + nv - a) % nv;
    (0..len).map(|j| lp.edges[(a + j) % nv]).collect()
}

pub(super) fn fwd(edge: usize) -> LoopEdge {
    LoopEdge {
        edge,
        forward: true,
    }
}

pub(super) fn back(edge: usize) -> LoopEdge {
    LoopEdge {
        edge,
        forward: false,
    }
}

pub(super) fn reversed_run(v: Vec<LoopEdge>) -> Vec<LoopEdge> {
    v.into_iter()
        .rev()
        .map(|e| LoopEdge {
            edge: e.edge,
            forward: !e.forward,
        })
        .collect()
}
