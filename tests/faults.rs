//! Bad input and faults: every case refused in one line naming the culprit, with the right exit
//! code and nothing left behind; parsers never panic on mangled input.

mod common;
use common::*;
use proptest::prelude::*;
use std::path::Path;

fn p(x: &Path) -> &str {
    x.to_str().unwrap()
}

/// The bent flange meshed at size 5 with `welds`: the OBJ written in `dir`, and the report.
fn mesh_bent_flange(dir: &Path, welds: &Path) -> (std::path::PathBuf, serde_json::Value) {
    let (out, rep) = (dir.join("m.obj"), dir.join("r.json"));
    let r = weldmap(&[
        "mesh",
        p(&model("bent_flange.step")),
        "--welds",
        p(welds),
        "--size",
        "5",
        "-o",
        p(&out),
        "--report",
        p(&rep),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    (out, report_of(&rep))
}

/// A run that must fail: exit `code`, one line containing `needle`, no file in `dir` afterwards.
fn fails(args: &[&str], dir: &Path, code: i32, needle: &str) {
    let r = weldmap(args);
    assert_eq!(r.code, code, "{args:?}: {}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "not one line: {}", r.stderr);
    assert!(
        r.stderr.starts_with("weldmap: ") && r.stderr.contains(needle),
        "expected '{needle}': {}",
        r.stderr
    );
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "files left: {left:?}");
}

#[test]
fn unsupported_surfaces_are_named_by_step_id() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("m.obj");
    let step = model("offset_panel.step");
    fails(
        &["mesh", p(&step), "--size", "5", "-o", p(&out)],
        d.path(),
        2,
        "face 0 (STEP #17): surface #87 (OFFSET_SURFACE) is not supported",
    );
    let r = weldmap(&["inspect", p(&step)]);
    assert!(
        r.stdout
            .contains("NOT CONVERTED: surface #87 (OFFSET_SURFACE)"),
        "{}",
        r.stdout
    );
    assert!(
        r.stderr.is_empty(),
        "truck-stepio chatter leaked: {}",
        r.stderr
    );
}

#[test]
fn a_shell_with_one_bad_face_meshes_the_rest_and_lists_it() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("m.obj");
    let rep = d.path().join("r.json");
    let r = weldmap(&[
        "mesh",
        p(&model("mixed_shell.step")),
        "--size",
        "5",
        "-o",
        p(&out),
        "--report",
        p(&rep),
    ]);
    assert_eq!(r.code, 3, "{}", r.stderr);
    assert!(
        r.stderr.contains(
            "face 1 (STEP #138) not converted: surface #208 (OFFSET_SURFACE) is not supported"
        ),
        "{}",
        r.stderr
    );
    assert!(r.stderr.contains("1 of 2 faces not meshed"), "{}", r.stderr);
    let v = report_of(&rep);
    assert_eq!(v["faces"].as_array().unwrap().len(), 1);
    assert_eq!(v["dropped_faces"][0]["step_id"], 138);
    assert!(out.exists());
}

#[test]
fn unmappable_faces_with_fallback_none_exit_3_with_the_face_named() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("m.obj");
    // a disc of two half circles: an O-grid from size 7.85 down (a ring block a quarter of a
    // quarter turn deep), at 10 no layout
    fails(
        &[
            "mesh",
            p(&model("two_arcs.step")),
            "--size",
            "10",
            "--fallback",
            "none",
            "-o",
            p(&out),
        ],
        d.path(),
        3,
        "face 0 (STEP #17): 2 vertices on the outer loop and no clear corners",
    );
    fails(
        &[
            "mesh",
            p(&model("degenerate.step")),
            "--size",
            "5",
            "--fallback",
            "none",
            "-o",
            p(&out),
        ],
        d.path(),
        3,
        "face 0 (STEP #17): degenerate face (zero area)",
    );
}

