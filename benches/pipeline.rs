//! Criterion benches: the surface-evaluation floor, TFI, inverse Coons, quality, each exporter,
//! and the whole single-face pipeline at 10k to 4M nodes.
//!
//! cargo bench --bench pipeline            (all)
//! cargo bench --bench pipeline -- floor   (one group)

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use glam::DVec2;
use std::hint::black_box;
use std::path::PathBuf;
use weldmap::coons::Coons;
use weldmap::export::{self, ExportOptions, Format};
use weldmap::model::Face;
use weldmap::sides::{analyse, Sides};
use weldmap::{mesh_face, MeshOptions, Method};

fn first_face(model: &str) -> Face {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(model);
    weldmap::step::read(&p).unwrap().faces.remove(0)
}

fn panel() -> Face {
    first_face("bspline_panel.step")
}

/// A B-spline face whose sides are not iso-lines of its surface.
fn trimmed() -> Face {
    first_face("trimmed_bspline.step")
}

fn coons(face: &Face) -> Coons {
    match analyse(face, None).sides.unwrap() {
        Sides::Four { p, q, r, s, .. } => Coons::new(p, q, r, s),
        Sides::Three { .. } => unreachable!("the panel has four sides"),
    }
}

fn opts(n: usize, method: Method) -> MeshOptions {
    MeshOptions {
        counts: Some((n, n)),
        method,
        ..Default::default()
    }
}

/// S(u,v) over the (u,v) grid of a mesh: the physical lower bound of mapping.
fn floor(c: &mut Criterion) {
    let face = panel();
    let (m, _) = mesh_face(&face, &[], &opts(316, Method::Plain)).unwrap();
    let uv = m.uv.clone();
    let mut g = c.benchmark_group("floor");
    g.throughput(Throughput::Elements(uv.len() as u64));
    g.bench_function("surface_eval_100k", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for w in &uv {
                acc += face.surface.eval(*w).x;
            }
            black_box(acc)
        })
    });
    g.bench_function("surface_normal_100k", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for w in &uv {
                acc += face.surface.normal(*w).x;
            }
            black_box(acc)
        })
    });
    // a trimmed face: its nodes' (u,v) share no rows, so each node takes both bases
    let face = trimmed();
    let (m, _) = mesh_face(&face, &[], &opts(316, Method::Plain)).unwrap();
    let uv = m.uv.clone();
    g.bench_function("trimmed_point_normal_100k", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for w in &uv {
                let (p, n) = face.surface.eval_normal(*w);
                acc += p.x + n.z;
            }
            black_box(acc)
        })
    });
    g.finish();
}

/// Node parameters evenly spaced on all four sides, n elements each way.
fn even_sides(n: usize) -> weldmap::grid::SideParams {
    let even: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    weldmap::grid::SideParams {
        p: even.clone(),
        q: even.clone(),
        r: even.clone(),
        s: even,
    }
}

fn tfi(c: &mut Criterion) {
    let face = panel();
    let co = coons(&face);
    let n = 316;
    let sp = even_sides(n);
    let mut g = c.benchmark_group("tfi");
    g.throughput(Throughput::Elements(((n + 1) * (n + 1)) as u64));
    g.bench_function("grid_100k_nodes", |b| {
        b.iter(|| {
            black_box(weldmap::grid::tfi(
                &co,
                &sp,
                face.surface.as_ref(),
                Some(&face),
            ))
        })
    });
    g.finish();
}

fn inverse(c: &mut Criterion) {
    let face = panel();
    let co = coons(&face);
    let targets: Vec<DVec2> = (0..1000)
        .map(|k| {
            let s = (k as f64 * 0.618_034) % 1.0;
            let t = (k as f64 * 0.414_214) % 1.0;
            co.eval(s, t)
        })
        .collect();
    let mut g = c.benchmark_group("inverse_coons");
    g.throughput(Throughput::Elements(targets.len() as u64));
    g.bench_function("1000_welds", |b| {
        b.iter(|| {
            for t in &targets {
                black_box(co.inverse(*t));
            }
        })
    });
    g.finish();
}

fn quality(c: &mut Criterion) {
    let face = panel();
    let (m, _) = mesh_face(&face, &[], &opts(316, Method::Plain)).unwrap();
    let mut g = c.benchmark_group("quality");
    g.throughput(Throughput::Elements(m.quads.len() as u64));
    g.bench_function("metrics_100k_quads", |b| {
        b.iter(|| black_box(m.quad_quality()))
    });
    g.finish();
}

fn exporters(c: &mut Criterion) {
    let face = panel();
    let (m, _) = mesh_face(&face, &[], &opts(316, Method::Plain)).unwrap();
    let eo = ExportOptions::default();
    let mut g = c.benchmark_group("export");
    g.sample_size(10);
    for (name, f) in [
        ("obj", Format::named("obj").unwrap()),
        ("glb", Format::named("glb").unwrap()),
        ("gltf", Format::named("gltf").unwrap()),
        ("bdf", Format::named("bdf").unwrap()),
        ("inp", Format::named("inp").unwrap()),
        ("vtu", Format::named("vtu").unwrap()),
        ("msh", Format::named("msh").unwrap()),
    ] {
        let mut probe = Vec::new();
        export::write(&m, f, &eo, &mut probe).unwrap();
        g.throughput(Throughput::Bytes(probe.len() as u64));
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut buf = Vec::with_capacity(probe.len());
                export::write(&m, f, &eo, &mut buf).unwrap();
                black_box(buf)
            })
        });
    }
    g.finish();
}

