//! How weldmap does on random flat panels (`weldmap::panels`), by outline kind: how many mesh
//! as quads only, with at most 1 % of elements failing the default limits and no corner under
//! 30°, and why the others do not.
//!
//! `cargo run --release --example panel_stats -- [PANELS_PER_KIND] [FIRST_SEED]`

use std::collections::BTreeMap;
use weldmap::panels::{panel, Outline};
use weldmap::{mesh_shell, MeshOptions, Method};

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let n = args.first().copied().unwrap_or(50);
    let first = args.get(1).copied().unwrap_or(0);
    for outline in Outline::ALL {
        let mut good = 0;
        let mut why: BTreeMap<String, Vec<u64>> = BTreeMap::new();
        let mut failing_sum = 0.0;
        let mut meshed = 0;
        // holes, those of radius ≥ size / 2, and washers of two rings or more
        let (mut holes, mut big, mut washed) = (0, 0, 0);
        // failing elements by the layout of the block they are in, and by metric
        let mut by_layout: BTreeMap<String, (usize, usize)> = BTreeMap::new();
        let mut by_metric: BTreeMap<&'static str, usize> = BTreeMap::new();
        for seed in first..first + n {
            let p = panel(seed, Some(outline));
            holes += p.holes.len();
            big += p.holes.iter().filter(|h| h.radius >= 0.5 * p.size).count();
            let opts = MeshOptions {
                size: Some(p.size),
                method: Method::Constrained,
                ..Default::default()
            };
            let verdict = match mesh_shell(&[&p.face], &p.welds, &opts) {
                Err(e) => Err(short(&e.to_string())),
                Ok(s) => {
                    let elems = s.mesh.quads.len() + s.mesh.tris.len();
                    let failing = s.summary.failing_any as f64 / elems.max(1) as f64;
                    let min_angle = s
                        .summary
                        .metrics
                        .iter()
                        .find(|(k, _)| *k == "min_angle_deg")
                        .map_or(0.0, |(_, m)| m.min);
                    meshed += 1;
                    failing_sum += failing;
                    for r in &s.reports {
                        let e = by_layout.entry(format!("{:?}", r.layout)).or_default();
                        e.0 += r.quality.failing_any;
                        e.1 += r.quads + r.triangles;
                    }
                    for (k, m) in &s.summary.metrics {
                        *by_metric.entry(k).or_default() += m.failing;
                    }
                    washed += s
                        .reports
                        .iter()
                        .flat_map(|r| &r.washers)
                        .filter(|w| w.rings >= 2)
                        .count();
                    let rule = weldmap::mesh::invariants::short_cad_edges([&p.face], p.size);
                    let defects = weldmap::mesh::invariants::check(&s.mesh, p.size, &rule);
                    let far = s.reports.iter().flat_map(|r| &r.welds).find(|w| {
                        let reach = match w.placement {
                            weldmap::report::Placement::OnNode => 1e-9 * p.size,
                            weldmap::report::Placement::OnBoundary => 0.25 * p.size,
                            _ => 0.5 * p.size,
                        };
                        w.node_distance > reach
                    });
                    if let Some(w) = far {
                        eprintln!(
                            "seed {seed} {outline:?}: weld {} {:.3} from its node ({:?})",
                            w.id, w.node_distance, w.placement
                        );
                        Err("a weld off its node beyond the placement rule".into())
                    } else if !defects.is_empty() {
                        eprintln!("seed {seed} {outline:?}: {defects}");
                        Err("defects (duplicate, overused, inverted or short)".into())
                    } else if !s.mesh.tris.is_empty() {
                        Err("triangles".into())
                    } else if failing > 0.01 {
                        let bucket = [5.0, 20.0, 100.0]
                            .into_iter()
                            .find(|&b| 100.0 * failing <= b);
                        Err(format!(
                            "over 1 % failing (up to {} %)",
                            bucket.unwrap_or(100.0)
                        ))
                    } else if min_angle < 30.0 {
                        Err("a corner under 30°".into())
                    } else {
                        Ok(())
                    }
                }
            };
            match verdict {
                Ok(()) => good += 1,
                Err(w) => why.entry(w).or_default().push(seed),
            }
        }
        println!(
            "{outline:?}: {good}/{n} good, mean failing {:.2} % over the {meshed} meshed; \
             {washed} washers of 2+ rings for {holes} holes ({big} of radius >= size/2)",
            100.0 * failing_sum / meshed.max(1) as f64
        );
        let layouts: Vec<String> = by_layout
            .iter()
            .map(|(l, (f, e))| format!("{l} {f}/{e}"))
            .collect();
        let metrics: Vec<String> = by_metric
            .iter()
            .filter(|(_, f)| **f > 0)
            .map(|(k, f)| format!("{k} {f}"))
            .collect();
        println!(
            "    failing by layout: {}; by metric: {}",
            layouts.join(", "),
            metrics.join(", ")
        );
        for (w, seeds) in &why {
            let list: Vec<String> = seeds.iter().take(6).map(|s| s.to_string()).collect();
            println!("  {:3} {w} (seeds {})", seeds.len(), list.join(", "));
        }
    }
}

/// The message without the face's name and numbers, to group alike failures.
fn short(msg: &str) -> String {
    let msg = msg.split_once("): ").map_or(msg, |(_, m)| m);
    msg.chars()
        .map(|c| if c.is_ascii_digit() { '#' } else { c })
        .collect::<String>()
        .split("#.")
        .next()
        .unwrap_or("")
        .chars()
        .take(90)
        .collect()
}
