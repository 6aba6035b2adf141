//! Hyperbolas and parabolas as exact rational quadratic B-splines, before truck-stepio sees them
//! (docs/ARCHITECTURE.md, "STEP import": conics).
//!
//! truck-stepio trims an edge on a hyperbola or parabola by a nearest-point search whose quartic
//! solver can run without end, and it converts a parabola as a hyperbola. Every edge on such a
//! conic has its ends at vertices, so the arc they span is known in closed form: the conic
//! entity is replaced by one rational quadratic Bézier over the span of all its edges (exact
//! for an arc of a conic), which truck reads and trims like any B-spline.

use crate::cad::params::{args, real, reference, simple};
use glam::{DMat3, DVec3};
use ruststep::ast::{EntityInstance, Name, Parameter, Record, SubSuperRecord};
use std::collections::{HashMap, HashSet};

/// A conic in its placement: centre, unit axes x and y, and its shape.
struct Conic {
    c: DVec3,
    x: DVec3,
    y: DVec3,
    kind: Kind,
}

enum Kind {
    /// `c + a cosh(t) x + b sinh(t) y`
    Hyperbola { a: f64, b: f64 },
    /// `c + f (t² x + 2 t y)`
    Parabola { f: f64 },
}

impl Conic {
    fn at(&self, t: f64) -> DVec3 {
        match self.kind {
            Kind::Hyperbola { a, b } => self.c + a * t.cosh() * self.x + b * t.sinh() * self.y,
            Kind::Parabola { f } => self.c + f * (t * t * self.x + 2.0 * t * self.y),
        }
    }
    /// The parameter of a point on the conic (closed form, from its y coordinate).
    fn param(&self, p: DVec3) -> f64 {
        let y = (p - self.c).dot(self.y);
        match self.kind {
            Kind::Hyperbola { b, .. } => (y / b).asinh(),
            Kind::Parabola { f } => y / (2.0 * f),
        }
    }
    /// The three control points and weights of the arc [t0, t1] as a rational quadratic Bézier:
    /// the middle point where the end tangents meet.
    fn bezier(&self, t0: f64, t1: f64) -> ([DVec3; 3], [f64; 3]) {
        let (p0, p2) = (self.at(t0), self.at(t1));
        match self.kind {
            Kind::Hyperbola { a, b } => {
                let (m, h) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
                let p1 = self.c + (a * m.cosh() * self.x + b * m.sinh() * self.y) / h.cosh();
                ([p0, p1, p2], [1.0, h.cosh(), 1.0])
            }
            Kind::Parabola { f } => {
                let p1 = self.c + f * (t0 * t1 * self.x + (t0 + t1) * self.y);
                ([p0, p1, p2], [1.0, 1.0, 1.0])
            }
        }
    }
}

/// The widest hyperbola arc kept (cosh 30 ≈ 5e12): beyond it the file's conic is not a shape.
const MAX_SPAN: f64 = 60.0;

/// The simple entities of a DATA section by id.
pub(crate) struct Simple<'e> {
    entities: &'e [EntityInstance],
    at: HashMap<u64, usize>,
}

impl<'e> Simple<'e> {
    pub(crate) fn new(entities: &'e [EntityInstance]) -> Simple<'e> {
        let at = entities
            .iter()
            .enumerate()
            .filter_map(|(k, e)| simple(e).map(|(id, _)| (id, k)))
            .collect();
        Simple { entities, at }
    }
    pub(crate) fn rec(&self, id: u64) -> Option<&'e Record> {
        simple(&self.entities[*self.at.get(&id)?]).map(|x| x.1)
    }
    /// The three reals of a CARTESIAN_POINT or DIRECTION.
    pub(crate) fn triple(&self, id: Option<u64>) -> Option<DVec3> {
        let r = self.rec(id?)?;
        match args(r).get(1)? {
            Parameter::List(v) if v.len() == 3 => Some(DVec3::new(
                real(v.first())?,
                real(v.get(1))?,
                real(v.get(2))?,
            )),
            _ => None,
        }
        .filter(|p| p.is_finite())
    }
    fn vertex(&self, id: Option<u64>) -> Option<DVec3> {
        let r = self.rec(id?)?;
        (r.name == "VERTEX_POINT").then_some(())?;
        self.triple(reference(args(r).get(1)))
    }

