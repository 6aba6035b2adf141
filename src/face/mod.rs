//! Mesh one face, alone or with the node parameters a shell plan gave it ([`FacePlan`]):
//! boundary analysis → sides → welds placed ([`welds`]) → a 4-sided map ([`four`]) or the
//! tri-primitive split ([`three`]) → quality. docs/ARCHITECTURE.md, "Face".

pub mod fill;
pub mod four;
pub mod three;
pub mod washer;
pub mod welds;

use crate::cad::welds::Weld;
use crate::error::{Error, Result};
use crate::geometry::model::Face;
use crate::mesh::{QuadMesh, WeldNode};
use crate::options::MeshOptions;
use crate::report::{FaceReport, FaceStatus, Placement, SkippedWeld, WeldReport};
use crate::tfi::coons::Coons;
use crate::tfi::sides::{analyse, Analysis, Sides};
use std::collections::HashMap;
use std::sync::Arc;
use welds::Placed;

/// Node parameters decided for a face by the shell plan, so that faces sharing edges conform.
#[derive(Clone, Debug)]
pub struct FacePlan {
    /// Node fractions along P and Q (m + 1).
    pub s: Vec<f64>,
    /// Node fractions along R and S (n + 1).
    pub t: Vec<f64>,
    /// The face's boundary analysis the plan was made from, so meshing need not redo it.
    pub analysis: Arc<Analysis>,
    /// Per pair (s, t): each weld's (index into the face's welds) fraction on the chain, where
    /// the plan put its soft point (merged, moved onto a piece's end or a corner): the weld's
    /// node is on the line there, not on whichever line is nearest the weld.
    pub weld_at: [HashMap<usize, f64>; 2],
    /// Neighbours that share only part of a side with this face (a vertex of one inside a
    /// side of the other): the plan cannot make the meshes conform there.
    pub warnings: Vec<String>,
}

/// Mesh one face. Welds are in model units; only those that project onto this face are used.
pub fn mesh_face(
    face: &Face,
    welds: &[Weld],
    opts: &MeshOptions,
) -> Result<(QuadMesh, FaceReport)> {
    mesh_face_planned(face, welds, opts, None)
}

/// Mesh one face, with its side node parameters given by a shell plan when `plan` is Some.
pub fn mesh_face_planned(
    face: &Face,
    welds: &[Weld],
    opts: &MeshOptions,
    plan: Option<&FacePlan>,
) -> Result<(QuadMesh, FaceReport)> {
    if opts.fill.contains(&face.index) {
        return Err(Error::Unmappable {
            face: face.label(),
            what: "filled to fit its meshed neighbours".into(),
        });
    }
    let t0 = std::time::Instant::now();
    let an = match plan {
        Some(p) => (*p.analysis).clone(),
        None => analyse(face, opts.corners.as_deref()),
    };
    let t_analyse = ms_since(t0);
    let mut an = an;
    let inner = std::mem::take(&mut an.inner);
    let mut ctx = FaceContext::new(face, welds, opts, &an);
    if let Some(what) = an.folds.clone() {
        return Err(Error::Unmappable {
            face: face.label(),
            what,
        });
    }
    // a face with holes is mapped with washers round them when its outer loop is 4-sided
    let sides = match (an.sides, an.host) {
        (Ok(s), _) => s,
        (Err(why), Ok(host @ Sides::Four { .. })) if an.holes > 0 => {
            ctx.inner = &inner;
            let _ = why;
            host
        }
        (Err(what), _) => {
            return Err(Error::Unmappable {
                face: face.label(),
                what,
            })
        }
    };
    let (mut mesh, mut report) = match sides {
        Sides::Four { p, q, r, s, .. } => {
            let lens = [
                0.5 * (p.length() + q.length()),
                0.5 * (r.length() + s.length()),
            ];
            let size = opts.element_size(&lens)?;
            four::mesh_four(&ctx, Coons::new(p, q, r, s), plan, size)
        }
        Sides::Three { sides, .. } => {
            let lens: Vec<f64> = sides.iter().map(|c| c.length()).collect();
            let size = opts.element_size(&[lens[0], 0.5 * (lens[1] + lens[2])])?;
            three::mesh_three(&ctx, sides, size)
        }
    }?;
    // no layout may leave an inverted quad (docs/method.md, "Mesh invariants"); snapping is
    // the baseline that drags nodes, left as it is
    if opts.method != crate::options::Method::Snap {
        crate::mesh::relax::repair(&mut mesh, face.surface.as_ref());
    }
    let t_grid = ms_since(t0) - t_analyse;
    if let Some(p) = plan {
        report.warnings.extend(p.warnings.iter().cloned());
    }
    if an.outer.max_deviation > 1e-3 * an.size {
        // accepted within the file's own tolerance (sides::gap_tolerance): the boundary's
        // nodes are on the edges (shared with the neighbours), the others on the surface
        report.warnings.push(format!(
            "{}: its boundary is {:.3e} off its surface, within {} times the file's tolerance {:.1e}: boundary nodes on the edges, the others on the surface",
            face.label(),
            an.outer.max_deviation,
            crate::tfi::sides::FILE_GAPS,
            face.tolerance
        ));
    }
    // summarised, not kept: 64 bytes a quad that the writers do not need; D is kept as f32
    // for the glTF colours, VTU computes its own
    (report.quality, mesh.distortion) = mesh.quality_summary(&opts.limits);
    let t_quality = ms_since(t0) - t_analyse - t_grid;
    report.timings_ms = [
        ("analyse", t_analyse),
        ("grid", t_grid),
        ("quality", t_quality),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    Ok((mesh, report))
}

/// Milliseconds since `t0`.
pub(crate) fn ms_since(t0: std::time::Instant) -> f64 {
    t0.elapsed().as_secs_f64() * 1e3
}

/// What the 4- and 3-sided meshers share about the face at hand.
pub(crate) struct FaceContext<'a> {
    pub face: &'a Face,
    pub welds: &'a [Weld],
    pub opts: &'a MeshOptions,
    /// +1 when the face's outside is the surface normal's side, −1 otherwise.
    pub outward: f64,
    /// 3D diagonal of the boundary's bounding box.
    pub face_size: f64,
    /// Grid nodes closer than this are one node (seams, tri-primitive spokes).
    pub dedup_tol: f64,
    /// The face's holes, counter-clockwise in (u,v): each gets a washer (4-sided faces only).
    pub inner: &'a [crate::geometry::param::SampledLoop],
}

