//! Hex blocks and sweeps (the paper's Fig. 7–8; docs/method.md, "Solids", "Sweeps") on the
//! solid fixtures of scripts/make_models.py: the bearing sector with three radial loads, a
//! twisted lofted block and a block with a B-spline top; and, swept, a block with a bore, a
//! bearing ring of L section revolved 90°, a lug with two holes and a T section swept along an
//! arc. Volumes are OpenCASCADE's (models/areas.json).

mod common;

use std::collections::HashMap;
use weldmap::model::Face;
use weldmap::solid::{mesh_solid, SolidMesh};
use weldmap::{step, welds, MeshOptions, Method};

const SOLIDS: [&str; 3] = ["bearing_sector", "lofted_block", "bspline_top_block"];
/// Solids that are no hex block: one source, one target, 4-sided walls between.
const SWEPT: [&str; 4] = ["holed_block", "l_ring", "holed_bracket", "t_arc"];

fn run(name: &str, size: f64, method: Method, counts: Option<[usize; 3]>) -> SolidMesh {
    let model = step::read(&common::model(&format!("{name}.step"))).unwrap();
    let pts = welds::read(&common::model(&format!("{name}_loads.csv"))).unwrap();
    let faces: Vec<&Face> = model.faces.iter().collect();
    let opts = MeshOptions {
        size: Some(size),
        method,
        ..Default::default()
    };
    mesh_solid(name, &faces, &pts, &opts, counts).unwrap()
}

