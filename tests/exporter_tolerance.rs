//! Edges written off their surface by the exporter's own tolerance (issue #30): a face whose
//! boundary lies within ten times the file's UNCERTAINTY_MEASURE_WITH_UNIT of its surface is
//! mapped (its boundary nodes on the edges, the others on the surface, with a warning), one
//! beyond it is refused as before.

mod common;

use proptest::prelude::*;
use std::path::Path;
use weldmap::{mesh_face, sides, step, MeshOptions};

/// rounded_plate.step (a 300 × 200 plane face, z = 0) with its plane moved `lift` off the
/// edges along its normal and `uncertainty` stated.
fn lifted(lift: f64, uncertainty: f64) -> String {
    let text = std::fs::read_to_string(common::model("rounded_plate.step")).unwrap();
    let moved = text.replacen(
        "#34 = CARTESIAN_POINT('',(-4.565014155421E-15,-2.642902932086E-15,0.));",
        &format!("#34 = CARTESIAN_POINT('',(0.,0.,{lift:e}));"),
        1,
    );
    let stated = moved.replacen(
        "UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E-07)",
        &format!("UNCERTAINTY_MEASURE_WITH_UNIT(LENGTH_MEASURE({uncertainty:e})"),
        1,
    );
    assert!(moved != text && stated != moved, "the fixture changed");
    stated
}

fn options() -> MeshOptions {
    MeshOptions {
        size: Some(20.0),
        ..Default::default()
    }
}

#[test]
fn a_boundary_within_the_files_tolerance_is_meshed_on_the_surface_with_a_warning() {
    let m = step::parse(&lifted(1.0, 0.2), Path::new("lifted.step")).unwrap();
    assert_eq!(m.tolerance, Some(0.2));
    let face = &m.faces[0];
    assert_eq!(face.tolerance, 0.2);
    // the plate has no four real corners: a map of it alone takes them as given (a shell
    // would ring it with an O-grid)
    let opts = MeshOptions {
        corners: Some(vec![1, 3, 5, 7]),
        ..options()
    };
    let (mesh, report) = mesh_face(face, &[], &opts).unwrap();
    assert!(
        report
            .warnings
            .iter()
            .any(|w| w.contains("off its surface") && w.contains("the file's tolerance")),
        "{:?}",
        report.warnings
    );
    // the boundary's nodes on its edges (shared with the neighbours, as OpenCASCADE's mesher
    // keeps them), every other node on the moved plane
    let on = |z: f64| mesh.nodes.iter().filter(|p| (p.z - z).abs() < 1e-9).count();
    assert_eq!(on(0.0) + on(1.0), mesh.nodes.len());
    assert!(on(1.0) > on(0.0) && on(0.0) > 0, "{} {}", on(0.0), on(1.0));
}

#[test]
fn a_boundary_beyond_it_is_refused_naming_the_distance() {
    let m = step::parse(&lifted(1.0, 1e-7), Path::new("lifted.step")).unwrap();
    let e = mesh_face(&m.faces[0], &[], &options())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("its boundary is 1.000e0 away from its surface"),
        "{e}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// The rule over random lifts and stated tolerances: mapped exactly when the lift is
    /// within the gap tolerance (away from the edge of it).
    #[test]
    fn mapped_exactly_within_the_gap_tolerance(lift in 0.01f64..20.0, stated in 1e-6f64..2.0) {
        let m = step::parse(&lifted(lift, stated), Path::new("lifted.step")).unwrap();
        let face = &m.faces[0];
        let an = sides::analyse(face, None);
        let allowed = sides::gap_tolerance(an.size, stated);
        prop_assume!((lift - allowed).abs() > 1e-3 * allowed);
        prop_assert_eq!(an.sides.is_ok(), lift < allowed, "lift {} allowed {}", lift, allowed);
    }
}
