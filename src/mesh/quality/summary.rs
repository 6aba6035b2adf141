//! Summaries of a metric over many elements: min, mean, max, the percentile at the bad end
//! and the failing count, accumulated a chunk at a time without a column per metric
//! (docs/ARCHITECTURE.md, "Streaming").

use super::{tri_metrics, tri_passes, Limits, MetricDef, QuadQuality, TriQuality, METRICS};
use serde::Serialize;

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
    let _ = crate::util::par::ordered(n.div_ceil(QUALITY_CHUNK), make, take);
    (acc.finish(), distortion)
}

/// Summarise the quality of `quads` against `limits` (as [`summarise_quads`]).
pub fn summary(quads: &[QuadQuality], limits: &Limits) -> QualitySummary {
    summarise_quads(quads.len(), |k| quads[k], limits).0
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
    }
}