#[test]
fn welds_go_to_the_face_they_lie_on() {
    let d = tempfile::tempdir().unwrap();
    let (_, v) = mesh_bent_flange(d.path(), &model("bent_flange_welds.csv"));
    let ids = |k: usize| -> Vec<String> {
        v["faces"][k]["welds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["id"].as_str().unwrap().to_string())
            .collect()
    };
    let (mut wall, mut floor) = (ids(0), ids(1));
    wall.sort();
    floor.sort();
    assert_eq!(wall, vec!["V1", "V2"]);
    assert_eq!(floor, vec!["F1", "F2", "F3"]);
    for k in 0..2 {
        for w in v["faces"][k]["welds"].as_array().unwrap() {
            assert!(w["node_distance"].as_f64().unwrap() < 1e-9);
        }
    }
}

#[test]
fn bad_weld_files_and_counts_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("m.obj");
    let step = model("semi_annulus.step");
    let missing = d.path().join("nope.csv");
    fails(
        &[
            "mesh",
            p(&step),
            "--welds",
            p(&missing),
            "--size",
            "5",
            "-o",
            p(&out),
        ],
        d.path(),
        2,
        "nope.csv: cannot read",
    );
    for bad in ["0,5", "3,abc", "200000,4"] {
        let r = weldmap(&["mesh", p(&step), "--counts", bad, "-o", p(&out)]);
        assert_eq!(r.code, 2, "{bad}: {}", r.stderr);
        assert!(!out.exists());
    }
    let r = weldmap(&["mesh", p(&step), "--counts", "0,5", "-o", p(&out)]);
    assert!(
        r.stderr.contains("counts must be at least 1"),
        "{}",
        r.stderr
    );
}

#[test]
fn an_existing_output_survives_a_failed_run() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("m.obj");
    std::fs::write(&out, "keep me\n").unwrap();
    let r = weldmap(&[
        "mesh",
        p(&model("twin_holes.step")),
        "--size",
        "5",
        "--fallback",
        "none",
        "-o",
        p(&out),
    ]);
    assert_eq!(r.code, 3);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me\n");
    let left = std::fs::read_dir(d.path()).unwrap().count();
    assert_eq!(left, 1, "a temporary file was left behind");
}

#[test]
fn dense_welds_on_one_grid_line_merge_and_are_reported() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path().join("w.csv");
    // twelve welds 1 mm apart along a radius: at size 5 they cannot each have a grid line
    let mut text = String::from("id,x,y,z\n");
    for k in 0..12 {
        text += &format!("D{k},0,{},0\n", 13.0 + k as f64);
    }
    std::fs::write(&w, text).unwrap();
    let out = d.path().join("m.obj");
    let rep = d.path().join("r.json");
    let r = weldmap(&[
        "mesh",
        p(&model("semi_annulus.step")),
        "--welds",
        p(&w),
        "--size",
        "5",
        "-o",
        p(&out),
        "--report",
        p(&rep),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v = report_of(&rep);
    let f = &v["faces"][0];
    assert!(!f["merged_groups"].as_array().unwrap().is_empty());
    assert_eq!(f["welds"].as_array().unwrap().len(), 12);
    assert!(
        f["quality"]["scaled_jacobian"]["min"].as_f64().unwrap() > 0.0,
        "inverted element"
    );
}

fn fixture_text(name: &str) -> String {
    std::fs::read_to_string(model(name)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(64)))]
    /// Mangled STEP text is converted or refused, never a panic: cut short, digits changed
    /// (weird but well-formed geometry), or an entity line dropped (dangling references).
    #[test]
    fn mangled_step_never_panics(mode in 0usize..3, at in 0.0f64..1.0, digits in proptest::collection::vec((0.0f64..1.0, 0u8..10), 1..8), k in 0usize..4) {
        let name = ["semi_annulus.step", "trimmed_bspline.step", "full_cylinder.step", "bent_flange.step"][k];
        let full = fixture_text(name);
        let text = match mode {
            0 => full[..((at * full.len() as f64) as usize).min(full.len())].to_string(),
            1 => {
                let mut b = full.into_bytes();
                let pos: Vec<usize> = (0..b.len()).filter(|&i| b[i].is_ascii_digit()).collect();
                for (x, d) in digits {
                    let i = pos[((x * pos.len() as f64) as usize).min(pos.len() - 1)];
                    b[i] = b'0' + d;
                }
                String::from_utf8(b).unwrap()
            }
            _ => {
                let lines: Vec<&str> = full.lines().collect();
                let data: Vec<usize> = (0..lines.len()).filter(|&i| lines[i].starts_with('#')).collect();
                let drop = data[((at * data.len() as f64) as usize).min(data.len() - 1)];
                lines.iter().enumerate().filter(|(i, _)| *i != drop).map(|(_, l)| *l).collect::<Vec<_>>().join("\n")
            }
        };
        if let Ok(p) = std::env::var("WELDMAP_FUZZ_LAST") {
            let _ = std::fs::write(p, &text);
        }
        let res = std::panic::catch_unwind(|| {
            if let Ok(m) = weldmap::step::parse(&text, Path::new("x.step")) {
                let opts = weldmap::MeshOptions { size: Some(8.0), max_nodes: 200_000, ..Default::default() };
                for f in &m.faces {
                    let _ = weldmap::mesh_face(f, &[], &opts);
                }
            }
        });
        prop_assert!(res.is_ok(), "panicked on mangled {} (mode {})", name, mode);
    }

    /// Arbitrary text as a weld file is parsed or refused with a line number, never a panic.
    #[test]
    fn arbitrary_weld_text_never_panics(text in "(id|x|y|z|#|,|\n|[0-9.eE+-]{1,6}|nan|inf|\"|;| ){0,80}") {
        let res = std::panic::catch_unwind(|| weldmap::welds::parse(&text, Path::new("w.csv")).map(|w| w.len()));
        prop_assert!(res.is_ok());
    }
}

