//! Per-element quality in 3D (design.md, "Element quality") and summaries.

use crate::mesh::QuadMesh;
use glam::{DVec2, DVec3};
use serde::Serialize;

/// Quality of one quad.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct QuadQuality {
    /// Paper eqn 22: min/max det J at the 2×2 Gauss points in the mean plane; < 0 = inverted.
    pub distortion: f64,
    /// min over the corners of (e1 × e2)·n / (|e1||e2|).
    pub scaled_jacobian: f64,
    pub aspect_ratio: f64,
    pub skew_deg: f64,
    pub warp_deg: f64,
    pub taper: f64,
    pub min_angle_deg: f64,
    pub max_angle_deg: f64,
}

/// Unit normal of the quad's mean plane (diagonal cross product), turned to agree with
/// `reference` when given.
pub fn mean_normal(q: &[DVec3; 4], reference: Option<DVec3>) -> DVec3 {
    let n = (q[2] - q[0]).cross(q[3] - q[1]);
    let n = if n.length() > 0.0 {
        n.normalize()
    } else {
        DVec3::Z
    };
    match reference {
        Some(r) if n.dot(r) < 0.0 => -n,
        _ => n,
    }
}

/// All metrics of one quad; `reference` is the outward surface normal there (orientation).
pub fn quad_quality(q: &[DVec3; 4], reference: Option<DVec3>) -> QuadQuality {
    let n = mean_normal(q, reference);
    let c = (q[0] + q[1] + q[2] + q[3]) * 0.25;
    let e1 = {
        let d = q[1] - q[0] + (q[2] - q[3]);
        let d = d - n * d.dot(n);
        if d.length() > 0.0 {
            d.normalize()
        } else {
            n.any_orthonormal_vector()
        }
    };
    let e2 = n.cross(e1);
    let p: [DVec2; 4] = q.map(|x| DVec2::new((x - c).dot(e1), (x - c).dot(e2)));

    // distortion: det J of the bilinear map at the Gauss points
    let g = 1.0 / 3f64.sqrt();
    let mut dets = [0.0; 4];
    for (k, &(xi, eta)) in [(-g, -g), (g, -g), (g, g), (-g, g)].iter().enumerate() {
        let dxi = 0.25
            * (-(1.0 - eta) * p[0] + (1.0 - eta) * p[1] + (1.0 + eta) * p[2] - (1.0 + eta) * p[3]);
        let deta =
            0.25 * (-(1.0 - xi) * p[0] - (1.0 + xi) * p[1] + (1.0 + xi) * p[2] + (1.0 - xi) * p[3]);
        dets[k] = dxi.x * deta.y - dxi.y * deta.x;
    }
    let dmin = dets.iter().copied().fold(f64::INFINITY, f64::min);
    let dmax = dets.iter().map(|d| d.abs()).fold(0.0, f64::max);
    let distortion = if dmax > 0.0 { dmin / dmax } else { 0.0 };

    // corners: scaled Jacobian and angles
    let mut sj = f64::INFINITY;
    let (mut amin, mut amax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut edge_len = [0.0; 4];
    for i in 0..4 {
        let a = q[(i + 1) % 4] - q[i];
        let b = q[(i + 3) % 4] - q[i];
        edge_len[i] = a.length();
        let (la, lb) = (a.length(), b.length());
        let s = if la > 0.0 && lb > 0.0 {
            a.cross(b).dot(n) / (la * lb)
        } else {
            0.0
        };
        sj = sj.min(s);
        let ang = a.cross(b).dot(n).atan2(a.dot(b)).to_degrees();
        let ang = if ang < 0.0 { ang + 360.0 } else { ang };
        amin = amin.min(ang);
        amax = amax.max(ang);
    }
    let lmin = edge_len.iter().copied().fold(f64::INFINITY, f64::min);
    let lmax = edge_len.iter().copied().fold(0.0, f64::max);
    let aspect_ratio = if lmin > 0.0 {
        lmax / lmin
    } else {
        f64::INFINITY
    };

    // skew: 90° − the smaller angle between the lines joining opposite edge mid-points
    let m1 = (q[1] + q[2]) * 0.5 - (q[0] + q[3]) * 0.5;
    let m2 = (q[2] + q[3]) * 0.5 - (q[0] + q[1]) * 0.5;
    let skew_deg = if m1.length() > 0.0 && m2.length() > 0.0 {
        let cosang = (m1.dot(m2) / (m1.length() * m2.length())).abs().min(1.0);
        90.0 - cosang.acos().to_degrees()
    } else {
        90.0
    };

    // warp: angle between the two triangles' normals, worst of both diagonal splits
    let tri_angle = |a: DVec3, b: DVec3, c: DVec3, d: DVec3| {
        let n1 = (b - a).cross(c - a);
        let n2 = (c - a).cross(d - a);
        if n1.length() > 0.0 && n2.length() > 0.0 {
            (n1.dot(n2) / (n1.length() * n2.length()))
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees()
        } else {
            0.0
        }
    };
    let warp_deg = tri_angle(q[0], q[1], q[2], q[3]).max(tri_angle(q[1], q[2], q[3], q[0]));

    // taper: corner triangle areas against their mean
    let areas: [f64; 4] = std::array::from_fn(|i| {
        let a = q[(i + 1) % 4] - q[i];
        let b = q[(i + 3) % 4] - q[i];
        0.5 * a.cross(b).dot(n)
    });
    let mean_a = areas.iter().sum::<f64>() / 4.0;
    let taper = if mean_a.abs() > 0.0 {
        areas
            .iter()
            .map(|a| (a / mean_a - 1.0).abs())
            .fold(0.0, f64::max)
    } else {
        f64::INFINITY
    };
    QuadQuality {
        distortion,
        scaled_jacobian: sj,
        aspect_ratio,
        skew_deg,
        warp_deg,
        taper,
        min_angle_deg: amin,
        max_angle_deg: amax,
    }
}

/// Quality of every quad of a mesh, oriented by the mesh's outward normals (in parallel).
pub fn mesh_quality(mesh: &QuadMesh) -> Vec<QuadQuality> {
    use rayon::prelude::*;
    (0..mesh.quads.len())
        .into_par_iter()
        .with_min_len(1024)
        .map(|k| {
            let q = mesh.quad_points(k);
            let r = mesh.quads[k]
                .iter()
                .map(|&i| mesh.normals.get(i).copied().unwrap_or(DVec3::ZERO))
                .sum::<DVec3>();
            quad_quality(&q, (r.length() > 0.0).then_some(r))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(pts: [(f64, f64, f64); 4]) -> [DVec3; 4] {
        pts.map(|(x, y, z)| DVec3::new(x, y, z))
    }

    #[test]
    fn unit_square() {
        let q = quad([(0., 0., 0.), (1., 0., 0.), (1., 1., 0.), (0., 1., 0.)]);
        let m = quad_quality(&q, Some(DVec3::Z));
        assert!((m.distortion - 1.0).abs() < 1e-12);
        assert!((m.scaled_jacobian - 1.0).abs() < 1e-12);
        assert!(m.skew_deg.abs() < 1e-12);
        assert!(m.warp_deg.abs() < 1e-12);
        assert!(m.taper.abs() < 1e-12);
        assert!((m.aspect_ratio - 1.0).abs() < 1e-12);
        assert!((m.min_angle_deg - 90.0).abs() < 1e-12 && (m.max_angle_deg - 90.0).abs() < 1e-12);
    }

    #[test]
    fn rectangle_two_to_one() {
        let q = quad([(0., 0., 0.), (2., 0., 0.), (2., 1., 0.), (0., 1., 0.)]);
        let m = quad_quality(&q, Some(DVec3::Z));
        assert!((m.distortion - 1.0).abs() < 1e-12);
        assert!((m.aspect_ratio - 2.0).abs() < 1e-12);
        assert!(m.skew_deg.abs() < 1e-12);
    }

    #[test]
    fn parallelogram_45_degrees() {
        let q = quad([(0., 0., 0.), (1., 0., 0.), (2., 1., 0.), (1., 1., 0.)]);
        let m = quad_quality(&q, Some(DVec3::Z));
        // constant Jacobian: D = 1; corner sines are sin 45°
        assert!((m.distortion - 1.0).abs() < 1e-12);
        assert!((m.scaled_jacobian - 0.5f64.sqrt()).abs() < 1e-12);
        assert!((m.min_angle_deg - 45.0).abs() < 1e-9);
        assert!((m.max_angle_deg - 135.0).abs() < 1e-9);
        assert!(m.taper.abs() < 1e-12);
        // mid-point lines: (1.5, 0.5) − (0.5, 0.5) = (1, 0) and (1.5, 1) − (0.5, 0) = (1, 1): 45°
        assert!((m.skew_deg - 45.0).abs() < 1e-9);
    }

    #[test]
    fn trapezoid() {
        // bottom 2, top 1: corner areas 1, 0.5, 0.5, 1 (×½) → mean 0.375, taper = |0.5/0.375 − 1|
        let q = quad([(0., 0., 0.), (2., 0., 0.), (1.5, 1., 0.), (0.5, 1., 0.)]);
        let m = quad_quality(&q, Some(DVec3::Z));
        assert!((m.taper - (0.5 / 0.375 - 1.0)).abs() < 1e-12);
        // bilinear map: x_ξ = (3 − η)/4, y_η = 1/2, so det J = (3 − η)/8
        let g = 1.0 / 3f64.sqrt();
        assert!((m.distortion - (3.0 - g) / (3.0 + g)).abs() < 1e-12);
        assert!(m.warp_deg.abs() < 1e-12);
    }

    #[test]
    fn warped_quad() {
        let q = quad([(0., 0., 0.), (1., 0., 0.), (1., 1., 0.2), (0., 1., 0.)]);
        let m = quad_quality(&q, Some(DVec3::Z));
        // split 0-2: normals (0,-0.2,1) and (-0.2,0,1)·… angle = acos(1/1.04)
        let expect = (1.0f64 / 1.04).acos().to_degrees();
        let split2 = {
            let n1 = DVec3::new(1., 0., 0.).cross(DVec3::new(1., 1., 0.2));
            let n2 = DVec3::new(1., 1., 0.2).cross(DVec3::new(0., 1., 0.));
            (n1.dot(n2) / (n1.length() * n2.length()))
                .acos()
                .to_degrees()
        };
        assert!((split2 - expect).abs() < 1e-9);
        assert!(m.warp_deg >= expect - 1e-9);
        assert!(m.warp_deg > 5.0);
    }

    #[test]
    fn inverted_quads_are_negative() {
        // reflected (clockwise seen from the reference normal)
        let q = quad([(0., 0., 0.), (0., 1., 0.), (1., 1., 0.), (1., 0., 0.)]);
        let m = quad_quality(&q, Some(DVec3::Z));
        assert!(m.distortion < 0.0 && m.scaled_jacobian < 0.0);
        assert!((m.distortion + 1.0).abs() < 1e-12);
        // bow-tie
        let q = quad([(0., 0., 0.), (1., 1., 0.), (1., 0., 0.), (0., 1., 0.)]);
        let m = quad_quality(&q, Some(DVec3::Z));
        assert!(m.distortion < 0.0 && m.scaled_jacobian < 0.0);
    }
}

/// A metric's report key and how to read it off a quad.
pub type Metric = (&'static str, fn(&QuadQuality) -> f64);

/// Every metric, in report order (the keys of the report's `quality` object).
pub const METRICS: [Metric; 8] = [
    ("distortion", |m| m.distortion),
    ("scaled_jacobian", |m| m.scaled_jacobian),
    ("aspect_ratio", |m| m.aspect_ratio),
    ("skew_deg", |m| m.skew_deg),
    ("warp_deg", |m| m.warp_deg),
    ("taper", |m| m.taper),
    ("min_angle_deg", |m| m.min_angle_deg),
    ("max_angle_deg", |m| m.max_angle_deg),
];

/// Acceptance limits for each metric (design.md defaults); a TOML file may set any of them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Limits {
    pub min_distortion: f64,
    pub min_scaled_jacobian: f64,
    pub max_aspect: f64,
    pub max_skew: f64,
    pub max_warp: f64,
    pub max_taper: f64,
    pub min_angle: f64,
    pub max_angle: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            min_distortion: 0.7,
            min_scaled_jacobian: 0.5,
            max_aspect: 5.0,
            max_skew: 45.0,
            max_warp: 15.0,
            max_taper: 0.5,
            min_angle: 45.0,
            max_angle: 135.0,
        }
    }
}

impl Limits {
    /// true when the quad meets every limit.
    pub fn passes(&self, q: &QuadQuality) -> bool {
        q.distortion >= self.min_distortion
            && q.scaled_jacobian >= self.min_scaled_jacobian
            && q.aspect_ratio <= self.max_aspect
            && q.skew_deg <= self.max_skew
            && q.warp_deg <= self.max_warp
            && q.taper <= self.max_taper
            && q.min_angle_deg >= self.min_angle
            && q.max_angle_deg <= self.max_angle
    }
}

/// Summary of one metric: min, mean, max, the percentile at the worse end, elements failing.
/// Serialised as `{min, mean, max, p5 | p95, failing}`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MetricSummary {
    pub min: f64,
    pub mean: f64,
    pub max: f64,
    /// 5th percentile where small is bad, 95th where big is bad.
    pub percentile: f64,
    /// Which percentile `percentile` is: 5 or 95.
    pub percentile_rank: u8,
    pub failing: usize,
}