    /// The vertices of every edge on one of `conics` (directly, or through a surface or seam
    /// curve), by conic.
    fn ends(&self, conics: &HashSet<u64>) -> HashMap<u64, Vec<DVec3>> {
        let mut ends: HashMap<u64, Vec<DVec3>> = HashMap::new();
        for (_, e) in self.entities.iter().filter_map(simple) {
            if e.name != "EDGE_CURVE" {
                continue;
            }
            let a = args(e);
            let mut curve = reference(a.get(3));
            if let Some(r) = curve.and_then(|c| self.rec(c)) {
                if r.name == "SURFACE_CURVE" || r.name == "SEAM_CURVE" {
                    curve = reference(args(r).get(1));
                }
            }
            let Some(c) = curve.filter(|c| conics.contains(c)) else {
                continue;
            };
            for v in [a.get(1), a.get(2)] {
                if let Some(p) = self.vertex(reference(v)) {
                    ends.entry(c).or_default().push(p);
                }
            }
        }
        ends
    }

    /// A placement's origin and axes (z along its axis, x its reference direction made normal
    /// to it; ISO 10303-42's defaults where one is unset).
    pub(crate) fn frame(&self, id: u64) -> Option<(DVec3, DMat3)> {
        let pa = args(self.rec(id)?);
        let c = self.triple(reference(pa.get(1)))?;
        let dir = |k: usize, or: DVec3| match reference(pa.get(k)) {
            Some(d) => self.triple(Some(d)).and_then(|v| v.try_normalize()),
            None => Some(or),
        };
        let m = crate::cad::instances::axes(dir(2, DVec3::Z)?, dir(3, DVec3::X)?)?;
        Some((c, m))
    }

    /// The conic entity `r`: its placement's centre and axes, and its size.
    fn conic(&self, r: &Record) -> Option<Conic> {
        let a = args(r);
        let (c, m) = self.frame(reference(a.get(1))?)?;
        let kind = if r.name == "HYPERBOLA" {
            real(a.get(2))
                .zip(real(a.get(3)))
                .filter(|(a, b)| *a > 0.0 && *b > 0.0)
                .map(|(a, b)| Kind::Hyperbola { a, b })
        } else {
            real(a.get(2))
                .filter(|f| *f > 0.0)
                .map(|f| Kind::Parabola { f })
        }?;
        Some(Conic {
            c,
            x: m.x_axis,
            y: m.y_axis,
            kind,
        })
    }
}

/// A CARTESIAN_POINT (or another entity of a name and three reals: a DIRECTION).
pub(crate) fn point_named(id: u64, name: &str, p: DVec3) -> EntityInstance {
    EntityInstance::Simple {
        id,
        record: Record {
            name: name.into(),
            parameter: Parameter::List(vec![
                Parameter::String(String::new()),
                Parameter::List(p.to_array().map(Parameter::Real).to_vec()),
            ]),
        },
    }
}

/// Replace every HYPERBOLA and PARABOLA an edge uses by a rational B-spline over the arc its
/// edges span; new points are numbered after the file's largest id. Warnings name a conic left
/// as it was (unreadable placement, no edge ends on it).
pub fn rewrite(entities: &mut Vec<EntityInstance>) -> Vec<String> {
    let conics: HashSet<u64> = entities
        .iter()
        .filter_map(simple)
        .filter(|(_, r)| r.name == "HYPERBOLA" || r.name == "PARABOLA")
        .map(|(id, _)| id)
        .collect();
    if conics.is_empty() {
        return vec![];
    }
    let mut next = 1 + entities
        .iter()
        .map(|e| match e {
            EntityInstance::Simple { id, .. } | EntityInstance::Complex { id, .. } => *id,
        })
        .max()
        .unwrap_or(0);
    let mut warnings = vec![];
    let mut new_points = vec![];
    let mut replace: Vec<(usize, EntityInstance)> = vec![];
    let table = Simple::new(entities);
    let ends = table.ends(&conics);
    let mut ordered: Vec<u64> = conics.into_iter().collect();
    ordered.sort_unstable();
    for id in ordered {
        let r = table.rec(id).unwrap();
        let Some(conic) = table.conic(r) else {
            warnings.push(format!(
                "{} #{id}: its placement or size cannot be read; edges on it are left out",
                r.name
            ));
            continue;
        };
        let (t0, t1) = ends
            .get(&id)
            .into_iter()
            .flatten()
            .map(|&p| conic.param(p))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                (a.min(t), b.max(t))
            });
        if !(t0.is_finite() && t1.is_finite() && t1 - t0 > 1e-12 && t1 - t0 < MAX_SPAN) {
            warnings.push(format!(
                "{} #{id}: no edge spans an arc of it; edges on it are left out",
                r.name
            ));
            continue;
        }
        let (pts, w) = conic.bezier(t0, t1);
        let ids = [next, next + 1, next + 2];
        next += 3;
        new_points.extend(
            ids.iter()
                .zip(pts)
                .map(|(&k, p)| point_named(k, "CARTESIAN_POINT", p)),
        );
        replace.push((table.at[&id], rational_bezier(id, &ids, w)));
    }
    for (k, e) in replace {
        entities[k] = e;
    }
    entities.extend(new_points);
    warnings
}

