//! What a meshing run is asked to do ([`MeshOptions`]), checked before any work starts, and the
//! tolerances derived once from the element size ([`Tolerances`]).

use crate::error::{Error, Result};
use crate::mesh::quality::Limits;
use serde::Serialize;

/// How welds are honoured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// TFI, welds ignored.
    Plain,
    /// The paper's Fig. 5 baseline: plain TFI, then each weld takes its nearest free interior node.
    Snap,
    /// The paper's method: inverse Coons, soft points, re-seeded boundary, blended TFI, exact snap.
    Constrained,
}

impl Method {
    /// Every method, in the order `compare` lists them.
    pub const ALL: [Method; 3] = [Method::Plain, Method::Snap, Method::Constrained];

    /// The lowercase name, as in the report.
    pub fn name(self) -> &'static str {
        match self {
            Method::Plain => "plain",
            Method::Snap => "snap",
            Method::Constrained => "constrained",
        }
    }

    /// The method of that lowercase name.
    pub fn by_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }

    /// The method when none is asked for: the paper's with welds (or load points), plain TFI
    /// without.
    pub fn default_for(has_welds: bool) -> Method {
        if has_welds {
            Method::Constrained
        } else {
            Method::Plain
        }
    }
}

/// Options of one meshing run. Lengths are in the model's units (mm for cadquery files).
#[derive(Clone, Debug)]
pub struct MeshOptions {
    /// Target element size (default: none; `size` or `counts` must be given).
    pub size: Option<f64>,
    /// Element counts (along P/Q, along R/S); overrides `size` for the counts.
    pub counts: Option<(usize, usize)>,
    /// Loop vertex indices of the corners (3 or 4); default: picked by angle.
    pub corners: Option<Vec<usize>>,
    /// Default [`Method::Plain`].
    pub method: Method,
    /// Soft points closer than this merge (default 0.5 × size).
    pub merge_tol: Option<f64>,
    /// Welds farther than this from the surface are refused (default 0.5 × size).
    pub weld_tol: Option<f64>,
    /// A weld this near its node is `on-node` (default 1e-6 × size).
    pub node_tol: Option<f64>,
    /// A weld nearer the face boundary than this takes the boundary node at its foot instead of
    /// a sliver row of elements (default 0.25 × size).
    pub edge_tol: Option<f64>,
    /// Skip (and report) bad welds instead of failing (default false).
    pub skip_bad_welds: bool,
    /// Refuse meshes with more nodes than this, per face (default 20 000 000).
    pub max_nodes: usize,
    /// What becomes of a face no block layout covers (default [`Fallback::Quad`]).
    pub fallback: Fallback,
    /// Split faces one map would mesh badly into mapped blocks: O-grids of faces without four
    /// real corners, rings of faces with one hole (default true; needs `size`).
    pub blocks: bool,
    /// Sweeps of constrained smoothing round the welds whose nodes were dragged (0 = off;
    /// default [`MeshOptions::DEFAULT_SMOOTH`]).
    pub smooth: usize,
    /// Quality limits for the report (default [`Limits::default`]).
    pub limits: Limits,
    /// Counts fixed per chain: a chain through a side whose middle (arc fraction 0.5 of the
    /// face's own side) is within 1e-9 × size of the point has that count, or more where its
    /// soft points need more (a hex block's L, M, N; default none).
    pub chain_counts: Vec<(glam::DVec3, usize)>,
    /// Faces (file indices) meshed by the all-quad fill whatever they are, fitted to their
    /// meshed neighbours' nodes: a sweep's source (docs/method.md, "Sweeps"; default none).
    pub fill: Vec<usize>,
    /// Sides, each by its middle and the end it runs from, joined into one chain per group
    /// though they share no edge: a sweep's sides along it, so that every linking wall has the
    /// same layers (docs/method.md, "Sweeps").
    pub join_chains: Vec<Vec<[glam::DVec3; 2]>>,
    /// Concave cuts may end on a shared edge and run on through the neighbours as chords
    /// (docs/method.md, "Concave cuts"): a sweep's walls, whose chords end where the target
    /// is left out. Off by default: round a closed body the chords come back (default false).
    pub concave_chords: bool,
    /// Which surface of a sheet solid is meshed (default [`Skin::Mid`]; docs/method.md,
    /// "Sheet solids"). A shell that is not a sheet solid is meshed face by face whatever it is.
    pub skin: Skin,
}

/// The surface of a sheet solid (two skins at a thickness t joined by narrow strips) that is
/// meshed: its mid-surface, one of its skins, or every face as it is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Skin {
    /// The mid-surface: the outer skin's mesh moved t/2 inward, node by node.
    #[default]
    Mid,
    /// The skin of the larger area.
    Outer,
    /// The skin of the smaller area.
    Inner,
    /// Every face of the solid, skins and strips (no sheet recognised).
    All,
}

impl Skin {
    pub const ALL: [Skin; 4] = [Skin::Mid, Skin::Outer, Skin::Inner, Skin::All];