/// Summaries of every metric over a set of quads.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct QualitySummary {
    pub elements: usize,
    /// Elements failing at least one limit.
    pub failing_any: usize,
    pub distortion: MetricSummary,
    pub scaled_jacobian: MetricSummary,
    pub aspect_ratio: MetricSummary,
    pub skew_deg: MetricSummary,
    pub warp_deg: MetricSummary,
    pub taper: MetricSummary,
    pub min_angle_deg: MetricSummary,
    pub max_angle_deg: MetricSummary,
}

impl Serialize for MetricSummary {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("MetricSummary", 5)?;
        st.serialize_field("min", &self.min)?;
        st.serialize_field("mean", &self.mean)?;
        st.serialize_field("max", &self.max)?;
        let key = if self.percentile_rank == 95 {
            "p95"
        } else {
            "p5"
        };
        st.serialize_field(key, &self.percentile)?;
        st.serialize_field("failing", &self.failing)?;
        st.end()
    }
}

/// The per-quad quality the pipeline stored in the mesh, or computed now if it has none.
pub fn cached(mesh: &QuadMesh) -> std::borrow::Cow<'_, [QuadQuality]> {
    if mesh.quality.len() == mesh.quads.len() {
        std::borrow::Cow::Borrowed(&mesh.quality)
    } else {
        std::borrow::Cow::Owned(mesh_quality(mesh))
    }
}

