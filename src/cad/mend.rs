//! What real exporters write that truck-stepio's table refuses, mended before it is built
//! (docs/ARCHITECTURE.md, "STEP import"). truck reads an entity's name (its first attribute,
//! a `label`) as a string and leaves out the whole entity when it is unset (`$`): a shell
//! written `OPEN_SHELL($,(...))` was not a shell at all. STEP allows an unset name only where
//! the schema says OPTIONAL, but OpenCASCADE reads it anywhere, as an empty name (and a
//! complex instance's `REPRESENTATION_ITEM()` with no name at all).

use ruststep::ast::{EntityInstance, Parameter, Record};

/// The simple entities truck-stepio 0.3's table reads, sorted.
pub const KNOWN: [&str; 45] = [
    "ADVANCED_FACE",
    "AXIS1_PLACEMENT",
    "AXIS2_PLACEMENT_2D",
    "AXIS2_PLACEMENT_3D",
    "BEZIER_CURVE",
    "BEZIER_SURFACE",
    "B_SPLINE_CURVE_WITH_KNOTS",
    "B_SPLINE_SURFACE_WITH_KNOTS",
    "CARTESIAN_POINT",
    "CIRCLE",
    "CLOSED_SHELL",
    "CONICAL_SURFACE",
    "CYLINDRICAL_SURFACE",
    "DEFINITIONAL_REPRESENTATION",
    "DIRECTION",
    "EDGE_CURVE",
    "EDGE_LOOP",
    "ELLIPSE",
    "FACE_BOUND",
    "FACE_OUTER_BOUND",
    "FACE_SURFACE",
    "HYPERBOLA",
    "LINE",
    "OPEN_SHELL",
    "ORIENTED_CLOSED_SHELL",
    "ORIENTED_EDGE",
    "ORIENTED_FACE",
    "ORIENTED_OPEN_SHELL",
    "PARABOLA",
    "PCURVE",
    "PLACEMENT",
    "PLANE",
    "POLYLINE",
    "QUASI_UNIFORM_CURVE",
    "QUASI_UNIFORM_SURFACE",
    "SEAM_CURVE",
    "SPHERICAL_SURFACE",
    "SURFACE_CURVE",
    "SURFACE_OF_LINEAR_EXTRUSION",
    "SURFACE_OF_REVOLUTION",
    "TOROIDAL_SURFACE",
    "UNIFORM_CURVE",
    "UNIFORM_SURFACE",
    "VECTOR",
    "VERTEX_POINT",
];

/// An unset name (`$`) of an entity truck reads becomes an empty one. Returns how many.
pub fn unset_names(entities: &mut [EntityInstance]) -> usize {
    let mut count = 0;
    let mut mend = |r: &mut Record| {
        if let Parameter::List(args) = &mut r.parameter {
            // every entity truck reads has a name first (a representation item's)
            let named = KNOWN.binary_search(&&*r.name).is_ok() || r.name == "REPRESENTATION_ITEM";
            if matches!(args.first(), Some(Parameter::NotProvided)) && named {
                args[0] = Parameter::String(String::new());
                count += 1;
            } else if args.is_empty() && r.name == "REPRESENTATION_ITEM" {
                // `REPRESENTATION_ITEM()` in a complex instance: the name left off altogether
                args.push(Parameter::String(String::new()));
                count += 1;
            }
        }
    };
    for e in entities {
        match e {
            EntityInstance::Simple { record, .. } => mend(record),
            EntityInstance::Complex { subsuper, .. } => subsuper.0.iter_mut().for_each(&mut mend),
        }
    }
    count
}

/// Every edge straight on its 3-D curve: through a SURFACE_CURVE or SEAM_CURVE to the curve
/// it names first (the one truck is told to use), and through a TRIMMED_CURVE to its basis
/// curve (the edge's vertices trim it; a trimmed curve against its basis's sense turns the
/// edge round). truck resolves every reference of a surface curve, its PCURVEs' 2-D curves
/// too, and reads no TRIMMED_CURVE: Creo writes both, and its edges were all lost. Returns
/// how many edges were changed.
pub fn edge_curves(entities: &mut [EntityInstance]) -> usize {
    use crate::cad::params::{args, reference};
    use std::collections::HashMap;
    // curve id -> (the curve under it, whether it runs against that curve)
    let mut under: HashMap<u64, (u64, bool)> = HashMap::new();
    for e in entities.iter() {
        let EntityInstance::Simple { id, record } = e else {
            continue;
        };
        let a = args(record);
        let next = match record.name.as_str() {
            "SURFACE_CURVE" | "SEAM_CURVE" => reference(a.get(1)).map(|c| (c, false)),
            "TRIMMED_CURVE" => reference(a.get(1)).map(|c| {
                let against = matches!(a.get(4), Some(Parameter::Enumeration(v)) if v == "F");
                (c, against)
            }),
            _ => None,
        };
        if let Some(next) = next {
            under.insert(*id, next);
        }
    }
    if under.is_empty() {
        return 0;
    }
    let mut count = 0;
    for e in entities.iter_mut() {
        let EntityInstance::Simple { record, .. } = e else {
            continue;
        };
        if record.name != "EDGE_CURVE" {
            continue;
        }
        let Parameter::List(a) = &mut record.parameter else {
            continue;
        };
        let Some(mut curve) = reference(a.get(3)) else {
            continue;
        };
        let mut against = false;
        // a chain nests a few deep at most; the bound keeps a cycle from running on
        let mut steps = 0;
        while let Some(&(next, flip)) = under.get(&curve) {
            (curve, against, steps) = (next, against ^ flip, steps + 1);
            if steps == 16 {
                break;
            }
        }
        if steps == 0 || steps == 16 {
            continue;
        }
        a[3] = Parameter::Ref(ruststep::ast::Name::Entity(curve));
        if against {
            turn_round(a.get_mut(4));
        }
        count += 1;
    }
    count
}