    /// The skin of that [`Skin::name`].
    pub fn named(name: &str) -> Option<Skin> {
        Skin::ALL.into_iter().find(|s| s.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Skin::Mid => "mid",
            Skin::Outer => "outer",
            Skin::Inner => "inner",
            Skin::All => "all",
        }
    }
}

/// What becomes of a face that no block layout covers (docs/method.md, "The all-quad fill").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Fallback {
    /// Left out and named (exit 3).
    None,
    /// The all-quad fill, conforming to its neighbours.
    #[default]
    Quad,
    /// The triangle fallback, conforming to its neighbours.
    Tri,
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions {
            size: None,
            counts: None,
            corners: None,
            method: Method::Plain,
            merge_tol: None,
            weld_tol: None,
            node_tol: None,
            edge_tol: None,
            skip_bad_welds: false,
            max_nodes: 20_000_000,
            fallback: Fallback::Quad,
            blocks: true,
            smooth: MeshOptions::DEFAULT_SMOOTH,
            limits: Limits::default(),
            chain_counts: vec![],
            fill: vec![],
            join_chains: vec![],
            concave_chords: false,
            skin: Skin::Mid,
        }
    }
}

/// Sides (and boundary nodes) of neighbouring faces this close, relative to the shell's
/// largest side (the diagonal for nodes), are one. CAD kernels leave gaps at vertices up to
/// their vertex tolerance: OpenCASCADE's fillets and corner blends about 1e-3 mm on a 400 mm
/// pan, so the tolerance is 1e-5, not round-off.
pub const JOIN_TOL: f64 = 1e-5;

/// Ends of pieces on one chain closer than this × the element size are one node: two faces'
/// arc-length fractions of what is one CAD vertex differ by the CAD's tolerances (0.01 mm on
/// the stamped pan), and keeping both would leave an element that thin.
pub const END_MERGE: f64 = 0.004;

/// A weld within this many element sizes of a boundary node takes that node where a node of
/// its own would sit too near the boundary (the 3-sided faces, the fills): pulling an interior
/// node onto a face corner turns its quads over, and a node of its own so near the boundary
/// leaves the elements between them thin. Reported `on-boundary`.
pub const ON_BOUNDARY: f64 = 0.25;

/// Lengths derived once from a face's element size (docs/method.md, "Tolerances").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// The element size they were derived from.
    pub size: f64,
    /// Soft points closer than this (3D, on the longer side) merge: `merge_tol` or 0.5 × size.
    pub merge: f64,
    /// Welds farther than this from the surface are refused: `weld_tol` or 0.5 × size.
    pub weld: f64,
    /// A weld nearer a side than this (3D) takes the boundary node at its foot: `edge_tol` or
    /// 0.25 × size.
    pub edge: f64,
    /// A weld this near its node is on it: `node_tol` or 1e-6 × size.
    pub node: f64,
}

impl Tolerances {
    /// The tolerances of `opts` for a face meshed at element size `size`.
    pub fn for_size(size: f64, opts: &MeshOptions) -> Tolerances {
        Tolerances {
            size,
            merge: opts.merge_tol.unwrap_or(0.5 * size),
            weld: opts.weld_tol.unwrap_or(0.5 * size),
            edge: opts.edge_tol.unwrap_or(0.25 * size),
            node: opts.node_tol.unwrap_or(1e-6 * size),
        }
    }
}

impl MeshOptions {
    /// Smoothing sweeps by default (docs/method.md, "Constrained smoothing").
    pub const DEFAULT_SMOOTH: usize = 20;

    /// The element size of a face whose opposite-side pairs have mean lengths `lens`: `size`, or
    /// with `counts` M,N the mean of the two lengths over their counts.
    pub fn element_size(&self, lens: &[f64; 2]) -> Result<f64> {
        if let Some(s) = self.size {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::Options(format!(
                    "size must be a positive number, got {s}"
                )));
            }
            return Ok(s);
        }
        if let Some((m, n)) = self.counts {
            if m == 0 || n == 0 {
                return Err(Error::Options(format!(
                    "counts must be positive, got {m},{n}"
                )));
            }
            return Ok(0.5 * (lens[0] / m as f64 + lens[1] / n as f64));
        }
        Err(Error::Options("give a size or counts M,N".into()))
    }

    /// Refuse options that cannot mesh anything: call before reading any file.
    pub fn validate(&self) -> Result<()> {
        self.element_size(&[1.0, 1.0])?;
        for (name, v) in [
            ("merge_tol", self.merge_tol),
            ("weld_tol", self.weld_tol),
            ("node_tol", self.node_tol),
            ("edge_tol", self.edge_tol),
        ] {
            if let Some(v) = v {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(Error::Options(format!(
                        "{name} must be a non-negative number, got {v}"
                    )));
                }
            }
        }
        Ok(())
    }

    /// The same options with another method.
    pub fn with_method(&self, method: Method) -> MeshOptions {
        MeshOptions {
            method,
            ..self.clone()
        }
    }
}
