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
        // the triangles' vertices and normals, which the lifted grid lines follow
        let mut surface: Vec<([f32; 3], [f32; 3])> = vec![];
        let mut lifts: Vec<glam::DVec3> = vec![];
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
                    surface = pos.iter().copied().zip(nrm.iter().copied()).collect();
                    let acc = p.get(&gltf::Semantic::Positions).unwrap();
                    assert!(
                        acc.min().is_some() && acc.max().is_some(),
                        "{name}: POSITION min/max"
                    );
                }
                gltf::mesh::Mode::Lines => {
                    lines += r.read_indices().unwrap().into_u32().count() / 2;
                    // over the surface's vertices, lifted along the normal, all by one amount
                    assert_eq!(pos.len(), surface.len(), "{name}: lines over the nodes");
                    let off = |v: usize| {
                        let (a, b) = (pos[v], surface[v].0);
                        glam::DVec3::new(
                            (a[0] - b[0]) as f64,
                            (a[1] - b[1]) as f64,
                            (a[2] - b[2]) as f64,
                        )
                    };
                    let n = |v: usize| glam::Vec3::from(surface[v].1).as_dvec3();
                    let lift = off(0).dot(n(0));
                    for v in 0..pos.len() {
                        let o = off(v);
                        assert!(
                            (o - n(v) * lift).length() < 1e-7,
                            "{name}: line vertex {v} not lifted along the normal"
                        );
                    }
                    lifts.push(n(0) * lift);
                }
                gltf::mesh::Mode::Points => points += pos.len(),
                other => panic!("{name}: unexpected mode {other:?}"),
            }
        }
        // lifted to either side, by a hundredth of an element edge (a few µm at size 5)
        assert_eq!(lifts.len(), 2, "{name}: grid lines on both sides");
        let edge = mesh.nodes[mesh.quads[0][0]].distance(mesh.nodes[mesh.quads[0][1]]) * 0.001;
        assert!((lifts[0] + lifts[1]).length() < 1e-8, "{name}: {lifts:?}");
        let l = lifts[0].length();
        assert!(
            l > 0.002 * edge && l < 0.05 * edge,
            "{name}: lift {l} for edge {edge}"
        );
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
    assert_eq!(lines, 2 * e.len(), "{name}");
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

/// The holed flange at size 5, its holed faces filled with triangles, written to `out`.
fn filled_flange(out: &std::path::Path, extra: &[&str]) {
    let step = model("twin_hole_flange.step");
    let mut args = vec![
        "mesh",
        step.to_str().unwrap(),
        "--size",
        "5",
        "--fallback",
        "tri",
    ];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["-o", out.to_str().unwrap()]);
    let run = weldmap(&args);
    assert_eq!(run.code, 0, "{}", run.stderr);
}

/// The VTU fields of a filled face's triangles, as README "VTU fields" documents them:
/// `element_nodes` 3, `distortion` their scaled Jacobian, `warp_deg` 0, `skew_deg` and `taper`
/// -1; a quad face beside it keeps 4 and its own values.
#[test]
fn vtu_triangle_fields_are_as_documented() {
    let d = tempfile::tempdir().unwrap();
    let vtu = d.path().join("f.vtu");
    filled_flange(&vtu, &[]);
    let text = std::fs::read_to_string(&vtu).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let field = |name: &str| -> Vec<f64> {
        let n = doc
            .descendants()
            .find(|n| n.attribute("Name") == Some(name))
            .unwrap_or_else(|| panic!("no {name}"));
        n.text()
            .unwrap()
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let kind = field("element_nodes");
    let (d_, sj, warp, skew, taper) = (
        field("distortion"),
        field("scaled_jacobian"),
        field("warp_deg"),
        field("skew_deg"),
        field("taper"),
    );
    let tris: Vec<usize> = (0..kind.len()).filter(|&c| kind[c] == 3.0).collect();
    let quads = kind.iter().filter(|&&k| k == 4.0).count();
    assert!(
        !tris.is_empty() && quads > 0,
        "{} triangles, {quads} quads",
        tris.len()
    );
    for c in tris {
        assert_eq!(d_[c], sj[c], "cell {c}");
        assert!(sj[c] > 0.0 && sj[c] <= 1.0);
        assert_eq!((warp[c], skew[c], taper[c]), (0.0, -1.0, -1.0), "cell {c}");
    }
    for c in (0..kind.len()).filter(|&c| kind[c] == 4.0) {
        assert!(skew[c] >= 0.0 && taper[c] >= 0.0, "cell {c}");
    }
}

/// The colour legend in docs is the one the code draws (`cargo run --example colour_legend`).
#[test]
fn the_colour_legend_in_docs_is_current() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/colour_legend.svg");
    assert_eq!(
        std::fs::read_to_string(path).unwrap(),
        weldmap::svg::legend_picture(),
        "run: cargo run --example colour_legend"
    );
}

