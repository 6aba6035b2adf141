//! The per-element kernels: a quad's eight metrics from its edges and corner cross vectors
//! (docs/method.md, "Element quality"; D is paper eqn 22), and a triangle's by Verdict.

use super::METRICS;
use glam::DVec3;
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
    let l = n.length();
    let n = if l > 0.0 { n * l.recip() } else { DVec3::Z };
    match reference {
        Some(r) if n.dot(r) < 0.0 => -n,
        _ => n,
    }
}

/// A number that grows with the angle `atan2(sin, cos)` taken over [0°, 360°), in [0, 4): the
/// "diamond angle", for ordering angles without trigonometry.
fn pseudo_angle(sin: f64, cos: f64) -> f64 {
    let l = sin.abs() + cos.abs();
    if l == 0.0 {
        return 0.0;
    }
    // sin / l has the sign of sin: only the cosine's share is divided
    let c = cos / l;
    if sin >= 0.0 {
        1.0 - c
    } else {
        3.0 + c
    }
}

/// The quad's edges, `e[i]` from corner i to corner i + 1.
fn edges(q: &[DVec3; 4]) -> [DVec3; 4] {
    std::array::from_fn(|i| q[(i + 1) % 4] - q[i])
}

/// Corner i's cross vector `e[i − 1] × e[i]`: the normal of the triangle of corners i − 1,
/// i, i + 1, its length twice that triangle's area. For e1 along the edge to the next corner
/// and e2 to the one before, it is e1 × e2.
fn corner_cross(e: &[DVec3; 4]) -> [DVec3; 4] {
    std::array::from_fn(|i| e[(i + 3) % 4].cross(e[i]))
}

/// Distortion D of one quad alone (paper eqn 22), as [`quad_quality`] gives it: what the
/// glTF colours need, without the other seven metrics.
pub fn quad_distortion(q: &[DVec3; 4], reference: Option<DVec3>) -> f64 {
    let n = mean_normal(q, reference);
    distortion_of(&corner_cross(&edges(q)).map(|c| c.dot(n)))
}

/// D from the corners' `(e1 × e2)·n`: min det J over max |det J| at the 2 × 2 Gauss points.
/// det J of the bilinear map in the plane normal to n is bilinear in (ξ, η) and equals a
/// quarter of the corner's value at each corner, so at a Gauss point it is their blend.
fn distortion_of(sin: &[f64; 4]) -> f64 {
    let g = 1.0 / 3f64.sqrt();
    let mut dets = [0.0; 4];
    for (k, &(xi, eta)) in [(-g, -g), (g, -g), (g, g), (-g, g)].iter().enumerate() {
        // the corners in order are at (ξ, η) = (-1,-1), (1,-1), (1,1), (-1,1)
        let w = [
            (1.0 - xi) * (1.0 - eta),
            (1.0 + xi) * (1.0 - eta),
            (1.0 + xi) * (1.0 + eta),
            (1.0 - xi) * (1.0 + eta),
        ];
        dets[k] = (0..4).map(|c| w[c] * sin[c]).sum::<f64>() / 16.0;
    }
    let dmin = dets.iter().copied().fold(f64::INFINITY, f64::min);
    let dmax = dets.iter().map(|d| d.abs()).fold(0.0, f64::max);
    if dmax > 0.0 {
        dmin / dmax
    } else {
        0.0
    }
}

