//! The quality report, the comparison and the picture, checked from the written files.

mod common;
use common::*;
use std::process::Command;

/// Distortion and scaled Jacobian of a quad, computed here from scratch (not with the crate):
/// corners projected on the plane normal to the diagonals' cross product, oriented by `up`.
fn independent(q: [[f64; 3]; 4], up: [f64; 3]) -> (f64, f64) {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let norm = |a: [f64; 3]| dot(a, a).sqrt();
    let mut n = cross(sub(q[2], q[0]), sub(q[3], q[1]));
    let l = norm(n);
    n = [n[0] / l, n[1] / l, n[2] / l];
    if dot(n, up) < 0.0 {
        n = [-n[0], -n[1], -n[2]];
    }
    // scaled Jacobian at the corners
    let mut sj = f64::INFINITY;
    for i in 0..4 {
        let a = sub(q[(i + 1) % 4], q[i]);
        let b = sub(q[(i + 3) % 4], q[i]);
        sj = sj.min(dot(cross(a, b), n) / (norm(a) * norm(b)));
    }
    // Jacobian determinant of the bilinear map at the Gauss points: (x_ξ × x_η)·n
    let g = 1.0 / 3f64.sqrt();
    let mut dets = vec![];
    for (xi, eta) in [(-g, -g), (g, -g), (g, g), (-g, g)] {
        let dn_dxi = [-(1.0 - eta), 1.0 - eta, 1.0 + eta, -(1.0 + eta)];
        let dn_deta = [-(1.0 - xi), -(1.0 + xi), 1.0 + xi, 1.0 - xi];
        let mut xxi = [0.0; 3];
        let mut xeta = [0.0; 3];
        for k in 0..4 {
            // project each corner onto the plane first
            let c = q[k];
            let off = dot(c, n);
            let p = [c[0] - off * n[0], c[1] - off * n[1], c[2] - off * n[2]];
            for d in 0..3 {
                xxi[d] += 0.25 * dn_dxi[k] * p[d];
                xeta[d] += 0.25 * dn_deta[k] * p[d];
            }
        }
        dets.push(dot(cross(xxi, xeta), n));
    }
    let dmin = dets.iter().cloned().fold(f64::INFINITY, f64::min);
    let dmax = dets.iter().map(|d| d.abs()).fold(0.0, f64::max);
    (dmin / dmax, sj)
}

#[test]
fn report_quality_matches_an_independent_recomputation_from_the_obj() {
    for name in MAPPABLE {
        let d = tempfile::tempdir().unwrap();
        let obj = d.path().join("m.obj");
        let rep = d.path().join("r.json");
        let step = model(&format!("{name}.step"));
        let mut args = vec![
            "mesh".to_string(),
            step.display().to_string(),
            "--size".into(),
            "5".into(),
            "-o".into(),
            obj.display().to_string(),
            "--report".into(),
            rep.display().to_string(),
        ];
        if let Some(w) = weld_file(name) {
            args.extend(["--welds".to_string(), w.display().to_string()]);
        }
        let out = Command::new(bin()).args(&args).output().unwrap();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let o = read_obj(&obj);
        let (mut dmin, mut sjmin) = (f64::INFINITY, f64::INFINITY);
        for f in &o.f {
            let up = f.iter().fold([0.0; 3], |a, &i| {
                [a[0] + o.vn[i][0], a[1] + o.vn[i][1], a[2] + o.vn[i][2]]
            });
            let (dd, sj) = independent(f.map(|i| o.v[i]), up);
            dmin = dmin.min(dd);
            sjmin = sjmin.min(sj);
        }
        let v = report_of(&rep);
        let q = &v["faces"][0]["quality"];
        for key in [
            "distortion",
            "scaled_jacobian",
            "aspect_ratio",
            "skew_deg",
            "warp_deg",
            "taper",
            "min_angle_deg",
            "max_angle_deg",
        ] {
            for field in ["min", "mean", "max", "failing"] {
                assert!(
                    q[key][field].is_number(),
                    "{name}: quality.{key}.{field} missing"
                );
            }
            assert!(
                q[key]["p5"].is_number() || q[key]["p95"].is_number(),
                "{name}: {key} percentile"
            );
        }
        assert!(q["skew_deg"]["p95"].is_number() && q["distortion"]["p5"].is_number());
        let rd = q["distortion"]["min"].as_f64().unwrap();
        let rs = q["scaled_jacobian"]["min"].as_f64().unwrap();
        assert!(
            (rd - dmin).abs() < 1e-9,
            "{name}: report min D {rd} vs OBJ {dmin}"
        );
        assert!(
            (rs - sjmin).abs() < 1e-9,
            "{name}: report min SJ {rs} vs OBJ {sjmin}"
        );
        assert!(
            v["quality"]["distortion"]["min"].is_number(),
            "{name}: file-level summary"
        );
    }
}

#[test]
fn compare_and_svg_on_the_semi_annulus() {
    let d = tempfile::tempdir().unwrap();
    let obj = d.path().join("m.obj");
    let rep = d.path().join("r.json");
    let svg = d.path().join("m.svg");
    let out = Command::new(bin())
        .args([
            "mesh",
            model("semi_annulus.step").to_str().unwrap(),
            "--welds",
            model("semi_annulus_welds.csv").to_str().unwrap(),
            "--size",
            "5",
            "--compare",
            "-o",
            obj.to_str().unwrap(),
            "--report",
            rep.to_str().unwrap(),
            "--svg",
            svg.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("plain") && stdout.contains("snap") && stdout.contains("constrained"),
        "{stdout}"
    );
    let v = report_of(&rep);
    let runs = v["compare"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    let min_d = |k: usize| runs[k]["quality"]["distortion"]["min"].as_f64().unwrap();
    assert_eq!(runs[2]["method"], "constrained");
    assert_eq!(runs[3]["method"], "constrained+smooth");
    assert!(
        min_d(2) > min_d(1),
        "constrained {} vs snap {}",
        min_d(2),
        min_d(1)
    );
    assert!(min_d(3) >= min_d(2), "smoothing lowered min D");
    // the picture: well-formed XML, one filled polygon per quad, one marker per weld
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let count = |class: &str| {
        doc.descendants()
            .filter(|n| n.attribute("class") == Some(class))
            .count()
    };
    let quads: usize = runs
        .iter()
        .map(|r| r["quads"].as_u64().unwrap() as usize)
        .sum();
    assert_eq!(count("quad"), quads);
    assert!(doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("quad"))
        .all(|n| n.attribute("fill").is_some_and(|f| f.starts_with('#'))));
    let welds: usize = runs
        .iter()
        .map(|r| r["faces"][0]["welds"].as_array().unwrap().len())
        .sum();
    assert_eq!(
        welds, 18,
        "snap, constrained and constrained+smooth each honour 6"
    );
    assert_eq!(count("weld"), welds);
}
