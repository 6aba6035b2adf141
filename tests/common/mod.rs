#![allow(dead_code)]
//! Shared helpers for the integration tests over models/.

use std::path::{Path, PathBuf};
use weldmap::model::Face;
use weldmap::{mesh_face, FaceReport, MeshOptions, Method};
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
    // snapping drags the nearest node onto the weld (the baseline the paper beats): it may fold
    if method != Method::Snap {
        assert_sound([&f], &m, size, name);
    }
    (f, m, r)
}

/// A JSON report written by `weldmap mesh --report`.
pub fn report_of(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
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

/// What a run of the binary printed and how it ended.
pub struct Out {
    pub code: i32,
    pub stdout: String,
    pub stderr: String,
}

/// Run the weldmap binary.
pub fn weldmap(args: &[&str]) -> Out {
    let o = std::process::Command::new(bin())
        .args(args)
        .output()
        .unwrap();
    Out {
        code: o.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&o.stdout).into(),
        stderr: String::from_utf8_lossy(&o.stderr).into(),
    }
}

/// An OBJ read back by hand: positions, normals, quads and triangles (0-based).
pub struct Obj {
    pub v: Vec<[f64; 3]>,
    pub vn: Vec<[f64; 3]>,
    pub f: Vec<[usize; 4]>,
    pub t: Vec<[usize; 3]>,
}

pub fn read_obj(p: &Path) -> Obj {
    let text = std::fs::read_to_string(p).unwrap();
    let mut o = Obj {
        v: vec![],
        vn: vec![],
        f: vec![],
        t: vec![],
    };
    for l in text.lines() {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.first() {
            Some(&"v") => o.v.push([
                w[1].parse().unwrap(),
                w[2].parse().unwrap(),
                w[3].parse().unwrap(),
            ]),
            Some(&"vn") => o.vn.push([
                w[1].parse().unwrap(),
                w[2].parse().unwrap(),
                w[3].parse().unwrap(),
            ]),
            Some(&"f") => {
                let ix: Vec<usize> = w[1..]
                    .iter()
                    .map(|s| s.split('/').next().unwrap().parse::<usize>().unwrap() - 1)
                    .collect();
                match ix.len() {
                    3 => o.t.push([ix[0], ix[1], ix[2]]),
                    4 => o.f.push([ix[0], ix[1], ix[2], ix[3]]),
                    n => panic!("a face of {n} corners"),
                }
            }
            _ => {}
        }
    }
    o
}

/// How many quads use each edge (node pair, smaller first).
pub fn edge_uses(quads: &[[usize; 4]]) -> std::collections::HashMap<(usize, usize), usize> {
    let mut edges = std::collections::HashMap::new();
    for q in quads {
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    edges
}

/// The nodes of the edges only one quad uses (the mesh's boundary, or a crack), sorted.
pub fn one_quad_edge_nodes(edges: &std::collections::HashMap<(usize, usize), usize>) -> Vec<usize> {
    let mut ends: Vec<usize> = edges
        .iter()
        .filter(|(_, &n)| n == 1)
        .flat_map(|(&(a, b), _)| [a, b])
        .collect();
    ends.sort_unstable();
    ends.dedup();
    ends
}

/// Distance from `p` to the nearest free edge (an edge of one face only) of the model.
pub fn free_edge_distance(faces: &[weldmap::model::Face], p: glam::DVec3) -> f64 {
    let refs: Vec<&weldmap::model::Face> = faces.iter().collect();
    let shared = weldmap::blocks::shared_edges(&refs);
    faces
        .iter()
        .zip(&shared)
        .flat_map(|(f, s)| {
            f.edges
                .iter()
                .enumerate()
                .filter(move |(e, _)| !s.contains(e))
                .map(|(_, e)| e)
        })
        .filter_map(|e| {
            e.curve
                .nearest_param(p, None)
                .map(|t| e.curve.eval(t).distance(p))
        })
        .fold(f64::INFINITY, f64::min)
}

/// The area of a quad mesh: each quad's by its diagonals.
pub fn quad_area(m: &weldmap::QuadMesh) -> f64 {
    (0..m.quads.len())
        .map(|k| {
            let [a, b, c, d] = m.quad_points(k);
            0.5 * (c - a).cross(d - b).length()
        })
        .sum()
}

/// A shell fixture `NAME.step` with its `NAME_welds.csv`, every face converted, meshed by the
/// constrained method at `size`: its faces, its welds and the mesh.
pub fn mesh_fixture(
    name: &str,
    size: f64,
) -> (
    Vec<weldmap::model::Face>,
    Vec<weldmap::welds::Weld>,
    weldmap::ShellMesh,
) {
    let m = weldmap::step::read(&model(&format!("{name}.step"))).unwrap();
    assert!(m.dropped.is_empty(), "{name}: dropped {:?}", m.dropped);
    let w = weldmap::welds::read(&model(&format!("{name}_welds.csv"))).unwrap();
    let faces: Vec<&weldmap::model::Face> = m.faces.iter().collect();
    let opts = weldmap::MeshOptions {
        size: Some(size),
        method: Method::Constrained,
        ..Default::default()
    };
    let shell = weldmap::mesh_shell(&faces, &w, &opts).unwrap();
    assert_sound(faces, &shell.mesh, size, name);
    (m.faces.clone(), w, shell)
}

/// The invariants every mesh the tests make must keep (weldmap::mesh::invariants): no two
/// nodes at one place, no edge in three elements, nothing inverted, no edge shorter than
/// 0.05 × size unless a CAD edge under it is.
pub fn assert_sound<'a>(
    faces: impl IntoIterator<Item = &'a Face>,
    m: &QuadMesh,
    size: f64,
    what: &str,
) {
    let rule = weldmap::mesh::invariants::short_cad_edges(faces, size);
    let d = weldmap::mesh::invariants::check(m, size, &rule);
    assert!(d.is_empty(), "{what} at size {size}: {d}");
}

/// A hexahedron's volume from its 12 faces' triangles (divergence theorem), VTK order.
pub fn hex_volume(p: &[glam::DVec3; 8]) -> f64 {
    const FACES: [[usize; 4]; 6] = [
        [0, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
    ];
    FACES
        .iter()
        .map(|f| {
            let c = (p[f[0]] + p[f[1]] + p[f[2]] + p[f[3]]) * 0.25;
            (0..4)
                .map(|k| c.dot(p[f[k]].cross(p[f[(k + 1) % 4]])) / 6.0)
                .sum::<f64>()
        })
        .sum()
}
