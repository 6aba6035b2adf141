//! Boundary curves in the face's (u,v) space with 3D arc-length tables, seams unwrapped.
//!
//! PCURVEs are dropped by truck-stepio, so each edge is sampled in 3D and every sample is
//! inverted onto the surface, hinted by the previous one (docs/ARCHITECTURE.md, "STEP import"). Walking the loop
//! continuously unwraps periodic directions, so a seamed cylinder becomes a rectangle.

use crate::geometry::geom::{project, project_in_domain, FaceSurface};
use crate::geometry::model::{Face, LoopEdge};
use glam::{DVec2, DVec3};

/// Samples per CAD edge. Arc length error of the polyline is O((π/N)²) for an arc.
pub const SAMPLES_PER_EDGE: usize = 192;

/// One boundary sample. `seg` describes the segment to the next sample: CAD edge and the
/// curve parameters at both ends, so a point inside it can be evaluated exactly.
#[derive(Clone, Copy, Debug)]
pub struct BPoint {
    pub uv: DVec2,
    pub p: DVec3,
    pub seg: Option<(usize, f64, f64)>,
}

/// A closed boundary loop of a face, sampled.
#[derive(Clone, Debug)]
pub struct SampledLoop {
    /// Samples; the loop closes from the last back to the first.
    pub pts: Vec<BPoint>,
    /// Index in `pts` of the start vertex of each loop edge, in loop order.
    pub vertex_at: Vec<usize>,
    pub edges: Vec<LoopEdge>,
    /// Signed area in (u,v); positive = counter-clockwise.
    pub area: f64,
    /// Largest distance between an edge sample and its inversion onto the surface.
    pub max_deviation: f64,
    /// false when the loop winds around a periodic direction instead of closing in (u,v).
    pub closes: bool,
}

/// Parameters of an oriented edge's start and end on its curve.
fn edge_param_range(face: &Face, le: LoopEdge) -> (f64, f64) {
    let edge = &face.edges[le.edge];
    let c = &edge.curve;
    let (a, b) = c.range();
    let (v0, v1) = edge.vertices;
    let (p0, p1) = (face.vertices[v0], face.vertices[v1]);
    let scale = 1e-6 * (1.0 + p0.length().max(p1.length()) + c.eval(a).distance(c.eval(b)));
    let (t0, t1) = if v0 == v1 {
        (a, b)
    } else {
        // B-spline edges are not trimmed to their vertices by truck-stepio: restrict here.
        let t0 = if c.eval(a).distance(p0) <= scale {
            a
        } else {
            c.nearest_param(p0, Some(a)).unwrap_or(a)
        };
        let t1 = if c.eval(b).distance(p1) <= scale {
            b
        } else {
            c.nearest_param(p1, Some(b)).unwrap_or(b)
        };
        (t0, t1)
    };
    if le.forward {
        (t0, t1)
    } else {
        (t1, t0)
    }
}

/// Sample every loop of a face and invert the samples onto the surface (once per face: the
/// samples are kept with it, [`Face::sampled`]).
pub fn sample_loops(face: &Face) -> Vec<SampledLoop> {
    match face.sampled.get_or_make(|| sample_loops_now(face)) {
        Some(loops) => loops.clone(),
        None => sample_loops_now(face),
    }
}