#[test]
fn faces_sharing_an_edge_conform_and_share_its_nodes() {
    let d = tempfile::tempdir().unwrap();
    let (out, v) = mesh_bent_flange(d.path(), &model("bent_flange_welds.csv"));
    let faces = v["faces"].as_array().unwrap();
    // the shared edge runs along y (60 long): the wall's P/Q pair and the floor's R/S pair
    let wall = faces[0]["counts"].as_array().unwrap();
    let floor = faces[1]["counts"].as_array().unwrap();
    assert_eq!(
        wall[0], floor[1],
        "the chain across the shared edge has one count"
    );
    let shared = wall[0].as_u64().unwrap() as usize + 1;
    let per_face: usize = faces
        .iter()
        .map(|f| f["nodes"].as_u64().unwrap() as usize)
        .sum();
    assert_eq!(
        v["nodes"].as_u64().unwrap() as usize,
        per_face - shared,
        "shared nodes written once"
    );
    // no quad edge on the shared line is a boundary edge: the mesh is conforming there
    let obj = read_obj(&out);
    let verts = &obj.v;
    assert_eq!(verts.len(), v["nodes"].as_u64().unwrap() as usize);
    let mut count = std::collections::HashMap::new();
    for q in &obj.f {
        for k in 0..4 {
            let (a, b) = (q[k].min(q[(k + 1) % 4]), q[k].max(q[(k + 1) % 4]));
            *count.entry((a, b)).or_insert(0) += 1;
        }
    }
    let on_line = |i: usize| verts[i][0].abs() < 1e-9 && verts[i][2].abs() < 1e-9;
    let line_edges: Vec<_> = count
        .iter()
        .filter(|((a, b), _)| on_line(*a) && on_line(*b))
        .collect();
    assert_eq!(line_edges.len(), shared - 1);
    assert!(
        line_edges.iter().all(|(_, &c)| c == 2),
        "an edge on the shared line is used once: not conforming"
    );
    // every weld still on its node, and the wall's welds' soft points ride onto the floor
    for f in faces {
        for w in f["welds"].as_array().unwrap() {
            assert!(w["node_distance"].as_f64().unwrap() < 1e-9);
        }
    }
}

