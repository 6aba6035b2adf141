//! What each fuzz target does with its bytes, shared by the targets (`fuzz_targets/`) and by
//! `tests/fuzz_corpus.rs`, which replays every committed corpus file on every `cargo test`.
//! Each must end in a result or a clean error: a panic is a finding.

use std::path::Path;
use truck_modeling::{builder, Point3};
use weldmap::model::Face;
use weldmap::welds::Weld;
use weldmap::MeshOptions;

/// weldmap catches the panics of truck-stepio's converter on purpose (the face is reported as
/// not converted); libFuzzer's panic hook would abort on those too. A fuzz target calls this
/// first: a panic that escapes the harness still aborts (libfuzzer-sys catches it and aborts).
pub fn only_escaping_panics_are_findings() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| std::panic::set_hook(Box::new(|_| {})));
}

/// STEP bytes → faces (and each face's sides, as `inspect` finds them).
pub fn step_faces(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(m) = weldmap::step::parse(&text, Path::new("fuzz.step")) {
        for f in m.faces.iter().take(8) {
            let _ = weldmap::sides::analyse(f, None);
        }
    }
}

/// Weld-file bytes → welds.
pub fn weld_csv(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let _ = weldmap::welds::parse(&text, Path::new("fuzz.csv"));
}

/// Reads numbers from the fuzzer's bytes (zeros once they run out).
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    /// A number in [0, 1) from two bytes.
    fn unit(&mut self) -> f64 {
        let (a, b) = (self.0.first().copied(), self.0.get(1).copied());
        self.0 = self.0.get(2..).unwrap_or(&[]);
        u16::from_le_bytes([a.unwrap_or(0), b.unwrap_or(0)]) as f64 / 65536.0
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// A fuzzed 4-sided planar face (corners jittered by up to half its size, so it may be
/// concave, bow-tied or degenerate) with up to 12 welds anywhere near it, meshed by every
/// method: a mesh or a clean error.
pub fn four_sided(data: &[u8]) {
    let mut b = Bytes(data);
    let (w, h) = (100.0, 70.0);
    let base = [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)];
    let c: Vec<Point3> = base
        .iter()
        .map(|&(x, y)| Point3::new(x + b.range(-50.0, 50.0), y + b.range(-35.0, 35.0), 0.0))
        .collect();
    let v: Vec<_> = c.iter().map(|&p| builder::vertex(p)).collect();
    let wire: truck_modeling::Wire = (0..4)
        .map(|k| builder::line(&v[k], &v[(k + 1) % 4]))
        .collect::<Vec<_>>()
        .into();
    let Ok(f) = builder::try_attach_plane(&[wire]) else {
        return;
    };
    let face = Face::from_truck(&f, 0);
    let n = (b.unit() * 13.0) as usize;
    let welds: Vec<Weld> = (0..n)
        .map(|k| Weld {
            id: format!("F{k}"),
            point: glam::DVec3::new(
                b.range(-60.0, 160.0),
                b.range(-45.0, 115.0),
                b.range(-2.0, 2.0),
            ),
            line: k + 2,
            diameter: None,
        })
        .collect();
    let size = b.range(2.0, 40.0);
    for method in weldmap::Method::ALL {
        let opts = MeshOptions {
            size: Some(size),
            method,
            skip_bad_welds: b.unit() < 0.5,
            max_nodes: 20_000,
            ..Default::default()
        };
        let _ = weldmap::mesh_face(&face, &welds, &opts);
    }
}
