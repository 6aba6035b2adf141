//! Mesh a shell: welds to faces ([`assign`]), one plan of counts over the chains of opposite
//! sides ([`plan`], [`chains`], [`partial`]), every face meshed by [`crate::face`] (planned
//! again while a merged soft point would invert an element), faces that cannot be mapped
//! filled with triangles ([`crate::face::fill`]), shared nodes merged, every weld audited.
//! docs/ARCHITECTURE.md, "Shell".

pub mod assign;
mod block_corners;
pub mod chains;
mod conform;
pub mod deferred;
pub mod partial;
pub mod plan;

pub use assign::{assign_welds, nearest_nodes, weld_offsets, welds_on_selected};
pub use plan::{plan_shell, plan_shell_solo};

use crate::cad::welds::Weld;
use crate::error::{panic_message, Error, Result};
use crate::face::fill::{fill_face, fill_quads, FillOptions};
use crate::face::{mesh_face_planned, ms_since};
use crate::geometry::model::Face;
use crate::mesh::quality::{tri_summary, QualitySummary, TriSummary};
use crate::mesh::QuadMesh;
use crate::options::{Fallback, MeshOptions, Method};
use crate::report::{FaceReport, PlacementCounts};
use crate::tfi::counts::fill_size;
use conform::{parity_bump, refill_misfits, snap_to_vertices, Misfits, PARITY_ROUNDS};
use glam::DVec3;
use std::collections::BTreeSet;

/// A meshed shell: one mesh of every face that meshed, a report per face in face order.
#[derive(Debug)]
pub struct ShellMesh {
    pub method: Method,
    /// Smoothing sweeps asked for (constrained only).
    pub smooth: usize,
    pub mesh: QuadMesh,
    pub reports: Vec<FaceReport>,
    /// Faces that could not be meshed (the others were), one error each.
    pub failed: Vec<Error>,
    /// Quality of every quad against the limits.
    pub summary: QualitySummary,
    /// Largest distance from a weld to its nearest node (plain) or to its node.
    pub weld_to_node: f64,
    /// Largest distance a node moved to take a weld.
    pub max_snap: f64,
    /// Wall time of the shell plans (every face's boundary analysis and the chains), ms.
    pub plan_ms: f64,
    /// The sheet solid whose mid-surface or skin this is (docs/method.md, "Sheet solids"); None
    /// for faces meshed as they are.
    pub sheet: Option<crate::report::SheetReport>,
}

/// The quality of the face reports whose block is among `which` (indices into
/// `mesh.blocks`), measured again on `mesh` once its nodes moved; a report finds its block by
/// name ([`crate::face::block_name`]).
pub(crate) fn remeasure_blocks(
    mesh: &QuadMesh,
    reports: &mut [FaceReport],
    which: impl IntoIterator<Item = usize>,
    opts: &MeshOptions,
) {
    let names: std::collections::HashMap<&str, usize> = which
        .into_iter()
        .map(|b| (mesh.blocks[b].name.as_str(), b))
        .collect();
    for r in reports.iter_mut().filter(|r| r.is_ok()) {
        let name = crate::face::block_name(r.face, r.step_id, r.block);
        if let Some(&b) = names.get(name.as_str()) {
            r.quality = mesh.quads_summary(mesh.blocks[b].quads.clone(), &opts.limits);
        }
    }
}

impl ShellMesh {
    /// A sheet solid's measured mean thickness (None for faces meshed as they are): what
    /// its decks take unless a thickness is given.
    pub fn measured_thickness(&self) -> Option<f64> {
        self.sheet.as_ref().map(|s| s.thickness[1])
    }

    /// Nodes, quads and triangles of the shell: its mesh's, or its reports' when the mesh was
    /// written as it was made and not kept (a deferred grid, [`deferred`]).
    pub fn counts(&self) -> [usize; 3] {
        let m = &self.mesh;
        if m.nodes.is_empty() && !self.reports.is_empty() {
            let sum = |f: fn(&FaceReport) -> usize| self.reports.iter().map(f).sum();
            [sum(|r| r.nodes), sum(|r| r.quads), sum(|r| r.triangles)]
        } else {
            [m.nodes.len(), m.quads.len(), m.tris.len()]
        }
    }

    /// Quality of the triangles of filled faces, if there are any.
    pub fn triangle_summary(&self) -> Option<TriSummary> {
        (!self.mesh.tris.is_empty()).then(|| tri_summary(&self.mesh.tri_quality()))
    }