/// `( BOUNDED_CURVE() B_SPLINE_CURVE(2, (P0, P1, P2), .UNSPECIFIED., .F., .F.)
/// B_SPLINE_CURVE_WITH_KNOTS((3, 3), (0., 1.), .UNSPECIFIED.) CURVE() GEOMETRIC_REPRESENTATION_ITEM()
/// RATIONAL_B_SPLINE_CURVE((w0, w1, w2)) REPRESENTATION_ITEM('') )`, the record order truck reads.
fn rational_bezier(id: u64, points: &[u64], w: [f64; 3]) -> EntityInstance {
    let rec = |name: &str, p: Vec<Parameter>| Record {
        name: name.into(),
        parameter: Parameter::List(p),
    };
    let e = |s: &str| Parameter::Enumeration(s.into());
    EntityInstance::Complex {
        id,
        subsuper: SubSuperRecord(vec![
            rec("BOUNDED_CURVE", vec![]),
            rec(
                "B_SPLINE_CURVE",
                vec![
                    Parameter::Integer(2),
                    Parameter::List(
                        points
                            .iter()
                            .map(|&p| Parameter::Ref(Name::Entity(p)))
                            .collect(),
                    ),
                    e("UNSPECIFIED"),
                    e("F"),
                    e("F"),
                ],
            ),
            rec(
                "B_SPLINE_CURVE_WITH_KNOTS",
                vec![
                    Parameter::List(vec![Parameter::Integer(3), Parameter::Integer(3)]),
                    Parameter::List(vec![Parameter::Real(0.0), Parameter::Real(1.0)]),
                    e("UNSPECIFIED"),
                ],
            ),
            rec("CURVE", vec![]),
            rec("GEOMETRIC_REPRESENTATION_ITEM", vec![]),
            rec(
                "RATIONAL_B_SPLINE_CURVE",
                vec![Parameter::List(w.map(Parameter::Real).to_vec())],
            ),
            rec(
                "REPRESENTATION_ITEM",
                vec![Parameter::String(String::new())],
            ),
        ]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Bézier is the conic: its points at any parameter lie on the conic's implicit
    /// equation, and its ends are the arc's.
    #[test]
    fn the_rational_bezier_is_the_conic_arc() {
        for kind in [
            Kind::Hyperbola { a: 3.0, b: 2.0 },
            Kind::Parabola { f: 1.5 },
        ] {
            let c = Conic {
                c: DVec3::new(1.0, 2.0, 3.0),
                x: DVec3::X,
                y: DVec3::Y,
                kind,
            };
            let (t0, t1) = (-1.3, 2.1);
            let (p, w) = c.bezier(t0, t1);
            assert!((p[0] - c.at(t0)).length() < 1e-12 && (p[2] - c.at(t1)).length() < 1e-12);
            for k in 0..=20 {
                let s = k as f64 / 20.0;
                let b = [(1.0 - s) * (1.0 - s), 2.0 * s * (1.0 - s), s * s];
                let den: f64 = (0..3).map(|i| b[i] * w[i]).sum();
                let q = (0..3).map(|i| p[i] * b[i] * w[i]).sum::<DVec3>() / den;
                let l = q - c.c;
                let err = match c.kind {
                    Kind::Hyperbola { a, b } => (l.x / a).powi(2) - (l.y / b).powi(2) - 1.0,
                    Kind::Parabola { f } => l.y * l.y - 4.0 * f * l.x,
                };
                assert!(err.abs() < 1e-9, "{err}");
                // and its parameter comes back in closed form within the arc
                let t = c.param(q);
                assert!(t >= t0 - 1e-9 && t <= t1 + 1e-9 && (c.at(t) - q).length() < 1e-9);
            }
        }
    }
}
