//! STEP conversion time on one file, the stock truck-stepio way against weldmap's reader:
//! `cargo run --release --example step_convert -- FILE.step [REPS]`. Prints medians in ms.
//! Stock: `Table::from_step`, then `to_compressed_shell` on every shell. weldmap: its own
//! table build with SURFACE_CURVE fixed to the 3D curve, then every face converted on its own,
//! in parallel (`weldmap::step::read`).

use std::time::Instant;
use truck_stepio::r#in::Table;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: step_convert FILE.step [REPS]");
        std::process::exit(2);
    };
    let reps: usize = args.get(2).and_then(|r| r.parse().ok()).unwrap_or(3);
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| {
        eprintln!("step_convert: {path}: {e}");
        std::process::exit(2)
    });
    let (mut stock_table, mut stock_shells, mut faces) = (vec![], vec![], 0);
    let (mut ours, mut ours_parse, mut ours_table, mut ours_convert) =
        (vec![], vec![], vec![], vec![]);
    let gag = gag::Gag::stderr().ok();
    for _ in 0..reps {
        let t = Instant::now();
        let table = Table::from_step(&text).expect("truck-stepio cannot read the file");
        stock_table.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        faces = 0;
        for shell in table.shell.values() {
            if let Ok(cs) = table.to_compressed_shell(shell) {
                faces += cs.faces.len();
            }
        }
        stock_shells.push(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        let m = weldmap::step::parse(&text, std::path::Path::new(path))
            .expect("weldmap cannot read it");
        ours.push(t.elapsed().as_secs_f64() * 1e3);
        ours_parse.push(m.timings_ms["parse"]);
        ours_table.push(m.timings_ms["table"]);
        ours_convert.push(m.timings_ms["convert"]);
        assert!(
            m.faces.len() >= faces,
            "weldmap converted fewer faces than truck-stepio"
        );
    }
    drop(gag);
    println!(
        "{path}: {faces} faces, {reps} reps, medians\n  truck-stepio: parse + table {:.0} ms, to_compressed_shell {:.0} ms, total {:.0} ms\n  weldmap: parse {:.0} ms, table {:.0} ms, convert {:.0} ms, total {:.0} ms",
        median(stock_table.clone()),
        median(stock_shells.clone()),
        median(stock_table.iter().zip(&stock_shells).map(|(a, b)| a + b).collect()),
        median(ours_parse),
        median(ours_table),
        median(ours_convert),
        median(ours),
    );
}
