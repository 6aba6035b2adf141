//! Faces one map would mesh badly, split into mapped blocks on the same surface: a face whose
//! outer loop turns smoothly (a rounded rectangle: no four real corners) becomes an O-grid of an
//! inner block and four ring blocks; a face with one hole whose loops run side by side (a flange
//! round an opening) becomes four blocks between the loops. Each block is a [`Face`] whose loop
//! is whole edges of the face plus straight cuts in (u,v), so the shell plan treats blocks like
//! real faces: chains, counts and weld soft points run through them and they conform with their
//! neighbours. docs/method.md, "Blocks".

use crate::geom::{EdgeCurve, FaceSurface};
use crate::model::{Edge, Face, LoopEdge};
use crate::param::{sample_loops, SampledLoop};
use crate::sides::vertex_angles;
use glam::{DVec2, DVec3};
use std::sync::Arc;

/// A vertex whose interior angle is within this of 180° is no corner for the decomposition.
const SMOOTH_DEG: f64 = 30.0;
/// Loops with more vertices than this are not searched for the best four corners.
const MAX_SEARCH: usize = 48;
/// Corner sets of a ring's loops this close (squared radians) to the best are paired too.
const RING_SLACK: f64 = 0.05;

/// A straight line from `a` to `b` in a surface's (u,v), as a 3D edge curve (t in 0..1).
struct SurfaceLine {
    surface: Arc<dyn FaceSurface>,
    a: DVec2,
    b: DVec2,
}

impl EdgeCurve for SurfaceLine {
    fn eval(&self, t: f64) -> DVec3 {
        self.surface.eval(self.a.lerp(self.b, t))
    }

    fn range(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    fn nearest_param(&self, p: DVec3, _hint: Option<f64>) -> Option<f64> {
        // coarse samples, then golden-section search round the best
        let n = 64;
        let d = |t: f64| self.eval(t).distance_squared(p);
        let best =
            (0..=n).min_by(|&i, &j| d(i as f64 / n as f64).total_cmp(&d(j as f64 / n as f64)))?;
        let (mut lo, mut hi) = (
            (best as f64 - 1.0).max(0.0) / n as f64,
            (best as f64 + 1.0).min(n as f64) / n as f64,
        );
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..60 {
            let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if d(x1) < d(x2) {
                hi = x2;
            } else {
                lo = x1;
            }
        }
        Some(0.5 * (lo + hi))
    }
}

/// Part of an edge's curve, between two of its parameters.
struct Trimmed {
    curve: Arc<dyn EdgeCurve>,
    lo: f64,
    hi: f64,
}

impl EdgeCurve for Trimmed {
    fn eval(&self, t: f64) -> DVec3 {
        self.curve.eval(t)
    }

