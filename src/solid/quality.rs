//! Hexahedron quality by Verdict's definitions (docs/method.md, "Hex quality"), nodes in
//! VTK order (0–3 the bottom counter-clockwise seen from the top, 4–7 above them).

use crate::mesh::quality::{summarise_metric, Limits, QualitySummary, METRICS};
use glam::DVec3;

/// The quality of one hexahedron.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HexQuality {
    /// Min over the 8 corners of e1·(e2×e3) / (|e1||e2||e3|), the corner's edges right-handed.
    pub scaled_jacobian: f64,
    /// Min / max of det J at the 2×2×2 Gauss points (the paper's eqn 22 in 3-D).
    pub distortion: f64,
    /// Longest / shortest of the 12 edges (Verdict's edge ratio).
    pub aspect_ratio: f64,
    /// 90° less the smallest angle between two of the three principal axes, degrees.
    pub skew_deg: f64,
}

/// Each corner's three edges in right-handed order (Verdict's hex corner table).
const CORNERS: [[usize; 4]; 8] = [
    [0, 1, 3, 4],
    [1, 2, 0, 5],
    [2, 3, 1, 6],
    [3, 0, 2, 7],
    [4, 7, 5, 0],
    [5, 4, 6, 1],
    [6, 5, 7, 2],
    [7, 6, 4, 3],
];

/// The six faces of a hexahedron (VTK order), each a cycle of its corners.
pub const HEX_FACES: [[usize; 4]; 6] = [
    [0, 1, 2, 3],
    [4, 5, 6, 7],
    [0, 1, 5, 4],
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [3, 0, 4, 7],
];

const EDGES: [[usize; 2]; 12] = [
    [0, 1],
    [1, 2],
    [2, 3],
    [3, 0],
    [4, 5],
    [5, 6],
    [6, 7],
    [7, 4],
    [0, 4],
    [1, 5],
    [2, 6],
    [3, 7],
];

/// The trilinear map's Jacobian determinant at (r, s, t) ∈ [-1, 1]³.
fn det_j(p: &[DVec3; 8], r: f64, s: f64, t: f64) -> f64 {
    // corner signs of the reference hex in VTK order
    const SIGN: [[f64; 3]; 8] = [
        [-1.0, -1.0, -1.0],
        [1.0, -1.0, -1.0],
        [1.0, 1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
        [1.0, -1.0, 1.0],
        [1.0, 1.0, 1.0],
        [-1.0, 1.0, 1.0],
    ];
    let (mut dr, mut ds, mut dt) = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO);
    for (x, [a, b, c]) in p.iter().zip(SIGN) {
        dr += *x * (a * (1.0 + b * s) * (1.0 + c * t) / 8.0);
        ds += *x * (b * (1.0 + a * r) * (1.0 + c * t) / 8.0);
        dt += *x * (c * (1.0 + a * r) * (1.0 + b * s) / 8.0);
    }
    dr.dot(ds.cross(dt))
}

pub fn hex_quality(p: &[DVec3; 8]) -> HexQuality {
    let scaled_jacobian = CORNERS
        .iter()
        .map(|&[c, a, b, d]| {
            let (e1, e2, e3) = (p[a] - p[c], p[b] - p[c], p[d] - p[c]);
            let l = e1.length() * e2.length() * e3.length();
            if l > 0.0 {
                e1.dot(e2.cross(e3)) / l
            } else {
                0.0
            }
        })
        .fold(f64::INFINITY, f64::min);
    let g = 1.0 / 3f64.sqrt();
    let dets: Vec<f64> = (0..8)
        .map(|c| {
            let s = |bit: usize| if c >> bit & 1 == 1 { g } else { -g };
            det_j(p, s(0), s(1), s(2))
        })
        .collect();
    let (lo, hi) = dets
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    let distortion = if hi > 0.0 { lo / hi } else { -1.0 };
    let lens: Vec<f64> = EDGES.iter().map(|&[a, b]| p[a].distance(p[b])).collect();
    let (short, long) = lens
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(s, l), &x| (s.min(x), l.max(x)));
    let aspect_ratio = if short > 0.0 {
        long / short
    } else {
        f64::INFINITY
    };
    // principal axes
    let x1 = (p[1] - p[0]) + (p[2] - p[3]) + (p[5] - p[4]) + (p[6] - p[7]);
    let x2 = (p[3] - p[0]) + (p[2] - p[1]) + (p[7] - p[4]) + (p[6] - p[5]);
    let x3 = (p[4] - p[0]) + (p[5] - p[1]) + (p[6] - p[2]) + (p[7] - p[3]);
    let axes = [x1, x2, x3].map(|x| x.normalize_or_zero());
    let cos = [(0, 1), (0, 2), (1, 2)]
        .iter()
        .map(|&(a, b)| axes[a].dot(axes[b]).abs())
        .fold(0.0, f64::max);
    HexQuality {
        scaled_jacobian,
        distortion,
        aspect_ratio,
        skew_deg: cos.min(1.0).asin().to_degrees(),
    }
}

