//! A shell that is one face meshed by one structured grid, planned but not made: a streamed
//! writer makes its rows a band at a time (docs/ARCHITECTURE.md, "Streaming"), so a big face
//! never holds its mesh. The rows are [`mesh_shell`](super::mesh_shell)'s, node for node.

use super::{guarded, ShellMesh};
use crate::cad::welds::Weld;
use crate::error::Result;
use crate::face::four::plain_side_params;
use crate::face::{face_name, ms_since, FaceContext};
use crate::geometry::model::Face;
use crate::mesh::quality::{quad_quality, Gate, QualityChunk, QualitySummary};
use crate::mesh::{coincident, QuadMesh};
use crate::options::MeshOptions;
use crate::report::{FaceReport, FaceStatus};
use crate::tfi::coons::Coons;
use crate::tfi::grid::{SideParams, Tfi, TfiRows};
use crate::tfi::sides::{analyse, Sides};
use glam::{DVec2, DVec3};

/// One face's grid, ready to be made a band of rows at a time.
pub struct DeferredFace {
    face: Face,
    coons: Coons,
    sp: SideParams,
    /// +1 when the face's outside is the surface normal's side (normals and quads as
    /// [`crate::mesh::from_grids`] turns them).
    outward: f64,
    /// The face's report but for its quality (the writer measures it as it makes the rows).
    report: FaceReport,
    plan_ms: f64,
    method: crate::options::Method,
    smooth: usize,
}

/// `faces` as one deferred grid when that is what [`mesh_shell`](super::mesh_shell) would
/// make of them: one face (blocks not splitting it), four sides, no welds, and no seam (no two
/// boundary nodes one). None for anything else: mesh it as usual. Errors are `mesh_shell`'s.
pub fn defer_shell(
    faces: &[&Face],
    welds: &[Weld],
    opts: &MeshOptions,
) -> Result<Option<DeferredFace>> {
    let t0 = std::time::Instant::now();
    let ([face], []) = (faces, welds) else {
        return Ok(None);
    };
    let mut split = match opts.corners {
        None if opts.blocks => crate::blocks::split_faces(faces, opts.size),
        _ => vec![(*face).clone()],
    };
    if split.len() != 1 {
        return Ok(None);
    }
    let face = split.remove(0);
    let planned = guarded(&face, || plan(&face, opts))?;
    Ok(planned.map(|(coons, sp, report)| DeferredFace {
        outward: if face.orientation { 1.0 } else { -1.0 },
        face,
        coons,
        sp,
        report,
        plan_ms: ms_since(t0),
        method: opts.method,
        smooth: opts.smooth,
    }))
}

/// The face's Coons patch, side parameters and report, as `mesh_face` decides them; None
/// where the face is not one seamless 4-sided grid.
fn plan(face: &Face, opts: &MeshOptions) -> Result<Option<(Coons, SideParams, FaceReport)>> {
    let an = analyse(face, opts.corners.as_deref());
    let Ok(Sides::Four { p, q, r, s, .. }) = an.sides.clone() else {
        return Ok(None);
    };
    if an.folds.is_some() {
        return Ok(None);
    }
    let ctx = FaceContext::new(face, &[], opts, &an);
    let lens = [
        0.5 * (p.length() + q.length()),
        0.5 * (r.length() + s.length()),
    ];
    let size = opts.element_size(&lens)?;
    let (coons, sp, warnings) = plain_side_params(&ctx, Coons::new(p, q, r, s), size)?;
    if has_seam(&coons, &sp, face, ctx.dedup_tol) {
        return Ok(None);
    }
    let (m, n) = (sp.p.len() - 1, sp.r.len() - 1);
    let mut report = FaceReport {
        layout: Some(crate::report::FaceLayout::Map),
        sides: 4,
        nodes: (m + 1) * (n + 1),
        quads: m * n,
        counts: vec![m, n],
        warnings,
        ..FaceReport::new(face, FaceStatus::Ok)
    };
    report.count_placements();
    Ok(Some((coons, sp, report)))
}

/// Two boundary nodes of the grid within `tol` of each other (a closed face's seam, a side
/// collapsed to a point): [`crate::mesh::from_grids`] would merge them.
fn has_seam(coons: &Coons, sp: &SideParams, face: &Face, tol: f64) -> bool {
    let surf = face.surface.as_ref();
    let at = |c: &crate::geometry::param::Chain, f: f64| c.exact_at(f, surf, Some(face)).1;
    let (m, n) = (sp.p.len() - 1, sp.r.len() - 1);
    let pts: Vec<DVec3> = (0..=m)
        .flat_map(|i| [at(&coons.p, sp.p[i]), at(&coons.q, sp.q[i])])
        .chain((1..n).flat_map(|j| [at(&coons.r, sp.r[j]), at(&coons.s, sp.s[j])]))
        .collect();
    coincident(&pts, tol)
        .iter()
        .enumerate()
        .any(|(k, &r)| r != k)
}