    fn range(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    fn nearest_param(&self, p: DVec3, hint: Option<f64>) -> Option<f64> {
        let t = self.curve.nearest_param(p, hint)?;
        Some(t.clamp(self.lo, self.hi))
    }
}

/// How a face is to be meshed, as `inspect` reports it.
#[derive(Clone, Debug, PartialEq)]
pub enum Layout {
    /// One map (or the triangle fallback): the face's own corners decide.
    Single,
    /// Inner block and four ring blocks: the four loop vertices that split the turning
    /// evenly, the ring's depth, and how many free edges are cut at the middle of their turn.
    OGrid {
        corners: [usize; 4],
        depth: f64,
        cut_edges: usize,
    },
    /// Blocks between the outer loop and the hole, one per cut: the cuts' vertices on each
    /// loop (every vertex when the loops' vertices pair up, else four by turning).
    Ring {
        outer: Vec<usize>,
        inner: Vec<usize>,
    },
}

/// Signed turning (radians, left positive) of a counter-clockwise loop: at each vertex and
/// along each edge (the sum of the turning between its samples), in the tangent plane.
fn turning(face: &Face, lp: &SampledLoop, angles: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = lp.pts.len();
    let nv = lp.vertex_at.len();
    let at_vertex: Vec<f64> = angles.iter().map(|a| (180.0 - a).to_radians()).collect();
    let mut along = vec![0.0; nv];
    for k in 0..nv {
        let (s, e) = (lp.vertex_at[k], lp.vertex_at[(k + 1) % nv]);
        let len = (e + n - s) % n;
        for j in 1..len {
            let i = (s + j) % n;
            let (a, b, c) = (lp.pts[(i + n - 1) % n], lp.pts[i], lp.pts[(i + 1) % n]);
            let nrm = face.surface.normal(b.uv);
            let (t0, t1) = (b.p - a.p, c.p - b.p);
            along[k] += t0.cross(t1).dot(nrm).atan2(t0.dot(t1));
        }
    }
    (at_vertex, along)
}

/// The four vertices that split the loop into sides turning as near 90° each as possible (a
/// corner's own turning counted half to each of its sides), and that sum of squares.
fn four_by_turning(at_vertex: &[f64], along: &[f64]) -> Option<([usize; 4], f64)> {
    four_sets(at_vertex, along).into_iter().next()
}

/// Every choice of four vertices with its cost (see [`four_by_turning`]), best first.
fn four_sets(at_vertex: &[f64], along: &[f64]) -> Vec<([usize; 4], f64)> {
    let nv = at_vertex.len();
    if !(4..=MAX_SEARCH).contains(&nv) {
        return vec![];
    }
    // side from corner i to corner j (cyclic): edges i..j-1, vertices i+1..j-1, half of i and j
    let (mut pe, mut pv) = (vec![0.0; 2 * nv + 1], vec![0.0; 2 * nv + 1]);
    for k in 0..2 * nv {
        pe[k + 1] = pe[k] + along[k % nv];
        pv[k + 1] = pv[k] + at_vertex[k % nv];
    }
    let side = |i: usize, j: usize| {
        let j = if j <= i { j + nv } else { j };
        pe[j] - pe[i] + pv[j] - pv[i + 1] + 0.5 * (at_vertex[i] + at_vertex[j % nv])
    };
    let quarter = std::f64::consts::FRAC_PI_2;
    let mut all = vec![];
    for a in 0..nv {
        for b in a + 1..nv {
            for c in b + 1..nv {
                for d in c + 1..nv {
                    let cs = [a, b, c, d];
                    let cost: f64 = (0..4)
                        .map(|k| (side(cs[k], cs[(k + 1) % 4]) - quarter).powi(2))
                        .sum();
                    all.push((cs, cost));
                }
            }
        }
    }
    all.sort_by(|x, y| x.1.total_cmp(&y.1));
    all
}

/// The loop sample where the turning round vertex `v` (its two edges and itself) is half done:
/// the middle of a fillet arc beside the vertex, or the vertex itself for a sharp corner.
fn turn_middle(face: &Face, lp: &SampledLoop, at_vertex: &[f64], v: usize) -> usize {
    let n = lp.pts.len();
    let nv = lp.vertex_at.len();
    let (s, e) = (lp.vertex_at[(v + nv - 1) % nv], lp.vertex_at[(v + 1) % nv]);
    let len = (e + n - s) % n;
    let mut acc = vec![0.0; len + 1];
    for j in 1..len {
        let i = (s + j) % n;
        let (a, b, c) = (lp.pts[(i + n - 1) % n], lp.pts[i], lp.pts[(i + 1) % n]);
        let nrm = face.surface.normal(b.uv);
        let (t0, t1) = (b.p - a.p, c.p - b.p);
        let mut turn = t0.cross(t1).dot(nrm).atan2(t0.dot(t1));
        if i == lp.vertex_at[v] {
            turn = at_vertex[v];
        }
        acc[j] = acc[j - 1] + turn;
    }
    acc[len] = acc[len - 1];
    let half = 0.5 * acc[len];
    let j = (0..=len)
        .min_by(|&a, &b| (acc[a] - half).abs().total_cmp(&(acc[b] - half).abs()))
        .unwrap_or(0);
    (s + j) % n
}

/// A 3D tangent direction `d` at `uv` expressed in (u,v) (least squares on Su, Sv).
fn to_uv(surface: &dyn FaceSurface, uv: DVec2, d: DVec3) -> DVec2 {
    let sp = surface.derivs(uv);
    let (e, f, g) = (sp.su.dot(sp.su), sp.su.dot(sp.sv), sp.sv.dot(sp.sv));
    let (a, b) = (sp.su.dot(d), sp.sv.dot(d));
    let det = e * g - f * f;
    if det.abs() < 1e-300 {
        return DVec2::ZERO;
    }
    DVec2::new((g * a - f * b) / det, (e * b - f * a) / det)
}

/// The inward unit normal of a counter-clockwise loop at sample `i`, in 3D.
fn inward(face: &Face, lp: &SampledLoop, i: usize) -> DVec3 {
    let n = lp.pts.len();
    let t = (lp.pts[(i + 1) % n].p - lp.pts[(i + n - 1) % n].p).normalize_or_zero();
    face.surface
        .normal(lp.pts[i].uv)
        .cross(t)
        .normalize_or_zero()
}

/// Smallest radius of curvature of a loop (from its samples), infinite for a polygon.
fn min_radius(face: &Face, lp: &SampledLoop) -> f64 {
    let n = lp.pts.len();
    let vertex: std::collections::HashSet<usize> = lp.vertex_at.iter().copied().collect();
    (0..n)
        .filter(|i| !vertex.contains(i))
        .map(|i| {
            let (a, b, c) = (lp.pts[(i + n - 1) % n], lp.pts[i], lp.pts[(i + 1) % n]);
            let nrm = face.surface.normal(b.uv);
            let (t0, t1) = (b.p - a.p, c.p - b.p);
            let turn = t0.cross(t1).dot(nrm).atan2(t0.dot(t1)).abs();
            0.5 * (t0.length() + t1.length()) / turn.max(1e-300)
        })
        .fold(f64::INFINITY, f64::min)
}

/// Is `uv` inside the closed polygon `poly` (even-odd rule)?
fn inside(poly: &[DVec2], uv: DVec2) -> bool {
    let mut ins = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > uv.y) != (b.y > uv.y) && uv.x < a.x + (uv.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            ins = !ins;
        }
    }
    ins
}

