//! The build123d fixtures (scripts/make_models_bd.py): a bent sheet-metal bracket (3 faces)
//! and a door-like skin trimmed by a rounded outline (one cylindrical face, an O-grid), meshed
//! with their welds; areas against build123d's (models/bd_areas.json).

mod common;

fn check(name: &str, size: f64) {
    let (_, w, shell) = common::mesh_fixture(name, size);
    assert!(shell.failed.is_empty(), "{name}: {:?}", shell.failed);
    assert!(shell.mesh.tris.is_empty(), "{name}: triangles");
    assert_eq!(
        shell.placements().on_node,
        w.len(),
        "{name}: {:?}",
        shell.placements()
    );
    assert!(shell.farthest_weld() <= 1e-6 * size, "{name}");
    let m = &shell.mesh;
    let area = common::quad_area(m);
    let text = std::fs::read_to_string(common::model("bd_areas.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let exact = v[name]["area"].as_f64().unwrap();
    assert!(
        (area - exact).abs() <= 0.01 * exact,
        "{name}: area {area:.1} against build123d's {exact:.1}"
    );
    let share = shell.summary.failing_any as f64 / shell.summary.elements as f64;
    assert!(share <= 0.01, "{name}: {:.2} % failing", 100.0 * share);
}

#[test]
fn the_build123d_bracket_meshes_with_welds_on_both_flanges() {
    check("bd_bracket", 4.0);
}

#[test]
fn the_build123d_door_skin_is_an_o_grid_with_its_welds_on_nodes() {
    check("bd_door", 8.0);
}
