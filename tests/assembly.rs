//! Assemblies (issue #17): sheets joined by spot-weld connectors, on the fixtures of
//! scripts/make_models.py — a lap joint (two plates 1.5 apart, one file), a hat channel on a
//! floor panel 1.2 below its flanges (two files) and a stack of three sheets 1.2 apart.

mod common;

use glam::DVec3;
use std::collections::HashSet;
use weldmap::assembly::{mesh_assembly, AssemblyMesh, Part};
use weldmap::model::Face;
use weldmap::step::StepModel;
use weldmap::welds::Weld;
use weldmap::{step, welds, MeshOptions, Method};

const SIZE: f64 = 5.0;

/// Each shell of each file a part, as the CLI makes them.
fn parts(models: &[StepModel]) -> Vec<Part<'_>> {
    let mut out = vec![];
    for m in models {
        for r in &m.shells {
            out.push(Part {
                name: format!("P{}", out.len() + 1),
                faces: m.faces.iter().filter(|f| r.contains(&f.index)).collect(),
            });
        }
    }
    out
}

fn run(
    files: &[&str],
    welds_file: &str,
    method: Method,
) -> (Vec<StepModel>, AssemblyMesh, Vec<Weld>) {
    let models: Vec<StepModel> = files
        .iter()
        .map(|f| step::read(&common::model(f)).unwrap())
        .collect();
    let w = welds::read(&common::model(welds_file)).unwrap();
    let opts = MeshOptions {
        size: Some(SIZE),
        method,
        ..Default::default()
    };
    let asm = mesh_assembly(&parts(&models), &w, &opts, 5.0).unwrap();
    (models, asm, w)
}

/// One connector per weld and pair of consecutive sheets; each end on its sheet at the weld's
/// foot there (the sheets are planes z = `sheet_z[part]`); each part conforming on its own.
fn check(models: &[StepModel], asm: &AssemblyMesh, w: &[Weld], sheet_z: &dyn Fn(usize) -> f64) {
    let m = &asm.mesh;
    let pairs: usize = asm
        .welds
        .iter()
        .map(|j| j.joints.len().saturating_sub(1))
        .sum();
    assert_eq!(m.connectors.len(), pairs);
    assert_eq!(asm.welds.len(), w.len());
    for (j, weld) in asm.welds.iter().zip(w) {
        assert!(j.joints.len() >= 2, "weld {} joins {:?}", j.id, j.joints);
        for jt in &j.joints {
            let foot = DVec3::new(weld.point.x, weld.point.y, sheet_z(jt.part));
            let d = m.nodes[jt.node].distance(foot);
            assert!(
                d <= 1e-6 * SIZE,
                "weld {} on part {}: node {d:.2e} from its foot",
                j.id,
                jt.part
            );
        }
        // stack order: consecutive sheets, one gap each
        for (g, pair) in j.gaps.iter().zip(j.joints.windows(2)) {
            let dz = (sheet_z(pair[0].part) - sheet_z(pair[1].part)).abs();
            assert!((g - dz).abs() <= 1e-6 * SIZE, "gap {g} against {dz}");
        }
    }
    for c in &m.connectors {
        let [pa, pb] = [c.a, c.b].map(|n| {
            m.blocks
                .iter()
                .find(|b| m.quads[b.quads.clone()].iter().flatten().any(|&x| x == n))
                .map(|b| b.part)
        });
        assert!(
            pa.is_some() && pb.is_some() && pa != pb,
            "connector {} within one part",
            c.id
        );
    }
    // each part conforms on its own: an edge in one quad only lies on a free CAD edge
    let all: Vec<Face> = models
        .iter()
        .flat_map(|m| m.faces.iter().cloned())
        .collect();
    for (k, shell) in asm.parts.iter().enumerate() {
        let edges = common::edge_uses(&shell.mesh.quads);
        assert!(
            edges.values().all(|&n| n <= 2),
            "part {k}: an edge in 3 quads"
        );
        for v in common::one_quad_edge_nodes(&edges) {
            let d = common::free_edge_distance(&all, shell.mesh.nodes[v]);
            assert!(
                d <= 1e-3 * SIZE,
                "part {k}: node {v} {d:.2e} off the free edges (a crack)"
            );
        }
    }
}

