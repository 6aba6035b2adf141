//! Faces that are a whole sphere (docs/ARCHITECTURE.md, "STEP import"): a ball is written as one
//! ADVANCED_FACE on a SPHERICAL_SURFACE bounded by a VERTEX_LOOP alone, or by nothing; truck
//! reads no such face. Each is split into two hemispheres by the great circle through its
//! vertex (through its pole when it has none), one edge run one way by each half, which the
//! pole charts then mesh as discs (docs/method.md, "Poles"). The second half is a new face,
//! named by the first's id.

use crate::cad::conics::Simple;
use crate::cad::params::{args, flag, name, r, real, reference, references, Maker};
use ruststep::ast::{EntityInstance, Parameter};
use std::collections::HashMap;

/// Split every whole-sphere face of `entities`; returns each new face's id with the id of the
/// face it is the other half of.
pub fn split(entities: &mut Vec<EntityInstance>) -> HashMap<u64, u64> {
    let mut halves = HashMap::new();
    let sphere = |e: &EntityInstance| matches!(e, EntityInstance::Simple { record, .. } if record.name == "SPHERICAL_SURFACE");
    if !entities.iter().any(sphere) {
        return halves;
    }
    let s = Simple::new(entities);
    let faces: Vec<(u64, Whole)> = entities
        .iter()
        .filter_map(|e| match e {
            EntityInstance::Simple { id, record } if record.name == "ADVANCED_FACE" => {
                Some((*id, whole(&s, *id)?))
            }
            _ => None,
        })
        .collect();
    if faces.is_empty() {
        return halves;
    }
    let mut m = Maker::after(entities);
    // each face's new bounds, and its other half
    let mut bounds: HashMap<u64, Parameter> = HashMap::new();
    for (face, w) in faces {
        if let Some((first, other)) = halve(&s, &mut m, w) {
            bounds.insert(face, first);
            halves.insert(other, face);
        }
    }
    let second: HashMap<u64, u64> = halves.iter().map(|(&b, &a)| (a, b)).collect();
    for e in entities.iter_mut() {
        let EntityInstance::Simple { id, record } = e else {
            continue;
        };
        let Parameter::List(a) = &mut record.parameter else {
            continue;
        };
        if let Some(b) = bounds.remove(id) {
            a[1] = b;
        } else if record.name.ends_with("_SHELL") {
            // the other half beside the first in every shell that holds it
            if let Some(Parameter::List(list)) = a.get_mut(1) {
                let mut out = Vec::with_capacity(list.len() + 1);
                for p in list.drain(..) {
                    let extra = reference(Some(&p)).and_then(|f| second.get(&f)).copied();
                    out.push(p);
                    out.extend(extra.map(r));
                }
                *list = out;
            }
        }
    }
    entities.append(&mut m.made);
    halves
}

/// A face's sphere when the face is the whole of it: (surface, its placement, radius, same
/// sense, the vertex loop's vertex).
type Whole = (u64, u64, f64, bool, Option<u64>);

fn whole(s: &Simple, id: u64) -> Option<Whole> {
    let f = s.rec(id).filter(|f| f.name == "ADVANCED_FACE")?;
    let a = args(f);
    let surface = reference(a.get(2))?;
    let sphere = s.rec(surface).filter(|x| x.name == "SPHERICAL_SURFACE")?;
    // every bound a vertex loop (or none at all)
    let loops: Vec<Option<&ruststep::ast::Record>> = references(a.get(1))
        .iter()
        .map(|&b| {
            s.rec(b)
                .and_then(|fb| reference(args(fb).get(1)))
                .and_then(|l| s.rec(l))
                .filter(|l| l.name == "VERTEX_LOOP")
        })
        .collect();
    if loops.iter().any(|l| l.is_none()) {
        return None;
    }
    let vertex = loops
        .first()
        .copied()
        .flatten()
        .and_then(|l| reference(args(l).get(1)));
    let sa = args(sphere);
    let same = !matches!(a.get(3), Some(Parameter::Enumeration(v)) if v == "F");
    Some((
        surface,
        reference(sa.get(1))?,
        real(sa.get(2))?,
        same,
        vertex,
    ))
}

