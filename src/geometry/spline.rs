//! An allocation-free B-spline / NURBS surface evaluator (Piegl & Tiller, A2.1 and A2.3).
//!
//! truck's evaluator allocates its basis functions on every call, which made surface evaluation
//! (~360 ns, ~970 ns with the normal) the bulk of meshing a large face. This one evaluates the
//! point and its first and second derivatives in one pass on the stack. It is checked against
//! truck's point and first derivatives, and its second derivatives against central differences
//! of truck's first: truck-geometry 0.5's `uuder` of a cubic B-spline came out at half the
//! finite-difference value, ours agrees with it. The global nearest-point search is ours too
//! ([`Lattice`]): truck's presearch was most of the time spent reading real CAD files.

// The loops follow the textbook's index notation (A2.3), which is easier to check against it.
#![allow(clippy::needless_range_loop)]

use crate::geometry::geom::{FaceSurface, Lattice, ParamBounds, SurfacePoint};
use glam::{DVec2, DVec3, DVec4};
use std::sync::Arc;

pub use crate::geometry::basis::MAX_DEGREE;
use crate::geometry::basis::{Basis, W};

/// A tensor-product B-spline (rational when `rational`) in homogeneous form (w·P, w).
pub struct FastSpline {
    /// The u and v directions' degrees, knots and span polynomials.
    bu: Basis,
    bv: Basis,
    /// Number of control points along v (the inner index).
    nv: usize,
    cp: Vec<DVec4>,
    rational: bool,
    /// The truck surface, for its periods and a normal where `Su × Sv` vanishes.
    fallback: Arc<dyn FaceSurface>,
    /// The start of a global point inversion, made on the first one.
    lattice: std::sync::OnceLock<Lattice>,
}

/// Lattice values along one direction: each knot span cut in a few (more when there are few
/// spans), some 64 in all, so a lattice node lies within a fraction of a span of every point.
fn lattice_values(p: usize, knots: &[f64]) -> Vec<f64> {
    let (a, b) = (knots[p], knots[knots.len() - p - 1]);
    let mut breaks: Vec<f64> = knots[p..knots.len() - p]
        .iter()
        .copied()
        .filter(|&k| k >= a && k <= b)
        .collect();
    breaks.dedup();
    if breaks.len() < 2 {
        return vec![a];
    }
    let spans = breaks.len() - 1;
    let per = (64 / spans).clamp(1, 8).max(p.min(4));
    let mut out = Vec::with_capacity(spans * per + 1);
    for w in breaks.windows(2) {
        out.extend((0..per).map(|k| w[0] + (w[1] - w[0]) * k as f64 / per as f64));
    }
    out.push(b);
    out
}

impl FastSpline {
    /// From a truck B-spline surface; None when its degree is above [`MAX_DEGREE`].
    pub fn from_bspline(
        s: &truck_modeling::BSplineSurface<truck_modeling::Point3>,
        fallback: Arc<dyn FaceSurface>,
    ) -> Option<FastSpline> {
        let (pu, pv) = s.degrees();
        let cps = s.control_points();
        let nv = cps.first()?.len();
        let cp = cps
            .iter()
            .flat_map(|row| row.iter().map(|p| DVec4::new(p.x, p.y, p.z, 1.0)))
            .collect();
        Self::new(pu, pv, s.knot_vecs(), nv, cp, false, fallback)
    }

    /// From a truck NURBS surface (homogeneous control points).
    pub fn from_nurbs(
        s: &truck_modeling::NurbsSurface<truck_modeling::Vector4>,
        fallback: Arc<dyn FaceSurface>,
    ) -> Option<FastSpline> {
        let b = s.non_rationalized();
        let (pu, pv) = b.degrees();
        let cps = b.control_points();
        let nv = cps.first()?.len();
        let cp = cps
            .iter()
            .flat_map(|row| row.iter().map(|p| DVec4::new(p.x, p.y, p.z, p.w)))
            .collect();
        Self::new(pu, pv, b.knot_vecs(), nv, cp, true, fallback)
    }