/// Constrained smoothing: one sweep over every interior node of a 1M-node grid (nodes/s), and
/// the 1M-node constrained pipeline with the panel's welds, smoothing off and on (default).
fn smooth(c: &mut Criterion) {
    let face = panel();
    let co = coons(&face);
    let n = 999;
    let sp = even_sides(n);
    let grid = weldmap::grid::tfi(&co, &sp, face.surface.as_ref(), Some(&face));
    let fixed = vec![false; grid.xyz.len()];
    let centre = grid.idx(n / 2, n / 2);
    let mut g = c.benchmark_group("smooth");
    g.sample_size(10);
    g.throughput(Throughput::Elements(((n - 1) * (n - 1)) as u64));
    g.bench_function("one_sweep_1m_nodes", |b| {
        b.iter(|| {
            let mut gr = grid.clone();
            let mut s = weldmap::smooth::Smoother {
                grid: &mut gr,
                surf: face.surface.as_ref(),
                outward: 1.0,
                fixed: &fixed,
            };
            black_box(s.smooth_near(&[centre], n, 1))
        })
    });
    let welds = weldmap::welds::read(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/bspline_panel_welds.csv"),
    )
    .unwrap();
    for sweeps in [0, MeshOptions::DEFAULT_SMOOTH] {
        let o = MeshOptions {
            smooth: sweeps,
            ..opts(n, Method::Constrained)
        };
        g.bench_with_input(
            BenchmarkId::new("pipeline_1m_welds_smooth", sweeps),
            &o,
            |b, o| b.iter(|| black_box(mesh_face(&face, &welds, o).unwrap())),
        );
    }
    g.finish();
}

/// The whole single-face pipeline (STEP face already read, no file writing), by node count.
fn pipeline(c: &mut Criterion) {
    let face = panel();
    let mut g = c.benchmark_group("pipeline");
    g.sample_size(10);
    for n in [99usize, 315, 999, 1999] {
        let nodes = (n + 1) * (n + 1);
        g.throughput(Throughput::Elements(nodes as u64));
        g.bench_with_input(BenchmarkId::new("nodes", nodes), &n, |b, &n| {
            b.iter(|| black_box(mesh_face(&face, &[], &opts(n, Method::Plain)).unwrap()))
        });
    }
    g.finish();
}

/// Sheet solids (docs/method.md, "Sheet solids"): what finding the mid-surface costs against
/// meshing it. `mid` is the whole job; `outer skin` is the shell pipeline on the skin alone with
/// the welds already at their feet there, so mid − outer skin is the recognition, the welds'
/// feet, the offset and the second quality pass together.
fn sheet(c: &mut Criterion) {
    let mut g = c.benchmark_group("sheet");
    g.sample_size(10);
    for (name, size) in [("sheet_pan", 5.0), ("sheet_hat", 5.0)] {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models");
        let model = weldmap::step::read(&dir.join(format!("{name}.step"))).unwrap();
        let welds = weldmap::welds::read(&dir.join(format!("{name}_welds.csv"))).unwrap();
        let faces: Vec<&Face> = model.faces.iter().collect();
        let sheet = weldmap::sheet::recognise(&faces).unwrap();
        let skin: Vec<&Face> = sheet.sides[0].iter().map(|&k| faces[k]).collect();
        let o = MeshOptions {
            size: Some(size),
            method: Method::Constrained,
            ..Default::default()
        };
        g.bench_function(format!("{name} recognise"), |b| {
            b.iter(|| black_box(weldmap::sheet::recognise(&faces).unwrap()))
        });
        g.bench_function(format!("{name} mid"), |b| {
            b.iter(|| black_box(weldmap::mesh_sheet(&faces, &welds, &o).unwrap()))
        });
        // the welds where mid puts them before it meshes: their feet on the outer skin
        let outer = MeshOptions {
            skin: weldmap::options::Skin::Outer,
            ..o.clone()
        };
        let feet: Vec<weldmap::welds::Weld> = weldmap::mesh_sheet(&faces, &welds, &outer)
            .unwrap()
            .mesh
            .welds
            .iter()
            .map(|w| weldmap::welds::Weld {
                id: w.id.clone(),
                point: w.position,
                line: 0,
                diameter: None,
            })
            .collect();
        assert_eq!(feet.len(), welds.len());
        g.bench_function(format!("{name} outer skin"), |b| {
            b.iter(|| black_box(weldmap::mesh_shell(&skin, &feet, &o).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, floor, tfi, inverse, quality, exporters, smooth, pipeline, sheet);
criterion_main!(benches);
