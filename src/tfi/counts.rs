//! Every rule that chooses element counts (docs/method.md, "Counts"), from the element size
//! ([`MeshOptions::element_size`]): the pair count of eqn 17, counts raised for soft points, the tri-primitive's even
//! counts, a chain's count over the faces it crosses, and the triangle size of a filled face.

use crate::error::Result;
use crate::geometry::geom::FaceSurface;
use crate::geometry::model::Face;
use crate::geometry::param::Chain;
use crate::options::MeshOptions;
use crate::tfi::coons::Coons;

/// Element count for a pair of opposite sides (eqn 17): `max(round(L/size), n + 1)`, n distinct
/// interior soft points, L the mean 3D length of the two sides.
pub fn pair_count(mean_len: f64, size: f64, n_soft: usize) -> usize {
    let m = (mean_len / size).round();
    let m = if m.is_finite() && m >= 1.0 {
        m as usize
    } else {
        1
    };
    m.max(n_soft + 1)
}

/// The count of a pair with `n_soft` soft points: the one given (raised, with a warning, when
/// it leaves a soft point without a node of its own), else eqn 17.
pub fn pair_count_or_given(
    mean_len: f64,
    size: f64,
    n_soft: usize,
    given: Option<usize>,
    warnings: &mut Vec<String>,
) -> usize {
    let need = n_soft + 1;
    match given {
        Some(c) if c < need => {
            warnings.push(format!(
                "count {c} raised to {need} to give {n_soft} soft points their own nodes"
            ));
            need
        }
        Some(c) => c,
        None => pair_count(mean_len, size, n_soft),
    }
}

/// Even element counts for the three sides of a tri-primitive, satisfying the split's
/// triangle inequality (each side's count below the sum of the other two).
pub fn tri_counts(lens: [f64; 3], size: f64) -> [usize; 3] {
    let mut c = lens.map(|l| {
        let k = (l / size).round();
        let k = if k.is_finite() && k >= 2.0 {
            k as usize
        } else {
            2
        };
        k + (k % 2)
    });
    for _ in 0..1000 {
        let mut ok = true;
        for k in 0..3 {
            let (a, b) = ((k + 1) % 3, (k + 2) % 3);
            if c[k] + 2 > c[a] + c[b] {
                ok = false;
                if c[a] <= c[b] {
                    c[a] += 2;
                } else {
                    c[b] += 2;
                }
            }
        }
        if ok {
            break;
        }
    }
    c
}

/// The counts of a 3-sided face: by size, or with `counts` M,N, M for the first side and N
/// for the other two.
pub fn three_sided_counts(opts: &MeshOptions, lens: [f64; 3], size: f64) -> [usize; 3] {
    match opts.counts {
        Some((a, b)) => tri_counts([a as f64, b as f64, b as f64], 1.0),
        None => tri_counts(lens, size),
    }
}

/// Spoke counts of the tri-primitive split: `c_k = (n_{k-1} + n_{k+1} − n_k) / 2`.
pub fn spoke_counts(nc: [usize; 3]) -> [usize; 3] {
    std::array::from_fn(|k| (nc[(k + 2) % 3] + nc[(k + 1) % 3] - nc[k]) / 2)
}

/// Chord error allowed on curved sides, as a fraction of the element size: elements across a
/// fillet keep their sagitta (and so their centres' distance from the surface) within it.
pub const CHORD_FRACTION: f64 = 0.1;

/// The largest turn of a curved side one element may span (a quarter turn).
pub const MAX_CHORD_TURN: f64 = std::f64::consts::FRAC_PI_2;

