//! A curved panel built in code with truck-modeling and saved as its serde JSON, the way truck
//! users keep what they build; weldmap reads the JSON wherever it reads a STEP file.
//! `cargo run --release --example truck_panel -- models/truck_panel.json`
//!
//! The panel: a roof-like cylindrical patch, an arc of radius 400 over a 300 mm chord in the
//! x-z plane, swept 200 mm along y (a ruled face between the arc and its copy).

use truck_modeling::{builder, Point3, Vector3};

fn main() {
    let Some(out) = std::env::args().nth(1) else {
        eprintln!("usage: truck_panel OUT.json");
        std::process::exit(2);
    };
    let (r, half) = (400.0f64, 150.0f64);
    let rise = r - (r * r - half * half).sqrt();
    let a = builder::vertex(Point3::new(-half, 0.0, 0.0));
    let b = builder::vertex(Point3::new(half, 0.0, 0.0));
    let arc = builder::circle_arc(&a, &b, Point3::new(0.0, 0.0, rise));
    let copy = builder::translated(&arc, Vector3::new(0.0, 200.0, 0.0));
    let face = builder::homotopy(&arc, &copy);
    let file = std::fs::File::create(&out).unwrap_or_else(|e| {
        eprintln!("truck_panel: {out}: {e}");
        std::process::exit(2)
    });
    serde_json::to_writer_pretty(file, &face).expect("a face serialises");
    println!("wrote {out}");
}