/// A hex metric: its key (a quad metric's, whose limit it takes) and its value.
pub type HexMetric = (&'static str, fn(&HexQuality) -> f64);

/// The hex metrics, each against the face metric of the same key's limit.
pub const HEX_METRICS: [HexMetric; 4] = [
    ("distortion", |q| q.distortion),
    ("scaled_jacobian", |q| q.scaled_jacobian),
    ("aspect_ratio", |q| q.aspect_ratio),
    ("skew_deg", |q| q.skew_deg),
];

/// Summaries of the hex metrics over `hexes` against `limits` (their keys' quad limits).
pub fn hex_summary(hexes: &[HexQuality], limits: &Limits) -> QualitySummary {
    let def = |key: &str| {
        METRICS
            .iter()
            .zip(limits.0)
            .find(|(m, _)| m.key == key)
            .expect("every hex metric has a quad metric of its key")
    };
    let fails = |q: &HexQuality| {
        HEX_METRICS.iter().any(|(key, f)| {
            let (m, l) = def(key);
            !m.passes(f(q), l)
        })
    };
    QualitySummary {
        elements: hexes.len(),
        failing_any: hexes.iter().filter(|q| fails(q)).count(),
        metrics: HEX_METRICS
            .iter()
            .map(|(key, f)| {
                let (m, l) = def(key);
                (m.key, summarise_metric(m, hexes.iter().map(f).collect(), l))
            })
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(h: f64) -> [DVec3; 8] {
        [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, h),
            DVec3::new(1.0, 0.0, h),
            DVec3::new(1.0, 1.0, h),
            DVec3::new(0.0, 1.0, h),
        ]
    }

    #[test]
    fn a_unit_cube_is_perfect() {
        let q = hex_quality(&cube(1.0));
        assert!((q.scaled_jacobian - 1.0).abs() < 1e-12);
        assert!((q.distortion - 1.0).abs() < 1e-12);
        assert!((q.aspect_ratio - 1.0).abs() < 1e-12);
        assert!(q.skew_deg.abs() < 1e-9);
    }

    #[test]
    fn a_flat_box_keeps_its_angles_but_not_its_edge_ratio() {
        let q = hex_quality(&cube(0.25));
        assert!((q.scaled_jacobian - 1.0).abs() < 1e-12);
        assert!((q.aspect_ratio - 4.0).abs() < 1e-12);
    }

    /// A sheared box (its top moved by one edge length along x): SJ 1/√2 at every corner,
    /// and D stays 1 (J is constant); turned inside out, SJ is negative.
    #[test]
    fn shear_lowers_the_scaled_jacobian_and_inversion_makes_it_negative() {
        let mut p = cube(1.0);
        for v in p.iter_mut().skip(4) {
            v.x += 1.0;
        }
        let q = hex_quality(&p);
        assert!((q.scaled_jacobian - 0.5f64.sqrt()).abs() < 1e-12, "{q:?}");
        assert!((q.distortion - 1.0).abs() < 1e-12);
        assert!((q.skew_deg - 45.0).abs() < 1e-9, "{q:?}");
        let mut inv = cube(1.0);
        for v in inv.iter_mut().skip(4) {
            v.z = -1.0;
        }
        assert!(hex_quality(&inv).scaled_jacobian < 0.0);
    }
}
