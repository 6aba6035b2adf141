//! `weldmap batch`: a directory of STEP files with weld files beside them, meshed in parallel.

mod common;
use common::*;
use std::process::Command;

#[test]
fn batch_meshes_a_directory_and_summarises_every_file() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("in");
    std::fs::create_dir_all(input.join("sub")).unwrap();
    for f in [
        "semi_annulus.step",
        "semi_annulus_welds.csv",
        "bent_flange.step",
        "twin_holes.step",
    ] {
        std::fs::copy(model(f), input.join(f)).unwrap();
    }
    // a nested file whose welds use the other naming (X.welds.csv)
    std::fs::copy(model("quarter_cylinder.step"), input.join("sub/wall.step")).unwrap();
    std::fs::copy(
        model("quarter_cylinder_welds.csv"),
        input.join("sub/wall.welds.csv"),
    )
    .unwrap();
    let out = d.path().join("out");
    let o = Command::new(bin())
        .args([
            "batch",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "5",
            "--format",
            "glb,inp",
            "--jobs",
            "2",
            "--fallback",
            "none",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    // one file cannot be mapped (no fill asked for): the batch goes on, and says so in the
    // exit code
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    assert!(
        stderr
            .contains("twin_holes.step: face 0 (STEP #17): 2 hole(s), no washer layout: holes 1 and 2 are too near each other for a washer each (failed)"),
        "{stderr}"
    );
    // outputs mirror the inputs' paths below the input directory
    for stem in ["semi_annulus", "bent_flange", "sub/wall"] {
        for ext in ["glb", "inp"] {
            assert!(
                out.join(format!("{stem}.{ext}")).exists(),
                "{stem}.{ext} missing"
            );
        }
    }
    assert!(!out.join("twin_holes.glb").exists());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let files = v.as_array().unwrap();
    assert_eq!(files.len(), 4);
    let by = |name: &str| {
        files
            .iter()
            .find(|f| f["input"].as_str().unwrap().ends_with(name))
            .unwrap()
    };
    assert_eq!(by("semi_annulus.step")["status"], "ok");
    assert_eq!(
        by("semi_annulus.step")["faces"][0]["welds"]
            .as_array()
            .unwrap()
            .len(),
        6
    );
    assert_eq!(
        by("semi_annulus.step")["faces"][0]["counts"],
        serde_json::json!([13, 6])
    );
    assert_eq!(
        by("wall.step")["faces"][0]["welds"]
            .as_array()
            .unwrap()
            .len(),
        3,
        "X.welds.csv not picked up"
    );
    assert_eq!(by("bent_flange.step")["faces"].as_array().unwrap().len(), 2);
    assert_eq!(by("twin_holes.step")["status"], "failed");
    // the CSV: a row per face plus one for the failed file
    let (head, rows) = summary_rows(&out);
    assert_eq!(rows.len(), 1 + 2 + 1 + 1);
    assert!(rows
        .iter()
        .any(|r| r[0].ends_with("twin_holes.step") && &r[head["status"]] == "failed"));
    let sa = rows
        .iter()
        .find(|r| r[0].ends_with("semi_annulus.step"))
        .unwrap();
    assert_eq!(&sa[head["counts"]], "13x6");
    assert_eq!(&sa[head["welds_honoured"]], "6");
    assert!(sa[head["min_distortion"]].parse::<f64>().unwrap() > 0.8);
}

/// summary.csv: its column index by name, and its rows.
fn summary_rows(
    out: &std::path::Path,
) -> (
    std::collections::HashMap<String, usize>,
    Vec<csv::StringRecord>,
) {
    let mut rdr = csv::Reader::from_path(out.join("summary.csv")).unwrap();
    let head = rdr
        .headers()
        .unwrap()
        .iter()
        .enumerate()
        .map(|(i, h)| (h.to_string(), i))
        .collect();
    (head, rdr.records().map(|r| r.unwrap()).collect())
}

#[test]
fn batch_with_fallback_tri_fills_the_holed_plate_and_exits_0() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = Command::new(bin())
        .args([
            "batch",
            model("twin_holes.step").to_str().unwrap(),
            model("twin_hole_flange.step").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "5",
            "--format",
            "bdf",
            "--fallback",
            "tri",
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (head, rows) = summary_rows(&out);
    assert_eq!(rows.len(), 1 + 3);
    for r in &rows {
        assert_eq!(&r[head["status"]], "ok");
        let tris: usize = r[head["triangles"]].parse().unwrap();
        let quads: usize = r[head["quads"]].parse().unwrap();
        // the plain wall (face 2 of twin_hole_flange) is quads, the holed faces triangles
        let plain = r[0].ends_with("twin_hole_flange.step") && &r[head["face"]] == "2";
        assert_eq!((quads > 0, tris > 0), (plain, !plain), "{r:?}");
        assert!(r[head["seconds"]].parse::<f64>().unwrap() >= 0.0);
    }
    let bdf = std::fs::read_to_string(out.join("twin_holes.bdf")).unwrap();
    assert!(bdf.lines().any(|l| l.starts_with("CTRIA3")));
}

#[test]
fn batch_refuses_bad_arguments_in_one_line() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let semi = model("semi_annulus.step");
    let refused = |input: &std::path::Path, extra: &[&str], needle: &str| {
        let mut args = vec![
            "batch",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "5",
        ];
        args.extend(extra);
        let o = Command::new(bin()).args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.exists());
    };
    refused(
        &semi,
        &["--format", "xyz"],
        "--format: unknown format 'xyz'",
    );
    refused(d.path(), &[], "no STEP files");
    refused(&semi, &["--jobs", "0"], "--jobs must be at least 1");
}