fn summarise(values: Vec<f64>, big_is_bad: bool, fails: impl Fn(f64) -> bool) -> MetricSummary {
    if values.is_empty() {
        return MetricSummary::default();
    }
    let failing = values.iter().filter(|&&v| fails(v)).count();
    let n = values.len();
    let min = values.iter().copied().fold(f64::INFINITY, f64::min);
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mean = values.iter().sum::<f64>() / n as f64;
    // the percentile by selection, not a full sort
    let rank = if big_is_bad { 0.95 } else { 0.05 };
    let k = ((rank * (n - 1) as f64).round() as usize).min(n - 1);
    let mut v = values;
    let (_, pct, _) = v.select_nth_unstable_by(k, f64::total_cmp);
    MetricSummary {
        min,
        mean,
        max,
        percentile: *pct,
        percentile_rank: if big_is_bad { 95 } else { 5 },
        failing,
    }
}

/// Summarise the quality of `quads` against `limits`.
pub fn summary(quads: &[QuadQuality], limits: &Limits) -> QualitySummary {
    let col = |f: fn(&QuadQuality) -> f64| quads.iter().map(f).collect::<Vec<_>>();
    let l = *limits;
    QualitySummary {
        elements: quads.len(),
        failing_any: quads.iter().filter(|q| !l.passes(q)).count(),
        distortion: summarise(col(|q| q.distortion), false, |v| v < l.min_distortion),
        scaled_jacobian: summarise(col(|q| q.scaled_jacobian), false, |v| {
            v < l.min_scaled_jacobian
        }),
        aspect_ratio: summarise(col(|q| q.aspect_ratio), true, |v| v > l.max_aspect),
        skew_deg: summarise(col(|q| q.skew_deg), true, |v| v > l.max_skew),
        warp_deg: summarise(col(|q| q.warp_deg), true, |v| v > l.max_warp),
        taper: summarise(col(|q| q.taper), true, |v| v > l.max_taper),
        min_angle_deg: summarise(col(|q| q.min_angle_deg), false, |v| v < l.min_angle),
        max_angle_deg: summarise(col(|q| q.max_angle_deg), true, |v| v > l.max_angle),
    }
}