/// A sense flag (`.T.` / `.F.`) the other way.
fn turn_round(flag: Option<&mut Parameter>) {
    if let Some(Parameter::Enumeration(v)) = flag {
        *v = if v == "F" { "T".into() } else { "F".into() };
    }
}

/// A RECTANGULAR_TRIMMED_SURFACE's basis, and whether the trim turns its normal over (it
/// reverses one direction of the basis); None for any other record.
pub(crate) fn trim_basis(r: &Record) -> Option<(u64, bool)> {
    use crate::cad::params::{args, reference};
    if r.name != "RECTANGULAR_TRIMMED_SURFACE" {
        return None;
    }
    let a = args(r);
    let flag = |p: Option<&Parameter>| !matches!(p, Some(Parameter::Enumeration(v)) if v == "F");
    Some((reference(a.get(1))?, flag(a.get(6)) != flag(a.get(7))))
}

/// Every face straight on the surface a RECTANGULAR_TRIMMED_SURFACE trims (truck reads none;
/// the face's own edges bound it anyway), turned over when the trim reverses one direction of
/// its basis. Returns how many faces were changed.
pub fn trimmed_surfaces(entities: &mut [EntityInstance]) -> usize {
    use crate::cad::params::reference;
    use std::collections::HashMap;
    // trimmed surface -> (its basis, whether it turns the normal over)
    let basis: HashMap<u64, (u64, bool)> = entities
        .iter()
        .filter_map(|e| match e {
            EntityInstance::Simple { id, record } => Some((*id, trim_basis(record)?)),
            _ => None,
        })
        .collect();
    if basis.is_empty() {
        return 0;
    }
    let mut count = 0;
    for e in entities.iter_mut() {
        let EntityInstance::Simple { record, .. } = e else {
            continue;
        };
        if record.name != "ADVANCED_FACE" && record.name != "FACE_SURFACE" {
            continue;
        }
        let Parameter::List(a) = &mut record.parameter else {
            continue;
        };
        let Some(&(surface, over)) = reference(a.get(2)).and_then(|s| basis.get(&s)) else {
            continue;
        };
        a[2] = Parameter::Ref(ruststep::ast::Name::Entity(surface));
        if over {
            turn_round(a.get_mut(3));
        }
        count += 1;
    }
    count
}