/// Elements a side needs so that none spans more than [`MAX_CHORD_TURN`] of its turning,
/// however small its radius against the size: a hole's circle gets four at least, never one
/// or two flat ones.
pub fn turn_count(chain: &Chain) -> usize {
    let pts = &chain.pts;
    let mut turn = 0.0;
    for i in 1..pts.len().saturating_sub(1) {
        let (a, b) = (pts[i].p - pts[i - 1].p, pts[i + 1].p - pts[i].p);
        if let (Some(a), Some(b)) = (a.try_normalize(), b.try_normalize()) {
            turn += a.dot(b).clamp(-1.0, 1.0).acos();
        }
    }
    ((turn / MAX_CHORD_TURN) - 1e-6).ceil().max(1.0) as usize
}

/// A face's own least counts along its two pairs: the chord rule ([`surface_counts`]), the
/// taper rule across the other pair ([`taper_count`]) and its sides' turning ([`turn_counts`]).
pub fn least_counts(surface: &dyn FaceSurface, coons: &Coons, size: f64) -> [usize; 2] {
    let curved = surface_counts(surface, coons, [1, 1], size);
    let turn = turn_counts(coons);
    let cap = count_cap(coons, size);
    [
        curved[0]
            .max(taper_count(coons.r.length(), coons.s.length()))
            .max(turn[0])
            .min(cap),
        curved[1]
            .max(taper_count(coons.p.length(), coons.q.length()))
            .max(turn[1])
            .min(cap),
    ]
}

/// Most elements a face's own rules may ask of one direction: [`COUNT_CAP`] times its longest
/// side over the size (eight at least, for a small hole's quarter turns). The chord rule
/// integrates the surface's curvature, which a degenerate patch (a pole inside its (u,v)
/// domain) makes as large as rounding allows: a 1 × 0.13 face at size 0.07 asked for 3643 ×
/// 1804 elements. Welds and `--counts` are not held to it.
pub fn count_cap(coons: &Coons, size: f64) -> usize {
    size_cap(coons, size, COUNT_CAP).max(8)
}

/// `factor` × ⌈the face's longest side / size⌉, at least 1: [`count_cap`] without its floor.
pub fn size_cap(coons: &Coons, size: f64, factor: f64) -> usize {
    let longest = [&coons.p, &coons.q, &coons.r, &coons.s]
        .iter()
        .map(|c| c.length())
        .fold(0.0, f64::max);
    ((factor * (longest / size.max(1e-300)).ceil()).min(1e9) as usize).max(1)
}

/// How many times a face's longest side over the size [`count_cap`] allows.
pub const COUNT_CAP: f64 = 4.0;

/// A face's least counts along its two pairs from its sides' turning ([`turn_count`]).
pub fn turn_counts(coons: &Coons) -> [usize; 2] {
    [
        turn_count(&coons.p).max(turn_count(&coons.q)),
        turn_count(&coons.r).max(turn_count(&coons.s)),
    ]
}

/// Elements a curved side needs so that no chord is farther than `CHORD_FRACTION × size` from
/// it: the side's turning integrated against the largest angle a chord may span at the local
/// radius ρ, `2 acos(1 − h/ρ)` (a circular arc of angle Θ: `Θ / (2 acos(1 − h/R))`).
pub fn bend_count(chain: &Chain, size: f64) -> usize {
    let h = CHORD_FRACTION * size;
    let pts = &chain.pts;
    let mut need = 0.0;
    for i in 1..pts.len().saturating_sub(1) {
        let (a, b) = (pts[i].p - pts[i - 1].p, pts[i + 1].p - pts[i].p);
        let (la, lb) = (a.length(), b.length());
        if la <= 0.0 || lb <= 0.0 {
            continue;
        }
        let turn = (a.dot(b) / (la * lb)).clamp(-1.0, 1.0).acos();
        if turn <= 1e-12 {
            continue;
        }
        let radius = 0.5 * (la + lb) / turn;
        need += turn / (2.0 * (1.0 - (h / radius).min(1.0)).acos());
    }
    (need - 1e-9).ceil().max(1.0) as usize
}

