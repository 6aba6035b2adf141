//! Per-element quality in 3D (docs/method.md, "Element quality"), the one table of metric
//! definitions ([`METRICS`]) that limits, summaries, the report, the VTU writer and the CLI's
//! flags all read, and the summaries. Works on points: the mesh asks it, never the reverse.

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

/// One quad metric: all that the limits, the summaries, the report, the VTU writer and the
/// CLI know of it. A new metric is a field of [`QuadQuality`] computed in [`quad_quality`] and
/// one row of [`METRICS`].
pub struct MetricDef {
    /// Key in the report's `quality` object, and the VTU cell array's name.
    pub key: &'static str,
    /// Key of its limit in the report's `limits` and a limits TOML file; `--` and the key with
    /// `-` for `_` is the CLI flag.
    pub limit_key: &'static str,
    /// One line for the CLI help.
    pub help: &'static str,
    pub of_quad: fn(&QuadQuality) -> f64,
    /// A bigger value is worse: the limit is a maximum (the 95th percentile is reported).
    pub big_is_bad: bool,
    pub default_limit: f64,
    /// The value written for a triangle beside the quads' (VTU); None: no triangle form (-1).
    pub of_tri: Option<fn(&TriQuality) -> f64>,
    /// The (fixed) limit for triangles of filled faces, where the metric applies to them.
    pub tri_limit: Option<f64>,
}

impl MetricDef {
    /// `v` meets `limit` (NaN does not).
    pub fn passes(&self, v: f64, limit: f64) -> bool {
        if self.big_is_bad {
            v <= limit
        } else {
            v >= limit
        }
    }
}

/// Every quad metric, in report order (docs/method.md, "Element quality").
pub const METRICS: [MetricDef; 8] = [
    MetricDef {
        key: "distortion",
        limit_key: "min_distortion",
        help: "minimum distortion D, paper eqn 22",
        of_quad: |m| m.distortion,
        big_is_bad: false,
        default_limit: 0.7,
        of_tri: Some(|t| t.scaled_jacobian),
        tri_limit: None,
    },
    MetricDef {
        key: "scaled_jacobian",
        limit_key: "min_scaled_jacobian",
        help: "minimum scaled Jacobian",
        of_quad: |m| m.scaled_jacobian,
        big_is_bad: false,
        default_limit: 0.5,
        of_tri: Some(|t| t.scaled_jacobian),
        tri_limit: Some(0.4),
    },
    MetricDef {
        key: "aspect_ratio",
        limit_key: "max_aspect",
        help: "maximum aspect ratio",
        of_quad: |m| m.aspect_ratio,
        big_is_bad: true,
        default_limit: 5.0,
        of_tri: Some(|t| t.aspect_ratio),
        tri_limit: Some(3.0),
    },
    MetricDef {
        key: "skew_deg",
        limit_key: "max_skew",
        help: "maximum skew in degrees",
        of_quad: |m| m.skew_deg,
        big_is_bad: true,
        default_limit: 45.0,
        of_tri: None,
        tri_limit: None,
    },
    MetricDef {
        key: "warp_deg",
        limit_key: "max_warp",
        help: "maximum warp in degrees",
        of_quad: |m| m.warp_deg,
        big_is_bad: true,
        default_limit: 15.0,
        of_tri: Some(|_| 0.0),
        tri_limit: None,
    },
    MetricDef {
        key: "taper",
        limit_key: "max_taper",
        help: "maximum taper",
        of_quad: |m| m.taper,
        big_is_bad: true,
        default_limit: 0.5,
        of_tri: None,
        tri_limit: None,
    },
    MetricDef {
        key: "min_angle_deg",
        limit_key: "min_angle",
        help: "minimum interior angle in degrees",
        of_quad: |m| m.min_angle_deg,
        big_is_bad: false,
        default_limit: 45.0,
        of_tri: Some(|t| t.min_angle_deg),
        tri_limit: Some(20.0),
    },
    MetricDef {
        key: "max_angle_deg",
        limit_key: "max_angle",
        help: "maximum interior angle in degrees",
        of_quad: |m| m.max_angle_deg,
        big_is_bad: true,
        default_limit: 135.0,
        of_tri: Some(|t| t.max_angle_deg),
        tri_limit: Some(130.0),
    },
];

/// Acceptance limits, one per row of [`METRICS`] (serialised by their `limit_key`s); a TOML
/// file may set any of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits(pub [f64; METRICS.len()]);

