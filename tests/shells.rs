//! Multi-face shells (issue #7): faces that share an edge share its nodes, the mesh has no
//! crack or T-junction, every face stays a structured grid and every weld is a node.

mod common;
use common::*;
use std::collections::HashMap;
use std::path::Path;

/// A shell meshed by `weldmap::mesh_shell`: its nodes, elements with each one's face, and the
/// report's faces and quality as the JSON report has them.
struct Shell {
    v: Vec<[f64; 3]>,
    quads: Vec<[usize; 4]>,
    tris: Vec<[usize; 3]>,
    /// Face index of each quad and of each triangle.
    group: Vec<usize>,
    tri_group: Vec<usize>,
    report: serde_json::Value,
    diagonal: f64,
    welds: Vec<weldmap::welds::Weld>,
}

fn areas(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(model("areas.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).unwrap()[name].clone()
}

fn mesh_shell(name: &str, size: f64, fallback_tri: bool) -> Shell {
    mesh_shell_with(
        name,
        &model(&format!("{name}_welds.csv")),
        size,
        fallback_tri,
    )
}

/// Every face of `name`.step with the welds of `welds`, as `weldmap mesh` meshes them.
fn mesh_shell_with(name: &str, welds: &Path, size: f64, fallback_tri: bool) -> Shell {
    let opts = weldmap::MeshOptions {
        size: Some(size),
        method: weldmap::Method::Constrained,
        fallback: if fallback_tri {
            weldmap::options::Fallback::Tri
        } else {
            weldmap::options::Fallback::None
        },
        ..Default::default()
    };
    mesh_faces(name, welds, &opts, |_| true)
}

/// The faces of `name`.step that `pick` keeps, meshed by the library with `opts`.
fn mesh_faces(
    name: &str,
    welds: &Path,
    opts: &weldmap::MeshOptions,
    pick: impl Fn(usize) -> bool,
) -> Shell {
    let m = weldmap::step::read(&model(&format!("{name}.step"))).unwrap();
    let faces: Vec<&weldmap::model::Face> = m.faces.iter().filter(|f| pick(f.index)).collect();
    let weld_list = weldmap::welds::read(welds).unwrap();
    let shell = weldmap::mesh_shell(&faces, &weld_list, opts).unwrap();
    assert!(shell.failed.is_empty(), "{name}: {:?}", shell.failed);
    let mesh = &shell.mesh;
    let (mut group, mut tri_group) = (vec![0; mesh.quads.len()], vec![0; mesh.tris.len()]);
    for b in &mesh.blocks {
        group[b.quads.clone()].fill(b.face);
        tri_group[b.tris.clone()].fill(b.face);
    }
    Shell {
        v: mesh.nodes.iter().map(|p| p.to_array()).collect(),
        quads: mesh.quads.clone(),
        tris: mesh.tris.clone(),
        group,
        tri_group,
        report: serde_json::json!({
            "faces": shell.reports,
            "quality": shell.summary,
            "triangle_quality": shell.triangle_summary(),
        }),
        diagonal: areas(name)["diagonal"].as_f64().unwrap(),
        welds: weld_list,
    }
}

/// Uses of every element edge, and how many of them run from the smaller node to the larger.
fn edge_uses(s: &Shell) -> HashMap<(usize, usize), (usize, usize)> {
    let mut count = HashMap::new();
    let quads = s.quads.iter().map(|q| q.to_vec());
    for e in quads.chain(s.tris.iter().map(|t| t.to_vec())) {
        for k in 0..e.len() {
            let (a, b) = (e[k], e[(k + 1) % e.len()]);
            let c = count.entry((a.min(b), a.max(b))).or_insert((0, 0));
            c.0 += 1;
            c.1 += usize::from(a < b);
        }
    }
    count
}

fn dist(a: [f64; 3], b: glam::DVec3) -> f64 {
    glam::DVec3::from(a).distance(b)
}

/// A CAD edge: its curve and the parameters of its two vertices (a STEP edge may use only
/// part of its curve: OpenCASCADE's sewing writes whole iso-curves of the surface).
struct CadEdge {
    curve: std::sync::Arc<dyn weldmap::geom::EdgeCurve>,
    range: (f64, f64),
}

impl CadEdge {
    fn at(&self, k: f64) -> glam::DVec3 {
        self.curve
            .eval(self.range.0 + k * (self.range.1 - self.range.0))
    }

    /// Distance from p: seeded from samples, then truck's nearest-point search.
    fn distance(&self, p: glam::DVec3) -> f64 {
        let k0 = (0..=64)
            .map(|k| k as f64 / 64.0)
            .min_by(|x, y| self.at(*x).distance(p).total_cmp(&self.at(*y).distance(p)))
            .unwrap();
        let (lo, hi) = (
            self.range.0.min(self.range.1),
            self.range.0.max(self.range.1),
        );
        let t0 = self.range.0 + k0 * (self.range.1 - self.range.0);
        let t = self.curve.nearest_param(p, Some(t0)).unwrap_or(t0);
        // a closed curve (a hole's circle) is all edge, whatever period the search answers in
        let closed = self.at(0.0).distance(self.at(1.0)) < 1e-9 * (1.0 + p.length());
        let t = if closed { t } else { t.clamp(lo, hi) };
        self.curve.eval(t).distance(p).min(self.at(k0).distance(p))
    }
}

/// The CAD edges used by one face only: the shell's free boundary, from the STEP topology.
fn free_edges(step: &Path) -> Vec<CadEdge> {
    let m = weldmap::step::read(step).unwrap();
    let mut all: Vec<(usize, CadEdge)> = vec![];
    for f in &m.faces {
        for e in &f.edges {
            // the curve's own range when its ends are the vertices (truck trims circles so),
            // else the vertices' parameters on it
            let (va, vb) = (f.vertices[e.vertices.0], f.vertices[e.vertices.1]);
            let (r0, r1) = e.curve.range();
            let near =
                |t: f64, v: glam::DVec3| e.curve.eval(t).distance(v) < 1e-9 * (1.0 + v.length());
            let range = if near(r0, va) && near(r1, vb) {
                (r0, r1)
            } else if near(r0, vb) && near(r1, va) {
                (r1, r0)
            } else {
                let t = |v: glam::DVec3| e.curve.nearest_param(v, None).unwrap();
                (t(va), t(vb))
            };
            all.push((
                f.index,
                CadEdge {
                    curve: e.curve.clone(),
                    range,
                },
            ));
        }
    }
    let scale = all
        .iter()
        .map(|(_, e)| e.at(0.0).distance(e.at(1.0)))
        .fold(0.0, f64::max);
    let shared: Vec<bool> = all
        .iter()
        .map(|(f, e)| {
            all.iter()
                .any(|(g, d)| g != f && e.at(0.5).distance(d.at(0.5)) < 1e-6 * scale)
        })
        .collect();
    all.into_iter()
        .zip(shared)
        .filter(|(_, s)| !s)
        .map(|((_, e), _)| e)
        .collect()
}

/// Every check issue #7 asks of a multi-face mesh.
fn assert_conforming(name: &str, s: &Shell) {
    let tol = 1e-9 * s.diagonal;
    // no duplicate nodes
    let mut order: Vec<usize> = (0..s.v.len()).collect();
    order.sort_by(|&a, &b| s.v[a][0].total_cmp(&s.v[b][0]));
    for (i, &a) in order.iter().enumerate() {
        for &b in &order[i + 1..] {
            if s.v[b][0] - s.v[a][0] > tol {
                break;
            }
            assert!(
                dist(s.v[a], s.v[b].into()) > tol,
                "{name}: nodes {a} and {b} coincide"
            );
        }
    }
    // every mesh edge used by one or two quads; those used once lie on the free boundary
    let free = free_edges(&model(&format!("{name}.step")));
    let on_free = |p: glam::DVec3| free.iter().any(|e| e.distance(p) < 1e-6 * s.diagonal);
    let uses = edge_uses(s);
    let mut boundary = 0;
    for (&(a, b), &(n, forward)) in &uses {
        assert!(
            n == 1 || n == 2,
            "{name}: edge {a}-{b} used by {n} elements"
        );
        // the two elements on an edge run it in opposite directions: one outward side
        assert!(
            n == 1 || forward == 1,
            "{name}: the elements on edge {a}-{b} disagree about the outward side"
        );
        if n == 1 {
            boundary += 1;
            for i in [a, b] {
                assert!(
                    on_free(s.v[i].into()),
                    "{name}: edge {a}-{b} used once but node {i} at {:?} is not on the \
                     free boundary: a crack or T-junction",
                    s.v[i]
                );
            }
        }
    }
    assert!(boundary > 0);
    // every mapped face a structured grid of its report's counts
    let faces = s.report["faces"].as_array().unwrap();
    for f in faces.iter().filter(|f| f["layout"] == "map") {
        let g = f["face"].as_u64().unwrap() as usize;
        let c = f["counts"].as_array().unwrap();
        let (m, n) = (
            c[0].as_u64().unwrap() as usize,
            c[1].as_u64().unwrap() as usize,
        );
        let quads: Vec<[usize; 4]> = s
            .quads
            .iter()
            .zip(&s.group)
            .filter(|(_, &q)| q == g)
            .map(|(q, _)| *q)
            .collect();
        assert_eq!(quads.len(), m * n, "{name}: face {g}");
        let mut valence: HashMap<usize, usize> = HashMap::new();
        for q in &quads {
            for &i in q {
                *valence.entry(i).or_insert(0) += 1;
            }
        }
        let mut by = [0usize; 5];
        for v in valence.values() {
            by[*v] += 1;
        }
        assert_eq!(
            by,
            [0, 4, 2 * (m - 1) + 2 * (n - 1), 0, (m - 1) * (n - 1)],
            "{name}: face {g} is not a structured {m} x {n} grid"
        );
    }
    // every weld in the file is a node, at the weld's point; one nearer its face's boundary
    // than the edge tolerance is at the boundary node at its foot
    for w in &s.welds {
        let r = faces
            .iter()
            .flat_map(|f| f["welds"].as_array().unwrap().iter())
            .find(|r| r["id"] == w.id.as_str())
            .unwrap_or_else(|| panic!("{name}: weld {} not honoured", w.id));
        let node = r["node"].as_u64().unwrap() as usize - 1;
        let d = dist(s.v[node], w.point);
        let at_foot = r["placement"] == "on-boundary"
            && d <= 1.1 * r["edge_distance"].as_f64().unwrap_or(0.0);
        assert!(
            d < 1e-6 * s.diagonal || at_foot,
            "{name}: weld {} is {d} from its node ({})",
            w.id,
            r["placement"]
        );
    }
    // default quality limits met, and the area is OpenCASCADE's
    assert_eq!(s.report["quality"]["failing_any"], 0, "{name}");
    if !s.tris.is_empty() {
        assert_eq!(s.report["triangle_quality"]["failing_any"], 0, "{name}");
    }
    let tri_area: f64 = s
        .tris
        .iter()
        .map(|t| {
            let p = t.map(|i| glam::DVec3::from(s.v[i]));
            0.5 * ((p[1] - p[0]).cross(p[2] - p[0])).length()
        })
        .sum();
    let area: f64 = tri_area
        + s.quads
            .iter()
            .map(|q| {
                let p = q.map(|i| glam::DVec3::from(s.v[i]));
                0.5 * ((p[2] - p[0]).cross(p[3] - p[1])).length()
            })
            .sum::<f64>();
    let occ = areas(name)["area"].as_f64().unwrap();
    assert!(
        (area - occ).abs() < 0.01 * occ,
        "{name}: area {area} vs OCC {occ}"
    );
}

#[test]
fn the_hat_channel_conforms_and_its_flange_welds_run_across_every_face() {
    let s = mesh_shell("hat_channel", 5.0, false);
    assert_conforming("hat_channel", &s);
    let faces = s.report["faces"].as_array().unwrap();
    assert_eq!(faces.len(), 7);
    // the seven faces form one strip: one count along the extrusion, shared by all
    let along: Vec<u64> = faces
        .iter()
        .map(|f| {
            let c = f["counts"].as_array().unwrap();
            c[0].as_u64().unwrap()
        })
        .collect();
    assert!(along.iter().all(|&c| c == along[0]), "{along:?}");
    // each weld's grid line (x = const) runs across the strip: a node at that x on the
    // hat's top, which holds no weld of its own
    let csv = weldmap::welds::read(&model("hat_channel_welds.csv")).unwrap();
    for w in &csv {
        let hits = s
            .v
            .iter()
            .filter(|p| (p[0] - w.point.x).abs() < 1e-9 * s.diagonal && (p[2] - 45.0).abs() < 1e-9)
            .count();
        assert!(
            hits >= 2,
            "weld {}: no grid line at x = {} on the top",
            w.id,
            w.point.x
        );
    }
}

#[test]
fn the_hat_channel_conforms_at_a_size_that_puts_welds_between_grid_lines() {
    // at 7 mm the 20 mm weld pitch is not a multiple of the size: the soft points set the lines
    let s = mesh_shell("hat_channel", 7.0, false);
    assert_conforming("hat_channel", &s);
}

#[test]
fn the_2x2_patch_panel_conforms_at_its_interior_vertex() {
    for size in [6.0, 11.0] {
        let s = mesh_shell("patch_panel", size, false);
        assert_conforming("patch_panel", &s);
        // the interior vertex is one node used by four quads, one from each patch
        let m = weldmap::step::read(&model("patch_panel.step")).unwrap();
        let mut count: HashMap<[i64; 3], usize> = HashMap::new();
        for f in &m.faces {
            for v in &f.vertices {
                *count
                    .entry(v.to_array().map(|x| (x * 1e6).round() as i64))
                    .or_insert(0) += 1;
            }
        }
        let (key, _) = count
            .iter()
            .find(|(_, &c)| c == 4)
            .expect("an interior vertex");
        let p = glam::DVec3::from(key.map(|x| x as f64 * 1e-6));
        let node = (0..s.v.len())
            .find(|&i| dist(s.v[i], p) < 1e-5)
            .expect("a node at the interior vertex");
        let users: Vec<usize> = s
            .quads
            .iter()
            .zip(&s.group)
            .filter(|(q, _)| q.contains(&node))
            .map(|(_, g)| *g)
            .collect();
        let mut groups = users.clone();
        groups.sort();
        assert_eq!(
            groups,
            vec![0, 1, 2, 3],
            "size {size}: quads at the interior vertex"
        );
    }
}

#[test]
fn the_bent_flange_passes_the_same_checks() {
    let s = mesh_shell("bent_flange", 5.0, false);
    assert_conforming("bent_flange", &s);
}

#[test]
fn holed_faces_get_washers_that_conform_to_their_neighbours() {
    // the floor's hole (radius 10) and the wall's (radius 6) each get rings of quads: the
    // shell is all quads, conforming, every weld on a node, no element failing
    for size in [4.0, 5.0, 8.0] {
        let s = mesh_shell("holed_flange", size, false);
        assert_conforming("holed_flange", &s);
        assert!(s.tris.is_empty(), "size {size}: triangles");
        assert_eq!(s.report["quality"]["failing_any"], 0, "size {size}");
        let placed: usize = s.report["faces"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["weld_placements"]["on_node"].as_u64().unwrap() as usize)
            .sum();
        assert_eq!(placed, s.welds.len(), "size {size}: welds not on nodes");
        // each hole's edge has nodes on it all round: a ring of quads meets it
        for (c, r, axis) in [([50.0, 30.0, 0.0], 10.0, 2), ([0.0, 30.0, 20.0], 6.0, 0)] {
            let on: Vec<usize> = (0..s.v.len())
                .filter(|&k| {
                    let d: Vec<f64> = (0..3).map(|j| s.v[k][j] - c[j]).collect();
                    let radial = (d.iter().map(|x| x * x).sum::<f64>() - d[axis] * d[axis]).sqrt();
                    d[axis].abs() < 1e-9 && (radial - r).abs() < 1e-6 * r
                })
                .collect();
            assert!(on.len() >= 8, "size {size}: {} nodes on a hole", on.len());
        }
        for f in s.report["faces"].as_array().unwrap().iter().take(2) {
            assert_eq!(f["layout"], "washers", "size {size}");
            assert!(
                f["washers"][0]["rings"].as_u64().unwrap() >= 2,
                "size {size}"
            );
        }
    }
}

#[test]
fn holed_faces_are_filled_with_triangles_that_conform_to_their_neighbours() {
    // with --fallback none the two holed faces are left out (exit 3); with tri the shell is whole
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("m.obj");
    let r = weldmap(&[
        "mesh",
        model("twin_hole_flange.step").to_str().unwrap(),
        "--size",
        "4",
        "--fallback",
        "none",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r.code, 3, "{}", r.stderr);
    assert!(
        r.stderr.contains("face 0 (STEP #17)") && r.stderr.contains("hole"),
        "{}",
        r.stderr
    );
    for size in [4.0, 6.0] {
        let s = mesh_shell("twin_hole_flange", size, true);
        assert_conforming("twin_hole_flange", &s);
        let faces = s.report["faces"].as_array().unwrap();
        let filled: Vec<u64> = faces
            .iter()
            .filter(|f| f["triangles"].as_u64().unwrap() > 0)
            .map(|f| f["face"].as_u64().unwrap())
            .collect();
        assert_eq!(
            filled,
            vec![0, 1],
            "size {size}: the holed faces are the filled ones"
        );
        assert!(faces[2]["quads"].as_u64().unwrap() > 0);
        // the triangles meet the quads of the plain wall and each other along whole edges:
        // every element edge on the two shared lines is used twice
        let on = |x: f64, i: usize| (s.v[i][0] - x).abs() < 1e-9 && s.v[i][2].abs() < 1e-9;
        for x in [0.0, 100.0] {
            let line: Vec<_> = edge_uses(&s)
                .into_iter()
                .filter(|((a, b), _)| on(x, *a) && on(x, *b))
                .collect();
            assert!(!line.is_empty());
            assert!(
                line.iter().all(|(_, (n, _))| *n == 2),
                "size {size}: the shared line x = {x} has an edge used once"
            );
        }
        assert!(s.tri_group.iter().all(|g| *g < 2));
    }
}

#[test]
fn sides_shared_in_part_take_their_neighbours_nodes_end_to_end() {
    // the floor's x = 0 side is two walls' sides end to end, its x = 100 side one wall's with
    // free stretches either side: the floor's counts are the sums, its side nodes the walls'
    for size in [4.0, 5.0, 7.0] {
        let s = mesh_shell("t_flange", size, false);
        assert_conforming("t_flange", &s);
        let faces = s.report["faces"].as_array().unwrap();
        assert_eq!(faces.len(), 4);
        for f in faces {
            let w = f["warnings"].as_array().unwrap();
            assert!(
                w.iter()
                    .all(|w| !w.as_str().unwrap().contains("part of a side")),
                "size {size}: {w:?}"
            );
        }
        // every element edge on the two walls' bottom lines is used twice
        let on = |i: usize, x: f64, y0: f64, y1: f64| {
            (s.v[i][0] - x).abs() < 1e-9
                && s.v[i][2].abs() < 1e-9
                && s.v[i][1] >= y0 - 1e-9
                && s.v[i][1] <= y1 + 1e-9
        };
        for (x, y0, y1) in [(0.0, 0.0, 60.0), (100.0, 10.0, 45.0)] {
            let line: Vec<_> = edge_uses(&s)
                .into_iter()
                .filter(|((a, b), _)| on(*a, x, y0, y1) && on(*b, x, y0, y1))
                .collect();
            assert!(line.len() >= 3, "size {size}");
            assert!(
                line.iter().all(|(_, (n, _))| *n == 2),
                "size {size}: a crack on x = {x}"
            );
        }
    }
}

#[test]
fn a_side_with_one_neighbour_and_a_free_stretch_conforms() {
    // only the floor and the narrow wall: the floor's x = 0 side is the wall's (y 0..25) and
    // then a stretch that is nobody else's
    let opts = weldmap::MeshOptions {
        size: Some(6.0),
        method: weldmap::Method::Constrained,
        skip_bad_welds: true,
        ..Default::default()
    };
    let obj = mesh_faces("t_flange", &model("t_flange_welds.csv"), &opts, |f| f < 2);
    let warnings = obj.report["faces"].to_string();
    assert!(!warnings.contains("part of a side"), "{warnings}");
    let mut uses: HashMap<(usize, usize), usize> = HashMap::new();
    for q in &obj.quads {
        for k in 0..4 {
            let (a, b) = (q[k], q[(k + 1) % 4]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let on = |i: usize, y0: f64, y1: f64| {
        obj.v[i][0].abs() < 1e-9
            && obj.v[i][2].abs() < 1e-9
            && obj.v[i][1] >= y0 - 1e-9
            && obj.v[i][1] <= y1 + 1e-9
    };
    let shared: Vec<_> = uses
        .iter()
        .filter(|(&(a, b), _)| on(a, 0.0, 25.0) && on(b, 0.0, 25.0))
        .collect();
    assert!(
        shared.len() >= 3 && shared.iter().all(|(_, &n)| n == 2),
        "{shared:?}"
    );
    let free: Vec<_> = uses
        .iter()
        .filter(|(&(a, b), _)| on(a, 25.0, 60.0) && on(b, 25.0, 60.0))
        .collect();
    assert!(!free.is_empty() && free.iter().all(|(_, &n)| n == 1));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(24)))]
    /// Random dense welds on both faces of the bent flange: the shell plan merges soft points
    /// along chains that cross both faces; where a merge would invert an element the weld is
    /// planned solo and the shell meshed again. No inverted element, every weld a node,
    /// conforming.
    #[test]
    fn random_welds_across_a_shell_never_invert_and_stay_conforming(
        floor in proptest::collection::vec((1.0f64..99.0, 1.0f64..59.0), 0..10),
        wall in proptest::collection::vec((1.0f64..59.0, 1.0f64..39.0), 0..6),
        size in 3.0f64..9.0,
    ) {
        let d = tempfile::tempdir().unwrap();
        let w = d.path().join("w.csv");
        let mut text = String::from("id,x,y,z\n");
        for (k, (x, y)) in floor.iter().enumerate() {
            text += &format!("F{k},{x},{y},0\n");
        }
        for (k, (y, z)) in wall.iter().enumerate() {
            text += &format!("V{k},0,{y},{z}\n");
        }
        std::fs::write(&w, text).unwrap();
        // welds at least an element apart (closer ones share a node by design, with a warning)
        let pts: Vec<glam::DVec3> = weldmap::welds::read(&w).unwrap().iter().map(|w| w.point).collect();
        for (i, a) in pts.iter().enumerate() {
            for b in &pts[i + 1..] {
                proptest::prop_assume!(a.distance(*b) >= size);
            }
        }
        let s = mesh_shell_with("bent_flange", &w, size, false);
        let sj = s.report["quality"]["scaled_jacobian"]["min"].as_f64().unwrap_or(1.0);
        proptest::prop_assert!(sj > 0.0, "inverted: min scaled Jacobian {}", sj);
        // conformity and welds on nodes, without the default limits (dense welds make thin
        // elements, which the report counts)
        let mut t = s;
        t.report["quality"]["failing_any"] = 0.into();
        assert_conforming("bent_flange", &t);
    }
}

/// Regression (the CAx-IF motor, `as1_motor.step`: 39 faces lost, and 22 of
/// `bug32314_corrupted.stp`): a fill took every neighbour's node within 0.025 × size of an
/// edge's end as the end's vertex; on a hole far smaller than the size (the block's R15 bore
/// at size 1500) that was all of them, and the hole kept one node. Only the nearest node to
/// each end is the vertex's now, and both holed faces are filled.
#[test]
fn a_hole_far_below_the_size_keeps_its_neighbours_nodes() {
    let opts = weldmap::MeshOptions {
        size: Some(1500.0),
        fallback: weldmap::options::Fallback::Tri,
        ..Default::default()
    };
    let m = weldmap::step::read(&model("holed_block.step")).unwrap();
    let faces: Vec<&weldmap::model::Face> = m.faces.iter().collect();
    let shell = weldmap::mesh_shell(&faces, &[], &opts).unwrap();
    assert!(shell.failed.is_empty(), "{:?}", shell.failed);
    assert_eq!(shell.reports.iter().filter(|r| r.is_ok()).count(), 7);
}