/// `--colour-by element`: every element its own vertices and one flat colour, D's on the
/// colour map for a quad, the smallest angle's for a fill triangle; per node (the default) one
/// vertex per node. The grid lines are the same either way.
#[test]
fn glb_colours_by_element_are_flat_and_by_node_shared() {
    let d = tempfile::tempdir().unwrap();
    let rgb = |v: f64| weldmap::colour::viridis(v).map(|x| x as f32 / 255.0);
    // D from the f32 positions may round to the next of 255 steps
    let close = |a: [f32; 3], b: [f32; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1.5 / 255.0);
    for by in ["element", "node"] {
        let glb = d.path().join(format!("{by}.glb"));
        filled_flange(&glb, &["--colour-by", by]);
        let g = gltf::Gltf::from_slice(&std::fs::read(&glb).unwrap()).unwrap();
        let (doc, blob) = (g.document, g.blob.unwrap());
        let (mut quads, mut tris) = (0, 0);
        for m in doc.meshes().filter(|m| m.name() != Some("welds")) {
            let lines = m
                .primitives()
                .filter(|p| p.mode() == gltf::mesh::Mode::Lines);
            assert_eq!(lines.count(), 2, "{by}");
            let p = m
                .primitives()
                .find(|p| p.mode() == gltf::mesh::Mode::Triangles)
                .unwrap();
            let r = p.reader(|_| Some(&blob));
            let pos: Vec<[f32; 3]> = r.read_positions().unwrap().collect();
            let col: Vec<[f32; 3]> = r.read_colors(0).unwrap().into_rgb_f32().collect();
            let idx: Vec<u32> = r.read_indices().unwrap().into_u32().collect();
            let distinct: std::collections::HashSet<u32> = idx.iter().copied().collect();
            assert_eq!(distinct.len(), pos.len(), "{by}: every vertex used");
            if by == "node" {
                // shared: a structured grid has about one vertex per two triangles
                assert!(
                    pos.len() < 3 * idx.len() / 3 / 2 + 64,
                    "{by}: {} vertices",
                    pos.len()
                );
                continue;
            }
            let at = |v: u32| glam::Vec3::from(pos[v as usize]).as_dvec3() * 1000.0;
            // own vertices: a quad is (b b+1 b+2)(b b+2 b+3), a triangle (b b+1 b+2)
            let (mut k, mut vertices) = (0, 0);
            while k < idx.len() {
                let quad = k + 6 <= idx.len() && idx[k + 3] == idx[k] && idx[k + 4] == idx[k + 2];
                let vs: Vec<u32> = if quad {
                    vec![idx[k], idx[k + 1], idx[k + 2], idx[k + 5]]
                } else {
                    idx[k..k + 3].to_vec()
                };
                let base = vertices as u32;
                assert_eq!(
                    vs,
                    (base..base + vs.len() as u32).collect::<Vec<_>>(),
                    "{by}"
                );
                vertices += vs.len();
                let c: Vec<glam::DVec3> = vs.iter().map(|&v| at(v)).collect();
                let want = if quad {
                    weldmap::quality::quad_quality(&[c[0], c[1], c[2], c[3]], None).distortion
                } else {
                    let q = weldmap::quality::tri_quality(&[c[0], c[1], c[2]], None);
                    weldmap::colour::triangle_value(&q)
                };
                for &v in &vs {
                    assert!(close(col[v as usize], rgb(want)), "{by}: element at {k}");
                }
                if quad {
                    quads += 1;
                    k += 6;
                } else {
                    tris += 1;
                    k += 3;
                }
            }
            assert_eq!(vertices, pos.len(), "{by}");
        }
        if by == "element" {
            assert!(
                quads > 0 && tris > 0,
                "{by}: {quads} quads, {tris} triangles"
            );
        }
    }
}