impl Default for Limits {
    fn default() -> Self {
        Limits(METRICS.map(|m| m.default_limit))
    }
}

impl Limits {
    /// true when the quad meets every limit.
    pub fn passes(&self, q: &QuadQuality) -> bool {
        METRICS
            .iter()
            .zip(self.0)
            .all(|(m, l)| m.passes((m.of_quad)(q), l))
    }

    /// Set the limit whose `limit_key` is `key`; false when there is none.
    pub fn set(&mut self, key: &str, value: f64) -> bool {
        match METRICS.iter().position(|m| m.limit_key == key) {
            Some(i) => {
                self.0[i] = value;
                true
            }
            None => false,
        }
    }
}

impl Serialize for Limits {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(METRICS.len()))?;
        for (m, v) in METRICS.iter().zip(self.0) {
            map.serialize_entry(m.limit_key, &v)?;
        }
        map.end()
    }
}

impl<'de> serde::Deserialize<'de> for Limits {
    /// A map of `limit_key`s to numbers; keys left out keep their defaults.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let given = std::collections::BTreeMap::<String, f64>::deserialize(d)?;
        let mut l = Limits::default();
        for (k, v) in given {
            if !l.set(&k, v) {
                let known: Vec<&str> = METRICS.iter().map(|m| m.limit_key).collect();
                return Err(serde::de::Error::custom(format!(
                    "unknown limit `{k}`, expected one of {}",
                    known.join(", ")
                )));
            }
        }
        Ok(l)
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

/// Summaries of the metrics over a set of quads (or of triangles): serialised as
/// `{elements, failing_any, <key>: {...}, ...}` in table order.
#[derive(Clone, Debug, PartialEq)]
pub struct QualitySummary {
    pub elements: usize,
    /// Elements failing at least one limit.
    pub failing_any: usize,
    /// (metric key, summary), in [`METRICS`] order.
    pub metrics: Vec<(&'static str, MetricSummary)>,
}

impl Default for QualitySummary {
    /// No elements: every quad metric, all zero.
    fn default() -> Self {
        QualitySummary {
            elements: 0,
            failing_any: 0,
            metrics: METRICS
                .iter()
                .map(|m| (m.key, MetricSummary::default()))
                .collect(),
        }
    }
}

/// The summary of triangles of filled faces (the metrics with a triangle limit).
pub type TriSummary = QualitySummary;

impl Serialize for QualitySummary {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = s.serialize_map(Some(2 + self.metrics.len()))?;
        map.serialize_entry("elements", &self.elements)?;
        map.serialize_entry("failing_any", &self.failing_any)?;
        for (k, m) in &self.metrics {
            map.serialize_entry(k, m)?;
        }
        map.end()
    }
}

impl QualitySummary {
    /// The summary of metric `key` (all zero when there is none, as for no elements).
    pub fn get(&self, key: &str) -> MetricSummary {
        self.metrics
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, m)| *m)
            .unwrap_or_default()
    }

    /// A compact text table of quad quality.
    pub fn table(&self) -> String {
        self.text(
            "metric",
            format!(
                "{} elements, {} failing at least one limit",
                self.elements, self.failing_any
            ),
        )
    }

    /// A compact text table of triangle quality.
    pub fn tri_table(&self) -> String {
        self.text(
            "triangle metric",
            format!(
                "{} triangles, {} failing at least one triangle limit",
                self.elements, self.failing_any
            ),
        )
    }

    /// Rows of min, mean, max, percentile and failing count under a header, then `last`.
    fn text(&self, head: &str, last: String) -> String {
        let mut s = format!(
            "  {:<16} {:>10} {:>10} {:>10} {:>10} {:>8}\n",
            head, "min", "mean", "max", "p5/p95", "failing"
        );
        for (name, m) in &self.metrics {
            s += &format!(
                "  {:<16} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>8}\n",
                name, m.min, m.mean, m.max, m.percentile, m.failing
            );
        }
        s + "  " + &last + "\n"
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
    let k = percentile_at(n, big_is_bad);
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

/// One metric's summary over `values` against `limit`.
pub(crate) fn summarise_metric(m: &MetricDef, values: Vec<f64>, limit: f64) -> MetricSummary {
    summarise(values, m.big_is_bad, |v| {
        if m.big_is_bad {
            v > limit
        } else {
            v < limit
        }
    })
}

/// The values of one metric nearest its bad end, as f32: enough to give its percentile
/// exactly without a column of every value (at most twice the percentile's rank is held).
#[derive(Clone, Debug)]
struct Tail {
    /// How many of the worst values the percentile needs.
    keep: usize,
    /// Values are kept negated when a big value is bad, so that the kept are the smallest.
    negate: bool,
    kept: Vec<f32>,
    /// Values above this (in `f32::total_cmp`) cannot be among the `keep` smallest.
    bound: f32,
}

impl Tail {
    /// The tail of `n` values that gives the percentile [`MetricSummary`] reports.
    fn new(n: usize, big_is_bad: bool) -> Self {
        let at = percentile_at(n, big_is_bad);
        Tail {
            keep: if big_is_bad { n - at } else { at + 1 }.max(1),
            negate: big_is_bad,
            kept: vec![],
            bound: f32::NAN,
        }
    }

    #[cfg(test)]
    fn push(&mut self, v: f32) {
        self.push_key(if self.negate { -v } else { v });
    }

    /// Add a value already in the tail's order (negated where a big value is bad).
    fn push_key(&mut self, v: f32) {
        if v.total_cmp(&self.bound).is_le() {
            self.kept.push(v);
            if self.kept.len() >= 2 * self.keep.max(512) {
                self.shrink();
            }
        }
    }

    /// Keep the `keep` smallest; the bound is the largest of them.
    fn shrink(&mut self) {
        if self.kept.len() > self.keep {
            self.kept
                .select_nth_unstable_by(self.keep - 1, f32::total_cmp);
            self.kept.truncate(self.keep);
        }
        if let Some(&b) = self.kept.iter().max_by(|a, b| a.total_cmp(b)) {
            if self.kept.len() == self.keep {
                self.bound = b;
            }
        }
    }

    /// The percentile: the largest of the `keep` smallest (kept) values.
    fn value(mut self) -> f32 {
        self.shrink();
        let v = self
            .kept
            .iter()
            .copied()
            .max_by(|a, b| a.total_cmp(b))
            .unwrap_or(0.0);
        if self.negate {
            -v
        } else {
            v
        }
    }
}

/// Index in sorted order of the percentile reported for `n` values: the 95th where a big
/// value is bad, else the 5th.
fn percentile_at(n: usize, big_is_bad: bool) -> usize {
    let rank = if big_is_bad { 0.95 } else { 0.05 };
    ((rank * n.saturating_sub(1) as f64).round() as usize).min(n.saturating_sub(1))
}

/// The quality summary of `n` quads accumulated as they are made, in order, a chunk at a
/// time ([`QualityAcc::add_chunk`]): counts, minima, maxima, sums and the [`Tail`]s, so
/// nothing per quad is kept. Its summary is [`summary`]'s, the percentiles included.
#[derive(Debug)]
pub struct QualityAcc {
    n: usize,
    /// Per metric: min, max, sum, failing count.
    stats: [(f64, f64, f64, usize); METRICS.len()],
    failing_any: usize,
    tails: Vec<Tail>,
    gate: std::sync::Arc<Gate>,
}

/// The tails' bounds as they stand, for the threads making chunks: a value beyond its
/// metric's bound cannot be in the tail, so a chunk need not keep it (a bound read late is
/// only looser).
#[derive(Debug)]
pub struct Gate {
    limits: Limits,
    /// Per metric, the f32 bits of its tail's bound (in the tail's order: negated where a
    /// big value is bad).
    bounds: [std::sync::atomic::AtomicU32; METRICS.len()],
}

impl Gate {
    fn bound(&self, k: usize) -> f32 {
        f32::from_bits(self.bounds[k].load(std::sync::atomic::Ordering::Relaxed))
    }
}

/// One chunk of quads' metrics, made on any thread, to add to a [`QualityAcc`] in order.
pub struct QualityChunk {
    stats: [(f64, f64, f64, usize); METRICS.len()],
    failing_any: usize,
    /// Per metric, the chunk's values that passed the gate (in the tail's order).
    kept: Vec<Vec<f32>>,
    /// D of every quad of the chunk (the glTF colours).
    distortion: Vec<f32>,
}

impl QualityChunk {
    /// The metrics of `quads` against the gate's limits, keeping the values the gate lets by.
    pub fn of(quads: impl Iterator<Item = QuadQuality>, gate: &Gate) -> Self {
        const K: usize = METRICS.len();
        let bounds: [f32; K] = std::array::from_fn(|k| gate.bound(k));
        // the table read once: a sign that turns a big-is-bad metric into a small-is-bad key
        // (the tails' order), each limit with it
        let sign: [f64; K] =
            std::array::from_fn(|k| if METRICS[k].big_is_bad { -1.0 } else { 1.0 });
        let bar: [f64; K] = std::array::from_fn(|k| sign[k] * gate.limits.0[k]);
        let (mut lo, mut hi, mut sum, mut fails) =
            ([f64::INFINITY; K], [f64::NEG_INFINITY; K], [0.0; K], [0; K]);
        let mut kept: Vec<Vec<f32>> = vec![vec![]; K];
        let mut distortion = Vec::with_capacity(quads.size_hint().0);
        let mut failing_any = 0;
        for q in quads {
            let v = q.values();
            distortion.push(q.distortion as f32);
            let mut passes = true;
            for k in 0..K {
                let key = sign[k] * v[k];
                // failing when beyond the limit (NaN is not, for the metric's own count), and
                // passing when within it (NaN is not: Limits::passes)
                passes &= key >= bar[k];
                fails[k] += usize::from(key < bar[k]);
                (lo[k], hi[k], sum[k]) = (lo[k].min(v[k]), hi[k].max(v[k]), sum[k] + v[k]);
                let key = key as f32;
                if key.total_cmp(&bounds[k]).is_le() {
                    kept[k].push(key);
                }
            }
            failing_any += usize::from(!passes);
        }
        QualityChunk {
            stats: std::array::from_fn(|k| (lo[k], hi[k], sum[k], fails[k])),
            failing_any,
            kept,
            distortion,
        }
    }

    /// D of the chunk's quads (the glTF colours).
    pub fn distortion(&self) -> &[f32] {
        &self.distortion
    }
}

impl QualityAcc {
    /// An empty summary of `n` quads (the percentiles' ranks follow from `n`).
    pub fn new(n: usize, limits: &Limits) -> Self {
        let tails: Vec<Tail> = METRICS.iter().map(|m| Tail::new(n, m.big_is_bad)).collect();
        let gate = Gate {
            limits: *limits,
            bounds: std::array::from_fn(|k| tails[k].bound.to_bits().into()),
        };
        QualityAcc {
            n,
            stats: [(f64::INFINITY, f64::NEG_INFINITY, 0.0, 0); METRICS.len()],
            failing_any: 0,
            tails,
            gate: std::sync::Arc::new(gate),
        }
    }

    /// What the threads making chunks read ([`QualityChunk::of`]).
    pub fn gate(&self) -> std::sync::Arc<Gate> {
        self.gate.clone()
    }

    /// Add the next chunk's metrics.
    pub fn add_chunk(&mut self, c: &QualityChunk) {
        for k in 0..METRICS.len() {
            let (x, y) = (self.stats[k], c.stats[k]);
            self.stats[k] = (x.0.min(y.0), x.1.max(y.1), x.2 + y.2, x.3 + y.3);
            let tail = &mut self.tails[k];
            for &v in &c.kept[k] {
                tail.push_key(v);
            }
            self.gate.bounds[k].store(tail.bound.to_bits(), std::sync::atomic::Ordering::Relaxed);
        }
        self.failing_any += c.failing_any;
    }

    /// The summary of the `n` quads added.
    pub fn finish(self) -> QualitySummary {
        let n = self.n;
        let metrics = METRICS
            .iter()
            .zip(self.stats)
            .zip(self.tails)
            .map(|((m, (min, max, sum, failing)), tail)| {
                let summary = if n == 0 {
                    MetricSummary::default()
                } else {
                    MetricSummary {
                        min,
                        mean: sum / n as f64,
                        max,
                        percentile: tail.value() as f64,
                        percentile_rank: if m.big_is_bad { 95 } else { 5 },
                        failing,
                    }
                };
                (m.key, summary)
            })
            .collect();
        QualitySummary {
            elements: n,
            failing_any: self.failing_any,
            metrics,
        }
    }
}

/// Quads per chunk of a quality summary.
const QUALITY_CHUNK: usize = 16 * 1024;

/// Summarise the quality of `n` quads, quad `k`'s being `quality_of(k)`, against `limits`,
/// without keeping the quads' qualities: chunks are measured in parallel and added in order
/// to a [`QualityAcc`]. Also gives D of every quad (the glTF colours).
/// Equal to [`summary`] but for the percentiles' last digits (they are of f32 values).
pub fn summarise_quads(
    n: usize,
    quality_of: impl Fn(usize) -> QuadQuality + Sync,
    limits: &Limits,
) -> (QualitySummary, Vec<f32>) {
    let mut acc = QualityAcc::new(n, limits);
    let gate = acc.gate();
    let mut distortion = Vec::with_capacity(n);
    let make = |c: usize| {
        let r = c * QUALITY_CHUNK..((c + 1) * QUALITY_CHUNK).min(n);
        QualityChunk::of(r.map(&quality_of), &gate)
    };
    let take = |c: QualityChunk| -> Result<(), ()> {
        acc.add_chunk(&c);
        distortion.extend_from_slice(c.distortion());
        Ok(())
    };
    let _ = crate::par::ordered(n.div_ceil(QUALITY_CHUNK), make, take);
    (acc.finish(), distortion)
}

/// Summarise the quality of `quads` against `limits` (as [`summarise_quads`]).
pub fn summary(quads: &[QuadQuality], limits: &Limits) -> QualitySummary {
    summarise_quads(quads.len(), |k| quads[k], limits).0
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

/// The metrics that apply to triangles, with their fixed limits.
pub fn tri_metrics() -> impl Iterator<Item = (&'static MetricDef, fn(&TriQuality) -> f64, f64)> {
    METRICS
        .iter()
        .filter_map(|m| Some((m, m.of_tri?, m.tri_limit?)))
}

/// true when the triangle meets every triangle limit.
pub fn tri_passes(t: &TriQuality) -> bool {
    tri_metrics().all(|(m, f, l)| m.passes(f(t), l))
}

/// Summarise triangles against the table's triangle limits.
pub fn tri_summary(tris: &[TriQuality]) -> TriSummary {
    QualitySummary {
        elements: tris.len(),
        failing_any: tris.iter().filter(|t| !tri_passes(t)).count(),
        metrics: tri_metrics()
            .map(|(m, f, l)| (m.key, summarise_metric(m, tris.iter().map(f).collect(), l)))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The tails give the percentile a full selection gives, in any order of values,
        /// with ties and NaN, for either end and any count.
        #[test]
        fn a_tail_gives_the_selected_percentile(
            values in proptest::collection::vec(
                prop_oneof![8 => -1e3f32..1e3, 1 => Just(0.5f32), 1 => Just(f32::NAN)],
                1..3000,
            ),
            big_is_bad: bool,
            sorted: Option<bool>,
        ) {
            let mut values = values;
            if let Some(up) = sorted {
                values.sort_by(f32::total_cmp);
                if !up {
                    values.reverse();
                }
            }
            let mut tail = Tail::new(values.len(), big_is_bad);
            for &v in &values {
                tail.push(v);
            }
            let mut all = values.clone();
            let at = percentile_at(all.len(), big_is_bad);
            let (_, want, _) = all.select_nth_unstable_by(at, f32::total_cmp);
            let got = tail.value();
            prop_assert!(got.total_cmp(want).is_eq(), "{got} against {want}");
        }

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
        assert!(!tri_passes(&q));
        let sliver = [DVec3::ZERO, DVec3::X, DVec3::new(0.5, 0.01, 0.0)];
        assert!(!tri_passes(&tri_quality(&sliver, Some(DVec3::Z))));
    }

    #[test]
    fn the_table_keeps_the_report_keys_and_defaults() {
        let keys: Vec<&str> = METRICS.iter().map(|m| m.key).collect();
        assert_eq!(
            keys,
            [
                "distortion",
                "scaled_jacobian",
                "aspect_ratio",
                "skew_deg",
                "warp_deg",
                "taper",
                "min_angle_deg",
                "max_angle_deg"
            ]
        );
        let l: Limits = toml::from_str("max_skew = 30.0").unwrap();
        assert_eq!(l.0[3], 30.0);
        assert_eq!(l.0[0], 0.7);
        assert!(toml::from_str::<Limits>("max_skw = 30.0").is_err());
        let tri: Vec<&str> = tri_metrics().map(|(m, _, _)| m.key).collect();
        assert_eq!(
            tri,
            [
                "scaled_jacobian",
                "aspect_ratio",
                "min_angle_deg",
                "max_angle_deg"
            ]
        );
    }
}
