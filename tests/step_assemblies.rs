//! STEP assemblies (issue #30): every instance of every product placed where its occurrence
//! puts it, composed down the tree, each a part named `product#k`. The fixtures are cadquery
//! assemblies (scripts/make_models.py, `placed_assemblies`); crosscheck.py compares the same
//! placements with OpenCASCADE's.

mod common;

use glam::{DAffine3, DMat3, DQuat, DVec3};
use proptest::prelude::*;
use std::path::Path;
use weldmap::assembly::{mesh_assembly, Part};
use weldmap::step::{self, StepModel};
use weldmap::{welds, MeshOptions, Method};

/// The vertices of part `k` (each face's, so repeated), in face order.
fn vertices(m: &StepModel, k: usize) -> Vec<DVec3> {
    m.faces
        .iter()
        .filter(|f| m.shells[k].contains(&f.index))
        .flat_map(|f| f.vertices.iter().copied())
        .collect()
}

/// Every point of `a` within `tol` of a point of `b` and the other way round.
fn same_points(a: &[DVec3], b: &[DVec3], tol: f64) -> bool {
    let near = |p: &DVec3, q: &[DVec3]| q.iter().any(|x| (*x - *p).length() <= tol);
    a.iter().all(|p| near(p, b)) && b.iter().all(|p| near(p, a))
}

/// The corners of the box [0, l] × [0, w] × [0, t], as cadquery builds `box(centered=False)`.
fn box_corners(l: f64, w: f64, t: f64) -> Vec<DVec3> {
    let mut out = vec![];
    for x in [0.0, l] {
        for y in [0.0, w] {
            for z in [0.0, t] {
                out.push(DVec3::new(x, y, z));
            }
        }
    }
    out
}

/// Sorted distances between every pair of points: equal for congruent point sets.
fn distances(p: &[DVec3]) -> Vec<f64> {
    let mut d = vec![];
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            d.push((p[i] - p[j]).length());
        }
    }
    d.sort_by(f64::total_cmp);
    d
}

#[test]
fn placed_plates_are_two_parts_of_six_faces_the_second_moved_and_turned() {
    let m = step::read(&common::model("placed_plates.step")).unwrap();
    assert_eq!((m.faces.len(), m.shells.len()), (12, 2));
    let names: Vec<_> = m.parts.iter().map(|p| p.name.clone().unwrap()).collect();
    assert_eq!(names, ["plate_a#1", "plate_b#1"]);
    assert_eq!(m.parts[1].path, ["placed_plates", "plate_b"]);
    // make_models.py: plate_b is 150 × 60 × 1, moved to (200, 10, 1) and turned 30° about z
    let to = DAffine3::from_rotation_translation(
        DQuat::from_rotation_z(30f64.to_radians()),
        DVec3::new(200.0, 10.0, 1.0),
    );
    let want: Vec<DVec3> = box_corners(150.0, 60.0, 1.0)
        .into_iter()
        .map(|p| to.transform_point3(p))
        .collect();
    assert!(same_points(&vertices(&m, 1), &want, 1e-9));
    assert!(same_points(
        &vertices(&m, 0),
        &box_corners(300.0, 100.0, 1.0),
        1e-9
    ));
}

#[test]
fn the_welds_between_placed_plates_become_connectors() {
    let m = step::read(&common::model("placed_plates.step")).unwrap();
    let parts: Vec<Part> = m
        .shells
        .iter()
        .zip(&m.parts)
        .map(|(r, p)| Part {
            name: p.name.clone().unwrap(),
            faces: m.faces.iter().filter(|f| r.contains(&f.index)).collect(),
        })
        .collect();
    let w = welds::read(&common::model("placed_plates_welds.csv")).unwrap();
    let opts = MeshOptions {
        size: Some(5.0),
        method: Method::Constrained,
        ..Default::default()
    };
    let asm = mesh_assembly(&parts, &w, &opts, 5.0).unwrap();
    assert_eq!(asm.welds.len(), 3);
    // the plates are 1 mm sheet solids, touching: each is meshed as its mid-surface, so a
    // connector spans half of each thickness (docs/method.md, "Sheet solids")
    for j in &asm.welds {
        let mut on: Vec<usize> = j.joints.iter().map(|x| x.part).collect();
        on.sort();
        assert_eq!(on, [0, 1], "weld {} joins {on:?}", j.id);
        assert!(
            j.gaps.iter().all(|g| (g - 1.0).abs() < 1e-6),
            "{:?}",
            j.gaps
        );
    }
    assert!(asm.parts.iter().all(|p| p.sheet.is_some()));
    assert_eq!(asm.mesh.connectors.len(), 3);
}

