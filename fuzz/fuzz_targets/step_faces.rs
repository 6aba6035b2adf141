#![no_main]
//! Fuzz target `step_faces`: see `../harness.rs`.

#[path = "../harness.rs"]
mod harness;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    harness::only_escaping_panics_are_findings();
    harness::step_faces(data)
});