    fn new(
        pu: usize,
        pv: usize,
        kv: &(truck_modeling::KnotVec, truck_modeling::KnotVec),
        nv: usize,
        cp: Vec<DVec4>,
        rational: bool,
        fallback: Arc<dyn FaceSurface>,
    ) -> Option<FastSpline> {
        let (ku, kvv): (Vec<f64>, Vec<f64>) = (kv.0.to_vec(), kv.1.to_vec());
        let nu = cp.len() / nv.max(1);
        let ok = pu <= MAX_DEGREE
            && pv <= MAX_DEGREE
            && pu >= 1
            && pv >= 1
            && ku.len() == nu + pu + 1
            && kvv.len() == nv + pv + 1
            && ku.windows(2).all(|w| w[0] <= w[1])
            && kvv.windows(2).all(|w| w[0] <= w[1]);
        ok.then_some(FastSpline {
            bu: Basis::new(pu, ku),
            bv: Basis::new(pv, kvv),
            nv,
            cp,
            rational,
            fallback,
            lattice: Default::default(),
        })
    }

    /// Homogeneous point and derivatives: [A, Au, Av, Auu, Auv, Avv].
    #[inline(always)]
    fn homogeneous(&self, uv: DVec2, order: usize) -> [DVec4; 6] {
        let (su, sv) = (self.bu.span(uv.x), self.bv.span(uv.y));
        let bu = self.bu.ders(su, uv.x, order);
        let bv = self.bv.ders(sv, uv.y, order);
        self.tensor((su, &bu), (sv, &bv), order)
    }

    /// [`FastSpline::homogeneous`] from the spans and bases of u and v (eqn 10 of A3.5's form).
    #[inline]
    fn tensor(
        &self,
        (su, bu): (usize, &[[f64; W]; 3]),
        (sv, bv): (usize, &[[f64; W]; 3]),
        order: usize,
    ) -> [DVec4; 6] {
        self.along_u(bu, order, |a| {
            self.along_v(su - self.bu.p + a, (sv, bv), order)
        })
    }

    /// Control row `row`'s points summed over v, weighted by N_v and its derivatives to
    /// `order`: the inner half of the tensor sum.
    #[inline]
    fn along_v(&self, row: usize, (sv, bv): (usize, &[[f64; W]; 3]), order: usize) -> [DVec4; 3] {
        let first = row * self.nv + (sv - self.bv.p);
        let (mut t0, mut t1, mut t2) = (DVec4::ZERO, DVec4::ZERO, DVec4::ZERO);
        for b in 0..=self.bv.p {
            let c = self.cp[first + b];
            t0 += c * bv[0][b];
            if order > 0 {
                t1 += c * bv[1][b];
            }
            if order > 1 {
                t2 += c * bv[2][b];
            }
        }
        [t0, t1, t2]
    }

    /// The outer half of the tensor sum: the span's rows summed over v (`t(a)` for its a-th
    /// row, [`FastSpline::along_v`]) weighted by N_u and its derivatives.
    #[inline]
    fn along_u(
        &self,
        bu: &[[f64; W]; 3],
        order: usize,
        t: impl Fn(usize) -> [DVec4; 3],
    ) -> [DVec4; 6] {
        let mut out = [DVec4::ZERO; 6];
        for a in 0..=self.bu.p {
            let [t0, t1, t2] = t(a);
            out[0] += t0 * bu[0][a];
            if order > 0 {
                out[1] += t0 * bu[1][a];
                out[2] += t1 * bu[0][a];
            }
            if order > 1 {
                out[3] += t0 * bu[2][a];
                out[4] += t1 * bu[1][a];
                out[5] += t2 * bu[0][a];
            }
        }
        out
    }

