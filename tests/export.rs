//! Every writer read back by a reader nobody here wrote (tobj is in fixtures.rs; gltf here).

mod common;
use common::*;
use weldmap::export::{self, ExportOptions, Format};
use weldmap::Method;

fn written(mesh: &weldmap::QuadMesh, f: Format) -> Vec<u8> {
    let mut buf = Vec::new();
    export::write(mesh, f, &ExportOptions::default(), &mut buf).unwrap();
    buf
}

fn check_gltf(name: &str, mesh: &weldmap::QuadMesh, doc: &gltf::Document, bin: &[u8]) {
    let mut tris = 0;
    let mut points = 0;
    let mut lines = 0;
    let markers = usize::from(!mesh.welds.is_empty());
    assert_eq!(doc.nodes().count(), mesh.blocks.len() + markers, "{name}");
    for node in doc.nodes().take(mesh.blocks.len()) {
        assert_eq!(node.name(), Some(mesh.blocks[0].name.as_str()));
    }
    // the weld markers: an octahedron (8 triangles) round each weld node
    if let Some(w) = doc.meshes().find(|m| m.name() == Some("welds")) {
        let p = w.primitives().next().unwrap();
        let r = p.reader(|_| Some(bin));
        let pos: Vec<[f32; 3]> = r.read_positions().unwrap().collect();
        assert_eq!(
            r.read_indices().unwrap().into_u32().count(),
            24 * mesh.welds.len()
        );
        for (k, wn) in mesh.welds.iter().enumerate() {
            let c = pos[6 * k..6 * k + 6]
                .iter()
                .fold(glam::DVec3::ZERO, |a, q| {
                    a + glam::DVec3::new(q[0] as f64, q[1] as f64, q[2] as f64)
                })
                / 6.0;
            assert!(
                c.distance(mesh.nodes[wn.node] * 0.001) < 1e-6,
                "{name}: marker {k} off its weld"
            );
        }
    } else {
        assert_eq!(markers, 0, "{name}: no weld markers");
    }
    for m in doc.meshes().filter(|m| m.name() != Some("welds")) {
        for p in m.primitives() {
            let r = p.reader(|_| Some(bin));
            let pos: Vec<[f32; 3]> = r.read_positions().unwrap().collect();
            match p.mode() {
                gltf::mesh::Mode::Triangles => {
                    let idx: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
                    tris += idx.len() / 3;
                    let nrm: Vec<[f32; 3]> = r.read_normals().unwrap().collect();
                    assert_eq!(nrm.len(), pos.len());
                    assert!(r.read_colors(0).is_some(), "{name}: no COLOR_0");
                    // two triangles per quad, (0 1 2) and (0 2 3), over shared vertices:
                    // each corner's vertex is the mesh node, in metres, with its normal
                    for (k, q) in mesh.quads.iter().enumerate() {
                        let t = &idx[6 * k..6 * k + 6];
                        assert_eq!((t[0], t[2]), (t[3], t[4]), "{name}: quad {k} split");
                        let corners = [t[0], t[1], t[2], t[5]];
                        for c in 0..4 {
                            let (p, n) = (mesh.nodes[q[c]] * 0.001, mesh.normals[q[c]]);
                            let g = pos[corners[c] as usize];
                            let gn = nrm[corners[c] as usize];
                            assert!(
                                (p.x - g[0] as f64).abs() < 1e-6
                                    && (p.y - g[1] as f64).abs() < 1e-6
                                    && (p.z - g[2] as f64).abs() < 1e-6,
                                "{name}: quad {k}"
                            );
                            assert!(
                                (n.x - gn[0] as f64).abs() < 1e-6
                                    && (n.y - gn[1] as f64).abs() < 1e-6
                                    && (n.z - gn[2] as f64).abs() < 1e-6,
                                "{name}: normal"
                            );
                        }
                    }
                    assert_eq!(pos.len(), mesh.nodes.len(), "{name}: one vertex per node");
                    let acc = p.get(&gltf::Semantic::Positions).unwrap();
                    assert!(
                        acc.min().is_some() && acc.max().is_some(),
                        "{name}: POSITION min/max"
                    );
                }
                gltf::mesh::Mode::Lines => {
                    lines += r.read_indices().unwrap().into_u32().count() / 2
                }
                gltf::mesh::Mode::Points => points += pos.len(),
                other => panic!("{name}: unexpected mode {other:?}"),
            }
        }
    }
    assert_eq!(tris, 2 * mesh.quads.len(), "{name}");
    assert_eq!(points, mesh.welds.len(), "{name}");
    // a structured grid of m × n quads has m(n+1) + n(m+1) edges (fewer where a seam closes)
    let mut e = std::collections::HashSet::new();
    for q in &mesh.quads {
        for k in 0..4 {
            e.insert((q[k].min(q[(k + 1) % 4]), q[k].max(q[(k + 1) % 4])));
        }
    }
    assert_eq!(lines, e.len(), "{name}");
}

