//! What happened to each face and weld: the records of the JSON report, built by the face
//! meshers and the fill, gathered by the shell.

use crate::cad::welds::Weld;
use crate::error::{Error, Result};
use crate::geometry::model::Face;
use crate::mesh::quality::{QualitySummary, TriSummary};
use serde::Serialize;
use std::collections::BTreeMap;

/// How a face ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FaceStatus {
    /// Meshed: mapped with quads, or filled with triangles (`triangles > 0`).
    Ok,
    /// Not mappable (a hole, no 3 or 4 corners) and not filled.
    Unmappable,
    /// Any other error (a bad weld, too many nodes, an internal error).
    Failed,
}

impl FaceStatus {
    /// The name in the report and the batch summary.
    pub fn name(self) -> &'static str {
        match self {
            FaceStatus::Ok => "ok",
            FaceStatus::Unmappable => "unmappable",
            FaceStatus::Failed => "failed",
        }
    }
}

/// Where a weld ended up (docs/method.md, "Weld placement").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Placement {
    /// On its node, within the node tolerance.
    OnNode,
    /// Its node is shared with other welds (their soft points merged): it sits at the group's
    /// average location, `node_distance` from this weld.
    Merged,
    /// Nearer the face boundary than the edge tolerance: its node is the boundary node at its
    /// foot, `node_distance` (about its distance to the edge) away.
    OnBoundary,
}

/// How many welds of a face (or a file) ended up each way.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PlacementCounts {
    pub on_node: usize,
    pub merged: usize,
    pub on_boundary: usize,
    pub skipped: usize,
}

impl PlacementCounts {
    /// Welds on a node or at the boundary at their foot: what a strict run accepts.
    pub fn honoured(&self) -> usize {
        self.on_node + self.on_boundary
    }

    pub fn add(&mut self, o: &PlacementCounts) {
        self.on_node += o.on_node;
        self.merged += o.merged;
        self.on_boundary += o.on_boundary;
        self.skipped += o.skipped;
    }

    /// `4 on-node, 1 merged, 0 on-boundary, 0 skipped`.
    pub fn text(&self) -> String {
        format!(
            "{} on-node, {} merged, {} on-boundary, {} skipped",
            self.on_node, self.merged, self.on_boundary, self.skipped
        )
    }
}

/// What happened to one weld.
#[derive(Clone, Debug, Serialize)]
pub struct WeldReport {
    pub id: String,
    /// Global 0-based node index (in the written OBJ's vertex order); the JSON report gives
    /// the decks' 1-based id (BDF GRID, INP *NODE, msh node tag, OBJ vertex number).
    #[serde(serialize_with = "one_based")]
    pub node: usize,
    /// Distance from the weld to the surface.
    pub offset: f64,
    /// Coons (s, t) of the weld (NaN on a filled face).
    pub st: [f64; 2],
    /// Newton iterations of the inverse Coons solve (paper eqns 11-16).
    pub iterations: usize,
    /// true when its soft point merged with another weld's.
    pub merged: bool,
    /// How far its node moved to take it (0 for an unmerged constrained weld).
    pub snap_distance: f64,
    /// Distance from the weld's surface point to its node in the final mesh.
    pub node_distance: f64,
    /// Another weld at the same spot shares this node.
    pub shared: bool,
    pub placement: Placement,
    /// The weld's diameter when its file gives one.
    pub diameter: Option<f64>,
    /// Distance from the weld to the face boundary (infinite where not measured).
    #[serde(serialize_with = "finite_or_null")]
    pub edge_distance: f64,
}

/// A 0-based node index as the 1-based id the decks, msh and OBJ use.
pub fn one_based<S: serde::Serializer>(n: &usize, s: S) -> std::result::Result<S::Ok, S::Error> {
    s.serialize_u64(*n as u64 + 1)
}

/// A length that may be infinite ("not measured") as a JSON number or null.
fn finite_or_null<S: serde::Serializer>(v: &f64, s: S) -> std::result::Result<S::Ok, S::Error> {
    if v.is_finite() {
        s.serialize_f64(*v)
    } else {
        s.serialize_none()
    }
}

/// A weld left out because `skip_bad_welds` was set.
#[derive(Clone, Debug, Serialize)]
pub struct SkippedWeld {
    pub id: String,
    pub reason: String,
}

/// How a face was meshed (docs/method.md): one map, one map with washers round its holes, the
/// tri-primitive split of a 3-sided face, or a fill.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaceLayout {
    Map,
    Washers,
    TriSplit,
    TriangleFill,
    QuadFill,
}

/// A hole's washer, as in the report: the hole (from 1, in the face's loop order after the
/// outer loop), its rows of quads and the nodes on its edge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct WasherReport {
    pub hole: usize,
    pub rings: usize,
    pub hole_nodes: usize,
}

