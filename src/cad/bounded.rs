//! Faces of a surface model written without topology (docs/ARCHITECTURE.md, "STEP import"): a
//! CURVE_BOUNDED_SURFACE is a surface and the composite curves bounding it, their segments
//! PCURVEs (or 3-D curves), with no vertex, edge or face (CATIA, Pro/E and others write
//! geometrically bounded surface models so; OpenCASCADE makes each a face). Each becomes the
//! ADVANCED_FACE it stands for: a vertex where one segment meets the next, an EDGE_CURVE on
//! each segment's curve, a loop per boundary; all of them in one OPEN_SHELL, added to truck's
//! table after it is built (the vertices need the segments' ends, evaluated through it).

use crate::cad::conics::Simple;
use crate::cad::params::{args, flag, name, r, reference, references, Maker};
use glam::DVec3;
use ruststep::ast::{EntityInstance, Name, Parameter, Record};
use ruststep::tables::{IntoOwned, PlaceHolder};
use std::collections::HashMap;
use truck_geotrait::ParametricCurve;
use truck_stepio::r#in::alias::Curve3D;
use truck_stepio::r#in::{CurveAnyHolder, Table};

/// What the surfaces became: the shell holding their faces (None when there were none), each
/// new face's id with the CURVE_BOUNDED_SURFACE it was made from, and what was left out.
pub struct Bounded {
    pub shell: Option<u64>,
    pub made_from: HashMap<u64, u64>,
    pub warnings: Vec<String>,
}

/// Curve `id` as truck reads it, at `at` (its own ends when None, if it is bounded).
fn ends(table: &Table, id: u64, at: Option<(f64, f64)>) -> Option<(DVec3, DVec3)> {
    let curve = PlaceHolder::<CurveAnyHolder>::Ref(Name::Entity(id))
        .into_owned(table)
        .ok()?;
    let c = Curve3D::try_from(&curve).ok()?;
    let (t0, t1) = match at {
        Some(t) => t,
        None => c.try_range_tuple()?,
    };
    let v = |t: f64| {
        let p = c.subs(t);
        DVec3::new(p.x, p.y, p.z)
    };
    let (a, b) = (v(t0), v(t1));
    (a.is_finite() && b.is_finite()).then_some((a, b))
}

/// Radians in the file's plane angle unit: a CONVERSION_BASED_UNIT's factor when its global
/// unit context assigns one (a DEGREE's 0.01745...), else 1.
fn radians_per_unit(all: &HashMap<u64, &EntityInstance>) -> f64 {
    let parts = |id: u64| match all.get(&id) {
        Some(EntityInstance::Complex { subsuper, .. }) => Some(&subsuper.0[..]),
        _ => None,
    };
    let factor = |unit: u64| -> Option<f64> {
        let p = parts(unit)?;
        p.iter().find(|r| r.name == "PLANE_ANGLE_UNIT")?;
        let conv = p.iter().find(|r| r.name == "CONVERSION_BASED_UNIT")?;
        let measure = reference(args(conv).get(1))?;
        let Some(EntityInstance::Simple { record, .. }) = all.get(&measure) else {
            return None;
        };
        match args(record).first()? {
            Parameter::Typed { parameter, .. } => crate::cad::params::real(Some(parameter)),
            p => crate::cad::params::real(Some(p)),
        }
    };
    all.values()
        .filter_map(|e| match e {
            EntityInstance::Complex { subsuper, .. } => subsuper
                .0
                .iter()
                .find(|r| r.name == "GLOBAL_UNIT_ASSIGNED_CONTEXT"),
            _ => None,
        })
        .flat_map(|r| references(args(r).first()))
        .find_map(factor)
        .filter(|f| f.is_finite() && *f > 0.0)
        .unwrap_or(1.0)
}

