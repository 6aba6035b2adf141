//! The curves blocks add to a face: polylines in the surface's (u,v) (cuts and Coons iso-lines)
//! and parts of an edge's curve.

use crate::geometry::geom::{EdgeCurve, FaceSurface};
use glam::{DVec2, DVec3};
use std::sync::Arc;

/// A polyline in a surface's (u,v), as a 3D edge curve: t in 0..1 runs evenly over its
/// segments. Two points make a straight cut; more, a Coons iso-line.
pub(super) struct UvPath {
    pub surface: Arc<dyn FaceSurface>,
    pub pts: Vec<DVec2>,
}

impl UvPath {
    pub fn uv(&self, t: f64) -> DVec2 {
        let n = self.pts.len() - 1;
        let x = (t.clamp(0.0, 1.0) * n as f64).min(n as f64);
        let k = (x.floor() as usize).min(n.saturating_sub(1));
        self.pts[k].lerp(self.pts[(k + 1).min(n)], x - k as f64)
    }
}

impl EdgeCurve for UvPath {
    fn eval(&self, t: f64) -> DVec3 {
        self.surface.eval(self.uv(t))
    }

    fn range(&self) -> (f64, f64) {
        (0.0, 1.0)
    }

    fn nearest_param(&self, p: DVec3, _hint: Option<f64>) -> Option<f64> {
        // coarse samples, then golden-section search round the best
        let n = 64 * (self.pts.len() - 1).max(1);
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
pub(super) struct Trimmed {
    pub curve: Arc<dyn EdgeCurve>,
    pub lo: f64,
    pub hi: f64,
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