impl<'a> FaceContext<'a> {
    pub fn new(face: &'a Face, welds: &'a [Weld], opts: &'a MeshOptions, an: &Analysis) -> Self {
        FaceContext {
            face,
            welds,
            opts,
            outward: if face.orientation { 1.0 } else { -1.0 },
            face_size: an.size,
            dedup_tol: 1e-7 * an.size,
            inner: &[],
        }
    }

    /// Refuse a mesh of more than `max_nodes` nodes before building it.
    pub fn check_nodes(&self, nodes: usize) -> Result<()> {
        if nodes > self.opts.max_nodes {
            return Err(Error::TooManyNodes {
                face: self.face.label(),
                nodes,
                max: self.opts.max_nodes,
            });
        }
        Ok(())
    }
}

/// The block name of a face in every output file: `face{index}_step{id}`.
pub fn face_name(face: &Face) -> String {
    block_name(face.index, face.step_id, face.block)
}

/// [`face_name`] from a face's index, STEP id and block (as a report gives them).
pub fn block_name(index: usize, step_id: Option<u64>, block: Option<(usize, usize)>) -> String {
    let name = match step_id {
        Some(id) => format!("face{index}_step{id}"),
        None => format!("face{index}"),
    };
    match block {
        Some((k, _)) => format!("{name}_block{k}"),
        None => name,
    }
}

/// A weld given a node: which placed weld, its node (in the face's grid or mesh), how far
/// the node moved to take it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Assigned {
    pub placed: usize,
    pub node: usize,
    pub moved: f64,
}

/// What a mesher decided about the welds, for the report.
pub(crate) struct Outcome {
    pub placed: Vec<Placed>,
    pub assigned: Vec<Assigned>,
    /// Per placed weld: its soft point merged with another's.
    pub merged: Vec<bool>,
    pub merged_groups: Vec<Vec<String>>,
    pub skipped: Vec<SkippedWeld>,
    pub warnings: Vec<String>,
    pub counts: Vec<usize>,
    pub sides: usize,
    /// A weld this near its node is on it.
    pub node_tol: f64,
}

/// The face's report, and its weld nodes in `mesh`; `map` takes an assigned node to the mesh's
/// (empty: the identity).
pub(crate) fn finish(
    ctx: &FaceContext,
    out: Outcome,
    map: &[usize],
    mesh: &mut QuadMesh,
) -> FaceReport {
    let node_of = |n: usize| if map.is_empty() { n } else { map[n] };
    let mut per_node: std::collections::HashMap<usize, usize> = Default::default();
    for a in &out.assigned {
        *per_node.entry(node_of(a.node)).or_default() += 1;
    }
    let mut reports = Vec::with_capacity(out.assigned.len());
    for a in &out.assigned {
        let pl = &out.placed[a.placed];
        let node = node_of(a.node);
        let id = ctx.welds[pl.weld].id.clone();
        let node_distance = mesh.nodes[node].distance(pl.point);
        let placement = if node_distance <= out.node_tol {
            Placement::OnNode
        } else if pl.on_side.iter().any(|&b| b) {
            Placement::OnBoundary
        } else {
            Placement::Merged
        };
        mesh.welds.push(WeldNode {
            id: id.clone(),
            node,
            position: pl.point,
        });
        reports.push(WeldReport {
            id,
            node,
            offset: pl.offset,
            st: [pl.st.x, pl.st.y],
            iterations: pl.iterations,
            merged: out.merged.get(a.placed).copied().unwrap_or(false),
            snap_distance: a.moved,
            node_distance,
            shared: per_node.get(&node).copied().unwrap_or(0) > 1,
            placement,
            diameter: ctx.welds[pl.weld].diameter,
            edge_distance: pl.edge_distance,
        });
    }
    let mut report = FaceReport {
        layout: Some(if out.sides == 3 {
            crate::report::FaceLayout::TriSplit
        } else {
            crate::report::FaceLayout::Map
        }),
        sides: out.sides,
        nodes: mesh.nodes.len(),
        quads: mesh.quads.len(),
        counts: out.counts,
        welds: reports,
        skipped_welds: out.skipped,
        merged_groups: out.merged_groups,
        warnings: out.warnings,
        ..FaceReport::new(ctx.face, FaceStatus::Ok)
    };
    report.count_placements();
    report
}