/// A TRIMMED_CURVE trimmed by parameters on a LINE or a B-spline (whose parameters truck keeps
/// as STEP writes them), or on a CIRCLE or ELLIPSE (whose angles truck takes in radians, the
/// file's in its plane angle unit, `radians` each): its basis, the two parameters, and whether
/// it runs with its basis.
fn trimmed(
    all: &HashMap<u64, &EntityInstance>,
    id: u64,
    radians: f64,
) -> Option<(u64, (f64, f64), bool)> {
    let Some(EntityInstance::Simple { record, .. }) = all.get(&id) else {
        return None;
    };
    if record.name != "TRIMMED_CURVE" {
        return None;
    }
    let a = args(record);
    let basis = reference(a.get(1))?;
    let kind = match all.get(&basis)? {
        EntityInstance::Simple { record, .. } => record.name.as_str(),
        EntityInstance::Complex { .. } => "B_SPLINE_CURVE",
    };
    let scale = match kind {
        "LINE" => 1.0,
        "CIRCLE" | "ELLIPSE" => radians,
        k if k.starts_with("B_SPLINE") => 1.0,
        _ => return None,
    };
    // a trim is a set of a point and/or a PARAMETER_VALUE (or a bare real)
    let param = |p: Option<&Parameter>| -> Option<f64> {
        let Parameter::List(v) = p? else {
            return None;
        };
        v.iter().find_map(|x| match x {
            Parameter::Real(t) => Some(*t),
            Parameter::Integer(t) => Some(*t as f64),
            Parameter::Typed { parameter, .. } => match parameter.as_ref() {
                Parameter::Real(t) => Some(*t),
                Parameter::Integer(t) => Some(*t as f64),
                _ => None,
            },
            _ => None,
        })
    };
    let agree = !matches!(a.get(4), Some(Parameter::Enumeration(v)) if v == "F");
    Some((
        basis,
        (scale * param(a.get(2))?, scale * param(a.get(3))?),
        agree,
    ))
}

/// The curve to read for a segment's parent `id`: a surface curve's 3-D curve (written as a
/// simple or, by CATIA, a complex BOUNDED_CURVE + SURFACE_CURVE instance), else `id`.
fn curve_3d(all: &HashMap<u64, &EntityInstance>, id: u64) -> u64 {
    match all.get(&id) {
        Some(EntityInstance::Simple { record, .. })
            if record.name == "SURFACE_CURVE" || record.name == "SEAM_CURVE" =>
        {
            reference(args(record).get(1)).unwrap_or(id)
        }
        Some(EntityInstance::Complex { subsuper, .. }) => subsuper
            .0
            .iter()
            .find(|r| r.name == "SURFACE_CURVE" || r.name == "SEAM_CURVE")
            .and_then(|r| reference(args(r).first()))
            .unwrap_or(id),
        _ => id,
    }
}

/// One boundary's loop: (segment curve, same sense) each, or why it cannot be read.
fn segments(
    s: &Simple,
    all: &HashMap<u64, &EntityInstance>,
    boundary: u64,
) -> Result<Vec<(u64, bool)>, String> {
    let b = s.rec(boundary).ok_or("a boundary that is not a curve")?;
    let segs = references(args(b).get(1));
    if segs.is_empty() {
        return Err(format!("boundary #{boundary} ({}) has no segment", b.name));
    }
    segs.iter()
        .map(|&id| {
            let seg = s
                .rec(id)
                .filter(|r| r.name == "COMPOSITE_CURVE_SEGMENT")
                .ok_or(format!("#{id} is not a COMPOSITE_CURVE_SEGMENT"))?;
            let a = args(seg);
            let sense = !matches!(a.get(1), Some(Parameter::Enumeration(v)) if v == "F");
            let curve = reference(a.get(2)).ok_or(format!("segment #{id} has no curve"))?;
            Ok((curve_3d(all, curve), sense))
        })
        .collect()
}

/// The loop of one boundary as new entities: the EDGE_LOOP's id.
fn edge_loop(
    table: &Table,
    all: &HashMap<u64, &EntityInstance>,
    (segs, radians): (&[(u64, bool)], f64),
    m: &mut Maker,
) -> Result<u64, String> {
    // each segment's curve (a parameter-trimmed one's basis, which the edge's vertices trim)
    // and its ends in the segment's own sense
    let mut ends_of = Vec::with_capacity(segs.len());
    let mut curves = Vec::with_capacity(segs.len());
    for &(curve, sense) in segs {
        let (edge_curve, at, agree) = match trimmed(all, curve, radians) {
            Some((basis, t, agree)) => (basis, Some(t), agree),
            None => (curve, None, true),
        };
        let (a, b) =
            ends(table, edge_curve, at).ok_or(format!("segment curve #{curve} cannot be read"))?;
        ends_of.push(if sense { (a, b) } else { (b, a) });
        curves.push((edge_curve, agree));
    }
    // a vertex where each segment ends and the next begins
    let n = segs.len();
    let joints: Vec<u64> = (0..n)
        .map(|k| {
            let p = 0.5 * (ends_of[k].1 + ends_of[(k + 1) % n].0);
            let point = m.point(p);
            m.add("VERTEX_POINT", vec![name(), r(point)])
        })
        .collect();
    let oriented: Vec<Parameter> = (0..n)
        .map(|k| {
            let sense = segs[k].1;
            let (curve, agree) = curves[k];
            let (from, to) = (joints[(k + n - 1) % n], joints[k]);
            // the edge runs as its (trimmed) curve does, with or against the curve it is on;
            // the loop uses it in the segment's sense
            let (start, end) = if sense { (from, to) } else { (to, from) };
            let edge = m.add(
                "EDGE_CURVE",
                vec![name(), r(start), r(end), r(curve), flag(agree)],
            );
            r(m.oriented_edge(edge, sense))
        })
        .collect();
    Ok(m.add("EDGE_LOOP", vec![name(), Parameter::List(oriented)]))
}