/// An AXIS2_PLACEMENT_3D with no reference direction (`$`) whose axis is the x axis: ISO
/// 10303-42 takes (0, 0, 1) for its x direction then; truck takes (1, 0, 0) always and
/// projects it onto the plane normal to the axis, which leaves nothing (every point of a
/// torus on such an axis came out NaN). One DIRECTION (0, 0, 1) is added, numbered after the
/// file's largest id, and these placements refer to it. Returns how many.
pub fn default_axes(entities: &mut Vec<EntityInstance>) -> usize {
    use crate::cad::params::{args, reference};
    let unset = |e: &EntityInstance| {
        matches!(e, EntityInstance::Simple { record, .. } if record.name == "AXIS2_PLACEMENT_3D"
            && matches!(args(record).get(3), Some(Parameter::NotProvided) | None))
    };
    // the table (an index of every entity) only when there is such a placement
    if !entities.iter().any(unset) {
        return 0;
    }
    let table = crate::cad::conics::Simple::new(entities);
    let on_x: Vec<usize> = entities
        .iter()
        .enumerate()
        .filter_map(|(k, e)| match e {
            EntityInstance::Simple { record, .. } if record.name == "AXIS2_PLACEMENT_3D" => {
                let a = args(record);
                let unset = matches!(a.get(3), Some(Parameter::NotProvided) | None);
                let axis = table.triple(reference(a.get(2)))?.normalize_or_zero();
                (unset && axis.x.abs() > 1.0 - 1e-12).then_some(k)
            }
            _ => None,
        })
        .collect();
    if on_x.is_empty() {
        return 0;
    }
    let id = 1 + entities
        .iter()
        .map(crate::cad::stepscan::id_of)
        .max()
        .unwrap_or(0);
    for &k in &on_x {
        if let EntityInstance::Simple { record, .. } = &mut entities[k] {
            if let Parameter::List(a) = &mut record.parameter {
                a.resize(4, Parameter::NotProvided);
                a[3] = Parameter::Ref(ruststep::ast::Name::Entity(id));
            }
        }
    }
    entities.push(crate::cad::conics::point_named(
        id,
        "DIRECTION",
        glam::DVec3::Z,
    ));
    on_x.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entities(text: &str) -> Vec<EntityInstance> {
        crate::cad::stepscan::prepare(text).unwrap().entities
    }

    /// The arguments of simple entity `k`.
    fn args_at(e: &[EntityInstance], k: usize) -> Vec<Parameter> {
        match &e[k] {
            EntityInstance::Simple { record, .. } => match &record.parameter {
                Parameter::List(a) => a.clone(),
                _ => unreachable!(),
            },
            _ => unreachable!(),
        }
    }

    const FILE: &str = "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n\
        #1=OPEN_SHELL($,(#2));\n#2=ADVANCED_FACE($,(),#3,.T.);\n\
        #3=PLANE('',#4);\n#4=PRODUCT($,'x','',());\nENDSEC;\nEND-ISO-10303-21;\n";

    #[test]
    fn an_unset_name_of_a_shape_entity_becomes_empty_and_others_are_left_alone() {
        let mut e = entities(FILE);
        assert_eq!(unset_names(&mut e), 2);
        let first = |k: usize| args_at(&e, k)[0].clone();
        assert_eq!(first(0), Parameter::String(String::new()));
        assert_eq!(first(1), Parameter::String(String::new()));
        assert_eq!(first(3), Parameter::NotProvided);
    }

    #[test]
    fn an_edge_is_read_on_the_basis_of_its_trimmed_or_surface_curve() {
        let mut e = entities(
            "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n\
             #1=EDGE_CURVE('',#8,#9,#2,.T.);\n#2=SURFACE_CURVE('',#3,(#7),.PCURVE_S1.);\n\
             #3=TRIMMED_CURVE('',#4,(#8),(#9),.F.,.CARTESIAN.);\n#4=LINE('',#5,#6);\n\
             #10=EDGE_CURVE('',#8,#9,#4,.T.);\nENDSEC;\nEND-ISO-10303-21;\n",
        );
        assert_eq!(edge_curves(&mut e), 1);
        let a = args_at(&e, 0);
        assert_eq!(a[3], Parameter::Ref(ruststep::ast::Name::Entity(4)));
        assert_eq!(a[4], Parameter::Enumeration("F".into()));
    }

    #[test]
    fn a_face_on_a_trimmed_surface_is_read_on_its_basis() {
        let mut e = entities(
            "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=ADVANCED_FACE('',(#9),#2,.T.);\n\
             #2=RECTANGULAR_TRIMMED_SURFACE('',#3,0.,1.,0.,2.,.F.,.T.);\n#3=PLANE('',#4);\n\
             #5=ADVANCED_FACE('',(#9),#3,.T.);\nENDSEC;\nEND-ISO-10303-21;\n",
        );
        assert_eq!(trimmed_surfaces(&mut e), 1);
        let a = args_at(&e, 0);
        assert_eq!(a[2], Parameter::Ref(ruststep::ast::Name::Entity(3)));
        // one direction reversed: the face turned over
        assert_eq!(a[3], Parameter::Enumeration("F".into()));
    }

    #[test]
    fn a_placement_on_the_x_axis_with_no_reference_direction_gets_the_z_axis_for_one() {
        let mut e = entities(
            "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n#1=AXIS2_PLACEMENT_3D('',#2,#3,$);\n\
             #2=CARTESIAN_POINT('',(0.,0.,0.));\n#3=DIRECTION('',(-1.,0.,0.));\n\
             #4=AXIS2_PLACEMENT_3D('',#2,#5,$);\n#5=DIRECTION('',(0.,1.,0.));\n\
             ENDSEC;\nEND-ISO-10303-21;\n",
        );
        assert_eq!(default_axes(&mut e), 1);
        assert_eq!(e.len(), 6);
        let args = |k: usize| args_at(&e, k);
        assert_eq!(args(0)[3], Parameter::Ref(ruststep::ast::Name::Entity(6)));
        assert_eq!(args(3)[3], Parameter::NotProvided);
        assert_eq!(
            args(5)[1],
            Parameter::List(vec![
                Parameter::Real(0.0),
                Parameter::Real(0.0),
                Parameter::Real(1.0)
            ])
        );
    }
}
