//! Faces of a surface model written without topology (docs/ARCHITECTURE.md, "STEP import"): a
//! CURVE_BOUNDED_SURFACE is a surface and the composite curves bounding it, their segments
//! PCURVEs (or 3-D curves), with no vertex, edge or face (CATIA, Pro/E and others write
//! geometrically bounded surface models so; OpenCASCADE makes each a face). Each becomes the
//! ADVANCED_FACE it stands for: a vertex where one segment meets the next, an EDGE_CURVE on
//! each segment's curve, a loop per boundary; all of them in one OPEN_SHELL, added to truck's
//! table after it is built (the vertices need the segments' ends, evaluated through it).

use crate::cad::conics::Simple;
use crate::cad::params::{args, reference, references};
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

/// New entities, numbered on from the file's largest id.
pub(crate) struct Maker {
    pub(crate) next: u64,
    pub(crate) made: Vec<EntityInstance>,
}

impl Maker {
    /// Numbered on from the largest id of `entities`.
    pub(crate) fn after(entities: &[EntityInstance]) -> Maker {
        Maker {
            next: 1 + entities
                .iter()
                .map(crate::cad::stepscan::id_of)
                .max()
                .unwrap_or(0),
            made: vec![],
        }
    }

    /// A complex instance of the named partial records.
    pub(crate) fn add_complex(&mut self, parts: Vec<(&str, Vec<Parameter>)>) -> u64 {
        let id = self.next;
        self.next += 1;
        let records = parts
            .into_iter()
            .map(|(name, args)| Record {
                name: name.into(),
                parameter: Parameter::List(args),
            })
            .collect();
        self.made.push(EntityInstance::Complex {
            id,
            subsuper: ruststep::ast::SubSuperRecord(records),
        });
        id
    }

    pub(crate) fn add(&mut self, name: &str, args: Vec<Parameter>) -> u64 {
        let id = self.next;
        self.next += 1;
        self.made.push(EntityInstance::Simple {
            id,
            record: Record {
                name: name.into(),
                parameter: Parameter::List(args),
            },
        });
        id
    }
}

pub(crate) fn r(id: u64) -> Parameter {
    Parameter::Ref(Name::Entity(id))
}

pub(crate) fn flag(b: bool) -> Parameter {
    Parameter::Enumeration(if b { "T" } else { "F" }.into())
}

pub(crate) fn name() -> Parameter {
    Parameter::String(String::new())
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
            let point = m.add(
                "CARTESIAN_POINT",
                vec![
                    name(),
                    Parameter::List(p.to_array().map(Parameter::Real).to_vec()),
                ],
            );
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
            r(m.add(
                "ORIENTED_EDGE",
                vec![
                    name(),
                    Parameter::NotProvided,
                    Parameter::NotProvided,
                    r(edge),
                    flag(sense),
                ],
            ))
        })
        .collect();
    Ok(m.add("EDGE_LOOP", vec![name(), Parameter::List(oriented)]))
}

/// The B-spline surfaces a GEOMETRIC_SET holds bare (a surface model of untrimmed patches, as
/// CAD systems write lofts and class-A patches; OpenCASCADE makes each a face), in id order.
fn bare_surfaces(entities: &[EntityInstance]) -> Vec<u64> {
    let is_bspline = |e: &EntityInstance| match e {
        EntityInstance::Simple { record, .. } => record.name == "B_SPLINE_SURFACE_WITH_KNOTS",
        EntityInstance::Complex { subsuper, .. } => subsuper
            .0
            .iter()
            .any(|r| r.name == "B_SPLINE_SURFACE_WITH_KNOTS"),
    };
    let members: std::collections::HashSet<u64> = entities
        .iter()
        .filter_map(|e| match e {
            EntityInstance::Simple { record, .. } if record.name == "GEOMETRIC_SET" => {
                Some(references(args(record).get(1)))
            }
            _ => None,
        })
        .flatten()
        .collect();
    let mut out: Vec<u64> = entities
        .iter()
        .filter(|e| members.contains(&crate::cad::stepscan::id_of(e)) && is_bspline(e))
        .map(crate::cad::stepscan::id_of)
        .collect();
    out.sort_unstable();
    out
}