#[test]
fn a_nested_assembly_places_each_of_the_four_brackets_of_one_product() {
    let m = step::read(&common::model("nested_assembly.step")).unwrap();
    assert_eq!((m.faces.len(), m.shells.len()), (38, 5));
    let names: Vec<String> = m.parts.iter().map(|p| p.name.clone().unwrap()).collect();
    assert_eq!(
        names,
        [
            "floor#1",
            "bracket#1",
            "bracket#2",
            "bracket#3",
            "bracket#4"
        ]
    );
    assert_eq!(m.parts[3].path, ["nested_assembly", "right", "bracket"]);
    // one shape placed four times: congruent, and in four different places
    let first = distances(&vertices(&m, 1));
    let mut origins = vec![];
    for k in 1..5 {
        let d = distances(&vertices(&m, k));
        assert!(first.iter().zip(&d).all(|(a, b)| (a - b).abs() < 1e-9));
        origins.push(DVec3::from_array(m.parts[k].origin));
    }
    for i in 0..4 {
        for j in i + 1..4 {
            assert!((origins[i] - origins[j]).length() > 10.0);
        }
    }
    // every bracket stands on the floor (z from 0 up), inside its outline
    let floor = vertices(&m, 0);
    let (lo, hi) = floor
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), p| {
            (a.min(*p), b.max(*p))
        });
    for k in 1..5 {
        for p in vertices(&m, k) {
            assert!(p.z >= -1e-9 && p.x >= lo.x - 1e-9 && p.x <= hi.x + 1e-9);
            assert!(p.y >= lo.y - 1e-9 && p.y <= hi.y + 1e-9, "{p}");
        }
    }
}

#[test]
fn a_file_that_places_nothing_lists_no_parts() {
    let m = step::read(&common::model("semi_annulus.step")).unwrap();
    assert!(m.parts.is_empty());
    assert_eq!(m.shells.len(), 1);
}

/// A compound OpenCASCADE writes as an assembly of products it names itself: its members are
/// placed, and keep the file's part names (no product name to give them).
#[test]
fn a_compounds_made_up_products_give_no_part_names() {
    let m = step::read(&common::model("lap_joint.step")).unwrap();
    assert_eq!(m.shells.len(), 2);
    assert!(m.parts.iter().all(|p| p.name.is_none()), "{:?}", m.parts);
}

/// The right-handed frame of an AXIS2_PLACEMENT_3D (ISO 10303-42): z the axis, x the
/// reference direction made normal to it.
fn frame(origin: DVec3, axis: DVec3, reference: DVec3) -> DAffine3 {
    let z = axis.normalize();
    let x = (reference - z * reference.dot(z)).normalize();
    DAffine3::from_mat3_translation(DMat3::from_cols(x, z.cross(x), z), origin)
}