#[test]
fn a_weld_on_a_shared_edge_is_one_node_of_both_faces() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path().join("w.csv");
    std::fs::write(&w, "id,x,y,z\nE,0,25,0\nF,50,30,0\n").unwrap();
    let (out, v) = mesh_bent_flange(d.path(), &w);
    let obj = read_obj(&out);
    let verts = &obj.v;
    let e = v["faces"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|f| f["welds"].as_array().unwrap().iter())
        .find(|w| w["id"] == "E")
        .unwrap();
    let n = verts[e["node"].as_u64().unwrap() as usize - 1];
    assert!(
        n[0].abs() < 1e-9 && n[2].abs() < 1e-9 && (n[1] - 25.0).abs() < 1e-6,
        "weld E node at {n:?}"
    );
    // the node is used by quads of both faces
    let node = e["node"].as_u64().unwrap() as usize - 1;
    let users = obj.f.iter().filter(|q| q.contains(&node)).count();
    assert_eq!(
        users, 4,
        "a node inside a shared straight edge has two quads on each face"
    );
}

#[test]
fn fallback_tri_names_a_weld_in_a_hole_and_a_face_it_cannot_fill() {
    let d = tempfile::tempdir().unwrap();
    let w = d.path().join("w.csv");
    // the plate's second hole is at (12, 0); OK lies on the plate
    std::fs::write(&w, "id,x,y,z\nIN,12,0,0\nOK,30,20,0\n").unwrap();
    let out = d.path().join("m.obj");
    let args = |extra: &[&str]| {
        let mut a = vec![
            "mesh".to_string(),
            p(&model("twin_holes.step")).into(),
            "--welds".into(),
            p(&w).into(),
            "--size".into(),
            "5".into(),
            "--fallback".into(),
            "tri".into(),
            "-o".into(),
            p(&out).into(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let a = args(&[]);
    let r = weldmap(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr
            .contains("face 0 (STEP #17): weld IN: lies outside the face's boundary (in a hole)"),
        "{}",
        r.stderr
    );
    assert!(!out.exists(), "no partial output");
    // skipped on request: OK is a triangle vertex at its own point
    let rep = d.path().join("r.json");
    let a = args(&["--skip-bad-welds", "--report", p(&rep)]);
    let r = weldmap(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>());
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v = report_of(&rep);
    let f = &v["faces"][0];
    assert_eq!(f["skipped_welds"][0]["id"], "IN");
    assert_eq!(f["welds"][0]["id"], "OK");
    let obj = read_obj(&out);
    let n = obj.v[f["welds"][0]["node"].as_u64().unwrap() as usize - 1];
    assert!((n[0] - 30.0).abs() < 1e-9 && (n[1] - 20.0).abs() < 1e-9 && n[2].abs() < 1e-9);
    assert!(obj.f.is_empty() && !obj.t.is_empty());
    // a zero-area face cannot be filled either: named, with both reasons, exit 3
    let e = tempfile::tempdir().unwrap();
    fails(
        &[
            "mesh",
            p(&model("degenerate.step")),
            "--size",
            "5",
            "--fallback",
            "tri",
            "-o",
            p(&e.path().join("m.obj")),
        ],
        e.path(),
        3,
        "face 0 (STEP #17): degenerate face (zero area), cannot be mapped; its boundary has no area in (u,v) (all on one line)",
    );
}

#[test]
fn fallback_tri_takes_its_size_from_counts_too() {
    // --counts 10,8 on a plate of perimeter 2 * (100 + 80) + 2 · 2π·10: triangles of about 13.5 mm
    let d = tempfile::tempdir().unwrap();
    let (out, rep) = (d.path().join("m.obj"), d.path().join("r.json"));
    let r = weldmap(&[
        "mesh",
        p(&model("twin_holes.step")),
        "--counts",
        "10,8",
        "--fallback",
        "tri",
        "-o",
        p(&out),
        "--report",
        p(&rep),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let obj = read_obj(&out);
    let size = (2.0 * (100.0 + 80.0) + 2.0 * std::f64::consts::TAU * 10.0) / 36.0;
    // mean edge length within a factor 2 of the size the counts imply
    let mut total = 0.0;
    for t in &obj.t {
        for k in 0..3 {
            let (a, b) = (obj.v[t[k]], obj.v[t[(k + 1) % 3]]);
            total += ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
        }
    }
    let mean = total / (3 * obj.t.len()) as f64;
    assert!(
        mean > 0.5 * size && mean < 2.0 * size,
        "mean edge {mean} for size {size}"
    );
}