    /// `plain`, `snap`, `constrained` or `constrained+smooth`.
    pub fn label(&self) -> String {
        match self.method {
            Method::Constrained if self.smooth > 0 => "constrained+smooth".into(),
            m => m.name().into(),
        }
    }

    /// How the shell's welds ended up, over every face.
    pub fn placements(&self) -> PlacementCounts {
        let mut c = PlacementCounts::default();
        for r in &self.reports {
            c.add(&r.weld_placements);
        }
        c
    }

    /// The farthest a weld is from its node.
    pub fn farthest_weld(&self) -> f64 {
        self.reports
            .iter()
            .flat_map(|r| &r.welds)
            .map(|w| w.node_distance)
            .fold(0.0, f64::max)
    }

    /// What a strict run refuses: welds merged or skipped, elements failing the limits.
    pub fn strict_violations(&self) -> Vec<String> {
        let c = self.placements();
        let mut out = vec![];
        if c.merged + c.skipped > 0 {
            out.push(format!(
                "{} weld(s) merged and {} skipped (farthest weld {:.4} from its node)",
                c.merged,
                c.skipped,
                self.farthest_weld()
            ));
        }
        let tri_failing = self.triangle_summary().map_or(0, |t| t.failing_any);
        if self.summary.failing_any + tri_failing > 0 {
            out.push(format!(
                "{} element(s) fail the quality limits",
                self.summary.failing_any + tri_failing
            ));
        }
        out
    }

    /// A shell none of whose faces meshed, `e` the first face's reason (each other face is
    /// reported as not meshed with it).
    pub fn unmeshed(faces: &[&Face], e: Error, opts: &MeshOptions) -> ShellMesh {
        let reports = faces
            .iter()
            .map(|f| match &e {
                Error::Unmappable { face, .. } | Error::Internal { face, .. }
                    if *face == f.label() =>
                {
                    FaceReport::failed(f, &e)
                }
                _ => FaceReport::failed(
                    f,
                    &Error::Unmappable {
                        face: f.label(),
                        what: "not meshed (no face of its part meshed)".into(),
                    },
                ),
            })
            .collect();
        ShellMesh {
            method: opts.method,
            smooth: opts.smooth,
            mesh: QuadMesh::default(),
            reports,
            failed: vec![e],
            summary: QualitySummary::default(),
            weld_to_node: 0.0,
            max_snap: 0.0,
            plan_ms: 0.0,
            sheet: None,
        }
    }

    /// Faces meshed (mapped or filled).
    pub fn meshed(&self) -> usize {
        self.reports.iter().filter(|r| r.is_ok()).count()
    }
}

/// Mesh `faces` (a shell, or any selection of a file's faces) with `welds` given in model
/// units: each weld goes to the face it lies on. One face's failure is that face's report
/// (and an entry of `failed`); the result is an error only when no face meshed, or when the
/// only face failed.
pub fn mesh_shell(faces: &[&Face], welds: &[Weld], opts: &MeshOptions) -> Result<ShellMesh> {
    let split = match opts.corners {
        // a face to fill is filled whole
        None if opts.blocks => {
            let (fill, rest): (Vec<&Face>, Vec<&Face>) =
                faces.iter().partition(|f| opts.fill.contains(&f.index));
            let mut split = crate::blocks::split_faces_with(&rest, opts.size, opts.concave_chords);
            split.extend(fill.into_iter().cloned());
            split
        }
        _ => faces.iter().map(|&f| f.clone()).collect(),
    };
    let faces: Vec<&Face> = split.iter().collect();
    let faces = &faces[..];
    let per_face = assign_welds(faces, welds);
    let (mut results, mut plan_ms) = mesh_until_stable(faces, &per_face, opts);
    let mut misfits = refill_misfits(faces, &mut results, opts);
    // a face to fill inside mapped neighbours needs an even count round each loop: one of
    // their chains takes one more element, and the shell is planned again
    let mut bumped: Option<MeshOptions> = None;
    for _ in 0..PARITY_ROUNDS {
        let o = bumped.as_ref().unwrap_or(opts);
        let Some(at) = parity_bump(faces, &results, o) else {
            break;
        };
        let mut next = o.clone();
        next.chain_counts.push(at);
        let (r, ms) = mesh_until_stable(faces, &per_face, &next);
        (results, plan_ms) = (r, plan_ms + ms);
        misfits = refill_misfits(faces, &mut results, opts);
        bumped = Some(next);
    }
    let mut shell = ShellMesh {
        method: opts.method,
        smooth: opts.smooth,
        mesh: QuadMesh::default(),
        reports: vec![],
        failed: vec![],
        summary: QualitySummary::default(),
        weld_to_node: 0.0,
        max_snap: 0.0,
        plan_ms,
        sheet: None,
    };
    // faces that cannot be mapped are filled afterwards, once the mapped faces' boundary
    // nodes are known; reports stay in face order
    let mut slots: Vec<Option<FaceReport>> = Vec::with_capacity(faces.len());
    let mut to_fill: Vec<(usize, String)> = Vec::new();
    for (k, (face, res)) in faces.iter().copied().zip(results).enumerate() {
        match res {
            Ok((m, mut rep)) => {
                rep.shift_nodes(shell.mesh.nodes.len());
                shell.mesh.append(m);
                slots.push(Some(rep));
            }
            Err(Error::Unmappable { what, .. }) if opts.fallback != Fallback::None => {
                to_fill.push((k, what));
                slots.push(None);
            }
            Err(e) if faces.len() == 1 => return Err(e),
            Err(e) => {
                slots.push(Some(FaceReport::failed(face, &e)));
                shell.failed.push(e);
            }
        }
    }
    fill_unmappable(
        &mut shell, &mut slots, faces, &per_face, opts, to_fill, misfits,
    )?;
    shell.reports = slots.into_iter().flatten().collect();
    if !shell.failed.is_empty() && shell.reports.iter().all(|r| !r.is_ok()) {
        return Err(shell.failed.remove(0));
    }
    if faces.len() > 1 {
        merge_shared_nodes(&mut shell, faces, opts);
        if opts.method == Method::Constrained {
            block_corners::relax_block_corners(&mut shell.mesh, faces, &mut shell.reports, opts);
        }
    }
    if opts.method != Method::Plain {
        audit_welds(&shell, &per_face)?;
    }
    finish_stats(&mut shell, welds, opts);
    Ok(shell)
}