fn unit() -> impl Strategy<Value = DVec3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_map(|(x, y, z)| DVec3::new(x, y, z))
        .prop_filter("not too short", |v| v.length() > 0.2)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any placement the file gives the second plate (any origin, axis and reference
    /// direction, the reference not normal to the axis) moves it rigidly there.
    #[test]
    fn any_placement_moves_the_part_rigidly(
        o in (-500.0..500.0f64, -500.0..500.0f64, -500.0..500.0f64),
        axis in unit(),
        reference in unit(),
    ) {
        prop_assume!(axis.normalize().cross(reference.normalize()).length() > 0.1);
        let text = std::fs::read_to_string(common::model("placed_plates.step")).unwrap();
        let f = |v: DVec3| format!("({:.17e},{:.17e},{:.17e})", v.x, v.y, v.z);
        let origin = DVec3::new(o.0, o.1, o.2);
        let moved = text
            .replace("#20 = CARTESIAN_POINT('',(200.,10.,1.));", &format!("#20 = CARTESIAN_POINT('',{});", f(origin)))
            .replace("#21 = DIRECTION('',(0.,-0.,1.));", &format!("#21 = DIRECTION('',{});", f(axis)))
            .replace("#22 = DIRECTION('',(0.866025403784,0.5,0.));", &format!("#22 = DIRECTION('',{});", f(reference)));
        prop_assert_ne!(&moved, &text);
        let m = step::parse(&moved, Path::new("placed_plates.step")).unwrap();
        let to = frame(origin, axis, reference);
        let want: Vec<DVec3> = box_corners(150.0, 60.0, 1.0).into_iter().map(|p| to.transform_point3(p)).collect();
        prop_assert!(same_points(&vertices(&m, 1), &want, 1e-9));
        prop_assert!(same_points(&vertices(&m, 0), &box_corners(300.0, 100.0, 1.0), 1e-9));
        // the surfaces moved with the vertices: each vertex lies on its face's surface
        for face in m.faces.iter().filter(|f| m.shells[1].contains(&f.index)) {
            for p in &face.vertices {
                let uv = face.surface.global_nearest(*p).unwrap();
                prop_assert!((face.surface.eval(uv) - *p).length() < 1e-6);
            }
        }
    }
}

/// A cone's section parallel to its axis, bounded by two HYPERBOLA edges (truck's own trimming
/// of them can run without end): read, on the section's plane, its area OpenCASCADE's.
#[test]
fn a_face_bounded_by_hyperbolas_reads_and_meshes_to_its_area() {
    let m = step::read(&common::model("hyperbola_face.step")).unwrap();
    assert_eq!((m.faces.len(), m.dropped.len()), (1, 0));
    let f = &m.faces[0];
    assert_eq!(f.edges.len(), 3);
    // every edge runs on the plane x = 10 and on the cone x² + y² = (40 (1 - z/80))²
    for e in &f.edges {
        let (t0, t1) = e.curve.range();
        for k in 0..=10 {
            let p = e.curve.eval(t0 + (t1 - t0) * k as f64 / 10.0);
            assert!((p.x - 10.0).abs() < 1e-9, "{p}");
            let r = 40.0 * (1.0 - p.z / 80.0);
            assert!(
                p.z.abs() < 1e-9 || (p.x * p.x + p.y * p.y - r * r).abs() < 1e-6,
                "{p}"
            );
        }
    }
    let occ = common::occ_area("hyperbola_face");
    let (_, welds, shell) = common::mesh_fixture("hyperbola_face", 3.0);
    let area = common::quad_area(&shell.mesh);
    assert!((area / occ - 1.0).abs() < 0.005, "{area} against {occ}");
    assert_eq!(shell.mesh.welds.len(), welds.len());
}