fn sample_loops_now(face: &Face) -> Vec<SampledLoop> {
    let surf: &dyn FaceSurface = face.surface.as_ref();
    let mut out = Vec::with_capacity(face.loops.len());
    for lp in &face.loops {
        let mut pts: Vec<BPoint> = Vec::with_capacity(lp.len() * SAMPLES_PER_EDGE);
        let mut vertex_at = Vec::with_capacity(lp.len());
        let mut hint: Option<DVec2> = None;
        let mut max_dev: f64 = 0.0;
        let mut last_distance = 0.0;
        for &le in lp {
            let (ta, tb) = edge_param_range(face, le);
            let curve = &face.edges[le.edge].curve;
            vertex_at.push(pts.len());
            // the (u,v) of the sample before the hint, on this edge: a linear predictor
            let mut before: Option<DVec2> = None;
            for k in 0..SAMPLES_PER_EDGE {
                let t = ta + (tb - ta) * k as f64 / SAMPLES_PER_EDGE as f64;
                let tn = ta + (tb - ta) * (k + 1) as f64 / SAMPLES_PER_EDGE as f64;
                let p = curve.eval(t);
                let mut pr = match (hint, surf.bounds()) {
                    (Some(h), _) => project(surf, p, before.map_or(h, |b| h + (h - b))),
                    // a bounded surface (B-spline): seed from a coarse grid over it
                    (None, (Some((u0, u1)), Some((v0, v1)))) => {
                        project_in_domain(surf, p, (DVec2::new(u0, v0), DVec2::new(u1, v1)), 16)
                    }
                    (None, _) => project(surf, p, surf.global_nearest(p).unwrap_or(DVec2::ZERO)),
                };
                // a poor hint (a jump): retry from a global search. An edge written off its
                // surface (by the exporter's tolerance, 1e-3 is common) is as far off at the
                // next sample: that is no jump
                if pr.distance > 1e-6 * (1.0 + p.length()) + 2.0 * last_distance {
                    if let Some(g) = surf.global_nearest(p) {
                        let g = unwrap_near(surf, g, hint.unwrap_or(g));
                        let alt = project(surf, p, g);
                        if alt.distance < pr.distance {
                            pr = alt;
                        }
                    }
                }
                let uv = match hint {
                    Some(h) => unwrap_near(surf, pr.uv, h),
                    None => pr.uv,
                };
                before = hint.filter(|_| k > 0);
                max_dev = max_dev.max(pr.distance);
                last_distance = pr.distance;
                hint = Some(uv);
                pts.push(BPoint {
                    uv,
                    p,
                    seg: Some((le.edge, t, tn)),
                });
            }
        }
        let area = signed_area(&pts);
        let closes = match (pts.first(), pts.last()) {
            (Some(a), Some(b)) => (unwrap_near(surf, a.uv, b.uv) - a.uv).length() < 1e-9,
            _ => false,
        };
        out.push(SampledLoop {
            closes,
            pts,
            vertex_at,
            edges: lp.clone(),
            area,
            max_deviation: max_dev,
        });
    }
    out
}