/// Faces for every CURVE_BOUNDED_SURFACE of `entities`, and every B-spline surface a
/// GEOMETRIC_SET holds bare, pushed into `table`.
pub fn bounded_surfaces(entities: &[EntityInstance], table: &mut Table) -> Bounded {
    let mut out = Bounded {
        shell: None,
        made_from: HashMap::new(),
        warnings: vec![],
    };
    let surfaces: Vec<(u64, &Record)> = entities
        .iter()
        .filter_map(|e| match e {
            EntityInstance::Simple { id, record } if record.name == "CURVE_BOUNDED_SURFACE" => {
                Some((*id, record))
            }
            _ => None,
        })
        .collect();
    let bare = crate::cad::bare::bare_surfaces(entities);
    if surfaces.is_empty() && bare.is_empty() {
        return out;
    }
    let s = Simple::new(entities);
    let all: HashMap<u64, &EntityInstance> = entities
        .iter()
        .map(|e| (crate::cad::stepscan::id_of(e), e))
        .collect();
    let mut m = Maker::after(entities);
    let radians = radians_per_unit(&all);
    let mut faces = vec![];
    for (id, rec) in surfaces {
        let a = args(rec);
        let made = (|| -> Result<u64, String> {
            let basis = reference(a.get(1)).ok_or("no basis surface")?;
            // on a RECTANGULAR_TRIMMED_SURFACE (truck reads none), on its basis: the boundary
            // trims it anyway, turned over when the trim reverses one direction
            let (basis, same) = match s.rec(basis) {
                Some(t) if t.name == "RECTANGULAR_TRIMMED_SURFACE" => {
                    let (basis, over) =
                        crate::cad::mend::trim_basis(t).ok_or("a trimmed surface without basis")?;
                    (basis, !over)
                }
                _ => (basis, true),
            };
            if matches!(a.get(3), Some(Parameter::Enumeration(v)) if v == "T") {
                return Err("its outer boundary is the surface's own (implicit_outer)".into());
            }
            let mut bounds = vec![];
            for b in references(a.get(2)) {
                let outer = s.rec(b).is_some_and(|r| r.name == "OUTER_BOUNDARY_CURVE");
                let segs = segments(&s, &all, b)?;
                let lp = edge_loop(table, &all, (&segs, radians), &mut m)?;
                let kind = if outer {
                    "FACE_OUTER_BOUND"
                } else {
                    "FACE_BOUND"
                };
                bounds.push(r(m.add(kind, vec![name(), r(lp), flag(true)])));
            }
            if bounds.is_empty() {
                return Err("no boundary".into());
            }
            Ok(m.add(
                "ADVANCED_FACE",
                vec![name(), Parameter::List(bounds), r(basis), flag(same)],
            ))
        })();
        match made {
            Ok(face) => {
                out.made_from.insert(face, id);
                faces.push(r(face));
            }
            Err(why) => out
                .warnings
                .push(format!("CURVE_BOUNDED_SURFACE #{id} left out: {why}")),
        }
    }
    for id in bare {
        match crate::cad::bare::natural_face(&all, &s, id, &mut m) {
            Ok(face) => {
                out.made_from.insert(face, id);
                faces.push(r(face));
            }
            Err(why) => out.warnings.push(format!(
                "B-spline surface #{id} of a GEOMETRIC_SET left out: {why}"
            )),
        }
    }
    if !faces.is_empty() {
        out.shell = Some(m.add("OPEN_SHELL", vec![name(), Parameter::List(faces)]));
    }
    for e in &m.made {
        let _ = table.push_instance(e);
    }
    out
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    /// A 40 × 30 rectangle on the plane z = 5 with a 10 × 10 hole, as a surface model: its
    /// boundaries composite curves of straight B-spline segments, written anticlockwise
    /// (the hole's one segment reversed, to read a segment against its curve's sense), the
    /// outer bottom and top lines trimmed by parameters (the top against its line).
    fn model() -> String {
        let mut d = String::from(
            "#1=CARTESIAN_POINT('',(0.,0.,5.));\n#2=DIRECTION('',(0.,0.,1.));\n\
             #3=DIRECTION('',(1.,0.,0.));\n#4=AXIS2_PLACEMENT_3D('',#1,#2,#3);\n\
             #5=PLANE('',#4);\n",
        );
        let mut id = 10;
        let mut segs = |pts: &[(f64, f64)], d: &mut String, flip: usize| -> Vec<u64> {
            let mut out = vec![];
            for k in 0..pts.len() {
                let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
                let (a, b, sense) = if k == flip {
                    (b, a, ".F.")
                } else {
                    (a, b, ".T.")
                };
                d.push_str(&format!(
                    "#{}=CARTESIAN_POINT('',({:.1},{:.1},5.));\n#{}=CARTESIAN_POINT('',({:.1},{:.1},5.));\n\
                     #{}=B_SPLINE_CURVE_WITH_KNOTS('',1,(#{},#{}),.UNSPECIFIED.,.F.,.F.,(2,2),(0.,1.),.UNSPECIFIED.);\n\
                     #{}=COMPOSITE_CURVE_SEGMENT(.CONTINUOUS.,{sense},#{});\n",
                    id, a.0, a.1, id + 1, b.0, b.1, id + 2, id, id + 1, id + 3, id + 2
                ));
                out.push(id + 3);
                id += 4;
            }
            out
        };
        let mut outer = segs(&[(0., 0.), (40., 0.), (40., 30.), (0., 30.)], &mut d, 9);
        // the bottom and the top as lines trimmed by parameters, the top against its line
        d.push_str(
            "#200=CARTESIAN_POINT('',(0.,0.,5.));\n#201=DIRECTION('',(1.,0.,0.));\n\
             #202=VECTOR('',#201,40.);\n#203=LINE('',#200,#202);\n\
             #204=TRIMMED_CURVE('',#203,(PARAMETER_VALUE(0.)),(PARAMETER_VALUE(1.)),.T.,.PARAMETER.);\n\
             #205=COMPOSITE_CURVE_SEGMENT(.CONTINUOUS.,.T.,#204);\n\
             #210=CARTESIAN_POINT('',(0.,30.,5.));\n#211=LINE('',#210,#202);\n\
             #212=TRIMMED_CURVE('',#211,(PARAMETER_VALUE(1.)),(PARAMETER_VALUE(0.)),.F.,.PARAMETER.);\n\
             #213=COMPOSITE_CURVE_SEGMENT(.CONTINUOUS.,.T.,#212);\n",
        );
        outer[0] = 205;
        outer[2] = 213;
        let hole = segs(&[(15., 10.), (15., 20.), (25., 20.), (25., 10.)], &mut d, 2);
        let list = |v: &[u64]| {
            v.iter()
                .map(|i| format!("#{i}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        d.push_str(&format!(
            "#100=OUTER_BOUNDARY_CURVE('',({}),.F.);\n#101=BOUNDARY_CURVE('',({}),.F.);\n\
             #102=CURVE_BOUNDED_SURFACE('panel',#5,(#100,#101),.F.);\n",
            list(&outer),
            list(&hole)
        ));
        format!("ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n{d}ENDSEC;\nEND-ISO-10303-21;\n")
    }

    #[test]
    fn a_curve_bounded_surface_is_read_as_the_face_it_bounds() {
        let m = crate::cad::step::parse(&model(), Path::new("cbs.step")).unwrap();
        assert!(m.dropped.is_empty(), "{:?}", m.dropped);
        assert_eq!(m.faces.len(), 1);
        let f = &m.faces[0];
        // named by the surface it was made from
        assert_eq!(f.step_id, Some(102));
        assert_eq!(f.loops.len(), 2);
        assert_eq!(f.loops.iter().map(|l| l.len()).collect::<Vec<_>>(), [4, 4]);
        let at = |x: f64, y: f64| {
            f.vertices
                .iter()
                .any(|v| (*v - glam::DVec3::new(x, y, 5.0)).length() < 1e-9)
        };
        assert!(at(0., 0.) && at(40., 30.) && at(15., 20.) && at(25., 10.));
        // the edges run from vertex to vertex along their curves
        for e in &f.edges {
            let (t0, t1) = e.curve.range();
            let (a, b) = (e.curve.eval(t0), e.curve.eval(t1));
            let (va, vb) = (f.vertices[e.vertices.0], f.vertices[e.vertices.1]);
            assert!((a - va).length() < 1e-9 && (b - vb).length() < 1e-9);
        }
        // and the face meshes, its hole with it
        let opts = crate::MeshOptions {
            size: Some(2.5),
            ..Default::default()
        };
        let (mesh, report) = crate::mesh_face(f, &[], &opts).unwrap();
        assert!(report.is_ok());
        let area = mesh.area();
        assert!((area - (1200.0 - 100.0)).abs() < 1e-6, "{area}");
    }

    /// A half disc of radius 10 on a RECTANGULAR_TRIMMED_SURFACE of a plane, its arc a circle
    /// trimmed by angles in degrees (the file's plane angle unit) and its chord a line: read on
    /// the plane, its vertices where the degrees put them, and meshed to its area.
    #[test]
    fn a_circle_trimmed_in_degrees_on_a_trimmed_plane_bounds_its_face() {
        let text = "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n\
            #1=CARTESIAN_POINT('',(0.,0.,5.));\n#2=DIRECTION('',(0.,0.,1.));\n\
            #3=DIRECTION('',(1.,0.,0.));\n#4=AXIS2_PLACEMENT_3D('',#1,#2,#3);\n#5=PLANE('',#4);\n\
            #6=RECTANGULAR_TRIMMED_SURFACE('',#5,-20.,20.,-20.,20.,.T.,.T.);\n\
            #7=CIRCLE('',#4,10.);\n\
            #8=TRIMMED_CURVE('',#7,(PARAMETER_VALUE(0.)),(PARAMETER_VALUE(180.)),.T.,.PARAMETER.);\n\
            #9=COMPOSITE_CURVE_SEGMENT(.CONTINUOUS.,.T.,#8);\n\
            #10=CARTESIAN_POINT('',(-10.,0.,5.));\n#11=VECTOR('',#3,20.);\n#12=LINE('',#10,#11);\n\
            #13=TRIMMED_CURVE('',#12,(PARAMETER_VALUE(0.)),(PARAMETER_VALUE(1.)),.T.,.PARAMETER.);\n\
            #14=COMPOSITE_CURVE_SEGMENT(.CONTINUOUS.,.T.,#13);\n\
            #15=OUTER_BOUNDARY_CURVE('',(#9,#14),.F.);\n\
            #16=CURVE_BOUNDED_SURFACE('half',#6,(#15),.F.);\n\
            #20=PLANE_ANGLE_MEASURE_WITH_UNIT(PLANE_ANGLE_MEASURE(0.017453292519943295),#21);\n\
            #21=(NAMED_UNIT(*)PLANE_ANGLE_UNIT()SI_UNIT($,.RADIAN.));\n\
            #22=(CONVERSION_BASED_UNIT('DEGREE',#20)NAMED_UNIT(#23)PLANE_ANGLE_UNIT());\n\
            #23=DIMENSIONAL_EXPONENTS(0.,0.,0.,0.,0.,0.,0.);\n\
            #24=(GEOMETRIC_REPRESENTATION_CONTEXT(3)GLOBAL_UNIT_ASSIGNED_CONTEXT((#22))REPRESENTATION_CONTEXT('',''));\n\
            ENDSEC;\nEND-ISO-10303-21;\n";
        let m = crate::cad::step::parse(text, Path::new("half.step")).unwrap();
        assert!(
            m.dropped.is_empty(),
            "{:?}",
            m.dropped.iter().map(|d| &d.reason).collect::<Vec<_>>()
        );
        assert_eq!(m.faces.len(), 1);
        let f = &m.faces[0];
        assert_eq!(f.kind, "PLANE");
        let at = |x: f64, y: f64| {
            f.vertices
                .iter()
                .any(|v| (*v - glam::DVec3::new(x, y, 5.0)).length() < 1e-9)
        };
        assert!(at(10., 0.) && at(-10., 0.), "{:?}", f.vertices);
        let opts = crate::MeshOptions {
            size: Some(1.0),
            ..Default::default()
        };
        // two vertices: a shell splits it into blocks
        let shell = crate::mesh_shell(&[f], &[], &opts).unwrap();
        assert!(shell.failed.is_empty());
        let mesh = shell.mesh;
        assert!(mesh.tris.is_empty());

        let area = mesh.area();
        let half = 50.0 * std::f64::consts::PI;
        assert!((area - half).abs() < 0.01 * half, "{area}");
    }
}