/// A band of a cylinder written as two full circles and no seam (as some exporters write it):
/// read with a seam of its own, one loop of four sides, meshed with its welds on nodes, every
/// node on the cylinder, the area 2πrh (scripts/make_models.py: r 30, h 40).
#[test]
fn a_seamless_band_gets_a_seam_and_meshes_as_a_rectangle() {
    let m = step::read(&common::model("seamless_band.step")).unwrap();
    assert_eq!((m.faces.len(), m.dropped.len()), (1, 0));
    let f = &m.faces[0];
    assert_eq!(f.loops.len(), 1);
    assert_eq!(f.loops[0].len(), 4);
    let loops = weldmap::param::sample_loops(f);
    assert!(loops[0].closes);
    let (_, welds, shell) = common::mesh_fixture("seamless_band", 4.0);
    assert_eq!(shell.mesh.welds.len(), welds.len());
    for p in &shell.mesh.nodes {
        assert!((p.truncate().length() - 30.0).abs() < 1e-6, "{p}");
        assert!(p.z > -1e-9 && p.z < 40.0 + 1e-9);
    }
    let area = common::quad_area(&shell.mesh);
    let exact = 2.0 * std::f64::consts::PI * 30.0 * 40.0;
    assert!((area / exact - 1.0).abs() < 0.01, "{area} against {exact}");
    assert!(shell.mesh.tris.is_empty());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any seamless band (radius, height, where each circle's vertex sits, which way the second
    /// circle runs, the size) meshes as a rectangle: quads only, sound, every node on the
    /// cylinder and between its ends, the area that of the polygon its rings make.
    #[test]
    fn any_seamless_band_meshes_round_its_cylinder(
        r in 2.0..100.0f64,
        h in 1.0..100.0f64,
        a0 in 0.0..std::f64::consts::TAU,
        a1 in prop_oneof![Just(-1.0), 0.0..std::f64::consts::TAU],
        same_way in any::<bool>(),
        fine in 0.1..1.0f64,
    ) {
        // a1 = -1: the second circle's vertex above the first's
        let a1 = if a1 < 0.0 { a0 } else { a1 };
        let text = std::fs::read_to_string(common::model("seamless_band.step")).unwrap();
        let f = |x: f64| format!("{x:.17e}");
        let at = |a: f64, z: f64| format!("({},{},{})", f(r * a.cos()), f(r * a.sin()), f(z));
        let dir = |a: f64| format!("({},{},0.)", f(a.cos()), f(a.sin()));
        let band = text
            .replace("#23 = CARTESIAN_POINT('',(30.,0.,0.));", &format!("#23 = CARTESIAN_POINT('',{});", at(a0, 0.0)))
            .replace("#35 = CARTESIAN_POINT('',(30.,0.,40.));", &format!("#35 = CARTESIAN_POINT('',{});", at(a1, h)))
            .replace("#29 = DIRECTION('',(1.,0.,-0.));", &format!("#29 = DIRECTION('',{});", dir(a0)))
            .replace("#41 = DIRECTION('',(1.,0.,-0.));", &format!("#41 = DIRECTION('',{});", dir(a1)))
            .replace("#39 = CARTESIAN_POINT('',(0.,0.,40.));", &format!("#39 = CARTESIAN_POINT('',(0.,0.,{}));", f(h)))
            .replace("CIRCLE('',#26,30.)", &format!("CIRCLE('',#26,{})", f(r)))
            .replace("CIRCLE('',#38,30.)", &format!("CIRCLE('',#38,{})", f(r)))
            .replace("CYLINDRICAL_SURFACE('',#43,30.)", &format!("CYLINDRICAL_SURFACE('',#43,{})", f(r)))
            .replace("#32 = ORIENTED_EDGE('',*,*,#33,.F.);", if same_way { "#32 = ORIENTED_EDGE('',*,*,#33,.T.);" } else { "#32 = ORIENTED_EDGE('',*,*,#33,.F.);" });
        let m = step::parse(&band, Path::new("band.step")).unwrap();
        prop_assert_eq!(m.faces.len(), 1);
        prop_assert_eq!(m.faces[0].loops.len(), 1);
        let size = fine * r.min(h).max(1.0);
        let faces: Vec<&weldmap::model::Face> = m.faces.iter().collect();
        let opts = MeshOptions { size: Some(size), method: Method::Constrained, ..Default::default() };
        let shell = weldmap::mesh_shell(&faces, &[], &opts).unwrap();
        prop_assert!(shell.failed.is_empty(), "{:?}", shell.failed);
        prop_assert!(shell.mesh.tris.is_empty() && !shell.mesh.quads.is_empty());
        common::assert_sound(faces.iter().copied(), &shell.mesh, size, "band");
        for p in &shell.mesh.nodes {
            prop_assert!((p.truncate().length() - r).abs() < 1e-6 * r, "{}", p);
            prop_assert!(p.z > -1e-6 && p.z < h + 1e-6);
        }
        let ring = shell.mesh.nodes.iter().filter(|p| p.z.abs() < 1e-9).count() as f64;
        let exact = std::f64::consts::TAU * r * h;
        let polygon = exact * (std::f64::consts::PI / ring).sin() / (std::f64::consts::PI / ring);
        let area = common::quad_area(&shell.mesh);
        // the seam joins the two circles' vertices: with them above one another the quads are
        // the rings' polygon's; else the grid is sheared round the band, and its twisted quads
        // lose area (a few per cent at coarse sizes)
        let least = if (a1 - a0).abs() < 1e-12 { polygon * (1.0 - 1e-6) } else { polygon * 0.9 };
        prop_assert!(area <= exact * (1.0 + 1e-9) && area >= least, "{} in [{}, {}]", area, least, exact);
    }
}
