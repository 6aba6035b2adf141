//! A B-spline surface that closes on itself in u or v without saying so (docs/method.md,
//! "Seams"): I-DEAS and others write a cylinder band as a B-spline whose first and last
//! control columns coincide, bounded by its two circles and a seam run both ways. Read as
//! bounded, the loop's samples pile up at either end of the range and the face has no area in
//! (u,v); read as periodic, the loop unwraps into the rectangle it is.

use crate::geometry::geom::{FaceSurface, ParamBounds, SurfacePoint};
use glam::{DVec2, DVec3};
use std::sync::Arc;

/// `inner` with its direction `dir` (0 = u, 1 = v) periodic over its bounded range.
pub struct Closed {
    inner: Arc<dyn FaceSurface>,
    dir: usize,
    lo: f64,
    period: f64,
}

impl Closed {
    /// `surface` as periodic in each bounded direction whose two boundary lines coincide
    /// (at 33 points, within 1e-9 of the surface's size); None when neither does.
    pub fn of(surface: &Arc<dyn FaceSurface>) -> Option<Closed> {
        let (pu, pv) = surface.periods();
        let (bu, bv) = surface.bounds();
        let ((u0, u1), (v0, v1)) = (bu?, bv?);
        if pu.is_some() || pv.is_some() {
            return None;
        }
        let n = 32;
        let at = |t: f64, a: f64, b: f64| a + (b - a) * t;
        let corners = [(u0, v0), (u1, v0), (u0, v1), (u1, v1)];
        let size = corners
            .iter()
            .map(|&(u, v)| surface.eval(DVec2::new(u, v)))
            .fold(0.0_f64, |m, p| m.max(p.length()))
            + surface
                .eval(DVec2::new(u0, v0))
                .distance(surface.eval(DVec2::new(u1, v1)));
        let tol = 1e-9 * size.max(1e-300);
        let closes = |dir: usize| {
            (0..=n).all(|k| {
                let t = k as f64 / n as f64;
                let (a, b) = match dir {
                    0 => (DVec2::new(u0, at(t, v0, v1)), DVec2::new(u1, at(t, v0, v1))),
                    _ => (DVec2::new(at(t, u0, u1), v0), DVec2::new(at(t, u0, u1), v1)),
                };
                surface.eval(a).distance(surface.eval(b)) <= tol
            })
        };
        // a side that is one point (a pole) does not make the surface closed across it
        let spread = |dir: usize| {
            let ends = (0..=n).map(|k| {
                let t = k as f64 / n as f64;
                match dir {
                    0 => surface.eval(DVec2::new(u0, at(t, v0, v1))),
                    _ => surface.eval(DVec2::new(at(t, u0, u1), v0)),
                }
            });
            let first = surface.eval(DVec2::new(u0, v0));
            ends.fold(0.0_f64, |m, p| m.max(p.distance(first)))
        };
        let dir = (0..2).find(|&d| closes(d) && spread(d) > 1e3 * tol)?;
        let (lo, hi) = if dir == 0 { (u0, u1) } else { (v0, v1) };
        (hi > lo).then(|| Closed {
            inner: surface.clone(),
            dir,
            lo,
            period: hi - lo,
        })
    }

    fn wrap(&self, uv: DVec2) -> DVec2 {
        let mut uv = uv;
        uv[self.dir] = self.lo + (uv[self.dir] - self.lo).rem_euclid(self.period);
        uv
    }
}

impl FaceSurface for Closed {
    fn eval(&self, uv: DVec2) -> DVec3 {
        self.inner.eval(self.wrap(uv))
    }

    fn derivs(&self, uv: DVec2) -> SurfacePoint {
        self.inner.derivs(self.wrap(uv))
    }

    fn normal(&self, uv: DVec2) -> DVec3 {
        self.inner.normal(self.wrap(uv))
    }

    fn eval_normal(&self, uv: DVec2) -> (DVec3, DVec3) {
        self.inner.eval_normal(self.wrap(uv))
    }

    fn periods(&self) -> (Option<f64>, Option<f64>) {
        match self.dir {
            0 => (Some(self.period), None),
            _ => (None, Some(self.period)),
        }
    }

    fn bounds(&self) -> ParamBounds {
        let (bu, bv) = self.inner.bounds();
        match self.dir {
            0 => (None, bv),
            _ => (bu, None),
        }
    }

    fn global_nearest(&self, p: DVec3) -> Option<DVec2> {
        self.inner.global_nearest(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::geom::TruckSurface;
    use truck_modeling::{BSplineSurface, KnotVec, Point3};

    /// A square tube 20 high: degree 1 round a square in u (its first and last control
    /// columns one, when `closed`), a line up in v.
    fn tube(closed: bool) -> Arc<dyn FaceSurface> {
        let mut square = [
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (0.0, 0.0),
        ];
        if !closed {
            square[4] = (0.0, 2.0);
        }
        let ku = KnotVec::from(vec![0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 4.0]);
        let kv = KnotVec::from(vec![0.0, 0.0, 1.0, 1.0]);
        let cps = square
            .iter()
            .map(|&(x, y)| vec![Point3::new(x, y, 0.0), Point3::new(x, y, 20.0)])
            .collect();
        Arc::new(TruckSurface::new(BSplineSurface::new((ku, kv), cps), true))
    }

    #[test]
    fn a_tube_closed_in_u_is_periodic_there_and_an_open_one_is_not() {
        let s = tube(true);
        let c = Closed::of(&s).expect("closed in u");
        assert_eq!(c.periods(), (Some(4.0), None));
        assert_eq!(c.bounds().0, None);
        for u in [-3.5f64, 0.5, 4.5, 9.25] {
            let inside = DVec2::new(u.rem_euclid(4.0), 0.3);
            assert!(c.eval(DVec2::new(u, 0.3)).distance(s.eval(inside)) < 1e-12);
        }
        assert!(Closed::of(&tube(false)).is_none());
    }
}
