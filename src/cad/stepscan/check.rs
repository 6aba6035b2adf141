//! Checks of entities the parser read well but truck could not use: B-spline degrees,
//! control point and knot counts that disagree.

use super::parser::records;
use super::MAX_DEGREE;
use ruststep::ast::{EntityInstance, Parameter as Param};

/// A B-spline curve or surface whose degree, control points and knots do not agree.
pub(super) fn check_bspline(inst: &EntityInstance) -> Option<String> {
    let rec = |name: &str| {
        let r = records(inst).iter().find(|r| r.name == name)?;
        match &r.parameter {
            Param::List(params) => Some(params),
            _ => None,
        }
    };
    let int = |p: Option<&Param>| match p {
        Some(Param::Integer(v)) => Some(*v),
        _ => None,
    };
    let len = |p: Option<&Param>| match p {
        Some(Param::List(v)) => Some(v.len()),
        _ => None,
    };
    let sum = |p: Option<&Param>| match p {
        Some(Param::List(v)) => v.iter().map(|x| int(Some(x))).sum::<Option<i64>>(),
        _ => None,
    };
    let degree_ok = |d: i64| (1..=MAX_DEGREE).contains(&d);
    // simple: (name, degree, points, form, closed, self, mults, knots, spec); complex: the
    // B_SPLINE_CURVE part (degree, points, ...) beside B_SPLINE_CURVE_WITH_KNOTS (mults, knots, spec)
    if let Some(k) = rec("B_SPLINE_CURVE_WITH_KNOTS") {
        let (d, n, mults) = match rec("B_SPLINE_CURVE") {
            Some(c) => (int(c.first()), len(c.get(1)), k.first()),
            None if k.len() >= 8 => (int(k.get(1)), len(k.get(2)), k.get(6)),
            None => return None,
        };
        let (d, n) = (d?, n? as i64);
        if !degree_ok(d) {
            return Some(format!(
                "B-spline curve of degree {d} (1 to {MAX_DEGREE} accepted)"
            ));
        }
        let m = sum(mults)?;
        if m != n + d + 1 {
            return Some(format!(
                "B-spline curve of degree {d} with {n} control points and {m} knots (multiplicities summed): they do not agree"
            ));
        }
    }
    // simple: (name, du, dv, points, form, uc, vc, self, umults, vmults, uknots, vknots, spec);
    // complex: B_SPLINE_SURFACE (du, dv, points, ...) beside the knots part (umults, vmults, ...)
    if let Some(k) = rec("B_SPLINE_SURFACE_WITH_KNOTS") {
        let (du, dv, pts, mu, mv) = match rec("B_SPLINE_SURFACE") {
            Some(c) => (int(c.first()), int(c.get(1)), c.get(2), k.first(), k.get(1)),
            None if k.len() >= 12 => (int(k.get(1)), int(k.get(2)), k.get(3), k.get(8), k.get(9)),
            None => return None,
        };
        let (du, dv) = (du?, dv?);
        let Some(Param::List(rows)) = pts else {
            return None;
        };
        let (nu, nv) = (rows.len() as i64, len(rows.first())? as i64);
        if !degree_ok(du) || !degree_ok(dv) {
            return Some(format!(
                "B-spline surface of degrees {du}, {dv} (1 to {MAX_DEGREE} accepted)"
            ));
        }
        let (mu, mv) = (sum(mu)?, sum(mv)?);
        if mu != nu + du + 1 || mv != nv + dv + 1 {
            return Some(format!(
                "B-spline surface with {nu} x {nv} control points and {mu} x {mv} knots: they do not agree"
            ));
        }
    }
    None
}

/// The argument positions of an entity (or a complex instance's record) that truck reads where
/// an enumeration (`.T.`, `.UNSPECIFIED.`) belongs: flags and forms. ruststep reads an
/// enumeration anywhere else (where an entity is expected) by `unreachable!`.
fn enumerations(name: &str, complex: bool) -> &'static [usize] {
    match (name, complex) {
        // records of complex (rational) B-splines, each its own attributes only
        ("B_SPLINE_CURVE", true) => &[2, 3, 4],
        ("B_SPLINE_CURVE_WITH_KNOTS", true) => &[2],
        ("B_SPLINE_SURFACE", true) => &[3, 4, 5, 6],
        ("B_SPLINE_SURFACE_WITH_KNOTS", true) => &[4],
        (_, true) => &[],
        _ => simple_enumerations(name),
    }
}

fn simple_enumerations(name: &str) -> &'static [usize] {
    match name {
        "ADVANCED_FACE"
        | "FACE_SURFACE"
        | "ORIENTED_FACE"
        | "ORIENTED_OPEN_SHELL"
        | "ORIENTED_CLOSED_SHELL"
        | "SURFACE_CURVE"
        | "SEAM_CURVE" => &[3],
        "ORIENTED_EDGE" | "EDGE_CURVE" => &[4],
        "FACE_BOUND" | "FACE_OUTER_BOUND" => &[2],
        "B_SPLINE_CURVE_WITH_KNOTS" => &[3, 4, 5, 8],
        "BEZIER_CURVE" | "QUASI_UNIFORM_CURVE" | "UNIFORM_CURVE" => &[3, 4, 5],
        "B_SPLINE_SURFACE_WITH_KNOTS" => &[4, 5, 6, 7, 12],
        "BEZIER_SURFACE" | "QUASI_UNIFORM_SURFACE" | "UNIFORM_SURFACE" => &[4, 5, 6, 7],
        _ => &[],
    }
}

/// An enumeration where an entity truck reads expects another entity (or in a list of
/// them): the position, if any.
pub(super) fn check_enumerations(inst: &EntityInstance) -> Option<String> {
    let complex = matches!(inst, EntityInstance::Complex { .. });
    for r in records(inst) {
        // a complex instance truck reads is a B-spline (its records checked each); of simple
        // ones, those of truck's table
        let spline = complex
            && records(inst)
                .iter()
                .any(|x| x.name.starts_with("B_SPLINE_"));
        let known = if complex {
            spline
        } else {
            crate::cad::mend::KNOWN
                .binary_search(&r.name.as_str())
                .is_ok()
        };
        if !known {
            continue;
        }
        let Param::List(args) = &r.parameter else {
            continue;
        };
        let allowed = enumerations(&r.name, complex);
        for (k, a) in args.iter().enumerate() {
            let bad = match a {
                Param::Enumeration(_) => !allowed.contains(&k),
                Param::List(v) => v.iter().any(|x| matches!(x, Param::Enumeration(_))),
                _ => false,
            };
            if bad {
                return Some(format!(
                    "{} takes no enumeration at argument {}",
                    r.name,
                    k + 1
                ));
            }
        }
    }
    None
}