impl DeferredFace {
    /// Quads along a row; rows have m + 1 nodes.
    pub fn m(&self) -> usize {
        self.sp.p.len() - 1
    }

    /// Rows of quads; there are n + 1 rows of nodes.
    pub fn n(&self) -> usize {
        self.sp.r.len() - 1
    }

    /// The face as every message names it.
    pub fn label(&self) -> String {
        self.face.label()
    }

    /// The block's name in every output file.
    pub fn name(&self) -> String {
        face_name(&self.face)
    }

    /// Quads run (i,j), (i,j+1), (i+1,j+1), (i+1,j) rather than (i,j), (i+1,j), ...: the
    /// face's outside is against the surface's normal.
    pub fn flipped(&self) -> bool {
        self.outward < 0.0
    }

    /// The row maker's source (one per writer: it finds the columns' bases once).
    pub fn tfi(&self) -> Tfi<'_> {
        Tfi::new(
            &self.coons,
            &self.sp,
            self.face.surface.as_ref(),
            Some(&self.face),
        )
    }

    /// Node rows `rows` (points and outward unit normals, row after row): the mesh's nodes
    /// `rows.start * (m + 1)..rows.end * (m + 1)`.
    pub fn band(&self, maker: &TfiRows, rows: std::ops::Range<usize>) -> (Vec<DVec3>, Vec<DVec3>) {
        let w = self.m() + 1;
        let len = rows.len() * w;
        let (mut xyz, mut nrm) = (vec![DVec3::ZERO; len], vec![DVec3::ZERO; len]);
        let mut uv = vec![DVec2::ZERO; w];
        for (k, j) in rows.enumerate() {
            let r = k * w..(k + 1) * w;
            maker.row(j, &mut uv, &mut xyz[r.clone()], &mut nrm[r.clone()]);
            if self.outward < 0.0 {
                nrm[r].iter_mut().for_each(|v| *v = -*v);
            }
        }
        (xyz, nrm)
    }

    /// Node rows a band of the writers holds: about 32k nodes, at least one row.
    pub fn rows_per_band(&self) -> usize {
        (32 * 1024 / (self.m() + 1)).max(1)
    }

    /// The quality of the first `quad_rows` rows of quads of a band made by [`Self::band`]
    /// (which holds one node row more), quad by quad in the mesh's order, kept as `gate` lets.
    pub fn band_quality(
        &self,
        xyz: &[DVec3],
        nrm: &[DVec3],
        quad_rows: usize,
        gate: &Gate,
    ) -> QualityChunk {
        let (w, flipped) = (self.m() + 1, self.flipped());
        // each quad between two node rows' windows of two: the corners (and their normals'
        // sum, the outward side) in the mesh's order
        let quads = (0..quad_rows).flat_map(|r| {
            let (lo, hi) = (r * w..(r + 1) * w, (r + 1) * w..(r + 2) * w);
            let points = xyz[lo.clone()].windows(2).zip(xyz[hi.clone()].windows(2));
            let normals = nrm[lo].windows(2).zip(nrm[hi].windows(2));
            points.zip(normals).map(move |((a, b), (na, nb))| {
                let order = |a: &[DVec3], b: &[DVec3]| {
                    if flipped {
                        [a[0], b[0], b[1], a[1]]
                    } else {
                        [a[0], a[1], b[1], b[0]]
                    }
                };
                let reference: DVec3 = order(na, nb).iter().sum();
                let reference = (reference.length_squared() > 0.0).then_some(reference);
                quad_quality(&order(a, b), reference)
            })
        });
        QualityChunk::of(quads, gate)
    }

    /// The shell `mesh_shell` would have given, once the writer has measured the quality;
    /// its mesh is empty (the rows were written, not kept): the counts are the report's.
    pub fn finish(&self, quality: QualitySummary, write_ms: f64) -> ShellMesh {
        let mut report = self.report.clone();
        report.quality = quality.clone();
        report.timings_ms = [
            ("analyse", self.plan_ms),
            ("grid, quality, write", write_ms),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        ShellMesh {
            method: self.method,
            smooth: self.smooth,
            mesh: QuadMesh::default(),
            reports: vec![report],
            failed: vec![],
            summary: quality,
            weld_to_node: 0.0,
            max_snap: 0.0,
            plan_ms: 0.0,
            sheet: None,
        }
    }
}