/// All metrics of one quad; `reference` is the outward surface normal there (orientation).
///
/// Every quantity comes from the four edges and the four corner cross vectors, and the four
/// angles (the smallest and largest corner, skew, warp) are one four-lane `atan2`.
pub fn quad_quality(q: &[DVec3; 4], reference: Option<DVec3>) -> QuadQuality {
    let n = mean_normal(q, reference);
    let e = edges(q);
    let cross = corner_cross(&e);
    // corner i: (e1 × e2)·n and e1·e2, e1 = e[i] and e2 = −e[i − 1]
    let sin: [f64; 4] = cross.map(|c| c.dot(n));
    let cos: [f64; 4] = std::array::from_fn(|i| -e[i].dot(e[(i + 3) % 4]));
    let distortion = distortion_of(&sin);
    let len: [f64; 4] = e.map(DVec3::length);

    // corners: scaled Jacobian, and the smallest and largest angle, found by a pseudo-angle
    // that grows with the angle over [0°, 360°) without trigonometry
    let mut sj = f64::INFINITY;
    let (mut kmin, mut kmax, mut pmin, mut pmax) = (0, 0, f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..4 {
        let (la, lb) = (len[i], len[(i + 3) % 4]);
        sj = sj.min(if la > 0.0 && lb > 0.0 {
            sin[i] / (la * lb)
        } else {
            0.0
        });
        let pseudo = pseudo_angle(sin[i], cos[i]);
        if pseudo < pmin {
            (pmin, kmin) = (pseudo, i);
        }
        if pseudo > pmax {
            (pmax, kmax) = (pseudo, i);
        }
    }
    let lmin = len.iter().copied().fold(f64::INFINITY, f64::min);
    let lmax = len.iter().copied().fold(0.0, f64::max);
    let aspect_ratio = if lmin > 0.0 {
        lmax / lmin
    } else {
        f64::INFINITY
    };

    // skew: 90° − the smaller angle between the lines joining opposite edges' mid-points
    // (twice those lines: e0 − e2 and e1 − e3)
    let (m1, m2) = (e[0] - e[2], e[1] - e[3]);
    let lines = (m1.cross(m2).length(), m1.dot(m2).abs());

    // warp: the angle between the two triangles' normals (the corner cross vectors of
    // opposite corners), worst of both diagonal splits: the smaller cosine
    let split_cos = |a: DVec3, b: DVec3| {
        let l = (a.length_squared() * b.length_squared()).sqrt();
        if l > 0.0 {
            (a.dot(b) / l).clamp(-1.0, 1.0)
        } else {
            1.0
        }
    };
    let wc = split_cos(cross[1], cross[3]).min(split_cos(cross[0], cross[2]));

    let y = wide::f64x4::new([
        sin[kmin],
        sin[kmax],
        lines.0,
        ((1.0 - wc) * (1.0 + wc)).sqrt(),
    ]);
    let x = wide::f64x4::new([cos[kmin], cos[kmax], lines.1, wc]);
    let [amin, amax, between, warp] =
        (y.atan2(x) * wide::f64x4::splat(180.0 / std::f64::consts::PI)).to_array();
    let full = |a: f64| if a < 0.0 { a + 360.0 } else { a };

    // taper: corner triangle areas against their mean
    let total: f64 = sin.iter().sum();
    let taper = if total.abs() > 0.0 {
        let to_mean = 4.0 / total;
        sin.iter()
            .map(|s| (s * to_mean - 1.0).abs())
            .fold(0.0, f64::max)
    } else {
        f64::INFINITY
    };
    QuadQuality {
        distortion,
        scaled_jacobian: sj,
        aspect_ratio,
        skew_deg: 90.0 - between,
        warp_deg: warp,
        taper,
        min_angle_deg: full(amin),
        max_angle_deg: full(amax),
    }
}

impl QuadQuality {
    /// The metrics in [`METRICS`]' order (each row's `of_quad`).
    pub fn values(&self) -> [f64; METRICS.len()] {
        [
            self.distortion,
            self.scaled_jacobian,
            self.aspect_ratio,
            self.skew_deg,
            self.warp_deg,
            self.taper,
            self.min_angle_deg,
            self.max_angle_deg,
        ]
    }
}

/// Quality of a triangle of a filled face (the triangle fallback), by Verdict's definitions: each is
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::quality::tri_passes;
    use proptest::prelude::*;

    proptest! {
        /// The kernel (shared edges and cross vectors, one four-lane atan2) gives every
        /// metric of the textbook forms, each from the corner points alone with libm's
        /// trigonometry, on quads from a square to a warped, non-convex or inverted one.
        #[test]
        fn the_kernel_gives_the_textbook_metrics(
            jitter in proptest::collection::vec(-0.6f64..0.6, 12),
            flip: bool,
        ) {
            let mut q = quad([(0., 0., 0.), (1., 0., 0.), (1., 1., 0.), (0., 1., 0.)]);
            for (k, p) in q.iter_mut().enumerate() {
                *p += DVec3::new(jitter[3 * k], jitter[3 * k + 1], 0.5 * jitter[3 * k + 2]);
            }
            let reference = Some(if flip { -DVec3::Z } else { DVec3::Z });
            let got = quad_quality(&q, reference).values();
            let want = textbook(&q, reference).values();
            for k in 0..METRICS.len() {
                let (g, w) = (got[k], want[k]);
                let close = (g - w).abs() <= 1e-9 * w.abs().max(1.0) || g == w;
                prop_assert!(close, "{}: {g} against {w}", METRICS[k].key);
            }
        }
    }

    /// Every metric by its definition, corner by corner (docs/method.md, "Element quality").
    fn textbook(q: &[DVec3; 4], reference: Option<DVec3>) -> QuadQuality {
        let n = mean_normal(q, reference);
        let corner = |i: usize| (q[(i + 1) % 4] - q[i], q[(i + 3) % 4] - q[i]);
        let angle = |i: usize| {
            let (a, b) = corner(i);
            let deg = f64::atan2(a.cross(b).dot(n), a.dot(b)).to_degrees();
            if deg < 0.0 {
                deg + 360.0
            } else {
                deg
            }
        };
        let angles: Vec<f64> = (0..4).map(angle).collect();
        let sj = (0..4)
            .map(|i| {
                let (a, b) = corner(i);
                a.cross(b).dot(n) / (a.length() * b.length())
            })
            .fold(f64::INFINITY, f64::min);
        let len: Vec<f64> = (0..4).map(|i| (q[(i + 1) % 4] - q[i]).length()).collect();
        let (m1, m2) = (
            (q[1] + q[2] - q[0] - q[3]) * 0.5,
            (q[2] + q[3] - q[0] - q[1]) * 0.5,
        );
        let lines = (m1.dot(m2).abs() / (m1.length() * m2.length()))
            .min(1.0)
            .acos();
        let tri_angle = |a: DVec3, b: DVec3, c: DVec3, d: DVec3| {
            let (n1, n2) = ((b - a).cross(c - a), (c - a).cross(d - a));
            (n1.dot(n2) / (n1.length() * n2.length()))
                .clamp(-1.0, 1.0)
                .acos()
        };
        let warp = tri_angle(q[0], q[1], q[2], q[3]).max(tri_angle(q[1], q[2], q[3], q[0]));
        let areas: Vec<f64> = (0..4)
            .map(|i| 0.5 * corner(i).0.cross(corner(i).1).dot(n))
            .collect();
        let mean = areas.iter().sum::<f64>() / 4.0;
        QuadQuality {
            distortion: quad_distortion(q, reference),
            scaled_jacobian: sj,
            aspect_ratio: len.iter().copied().fold(0.0, f64::max)
                / len.iter().copied().fold(f64::INFINITY, f64::min),
            skew_deg: 90.0 - lines.to_degrees(),
            warp_deg: warp.to_degrees(),
            taper: areas
                .iter()
                .map(|a| (a / mean - 1.0).abs())
                .fold(0.0, f64::max),
            min_angle_deg: angles.iter().copied().fold(f64::INFINITY, f64::min),
            max_angle_deg: angles.iter().copied().fold(0.0, f64::max),
        }
    }

    #[test]
    fn the_values_follow_the_table() {
        let q = quad([(0., 0., 0.), (2., 0.1, 0.), (1.7, 1.2, 0.3), (0.2, 0.9, 0.)]);
        let m = quad_quality(&q, Some(DVec3::Z));
        for (k, v) in m.values().into_iter().enumerate() {
            assert_eq!(
                v.to_bits(),
                (METRICS[k].of_quad)(&m).to_bits(),
                "{}",
                METRICS[k].key
            );
        }
        let distinct: std::collections::BTreeSet<u64> = m.values().map(f64::to_bits).into();
        assert_eq!(distinct.len(), METRICS.len(), "{m:?}");
    }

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
        assert!(!tri_passes(&q));
        let sliver = [DVec3::ZERO, DVec3::X, DVec3::new(0.5, 0.01, 0.0)];
        assert!(!tri_passes(&tri_quality(&sliver, Some(DVec3::Z))));
    }
}
