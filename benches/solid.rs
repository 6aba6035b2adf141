//! Criterion benches of hex blocks: 3-D TFI of the interior (nodes/s) at 1M nodes, and the
//! whole `mesh_solid` of the bearing sector; and a sweep: the block with a bore at 132k
//! hexes (issue #32's bound: under 1 s on 2 cores), constrained, its three loads on the bore.
//!
//! cargo bench --bench solid

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::DVec3;
use std::hint::black_box;
use std::path::PathBuf;
use weldmap::model::Face;
use weldmap::solid::skin::BoxGrid;
use weldmap::solid::{mesh_solid, tfi};
use weldmap::{MeshOptions, Method};

/// A 100 × 100 × 100 box (1.03M nodes) whose walls are a bearing sector's: radius 30–50,
/// 120°, height 25.
fn tfi_1m(c: &mut Criterion) {
    let n = 100;
    let mut g = BoxGrid {
        counts: [n, n, n],
        ids: vec![],
    };
    g.ids = (0..g.len())
        .map(|at| {
            let (i, j, k) = (
                at % (n + 1),
                (at / (n + 1)) % (n + 1),
                at / ((n + 1) * (n + 1)),
            );
            (i == 0 || j == 0 || k == 0 || i == n || j == n || k == n).then_some(at)
        })
        .collect();
    let wall = |i: usize, j: usize, k: usize| {
        let (x, y, z) = (
            i as f64 / n as f64,
            j as f64 / n as f64,
            k as f64 / n as f64,
        );
        let (r, a) = (30.0 + 20.0 * x, 2.0944 * y);
        DVec3::new(r * a.cos(), r * a.sin(), 25.0 * z * z.sqrt())
    };
    let mut grp = c.benchmark_group("tfi3d");
    grp.sample_size(10);
    grp.throughput(Throughput::Elements(g.len() as u64));
    grp.bench_function("1M nodes", |b| {
        b.iter(|| black_box(tfi::interior(&g, &wall)))
    });
    grp.finish();
}

fn bearing(c: &mut Criterion) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/bearing_sector.step");
    let model = weldmap::step::read(&p).unwrap();
    let faces: Vec<&Face> = model.faces.iter().collect();
    let l = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/bearing_sector_loads.csv");
    let pts = weldmap::welds::read(&l).unwrap();
    let opts = MeshOptions {
        size: Some(1.0),
        method: Method::Constrained,
        ..Default::default()
    };
    let mut grp = c.benchmark_group("sweep");
    grp.sample_size(10);
    grp.bench_function("bearing size 1 constrained", |b| {
        b.iter(|| black_box(mesh_solid("solid 0", &faces, &pts, &opts, None).unwrap()))
    });
    grp.finish();
}

fn holed_block(c: &mut Criterion) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/holed_block.step");
    let model = weldmap::step::read(&p).unwrap();
    let faces: Vec<&Face> = model.faces.iter().collect();
    let l = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/holed_block_loads.csv");
    let pts = weldmap::welds::read(&l).unwrap();
    let opts = MeshOptions {
        size: Some(SWEEP_SIZE),
        method: Method::Constrained,
        ..Default::default()
    };
    let hexes = mesh_solid("solid 0", &faces, &pts, &opts, None)
        .unwrap()
        .hex
        .hexes
        .len();
    let mut grp = c.benchmark_group("sweep");
    grp.sample_size(10);
    grp.throughput(Throughput::Elements(hexes as u64));
    grp.bench_function(format!("holed block {hexes} hexes constrained"), |b| {
        b.iter(|| black_box(mesh_solid("solid 0", &faces, &pts, &opts, None).unwrap()))
    });
    grp.finish();
}

/// The block with a bore at this size is 132k hexes.
const SWEEP_SIZE: f64 = 1.55;

criterion_group!(benches, tfi_1m, bearing, holed_block);
criterion_main!(benches);