/// Run `f` for `face`; a panic inside becomes that face's internal error, so the others go on.
pub fn guarded<T>(face: &Face, f: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|p| {
        Err(Error::Internal {
            face: face.label(),
            what: panic_message(p.as_ref()),
        })
    })
}

/// One face's mesh and report, or why it has none.
pub type FaceResult = Result<(QuadMesh, FaceReport)>;

/// Several faces are planned as a shell; a lone face is meshed on its own.
fn mesh_until_stable(
    faces: &[&Face],
    per_face: &[Vec<Weld>],
    opts: &MeshOptions,
) -> (Vec<FaceResult>, f64) {
    if faces.len() > 1 {
        return mesh_planned(faces, per_face, opts);
    }
    let results = faces
        .iter()
        .zip(per_face)
        .map(|(&face, fw)| guarded(face, || mesh_face_planned(face, fw, opts, None)))
        .collect();
    (results, 0.0)
}

/// Plan the faces as one shell and mesh every face in parallel (face `k` with the welds
/// `per_face[k]`); while a face asks for welds to be solo (a merged soft point would invert an
/// element), plan again with them solo. Each pass adds at least one weld, so this ends.
/// Returns the results in face order and the plans' wall time (ms).
pub fn mesh_planned(
    faces: &[&Face],
    per_face: &[Vec<Weld>],
    opts: &MeshOptions,
) -> (Vec<FaceResult>, f64) {
    use rayon::prelude::*;
    let mut solo: BTreeSet<String> = Default::default();
    let mut plan_ms = 0.0;
    let mut results = loop {
        let t_plan = std::time::Instant::now();
        let plans = plan_shell_solo(faces, per_face, opts, &solo);
        plan_ms += ms_since(t_plan);
        let results: Vec<FaceResult> = faces
            .par_iter()
            .zip(per_face.par_iter())
            .zip(plans.par_iter())
            .map(|((&face, fw), plan)| {
                guarded(face, || mesh_face_planned(face, fw, opts, plan.as_ref()))
            })
            .collect();
        let before = solo.len();
        for (_, r) in results.iter().flatten() {
            solo.extend(r.needs_solo.iter().cloned());
        }
        if solo.len() == before {
            break results;
        }
    };
    for (_, r) in results.iter_mut().flatten() {
        let here: Vec<&str> = solo
            .iter()
            .filter(|id| r.welds.iter().any(|w| &&w.id == id))
            .map(|s| s.as_str())
            .collect();
        if !here.is_empty() {
            r.warnings.push(format!(
                "welds {} kept their own grid lines across the shell: merging them would have inverted elements",
                here.join(", ")
            ));
        }
    }
    (results, plan_ms)
}

