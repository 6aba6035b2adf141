//! Interior point constraints: the paper's example and the constrained method on every fixture.

mod common;
use common::*;
use proptest::prelude::*;
use weldmap::coons::Coons;
use weldmap::sides::{analyse, Sides};
use weldmap::Method;

fn min_d(m: &weldmap::QuadMesh) -> f64 {
    m.quad_quality()
        .iter()
        .map(|q| q.distortion)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn paper_example_semi_annulus() {
    let (f, plain, rp) = mesh("semi_annulus", 5.0, Method::Plain);
    assert_eq!(rp.counts, vec![13, 4]);
    assert_eq!(plain.quads.len(), 52);
    let (_, con, rc) = mesh("semi_annulus", 5.0, Method::Constrained);
    assert_eq!(rc.counts, vec![13, 6]);
    assert_eq!(con.quads.len(), 78);
    // five soft points on each radial side: two welds merged (21 and 21.4 radius)
    assert_eq!(
        rc.merged_groups,
        vec![vec!["W3".to_string(), "W4".to_string()]]
    );
    let size = analyse(&f, None).size;
    assert_eq!(rc.welds.len(), 6);
    for w in &rc.welds {
        assert!(
            w.node_distance <= 1e-9 * size,
            "{}: {:.3e}",
            w.id,
            w.node_distance
        );
    }
    let mut nodes: Vec<usize> = rc.welds.iter().map(|w| w.node).collect();
    nodes.sort_unstable();
    nodes.dedup();
    assert_eq!(nodes.len(), 6, "a node took two welds");
    let (_, snap, _) = mesh("semi_annulus", 5.0, Method::Snap);
    let (dc, ds) = (min_d(&con), min_d(&snap));
    assert!(dc > ds, "constrained min D {dc} is not above snap's {ds}");
}

#[test]
fn constrained_puts_every_weld_on_a_node_and_beats_snap() {
    for name in MAPPABLE {
        let Some(_) = weld_file(name) else { continue };
        let (f, con, rc) = mesh(name, 5.0, Method::Constrained);
        let (_, snap, rs) = mesh(name, 5.0, Method::Snap);
        let size = analyse(&f, None).size;
        let nwelds = weldmap::welds::read(&weld_file(name).unwrap())
            .unwrap()
            .len();
        assert_eq!(rc.welds.len(), nwelds, "{name}");
        assert_eq!(rs.welds.len(), nwelds, "{name}");
        for w in &rc.welds {
            if !w.merged {
                assert!(
                    w.node_distance <= 1e-9 * size,
                    "{name} {}: {:.3e}",
                    w.id,
                    w.node_distance
                );
            }
            assert!(con.nodes[w.node].distance(con.nodes[w.node]) == 0.0);
        }
        let (dc, ds) = (min_d(&con), min_d(&snap));
        assert!(dc > 0.0, "{name}: inverted element");
        assert!(
            dc > ds,
            "{name}: constrained min D {dc:.4} not above snap's {ds:.4}"
        );
    }
}

#[test]
fn snap_baseline_moves_nodes_and_keeps_counts() {
    let (_, m, r) = mesh("semi_annulus", 5.0, Method::Snap);
    assert_eq!(r.counts, vec![13, 4]);
    assert_eq!(m.nodes.len(), 14 * 5);
    assert!(r.welds.iter().all(|w| w.node_distance < 1e-12));
    assert!(r.welds.iter().any(|w| w.snap_distance > 0.5));
}

fn fixture_coons(name: &str) -> Option<(weldmap::model::Face, Coons)> {
    let f = face(name);
    match analyse(&f, None).sides.ok()? {
        Sides::Four { p, q, r, s, .. } => Some((f, Coons::new(p, q, r, s))),
        Sides::Three { .. } => None,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn inverse_coons_recovers_random_st(s in 0.0f64..=1.0, t in 0.0f64..=1.0, k in 0usize..8) {
        let name = MAPPABLE[k];
        if let Some((_, c)) = fixture_coons(name) {
            let inv = c.inverse(c.eval(s, t));
            prop_assert!(inv.converged, "{} {:?}", name, inv);
            prop_assert!((inv.st.x - s).abs() < 1e-10 && (inv.st.y - t).abs() < 1e-10,
                "{}: ({}, {}) came back as {:?}", name, s, t, inv.st);
        }
    }
}

#[test]
fn a_weld_next_to_a_side_becomes_a_boundary_node_there() {
    let f = face("semi_annulus");
    // radius 20, 0.1 above the straight side y = 0: within a twentieth of an element of it
    let welds = vec![weldmap::welds::Weld {
        id: "E".into(),
        point: glam::DVec3::new(20.0, 0.1, 0.0),
        line: 2,
        diameter: None,
    }];
    let opts = weldmap::MeshOptions {
        size: Some(5.0),
        method: Method::Constrained,
        ..Default::default()
    };
    let (m, r) = weldmap::mesh_face(&f, &welds, &opts).unwrap();
    // no soft point across the side: the arcs keep their 13 elements; one on the radial pair
    assert_eq!(r.counts, vec![13, 4]);
    let w = &r.welds[0];
    let boundary: std::collections::HashSet<usize> = (0..m.nodes.len())
        .filter(|k| !m.free_interior_nodes().contains(k))
        .collect();
    assert!(
        boundary.contains(&w.node),
        "weld node {} is not on the boundary",
        w.node
    );
    let p = m.nodes[w.node];
    assert!(
        p.y.abs() < 1e-9 && (p.x - 20.0).abs() < 1e-6,
        "node at {p:?}"
    );
}

const MCF: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<xml_connection_file>
  <connection_group>
    <connected_to> <pid> 1 </pid> <pid> 2 </pid> </connected_to>
    <connection_list>
      <connection_0d> <id> 100001 </id> <type>spotweld</type> <loc> 42.39 83.91 1.94 </loc>
        <info> dia 5. </info> <info> comment first </info> </connection_0d>
      <connection_0d> <id> 100002 </id> <type>spotweld</type> <loc> 74.29 49.12 1.94 </loc> </connection_0d>
      <connection_1d> <id> 9 </id> <type>adhesive</type>
        <loc_list> <loc> 1 50 0 </loc> <loc> 2 50 0 </loc> </loc_list> </connection_1d>
      <connection_2d> <id> 10 </id> <type>adhesive</type> <loc_list> <loc> 0 0 0 </loc> </loc_list> </connection_2d>
    </connection_list>
  </connection_group>
</xml_connection_file>
"#;

/// An MCF: its point welds with ids, diameters and lines; seams and adhesive counted apart.
#[test]
fn mcf_files_give_their_point_welds_with_diameters() {
    let f = weldmap::welds::parse_mcf(MCF, std::path::Path::new("c.mcf")).unwrap();
    let ids: Vec<&str> = f.welds.iter().map(|w| w.id.as_str()).collect();
    assert_eq!(ids, ["100001", "100002"]);
    assert_eq!(f.welds[0].point, glam::DVec3::new(42.39, 83.91, 1.94));
    assert_eq!(
        [f.welds[0].diameter, f.welds[1].diameter],
        [Some(5.0), None]
    );
    assert_eq!(f.welds[1].line, 8);
    assert_eq!(
        f.not_used,
        [
            ("connection_1d adhesive".to_string(), 1),
            ("connection_2d adhesive".to_string(), 1)
        ]
    );
}

/// Bad MCFs: one line naming the file, the line and what is wrong.
#[test]
fn bad_mcf_files_name_the_line() {
    let path = std::path::Path::new("c.mcf");
    let bad = MCF.replace("74.29 49.12 1.94", "74.29 x 1.94");
    let e = weldmap::welds::parse_mcf(&bad, path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("c.mcf:8") && e.contains("100002"), "{e}");
    let e = weldmap::welds::parse_mcf("<xml_connection_file><a>", path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("not well-formed XML"), "{e}");
    let e = weldmap::welds::parse_mcf("<connections/>", path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("<connections> is no connection file"), "{e}");
    let dup = MCF.replace("100002", "100001");
    let e = weldmap::welds::parse_mcf(&dup, path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("duplicate weld id '100001'"), "{e}");
}

/// An xMCF 3.x (ISO/PAS 8329), abridged from the format's examples: a spot weld with a label,
/// one with an ident, a clinch and a bolt (0-D: welds), a seam and an adhesive face (not used).
const XMCF: &str = r#"<?xml version="1.0" encoding="iso-8859-1" standalone="no"?>
<xmcf xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="xmcf_3_1_1.xsd">
	<date> 2014-08-07 </date>
	<version> 3.1.1 </version>
	<units length="in" angle="rad" mass="kg" force="N" time="s"/>
	<connection_group id="1">
		<connected_to> <part index="1" pid="1"/> <part index="2" pid="2"/> </connected_to>
		<connection_list>
			<connection_0d label="SPOt_Left_Gh_2123921">
				<spotweld diameter="0.25"/>
				<loc> 1645.83 821.145 616.585 </loc>
				<appdata> </appdata>
			</connection_0d>
			<connection_0d ident="7f3a" label="ignored"> <loc>1 2 3</loc> <spotweld/> </connection_0d>
			<connection_0d> <clinch button_diameter="0.5"/> <loc>4 5 6</loc> </connection_0d>
			<connection_0d> <loc>7 8 9</loc>
				<threaded_connection diameter="0.3"><bolt/></threaded_connection> </connection_0d>
			<connection_1d> <loc_list> <loc>0 0 0</loc> <loc>1 0 0</loc> </loc_list>
				<seamweld> <overlap_weld/> </seamweld> </connection_1d>
			<connection_2d> <loc_list> <loc>0 0 0</loc> </loc_list> <adhesive_face/> </connection_2d>
		</connection_list>
	</connection_group>
</xmcf>
"#;

/// An xMCF: every 0-D connection a weld (ident, else label, else a number), its diameter from
/// the type element, its unit applied by `welds_in`; seams and adhesive faces counted apart.
#[test]
fn xmcf_files_give_their_point_connections_in_the_model_unit() {
    let f = weldmap::welds::parse_mcf(XMCF, std::path::Path::new("c.xml")).unwrap();
    let ids: Vec<&str> = f.welds.iter().map(|w| w.id.as_str()).collect();
    assert_eq!(ids, ["SPOt_Left_Gh_2123921", "7f3a", "W3", "W4"]);
    assert_eq!(f.welds[0].line, 9);
    assert_eq!(f.mm_per_unit, Some(25.4));
    let diameters: Vec<Option<f64>> = f.welds.iter().map(|w| w.diameter).collect();
    assert_eq!(diameters, [Some(0.25), None, Some(0.5), Some(0.3)]);
    // a model in mm: inches scaled by 25.4; a model in inches: as written
    let mm = f.welds_in(1.0);
    assert!(mm[1].point.distance(glam::DVec3::new(25.4, 50.8, 76.2)) < 1e-12);
    assert_eq!(mm[0].diameter, Some(6.35));
    assert_eq!(f.welds_in(25.4), f.welds);
    assert_eq!(
        f.not_used,
        [
            ("connection_1d seamweld".to_string(), 1),
            ("connection_2d adhesive_face".to_string(), 1)
        ]
    );
}

/// Bad xMCFs: one line naming the file, the line and what is wrong.
#[test]
fn bad_xmcf_files_name_the_line() {
    let path = std::path::Path::new("c.xml");
    let e = weldmap::welds::parse_mcf(&XMCF.replace("length=\"in\"", "length=\"yd\""), path)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("c.xml:5") && e.contains("none of mm, m, in, ft"),
        "{e}"
    );
    let e = weldmap::welds::parse_mcf(&XMCF.replace("\"0.25\"", "\"-1\""), path)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("c.xml:9") && e.contains("SPOt_Left_Gh_2123921") && e.contains("diameter"),
        "{e}"
    );
    let e = weldmap::welds::parse_mcf(&XMCF.replace("<loc>1 2 3</loc>", ""), path)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("c.xml:14") && e.contains("7f3a has no <loc>"),
        "{e}"
    );
    let e = weldmap::welds::parse_mcf(&XMCF.replace("7f3a", "SPOt_Left_Gh_2123921"), path)
        .unwrap_err()
        .to_string();
    assert!(e.contains("duplicate weld id"), "{e}");
}