    /// [A, Au, Av] (only A when `D` is 0): [`FastSpline::homogeneous`] to the first order with
    /// the bases on the stack where the sums read them, the same sums in the same order. Not
    /// `tensor` with filled bases: that took 20 % longer on a trimmed face (criterion
    /// floor/trimmed_point_normal_100k, 13.1 against 15.8 ms).
    #[inline(always)]
    fn homogeneous1<const D: usize>(&self, uv: DVec2) -> [DVec4; 3] {
        let (pu, pv) = (self.bu.p, self.bv.p);
        let (su, sv) = (self.bu.span(uv.x), self.bv.span(uv.y));
        let (mut nu, mut du, mut nv, mut dv) = ([0.0; W], [0.0; W], [0.0; W], [0.0; W]);
        self.bu.first(su, uv.x, D, &mut nu, &mut du);
        self.bv.first(sv, uv.y, D, &mut nv, &mut dv);
        let mut out = [DVec4::ZERO; 3];
        for a in 0..=pu {
            let first = (su - pu + a) * self.nv + (sv - pv);
            let row = &self.cp[first..=first + pv];
            let (mut t0, mut t1) = (DVec4::ZERO, DVec4::ZERO);
            for (b, &c) in row.iter().enumerate() {
                t0 += c * nv[b];
                if D > 0 {
                    t1 += c * dv[b];
                }
            }
            out[0] += t0 * nu[a];
            if D > 0 {
                out[1] += t0 * du[a];
                out[2] += t1 * nu[a];
            }
        }
        out
    }

    #[inline]
    fn derivs_impl(&self, uv: DVec2, order: usize) -> SurfacePoint {
        self.dehomogenise(&self.homogeneous(uv, order))
    }

    /// The point and derivatives from the homogeneous ones (the quotient rule when rational).
    #[inline]
    fn dehomogenise(&self, h: &[DVec4; 6]) -> SurfacePoint {
        let xyz = |v: DVec4| DVec3::new(v.x, v.y, v.z);
        if !self.rational {
            return SurfacePoint {
                p: xyz(h[0]),
                su: xyz(h[1]),
                sv: xyz(h[2]),
                suu: xyz(h[3]),
                suv: xyz(h[4]),
                svv: xyz(h[5]),
            };
        }
        // quotient rule on S = A / w
        let w = h[0].w;
        let p = xyz(h[0]) / w;
        let su = (xyz(h[1]) - p * h[1].w) / w;
        let sv = (xyz(h[2]) - p * h[2].w) / w;
        let suu = (xyz(h[3]) - su * (2.0 * h[1].w) - p * h[3].w) / w;
        let suv = (xyz(h[4]) - su * h[2].w - sv * h[1].w - p * h[4].w) / w;
        let svv = (xyz(h[5]) - sv * (2.0 * h[2].w) - p * h[5].w) / w;
        SurfacePoint {
            p,
            su,
            sv,
            suu,
            suv,
            svv,
        }
    }
}

impl FaceSurface for FastSpline {
    #[inline]
    fn eval(&self, uv: DVec2) -> DVec3 {
        let h = self.homogeneous1::<0>(uv)[0];
        DVec3::new(h.x, h.y, h.z) / if self.rational { h.w } else { 1.0 }
    }
    #[inline]
    fn derivs(&self, uv: DVec2) -> SurfacePoint {
        self.derivs_impl(uv, 2)
    }
    #[inline]
    fn normal(&self, uv: DVec2) -> DVec3 {
        self.eval_normal(uv).1
    }
    #[inline]
    fn eval_normal(&self, uv: DVec2) -> (DVec3, DVec3) {
        let [a, au, av] = self.homogeneous1::<1>(uv);
        let h = [a, au, av, DVec4::ZERO, DVec4::ZERO, DVec4::ZERO];
        self.point_normal(&self.dehomogenise(&h), uv)
    }
    /// Each column's span and basis found once, each row's once: a grid node costs the tensor
    /// sum alone.
    fn grid_rows<'a>(
        &'a self,
        us: &'a [f64],
    ) -> Box<dyn Fn(f64, &mut [DVec3], &mut [DVec3]) + Sync + 'a> {
        let cols: Vec<(usize, [[f64; W]; 3])> = us
            .iter()
            .map(|&u| {
                let su = self.bu.span(u);
                (su, self.bu.ders(su, u, 1))
            })
            .collect();
        // the control rows the columns' spans reach
        let first = cols.iter().map(|c| c.0 - self.bu.p).min().unwrap_or(0);
        let last = cols.iter().map(|c| c.0).max().unwrap_or(0);
        Box::new(move |v, p, n| {
            let sv = self.bv.span(v);
            let bv = self.bv.ders(sv, v, 1);
            // each control row summed over v once a grid row, not once a node: the same
            // sums in the same order as the tensor sum of each node
            let rows: Vec<[DVec4; 3]> = (first..=last.max(first))
                .map(|r| self.along_v(r, (sv, &bv), 1))
                .collect();
            for (k, (su, bu)) in cols.iter().enumerate() {
                let h = self.along_u(bu, 1, |a| rows[su - self.bu.p + a - first]);
                (p[k], n[k]) = self.point_normal(&self.dehomogenise(&h), DVec2::new(us[k], v));
            }
        })
    }
    fn periods(&self) -> (Option<f64>, Option<f64>) {
        self.fallback.periods()
    }
    fn bounds(&self) -> ParamBounds {
        (
            Some((
                self.bu.knots[self.bu.p],
                self.bu.knots[self.bu.knots.len() - self.bu.p - 1],
            )),
            Some((
                self.bv.knots[self.bv.p],
                self.bv.knots[self.bv.knots.len() - self.bv.p - 1],
            )),
        )
    }
    fn global_nearest(&self, p: DVec3) -> Option<DVec2> {
        let lattice = self.lattice.get_or_init(|| {
            let us = lattice_values(self.bu.p, &self.bu.knots);
            let vs = lattice_values(self.bv.p, &self.bv.knots);
            Lattice::new(self, &us, &vs)
        });
        lattice.nearest(self, p)
    }
}

