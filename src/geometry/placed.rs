//! A face moved by an assembly placement: its surface and curves seen through an affine map
//! (docs/ARCHITECTURE.md, "STEP import": instances). The shape is converted once per product
//! and placed per instance, so a part used four times costs one conversion.

use crate::geometry::geom::{EdgeCurve, FaceSurface, ParamBounds, SurfacePoint};
use crate::geometry::model::{Edge, Face};
use glam::{DAffine3, DMat3, DVec2, DVec3};
use std::sync::Arc;

/// A placement and what it needs to map normals and to go back.
#[derive(Clone, Copy, Debug)]
struct Map {
    to: DAffine3,
    back: DAffine3,
    /// Normals map by the inverse transpose (the rotation itself for a rigid placement).
    normals: DMat3,
}

impl Map {
    fn new(to: DAffine3) -> Map {
        Map {
            to,
            back: to.inverse(),
            normals: to.matrix3.inverse().transpose(),
        }
    }
    #[inline]
    fn point(&self, p: DVec3) -> DVec3 {
        self.to.transform_point3(p)
    }
    #[inline]
    fn vector(&self, v: DVec3) -> DVec3 {
        self.to.transform_vector3(v)
    }
    /// A unit normal of the parametrisation (`Su × Sv`), which a mirror turns over.
    #[inline]
    fn normal(&self, n: DVec3) -> DVec3 {
        let m = (self.normals * n).normalize_or_zero();
        if self.to.matrix3.determinant() < 0.0 {
            -m
        } else {
            m
        }
    }
}

struct PlacedSurface {
    inner: Arc<dyn FaceSurface>,
    map: Map,
}

impl FaceSurface for PlacedSurface {
    fn eval(&self, uv: DVec2) -> DVec3 {
        self.map.point(self.inner.eval(uv))
    }
    fn derivs(&self, uv: DVec2) -> SurfacePoint {
        let d = self.inner.derivs(uv);
        let v = |x| self.map.vector(x);
        SurfacePoint {
            p: self.map.point(d.p),
            su: v(d.su),
            sv: v(d.sv),
            suu: v(d.suu),
            suv: v(d.suv),
            svv: v(d.svv),
        }
    }
    fn normal(&self, uv: DVec2) -> DVec3 {
        self.map.normal(self.inner.normal(uv))
    }
    fn eval_normal(&self, uv: DVec2) -> (DVec3, DVec3) {
        let (p, n) = self.inner.eval_normal(uv);
        (self.map.point(p), self.map.normal(n))
    }
    fn grid_rows<'a>(
        &'a self,
        us: &'a [f64],
    ) -> Box<dyn Fn(f64, &mut [DVec3], &mut [DVec3]) + Sync + 'a> {
        let rows = self.inner.grid_rows(us);
        let map = self.map;
        Box::new(move |v, p, n| {
            rows(v, p, n);
            for (p, n) in p.iter_mut().zip(n.iter_mut()) {
                *p = map.point(*p);
                *n = map.normal(*n);
            }
        })
    }
    fn periods(&self) -> (Option<f64>, Option<f64>) {
        self.inner.periods()
    }
    fn bounds(&self) -> ParamBounds {
        self.inner.bounds()
    }
    fn global_nearest(&self, p: DVec3) -> Option<DVec2> {
        self.inner.global_nearest(self.map.back.transform_point3(p))
    }
}

struct PlacedCurve {
    inner: Arc<dyn EdgeCurve>,
    map: Map,
}

impl EdgeCurve for PlacedCurve {
    fn eval(&self, t: f64) -> DVec3 {
        self.map.point(self.inner.eval(t))
    }
    fn range(&self) -> (f64, f64) {
        self.inner.range()
    }
    fn nearest_param(&self, p: DVec3, hint: Option<f64>) -> Option<f64> {
        self.inner
            .nearest_param(self.map.back.transform_point3(p), hint)
    }
}

/// `face` moved by `to` (an invertible affine map, rigid for STEP placements), numbered `index`.
/// A mirror turns the parametrisation's normal over, so the face's orientation flag flips with it.
pub fn place(face: &Face, to: DAffine3, index: usize) -> Face {
    let map = Map::new(to);
    Face {
        index,
        step_id: face.step_id,
        kind: face.kind.clone(),
        tolerance: face.tolerance,
        surface: Arc::new(PlacedSurface {
            inner: face.surface.clone(),
            map,
        }),
        vertices: face.vertices.iter().map(|&p| map.point(p)).collect(),
        edges: face
            .edges
            .iter()
            .map(|e| Edge {
                curve: Arc::new(PlacedCurve {
                    inner: e.curve.clone(),
                    map,
                }),
                vertices: e.vertices,
            })
            .collect(),
        loops: face.loops.clone(),
        orientation: face.orientation ^ (to.matrix3.determinant() < 0.0),
        block: face.block,
        corners: face.corners,
        sampled: Default::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// A placed face is the face moved: points, derivatives, normals and inversion agree with
    /// the map applied to the unplaced face's.
    #[test]
    fn a_placed_face_is_the_face_moved() {
        let m = crate::cad::step::read(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/models/trimmed_bspline.step"
        )))
        .unwrap();
        let f = &m.faces[0];
        let to = DAffine3::from_rotation_translation(
            glam::DQuat::from_axis_angle(DVec3::new(1.0, 2.0, 3.0).normalize(), 0.7),
            DVec3::new(200.0, -30.0, 5.0),
        );
        let g = place(f, to, 7);
        assert_eq!((g.index, g.step_id), (7, f.step_id));
        let uv = DVec2::new(0.3, 0.6);
        let (a, b) = (f.surface.derivs(uv), g.surface.derivs(uv));
        assert!((to.transform_point3(a.p) - b.p).length() < 1e-9);
        assert!((to.transform_vector3(a.su) - b.su).length() < 1e-9);
        let n = b.su.cross(b.sv).normalize();
        assert!((g.surface.normal(uv) - n).length() < 1e-9);
        assert!((to.transform_vector3(f.surface.normal(uv)) - n).length() < 1e-9);
        for (p, q) in f.vertices.iter().zip(&g.vertices) {
            assert!((to.transform_point3(*p) - *q).length() < 1e-9);
        }
        let e = &g.edges[0];
        let t = 0.5 * (e.curve.range().0 + e.curve.range().1);
        let back = e.curve.nearest_param(e.curve.eval(t), None).unwrap();
        assert!((e.curve.eval(back) - e.curve.eval(t)).length() < 1e-6);
        // a mirror keeps Su × Sv as the normal and flips the orientation flag
        let mirror = DAffine3::from_scale(DVec3::new(1.0, 1.0, -1.0));
        let h = place(f, mirror, 0);
        let d = h.surface.derivs(uv);
        assert!((h.surface.normal(uv) - d.su.cross(d.sv).normalize()).length() < 1e-9);
        assert_eq!(h.orientation, !f.orientation);
    }
}
