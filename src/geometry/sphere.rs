//! A sphere face in a chart of its own (docs/method.md, "Poles"): the stereographic map from
//! the antipode of a direction inside the face. A sphere's (longitude, latitude) has two poles
//! where a whole parameter line is one point; a cap round a pole, or a face whose boundary runs
//! through one, has no mappable outline there. In this chart the face is a plain region of the
//! plane (a cap is a disc), every point but the antipode is regular, angles are the sphere's
//! (the map is conformal, so a good quad in the chart is a good quad on the sphere), and a
//! point is inverted in closed form.

use crate::geometry::geom::{FaceSurface, ParamBounds, SurfacePoint};
use glam::{DVec2, DVec3};
use std::sync::Arc;

/// `S(x, y) = C + R·G(w)`, `w = (x, y) / 2R`, `G(w) = ((1 − |w|²)·c + 2(w₁e₁ + w₂e₂)) / (1 + |w|²)`:
/// near the chart's origin a chart length is a length on the sphere.
#[derive(Clone, Debug)]
pub struct SphereChart {
    pub centre: DVec3,
    pub radius: f64,
    /// Unit direction of the chart's origin from the centre, and the frame round it
    /// (`e1 × e2 = c`, so the chart's normal points out of the sphere).
    pub c: DVec3,
    pub e1: DVec3,
    pub e2: DVec3,
}

impl SphereChart {
    /// The chart of the sphere (`centre`, `radius`) round the direction `c`.
    pub fn new(centre: DVec3, radius: f64, c: DVec3) -> SphereChart {
        let c = c.normalize();
        let e1 = c.any_orthonormal_vector();
        let e2 = c.cross(e1);
        SphereChart {
            centre,
            radius,
            c,
            e1,
            e2,
        }
    }

    /// The chart point of a point of the sphere (any point, projected along its radius).
    pub fn invert(&self, p: DVec3) -> DVec2 {
        let q = (p - self.centre).normalize_or_zero();
        let w = DVec2::new(q.dot(self.e1), q.dot(self.e2)) / (1.0 + q.dot(self.c)).max(1e-300);
        2.0 * self.radius * w
    }

    /// How far from the origin the chart reaches a point `angle` (radians) round the sphere.
    pub fn reach(&self, angle: f64) -> f64 {
        2.0 * self.radius * (0.5 * angle).tan()
    }

    /// G and its first derivatives at w.
    fn g(&self, w: DVec2) -> (DVec3, [DVec3; 2], f64) {
        let s = w.length_squared();
        let d = 1.0 + s;
        let g = ((1.0 - s) * self.c + 2.0 * (w.x * self.e1 + w.y * self.e2)) / d;
        let gi = |wi: f64, e: DVec3| (2.0 * e - 2.0 * wi * self.c - 2.0 * wi * g) / d;
        (g, [gi(w.x, self.e1), gi(w.y, self.e2)], d)
    }
}

impl FaceSurface for SphereChart {
    fn eval(&self, uv: DVec2) -> DVec3 {
        self.centre + self.radius * self.g(uv / (2.0 * self.radius)).0
    }

    fn derivs(&self, uv: DVec2) -> SurfacePoint {
        let r = self.radius;
        let w = uv / (2.0 * r);
        let (g, [g1, g2], d) = self.g(w);
        // G_ij = −(2δ_ij(c + G) + 2w_i·G_j + 2w_j·G_i) / (1 + |w|²)
        let cg = self.c + g;
        let g11 = -(2.0 * cg + 4.0 * w.x * g1) / d;
        let g12 = -(2.0 * w.x * g2 + 2.0 * w.y * g1) / d;
        let g22 = -(2.0 * cg + 4.0 * w.y * g2) / d;
        SurfacePoint {
            p: self.centre + r * g,
            su: 0.5 * g1,
            sv: 0.5 * g2,
            suu: g11 / (4.0 * r),
            suv: g12 / (4.0 * r),
            svv: g22 / (4.0 * r),
        }
    }

    fn normal(&self, uv: DVec2) -> DVec3 {
        (self.eval(uv) - self.centre).normalize()
    }

    fn periods(&self) -> (Option<f64>, Option<f64>) {
        (None, None)
    }

    fn bounds(&self) -> ParamBounds {
        (None, None)
    }

    fn global_nearest(&self, p: DVec3) -> Option<DVec2> {
        Some(self.invert(p))
    }
}

/// `Su × Sv` where the parametrisation is regular (its derivatives neither vanish nor run
/// near parallel, as they do at a pole), None elsewhere.
pub fn regular_normal(d: &SurfacePoint) -> Option<DVec3> {
    let n = d.su.cross(d.sv);
    (n.length() > 0.5 * d.su.length() * d.sv.length() && n.length() > 0.0).then_some(n)
}