impl QualitySummary {
    /// The rows of a compact table: name, summary.
    pub fn rows(&self) -> [(&'static str, &MetricSummary); 8] {
        [
            ("distortion", &self.distortion),
            ("scaled_jacobian", &self.scaled_jacobian),
            ("aspect_ratio", &self.aspect_ratio),
            ("skew_deg", &self.skew_deg),
            ("warp_deg", &self.warp_deg),
            ("taper", &self.taper),
            ("min_angle_deg", &self.min_angle_deg),
            ("max_angle_deg", &self.max_angle_deg),
        ]
    }

    /// A compact text table.
    pub fn table(&self) -> String {
        metric_table(
            "metric",
            &self.rows(),
            format!(
                "{} elements, {} failing at least one limit",
                self.elements, self.failing_any
            ),
        )
    }
}

/// Rows of min, mean, max, percentile and failing count under a header, then `last`.
fn metric_table(head: &str, rows: &[(&str, &MetricSummary)], last: String) -> String {
    let mut s = format!(
        "  {:<16} {:>10} {:>10} {:>10} {:>10} {:>8}\n",
        head, "min", "mean", "max", "p5/p95", "failing"
    );
    for (name, m) in rows {
        s += &format!(
            "  {:<16} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>8}\n",
            name, m.min, m.mean, m.max, m.percentile, m.failing
        );
    }
    s + "  " + &last + "\n"
}

/// Quality of a triangle of a filled face (`--fallback tri`), by Verdict's definitions: each is
/// 1 (or 60°) for an equilateral triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriQuality {
    /// Smallest corner `(a × b)·n / (|a| |b|)`, times 2/√3; negative when inverted.
    pub scaled_jacobian: f64,
    /// Longest edge × perimeter / (4√3 × area).
    pub aspect_ratio: f64,
    pub min_angle_deg: f64,
    pub max_angle_deg: f64,
}