/// The two halves of a whole sphere: the first's new bounds, and the second face.
fn halve(s: &Simple, m: &mut Maker, w: Whole) -> Option<(Parameter, u64)> {
    let (surface, axis, radius, same, vertex) = w;
    s.rec(axis).filter(|p| p.name == "AXIS2_PLACEMENT_3D")?;
    let (origin, frame) = s.frame(axis)?;
    let (x, z) = (frame.x_axis, frame.z_axis);
    // the great circle through the file's vertex (OpenCASCADE keeps it: so does the
    // split), else through the pole; the halves lie either side of it
    let on_sphere = |v: &u64| {
        let p = s.triple(reference(args(s.rec(*v)?).get(1)))?;
        ((p.distance(origin) - radius).abs() <= 1e-6 * radius).then_some(p)
    };
    let (vertex, at) = match vertex.and_then(|v| Some((v, on_sphere(&v)?))) {
        Some(v) => v,
        None => {
            let p = origin + radius * z;
            let point = m.point(p);
            (m.add("VERTEX_POINT", vec![name(), r(point)]), p)
        }
    };
    let radial = (at - origin) / radius;
    let normal = radial.cross(z).try_normalize().unwrap_or(x);
    let (dn, dr) = (m.direction(normal), m.direction(radial));
    let centre = m.point(origin);
    let frame = m.add("AXIS2_PLACEMENT_3D", vec![name(), r(centre), r(dn), r(dr)]);
    let circle = m.add("CIRCLE", vec![name(), r(frame), Parameter::Real(radius)]);
    let edge = m.add(
        "EDGE_CURVE",
        vec![name(), r(vertex), r(vertex), r(circle), flag(true)],
    );
    // the first half's boundary runs round the circle's normal as the face's normal does
    let mut bound = |sense: bool| {
        let oriented = m.oriented_edge(edge, sense);
        let lp = m.add(
            "EDGE_LOOP",
            vec![name(), Parameter::List(vec![r(oriented)])],
        );
        m.add("FACE_OUTER_BOUND", vec![name(), r(lp), flag(true)])
    };
    let (north, south) = (bound(same), bound(!same));
    let other = m.add(
        "ADVANCED_FACE",
        vec![
            name(),
            Parameter::List(vec![r(south)]),
            r(surface),
            flag(same),
        ],
    );
    Some((Parameter::List(vec![r(north)]), other))
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    /// A ball of radius 10 at (5, 0, 0), as one face bounded by a vertex loop at its pole (and
    /// again with no bound at all): read as two hemispheres split through that vertex, meshed
    /// as a closed shell of quads with the ball's area.
    #[test]
    fn a_whole_sphere_is_read_as_two_hemispheres_and_meshed_closed() {
        for bounds in ["(#9)", "()"] {
            let text = format!(
                "ISO-10303-21;\nHEADER;\nENDSEC;\nDATA;\n\
                 #1=CARTESIAN_POINT('',(5.,0.,0.));\n#2=DIRECTION('',(0.,0.,1.));\n\
                 #3=DIRECTION('',(1.,0.,0.));\n#4=AXIS2_PLACEMENT_3D('',#1,#2,#3);\n\
                 #5=SPHERICAL_SURFACE('',#4,10.);\n#6=CARTESIAN_POINT('',(5.,0.,10.));\n\
                 #7=VERTEX_POINT('',#6);\n#8=VERTEX_LOOP('',#7);\n#9=FACE_BOUND('',#8,.T.);\n\
                 #10=ADVANCED_FACE('ball',{bounds},#5,.T.);\n#11=CLOSED_SHELL('',(#10));\n\
                 ENDSEC;\nEND-ISO-10303-21;\n"
            );
            let m = crate::cad::step::parse(&text, Path::new("ball.step")).unwrap();
            assert!(m.dropped.is_empty(), "{:?}", m.dropped[0].reason);
            assert_eq!(m.faces.len(), 2);
            assert!(m.faces.iter().all(|f| f.step_id == Some(10)));
            // split through the file's vertex (the pole, when it has none): the same here
            for f in &m.faces {
                assert_eq!(f.vertices.len(), 1);
                assert!(f.vertices[0].distance(glam::DVec3::new(5.0, 0.0, 10.0)) < 1e-12);
            }
            let opts = crate::MeshOptions {
                size: Some(1.5),
                ..Default::default()
            };
            let faces: Vec<&crate::geometry::model::Face> = m.faces.iter().collect();
            let shell = crate::mesh_shell(&faces, &[], &opts).unwrap();
            assert!(shell.failed.is_empty(), "{:?}", shell.failed);
            assert!(shell.mesh.tris.is_empty());
            let defects = crate::mesh::invariants::check(&shell.mesh, 1.5, &|_, _| false);
            assert!(defects.is_empty(), "{defects}");
            // closed: every edge in two quads; outward: a positive volume
            let mut uses: std::collections::HashMap<(usize, usize), u32> = Default::default();
            let (mut area, mut volume) = (0.0, 0.0);
            let c = glam::DVec3::new(5.0, 0.0, 0.0);
            for q in &shell.mesh.quads {
                for k in 0..4 {
                    let (a, b) = (q[k], q[(k + 1) % 4]);
                    *uses.entry((a.min(b), a.max(b))).or_default() += 1;
                }
                let p = q.map(|i| shell.mesh.nodes[i] - c);
                area += 0.5 * (p[2] - p[0]).cross(p[3] - p[1]).length();
                volume += (p[0].dot(p[1].cross(p[2])) + p[0].dot(p[2].cross(p[3]))) / 6.0;
            }
            assert!(uses.values().all(|&n| n == 2));
            let (a0, v0) = (
                400.0 * std::f64::consts::PI,
                4000.0 / 3.0 * std::f64::consts::PI,
            );
            assert!((area - a0).abs() < 0.02 * a0, "area {area} against {a0}");
            assert!(
                volume > 0.95 * v0 && volume < v0,
                "volume {volume} against {v0}"
            );
        }
    }
}