/// Does the open segment a→b keep inside the region (outer polygon, minus the holes)?
fn cut_inside(outer: &[DVec2], holes: &[&[DVec2]], a: DVec2, b: DVec2) -> bool {
    (1..32).all(|k| {
        let p = a.lerp(b, k as f64 / 32.0);
        inside(outer, p) && holes.iter().all(|h| !inside(h, p))
    })
}

/// The outer loop counter-clockwise and the holes clockwise in (u,v).
fn oriented_loops(face: &Face) -> Option<(SampledLoop, Vec<SampledLoop>)> {
    let mut loops = sample_loops(face);
    if loops.is_empty() || loops.iter().any(|l| !l.closes) {
        return None;
    }
    let k =
        (0..loops.len()).max_by(|&a, &b| loops[a].area.abs().total_cmp(&loops[b].area.abs()))?;
    let mut outer = loops.swap_remove(k);
    if outer.area < 0.0 {
        outer = outer.reversed();
    }
    let holes = loops
        .into_iter()
        .map(|h| if h.area > 0.0 { h.reversed() } else { h })
        .collect();
    Some((outer, holes))
}

/// Corners by turning, when they are needed: None when the face's own corners serve (at
/// least four vertices with no smooth one among the best four) or no good four exist.
fn smooth_corners(face: &Face, lp: &SampledLoop) -> Option<([usize; 4], Vec<f64>)> {
    let angles = vertex_angles(face, lp);
    let (at, along) = turning(face, lp, &angles);
    let (cs, _) = four_by_turning(&at, &along)?;
    let smooth = cs.iter().any(|&v| (angles[v] - 180.0).abs() < SMOOTH_DEG);
    smooth.then_some((cs, at))
}

/// How `face` is to be meshed at element size `size`.
/// `shared(e)` says whether the face's edge `e` is shared with another face (it cannot be cut).
pub fn layout(face: &Face, size: f64, shared: &dyn Fn(usize) -> bool) -> Layout {
    layout_of(face, size, shared).map_or(Layout::Single, |(l, _)| l)
}

