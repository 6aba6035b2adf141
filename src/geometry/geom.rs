//! Shared geometry: object-safe surface and curve traits over truck's types, point inversion.
//!
//! Every later stage sees surfaces and curves only through [`FaceSurface`] and [`EdgeCurve`],
//! so faces from STEP (truck-stepio) and faces built in code (truck-modeling) mesh alike.

use glam::{DVec2, DVec3};
use truck_geotrait::{
    BoundedCurve, ParametricCurve, ParametricSurface3D, SearchNearestParameter, D1, D2,
};
use truck_modeling::{Point3, Vector3};

/// cgmath point → glam.
#[inline]
pub fn v3(p: Point3) -> DVec3 {
    DVec3::new(p.x, p.y, p.z)
}

/// cgmath vector → glam.
#[inline]
pub fn d3(v: Vector3) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

#[inline]
fn p3(p: DVec3) -> Point3 {
    Point3::new(p.x, p.y, p.z)
}

/// Position and first and second derivatives of a surface at one (u,v).
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    pub p: DVec3,
    pub su: DVec3,
    pub sv: DVec3,
    pub suu: DVec3,
    pub suv: DVec3,
    pub svv: DVec3,
}

/// Bounded (u, v) parameter ranges; None where unbounded or periodic.
pub type ParamBounds = (Option<(f64, f64)>, Option<(f64, f64)>);

/// A parametric surface S(u,v) as the mesher needs it.
pub trait FaceSurface: Send + Sync {
    fn eval(&self, uv: DVec2) -> DVec3;
    fn derivs(&self, uv: DVec2) -> SurfacePoint;
    /// Unit normal of the parametrisation, `Su × Sv` normalised.
    fn normal(&self, uv: DVec2) -> DVec3;
    /// Point and unit normal together (one pass where the evaluator allows).
    fn eval_normal(&self, uv: DVec2) -> (DVec3, DVec3) {
        (self.eval(uv), self.normal(uv))
    }
    /// Points and unit normals of grid rows over the columns `us`: the evaluator's
    /// `row(v, p, n)` fills `p[k]`, `n[k]` at `(us[k], v)`. A tensor-product surface finds each
    /// column's basis once (the B-spline evaluator does); by default, node by node.
    #[allow(clippy::type_complexity)]
    fn grid_rows<'a>(
        &'a self,
        us: &'a [f64],
    ) -> Box<dyn Fn(f64, &mut [DVec3], &mut [DVec3]) + Sync + 'a> {
        Box::new(move |v, p, n| {
            for (k, &u) in us.iter().enumerate() {
                (p[k], n[k]) = self.eval_normal(DVec2::new(u, v));
            }
        })
    }
    /// Periods of u and v where the surface is closed in that direction.
    fn periods(&self) -> (Option<f64>, Option<f64>);
    /// Bounded parameter ranges (None where unbounded or periodic).
    fn bounds(&self) -> ParamBounds;
    /// A global nearest-point search without a hint (truck's presearch); used only to seed Newton.
    fn global_nearest(&self, p: DVec3) -> Option<DVec2>;
}

/// A 3D edge curve.
pub trait EdgeCurve: Send + Sync {
    fn eval(&self, t: f64) -> DVec3;
    /// The curve's own parameter range.
    fn range(&self) -> (f64, f64);
    /// Parameter of the nearest point (truck's search, seeded by a hint when given).
    fn nearest_param(&self, p: DVec3, hint: Option<f64>) -> Option<f64>;
}

/// Wraps any truck surface. `clamp` keeps point inversion inside the declared parameter range:
/// right for B-splines, wrong for planes and elementary surfaces, whose declared range is not
/// their real extent.
#[derive(Clone, Debug)]
pub struct TruckSurface<S> {
    pub surface: S,
    pub clamp: bool,
}

impl<S> TruckSurface<S> {
    pub fn new(surface: S, clamp: bool) -> Self {
        TruckSurface { surface, clamp }
    }
}