#[test]
fn glb_and_gltf_read_back_with_the_gltf_crate() {
    use base64::Engine;
    for name in MAPPABLE {
        let (_, m, _) = mesh(name, 5.0, Method::Constrained);
        let glb = written(&m, Format::named("glb").unwrap());
        let g = gltf::Gltf::from_slice(&glb).unwrap();
        let blob = g.blob.clone().unwrap();
        check_gltf(name, &m, &g.document, &blob);
        let text = written(&m, Format::named("gltf").unwrap());
        let g = gltf::Gltf::from_slice(&text).unwrap();
        let uri = match g.document.buffers().next().unwrap().source() {
            gltf::buffer::Source::Uri(u) => u.to_string(),
            _ => panic!("{name}: .gltf buffer not embedded"),
        };
        let b64 = uri
            .strip_prefix("data:application/octet-stream;base64,")
            .unwrap();
        let bin = base64::engine::general_purpose::STANDARD
            .decode(b64)
            .unwrap();
        check_gltf(name, &m, &g.document, &bin);
    }
}

#[test]
fn solver_decks_name_the_welds_and_the_material() {
    let (_, m, r) = mesh("semi_annulus", 5.0, Method::Constrained);
    let bdf = String::from_utf8(written(&m, Format::named("bdf").unwrap())).unwrap();
    assert!(bdf.contains("BEGIN BULK") && bdf.trim_end().ends_with("ENDDATA"));
    assert_eq!(
        bdf.lines().filter(|l| l.starts_with("GRID*")).count(),
        m.nodes.len()
    );
    assert_eq!(
        bdf.lines().filter(|l| l.starts_with("CQUAD4")).count(),
        m.quads.len()
    );
    assert!(bdf
        .lines()
        .any(|l| l.starts_with("MAT1    1       210000.")));
    // SET1 and its continuation cards, read as 8-column fields
    let mut ids = Vec::new();
    let mut in_set = false;
    for l in bdf.lines() {
        if l.starts_with("SET1") || (in_set && l.starts_with('+')) {
            let fields: Vec<String> = l
                .as_bytes()
                .chunks(8)
                .map(|c| String::from_utf8_lossy(c).trim().to_string())
                .collect();
            let skip = if l.starts_with("SET1") { 2 } else { 1 };
            ids.extend(
                fields
                    .iter()
                    .skip(skip)
                    .filter(|f| !f.is_empty() && *f != "+")
                    .map(|f| f.parse::<usize>().unwrap()),
            );
            in_set = true;
        } else {
            in_set = false;
        }
    }
    let mut expect: Vec<usize> = r.welds.iter().map(|w| w.node + 1).collect();
    expect.sort_unstable();
    assert_eq!(ids, expect);
    // every line fits 80 columns (fixed-format cards)
    assert!(bdf
        .lines()
        .filter(|l| !l.starts_with('$'))
        .all(|l| l.len() <= 80));
    let inp = String::from_utf8(written(&m, Format::named("inp").unwrap())).unwrap();
    for kw in [
        "*NODE",
        "*ELEMENT, TYPE=S4R, ELSET=FACE0_STEP17",
        "*NSET, NSET=WELDS",
        "*SHELL SECTION",
        "*MATERIAL, NAME=STEEL",
        "*ELASTIC",
        "*DENSITY",
    ] {
        assert!(inp.contains(kw), "missing {kw}");
    }
}

#[test]
fn vtu_is_wellformed_with_quality_cell_data() {
    let (_, m, _) = mesh("bspline_panel", 5.0, Method::Constrained);
    let text = String::from_utf8(written(&m, Format::named("vtu").unwrap())).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let piece = doc.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
    assert_eq!(
        piece
            .attribute("NumberOfPoints")
            .unwrap()
            .parse::<usize>()
            .unwrap(),
        m.nodes.len()
    );
    assert_eq!(
        piece
            .attribute("NumberOfCells")
            .unwrap()
            .parse::<usize>()
            .unwrap(),
        m.quads.len()
    );
    let names: Vec<&str> = doc
        .descendants()
        .filter_map(|n| n.attribute("Name"))
        .collect();
    for k in [
        "distortion",
        "scaled_jacobian",
        "aspect_ratio",
        "skew_deg",
        "warp_deg",
        "taper",
        "min_angle_deg",
        "max_angle_deg",
        "face",
        "weld",
    ] {
        assert!(names.contains(&k), "missing {k}");
    }
}
