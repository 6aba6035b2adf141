//! Silent wrong results found by trying weldmap as a user would (issue #15): decks in one
//! consistent unit system, batch outputs that never overwrite each other, whole-shell weld files
//! with `--face`, weld placement stated honestly.

mod common;
use common::*;
use std::path::Path;

/// The 8-column fields of the first bulk-data card starting with `name`.
fn card(bdf: &str, name: &str) -> Vec<String> {
    let line = bdf
        .lines()
        .find(|l| l.starts_with(name))
        .unwrap_or_else(|| panic!("no {name} card"));
    line.as_bytes()
        .chunks(8)
        .map(|c| String::from_utf8_lossy(c).trim().to_string())
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse::<f64>()
        .unwrap_or_else(|_| panic!("not a number: {s}"))
}

/// The semi-annulus meshed into a BDF and an INP with `extra` arguments.
fn decks(extra: &[&str]) -> (String, String) {
    let d = tempfile::tempdir().unwrap();
    let (bdf, inp) = (d.path().join("m.bdf"), d.path().join("m.inp"));
    let step = model("semi_annulus.step");
    let mut args = vec![
        "mesh",
        step.to_str().unwrap(),
        "--size",
        "5",
        "-o",
        bdf.to_str().unwrap(),
        "-o",
        inp.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let r = weldmap(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    (
        std::fs::read_to_string(&bdf).unwrap(),
        std::fs::read_to_string(&inp).unwrap(),
    )
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs()
}

#[test]
fn a_deck_in_metres_carries_the_material_in_si() {
    // the same file declared in metres: coordinates are metres, so E must be in Pa
    let (bdf, inp) = decks(&["--units", "m", "--thickness", "0.002"]);
    assert!(bdf.contains("$ units: m-kg-s"), "{}", &bdf[..300]);
    let mat = card(&bdf, "MAT1");
    assert!(close(num(&mat[2]), 2.1e11, 1e-3), "{mat:?}");
    assert!(close(num(&mat[5]), 7850.0, 1e-3), "{mat:?}");
    assert!(close(num(&card(&bdf, "PSHELL")[3]), 0.002, 1e-9));
    assert!(inp.lines().next().unwrap().starts_with("** units: m-kg-s"));
    let elastic = inp.lines().skip_while(|l| *l != "*ELASTIC").nth(1).unwrap();
    assert!(close(num(elastic.split(',').next().unwrap()), 2.1e11, 1e-9));
}

#[test]
fn decks_in_millimetres_inches_and_centimetres_use_their_own_systems() {
    let (bdf, _) = decks(&[]);
    assert!(bdf.contains("$ units: mm-t-s"));
    let mat = card(&bdf, "MAT1");
    assert!(close(num(&mat[2]), 210000.0, 1e-9) && close(num(&mat[5]), 7.85e-9, 1e-3));
    let (bdf, _) = decks(&["--units", "in"]);
    assert!(bdf.contains("$ units: in-lbf-s"));
    assert!(close(num(&card(&bdf, "MAT1")[2]), 3.0458e7, 1e-3));
    let (_, inp) = decks(&["--units", "cm"]);
    assert!(inp.contains("** units: cm-g-s"));
    let density = inp.lines().skip_while(|l| *l != "*DENSITY").nth(1).unwrap();
    assert!(close(num(density), 7.85, 1e-9), "{density}");
}

#[test]
fn explicit_material_values_are_converted_from_the_system_they_name() {
    // aluminium given in mm-t-s, written into an SI deck
    let (bdf, _) = decks(&[
        "--units",
        "m",
        "--material",
        "E=70000,nu=0.33,rho=2.7e-9,system=mm-t-s,name=al6061",
    ]);
    let mat = card(&bdf, "MAT1");
    assert!(close(num(&mat[2]), 7.0e10, 1e-3) && close(num(&mat[5]), 2700.0, 1e-3));
    assert!(bdf.contains("$ material al6061"));
    let r = weldmap(&[
        "mesh",
        model("semi_annulus.step").to_str().unwrap(),
        "--size",
        "5",
        "--material",
        "E=70000,nu=0.33,rho=2.7e-9",
        "-o",
        "/tmp/never-written.bdf",
    ]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("name the unit system"), "{}", r.stderr);
    assert!(!Path::new("/tmp/never-written.bdf").exists());
}

fn batch(args: &[&str]) -> Out {
    let mut all = vec!["batch"];
    all.extend_from_slice(args);
    weldmap(&all)
}

#[test]
fn batch_outputs_mirror_the_inputs_so_two_parts_of_one_name_both_survive() {
    let d = tempfile::tempdir().unwrap();
    let input = d.path().join("in");
    for (sub, m) in [("a", "semi_annulus.step"), ("b", "bspline_panel.step")] {
        std::fs::create_dir_all(input.join(sub)).unwrap();
        std::fs::copy(model(m), input.join(sub).join("part.step")).unwrap();
    }
    let out = d.path().join("out");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let r = batch(&[&s(&input), "-o", &s(&out), "--size", "8", "--format", "obj"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let (a, b) = (out.join("a/part.obj"), out.join("b/part.obj"));
    assert!(a.exists() && b.exists(), "{}", r.stdout);
    // two different meshes, not one written twice
    assert_ne!(read_obj(&a).v.len(), 0);
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(!out.join("part.obj").exists());
}

#[test]
fn batch_refuses_two_inputs_that_would_write_the_same_file_naming_both() {
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("a/part.step"), d.path().join("b/part.step"));
    for p in [&a, &b] {
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::copy(model("semi_annulus.step"), p).unwrap();
    }
    let out = d.path().join("out");
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let r = batch(&[&s(&a), &s(&b), "-o", &s(&out), "--size", "8"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(
        r.stderr.contains(&s(&a)) && r.stderr.contains(&s(&b)),
        "{}",
        r.stderr
    );
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(
        !out.exists(),
        "nothing is written when the batch is refused"
    );
    // the same file reached twice is meshed once, not refused
    let r = batch(&[
        &s(&a),
        &s(&d.path().join("a")),
        "-o",
        &s(&out),
        "--size",
        "8",
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.starts_with("1 files"), "{}", r.stdout);
}

#[test]
fn face_selection_with_a_whole_shell_weld_file_places_only_that_faces_welds() {
    let d = tempfile::tempdir().unwrap();
    let (out, rep) = (d.path().join("m.obj"), d.path().join("r.json"));
    let (step, w) = (model("hat_channel.step"), model("hat_channel_welds.csv"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let r = weldmap(&[
        "mesh",
        &s(&step),
        "--welds",
        &s(&w),
        "--face",
        "0",
        "--size",
        "5",
        "-o",
        &s(&out),
        "--report",
        &s(&rep),
    ]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let report = report_of(&rep);
    let placed = report["faces"][0]["welds"].as_array().unwrap().len();
    let all = weldmap::welds::read(&w).unwrap().len();
    let left = report["welds_left_out"].as_u64().unwrap() as usize;
    assert!(
        placed > 0 && left > 0 && placed + left == all,
        "{placed} + {left} != {all}"
    );
    assert!(
        r.stderr.contains(&format!("{left} weld(s)")) && r.stderr.contains("not selected"),
        "{}",
        r.stderr
    );
    // every placed weld is on its node: they are this face's own
    assert!(report["faces"][0]["welds"]
        .as_array()
        .unwrap()
        .iter()
        .all(|w| w["node_distance"].as_f64().unwrap() < 1e-6));
}

#[test]
fn every_weld_states_its_placement_and_strict_refuses_merged_ones() {
    // A and B 2.02 apart merge in both directions at size 5: they share a node, which sits
    // at their average (each 1.01 away, not one 0 and the other 2.02); E is 1 from the floor's
    // edge: the boundary node at its foot, not a sliver row
    let d = tempfile::tempdir().unwrap();
    let w = d.path().join("w.csv");
    std::fs::write(&w, "id,x,y,z\nA,50,30,0\nB,51.43,31.43,0\nE,70,1,0\n").unwrap();
    let (out, rep) = (d.path().join("m.obj"), d.path().join("r.json"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let step = model("bent_flange.step");
    let args = [
        "mesh",
        &s(&step),
        "--welds",
        &s(&w),
        "--size",
        "5",
        "-o",
        &s(&out),
        "--report",
        &s(&rep),
    ];
    let r = weldmap(&args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(
        r.stdout
            .contains("welds: 0 on-node, 2 merged, 1 on-boundary, 0 skipped"),
        "{}",
        r.stdout
    );
    let report = report_of(&rep);
    let welds: Vec<&serde_json::Value> = report["faces"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|f| f["welds"].as_array().unwrap())
        .collect();
    let by = |id: &str| *welds.iter().find(|w| w["id"] == id).unwrap();
    let obj = read_obj(&out);
    let node_of =
        |id: &str| glam::DVec3::from(obj.v[by(id)["node"].as_u64().unwrap() as usize - 1]);
    let (a, b) = (
        glam::DVec3::new(50.0, 30.0, 0.0),
        glam::DVec3::new(51.43, 31.43, 0.0),
    );
    for (id, p) in [("A", a), ("B", b)] {
        assert_eq!(by(id)["placement"], "merged");
        let dist = node_of(id).distance(p);
        assert!(dist <= 0.5 * a.distance(b) + 1e-9, "{id}: {dist}");
        assert!((by(id)["node_distance"].as_f64().unwrap() - dist).abs() < 1e-9);
    }
    assert_eq!(by("E")["placement"], "on-boundary");
    let e = node_of("E");
    assert!(e.y.abs() < 1e-9, "E's node is on the edge y = 0: {e}");
    assert!(
        (e - glam::DVec3::new(70.0, 0.0, 0.0)).length() < 1e-6,
        "at its foot: {e}"
    );
    // --strict gates on it: exit 4, the files written all the same
    let mut strict = args.to_vec();
    strict.push("--strict");
    let r = weldmap(&strict);
    assert_eq!(r.code, 4, "{}", r.stderr);
    assert!(
        r.stderr.contains("--strict: 2 weld(s) merged"),
        "{}",
        r.stderr
    );
    assert!(out.exists());
    // the welds alone on their nodes pass
    std::fs::write(&w, "id,x,y,z\nA,50,30,0\n").unwrap();
    assert_eq!(weldmap(&strict).code, 0);
}