/// Largest ratio of neighbouring rows' widths in a face whose opposite sides differ in length:
/// a flat trapezoid whose parallel sides differ by this has distortion (eqn 22) about 0.8; the
/// stamped pan's curved corner blends, tapering 3:1, come out at 0.72 (0.67 with 1.8), above
/// the default 0.7 limit.
pub const ROW_RATIO: f64 = 1.5;

/// Rows across a pair whose two sides have lengths `a` and `b` (widths vary linearly from one
/// to the other, so the narrow end's row is the worst: `1 + (long/short − 1)/n ≤ ROW_RATIO`).
/// At most 16: a side that short is a degenerate corner, not a taper to follow.
pub fn taper_count(a: f64, b: f64) -> usize {
    let (lo, hi) = (a.min(b), a.max(b));
    if lo.is_nan() || lo <= 0.0 {
        return 1;
    }
    ((hi / lo - 1.0) / (ROW_RATIO - 1.0))
        .ceil()
        .clamp(1.0, 16.0) as usize
}

/// Counts no face's own count rule goes past when raised for curvature.
const MAX_BEND_COUNT: usize = 100_000;

/// Elements along each pair for element centres within `CHORD_FRACTION × size` of the surface:
/// from `start`, the count of the direction whose grid edges bow most (the distance from an
/// edge's middle to the surface at its parametric middle: the sagitta) is raised until the two
/// directions' largest sagittas sum to at most that (a quad's centre lies about the sum off a
/// doubly curved surface). Grid edges are sampled (at most 64 along × 17 across).
pub fn surface_counts(
    surface: &dyn FaceSurface,
    coons: &Coons,
    start: [usize; 2],
    size: f64,
) -> [usize; 2] {
    let h = CHORD_FRACTION * size;
    let mut c = start.map(|x| x.max(1));
    for _ in 0..64 {
        let sag = [0, 1].map(|k| sagitta(surface, coons, k, c));
        // (a NaN sagitta stops too)
        if (sag[0] + sag[1]).partial_cmp(&h) != Some(std::cmp::Ordering::Greater) {
            break;
        }
        let k = usize::from(sag[1] > sag[0]);
        // the sagitta falls as 1/count²: aim the larger at what the other leaves of h
        let target = (h - sag[1 - k]).max(0.5 * h);
        let grow = ((sag[k] / target).sqrt() * c[k] as f64).ceil();
        let grow = if grow.is_finite() {
            grow as usize
        } else {
            c[k] * 8
        };
        c[k] = grow.clamp(c[k] + 1, c[k] * 8).min(MAX_BEND_COUNT);
        if c[k] == MAX_BEND_COUNT {
            break;
        }
    }
    c
}

/// The largest sagitta of the grid edges along direction `k` (0: s, 1: t) of a uniform grid of
/// `c` elements over the Coons map: how far an edge's middle lies off the surface.
fn sagitta(surface: &dyn FaceSurface, coons: &Coons, k: usize, c: [usize; 2]) -> f64 {
    let (na, nb) = (c[k], c[1 - k]);
    let spread = |n: usize, most: usize| -> Vec<usize> {
        if n <= most {
            (0..n).collect()
        } else {
            (0..most).map(|i| i * (n - 1) / (most - 1)).collect()
        }
    };
    let along = spread(na, 64);
    let across = spread(nb + 1, 17);
    let uv = |a: f64, b: f64| {
        let (s, t) = if k == 0 { (a, b) } else { (b, a) };
        coons.eval(s, t)
    };
    let mut worst: f64 = 0.0;
    for &i in &along {
        let (a, b) = (i as f64 / na as f64, (i + 1) as f64 / na as f64);
        for &j in &across {
            let t = j as f64 / nb as f64;
            let chord_mid = 0.5 * (surface.eval(uv(a, t)) + surface.eval(uv(b, t)));
            // the chord's middle off the surface: along the normal at the parametric middle
            // (a grid line curving within a plane bows nothing off it)
            let (p, n) = surface.eval_normal(uv(0.5 * (a + b), t));
            worst = worst.max((chord_mid - p).dot(n).abs());
        }
    }
    worst
}