/// A B-spline surface's net: degrees, control point ids by row of u, the knot arguments as
/// written (multiplicities and knots, u then v), and its weights when rational.
struct Net<'e> {
    degree: (i64, i64),
    points: Vec<Vec<u64>>,
    knots: [&'e Parameter; 4],
    weights: Option<Vec<Vec<f64>>>,
}

fn net(e: &EntityInstance) -> Option<Net<'_>> {
    let (head, knots, weights): (&[Parameter], &[Parameter], Option<&Parameter>) = match e {
        EntityInstance::Simple { record, .. } => {
            let a = args(record);
            (a.get(1..)?, a.get(8..)?, None)
        }
        EntityInstance::Complex { subsuper, .. } => {
            let part = |n: &str| subsuper.0.iter().find(|r| r.name == n).map(args);
            (
                part("B_SPLINE_SURFACE")?,
                part("B_SPLINE_SURFACE_WITH_KNOTS")?,
                part("RATIONAL_B_SPLINE_SURFACE").and_then(|w| w.first()),
            )
        }
    };
    let int = |p: Option<&Parameter>| match p? {
        Parameter::Integer(i) => Some(*i),
        _ => None,
    };
    let Some(Parameter::List(rows)) = head.get(2) else {
        return None;
    };
    let points: Vec<Vec<u64>> = rows.iter().map(|r| references(Some(r))).collect();
    let weights = match weights {
        Some(Parameter::List(w)) => Some(
            w.iter()
                .map(|row| match row {
                    Parameter::List(v) => v
                        .iter()
                        .filter_map(|x| crate::cad::params::real(Some(x)))
                        .collect(),
                    _ => vec![],
                })
                .collect(),
        ),
        _ => None,
    };
    Some(Net {
        degree: (int(head.first())?, int(head.get(1))?),
        points,
        knots: [knots.first()?, knots.get(1)?, knots.get(2)?, knots.get(3)?],
        weights,
    })
}

