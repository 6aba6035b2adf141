//! Every committed fuzz input, replayed through the fuzz targets' own harness on every
//! `cargo test` (`fuzz/corpus/<target>/`, minimised with `cargo fuzz cmin`), and every finding
//! as a named regression (`fuzz/regressions/<target>/`). A panic fails the test.

#[path = "../fuzz/harness.rs"]
#[allow(dead_code)]
mod harness;

use std::path::{Path, PathBuf};

fn files(dir: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz").join(dir);
    let mut out: Vec<PathBuf> = std::fs::read_dir(&root)
        .map(|d| d.filter_map(|e| Some(e.ok()?.path())).collect())
        .unwrap_or_default();
    out.sort();
    out
}

/// Every input of a corpus through `run`: no panic, and each within 2 s per MB (plus 2 s) of
/// wall time, the bound the real-file corpus holds the reader to.
fn replay(target: &str, run: fn(&[u8])) -> usize {
    let all = files(&format!("corpus/{target}"));
    for f in &all {
        let data = std::fs::read(f).unwrap();
        let t = std::time::Instant::now();
        let r = std::panic::catch_unwind(|| run(&data));
        assert!(r.is_ok(), "{target}: {} panics", f.display());
        let (dt, mb) = (t.elapsed().as_secs_f64(), data.len() as f64 / 1e6);
        assert!(
            dt <= 2.0 + 2.0 * mb,
            "{target}: {} took {dt:.1} s for {mb:.2} MB",
            f.display()
        );
    }
    all.len()
}

#[test]
fn the_step_corpus_replays_without_a_panic() {
    assert!(replay("step_faces", harness::step_faces) > 10);
}

#[test]
fn the_weld_file_corpus_replays_without_a_panic() {
    assert!(replay("weld_csv", harness::weld_csv) > 10);
}

#[test]
fn the_four_sided_face_corpus_replays_without_a_panic() {
    assert!(replay("four_sided", harness::four_sided) > 10);
}

/// Found by `step_faces`: ruststep panicked parsing an integer literal beyond i64 ("Failed to
/// parse into integer: PosOverflow"). The entity is now left out with a warning, and a panic
/// inside the parser would be an error of the file.
#[test]
fn an_integer_beyond_64_bits_in_a_step_file_is_read_past_not_a_panic() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/regressions/step_faces/integer_beyond_i64.step");
    let text = String::from_utf8_lossy(&std::fs::read(&f).unwrap()).into_owned();
    harness::step_faces(text.as_bytes());
    let r = weldmap::step::parse(&text, &f);
    match r {
        Ok(m) => assert!(
            m.warnings
                .iter()
                .any(|w| w.contains("does not fit in 64 bits")),
            "{:?}",
            m.warnings
        ),
        Err(e) => assert!(!e.to_string().contains("panic"), "{e}"),
    }
}

/// Found by `step_faces`: a mutated file on which truck-stepio's converter panics. weldmap
/// catches it: the face is reported as not converted, the run goes on.
#[test]
fn a_face_that_makes_the_step_converter_panic_is_dropped_not_fatal() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/regressions/step_faces/converter_panic.step");
    let data = std::fs::read(&f).unwrap();
    harness::step_faces(&data);
    let text = String::from_utf8_lossy(&data);
    if let Ok(m) = weldmap::step::parse(&text, &f) {
        assert!(
            m.dropped.iter().any(|d| d.reason.contains("panicked")),
            "{:?}",
            m.dropped.iter().map(|d| &d.reason).collect::<Vec<_>>()
        );
    }
}