impl<S> FaceSurface for TruckSurface<S>
where
    S: ParametricSurface3D + SearchNearestParameter<D2, Point = Point3> + Send + Sync,
{
    #[inline]
    fn eval(&self, uv: DVec2) -> DVec3 {
        v3(self.surface.subs(uv.x, uv.y))
    }
    #[inline]
    fn derivs(&self, uv: DVec2) -> SurfacePoint {
        let (u, v) = (uv.x, uv.y);
        SurfacePoint {
            p: v3(self.surface.subs(u, v)),
            su: d3(self.surface.uder(u, v)),
            sv: d3(self.surface.vder(u, v)),
            suu: d3(self.surface.uuder(u, v)),
            suv: d3(self.surface.uvder(u, v)),
            svv: d3(self.surface.vvder(u, v)),
        }
    }
    #[inline]
    fn normal(&self, uv: DVec2) -> DVec3 {
        let n = d3(self.surface.uder(uv.x, uv.y)).cross(d3(self.surface.vder(uv.x, uv.y)));
        let l = n.length();
        if l > 0.0 {
            n / l
        } else {
            d3(self.surface.normal(uv.x, uv.y))
        }
    }
    fn periods(&self) -> (Option<f64>, Option<f64>) {
        (self.surface.u_period(), self.surface.v_period())
    }
    fn bounds(&self) -> ParamBounds {
        if !self.clamp {
            return (None, None);
        }
        let (ur, vr) = self.surface.try_range_tuple();
        let (up, vp) = self.periods();
        (ur.filter(|_| up.is_none()), vr.filter(|_| vp.is_none()))
    }
    fn global_nearest(&self, p: DVec3) -> Option<DVec2> {
        self.surface
            .search_nearest_parameter(p3(p), None, 100)
            .map(|(u, v)| DVec2::new(u, v))
    }
}

/// Wraps any truck curve.
#[derive(Clone, Debug)]
pub struct TruckCurve<C>(pub C);

impl<C> EdgeCurve for TruckCurve<C>
where
    C: ParametricCurve<Point = Point3, Vector = Vector3>
        + BoundedCurve
        + SearchNearestParameter<D1, Point = Point3>
        + Send
        + Sync,
{
    #[inline]
    fn eval(&self, t: f64) -> DVec3 {
        v3(self.0.subs(t))
    }
    fn range(&self) -> (f64, f64) {
        self.0.range_tuple()
    }
    fn nearest_param(&self, p: DVec3, hint: Option<f64>) -> Option<f64> {
        let (t0, t1) = self.range();
        let found = match hint {
            Some(h) => self.0.search_nearest_parameter(p3(p), h, 100),
            None => None,
        };
        found
            .or_else(|| self.0.search_nearest_parameter(p3(p), None, 100))
            .or_else(|| {
                // dense presearch, then truck's Newton from the best sample
                let n = 512;
                let best = (0..=n)
                    .map(|k| t0 + (t1 - t0) * k as f64 / n as f64)
                    .min_by(|a, b| {
                        let da = self.eval(*a).distance_squared(p);
                        let db = self.eval(*b).distance_squared(p);
                        da.total_cmp(&db)
                    })?;
                self.0
                    .search_nearest_parameter(p3(p), best, 100)
                    .or(Some(best))
            })
    }
}

/// Result of a point inversion.
#[derive(Clone, Copy, Debug)]
pub struct Projection {
    pub uv: DVec2,
    pub point: DVec3,
    /// Distance from the query point to `point`.
    pub distance: f64,
    pub iterations: usize,
    pub converged: bool,
}