/// Fill the faces in `to_fill` (index, why unmappable) with triangles that reuse the nodes
/// of the faces meshed before them along shared edges.
fn fill_unmappable(
    shell: &mut ShellMesh,
    slots: &mut [Option<FaceReport>],
    faces: &[&Face],
    per_face: &[Vec<Weld>],
    opts: &MeshOptions,
    to_fill: Vec<(usize, String)>,
    mut misfits: Misfits,
) -> Result<()> {
    if to_fill.is_empty() {
        return Ok(());
    }
    let mut fixed = shell.mesh.boundary_segments();
    for (k, why) in to_fill {
        let face = faces[k];
        let t_fill = std::time::Instant::now();
        let filled = fill_size(opts, face).and_then(|size| {
            let fo = FillOptions::new(size, opts, &why);
            guarded(face, || match opts.fallback {
                Fallback::Quad => {
                    let mut f = fill_quads(face, &per_face[k], &fixed, &fo)?;
                    (f.report.quality, f.mesh.distortion) = f.mesh.quality_summary(&opts.limits);
                    Ok(f)
                }
                _ => fill_face(face, &per_face[k], &fixed, &fo),
            })
        });
        match filled {
            Ok(f) => {
                let mut rep = f.report;
                rep.timings_ms.insert("fill".into(), ms_since(t_fill));
                rep.shift_nodes(shell.mesh.nodes.len());
                fixed.extend(f.mesh.boundary_segments());
                shell.mesh.append(f.mesh);
                slots[k] = Some(rep);
            }
            Err(e) if faces.len() == 1 => return Err(e),
            Err(e) => match misfits.remove(&k) {
                Some((m, mut rep)) => {
                    rep.warnings.push(format!(
                        "its neighbours' nodes do not fit its own counts and the fill failed ({e}): meshed on its own counts, not conforming there"
                    ));
                    rep.shift_nodes(shell.mesh.nodes.len());
                    fixed.extend(m.boundary_segments());
                    shell.mesh.append(m);
                    slots[k] = Some(rep);
                }
                None => {
                    slots[k] = Some(FaceReport::failed(face, &e));
                    shell.failed.push(e);
                }
            },
        }
    }
    Ok(())
}

/// Faces that share an edge share its nodes: one node each, the welds' nodes renumbered.
fn merge_shared_nodes(shell: &mut ShellMesh, faces: &[&Face], opts: &MeshOptions) {
    let all = &mut shell.mesh;
    if all.nodes.is_empty() {
        return;
    }
    if let Some(size) = opts.size {
        let close =
            crate::tfi::seeding::SLIVER * crate::options::Tolerances::for_size(size, opts).merge;
        snap_to_vertices(all, faces, close);
    }
    let (lo, hi) = all.nodes.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    use crate::options::{END_MERGE, JOIN_TOL};
    // the ends the plan made one node (END_MERGE) are that far apart at most
    let ends = opts.size.map_or(0.0, |s| 1.25 * END_MERGE * s);
    let map = all.merge_coincident_boundary((JOIN_TOL * (hi - lo).length()).max(ends));
    for w in shell.reports.iter_mut().flat_map(|r| r.welds.iter_mut()) {
        w.node = map[w.node];
    }
}

/// Every weld given to a face that meshed is honoured or listed as skipped there.
fn audit_welds(shell: &ShellMesh, per_face: &[Vec<Weld>]) -> Result<()> {
    for (fw, r) in per_face.iter().zip(&shell.reports) {
        if !r.is_ok() {
            continue;
        }
        for w in fw {
            let there = r.welds.iter().any(|x| x.id == w.id)
                || r.skipped_welds.iter().any(|x| x.id == w.id);
            if !there {
                return Err(Error::Weld {
                    face: format!("face {}", r.face),
                    weld: w.id.clone(),
                    what: "could not be given a node (no free interior node left)".into(),
                });
            }
        }
    }
    Ok(())
}

/// The shell's quality summary and weld distances.
fn finish_stats(shell: &mut ShellMesh, welds: &[Weld], opts: &MeshOptions) {
    let all = &shell.mesh;
    // one face: its summary is the file's
    shell.summary = match shell.reports.as_slice() {
        [one] if one.is_ok() => one.quality.clone(),
        _ => all.quality_summary(&opts.limits).0,
    };
    let welds_of = || shell.reports.iter().flat_map(|r| r.welds.iter());
    shell.max_snap = welds_of().map(|w| w.snap_distance).fold(0.0, f64::max);
    shell.weld_to_node = if opts.method == Method::Plain {
        welds
            .iter()
            .map(|w| {
                all.nodes
                    .iter()
                    .map(|n| n.distance(w.point))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    } else {
        welds_of().map(|w| w.node_distance).fold(0.0, f64::max)
    };
}