/// A face's own count along pair `pair` (0: P/Q, 1: R/S) as one member of a chain: the given
/// count, or eqn 17 without soft points raised to what its curved sides need (`bend`). A
/// chain takes the largest of its members'.
pub fn chain_member_count(
    opts: &MeshOptions,
    pair: usize,
    mean_len: f64,
    size: f64,
    bend: usize,
) -> usize {
    let given = opts.counts.map(|c| if pair == 0 { c.0 } else { c.1 });
    given.unwrap_or_else(|| pair_count(mean_len, size, 0).max(bend))
}

/// Triangle size for a face filled by the triangle fallback: `size`, or with `counts` M,N the
/// size that gives a 4-sided face of the same boundary length M,N elements.
pub fn fill_size(opts: &MeshOptions, face: &Face) -> Result<f64> {
    match (opts.size, opts.counts) {
        (None, Some((m, n))) if m > 0 && n > 0 => {
            let perimeter: f64 = crate::geometry::param::sample_loops(face)
                .iter()
                .map(|l| {
                    let n = l.pts.len();
                    (0..n)
                        .map(|i| l.pts[i].p.distance(l.pts[(i + 1) % n].p))
                        .sum::<f64>()
                })
                .sum();
            Ok(perimeter / (2 * (m + n)) as f64)
        }
        _ => opts.element_size(&[1.0, 1.0]),
    }
}

#[cfg(test)]
mod bend_tests {
    use super::*;

    #[test]
    fn a_trapezoid_gets_rows_enough_for_its_taper() {
        // sides 11.7 and 3.9 (a half corner blend): 4 rows, the narrow one 1 + 2/4 wide
        assert_eq!(taper_count(11.7, 3.9), 4);
        assert_eq!(taper_count(3.9, 11.7), 4);
        assert_eq!(taper_count(10.0, 10.0), 1);
        assert_eq!(taper_count(10.0, 0.0), 1);
        for (a, b) in [(2.0, 1.0), (5.0, 1.0), (9.0, 1.0)] {
            let n = taper_count(a, b) as f64;
            assert!(1.0 + (a / b - 1.0) / n <= ROW_RATIO + 1e-12);
        }
    }
    use crate::geometry::param::BPoint;
    use glam::{DVec2, DVec3};

    fn arc(radius: f64, angle: f64, n: usize) -> Chain {
        Chain::new(
            (0..=n)
                .map(|k| {
                    let a = angle * k as f64 / n as f64;
                    BPoint {
                        uv: DVec2::ZERO,
                        p: DVec3::new(radius * a.cos(), radius * a.sin(), 0.0),
                        seg: None,
                    }
                })
                .collect(),
        )
    }

    #[test]
    fn a_quarter_circle_gets_chords_within_a_tenth_of_the_size() {
        use std::f64::consts::FRAC_PI_2;
        for (r, size) in [(15.0, 8.0), (15.0, 5.0), (40.0, 8.0), (5.0, 5.0)] {
            let n = bend_count(&arc(r, FRAC_PI_2, 400), size);
            let sagitta = |n: usize| r * (1.0 - (FRAC_PI_2 / n as f64 / 2.0).cos());
            assert!(
                sagitta(n) <= 0.1 * size * (1.0 + 1e-6),
                "R{r} size {size}: {n}"
            );
            assert!(
                n == 1 || sagitta(n - 1) > 0.1 * size,
                "R{r} size {size}: {n} is not the least"
            );
        }
        // a straight side needs one element
        assert_eq!(bend_count(&arc(1e9, 1e-7, 10), 1.0), 1);
    }