/// Quality of triangle `t`; `reference` says which side is outward (its own normal when None).
pub fn tri_quality(t: &[DVec3; 3], reference: Option<DVec3>) -> TriQuality {
    // the triangle's own normal, turned to the reference's side (which only gives the sign:
    // a node on an edge shared with another face may carry that face's normal)
    let own = (t[1] - t[0]).cross(t[2] - t[0]);
    let n = match reference {
        Some(r) if own.dot(r) < 0.0 => -own.normalize_or_zero(),
        _ => own.normalize_or_zero(),
    };
    let mut sj = f64::INFINITY;
    let (mut amin, mut amax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut lens = [0.0; 3];
    for i in 0..3 {
        let a = t[(i + 1) % 3] - t[i];
        let b = t[(i + 2) % 3] - t[i];
        lens[i] = a.length();
        let (la, lb) = (a.length(), b.length());
        let s = if la > 0.0 && lb > 0.0 {
            a.cross(b).dot(n) / (la * lb) * 2.0 / 3f64.sqrt()
        } else {
            0.0
        };
        sj = sj.min(s);
        let ang = a.cross(b).length().atan2(a.dot(b)).to_degrees();
        amin = amin.min(ang);
        amax = amax.max(ang);
    }
    let area = 0.5 * own.dot(n);
    let lmax = lens.iter().copied().fold(0.0, f64::max);
    let aspect_ratio = if area > 0.0 {
        lmax * lens.iter().sum::<f64>() / (4.0 * 3f64.sqrt() * area)
    } else {
        f64::INFINITY
    };
    TriQuality {
        scaled_jacobian: sj,
        aspect_ratio,
        min_angle_deg: amin,
        max_angle_deg: amax,
    }
}

/// Quality of every triangle of a mesh, oriented by the mesh's outward normals.
pub fn mesh_tri_quality(mesh: &QuadMesh) -> Vec<TriQuality> {
    mesh.tris
        .iter()
        .map(|t| {
            let up = t.iter().map(|&i| mesh.normals[i]).sum::<DVec3>();
            tri_quality(&t.map(|i| mesh.nodes[i]), Some(up))
        })
        .collect()
}

/// Limits for triangles (fixed; triangles only fill faces that cannot be mapped).
pub const TRI_LIMITS: TriLimits = TriLimits {
    min_scaled_jacobian: 0.4,
    max_aspect: 3.0,
    min_angle: 20.0,
    max_angle: 130.0,
};

/// Acceptance limits for triangles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TriLimits {
    pub min_scaled_jacobian: f64,
    pub max_aspect: f64,
    pub min_angle: f64,
    pub max_angle: f64,
}