/// The options `batch` shares with `mesh` reach its decks: thickness, material and units.
#[test]
fn batch_options_reach_the_decks() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("out");
    let o = Command::new(bin())
        .args([
            "batch",
            model("semi_annulus.step").to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "5",
            "--format",
            "bdf,inp",
            "--thickness",
            "2.5",
            "--material",
            "aluminium",
            "--units",
            "m",
            "--weld-tol",
            "0.4",
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let bdf = std::fs::read_to_string(out.join("semi_annulus.bdf")).unwrap();
    assert!(bdf.contains("$ units: m-kg-s"), "SI deck for --units m");
    let pshell = bdf.lines().find(|l| l.starts_with("PSHELL")).unwrap();
    assert_eq!(pshell[24..32].trim(), "2.5");
    let mat1 = bdf.lines().find(|l| l.starts_with("MAT1")).unwrap();
    let e: f64 = mat1[8..]
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!((e - 7.0e10).abs() < 1e6, "aluminium's E in Pa: {e}");
    let inp = std::fs::read_to_string(out.join("semi_annulus.inp")).unwrap();
    assert!(inp.contains("*MATERIAL, NAME=ALUMINIUM"));
}

/// A face that could not be converted from STEP gets its own row in summary.csv ("not
/// converted", with the reason), every row says how its file went, and summary.json gives each
/// file's method, size and limits. An xMCF beside a file (`X_welds.xml`) is its weld file.
#[test]
fn batch_rows_name_faces_not_converted_and_the_files_status() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("in");
    std::fs::create_dir_all(&input).unwrap();
    std::fs::copy(model("mixed_shell.step"), input.join("mixed_shell.step")).unwrap();
    std::fs::copy(model("lap_joint.step"), input.join("lap.step")).unwrap();
    std::fs::copy(model("lap_joint_welds.xml"), input.join("lap_welds.xml")).unwrap();
    let out = d.path().join("out");
    let o = Command::new(bin())
        .args([
            "batch",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "5",
            "--format",
            "bdf",
            "--min-distortion",
            "0.3",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{stderr}");
    let (head, rows) = summary_rows(&out);
    let mixed: Vec<_> = rows
        .iter()
        .filter(|r| r[0].ends_with("mixed_shell.step"))
        .collect();
    assert_eq!(mixed.len(), 2, "{rows:?}");
    for r in &mixed {
        assert_eq!(&r[head["file_status"]], "partial");
    }
    let dropped = mixed
        .iter()
        .find(|r| &r[head["status"]] == "not converted")
        .expect("a row for the face not converted");
    assert_eq!(&dropped[head["face"]], "1");
    assert_eq!(&dropped[head["step_id"]], "138");
    assert!(
        dropped[head["error"]].contains("OFFSET_SURFACE"),
        "{dropped:?}"
    );
    let lap: Vec<_> = rows.iter().filter(|r| r[0].ends_with("lap.step")).collect();
    assert_eq!(lap.len(), 2);
    let welds: usize = lap
        .iter()
        .map(|r| r[head["welds_on_node"]].parse::<usize>().unwrap())
        .sum();
    // batch meshes a file as one shell: each weld goes to the nearer sheet
    assert_eq!(welds, 4, "the xMCF's four welds: {lap:?}");
    for r in &lap {
        assert_eq!(&r[head["file_status"]], "ok");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for f in v.as_array().unwrap() {
        assert_eq!(f["size"], 5.0);
        assert_eq!(f["limits"]["min_distortion"], 0.3);
        let lap = f["input"].as_str().unwrap().ends_with("lap.step");
        assert_eq!(f["method"], if lap { "constrained" } else { "plain" });
    }
}
