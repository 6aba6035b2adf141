//! Sphere faces round and through a pole, and flat rings (docs/method.md, "Poles"): the domed
//! can's cap as OpenCASCADE writes it (a seam to the pole) and as CATIA and NX do (its circle
//! alone, winding round the sphere's parameters), a quarter dome whose boundary runs through
//! the pole, and a flat ring of two one-vertex circles. Each meshes as quads only, conforming
//! (no crack) and sound, its area OpenCASCADE's, every weld on a node, every element facing the same way
//! as its neighbours.

mod common;

use std::collections::HashMap;

fn area_of(name: &str) -> f64 {
    let text = std::fs::read_to_string(common::model("areas.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).unwrap()[name]["area"]
        .as_f64()
        .unwrap()
}

/// Every quad edge shared by two quads runs one way in one and the other way in the other.
fn consistently_oriented(quads: &[[usize; 4]]) -> Result<(), String> {
    let mut seen: HashMap<(usize, usize), usize> = HashMap::new();
    for (k, q) in quads.iter().enumerate() {
        for j in 0..4 {
            if let Some(o) = seen.insert((q[j], q[(j + 1) % 4]), k) {
                return Err(format!(
                    "quads {o} and {k} run edge {:?} the same way",
                    (q[j], q[(j + 1) % 4])
                ));
            }
        }
    }
    Ok(())
}

fn check_shell(name: &str, size: f64, most_failing: f64) {
    let (faces, welds, shell) = common::mesh_fixture(name, size);
    let m = &shell.mesh;
    assert!(shell.failed.is_empty(), "{name}: {:?}", shell.failed);
    // conforming: an edge of one quad only on a free CAD edge (no crack between the faces)
    for v in common::one_quad_edge_nodes(&common::edge_uses(&m.quads)) {
        let d = common::free_edge_distance(&faces, m.nodes[v]);
        assert!(
            d <= 1e-3 * size,
            "{name} at {size}: node {v} of a one-quad edge is {d:.2e} off the free edges (a crack)"
        );
    }
    assert!(
        m.tris.is_empty(),
        "{name} at {size}: {} triangles",
        m.tris.len()
    );
    let area = common::quad_area(m);
    let occ = area_of(name);
    assert!(
        (area - occ).abs() <= 0.01 * occ,
        "{name} at {size}: area {area:.2}, OpenCASCADE {occ:.2}"
    );
    consistently_oriented(&m.quads).unwrap_or_else(|e| panic!("{name} at {size}: {e}"));
    let placements = shell.placements();
    assert_eq!(placements.skipped, 0, "{name}");
    assert_eq!(
        placements.on_node + placements.on_boundary,
        welds.len(),
        "{name}: {placements:?}"
    );
    // on its node, or on the node of a block side it lies beside (the placement rule)
    for w in shell.reports.iter().flat_map(|r| &r.welds) {
        let reach = match w.placement {
            weldmap::report::Placement::OnNode => 1e-9 * size,
            _ => 0.25 * size,
        };
        assert!(
            w.node_distance <= reach,
            "{name} at {size}: weld {} {:.2e} off its node ({:?})",
            w.id,
            w.node_distance,
            w.placement
        );
    }
    let (failing, all) = (shell.summary.failing_any, shell.summary.elements);
    assert!(
        failing as f64 <= most_failing * all as f64,
        "{name} at {size}: {failing} of {all} elements fail the default limits"
    );
}

#[test]
fn a_dome_written_with_a_seam_to_its_pole_is_quads_round_the_pole() {
    for size in [3.0, 4.0, 6.0] {
        check_shell("domed_can", size, 0.02);
    }
}

#[test]
fn a_dome_written_as_its_circle_alone_meshes_as_the_seamed_one_does() {
    for size in [3.0, 4.0, 6.0] {
        check_shell("domed_can_no_seam", size, 0.02);
        let (_, _, seamed) = common::mesh_fixture("domed_can", size);
        let (_, _, bare) = common::mesh_fixture("domed_can_no_seam", size);
        assert_eq!(
            seamed.mesh.nodes.len(),
            bare.mesh.nodes.len(),
            "size {size}"
        );
        assert_eq!(
            seamed.mesh.quads.len(),
            bare.mesh.quads.len(),
            "size {size}"
        );
    }
}

/// The quarter dome's sphere face alone (a 3-sided face is meshed by the tri-primitive,
/// outside the shell plan: beside its cylinder at counts other than the cylinder's it does not
/// conform, a known limit, docs/method.md, "Poles").
#[test]
fn a_sphere_face_through_its_pole_takes_a_weld_on_the_pole() {
    let m = weldmap::step::read(&common::model("dome_quarter.step")).unwrap();
    let dome: Vec<&weldmap::model::Face> = m.faces.iter().filter(|f| f.index == 1).collect();
    let welds = weldmap::welds::read(&common::model("dome_quarter_welds.csv")).unwrap();
    let area = area_of("dome_quarter") - 0.5 * std::f64::consts::PI * 25.0 * 40.0;
    for size in [3.0, 4.0, 6.0] {
        let opts = weldmap::MeshOptions {
            size: Some(size),
            method: weldmap::Method::Constrained,
            ..Default::default()
        };
        let shell = weldmap::mesh_shell(&dome, &welds, &opts).unwrap();
        let mesh = &shell.mesh;
        assert!(
            shell.failed.is_empty() && mesh.tris.is_empty(),
            "size {size}"
        );
        common::assert_sound(dome.iter().copied(), mesh, size, "dome_quarter's dome");
        consistently_oriented(&mesh.quads).unwrap();
        let got = common::quad_area(mesh);
        assert!(
            (got - area).abs() <= 0.01 * area,
            "size {size}: area {got:.2} of {area:.2}"
        );
        let placements = shell.placements();
        assert_eq!(
            placements.on_node,
            welds.len(),
            "size {size}: {placements:?}"
        );
        assert!(shell
            .reports
            .iter()
            .flat_map(|r| &r.welds)
            .all(|w| w.node_distance <= 1e-9 * size));
        let share = shell.summary.failing_any as f64 / shell.summary.elements as f64;
        assert!(share <= 0.03, "size {size}: {:.1} % failing", 100.0 * share);
    }
}

#[test]
fn a_flat_ring_of_two_circles_is_one_ring_block() {
    let f = common::face("washer_seat");
    for size in [2.0, 4.0] {
        let opts = weldmap::MeshOptions {
            size: Some(size),
            ..Default::default()
        };
        let shell = weldmap::mesh_shell(&[&f], &[], &opts).unwrap();
        assert!(shell.failed.is_empty(), "{:?}", shell.failed);
        assert!(shell.mesh.tris.is_empty());
        common::assert_sound([&f], &shell.mesh, size, "washer_seat");
        // its quads' straight sides are chords of the circles: 22 round at size 4 lose 1.4 %
        let area = common::quad_area(&shell.mesh);
        let occ = area_of("washer_seat");
        assert!(
            (area - occ).abs() <= 0.02 * occ,
            "area {area:.2}, OpenCASCADE {occ:.2}"
        );
        consistently_oriented(&shell.mesh.quads).unwrap();
        assert_eq!(shell.summary.failing_any, 0, "washer_seat at {size}");
    }
}