/// Per-face result, as in the JSON report.
#[derive(Clone, Debug, Serialize)]
pub struct FaceReport {
    pub face: usize,
    pub step_id: Option<u64>,
    /// The block of the face this report is for (docs/method.md, "Blocks"): (number from 1, blocks).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub block: Option<(usize, usize)>,
    pub status: FaceStatus,
    /// How it was meshed (none when it was not).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layout: Option<FaceLayout>,
    /// Its holes' washers.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub washers: Vec<WasherReport>,
    pub sides: usize,
    pub nodes: usize,
    pub quads: usize,
    /// Triangles of a face filled by the triangle fallback (0 for a mapped face).
    pub triangles: usize,
    /// Elements along P/Q and along R/S (for a 3-sided face: its three sides).
    pub counts: Vec<usize>,
    pub welds: Vec<WeldReport>,
    pub skipped_welds: Vec<SkippedWeld>,
    /// How many of the face's welds ended up each way.
    pub weld_placements: PlacementCounts,
    /// Weld ids whose soft points merged, one list per merged group.
    pub merged_groups: Vec<Vec<String>>,
    pub warnings: Vec<String>,
    /// Element quality against the limits (quads).
    pub quality: QualitySummary,
    /// What the constrained smoothing did round the dragged weld nodes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub smoothing: Option<crate::tfi::smooth::SmoothStats>,
    /// Triangle quality of a filled face.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub triangle_quality: Option<TriSummary>,
    /// Wall time of the stages, milliseconds: analyse (boundary and sides), grid (seeding, TFI,
    /// snap and assembly), quality, fill.
    pub timings_ms: BTreeMap<String, f64>,
    /// Planned faces only: welds whose merged soft point inverts an element here, so the shell
    /// plan should keep them solo and mesh again.
    #[serde(skip)]
    pub needs_solo: Vec<String>,
}

impl FaceReport {
    /// A report of `face` with `status` and nothing else yet.
    pub fn new(face: &Face, status: FaceStatus) -> FaceReport {
        FaceReport {
            face: face.index,
            step_id: face.step_id,
            block: face.block,
            status,
            layout: None,
            washers: vec![],
            sides: 0,
            nodes: 0,
            quads: 0,
            triangles: 0,
            counts: vec![],
            welds: vec![],
            skipped_welds: vec![],
            weld_placements: PlacementCounts::default(),
            merged_groups: vec![],
            warnings: vec![],
            quality: QualitySummary::default(),
            smoothing: None,
            triangle_quality: None,
            timings_ms: Default::default(),
            needs_solo: vec![],
        }
    }

    /// The report of a face that could not be meshed.
    pub fn failed(face: &Face, e: &Error) -> FaceReport {
        let status = match e {
            Error::Unmappable { .. } => FaceStatus::Unmappable,
            _ => FaceStatus::Failed,
        };
        FaceReport {
            warnings: vec![e.to_string()],
            ..FaceReport::new(face, status)
        }
    }

    /// true when the face was meshed (mapped or filled).
    pub fn is_ok(&self) -> bool {
        self.status == FaceStatus::Ok
    }

    /// Count the welds' placements into `weld_placements`.
    pub fn count_placements(&mut self) {
        let mut c = PlacementCounts {
            skipped: self.skipped_welds.len(),
            ..Default::default()
        };
        for w in &self.welds {
            match w.placement {
                Placement::OnNode => c.on_node += 1,
                Placement::Merged => c.merged += 1,
                Placement::OnBoundary => c.on_boundary += 1,
            }
        }
        self.weld_placements = c;
    }

    /// Shift the weld nodes by `offset` (the face's mesh appended after others).
    pub fn shift_nodes(&mut self, offset: usize) {
        for w in &mut self.welds {
            w.node += offset;
        }
    }
}

/// The one skip-or-fail policy for welds that cannot be placed on a face: with `skip` each is
/// recorded (and warned about), else the first one is the face's error.
pub struct WeldSkips<'a> {
    face: &'a Face,
    skip: bool,
    pub skipped: Vec<SkippedWeld>,
    pub warnings: Vec<String>,
}

impl<'a> WeldSkips<'a> {
    pub fn new(face: &'a Face, skip: bool) -> WeldSkips<'a> {
        WeldSkips {
            face,
            skip,
            skipped: vec![],
            warnings: vec![],
        }
    }

    /// `weld` cannot be placed because of `what`: recorded when skipping, else the error.
    pub fn bad(&mut self, weld: &Weld, what: String) -> Result<()> {
        if !self.skip {
            return Err(Error::Weld {
                face: self.face.label(),
                weld: weld.id.clone(),
                what,
            });
        }
        self.warnings
            .push(format!("weld {} skipped: {what}", weld.id));
        self.skipped.push(SkippedWeld {
            id: weld.id.clone(),
            reason: what,
        });
        Ok(())
    }
}

/// A sheet solid as it was recognised and meshed (docs/method.md, "Sheet solids").
#[derive(Clone, Debug, Serialize)]
pub struct SheetReport {
    /// The surface meshed: `mid`, `outer` or `inner`.
    pub skin: crate::options::Skin,
    /// Thickness measured across the skins: smallest, mean and largest (model units).
    pub thickness: [f64; 3],
    /// The faces of the larger skin and of the smaller (0-based face indices).
    pub outer: Vec<usize>,
    pub inner: Vec<usize>,
    /// The narrow faces joining them (left out of the mesh).
    pub strips: Vec<usize>,
    /// Thickness at the mesh's nodes (mid-surface only): smallest and largest.
    pub node_thickness: Option<[f64; 2]>,
    /// Welds moved onto the skin meshed before meshing, and the farthest any of them was.
    pub welds_moved: usize,
    pub farthest_weld: f64,
}

impl SheetReport {
    /// Does the thickness vary by more than 10 % of its mean?
    pub fn tapered(&self) -> bool {
        let [lo, mean, hi] = self.thickness;
        hi - lo > 0.1 * mean
    }
}