impl FastSpline {
    /// The point, and the unit normal `Su × Sv` (the fallback's where that vanishes).
    #[inline]
    fn point_normal(&self, d: &SurfacePoint, uv: DVec2) -> (DVec3, DVec3) {
        let n = d.su.cross(d.sv);
        let l = n.length();
        (
            d.p,
            if l > 0.0 {
                n / l
            } else {
                self.fallback.normal(uv)
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::geom::TruckSurface;
    use truck_modeling::{BSplineSurface, KnotVec, NurbsSurface, Point3, Vector4};

    fn close(a: DVec3, b: DVec3, scale: f64) -> bool {
        (a - b).length() <= 1e-9 * scale.max(1.0)
    }

    fn check(fast: &FastSpline, slow: &dyn FaceSurface, range: (f64, f64, f64, f64)) {
        for i in 0..=12 {
            for j in 0..=12 {
                // off the knots, where second derivatives jump
                let uv = DVec2::new(
                    range.0 + (range.1 - range.0) * (i as f64 + 0.37) / 13.0,
                    range.2 + (range.3 - range.2) * (j as f64 + 0.41) / 13.0,
                );
                let (a, b) = (fast.derivs(uv), slow.derivs(uv));
                let s = a.p.length() + a.suu.length() + a.svv.length();
                assert!(close(a.p, b.p, s), "p at {uv}: {:?} vs {:?}", a.p, b.p);
                assert!(
                    close(a.su, b.su, s) && close(a.sv, b.sv, s),
                    "first derivatives at {uv}"
                );
                // second derivatives against central differences of truck's first derivatives
                // (truck 0.5's own uuder is off by a factor 2 on a cubic: see the module docs)
                let h = 1e-6;
                let du = DVec2::new(h, 0.0);
                let dv = DVec2::new(0.0, h);
                let fd_uu = (slow.derivs(uv + du).su - slow.derivs(uv - du).su) / (2.0 * h);
                let fd_uv = (slow.derivs(uv + dv).su - slow.derivs(uv - dv).su) / (2.0 * h);
                let fd_vv = (slow.derivs(uv + dv).sv - slow.derivs(uv - dv).sv) / (2.0 * h);
                let inside = uv.x > h && uv.x < range.1 - h && uv.y > h && uv.y < range.3 - h;
                if inside {
                    let tol = 1e-4 * s.max(1.0);
                    assert!(
                        (a.suu - fd_uu).length() < tol,
                        "suu at {uv}: {:?} vs {:?}",
                        a.suu,
                        fd_uu
                    );
                    assert!(
                        (a.suv - fd_uv).length() < tol,
                        "suv at {uv}: {:?} vs {:?}",
                        a.suv,
                        fd_uv
                    );
                    assert!(
                        (a.svv - fd_vv).length() < tol,
                        "svv at {uv}: {:?} vs {:?}",
                        a.svv,
                        fd_vv
                    );
                }
                assert!(close(fast.normal(uv), slow.normal(uv), 1.0));
                // the first-order path (span polynomials) is the full tensor's (A2.3)
                let (p1, n1) = fast.eval_normal(uv);
                assert!(
                    close(fast.eval(uv), a.p, s) && close(p1, a.p, s),
                    "eval at {uv}"
                );
                assert!(
                    close(n1, fast.point_normal(&a, uv).1, 1.0),
                    "normal at {uv}"
                );
            }
        }
        // whole grid rows, the columns' bases found once: the same points and normals, on
        // knots and at the ends too
        let mut us: Vec<f64> = (0..=12)
            .map(|i| range.0 + (range.1 - range.0) * (i as f64 + 0.37) / 13.0)
            .collect();
        us.extend([range.0, range.1, range.0 + 0.3 * (range.1 - range.0)]);
        let row = fast.grid_rows(&us);
        for j in 0..=13 {
            let v = range.2 + (range.3 - range.2) * j as f64 / 13.0;
            let (mut p, mut n) = (vec![DVec3::ZERO; us.len()], vec![DVec3::ZERO; us.len()]);
            row(v, &mut p, &mut n);
            for (k, &u) in us.iter().enumerate() {
                let uv = DVec2::new(u, v);
                // the row's sums are the node's own, in the same order
                assert_eq!((p[k], n[k]), fast.eval_normal(uv), "row node at {uv}");
                assert!(close(p[k], slow.eval(uv), 100.0), "row point at {uv}");
                assert!(close(n[k], slow.normal(uv), 1.0), "row normal at {uv}");
            }
        }
    }

    #[test]
    fn agrees_with_truck_on_a_cubic_by_quadratic_bspline() {
        let ku = KnotVec::from(vec![0.0, 0.0, 0.0, 0.0, 0.3, 0.7, 1.0, 1.0, 1.0, 1.0]);
        let kv = KnotVec::from(vec![0.0, 0.0, 0.0, 0.5, 2.0, 2.0, 2.0]);
        let cps: Vec<Vec<Point3>> = (0..6)
            .map(|i| {
                (0..4)
                    .map(|j| {
                        Point3::new(
                            i as f64 * 10.0,
                            j as f64 * 7.0,
                            ((i * 3 + j * 5) % 7) as f64,
                        )
                    })
                    .collect()
            })
            .collect();
        let s = BSplineSurface::new((ku, kv), cps);
        let slow: Arc<dyn FaceSurface> = Arc::new(TruckSurface::new(s.clone(), true));
        let fast = FastSpline::from_bspline(&s, slow.clone()).unwrap();
        check(&fast, slow.as_ref(), (0.0, 1.0, 0.0, 2.0));
    }

    #[test]
    fn agrees_with_truck_on_a_rational_surface() {
        let ku = KnotVec::from(vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]);
        let kv = KnotVec::from(vec![0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]);
        let cps: Vec<Vec<Vector4>> = (0..3)
            .map(|i| {
                (0..4)
                    .map(|j| {
                        let w = 1.0 + 0.3 * ((i + j) % 3) as f64;
                        Vector4::new(
                            i as f64 * 5.0 * w,
                            j as f64 * 4.0 * w,
                            (i * j) as f64 * w,
                            w,
                        )
                    })
                    .collect()
            })
            .collect();
        let s = NurbsSurface::new(BSplineSurface::new((ku, kv), cps));
        let slow: Arc<dyn FaceSurface> = Arc::new(TruckSurface::new(s.clone(), true));
        let fast = FastSpline::from_nurbs(&s, slow.clone()).unwrap();
        check(&fast, slow.as_ref(), (0.0, 1.0, 0.0, 1.0));
    }
}