struct Split {
    outer: SampledLoop,
    hole: Option<SampledLoop>,
    /// O-grid: the inner block's corners in (u,v), and the outer loop's samples they face.
    inner_uv: Vec<DVec2>,
    at: Vec<usize>,
}

fn layout_of(face: &Face, size: f64, shared: &dyn Fn(usize) -> bool) -> Option<(Layout, Split)> {
    if !(size.is_finite() && size > 0.0) {
        return None;
    }
    let (outer, holes) = oriented_loops(face)?;
    let poly: Vec<DVec2> = outer.pts.iter().map(|b| b.uv).collect();
    match holes.len() {
        0 => {
            let (cs, at_v) = smooth_corners(face, &outer)?;
            let side = |k: usize| outer.chain(cs[k], cs[(k + 1) % 4]).length();
            let w = 0.5 * (side(0) + side(2)).min(side(1) + side(3));
            if 0.25 * w < size {
                return None;
            }
            let depth = size.max(0.5 * min_radius(face, &outer)).min(0.25 * w);
            let n = outer.pts.len();
            let mut at = Vec::with_capacity(4);
            let mut cut_edges = 0;
            let mut mids = Vec::with_capacity(4);
            for &v in &cs {
                let m = turn_middle(face, &outer, &at_v, v);
                if !outer.vertex_at.contains(&m) {
                    // the middle of a fillet: cut its edge there, when no other face shares it
                    let e = (0..outer.vertex_at.len()).find(|&k| {
                        let (a, b) = (
                            outer.vertex_at[k],
                            outer.vertex_at[(k + 1) % outer.vertex_at.len()],
                        );
                        (m + n - a) % n < (b + n - a) % n.max(1) || b == a
                    })?;
                    if shared(outer.edges[e].edge) {
                        // a neighbour's side would end inside this fillet: one map instead
                        return None;
                    }
                    cut_edges += 1;
                }
                at.push(m);
                mids.push(m);
            }
            let inner_uv: Vec<DVec2> = mids
                .iter()
                .map(|&m| {
                    let uv = outer.pts[m].uv;
                    uv + depth * to_uv(face.surface.as_ref(), uv, inward(face, &outer, m))
                })
                .collect();
            // the inner block counter-clockwise, every cut inside the face
            let quad_area: f64 = (0..4)
                .map(|k| inner_uv[k].perp_dot(inner_uv[(k + 1) % 4]))
                .sum();
            let ok = quad_area > 0.0
                && (0..4).all(|k| {
                    let c = outer.pts[at[k]].uv;
                    cut_inside(&poly, &[], c, inner_uv[k])
                        && cut_inside(&poly, &[], inner_uv[k], inner_uv[(k + 1) % 4])
                });
            ok.then(|| {
                (
                    Layout::OGrid {
                        corners: cs,
                        depth,
                        cut_edges,
                    },
                    Split {
                        outer,
                        hole: None,
                        inner_uv,
                        at,
                    },
                )
            })
        }
        1 => {
            let hole = holes.into_iter().next()?;
            let hole_ccw = hole.reversed();
            // near-best corner sets of both loops, paired for the shortest cuts inside the ring
            let near_best = |lp: &SampledLoop| {
                let angles = vertex_angles(face, lp);
                let (at, along) = turning(face, lp, &angles);
                let sets = four_sets(&at, &along);
                let best = sets.first().map_or(0.0, |s| s.1);
                sets.into_iter()
                    .take_while(|s| s.1 <= best + RING_SLACK)
                    .take(64)
                    .map(|s| s.0)
                    .collect::<Vec<_>>()
            };
            let hole_poly: Vec<DVec2> = hole.pts.iter().map(|b| b.uv).collect();
            let uv_of = |lp: &SampledLoop, v: usize| lp.pts[lp.vertex_at[v]].uv;
            let (no, nh) = (outer.vertex_at.len(), hole_ccw.vertex_at.len());
            let mut sets: Vec<(Vec<usize>, Vec<usize>)> = vec![];
            if no == nh {
                // every vertex paired: each block one edge of each loop (offset loops)
                sets.push(((0..no).collect(), (0..nh).collect()));
            }
            for oc in near_best(&outer) {
                for ic in near_best(&hole_ccw) {
                    sets.push((oc.to_vec(), ic.to_vec()));
                }
            }
            let mut best: Option<(Vec<usize>, Vec<usize>, f64)> = None;
            for (oc, ic) in sets {
                let n = oc.len();
                for r in 0..n {
                    let inner: Vec<usize> = (0..n).map(|k| ic[(k + r) % n]).collect();
                    let len: f64 = (0..n)
                        .map(|k| uv_of(&outer, oc[k]).distance(uv_of(&hole_ccw, inner[k])))
                        .sum::<f64>()
                        / n as f64;
                    if best.as_ref().is_some_and(|b| b.2 <= len) {
                        continue;
                    }
                    let ok = (0..n).all(|k| {
                        cut_inside(
                            &poly,
                            &[&hole_poly],
                            uv_of(&outer, oc[k]),
                            uv_of(&hole_ccw, inner[k]),
                        )
                    });
                    if ok {
                        best = Some((oc.clone(), inner, len));
                    }
                }
                if best.is_some() && n == no && no == nh {
                    break;
                }
            }
            let (oc, inner, _) = best?;
            Some((
                Layout::Ring { outer: oc, inner },
                Split {
                    outer,
                    hole: Some(hole_ccw),
                    inner_uv: vec![],
                    at: vec![],
                },
            ))
        }
        _ => None,
    }
}

