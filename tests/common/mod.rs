#![allow(dead_code)]
//! Shared helpers for the integration tests over models/.

use std::path::PathBuf;
use weldmap::model::Face;
use weldmap::pipeline::{mesh_face, FaceReport, MeshOptions, Method};
use weldmap::{step, welds, QuadMesh};

pub const MAPPABLE: &[&str] = &[
    "semi_annulus",
    "bspline_panel",
    "trimmed_bspline",
    "six_edges",
    "three_sided",
    "quarter_cylinder",
    "full_cylinder",
    "cone_sector",
];

pub fn model(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(name)
}

pub fn face(name: &str) -> Face {
    let m = step::read(&model(&format!("{name}.step"))).unwrap();
    assert!(m.dropped.is_empty(), "{name}: dropped {:?}", m.dropped);
    m.faces.into_iter().next().unwrap()
}

pub fn weld_file(name: &str) -> Option<PathBuf> {
    let p = model(&format!("{name}_welds.csv"));
    p.exists().then_some(p)
}

pub fn mesh(name: &str, size: f64, method: Method) -> (Face, QuadMesh, FaceReport) {
    let f = face(name);
    let w = match weld_file(name) {
        Some(p) if method != Method::Plain => welds::read(&p).unwrap(),
        _ => vec![],
    };
    let opts = MeshOptions {
        size: Some(size),
        method,
        ..Default::default()
    };
    let (m, r) = mesh_face(&f, &w, &opts).unwrap();
    (f, m, r)
}

/// Face area written by scripts/make_models.py from OpenCASCADE.
pub fn occ_area(name: &str) -> f64 {
    let text = std::fs::read_to_string(model("areas.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v[name]["area"].as_f64().unwrap()
}

pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_weldmap"))
}
