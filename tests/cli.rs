//! The CLI as a user meets it: exit codes, one-line messages, and no output file on failure.

mod common;
use common::*;
use std::path::{Path, PathBuf};

use common::weldmap as run;

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Run a mesh of the semi-annulus with this weld file text; it must fail with `code`, say
/// `needle` in one line, and leave no output behind.
fn refused(welds: &str, extra: &[&str], code: i32, needle: &str) {
    let d = tmp();
    let w = write(d.path(), "w.csv", welds);
    let out = d.path().join("out.obj");
    let rep = d.path().join("r.json");
    let step = model("semi_annulus.step");
    let mut args = vec![
        "mesh",
        s(&step),
        "--welds",
        s(&w),
        "--size",
        "5",
        "-o",
        s(&out),
        "--report",
        s(&rep),
    ];
    args.extend_from_slice(extra);
    let r = run(&args);
    assert_eq!(r.code, code, "stderr: {}", r.stderr);
    assert!(
        r.stderr.contains(needle),
        "expected '{needle}' in: {}",
        r.stderr
    );
    assert_eq!(r.stderr.lines().count(), 1, "not one line: {}", r.stderr);
    assert!(r.stderr.starts_with("weldmap: "), "{}", r.stderr);
    assert!(!out.exists() && !rep.exists(), "output left behind");
    let left: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 1, "files left: {left:?}");
}