/// An ADVANCED_FACE of a bare B-spline surface bounded by its own parameter range: its four
/// boundary rows as B-spline edges (corners at the corner control points, so the knots must be
/// clamped), a row collapsed to one point (a pole) left out.
fn natural_face(
    all: &HashMap<u64, &EntityInstance>,
    s: &Simple,
    id: u64,
    m: &mut Maker,
) -> Result<u64, String> {
    let n = net(all.get(&id).ok_or("not found")?).ok_or("its net cannot be read")?;
    let (nu, nv) = (n.points.len(), n.points.first().map_or(0, |r| r.len()));
    if nu < 2 || nv < 2 || n.points.iter().any(|r| r.len() != nv) {
        return Err("its control net is not a grid".into());
    }
    let clamped = |mults: &Parameter, degree: i64| {
        let m: Vec<i64> = match mults {
            Parameter::List(v) => v
                .iter()
                .filter_map(|x| match x {
                    Parameter::Integer(i) => Some(*i),
                    _ => None,
                })
                .collect(),
            _ => vec![],
        };
        m.first() == Some(&(degree + 1)) && m.last() == Some(&(degree + 1))
    };
    if !clamped(n.knots[0], n.degree.0) || !clamped(n.knots[1], n.degree.1) {
        return Err("its knots are not clamped (its corners are not its control points)".into());
    }
    let pos = |p: u64| {
        s.triple(Some(p))
            .ok_or(format!("point #{p} cannot be read"))
    };
    let mut vertices: Vec<(DVec3, u64)> = vec![];
    let mut vertex = |p: u64, m: &mut Maker| -> Result<u64, String> {
        let x = pos(p)?;
        let near = 1e-9 * (1.0 + x.length());
        if let Some(&(_, v)) = vertices.iter().find(|(q, _)| q.distance(x) <= near) {
            return Ok(v);
        }
        let v = m.add("VERTEX_POINT", vec![name(), r(p)]);
        vertices.push((x, v));
        Ok(v)
    };
    // (points along the row, its degree, multiplicities, knots, weights, used forward)
    let row_u = |j: usize| -> Vec<u64> { (0..nu).map(|i| n.points[i][j]).collect() };
    let w_u = |j: usize| {
        n.weights.as_ref().map(|w| {
            (0..nu)
                .filter_map(|i| w.get(i)?.get(j).copied())
                .collect::<Vec<f64>>()
        })
    };
    let w_v = |i: usize| {
        n.weights
            .as_ref()
            .map(|w| w.get(i).cloned().unwrap_or_default())
    };
    let rows = [
        (row_u(0), n.degree.0, n.knots[0], n.knots[2], w_u(0), true),
        (
            n.points[nu - 1].clone(),
            n.degree.1,
            n.knots[1],
            n.knots[3],
            w_v(nu - 1),
            true,
        ),
        (
            row_u(nv - 1),
            n.degree.0,
            n.knots[0],
            n.knots[2],
            w_u(nv - 1),
            false,
        ),
        (
            n.points[0].clone(),
            n.degree.1,
            n.knots[1],
            n.knots[3],
            w_v(0),
            false,
        ),
    ];
    let mut oriented = vec![];
    for (pts, degree, mults, knots, weights, forward) in rows {
        let (a, b) = (pos(pts[0])?, pos(pts[pts.len() - 1])?);
        let near = 1e-9 * (1.0 + a.length());
        let mut collapsed = true;
        for &p in &pts {
            collapsed &= pos(p)?.distance(a) <= near;
        }
        if collapsed {
            continue;
        }
        let _ = b;
        let list = Parameter::List(pts.iter().map(|&p| r(p)).collect());
        let unspecified = || Parameter::Enumeration("UNSPECIFIED".into());
        let curve = match weights {
            None => m.add(
                "B_SPLINE_CURVE_WITH_KNOTS",
                vec![
                    name(),
                    Parameter::Integer(degree),
                    list,
                    unspecified(),
                    flag(false),
                    flag(false),
                    mults.clone(),
                    knots.clone(),
                    unspecified(),
                ],
            ),
            Some(w) => m.add_complex(vec![
                ("BOUNDED_CURVE", vec![]),
                (
                    "B_SPLINE_CURVE",
                    vec![
                        Parameter::Integer(degree),
                        list,
                        unspecified(),
                        flag(false),
                        flag(false),
                    ],
                ),
                (
                    "B_SPLINE_CURVE_WITH_KNOTS",
                    vec![mults.clone(), knots.clone(), unspecified()],
                ),
                ("CURVE", vec![]),
                ("GEOMETRIC_REPRESENTATION_ITEM", vec![]),
                (
                    "RATIONAL_B_SPLINE_CURVE",
                    vec![Parameter::List(
                        w.into_iter().map(Parameter::Real).collect(),
                    )],
                ),
                ("REPRESENTATION_ITEM", vec![name()]),
            ]),
        };
        let (va, vb) = (vertex(pts[0], m)?, vertex(pts[pts.len() - 1], m)?);
        let edge = m.add(
            "EDGE_CURVE",
            vec![name(), r(va), r(vb), r(curve), flag(true)],
        );
        oriented.push(r(m.add(
            "ORIENTED_EDGE",
            vec![
                name(),
                Parameter::NotProvided,
                Parameter::NotProvided,
                r(edge),
                flag(forward),
            ],
        )));
    }
    let lp = m.add("EDGE_LOOP", vec![name(), Parameter::List(oriented)]);
    let bound = m.add("FACE_OUTER_BOUND", vec![name(), r(lp), flag(true)]);
    Ok(m.add(
        "ADVANCED_FACE",
        vec![name(), Parameter::List(vec![r(bound)]), r(id), flag(true)],
    ))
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
    let bare = bare_surfaces(entities);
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
                    let ta = args(t);
                    let sense = |p: Option<&Parameter>| !matches!(p, Some(Parameter::Enumeration(v)) if v == "F");
                    let basis = reference(ta.get(1)).ok_or("a trimmed surface without basis")?;
                    (basis, sense(ta.get(6)) == sense(ta.get(7)))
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
        match natural_face(&all, &s, id, &mut m) {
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
        let area: f64 = mesh
            .quads
            .iter()
            .map(|q| {
                let p = q.map(|i| mesh.nodes[i]);
                0.5 * (p[2] - p[0]).cross(p[3] - p[1]).length()
            })
            .sum();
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

        let area: f64 = mesh
            .quads
            .iter()
            .map(|q| {
                let p = q.map(|i| mesh.nodes[i]);
                0.5 * (p[2] - p[0]).cross(p[3] - p[1]).length()
            })
            .sum();
        let half = 50.0 * std::f64::consts::PI;
        assert!((area - half).abs() < 0.01 * half, "{area}");
    }

    /// A GEOMETRIC_SET of two bare B-spline patches: a flat 30 x 20 one of degrees (2, 1), and a
    /// quarter cylinder of radius 10 and length 25 (rational, degree 2 round it). Each reads as
    /// the face its parameter range bounds (four edges, corners at the corner control points)
    /// and meshes to its area.
    #[test]
    fn bare_surfaces_of_a_geometric_set_are_faces_bounded_by_their_range() {
        let w = std::f64::consts::FRAC_1_SQRT_2;
        let text = format!(
            "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n\
            #1=CARTESIAN_POINT('',(0.,0.,0.));\n#2=CARTESIAN_POINT('',(0.,20.,0.));\n\
            #3=CARTESIAN_POINT('',(15.,0.,0.));\n#4=CARTESIAN_POINT('',(15.,20.,0.));\n\
            #5=CARTESIAN_POINT('',(30.,0.,0.));\n#6=CARTESIAN_POINT('',(30.,20.,0.));\n\
            #7=B_SPLINE_SURFACE_WITH_KNOTS('flat',2,1,((#1,#2),(#3,#4),(#5,#6)),.UNSPECIFIED.,.F.,.F.,.F.,(3,3),(2,2),(0.,1.),(0.,1.),.UNSPECIFIED.);\n\
            #11=CARTESIAN_POINT('',(10.,0.,50.));\n#12=CARTESIAN_POINT('',(10.,0.,75.));\n\
            #13=CARTESIAN_POINT('',(10.,10.,50.));\n#14=CARTESIAN_POINT('',(10.,10.,75.));\n\
            #15=CARTESIAN_POINT('',(0.,10.,50.));\n#16=CARTESIAN_POINT('',(0.,10.,75.));\n\
            #17=(BOUNDED_SURFACE()B_SPLINE_SURFACE(2,1,((#11,#12),(#13,#14),(#15,#16)),.UNSPECIFIED.,.F.,.F.,.F.)\
            B_SPLINE_SURFACE_WITH_KNOTS((3,3),(2,2),(0.,1.),(0.,1.),.UNSPECIFIED.)GEOMETRIC_REPRESENTATION_ITEM()\
            RATIONAL_B_SPLINE_SURFACE(((1.,1.),({w},{w}),(1.,1.)))REPRESENTATION_ITEM('quarter')SURFACE());\n\
            #20=GEOMETRIC_SET('',(#7,#17));\nENDSEC;\nEND-ISO-10303-21;\n"
        );
        let m = crate::cad::step::parse(&text, Path::new("set.step")).unwrap();
        assert!(
            m.dropped.is_empty(),
            "{:?}",
            m.dropped.iter().map(|d| &d.reason).collect::<Vec<_>>()
        );
        assert_eq!(m.faces.len(), 2);
        let corners = [
            vec![(0., 0., 0.), (30., 0., 0.), (30., 20., 0.), (0., 20., 0.)],
            vec![
                (10., 0., 50.),
                (0., 10., 50.),
                (0., 10., 75.),
                (10., 0., 75.),
            ],
        ];
        let areas = [600.0, 0.5 * std::f64::consts::PI * 10.0 * 25.0];
        for (k, f) in m.faces.iter().enumerate() {
            assert_eq!(f.step_id, Some([7, 17][k]));
            assert_eq!(f.loops[0].len(), 4);
            for &(x, y, z) in &corners[k] {
                let c = glam::DVec3::new(x, y, z);
                assert!(
                    f.vertices.iter().any(|v| v.distance(c) < 1e-9),
                    "{c} of face {k}"
                );
            }
            let opts = crate::MeshOptions {
                size: Some(1.0),
                ..Default::default()
            };
            let (mesh, report) = crate::mesh_face(f, &[], &opts).unwrap();
            assert!(report.is_ok());
            let area: f64 = mesh
                .quads
                .iter()
                .map(|q| {
                    let p = q.map(|i| mesh.nodes[i]);
                    0.5 * (p[2] - p[0]).cross(p[3] - p[1]).length()
                })
                .sum();
            assert!(
                (area - areas[k]).abs() < 2e-3 * areas[k],
                "face {k}: {area} against {}",
                areas[k]
            );
        }
    }
}
