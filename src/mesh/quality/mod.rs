//! Per-element quality in 3D (docs/method.md, "Element quality"), the one table of metric
//! definitions ([`METRICS`]) that limits, summaries, the report, the VTU writer and the CLI's
//! flags all read; the kernels (`kernel.rs`) and the summaries (`summary.rs`). Works on points:
//! the mesh asks it, never the reverse.

use serde::Serialize;

mod kernel;
mod summary;

pub use kernel::*;
pub use summary::*;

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

#[cfg(test)]
mod tests {
    use super::*;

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