/// Closest point on the surface by damped Newton on `(S − p)·Su = (S − p)·Sv = 0`, from `hint`.
///
/// Stops when the parameter step is below `1e-14` of the local scale; never leaves the bounded
/// parameter range of a non-periodic direction.
pub fn project(surface: &dyn FaceSurface, p: DVec3, hint: DVec2) -> Projection {
    let bounds = surface.bounds();
    let clamp = |uv: DVec2| {
        let mut uv = uv;
        if let Some((a, b)) = bounds.0 {
            uv.x = uv.x.clamp(a.min(b), a.max(b));
        }
        if let Some((a, b)) = bounds.1 {
            uv.y = uv.y.clamp(a.min(b), a.max(b));
        }
        uv
    };
    let mut uv = clamp(hint);
    let mut sp = surface.derivs(uv);
    let mut dist2 = sp.p.distance_squared(p);
    let mut converged = false;
    let mut iterations = 0;
    for it in 0..60 {
        iterations = it + 1;
        let d = sp.p - p;
        let f = DVec2::new(sp.su.dot(d), sp.sv.dot(d));
        let a = sp.su.dot(sp.su) + sp.suu.dot(d);
        let b = sp.su.dot(sp.sv) + sp.suv.dot(d);
        let c = sp.sv.dot(sp.sv) + sp.svv.dot(d);
        let det = a * c - b * b;
        // Newton step, or Gauss-Newton (first-order) when the Hessian is not positive definite
        let step = if det > 1e-300 && a > 0.0 {
            DVec2::new(c * f.x - b * f.y, a * f.y - b * f.x) / det
        } else {
            let (a0, b0, c0) = (sp.su.dot(sp.su), sp.su.dot(sp.sv), sp.sv.dot(sp.sv));
            let det0 = a0 * c0 - b0 * b0;
            if det0 <= 1e-300 {
                break;
            }
            DVec2::new(c0 * f.x - b0 * f.y, a0 * f.y - b0 * f.x) / det0
        };
        let scale = sp.su.length().max(sp.sv.length()).max(1e-300);
        let size = 1.0 + sp.p.length();
        // converged when the step moves the point by less than 1e-13 of its size
        if step.x.abs() * sp.su.length() + step.y.abs() * sp.sv.length() <= 1e-13 * size
            || step.abs().max_element() * scale < 1e-15
        {
            converged = true;
            break;
        }
        // damped: halve the step while the distance grows beyond rounding
        let slack = (1e-10 * size) * (1e-10 * size);
        let mut lambda = 1.0;
        let mut next = clamp(uv - step);
        let mut next_sp = surface.derivs(next);
        let mut next_d2 = next_sp.p.distance_squared(p);
        while next_d2 > dist2 + slack && lambda > 1e-6 {
            lambda *= 0.5;
            next = clamp(uv - step * lambda);
            next_sp = surface.derivs(next);
            next_d2 = next_sp.p.distance_squared(p);
        }
        if next_d2 > dist2 + slack {
            // no step along this direction gets closer: the nearest point to rounding (or a
            // fold Newton cannot leave); more halvings would only spend evaluations
            break;
        }
        let moved = (next - uv).abs();
        uv = next;
        sp = next_sp;
        dist2 = next_d2;
        if moved.x * sp.su.length() + moved.y * sp.sv.length() <= 1e-13 * size {
            converged = true;
            break;
        }
    }
    Projection {
        uv,
        point: sp.p,
        distance: sp.p.distance(p),
        iterations,
        converged,
    }
}

/// Point inversion seeded by the best node of an `n × n` grid over `domain` (min, max corners).
pub fn project_in_domain(
    surface: &dyn FaceSurface,
    p: DVec3,
    domain: (DVec2, DVec2),
    n: usize,
) -> Projection {
    let (lo, hi) = domain;
    let mut best = lo;
    let mut best_d = f64::INFINITY;
    for i in 0..=n {
        for j in 0..=n {
            let uv = lo + (hi - lo) * DVec2::new(i as f64 / n as f64, j as f64 / n as f64);
            let d = surface.eval(uv).distance_squared(p);
            if d < best_d {
                best_d = d;
                best = uv;
            }
        }
    }
    project(surface, p, best)
}

/// A surface's points on a lattice of its parameter domain, made once per surface: the start
/// of a global point inversion, a few thousand distance tests and Newton from the best nodes,
/// in place of truck's presearch (10⁴ evaluations that allocate, for every point).
pub struct Lattice {
    uv: Vec<DVec2>,
    p: Vec<DVec3>,
}

impl Lattice {
    /// The lattice `us × vs`.
    pub fn new(surface: &dyn FaceSurface, us: &[f64], vs: &[f64]) -> Lattice {
        let uv: Vec<DVec2> = us
            .iter()
            .flat_map(|&u| vs.iter().map(move |&v| DVec2::new(u, v)))
            .collect();
        let p = uv.iter().map(|&q| surface.eval(q)).collect();
        Lattice { uv, p }
    }

    /// The closest point of `surface` to `p`: Newton from each of the three nearest lattice
    /// nodes (a lattice can put the nearest node by the wrong fold), the best that came.
    pub fn nearest(&self, surface: &dyn FaceSurface, p: DVec3) -> Option<DVec2> {
        let mut best: [(f64, usize); 3] = [(f64::INFINITY, usize::MAX); 3];
        for (k, q) in self.p.iter().enumerate() {
            let d = q.distance_squared(p);
            if d < best[2].0 {
                best[2] = (d, k);
                best.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
            }
        }
        best.iter()
            .filter(|b| b.1 != usize::MAX)
            .map(|b| project(surface, p, self.uv[b.1]))
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
            .map(|pr| pr.uv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use truck_modeling::{Plane, Point3};

    #[test]
    fn projects_onto_a_plane() {
        let plane = Plane::new(
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        );
        let s = TruckSurface::new(plane, false);
        let pr = project(&s, DVec3::new(0.3, 0.7, 2.0), DVec2::ZERO);
        assert!(pr.converged);
        assert!((pr.uv - DVec2::new(0.3, 0.7)).length() < 1e-12);
        assert!((pr.distance - 2.0).abs() < 1e-12);
    }
}