/// Is `uv` inside the closed polygon `poly` (even-odd rule)?
pub fn inside_polygon(poly: &[DVec2], uv: DVec2) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.y > uv.y) != (b.y > uv.y) {
            let x = a.x + (uv.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if uv.x < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Shift `uv` by whole periods so that it is nearest to `near`.
pub fn unwrap_near(surf: &dyn FaceSurface, uv: DVec2, near: DVec2) -> DVec2 {
    let (pu, pv) = surf.periods();
    let mut uv = uv;
    if let Some(p) = pu {
        uv.x -= ((uv.x - near.x) / p).round() * p;
    }
    if let Some(p) = pv {
        uv.y -= ((uv.y - near.y) / p).round() * p;
    }
    uv
}

fn signed_area(pts: &[BPoint]) -> f64 {
    let n = pts.len();
    let mut a = 0.0;
    for i in 0..n {
        let (p, q) = (pts[i].uv, pts[(i + 1) % n].uv);
        a += p.x * q.y - q.x * p.y;
    }
    0.5 * a
}

impl SampledLoop {
    /// Reverse the loop's direction (samples, segments, vertex starts, edges).
    pub fn reversed(&self) -> SampledLoop {
        let n = self.pts.len();
        // new point i = old point (n - i) mod n; the segment from new i to new i+1 is the old
        // segment from old (n-i-1) to old (n-i), traversed backwards.
        let pts: Vec<BPoint> = (0..n)
            .map(|i| {
                let old = (n - i) % n;
                let prev = (old + n - 1) % n;
                BPoint {
                    uv: self.pts[old].uv,
                    p: self.pts[old].p,
                    seg: self.pts[prev].seg.map(|(e, a, b)| (e, b, a)),
                }
            })
            .collect();
        let ne = self.vertex_at.len();
        // old edge k ran from old vertex_at[k] to old vertex_at[k+1]; reversed, edge k's end
        // vertex becomes a start: new index (n - old_vertex_at[k+1]) % n
        let mut vertex_at = Vec::with_capacity(ne);
        let mut edges = Vec::with_capacity(ne);
        for k in (0..ne).rev() {
            let end_old = self.vertex_at[(k + 1) % ne];
            vertex_at.push((n - end_old) % n);
            let le = self.edges[k];
            edges.push(LoopEdge {
                edge: le.edge,
                forward: !le.forward,
            });
        }
        SampledLoop {
            pts,
            vertex_at,
            edges,
            area: -self.area,
            max_deviation: self.max_deviation,
            closes: self.closes,
        }
    }

    /// The chain of samples from loop vertex `a` to loop vertex `b` (cyclic, inclusive).
    pub fn chain(&self, a: usize, b: usize) -> Chain {
        let n = self.pts.len();
        let start = self.vertex_at[a];
        let end = self.vertex_at[b];
        let mut len = (end + n - start) % n;
        if len == 0 {
            len = n;
        }
        let mut pts: Vec<BPoint> = (0..=len).map(|k| self.pts[(start + k) % n]).collect();
        if let Some(last) = pts.last_mut() {
            last.seg = None;
        }
        Chain::new(pts)
    }
}

/// A boundary curve in (u,v): a polyline of samples with its 3D arc length table.
#[derive(Clone, Debug)]
pub struct Chain {
    pub pts: Vec<BPoint>,
    /// Cumulative 3D arc length at each sample.
    pub arc: Vec<f64>,
}

impl Chain {
    pub fn new(pts: Vec<BPoint>) -> Chain {
        let mut arc = Vec::with_capacity(pts.len());
        let mut acc = 0.0;
        for (k, p) in pts.iter().enumerate() {
            if k > 0 {
                acc += p.p.distance(pts[k - 1].p);
            }
            arc.push(acc);
        }
        Chain { pts, arc }
    }

    /// A straight line in (u,v) from `a` to `b`, sampled on the surface (tri-primitive spokes).
    pub fn uv_line(surf: &dyn FaceSurface, a: DVec2, b: DVec2, n: usize) -> Chain {
        let pts = (0..=n)
            .map(|k| {
                let uv = a.lerp(b, k as f64 / n as f64);
                BPoint {
                    uv,
                    p: surf.eval(uv),
                    seg: None,
                }
            })
            .collect();
        Chain::new(pts)
    }

    /// 3D length.
    pub fn length(&self) -> f64 {
        *self.arc.last().unwrap_or(&0.0)
    }

    pub fn reversed(&self) -> Chain {
        let n = self.pts.len();
        let pts = (0..n)
            .map(|i| {
                let old = n - 1 - i;
                BPoint {
                    uv: self.pts[old].uv,
                    p: self.pts[old].p,
                    seg: if old == 0 {
                        None
                    } else {
                        self.pts[old - 1].seg.map(|(e, a, b)| (e, b, a))
                    },
                }
            })
            .collect();
        Chain::new(pts)
    }

    /// Segment index and local coordinate of arc fraction `f` (clamped to the end segments,
    /// where λ may leave [0,1] so that evaluation extrapolates linearly).
    #[inline]
    fn locate(&self, f: f64) -> (usize, f64) {
        let n = self.pts.len();
        if n < 2 {
            return (0, 0.0);
        }
        let target = f * self.length();
        // first index with arc > target
        let k = self.arc.partition_point(|&a| a <= target);
        let k = k.clamp(1, n - 1) - 1;
        let l = self.arc[k + 1] - self.arc[k];
        let lambda = if l > 0.0 {
            (target - self.arc[k]) / l
        } else {
            0.0
        };
        (k, lambda)
    }

    /// (u,v) at arc fraction `f`, piecewise linear.
    #[inline]
    pub fn uv_at(&self, f: f64) -> DVec2 {
        if self.pts.len() < 2 {
            return self.pts.first().map(|p| p.uv).unwrap_or(DVec2::ZERO);
        }
        let (k, l) = self.locate(f);
        self.pts[k].uv.lerp(self.pts[k + 1].uv, l)
    }

    /// (u,v) and d(u,v)/df at arc fraction `f`.
    #[inline]
    pub fn uv_and_tangent(&self, f: f64) -> (DVec2, DVec2) {
        if self.pts.len() < 2 {
            return (self.uv_at(f), DVec2::ZERO);
        }
        let (k, l) = self.locate(f);
        let (a, b) = (self.pts[k].uv, self.pts[k + 1].uv);
        let df = (self.arc[k + 1] - self.arc[k]) / self.length().max(f64::MIN_POSITIVE);
        let d = if df > 0.0 { (b - a) / df } else { DVec2::ZERO };
        (a.lerp(b, l), d)
    }

    /// The exact boundary point at arc fraction `f`: on the CAD curve when the segment has one,
    /// inverted onto the surface; otherwise the polyline in (u,v) mapped by the surface.
    pub fn exact_at(&self, f: f64, surf: &dyn FaceSurface, face: Option<&Face>) -> (DVec2, DVec3) {
        let n = self.pts.len();
        if n < 2 {
            let p = self.pts[0];
            return (p.uv, p.p);
        }
        let f = f.clamp(0.0, 1.0);
        if f <= 0.0 {
            return (self.pts[0].uv, self.pts[0].p);
        }
        if f >= 1.0 {
            return (self.pts[n - 1].uv, self.pts[n - 1].p);
        }
        let (k, l) = self.locate(f);
        let uv0 = self.pts[k].uv.lerp(self.pts[k + 1].uv, l);
        match (self.pts[k].seg, face) {
            (Some((e, ta, tb)), Some(face)) => {
                let p = face.edges[e].curve.eval(ta + (tb - ta) * l);
                let pr = project(surf, p, uv0);
                (unwrap_near(surf, pr.uv, uv0), p)
            }
            _ => (uv0, surf.eval(uv0)),
        }
    }
}

impl Chain {
    /// The sample at arc fraction `f`, interpolated, keeping the CAD segment for exact evaluation.
    pub fn point_at(&self, f: f64) -> BPoint {
        let n = self.pts.len();
        if n < 2 || f <= 0.0 {
            return self.pts[0];
        }
        if f >= 1.0 {
            return self.pts[n - 1];
        }
        let (k, l) = self.locate(f);
        let (a, b) = (self.pts[k], self.pts[k + 1]);
        BPoint {
            uv: a.uv.lerp(b.uv, l),
            p: a.p.lerp(b.p, l),
            seg: a.seg.map(|(e, ta, tb)| (e, ta + (tb - ta) * l, tb)),
        }
    }

    /// The part of the chain between arc fractions `f0 < f1`, its ends evaluated exactly.
    pub fn sub(&self, f0: f64, f1: f64, surf: &dyn FaceSurface, face: Option<&Face>) -> Chain {
        let mut start = self.point_at(f0);
        let mut end = self.point_at(f1);
        let (uv0, p0) = self.exact_at(f0, surf, face);
        let (uv1, p1) = self.exact_at(f1, surf, face);
        (start.uv, start.p) = (uv0, p0);
        (end.uv, end.p) = (uv1, p1);
        let (a0, a1) = (f0 * self.length(), f1 * self.length());
        let mut pts = vec![start];
        for k in 0..self.pts.len() {
            if self.arc[k] > a0 && self.arc[k] < a1 {
                pts.push(self.pts[k]);
            }
        }
        // the last interior sample's segment ends at `end`
        end.seg = None;
        if let Some(last) = pts.last_mut() {
            if let Some((e, ta, _)) = last.seg {
                // f1 lies in the segment that starts at the last interior sample
                let tb = match self.point_at(f1).seg {
                    Some((e2, t, _)) if e2 == e => t,
                    _ => ta,
                };
                last.seg = Some((e, ta, tb));
            }
        }
        pts.push(end);
        Chain::new(pts)
    }
}

impl Chain {
    /// Arc fraction of the point of the chain nearest to `p` (in 3D, over the polyline).
    pub fn nearest_fraction(&self, p: DVec3) -> f64 {
        let len = self.length().max(f64::MIN_POSITIVE);
        let mut best = (f64::INFINITY, 0.0);
        for k in 0..self.pts.len().saturating_sub(1) {
            let (a, b) = (self.pts[k].p, self.pts[k + 1].p);
            let ab = b - a;
            let l2 = ab.length_squared();
            let lam = if l2 > 0.0 {
                ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = (a + ab * lam).distance_squared(p);
            if d < best.0 {
                best = (
                    d,
                    (self.arc[k] + lam * (self.arc[k + 1] - self.arc[k])) / len,
                );
            }
        }
        best.1
    }
}
