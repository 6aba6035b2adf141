//! A deferred grid (one face, one structured grid, written as its rows are made) gives the
//! mesh `mesh_shell` gives: the same GLB document and binary chunk, the same report, the same
//! quality summary; and faces that are not one seamless grid are not deferred.

mod common;
use common::*;
use std::io::Cursor;
use weldmap::export::{gltf, msh, ExportOptions};
use weldmap::shell::deferred::defer_shell;
use weldmap::{mesh_shell, step, MeshOptions};

/// The GLB's JSON document and binary chunk, checked to be whole.
fn chunks(glb: &[u8]) -> (serde_json::Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes(glb[at..at + 4].try_into().unwrap()) as usize;
    assert_eq!(&glb[..4], b"glTF");
    assert_eq!(word(8), glb.len(), "header length");
    let json_len = word(12);
    assert_eq!(json_len % 4, 0);
    let doc = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let bin_len = word(20 + json_len);
    assert_eq!(&glb[24 + json_len..28 + json_len], b"BIN\0");
    let bin = glb[28 + json_len..].to_vec();
    assert_eq!(bin.len(), bin_len, "binary chunk length");
    (doc, bin)
}

/// Every face of every fixture alone, at two sizes and with given counts: where it defers,
/// the deferred GLB and summary are the materialised ones. Returns (deferred, not, flipped).
fn compare_all() -> (usize, usize, usize) {
    let (mut deferred, mut not, mut flipped) = (0, 0, 0);
    let mut names: Vec<String> = std::fs::read_dir(model(""))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".step"))
        .collect();
    names.sort();
    for name in names {
        let m = step::read(&model(&name)).unwrap();
        // each face as it is and turned over (its outside against its surface's normal)
        let turned = m.faces.iter().map(|f| {
            let mut f = f.clone();
            f.orientation = !f.orientation;
            f
        });
        let all: Vec<_> = m.faces.iter().cloned().chain(turned).collect();
        for face in &all {
            for (size, counts) in [(Some(8.0), None), (None, Some((7, 3)))] {
                let opts = MeshOptions {
                    size,
                    counts,
                    ..Default::default()
                };
                let faces = [face];
                let Some(df) = defer_shell(&faces, &[], &opts).unwrap() else {
                    not += 1;
                    continue;
                };
                let shell = mesh_shell(&faces, &[], &opts).unwrap();
                assert_eq!(shell.mesh.blocks.len(), 1, "{name} face {}", face.index);
                let eo = ExportOptions::default();
                let mut want = vec![];
                gltf::write_glb(&shell.mesh, &eo, &mut want).unwrap();
                let mut got = Cursor::new(vec![]);
                let summary = gltf::write_glb_deferred(&df, &opts.limits, &eo, &mut got).unwrap();
                let label = format!("{name} face {} size {size:?} counts {counts:?}", face.index);
                let (gd, gb) = chunks(got.get_ref());
                let (wd, wb) = chunks(&want);
                assert_eq!(gd, wd, "{label}: document");
                assert!(gb == wb, "{label}: binary chunk");
                // the msh, byte for byte, and the same summary
                let (mut want_msh, mut got_msh) = (vec![], vec![]);
                msh::write(&shell.mesh, &eo, &mut want_msh).unwrap();
                let msh_summary = msh::write_deferred(&df, &opts.limits, &mut got_msh).unwrap();
                assert!(got_msh == want_msh, "{label}: msh");
                assert_eq!(msh_summary, summary, "{label}: msh summary");
                // the summary: counts exact, means to rounding (summed in other chunks)
                let (s, w) = (&summary, &shell.summary);
                assert_eq!(
                    (s.elements, s.failing_any),
                    (w.elements, w.failing_any),
                    "{label}"
                );
                for ((k, a), (_, b)) in s.metrics.iter().zip(&w.metrics) {
                    let same = |x: f64, y: f64| x == y || (x - y).abs() <= 1e-12 * y.abs().max(1.0);
                    assert!(
                        same(a.min, b.min) && same(a.max, b.max) && same(a.mean, b.mean),
                        "{label}: {k} {a:?} against {b:?}"
                    );
                    assert_eq!(
                        (a.percentile, a.failing),
                        (b.percentile, b.failing),
                        "{label}: {k}"
                    );
                }
                let main = df.finish(summary, 0.0);
                let (r, w) = (&main.reports[0], &shell.reports[0]);
                assert_eq!(
                    (
                        r.nodes,
                        r.quads,
                        &r.counts,
                        r.sides,
                        &r.warnings,
                        r.face,
                        r.step_id
                    ),
                    (
                        w.nodes,
                        w.quads,
                        &w.counts,
                        w.sides,
                        &w.warnings,
                        w.face,
                        w.step_id
                    ),
                    "{label}"
                );
                assert_eq!(main.counts(), shell.counts(), "{label}");
                deferred += 1;
                flipped += usize::from(!face.orientation);
            }
        }
    }
    (deferred, not, flipped)
}