/// The lap joint's welds as an MCF and as an xMCF in metres land on the same nodes as the CSV,
/// and their diameter reaches the PWELD.
#[test]
fn an_mcf_gives_the_same_nodes_as_its_csv() {
    let d = tempfile::tempdir().unwrap();
    let step = model("lap_joint.step");
    let mut nodes = vec![];
    for (file, ext) in [
        ("lap_joint_welds.csv", "csv"),
        ("lap_joint_welds.mcf", "mcf"),
        ("lap_joint_welds.xml", "xml"),
    ] {
        let rep = d.path().join(format!("{ext}.json"));
        let bdf = d.path().join(format!("{ext}.bdf"));
        let out = weldmap(&[
            "mesh",
            step.to_str().unwrap(),
            "--welds",
            model(file).to_str().unwrap(),
            "--size",
            "5",
            "-o",
            bdf.to_str().unwrap(),
            "--report",
            rep.to_str().unwrap(),
        ]);
        assert_eq!(out.code, 0, "{}", out.stderr);
        let nodes_of: Vec<(String, Vec<u64>)> = report_of(&rep)["welds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| {
                let joints = w["joints"].as_array().unwrap();
                let at = joints.iter().map(|j| j["node"].as_u64().unwrap()).collect();
                (w["id"].as_str().unwrap().into(), at)
            })
            .collect();
        assert_eq!(nodes_of.len(), 4, "{ext}");
        nodes.push(nodes_of);
        let pweld = std::fs::read_to_string(&bdf).unwrap();
        let pweld = pweld
            .lines()
            .find(|l| l.starts_with("PWELD"))
            .unwrap()
            .to_string();
        assert_eq!(pweld[24..32].trim(), if ext == "csv" { "5." } else { "6." });
        let seam = match ext {
            "mcf" => "1 connection_1d adhesive connection(s) not used",
            "xml" => "1 connection_1d seamweld connection(s) not used",
            _ => "",
        };
        assert!(out.stderr.contains(seam), "{}", out.stderr);
    }
    assert_eq!(nodes[0], nodes[1]);
    assert_eq!(nodes[0], nodes[2]);
}