fn occ_volume(name: &str) -> f64 {
    let text = std::fs::read_to_string(common::model("areas.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v[name]["volume"].as_f64().unwrap()
}

/// The hex faces that belong to one hex only, as sorted node sets.
fn outer_faces(hexes: &[[usize; 8]]) -> Vec<[usize; 4]> {
    let mut uses: HashMap<[usize; 4], usize> = HashMap::new();
    for h in hexes {
        for f in weldmap::solid::quality::HEX_FACES {
            let mut k = f.map(|c| h[c]);
            k.sort_unstable();
            *uses.entry(k).or_default() += 1;
        }
    }
    let mut out: Vec<[usize; 4]> = uses
        .into_iter()
        .filter(|(_, n)| *n == 1)
        .map(|(k, _)| k)
        .collect();
    out.sort_unstable();
    out
}

fn check(name: &str, s: &SolidMesh, size: f64) {
    let h = &s.hex;
    let [l, m, n] = h.counts;
    assert_eq!(h.hexes.len(), l * m * n, "{name}");
    let worst = s.summary.get("scaled_jacobian").min;
    assert!(
        worst > 0.0,
        "{name}: an inverted hex (scaled Jacobian {worst})"
    );
    let vol: f64 = h
        .hexes
        .iter()
        .map(|x| common::hex_volume(&x.map(|v| h.nodes[v])))
        .sum();
    let occ = occ_volume(name);
    assert!(
        (vol - occ).abs() <= 0.01 * occ,
        "{name}: volume {vol:.1} against OpenCASCADE's {occ:.1}"
    );
    // the hex mesh's boundary is the wall meshes, node for node
    let mut skin: Vec<[usize; 4]> = h
        .skin
        .quads
        .iter()
        .map(|q| {
            let mut k = *q;
            k.sort_unstable();
            k
        })
        .collect();
    skin.sort_unstable();
    assert_eq!(
        outer_faces(&h.hexes),
        skin,
        "{name}: boundary is not the walls"
    );
    assert_eq!(h.loads.len(), 3, "{name}");
    if s.method != Method::Plain {
        for w in &h.loads {
            let d = h.nodes[w.node].distance(w.position);
            assert!(
                d <= 1e-6 * size,
                "{name}: point {} {d:.2e} off its node",
                w.id
            );
        }
    }
}

#[test]
fn every_solid_meshes_as_a_block_with_its_points_on_nodes() {
    for name in SOLIDS {
        let snap = run(name, 5.0, Method::Snap, None);
        let ours = run(name, 5.0, Method::Constrained, None);
        check(name, &snap, 5.0);
        check(name, &ours, 5.0);
        let (a, b) = (
            ours.summary.get("scaled_jacobian").min,
            snap.summary.get("scaled_jacobian").min,
        );
        assert!(
            a >= b,
            "{name}: constrained min SJ {a:.3} below snap's {b:.3}"
        );
    }
}

/// The paper's Fig. 7 vs Fig. 8: snapping the nearest wall node to each load ruins the hexes
/// round it (min SJ about 0.55; gmsh's transfinite + moved node: 0.58), the constrained walls
/// keep them (≥ 0.9), and plain TFI leaves the loads off the nodes.
#[test]
fn the_bearing_keeps_its_hexes_where_snap_ruins_them() {
    let plain = run("bearing_sector", 5.0, Method::Plain, None);
    let snap = run("bearing_sector", 5.0, Method::Snap, None);
    let ours = run("bearing_sector", 5.0, Method::Constrained, None);
    assert!(plain.point_to_node > 0.5, "{}", plain.point_to_node);
    let sj = |s: &SolidMesh| s.summary.get("scaled_jacobian").min;
    assert!(sj(&ours) >= 0.9, "constrained {}", sj(&ours));
    assert!(sj(&snap) < 0.8, "snap {}", sj(&snap));
    assert!(snap.max_snap > 0.5);
    assert_eq!(ours.point_to_node, 0.0);
}

/// `counts` fixes the hexes along each direction, longest first; the constrained points
/// may add to them.
#[test]
fn counts_fix_the_three_directions() {
    let s = run("lofted_block", 5.0, Method::Plain, Some([9, 7, 5]));
    assert_eq!(s.hex.counts, [9, 7, 5]);
    check("lofted_block", &s, 5.0);
    let c = run("bearing_sector", 5.0, Method::Constrained, Some([20, 4, 4]));
    let [l, m, n] = c.hex.counts;
    assert!(l >= 20 && m >= 4 && n >= 4, "{:?}", c.hex.counts);
    check("bearing_sector", &c, 5.0);
}

/// Every swept solid: all hexes, none inverted, the volume OpenCASCADE's, the boundary the
/// walls node for node, the loads on nodes; the constrained walls keep the hexes at least as
/// good as snapping does, and no worse than the floor of 0.5.
#[test]
fn every_swept_solid_meshes_with_its_loads_on_nodes() {
    for name in SWEPT {
        let snap = run(name, 5.0, Method::Snap, None);
        let ours = run(name, 5.0, Method::Constrained, None);
        check(name, &snap, 5.0);
        check(name, &ours, 5.0);
        let sweep = ours.hex.sweep.as_ref().expect("swept, not a block");
        assert!(sweep.layers >= 2, "{name}: {sweep:?}");
        let (a, b) = (
            ours.summary.get("scaled_jacobian").min,
            snap.summary.get("scaled_jacobian").min,
        );
        assert!(
            a >= b && a >= 0.5,
            "{name}: constrained min SJ {a:.3}, snap's {b:.3}"
        );
    }
}

/// The loads on the linking walls put a layer through each: a load's node is at the load,
/// with the source's mesh carried there, so every hex round it keeps its shape (the bore's
/// three loads of the L ring: min SJ 0.999 where snapping gives 0.04).
#[test]
fn a_load_on_a_wall_puts_a_layer_through_it() {
    let ours = run("l_ring", 5.0, Method::Constrained, None);
    let snap = run("l_ring", 5.0, Method::Snap, None);
    assert_eq!(ours.point_to_node, 0.0);
    let sj = |s: &SolidMesh| s.summary.get("scaled_jacobian").min;
    assert!(sj(&ours) > 0.99, "constrained {}", sj(&ours));
    assert!(sj(&snap) < 0.5, "snap {}", sj(&snap));
}

/// `--counts` fixes a block's three directions; a sweep has no three, and says so.
#[test]
fn counts_are_refused_for_a_sweep() {
    let model = step::read(&common::model("holed_block.step")).unwrap();
    let faces: Vec<&Face> = model.faces.iter().collect();
    let opts = MeshOptions {
        size: Some(5.0),
        ..Default::default()
    };
    let e = mesh_solid("solid 0", &faces, &[], &opts, Some([4, 4, 4])).unwrap_err();
    assert!(e.to_string().contains("swept"), "{e}");
}

#[test]
fn a_shell_that_is_no_block_is_refused_naming_it() {
    let model = step::read(&common::model("stamped_pan.step")).unwrap();
    let faces: Vec<&Face> = model.faces.iter().collect();
    let opts = MeshOptions {
        size: Some(8.0),
        ..Default::default()
    };
    let e = mesh_solid("solid 0", &faces, &[], &opts, None).unwrap_err();
    assert_eq!(e.exit_code(), 3);
    let msg = e.to_string();
    assert!(msg.contains("solid 0") && msg.contains("17 faces"), "{msg}");
}