    /// A side whose samples jitter (a degenerate edge of a real file, its samples all within
    /// rounding of one point, turns at every sample): its turning asks for hundreds of
    /// elements along a side one size long, and the face's own counts stop at the cap.
    #[test]
    fn a_face_s_own_counts_stop_at_four_times_its_length_over_the_size() {
        use crate::geometry::geom::TruckSurface;
        use crate::tfi::coons::Coons;
        use truck_modeling::{Plane, Point3};
        let plane = Plane::new(
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        );
        let surf = TruckSurface::new(plane, false);
        let side = |a: DVec2, b: DVec2, jitter: f64| {
            Chain::new(
                (0..=400)
                    .map(|k| {
                        let uv = a + (b - a) * (k as f64 / 400.0);
                        let off = if k % 2 == 1 { jitter } else { 0.0 };
                        BPoint {
                            uv,
                            p: surf.eval(uv) + DVec3::new(0.0, 0.0, off),
                            seg: None,
                        }
                    })
                    .collect(),
            )
        };
        let (a, b, c, d) = (DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y);
        let coons = Coons::new(
            side(a, b, 1e-3),
            side(d, c, 0.0),
            side(a, d, 0.0),
            side(b, c, 0.0),
        );
        // the jittered side is 1.08 long: 4 × ceil(1.08 / 0.3)
        let size = 0.3;
        let cap = count_cap(&coons, size);
        assert_eq!(cap, 16);
        assert!(turn_count(&coons.p) > 10 * cap, "{}", turn_count(&coons.p));
        assert_eq!(least_counts(&surf, &coons, size), [cap, 1]);
        // a face well inside the cap keeps its counts
        let calm = Coons::new(
            side(a, b, 0.0),
            side(d, c, 0.0),
            side(a, d, 0.0),
            side(b, c, 0.0),
        );
        assert_eq!(least_counts(&surf, &calm, size), [1, 1]);
    }

    /// A quarter turn an element at most, at any radius: a full circle 4, a half 2, a quarter
    /// or a straight side 1.
    #[test]
    fn no_element_spans_more_than_a_quarter_turn() {
        use std::f64::consts::{FRAC_PI_2, PI, TAU};
        for r in [1e-3, 1.0, 1e3] {
            for (angle, n) in [(TAU * 0.999, 4), (PI, 2), (FRAC_PI_2, 1), (1e-9, 1)] {
                assert_eq!(turn_count(&arc(r, angle, 400)), n, "R{r} {angle}");
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_follow_eqn_17() {
        assert_eq!(pair_count(66.0, 5.0, 0), 13);
        // a quarter turn an element at most: a full circle 4, a half 2, a straight side 1

        assert_eq!(pair_count(20.0, 5.0, 5), 6);
        assert_eq!(pair_count(0.1, 5.0, 0), 1);
    }

    #[test]
    fn a_given_count_is_raised_for_soft_points_with_a_warning() {
        let mut w = vec![];
        assert_eq!(pair_count_or_given(10.0, 1.0, 4, Some(3), &mut w), 5);
        assert_eq!(w.len(), 1);
        assert_eq!(pair_count_or_given(10.0, 1.0, 4, Some(7), &mut w), 7);
        assert_eq!(pair_count_or_given(10.0, 1.0, 4, None, &mut w), 10);
        assert_eq!(w.len(), 1);
    }

    #[test]
    fn tri_counts_are_even_and_split() {
        for lens in [[10.0, 10.0, 10.0], [30.0, 4.0, 4.0], [1.0, 50.0, 3.0]] {
            let c = tri_counts(lens, 2.0);
            assert!(c.iter().all(|k| k % 2 == 0 && *k >= 2), "{c:?}");
            for k in 0..3 {
                assert!(c[k] + 2 <= c[(k + 1) % 3] + c[(k + 2) % 3], "{c:?}");
            }
            let s = spoke_counts(c);
            assert!(s.iter().all(|&x| x >= 1), "{s:?}");
        }
    }
}
