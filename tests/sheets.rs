//! Sheet solids (docs/method.md, "Sheet solids"): recognised, their thickness measured, their
//! mid-surface meshed with the welds on nodes; the figures they are held to are
//! OpenCASCADE's (`models/sheets.json`, written by `scripts/make_sheets.py`).

mod common;

use proptest::prelude::*;
use weldmap::job::assembly::{mesh_files, AssemblyRun};
use weldmap::options::Skin;
use weldmap::panels::{sheet_panel, Outline};
use weldmap::sheet::recognise;
use weldmap::{mesh_sheet, mesh_shell, MeshOptions, Method, ShellMesh};

fn facts(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(common::model("sheets.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).unwrap()[name].clone()
}

fn opts(size: f64, skin: Skin) -> MeshOptions {
    MeshOptions {
        size: Some(size),
        method: Method::Constrained,
        skin,
        ..Default::default()
    }
}

fn mesh_file(name: &str, size: f64, skin: Skin) -> ShellMesh {
    let model = weldmap::step::read(&common::model(&format!("{name}.step"))).unwrap();
    let welds = weldmap::welds::read(&common::model(&format!("{name}_welds.csv"))).unwrap();
    let faces: Vec<_> = model.faces.iter().collect();
    mesh_sheet(&faces, &welds, &opts(size, skin)).unwrap()
}

/// The STEP assembly `name` and its welds meshed (each part a sheet's mid-surface), handed to
/// `check` with the welds.
fn stack_of(name: &str, check: impl FnOnce(&AssemblyRun, &[weldmap::welds::Weld])) {
    let path = common::model(&format!("{name}.step"));
    let models = vec![weldmap::step::read(&path).unwrap()];
    let welds = weldmap::welds::read(&common::model(&format!("{name}_welds.csv"))).unwrap();
    let run = mesh_files(
        std::slice::from_ref(&path),
        &models,
        &welds,
        &opts(5.0, Skin::Mid),
        &Default::default(),
        5.0,
    )
    .unwrap();
    check(&run, &welds);
}

/// The fixtures' mid-surfaces: thickness and area as OpenCASCADE has them, quads only, none
/// failing, every weld on a node.
#[test]
fn sheet_fixtures_mesh_their_mid_surface() {
    // the welds make_sheets.py gives on the mid-surface; the others are on a skin
    for (name, size, welds, within) in [
        ("sheet_pan", 5.0, 10, &["S5", "S10"][..]),
        ("sheet_plate", 4.0, 6, &["S5"][..]),
        ("sheet_hat", 5.0, 6, &["S1", "S6"][..]),
    ] {
        let f = facts(name);
        let t = f["thickness"].as_f64().unwrap();
        let s = mesh_file(name, size, Skin::Mid);
        let sheet = s
            .sheet
            .as_ref()
            .unwrap_or_else(|| panic!("{name}: not a sheet"));
        for (k, v) in sheet.thickness.iter().enumerate() {
            assert!(
                (v - t).abs() < 1e-6 * t,
                "{name}: thickness {k} {v} against {t}"
            );
        }
        let [lo, hi] = sheet.node_thickness.unwrap();
        assert!(
            (lo - t).abs() < 1e-6 && (hi - t).abs() < 1e-6,
            "{name}: {lo}..{hi}"
        );
        assert!(
            s.failed.is_empty() && s.mesh.tris.is_empty(),
            "{name}: {:?}",
            s.failed
        );
        let want = f["mid_area"].as_f64().unwrap();
        let area = s.mesh.area();
        assert!(
            (area / want - 1.0).abs() < 0.01,
            "{name}: area {area} against {want}"
        );
        assert_eq!(s.summary.failing_any, 0, "{name}");
        let on = s.reports.iter().flat_map(|r| &r.welds).count();
        assert_eq!(
            (on, s.mesh.welds.len()),
            (welds, welds),
            "{name}: welds on nodes"
        );
        // the weld's node is the weld's foot on the mid-surface: t/2 from the skin point it
        // was given at, where it was given when that is within
        let given = weldmap::welds::read(&common::model(&format!("{name}_welds.csv"))).unwrap();
        for w in &s.mesh.welds {
            let node = s.mesh.nodes[w.node];
            assert!(node.distance(w.position) < 1e-6 * size, "{name}: {}", w.id);
            let at = given.iter().find(|g| g.id == w.id).unwrap().point;
            let off = node.distance(at);
            let want = if within.contains(&w.id.as_str()) {
                0.0
            } else {
                0.5 * t
            };
            assert!(
                (off - want).abs() < 1e-3 * t,
                "{name}: weld {} is {off} from where it was given, not {want}",
                w.id
            );
        }
    }
}

/// `outer` and `inner` mesh one skin each, at OpenCASCADE's area for it.
#[test]
fn one_skin_when_asked() {
    let f = facts("sheet_pan");
    for (skin, key) in [(Skin::Outer, "outer_area"), (Skin::Inner, "inner_area")] {
        let s = mesh_file("sheet_pan", 5.0, skin);
        let want = f[key].as_f64().unwrap();
        let area = s.mesh.area();
        assert!(
            (area / want - 1.0).abs() < 0.01,
            "{skin:?}: area {area} against {want}"
        );
        assert!(s.sheet.unwrap().node_thickness.is_none());
    }
    let all = mesh_file("sheet_pan", 5.0, Skin::All);
    assert!(all.sheet.is_none());
    assert_eq!(
        all.reports
            .iter()
            .filter(|r| r.block.is_none_or(|b| b.0 == 1))
            .count(),
        35
    );
}

/// Solids and shells that are not sheets are meshed as they are, node for node.
#[test]
fn other_shells_are_meshed_as_they_are() {
    for (name, size) in [
        ("stamped_pan", 8.0),
        ("bearing_sector", 5.0),
        ("lofted_block", 5.0),
    ] {
        let model = weldmap::step::read(&common::model(&format!("{name}.step"))).unwrap();
        let faces: Vec<_> = model.faces.iter().collect();
        assert!(recognise(&faces).is_err(), "{name}");
        let o = opts(size, Skin::Mid);
        let (a, b) = (
            mesh_sheet(&faces, &[], &o).unwrap(),
            mesh_shell(&faces, &[], &o).unwrap(),
        );
        assert!(a.sheet.is_none());
        assert_eq!(a.mesh.nodes, b.mesh.nodes, "{name}");
    }
}

/// Named regression: two touching sheet solids read as one set of faces are no sheet (their
/// skins meet the other solid's along the lap's edges); as an assembly each is one.
#[test]
fn two_touching_solids_are_two_sheets_not_one() {
    let path = common::model("sheet_lap.step");
    let model = weldmap::step::read(&path).unwrap();
    let faces: Vec<_> = model.faces.iter().collect();
    let e = recognise(&faces).unwrap_err();
    assert!(e.contains("meets two faces along one edge"), "{e}");
    let f = facts("sheet_lap");
    stack_of("sheet_lap", |run, welds| {
        let measured: Vec<f64> = run.measured().into_iter().map(Option::unwrap).collect();
        let want: Vec<f64> = f["thickness"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(measured.len(), 2);
        for (m, w) in measured.iter().zip(&want) {
            assert!((m - w).abs() < 1e-9, "{measured:?} against {want:?}");
        }
        // a connector per weld, its gap half of each sheet: the mid-surfaces' distance
        let gap = f["gap"].as_f64().unwrap();
        assert_eq!(run.mesh.connectors.len(), welds.len());
        for w in &run.asm.welds {
            assert_eq!(w.gaps.len(), 1, "{}", w.id);
            assert!(
                (w.gaps[0] - gap).abs() < 1e-9,
                "{}: gap {}",
                w.id,
                w.gaps[0]
            );
        }
    });
}

/// The deck's PSHELL takes the measured thickness, and `--thickness` overrides it.
#[test]
fn decks_take_the_measured_thickness() {
    let dir = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_weldmap");
    let run = |extra: &[&str]| -> String {
        let out = dir.path().join("lap.bdf");
        let st = std::process::Command::new(bin)
            .arg("mesh")
            .arg(common::model("sheet_lap.step"))
            .arg("--welds")
            .arg(common::model("sheet_lap_welds.csv"))
            .args(["--size", "5", "-o"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        std::fs::read_to_string(out).unwrap()
    };
    // each face's PSHELL: the thicknesses they give, in part order
    let thickness = |deck: &str| -> Vec<f64> {
        let mut t: Vec<f64> = deck
            .lines()
            .filter(|l| l.starts_with("PSHELL"))
            .map(|l| l[24..32].trim().parse().unwrap())
            .collect();
        t.dedup();
        t
    };
    assert_eq!(thickness(&run(&[])), vec![1.5, 1.0]);
    assert_eq!(thickness(&run(&["--thickness", "2"])), vec![2.0]);
    assert_eq!(thickness(&run(&["--skin", "all"])), vec![1.0]);
}

/// A random panel swept into a sheet: recognised at its thickness, one face a skin and a
/// strip per boundary edge; its mid-surface the outer skin's mesh moved t/2 node for node,
/// every node at t/2, each weld (on either skin or half way) on its node there.
fn assert_sheet(seed: u64, outline: Outline) {
    let s = sheet_panel(seed, Some(outline));
    let t = s.thickness;
    let faces: Vec<_> = s.faces.iter().collect();
    let sheet = recognise(&faces).unwrap_or_else(|e| panic!("{s:?}: {e}"));
    assert_eq!(
        (sheet.sides[0].len(), sheet.sides[1].len()),
        (1, 1),
        "{s:?}"
    );
    assert_eq!(sheet.strips.len(), faces.len() - 2, "{s:?}");
    for v in sheet.thickness {
        assert!((v - t).abs() < 1e-9 * t, "{s:?}: {:?}", sheet.thickness);
    }
    let size = s.panel.size;
    let (mid, outer) = match (
        mesh_sheet(&faces, &s.welds, &opts(size, Skin::Mid)),
        mesh_sheet(&faces, &s.welds, &opts(size, Skin::Outer)),
    ) {
        (Ok(m), Ok(o)) => (m, o),
        // a face the mesher refuses (issue #29) is refused on either surface
        (Err(a), Err(b)) => {
            assert_eq!(a.to_string(), b.to_string(), "{s:?}");
            return;
        }
        (a, b) => panic!("{s:?}: mid {:?}, outer {:?}", a.err(), b.err()),
    };
    assert_eq!(mid.mesh.quads, outer.mesh.quads, "{s:?}");
    let z0 = outer.mesh.nodes[0].z;
    let dz = glam::DVec3::Z * (0.5 * t - z0);
    assert!(
        z0.abs() < 1e-9 || (z0 - t).abs() < 1e-9,
        "{s:?}: outer skin at {z0}"
    );
    for (a, b) in mid.mesh.nodes.iter().zip(&outer.mesh.nodes) {
        assert!(
            a.distance(*b + dz) < 1e-9 * (1.0 + t),
            "{s:?}: {a} from {b}"
        );
    }
    assert_eq!(mid.mesh.welds.len(), outer.mesh.welds.len(), "{s:?}");
    for w in &mid.mesh.welds {
        let given = s.welds.iter().find(|x| x.id == w.id).unwrap().point;
        let foot = glam::DVec3::new(given.x, given.y, 0.5 * t);
        assert!(
            w.position.distance(foot) < 1e-9 * (1.0 + t),
            "{s:?}: weld {}",
            w.id
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(20)))]

    #[test]
    fn random_sheets_mesh_their_mid_surface(seed in any::<u64>(), kind in 0..Outline::ALL.len()) {
        assert_sheet(seed, Outline::ALL[kind]);
    }
}

#[test]
fn the_first_four_sheets_of_each_kind() {
    for outline in Outline::ALL {
        for seed in 0..4 {
            assert_sheet(seed, outline);
        }
    }
}

/// Named regression (a stepped plate of the CAx-IF `as1` assembly): a top that steps between
/// two levels over one flat bottom finds its opposites within the thickness rule, but its two
/// top faces would be two mid-surface pieces a step apart. It is no sheet: every face is
/// meshed as it is.
#[test]
fn a_stepped_plate_is_no_sheet() {
    let model = weldmap::step::read(&common::model("stepped_plate.step")).unwrap();
    let faces: Vec<_> = model.faces.iter().collect();
    let why = recognise(&faces).unwrap_err();
    assert!(why.contains("the sheet steps"), "{why}");
    let s = mesh_sheet(&faces, &[], &opts(5.0, Skin::Mid)).unwrap();
    assert!(s.sheet.is_none());
    assert_eq!(
        s.mesh.nodes,
        mesh_shell(&faces, &[], &opts(5.0, Skin::Mid))
            .unwrap()
            .mesh
            .nodes
    );
    assert_eq!(model.faces.len(), 8);
}

/// A tapered sheet (the wedge: its top rises from 1.0 at x = 0 to 1.5 at x = 120 over a flat
/// bottom) is warned of, its mid-surface half way between the skins, and its decks take the
/// thickness node by node (CQUAD4 T1..T4, Abaqus *NODAL THICKNESS) unless --thickness is given.
#[test]
fn a_tapered_sheet_takes_its_thickness_node_by_node() {
    let s = mesh_file("sheet_wedge", 5.0, Skin::Mid);
    let sheet = s.sheet.as_ref().unwrap();
    assert!(sheet.tapered(), "{:?}", sheet.thickness);
    let m = &s.mesh;
    assert_eq!(m.thickness.len(), m.nodes.len());
    // the top's height over the bottom at x: the thickness there (to the tilt's cosine)
    let h = |x: f64| 1.0 + 0.5 * x / 120.0;
    for (p, &t) in m.nodes.iter().zip(&m.thickness) {
        assert!((0.0..=120.0).contains(&p.x), "a node left the solid: {p}");
        assert!((t - h(p.x)).abs() < 0.02 * h(p.x), "{p}: {t}");
        assert!(
            (p.z - 0.5 * h(p.x)).abs() < 0.05 * h(p.x),
            "{p} is not half way"
        );
    }
    let dir = tempfile::tempdir().unwrap();
    let deck = |extra: &[&str]| -> (String, String) {
        let (bdf, inp) = (dir.path().join("w.bdf"), dir.path().join("w.inp"));
        let st = std::process::Command::new(env!("CARGO_BIN_EXE_weldmap"))
            .arg("mesh")
            .arg(common::model("sheet_wedge.step"))
            .args(["--size", "5", "-o"])
            .arg(&bdf)
            .arg("-o")
            .arg(&inp)
            .args(extra)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr).to_string();
        assert!(st.status.success(), "{err}");
        assert!(err.contains("thickness varies from"), "{err}");
        let read = |p| std::fs::read_to_string(p).unwrap();
        (read(bdf), read(inp))
    };
    let (bdf, inp) = deck(&[]);
    let cquad4 = bdf.lines().filter(|l| l.starts_with("CQUAD4")).count();
    let ts: Vec<f64> = bdf
        .lines()
        .filter(|l| l.starts_with('+'))
        .flat_map(|l| {
            (24..56)
                .step_by(8)
                .map(move |i| l[i..i + 8].trim().parse().unwrap())
        })
        .collect();
    assert_eq!(ts.len(), 4 * cquad4);
    assert!(ts.iter().all(|t| (0.99..=1.51).contains(t)), "{ts:?}");
    assert!(inp.contains("*NODAL THICKNESS\n") && inp.contains(", NODAL THICKNESS\n"));
    let (bdf, inp) = deck(&["--thickness", "2"]);
    assert!(!bdf.lines().any(|l| l.starts_with('+')));
    assert!(!inp.contains("NODAL THICKNESS"));
}

/// Three sheet solids stacked (1.0, 1.2, 0.8, touching): each weld through all three joins
/// the mid-surfaces in stack order, its gaps half of each neighbouring pair's thickness.
#[test]
fn three_stacked_sheets_are_joined_in_order() {
    stack_of("sheet_stack3", |run, welds| {
        let measured: Vec<f64> = run.measured().into_iter().map(Option::unwrap).collect();
        for (m, w) in measured.iter().zip([1.0, 1.2, 0.8]) {
            assert!((m - w).abs() < 1e-9, "{measured:?}");
        }
        assert_eq!(run.mesh.connectors.len(), 2 * welds.len());
        for w in &run.asm.welds {
            let parts: Vec<usize> = w.joints.iter().map(|j| j.part).collect();
            let gaps: Vec<f64> = w.gaps.clone();
            // from the bottom up or the top down, each pair's gap (t1 + t2) / 2
            let (order, want) = if parts[0] == 0 {
                (vec![0, 1, 2], [1.1, 1.0])
            } else {
                (vec![2, 1, 0], [1.0, 1.1])
            };
            assert_eq!(parts, order, "{}", w.id);
            for (g, x) in gaps.iter().zip(want) {
                assert!((g - x).abs() < 1e-9, "{}: {gaps:?}", w.id);
            }
        }
    });
}