/// The centre and radius of `surface` when it is a sphere, to rounding: the normal lines at
/// two regular points of `near` meet at the centre, and every
/// point of `near` is that far from it, its normal along the radius.
pub fn fit(surface: &Arc<dyn FaceSurface>, near: &[DVec2]) -> Option<(DVec3, f64)> {
    let regular: Vec<(DVec3, DVec3)> = near
        .iter()
        .step_by((near.len() / 64).max(1))
        .filter_map(|&uv| {
            let d = surface.derivs(uv);
            regular_normal(&d).map(|n| (d.p, n.normalize()))
        })
        .collect();
    let &(p, n) = regular.first()?;
    let &(q, m) = regular
        .iter()
        .max_by(|x, y| x.1.cross(n).length().total_cmp(&y.1.cross(n).length()))?;
    // the points nearest each other on the two normal lines p + s·n, q + t·m (a normal's
    // sense is not trusted: past a pole the parametrisation turns over)
    let (b, w) = (n.dot(m), p - q);
    let den = 1.0 - b * b;
    if den < 1e-12 {
        return None;
    }
    let (d, e) = (n.dot(w), m.dot(w));
    let s = (b * e - d) / den;
    let t = (e - b * d) / den;
    let centre = 0.5 * ((p + s * n) + (q + t * m));
    let radius = centre.distance(p);
    let tol = 1e-7 * radius.max(1e-300);
    let ok = regular.iter().all(|&(s, nn)| {
        (s.distance(centre) - radius).abs() <= tol && nn.cross(s - centre).length() <= 1e-6 * radius
    }) && near
        .iter()
        .step_by((near.len() / 24).max(1))
        .all(|&uv| (surface.eval(uv).distance(centre) - radius).abs() <= tol);
    (ok && radius > 0.0).then_some((centre, radius))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn chart() -> SphereChart {
        SphereChart::new(DVec3::new(1.0, -2.0, 0.5), 3.0, DVec3::new(0.3, 0.4, -0.8))
    }

    #[test]
    fn the_chart_is_on_the_sphere_conformal_and_inverted_exactly() {
        let s = chart();
        for uv in [
            DVec2::ZERO,
            DVec2::new(1e-9, 0.0),
            DVec2::new(0.1, -0.02),
            DVec2::new(2.0, 3.0),
            DVec2::new(-16.0, 14.5),
        ] {
            let d = s.derivs(uv);
            assert!((d.p.distance(s.centre) - 3.0).abs() < 1e-12);
            assert!(
                (s.invert(d.p) - uv).length() < 1e-9 * (1.0 + uv.length()),
                "{uv}"
            );
            // conformal: Su ⟂ Sv, |Su| = |Sv|
            assert!(d.su.dot(d.sv).abs() < 1e-12 * d.su.length_squared(), "{uv}");
            assert!(
                (d.su.length() - d.sv.length()).abs() < 1e-12 * d.su.length(),
                "{uv}"
            );
        }
        // lengths at the origin are the sphere's; the hemisphere's rim is 2R out
        assert!((s.derivs(DVec2::ZERO).su.length() - 1.0).abs() < 1e-12);
        let rim = s.eval(DVec2::new(s.reach(std::f64::consts::FRAC_PI_2), 0.0));
        assert!((rim - s.centre).dot(s.c).abs() < 1e-12);
    }

    #[test]
    fn derivatives_match_differences() {
        let s = chart();
        let h = 1e-5;
        for uv in [
            DVec2::new(1e-7, 2e-7),
            DVec2::new(0.03, 0.1),
            DVec2::new(2.5, -3.1),
        ] {
            let d = s.derivs(uv);
            let dx = s.derivs(uv + DVec2::X * h);
            let dy = s.derivs(uv + DVec2::Y * h);
            let fx = (s.eval(uv + DVec2::X * h) - s.eval(uv - DVec2::X * h)) / (2.0 * h);
            let fy = (s.eval(uv + DVec2::Y * h) - s.eval(uv - DVec2::Y * h)) / (2.0 * h);
            assert!(
                (d.su - fx).length() < 1e-8 && (d.sv - fy).length() < 1e-8,
                "{uv}"
            );
            assert!((d.suu - (dx.su - d.su) / h).length() < 1e-4, "{uv}");
            assert!((d.suv - (dx.sv - d.sv) / h).length() < 1e-4, "{uv}");
            assert!((d.svv - (dy.sv - d.sv) / h).length() < 1e-4, "{uv}");
            assert!(d.su.cross(d.sv).dot(d.p - s.centre) > 0.0);
        }
    }
}