impl TriLimits {
    pub fn passes(&self, t: &TriQuality) -> bool {
        t.scaled_jacobian >= self.min_scaled_jacobian
            && t.aspect_ratio <= self.max_aspect
            && t.min_angle_deg >= self.min_angle
            && t.max_angle_deg <= self.max_angle
    }
}

/// Summaries of the triangle metrics, as in the report's `triangle_quality`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TriSummary {
    pub elements: usize,
    pub failing_any: usize,
    pub scaled_jacobian: MetricSummary,
    pub aspect_ratio: MetricSummary,
    pub min_angle_deg: MetricSummary,
    pub max_angle_deg: MetricSummary,
}

/// Summarise triangles against [`TRI_LIMITS`].
pub fn tri_summary(tris: &[TriQuality]) -> TriSummary {
    let col = |f: fn(&TriQuality) -> f64| tris.iter().map(f).collect::<Vec<_>>();
    let l = TRI_LIMITS;
    TriSummary {
        elements: tris.len(),
        failing_any: tris.iter().filter(|t| !l.passes(t)).count(),
        scaled_jacobian: summarise(col(|t| t.scaled_jacobian), false, |v| {
            v < l.min_scaled_jacobian
        }),
        aspect_ratio: summarise(col(|t| t.aspect_ratio), true, |v| v > l.max_aspect),
        min_angle_deg: summarise(col(|t| t.min_angle_deg), false, |v| v < l.min_angle),
        max_angle_deg: summarise(col(|t| t.max_angle_deg), true, |v| v > l.max_angle),
    }
}

impl TriSummary {
    /// A compact text table, as [`QualitySummary::table`].
    pub fn table(&self) -> String {
        metric_table(
            "triangle metric",
            &[
                ("scaled_jacobian", &self.scaled_jacobian),
                ("aspect_ratio", &self.aspect_ratio),
                ("min_angle_deg", &self.min_angle_deg),
                ("max_angle_deg", &self.max_angle_deg),
            ],
            format!(
                "{} triangles, {} failing at least one triangle limit",
                self.elements, self.failing_any
            ),
        )
    }
}

#[cfg(test)]
mod tri_tests {
    use super::*;

    #[test]
    fn equilateral_is_one_and_a_sliver_is_poor() {
        let h = 3f64.sqrt() / 2.0;
        let t = [DVec3::ZERO, DVec3::X, DVec3::new(0.5, h, 0.0)];
        let q = tri_quality(&t, Some(DVec3::Z));
        assert!((q.scaled_jacobian - 1.0).abs() < 1e-12);
        assert!((q.aspect_ratio - 1.0).abs() < 1e-12);
        assert!((q.min_angle_deg - 60.0).abs() < 1e-9 && (q.max_angle_deg - 60.0).abs() < 1e-9);
        // right isosceles: corners 90, 45, 45; sj = sin 45° × 2/√3; aspect by hand
        let t = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let q = tri_quality(&t, Some(DVec3::Z));
        assert!((q.scaled_jacobian - (0.5f64).sqrt() * 2.0 / 3f64.sqrt()).abs() < 1e-12);
        let l = 2f64.sqrt();
        assert!((q.aspect_ratio - l * (2.0 + l) / (4.0 * 3f64.sqrt() * 0.5)).abs() < 1e-12);
        assert!((q.max_angle_deg - 90.0).abs() < 1e-9 && (q.min_angle_deg - 45.0).abs() < 1e-9);
        // reflected: negative scaled Jacobian
        let q = tri_quality(&[DVec3::ZERO, DVec3::Y, DVec3::X], Some(DVec3::Z));
        assert!(q.scaled_jacobian < 0.0);
        assert!(!TRI_LIMITS.passes(&q));
        let sliver = [DVec3::ZERO, DVec3::X, DVec3::new(0.5, 0.01, 0.0)];
        assert!(!TRI_LIMITS.passes(&tri_quality(&sliver, Some(DVec3::Z))));
    }
}