#[test]
fn a_deferred_grid_writes_the_mesh_shell_writes() {
    let (deferred, not, flipped) = compare_all();
    // the fixtures hold plenty of each kind: planar and curved, either orientation, seams
    assert!(deferred >= 100, "{deferred} deferred");
    assert!(
        flipped >= 50,
        "{flipped} deferred faces against their surface's normal"
    );
    assert!(not >= 10, "{not} faces not deferred");
}

#[test]
fn faces_that_are_not_one_seamless_grid_are_not_deferred() {
    let opts = MeshOptions {
        size: Some(8.0),
        ..Default::default()
    };
    // a closed cylinder's seam, a three-sided face
    for name in ["full_cylinder", "three_sided"] {
        let f = face(name);
        assert!(defer_shell(&[&f], &[], &opts).unwrap().is_none(), "{name}");
    }
    // welds, and two faces
    let f = face("bspline_panel");
    let welds = weldmap::welds::read(&weld_file("bspline_panel").unwrap()).unwrap();
    assert!(defer_shell(&[&f], &welds, &opts).unwrap().is_none());
    assert!(defer_shell(&[&f], &[], &opts).unwrap().is_some());
    let m = step::read(&model("hat_channel.step")).unwrap();
    let two: Vec<_> = m.faces.iter().take(2).collect();
    assert!(defer_shell(&two, &[], &opts).unwrap().is_none());
}

/// `value` without its timings (they differ run to run), recursively.
fn untimed(mut value: serde_json::Value) -> serde_json::Value {
    match &mut value {
        serde_json::Value::Object(map) => {
            map.remove("timings_ms");
            for v in map.values_mut() {
                *v = untimed(v.take());
            }
        }
        serde_json::Value::Array(items) => {
            for v in items.iter_mut() {
                *v = untimed(v.take());
            }
        }
        _ => {}
    }
    value
}

#[test]
fn the_cli_writes_a_deferred_face_as_it_writes_any_mesh() {
    // GLB and msh only: deferred; GLB, msh and OBJ: the mesh is made and held
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    let step = model("bspline_panel.step");
    let step = step.to_str().unwrap();
    let base = ["mesh", step, "--counts", "60,40", "--units", "m"];
    let one = weldmap(
        &[
            &base[..],
            &[
                "-o",
                &p("a.glb"),
                "-o",
                &p("a.msh"),
                "--report",
                &p("a.json"),
                "--timings",
            ],
        ]
        .concat(),
    );
    assert_eq!(one.code, 0, "{}", one.stderr);
    assert!(
        one.stderr.contains("timing: grid, quality, write"),
        "not deferred: {}",
        one.stderr
    );
    let two = weldmap(
        &[
            &base[..],
            &[
                "-o",
                &p("b.glb"),
                "-o",
                &p("b.obj"),
                "-o",
                &p("b.msh"),
                "--report",
                &p("b.json"),
            ],
        ]
        .concat(),
    );
    assert_eq!(two.code, 0, "{}", two.stderr);
    let read = |n: &str| std::fs::read(d.path().join(n)).unwrap();
    let (ad, ab) = chunks(&read("a.glb"));
    let (bd, bb) = chunks(&read("b.glb"));
    assert_eq!(ad, bd);
    assert!(ab == bb, "binary chunks differ");
    assert!(read("a.msh") == read("b.msh"), "the msh files differ");
    let report = |n: &str| untimed(serde_json::from_slice(&read(n)).unwrap());
    assert_eq!(report("a.json"), report("b.json"));
    // what the run prints is the same (but for the file list)
    let lines = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| !l.starts_with("wrote"))
            .map(String::from)
            .collect()
    };
    assert_eq!(lines(&one.stdout), lines(&two.stdout));
    // a failure (an output directory that is not there) leaves nothing behind
    let bad = weldmap(
        &[
            &base[..],
            &[
                "-o",
                &p("c.glb"),
                "-o",
                &p("no/c.glb"),
                "--report",
                &p("c.json"),
            ],
        ]
        .concat(),
    );
    assert_ne!(bad.code, 0);
    assert!(!d.path().join("c.glb").exists() && !d.path().join("c.json").exists());
}