#[test]
fn a_lap_joint_is_two_parts_with_a_connector_per_weld() {
    let (models, asm, w) = run(
        &["lap_joint.step"],
        "lap_joint_welds.csv",
        Method::Constrained,
    );
    assert_eq!(asm.parts.len(), 2);
    check(&models, &asm, &w, &|p| [0.0, 1.5][p]);
    assert!(asm.warnings.is_empty(), "{:?}", asm.warnings);
}

#[test]
fn a_hat_on_a_floor_joins_both_flanges() {
    let (models, asm, w) = run(
        &["hat_floor_hat.step", "hat_floor_floor.step"],
        "hat_floor_welds.csv",
        Method::Constrained,
    );
    assert_eq!(w.len(), 14);
    check(&models, &asm, &w, &|p| [0.0, -1.2][p]);
}

#[test]
fn three_sheets_chain_their_connectors_in_stack_order() {
    let (models, asm, w) = run(&["stack3.step"], "stack3_welds.csv", Method::Constrained);
    assert_eq!(asm.mesh.connectors.len(), 2 * w.len());
    check(&models, &asm, &w, &|p| 1.2 * p as f64);
    for j in &asm.welds {
        let parts: Vec<usize> = j.joints.iter().map(|x| x.part).collect();
        assert!(parts == [0, 1, 2] || parts == [2, 1, 0], "{parts:?}");
    }
}

#[test]
fn a_weld_on_one_sheet_warns_and_one_on_none_is_refused() {
    let model = step::read(&common::model("lap_joint.step")).unwrap();
    let models = [model];
    let p = parts(&models);
    let weld = |id: &str, x: f64, z: f64| Weld {
        id: id.into(),
        point: DVec3::new(x, 50.0, z),
        line: 2,
        diameter: None,
    };
    let opts = MeshOptions {
        size: Some(SIZE),
        method: Method::Constrained,
        ..Default::default()
    };
    let asm = mesh_assembly(
        &p,
        &[weld("S1", 185.0, 0.75), weld("S2", 50.0, 0.0)],
        &opts,
        5.0,
    )
    .unwrap();
    assert_eq!(asm.mesh.connectors.len(), 1);
    assert_eq!(asm.warnings, vec!["weld S2 joins only P1".to_string()]);
    let e = mesh_assembly(&p, &[weld("S3", 50.0, 20.0)], &opts, 5.0).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("S3") && msg.contains("no part"), "{msg}");
}

/// The deck: every GRID a CWELD names exists, and its PWELD has the diameter.
#[test]
fn the_nastran_deck_names_existing_grids_in_its_cwelds() {
    let d = tempfile::tempdir().unwrap();
    let bdf = d.path().join("lap.bdf");
    let out = common::weldmap(&[
        "mesh",
        common::model("lap_joint.step").to_str().unwrap(),
        "--welds",
        common::model("lap_joint_welds.csv").to_str().unwrap(),
        "--size",
        "5",
        "--thickness",
        "1.2,0.8",
        "--material",
        "steel",
        "--material",
        "aluminium",
        "-o",
        bdf.to_str().unwrap(),
    ]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let text = std::fs::read_to_string(&bdf).unwrap();
    let field = |l: &str, k: usize| l.get(8 * k..8 * (k + 1)).unwrap_or("").trim().to_string();
    let grids: HashSet<String> = text
        .lines()
        .filter(|l| l.starts_with("GRID*"))
        .map(|l| l[8..24].trim().to_string())
        .collect();
    let cwelds: Vec<&str> = text.lines().filter(|l| l.starts_with("CWELD")).collect();
    assert_eq!(cwelds.len(), 4);
    for l in &cwelds {
        assert_eq!(field(l, 4), "ALIGN", "{l}");
        for k in [5, 6] {
            assert!(
                grids.contains(&field(l, k)),
                "{l}: GRID {} missing",
                field(l, k)
            );
        }
    }
    let pweld = text.lines().find(|l| l.starts_with("PWELD")).unwrap();
    assert_eq!(field(pweld, 3), "5.");
    let pshell: Vec<[String; 2]> = text
        .lines()
        .filter(|l| l.starts_with("PSHELL"))
        .map(|l| [field(l, 2), field(l, 3)])
        .collect();
    assert_eq!(
        pshell,
        [["1", "1.2"], ["2", "0.8"]].map(|p| p.map(String::from))
    );
    let mat1: Vec<String> = text
        .lines()
        .filter(|l| l.starts_with("MAT1"))
        .map(|l| field(l, 2))
        .collect();
    assert_eq!(mat1, ["210000.", "70000."], "steel and aluminium, MPa");
}
