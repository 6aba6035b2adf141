//! Shapes built in code with truck-modeling, saved as its serde JSON and read wherever a STEP
//! file is (examples/truck_panel.rs writes models/truck_panel.json).

mod common;

use glam::DVec3;
use truck_modeling::{builder, Point3, Vector3};
use weldmap::model::Face;
use weldmap::welds::Weld;
use weldmap::{mesh_shell, step, MeshOptions, Method};

/// The roof-like panel (radius 400 over a 300 chord, 200 wide) meshes with its welds on
/// nodes, and its mesh's area is the cylinder patch's, R φ × 200.
#[test]
fn a_truck_json_panel_meshes_like_a_step_face() {
    let model = step::read(&common::model("truck_panel.json")).unwrap();
    assert_eq!((model.faces.len(), model.shells.len()), (1, 1));
    let (r, half) = (400.0f64, 150.0f64);
    let rise = r - (r * r - half * half).sqrt();
    // welds on the surface: the arc's points at x, z = circle, y along
    let on = |x: f64, y: f64| DVec3::new(x, y, rise - r + (r * r - x * x).sqrt());
    let welds: Vec<Weld> = [(-80.0, 40.0), (10.0, 110.0), (95.0, 160.0)]
        .iter()
        .enumerate()
        .map(|(k, &(x, y))| Weld {
            id: format!("T{k}"),
            point: on(x, y),
            line: k + 2,
            diameter: None,
        })
        .collect();
    let faces: Vec<&Face> = model.faces.iter().collect();
    let opts = MeshOptions {
        size: Some(8.0),
        method: Method::Constrained,
        ..Default::default()
    };
    let shell = mesh_shell(&faces, &welds, &opts).unwrap();
    assert!(shell.failed.is_empty());
    assert!(
        shell.farthest_weld() <= 1e-6 * 8.0,
        "{}",
        shell.farthest_weld()
    );
    let m = &shell.mesh;
    let area = common::quad_area(m);
    let exact = r * 2.0 * (half / r).asin() * 200.0;
    assert!(
        (area - exact).abs() <= 2e-3 * exact,
        "area {area:.1} against {exact:.1}"
    );
}

/// A truck solid (a 60 × 40 × 30 box) saved as JSON is one closed shell of six faces, and
/// sweeps as a hex block of the right volume.
#[test]
fn a_truck_json_solid_sweeps_as_a_block() {
    let v = builder::vertex(Point3::new(0.0, 0.0, 0.0));
    let e = builder::tsweep(&v, Vector3::new(60.0, 0.0, 0.0));
    let f = builder::tsweep(&e, Vector3::new(0.0, 40.0, 0.0));
    let solid = builder::tsweep(&f, Vector3::new(0.0, 0.0, 30.0));
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("box.json");
    std::fs::write(&path, serde_json::to_string(&solid).unwrap()).unwrap();
    let model = step::read(&path).unwrap();
    assert_eq!((model.faces.len(), model.shells.len()), (6, 1));
    let faces: Vec<&Face> = model.faces.iter().collect();
    let opts = MeshOptions {
        size: Some(10.0),
        ..Default::default()
    };
    let s = weldmap::solid::mesh_solid("solid 0", &faces, &[], &opts, None).unwrap();
    assert_eq!(s.hex.counts, [6, 4, 3]);
    assert!(s.summary.get("scaled_jacobian").min > 0.999);
}

#[test]
fn bad_json_is_one_line_naming_the_file() {
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("bad.json");
    std::fs::write(&path, "{\n  \"vertices\": 3\n}\n").unwrap();
    let e = step::read(&path).err().expect("refused").to_string();
    assert!(
        e.contains("bad.json") && e.contains("truck-modeling"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
}