/// Vertices and edges of a face's blocks: the face's own, plus the cuts.
struct Builder<'a> {
    face: &'a Face,
    vertices: Vec<DVec3>,
    edges: Vec<Edge>,
}

impl<'a> Builder<'a> {
    fn new(face: &'a Face) -> Builder<'a> {
        Builder {
            face,
            vertices: face.vertices.clone(),
            edges: face.edges.clone(),
        }
    }

    fn vertex(&mut self, uv: DVec2) -> usize {
        self.vertices.push(self.face.surface.eval(uv));
        self.vertices.len() - 1
    }

    /// A cut from (uv, vertex) to (uv, vertex): its edge index.
    fn cut(&mut self, a: (DVec2, usize), b: (DVec2, usize)) -> usize {
        self.edges.push(Edge {
            curve: Arc::new(SurfaceLine {
                surface: self.face.surface.clone(),
                a: a.0,
                b: b.0,
            }),
            vertices: (a.1, b.1),
        });
        self.edges.len() - 1
    }

    /// The loop's edges with those holding a sample of `at` inside cut there: the pieces in
    /// loop order, and each piece's start (sample, (u,v), vertex).
    #[allow(clippy::type_complexity)]
    fn cut_loop(
        &mut self,
        lp: &SampledLoop,
        at: &[usize],
    ) -> (Vec<LoopEdge>, Vec<(usize, DVec2, usize)>) {
        let n = lp.pts.len();
        let nv = lp.vertex_at.len();
        let (mut pieces, mut starts) = (vec![], vec![]);
        for k in 0..nv {
            let le = lp.edges[k];
            let (s0, s1) = (lp.vertex_at[k], lp.vertex_at[(k + 1) % nv]);
            let span = (s1 + n - s0) % n;
            let span = if span == 0 { n } else { span };
            let mut inside: Vec<usize> = at
                .iter()
                .copied()
                .filter(|&m| m != s0 && (m + n - s0) % n < span)
                .collect();
            inside.sort_by_key(|&m| (m + n - s0) % n);
            let v0 = self.face.loop_edge_ends(le).0;
            if inside.is_empty() {
                pieces.push(le);
                starts.push((s0, lp.pts[s0].uv, v0));
                continue;
            }
            // loop-direction parameters of the cuts, and of the edge's ends
            let param = |m: usize| lp.pts[m].seg.map(|s| s.1);
            let last = (s1 + n - 1) % n;
            let mut ts = vec![param(s0)];
            ts.extend(inside.iter().map(|&m| param(m)));
            ts.push(lp.pts[last].seg.map(|s| s.2));
            let ts: Vec<f64> = ts.into_iter().collect::<Option<_>>().unwrap_or_default();
            if ts.len() != inside.len() + 2 {
                pieces.push(le);
                starts.push((s0, lp.pts[s0].uv, v0));
                continue;
            }
            let mut verts = vec![v0];
            for &m in &inside {
                self.vertices.push(lp.pts[m].p);
                verts.push(self.vertices.len() - 1);
            }
            verts.push(self.face.loop_edge_ends(le).1);
            let curve = self.face.edges[le.edge].curve.clone();
            for j in 0..=inside.len() {
                let (ta, tb) = (ts[j], ts[j + 1]);
                let (va, vb) = (verts[j], verts[j + 1]);
                // the piece in the curve's own direction
                let (vertices, lo, hi) = if le.forward {
                    ((va, vb), ta, tb)
                } else {
                    ((vb, va), tb, ta)
                };
                self.edges.push(Edge {
                    curve: Arc::new(Trimmed {
                        curve: curve.clone(),
                        lo: lo.min(hi),
                        hi: lo.max(hi),
                    }),
                    vertices,
                });
                pieces.push(LoopEdge {
                    edge: self.edges.len() - 1,
                    forward: le.forward,
                });
                let sm = if j == 0 { s0 } else { inside[j - 1] };
                starts.push((sm, lp.pts[sm].uv, va));
            }
        }
        (pieces, starts)
    }

    fn block(&self, lp: Vec<LoopEdge>, k: usize, n: usize) -> Face {
        Face {
            vertices: self.vertices.clone(),
            edges: self.edges.clone(),
            loops: vec![lp],
            block: Some((k, n)),
            ..self.face.clone()
        }
    }
}

/// The loop edges of `lp` from its vertex `a` to its vertex `b` (cyclic).
fn run(lp: &SampledLoop, a: usize, b: usize) -> Vec<LoopEdge> {
    let nv = lp.edges.len();
    let len = (b + nv - a) % nv;
    (0..len).map(|j| lp.edges[(a + j) % nv]).collect()
}

fn fwd(edge: usize) -> LoopEdge {
    LoopEdge {
        edge,
        forward: true,
    }
}

fn back(edge: usize) -> LoopEdge {
    LoopEdge {
        edge,
        forward: false,
    }
}

fn reversed_run(v: Vec<LoopEdge>) -> Vec<LoopEdge> {
    v.into_iter()
        .rev()
        .map(|e| LoopEdge {
            edge: e.edge,
            forward: !e.forward,
        })
        .collect()
}

/// The blocks of `face` at element size `size`, or None when one map (or the fallback) is
/// the face's layout. Blocks are numbered from 1: an O-grid's inner block is 1, then the ring
/// blocks in loop order; a ring's blocks in loop order.
pub fn split(face: &Face, size: f64, shared: &dyn Fn(usize) -> bool) -> Option<Vec<Face>> {
    let (layout, sp) = layout_of(face, size, shared)?;
    let mut b = Builder::new(face);
    let lp = &sp.outer;
    let vid = |lp: &SampledLoop, v: usize| face.loop_edge_ends(lp.edges[v]).0;
    let vuv = |lp: &SampledLoop, v: usize| lp.pts[lp.vertex_at[v]].uv;
    match layout {
        Layout::Single => None,
        Layout::OGrid { .. } => {
            let (pieces, starts) = b.cut_loop(lp, &sp.at);
            let corner = |k: usize| starts.iter().position(|&st| st.0 == sp.at[k]);
            let cs: Vec<usize> = (0..4).map(corner).collect::<Option<_>>()?;
            let inner: Vec<(DVec2, usize)> =
                sp.inner_uv.iter().map(|&uv| (uv, b.vertex(uv))).collect();
            let outer: Vec<(DVec2, usize)> =
                cs.iter().map(|&c| (starts[c].1, starts[c].2)).collect();
            let radial: Vec<usize> = (0..4).map(|k| b.cut(outer[k], inner[k])).collect();
            let ring: Vec<usize> = (0..4)
                .map(|k| b.cut(inner[k], inner[(k + 1) % 4]))
                .collect();
            let mut blocks = vec![b.block(ring.iter().map(|&e| fwd(e)).collect(), 1, 5)];
            let np = pieces.len();
            for k in 0..4 {
                let len = (cs[(k + 1) % 4] + np - cs[k]) % np;
                let mut l: Vec<LoopEdge> = (0..len).map(|j| pieces[(cs[k] + j) % np]).collect();
                l.push(fwd(radial[(k + 1) % 4]));
                l.push(back(ring[k]));
                l.push(back(radial[k]));
                blocks.push(b.block(l, k + 2, 5));
            }
            Some(blocks)
        }
        Layout::Ring {
            outer: oc,
            inner: ic,
        } => {
            let hole = sp.hole.as_ref()?;
            let n = oc.len();
            let cuts: Vec<usize> = (0..n)
                .map(|k| {
                    b.cut(
                        (vuv(lp, oc[k]), vid(lp, oc[k])),
                        (vuv(hole, ic[k]), vid(hole, ic[k])),
                    )
                })
                .collect();
            let blocks = (0..n)
                .map(|k| {
                    let mut l = run(lp, oc[k], oc[(k + 1) % n]);
                    l.push(fwd(cuts[(k + 1) % n]));
                    l.extend(reversed_run(run(hole, ic[k], ic[(k + 1) % n])));
                    l.push(back(cuts[k]));
                    b.block(l, k + 1, n)
                })
                .collect();
            Some(blocks)
        }
    }
}

/// Every face of `faces`, the ones a single map would mesh badly replaced by their blocks
/// (edges another face shares are never cut).
pub fn split_faces(faces: &[&Face], size: Option<f64>) -> Vec<Face> {
    use rayon::prelude::*;
    let Some(size) = size else {
        return faces.iter().map(|&f| f.clone()).collect();
    };
    let shared = shared_edges(faces);
    faces
        .par_iter()
        .enumerate()
        .map(
            |(k, &f)| match split(f, size, &|e| shared[k].contains(&e)) {
                Some(blocks) => blocks,
                None => vec![f.clone()],
            },
        )
        .collect::<Vec<_>>()
        .into_iter()
        .flatten()
        .collect()
}

/// Per face, its edges whose middle point is also the middle of another face's edge.
pub fn shared_edges(faces: &[&Face]) -> Vec<std::collections::HashSet<usize>> {
    let mids: Vec<Vec<(usize, DVec3)>> = faces
        .iter()
        .map(|f| {
            f.edges
                .iter()
                .enumerate()
                .map(|(e, edge)| {
                    let (a, b) = edge.curve.range();
                    let (p0, p1) = (f.vertices[edge.vertices.0], f.vertices[edge.vertices.1]);
                    let ta = edge.curve.nearest_param(p0, Some(a)).unwrap_or(a);
                    let tb = edge.curve.nearest_param(p1, Some(b)).unwrap_or(b);
                    let tb = if edge.vertices.0 == edge.vertices.1 {
                        b
                    } else {
                        tb
                    };
                    (e, edge.curve.eval(0.5 * (ta + tb)))
                })
                .collect()
        })
        .collect();
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in mids.iter().flatten().map(|m| m.1) {
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let tol = crate::shell::plan::JOIN_TOL * (hi - lo).length().max(1e-300);
    let mut all: Vec<(f64, usize, usize, DVec3)> = mids
        .iter()
        .enumerate()
        .flat_map(|(f, m)| m.iter().map(move |&(e, p)| (p.x, f, e, p)))
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = vec![std::collections::HashSet::new(); faces.len()];
    for i in 0..all.len() {
        for j in i + 1..all.len() {
            if all[j].0 - all[i].0 > tol {
                break;
            }
            if all[i].1 != all[j].1 && all[i].3.distance(all[j].3) <= tol {
                out[all[i].1].insert(all[i].2);
                out[all[j].1].insert(all[j].2);
            }
        }
    }
    out
}
