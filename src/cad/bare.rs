//! Faces of a surface model of bare patches (docs/ARCHITECTURE.md, "STEP import"): a
//! GEOMETRIC_SET holding B-spline surfaces with no boundary curves (lofts, class-A patches;
//! OpenCASCADE makes each a face). Each becomes the ADVANCED_FACE its parameter range bounds.

use crate::cad::conics::Simple;
use crate::cad::params::{args, flag, ints, name, r, reals, references, Maker};
use glam::DVec3;
use ruststep::ast::{EntityInstance, Parameter};
use std::collections::HashMap;

/// The B-spline surfaces a GEOMETRIC_SET holds bare (a surface model of untrimmed patches, as
/// CAD systems write lofts and class-A patches; OpenCASCADE makes each a face), in id order.
pub(crate) fn bare_surfaces(entities: &[EntityInstance]) -> Vec<u64> {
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
        Some(Parameter::List(w)) => Some(w.iter().map(|row| reals(Some(row))).collect()),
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
pub(crate) fn natural_face(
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
        let m = ints(Some(mults));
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
    // each direction's degree, multiplicities and knots; a row's points, weights, and whether
    // the loop runs along it
    let along_u = (n.degree.0, (n.knots[0], n.knots[2]));
    let along_v = (n.degree.1, (n.knots[1], n.knots[3]));
    let row_u = |j: usize| -> Vec<u64> { (0..nu).map(|i| n.points[i][j]).collect() };
    let w_u = |j: usize| {
        n.weights
            .as_ref()
            .map(|w| (0..nu).filter_map(|i| w.get(i)?.get(j).copied()).collect())
    };
    let w_v = |i: usize| {
        n.weights
            .as_ref()
            .map(|w| w.get(i).cloned().unwrap_or_default())
    };
    let rows = [
        (row_u(0), along_u, w_u(0), true),
        (n.points[nu - 1].clone(), along_v, w_v(nu - 1), true),
        (row_u(nv - 1), along_u, w_u(nv - 1), false),
        (n.points[0].clone(), along_v, w_v(0), false),
    ];
    let mut oriented = vec![];
    for (pts, (degree, knots), weights, forward) in rows {
        let a = pos(pts[0])?;
        let near = 1e-9 * (1.0 + a.length());
        let mut collapsed = true;
        for &p in &pts {
            collapsed &= pos(p)?.distance(a) <= near;
        }
        if collapsed {
            continue;
        }
        let curve = row_curve(m, degree, &pts, knots, weights);
        let (va, vb) = (vertex(pts[0], m)?, vertex(pts[pts.len() - 1], m)?);
        let edge = m.add(
            "EDGE_CURVE",
            vec![name(), r(va), r(vb), r(curve), flag(true)],
        );
        oriented.push(r(m.oriented_edge(edge, forward)));
    }
    let lp = m.add("EDGE_LOOP", vec![name(), Parameter::List(oriented)]);
    let bound = m.add("FACE_OUTER_BOUND", vec![name(), r(lp), flag(true)]);
    Ok(m.add(
        "ADVANCED_FACE",
        vec![name(), Parameter::List(vec![r(bound)]), r(id), flag(true)],
    ))
}

/// One boundary row of a net as a B-spline curve (rational, a complex instance, when the
/// surface is): its degree, points, multiplicities and knots as the surface writes them.
fn row_curve(
    m: &mut Maker,
    degree: i64,
    pts: &[u64],
    (mults, knots): (&Parameter, &Parameter),
    weights: Option<Vec<f64>>,
) -> u64 {
    let list = Parameter::List(pts.iter().map(|&p| r(p)).collect());
    let unspecified = || Parameter::Enumeration("UNSPECIFIED".into());
    match weights {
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
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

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
            let area = mesh.area();
            assert!(
                (area - areas[k]).abs() < 2e-3 * areas[k],
                "face {k}: {area} against {}",
                areas[k]
            );
        }
    }
}