#[test]
fn readme_main_command_works() {
    let d = tmp();
    let out = d.path().join("semi_annulus.obj");
    let r = run(&[
        "mesh",
        s(&model("semi_annulus.step")),
        "--welds",
        s(&model("semi_annulus_welds.csv")),
        "--size",
        "5",
        "-o",
        s(&out),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("counts [13, 6]"), "{}", r.stdout);
    assert!(
        r.stdout.contains("welds 6 on-node, 0 merged"),
        "{}",
        r.stdout
    );
    assert!(out.exists());
}

#[test]
fn inspect_and_mesh_work_on_every_fixture() {
    for name in MAPPABLE {
        let step = model(&format!("{name}.step"));
        let r = run(&["inspect", s(&step)]);
        assert_eq!(r.code, 0, "{name}: {}", r.stderr);
        assert!(r.stdout.contains("mappable"), "{name}: {}", r.stdout);
        let d = tmp();
        let out = d.path().join("m.obj");
        let rep = d.path().join("r.json");
        let mut args = vec![
            "mesh",
            s(&step),
            "--size",
            "5",
            "-o",
            s(&out),
            "--report",
            s(&rep),
        ];
        let wf = weld_file(name);
        if let Some(w) = &wf {
            args.extend_from_slice(&["--welds", s(w)]);
        }
        let r = run(&args);
        assert_eq!(r.code, 0, "{name}: {}", r.stderr);
        let v = report_of(&rep);
        let f = &v["faces"][0];
        assert_eq!(f["status"], "ok");
        assert_eq!(f["step_id"], 17);
        let nw = wf
            .map(|w| weldmap::welds::read(&w).unwrap().len())
            .unwrap_or(0);
        assert_eq!(f["welds"].as_array().unwrap().len(), nw, "{name}");
        // the report's node id is the OBJ vertex number (1-based)
        let verts = read_obj(&out).v;
        for w in f["welds"].as_array().unwrap() {
            let node = w["node"].as_u64().unwrap() as usize;
            assert!((1..=verts.len()).contains(&node), "{name}");
        }
    }
}

#[test]
fn twin_holes_with_fallback_none_exits_3_with_the_face_named() {
    let d = tmp();
    let out = d.path().join("m.obj");
    let r = run(&[
        "mesh",
        s(&model("twin_holes.step")),
        "--size",
        "5",
        "--fallback",
        "none",
        "-o",
        s(&out),
    ]);
    assert_eq!(r.code, 3);
    let step = model("twin_holes.step");
    assert_eq!(
        r.stderr.trim(),
        format!(
            "weldmap: {}: face 0 (STEP #17): 2 hole(s), no washer layout: holes 1 and 2 are too near each other for a washer each",
            step.display()
        )
    );
    assert!(!out.exists());
}

#[test]
fn by_default_a_face_no_layout_covers_is_filled_with_quads_and_named() {
    let d = tmp();
    let out = d.path().join("m.obj");
    let r = run(&[
        "mesh",
        s(&model("twin_holes.step")),
        "--size",
        "5",
        "-o",
        s(&out),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let named = format!(
        "weldmap: warning: {}: face 0 (STEP #17): ",
        model("twin_holes.step").display()
    );
    assert!(
        r.stderr.contains(&named) && r.stderr.contains("filled with quads (the all-quad fill)"),
        "{}",
        r.stderr
    );
    let obj = read_obj(&out);
    assert!(
        obj.t.is_empty() && obj.f.len() > 100,
        "{} triangles",
        obj.t.len()
    );
}

#[test]
fn bad_weld_files_are_refused_with_file_and_line() {
    refused("id,x,y\nA,1,2\n", &[], 2, "w.csv:1: missing column 'z'");
    refused(
        "id,x,y,z\nA,20,5,0\nB,abc,5,0\n",
        &[],
        2,
        "w.csv:3: 'abc' in column 'x' is not a number",
    );
    refused("id,x,y,z\nA,NaN,5,0\n", &[], 2, "not a finite number");
    refused("id,x,y,z\nA,inf,5,0\n", &[], 2, "not a finite number");
    refused(
        "id,x,y,z\nA,20,5,0\nA,20,8,0\n",
        &[],
        2,
        "w.csv:3: duplicate weld id 'A'",
    );
}

#[test]
fn welds_off_or_outside_the_face_are_named() {
    // 10 above the plane at size 5: farther than --weld-tol 2.5
    refused(
        "id,x,y,z\nUP,20,5,10\n",
        &[],
        2,
        "weld UP: 10.0000 from the surface",
    );
    // in the hole of the annulus: on the plane, outside the face
    refused("id,x,y,z\nIN,0,3,0\n", &[], 2, "weld IN: outside the face");
}

/// Mesh the semi-annulus with these welds; must succeed. Returns stderr and the report.
fn meshed_with(welds: &str, extra: &[&str]) -> (String, serde_json::Value) {
    let d = tmp();
    let w = write(d.path(), "w.csv", welds);
    let out = d.path().join("m.obj");
    let rep = d.path().join("r.json");
    let step = model("semi_annulus.step");
    let mut args = vec![
        "mesh",
        s(&step),
        "--welds",
        s(&w),
        "--size",
        "5",
        "-o",
        s(&out),
        "--report",
        s(&rep),
    ];
    args.extend_from_slice(extra);
    let r = run(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let v = serde_json::from_str(&std::fs::read_to_string(&rep).unwrap()).unwrap();
    (r.stderr, v)
}

#[test]
fn skip_bad_welds_warns_and_reports() {
    let (stderr, v) = meshed_with("id,x,y,z\nOK,0,20,0\nIN,0,3,0\n", &["--skip-bad-welds"]);
    assert!(stderr.contains("weld IN skipped"), "{stderr}");
    assert_eq!(v["faces"][0]["skipped_welds"][0]["id"], "IN");
    assert_eq!(v["faces"][0]["welds"][0]["id"], "OK");
}

#[test]
fn two_welds_at_one_spot_share_a_node() {
    let (_, v) = meshed_with("id,x,y,z\nA,0,20,0\nB,0,20,0\n", &[]);
    let ws = v["faces"][0]["welds"].as_array().unwrap();
    assert_eq!(ws[0]["node"], ws[1]["node"]);
    assert_eq!(ws[0]["shared"], true);
}

#[test]
fn bad_sizes_and_outputs_are_refused() {
    let step = model("semi_annulus.step");
    let d = tmp();
    let out = d.path().join("m.obj");
    for size in ["0", "-1", "NaN"] {
        let r = run(&["mesh", s(&step), "--size", size, "-o", s(&out)]);
        assert_eq!(r.code, 2, "{size}: {}", r.stderr);
        assert!(
            r.stderr.contains("--size must be a positive number"),
            "{}",
            r.stderr
        );
    }
    let r = run(&["mesh", s(&step), "--size", "0.001", "-o", s(&out)]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("nodes, more than --max-nodes"),
        "{}",
        r.stderr
    );
    let r = run(&[
        "mesh",
        s(&step),
        "--size",
        "5",
        "-o",
        s(&d.path().join("m.xyz")),
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("unknown output format 'xyz'"),
        "{}",
        r.stderr
    );
    let r = run(&[
        "mesh",
        s(&step),
        "--size",
        "5",
        "-o",
        "/nonexistent/dir/m.obj",
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("/nonexistent/dir/m.obj: cannot write"),
        "{}",
        r.stderr
    );
    assert!(!out.exists());
}

#[test]
fn bad_step_files_are_refused() {
    let d = tmp();
    let out = d.path().join("m.obj");
    let r = run(&[
        "mesh",
        s(&d.path().join("missing.step")),
        "--size",
        "5",
        "-o",
        s(&out),
    ]);
    assert_eq!(r.code, 2);
    assert!(
        r.stderr.contains("missing.step: cannot read"),
        "{}",
        r.stderr
    );
    let e = write(d.path(), "empty.step", "");
    let r = run(&["mesh", s(&e), "--size", "5", "-o", s(&out)]);
    assert!(
        r.stderr.contains("empty.step: the file is empty"),
        "{}",
        r.stderr
    );
    let e = write(d.path(), "text.step", "solid cube\nendsolid\n");
    let r = run(&["mesh", s(&e), "--size", "5", "-o", s(&out)]);
    assert!(r.stderr.contains("not a STEP file"), "{}", r.stderr);
    let full = std::fs::read_to_string(model("semi_annulus.step")).unwrap();
    let e = write(d.path(), "trunc.step", &full[..full.len() / 2]);
    let r = run(&["mesh", s(&e), "--size", "5", "-o", s(&out)]);
    assert_eq!(r.code, 2);
    // read as far as it goes, as OpenCASCADE does, and said so by line; its face is incomplete
    assert!(
        r.stderr.contains("trunc.step: line ") && r.stderr.contains("a truncated file?"),
        "{}",
        r.stderr
    );
    assert!(!out.exists());
}

/// `--no-blocks` meshes a face without four real corners whole; by default it is an O-grid
/// of five blocks, each in the report, failing no more elements.
#[test]
fn no_blocks_keeps_one_map_and_blocks_are_reported() {
    let d = tmp();
    let step = model("rounded_plate.step");
    let welds = model("rounded_plate_welds.csv");
    let mut failing = vec![];
    for (flag, faces) in [(None, 5), (Some("--no-blocks"), 1)] {
        let rep = d.path().join("r.json");
        let out = d.path().join("m.obj");
        let mut args = vec![
            "mesh",
            s(&step),
            "--welds",
            s(&welds),
            "--size",
            "8",
            "-o",
            s(&out),
            "--report",
            s(&rep),
        ];
        args.extend(flag);
        let o = run(&args);
        assert_eq!(o.code, 0, "{}", o.stderr);
        let r = report_of(&rep);
        let reports = r["faces"].as_array().unwrap();
        assert_eq!(reports.len(), faces, "{flag:?}");
        if faces > 1 {
            assert!(reports.iter().all(|f| f["block"][1] == 5), "{reports:?}");
        }
        let bad = r["quality"]["failing_any"].as_u64().unwrap();
        let all = r["quality"]["elements"].as_u64().unwrap();
        assert!(bad * 100 <= all, "{flag:?}: {bad} of {all} failing");
        failing.push(bad);
    }
    // the face whole is filled (a map's corner over 150 deg is no corner: docs/method.md,
    // "Sides and corners"), its blocks mapped: neither fails more than 1 % of its elements, the blocks
    // no more
    assert!(
        failing[0] <= failing[1],
        "blocks {} vs the face whole {}",
        failing[0],
        failing[1]
    );
}

/// `sweep` writes every hex format, and the report names each load's node.
#[test]
fn sweep_writes_every_hex_format() {
    let d = tmp();
    let outs: Vec<PathBuf> = ["vtu", "inp", "bdf", "msh", "glb"]
        .iter()
        .map(|e| d.path().join(format!("b.{e}")))
        .collect();
    let rep = d.path().join("b.json");
    let step = model("bearing_sector.step");
    let loads = model("bearing_sector_loads.csv");
    let mut args = vec!["sweep", s(&step), "--welds", s(&loads), "--size", "6"];
    for o in &outs {
        args.extend(["-o", s(o)]);
    }
    args.extend(["--report", s(&rep)]);
    let out = run(&args);
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out.stdout.contains("hexes"), "{}", out.stdout);
    for o in &outs {
        assert!(std::fs::metadata(o).unwrap().len() > 0, "{}", o.display());
    }
    let r = report_of(&rep);
    let hexes = r["hexes"].as_u64().unwrap() as usize;
    let c: Vec<usize> = r["counts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap() as usize)
        .collect();
    assert_eq!(hexes, c[0] * c[1] * c[2]);
    assert_eq!(r["points"].as_array().unwrap().len(), 3);
    let bdf = std::fs::read_to_string(&outs[2]).unwrap();
    assert_eq!(
        bdf.lines().filter(|l| l.starts_with("CHEXA")).count(),
        hexes
    );
    let inp = std::fs::read_to_string(&outs[1]).unwrap();
    assert!(inp.contains("*ELEMENT, TYPE=C3D8R") && inp.contains("*NSET, NSET=LOADS"));
}

/// A shell that is no hex block, a solid that does not exist and a surface format: one line
/// each, the right exit code, no file left behind.
#[test]
fn sweep_refuses_what_it_cannot_mesh() {
    let d = tmp();
    let out = d.path().join("x.vtu");
    let pan = model("stamped_pan.step");
    let bearing = model("bearing_sector.step");
    let cases: [(Vec<&str>, i32, &str); 3] = [
        (
            vec!["sweep", s(&pan), "--size", "8", "-o", s(&out)],
            3,
            "17 faces",
        ),
        (
            vec![
                "sweep",
                s(&bearing),
                "--size",
                "5",
                "--solid",
                "4",
                "-o",
                s(&out),
            ],
            2,
            "--solid 4 does not exist",
        ),
        (
            vec!["sweep", s(&bearing), "--size", "5", "-o", "x.obj"],
            2,
            "unknown output format 'obj' for a hex mesh",
        ),
    ];
    for (args, code, needle) in cases {
        let r = run(&args);
        assert_eq!(r.code, code, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(needle), "{args:?}: {}", r.stderr);
        assert_eq!(r.stderr.trim().lines().count(), 1, "{}", r.stderr);
        assert!(!out.exists());
    }
}

/// Node ids are the decks' 1-based ids everywhere: a weld's `node` in the report is the number
/// in the OBJ's `# weld` comment, the OBJ vertex number, the BDF GRID, the INP *NODE and the
/// msh node tag, all at the same point (the hat channel: three faces, shared edges).
#[test]
fn node_ids_are_the_same_in_the_report_and_every_deck() {
    let d = tempfile::tempdir().unwrap();
    let path = |ext: &str| d.path().join(format!("h.{ext}"));
    let s = |p: std::path::PathBuf| p.to_str().unwrap().to_string();
    let (step, welds) = (model("hat_channel.step"), model("hat_channel_welds.csv"));
    let args = [
        "mesh".to_string(),
        s(step),
        "--welds".into(),
        s(welds),
        "--size".into(),
        "5".into(),
        "-o".into(),
        s(path("obj")),
        "-o".into(),
        s(path("bdf")),
        "-o".into(),
        s(path("inp")),
        "-o".into(),
        s(path("msh")),
        "--report".into(),
        s(path("json")),
    ];
    let out = weldmap(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(out.code, 0, "{}", out.stderr);
    let text = |ext: &str| std::fs::read_to_string(path(ext)).unwrap();
    let num = |f: &str| f.trim().parse::<f64>().unwrap();
    let mut bdf = std::collections::HashMap::new();
    let bdf_text = text("bdf");
    let mut lines = bdf_text.lines();
    while let Some(l) = lines.next() {
        if let Some(rest) = l.strip_prefix("GRID*") {
            let id: usize = rest[3..19].trim().parse().unwrap();
            let z = num(&lines.next().unwrap()[8..24]);
            bdf.insert(id, [num(&l[40..56]), num(&l[56..72]), z]);
        }
    }
    let inp_text = text("inp");
    let inp: std::collections::HashMap<usize, [f64; 3]> = inp_text
        .lines()
        .skip_while(|l| !l.starts_with("*NODE"))
        .skip(1)
        .take_while(|l| !l.starts_with('*'))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].trim().parse().unwrap(),
                [num(f[1]), num(f[2]), num(f[3])],
            )
        })
        .collect();
    let msh_text = text("msh");
    let mut msh = std::collections::HashMap::new();
    let mut it = msh_text
        .lines()
        .skip_while(|l| *l != "$Nodes")
        .skip(1)
        .take_while(|l| *l != "$EndNodes");
    let blocks: usize = it
        .next()
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    for _ in 0..blocks {
        let n: usize = it
            .next()
            .unwrap()
            .split_whitespace()
            .nth(3)
            .unwrap()
            .parse()
            .unwrap();
        let tags: Vec<usize> = (0..n)
            .map(|_| it.next().unwrap().parse().unwrap())
            .collect();
        for t in tags {
            let c: Vec<f64> = it.next().unwrap().split_whitespace().map(num).collect();
            msh.insert(t, [c[0], c[1], c[2]]);
        }
    }
    let obj = read_obj(&path("obj"));
    let obj_text = text("obj");
    let report = report_of(&path("json"));
    let mut n = 0;
    for f in report["faces"].as_array().unwrap() {
        for w in f["welds"].as_array().unwrap() {
            let (id, node) = (
                w["id"].as_str().unwrap(),
                w["node"].as_u64().unwrap() as usize,
            );
            assert!(
                obj_text.contains(&format!("# weld {id} node {node}\n")),
                "{id}"
            );
            let at = obj.v[node - 1];
            for (deck, p) in [
                ("bdf", bdf[&node]),
                ("inp", inp[&node]),
                ("msh", msh[&node]),
            ] {
                let d = (0..3).map(|k| (p[k] - at[k]).abs()).fold(0.0, f64::max);
                assert!(
                    d < 1e-6,
                    "weld {id}: {deck} node {node} at {p:?}, OBJ at {at:?}"
                );
            }
            n += 1;
        }
    }
    assert_eq!(
        n,
        weldmap::welds::read(&model("hat_channel_welds.csv"))
            .unwrap()
            .len()
    );
}
