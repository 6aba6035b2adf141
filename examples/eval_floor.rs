//! The evaluation floor of a mesh of one face: its surface point and normal at every node of
//! an (n+1) × (n+1) parameter grid, in parallel on all cores, nothing else (no boundary, no
//! TFI, no quality, nothing kept): `cargo run --release --example eval_floor -- FILE.step N
//! [REPS]`. Prints the median seconds; `scripts/bench_vs_gmsh.py` sets the pipeline against it.

use rayon::prelude::*;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(path), Some(n)) = (
        args.get(1),
        args.get(2).and_then(|n| n.parse::<usize>().ok()),
    ) else {
        eprintln!("usage: eval_floor FILE.step N [REPS]");
        std::process::exit(2);
    };
    let reps: usize = args.get(3).and_then(|r| r.parse().ok()).unwrap_or(3);
    let model = weldmap::step::read(std::path::Path::new(path)).unwrap_or_else(|e| {
        eprintln!("eval_floor: {e}");
        std::process::exit(2)
    });
    let face = &model.faces[0];
    let (Some((u0, u1)), Some((v0, v1))) = face.surface.bounds() else {
        eprintln!("eval_floor: {path}: face 0's surface is unbounded or periodic");
        std::process::exit(2)
    };
    let us: Vec<f64> = (0..=n)
        .map(|i| u0 + (u1 - u0) * i as f64 / n as f64)
        .collect();
    let mut times = vec![];
    let mut check = 0.0;
    for _ in 0..reps {
        let t = Instant::now();
        // one row per task, with the surface's best evaluator for a tensor grid (each
        // column's basis found once); its points and normals reduced so the work is not skipped
        let row = face.surface.grid_rows(&us);
        let sum: f64 = (0..=n)
            .into_par_iter()
            .map(|j| {
                let v = v0 + (v1 - v0) * j as f64 / n as f64;
                let (mut p, mut nrm) = (
                    vec![glam::DVec3::ZERO; n + 1],
                    vec![glam::DVec3::ZERO; n + 1],
                );
                row(v, &mut p, &mut nrm);
                p.iter().zip(&nrm).map(|(p, q)| p.x + q.z).sum::<f64>()
            })
            .sum();
        times.push(t.elapsed().as_secs_f64());
        check += sum;
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{{\"nodes\": {}, \"seconds\": {:.6}, \"check\": {:.3}}}",
        (n + 1) * (n + 1),
        times[times.len() / 2],
        check
    );
}
