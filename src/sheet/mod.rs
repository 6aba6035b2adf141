//! Sheet solids: a thin solid's shell (two skins at a thickness, joined by narrow strips)
//! meshed as one surface, its mid-surface by default, with the thickness measured for the
//! decks ([`recognise`], [`offset`]; docs/method.md, "Sheet solids"). Any other shell goes to
//! [`mesh_shell`] as it is.

pub mod offset;
pub mod recognise;

pub use recognise::{recognise, Sheet};

use crate::cad::welds::Weld;
use crate::error::Result;
use crate::geometry::model::Face;
use crate::options::{MeshOptions, Skin};
use crate::report::SheetReport;
use crate::shell::{mesh_shell, ShellMesh};
use recognise::Look;

/// Mesh `faces` with `welds` as [`mesh_shell`] does, but a sheet solid as the surface
/// `opts.skin` asks for: its larger skin, its smaller, or the larger moved onto the
/// mid-surface. The welds go onto that skin first (a weld on either skin, between two
/// sheets, or inside the sheet has the same foot there).
pub fn mesh_sheet(faces: &[&Face], welds: &[Weld], opts: &MeshOptions) -> Result<ShellMesh> {
    if opts.skin == Skin::All {
        return mesh_shell(faces, welds, opts);
    }
    let Ok((sheet, looks)) = recognise::looked(faces) else {
        return mesh_shell(faces, welds, opts);
    };
    let side = usize::from(opts.skin == Skin::Inner);
    let skin: Vec<&Face> = sheet.sides[side].iter().map(|&k| faces[k]).collect();
    let skin_looks: Vec<&Look> = sheet.sides[side].iter().map(|&k| &looks[k]).collect();
    let (welds, moved, farthest) = onto(&skin_looks, welds);
    let mut shell = mesh_shell(&skin, &welds, opts)?;
    let at_nodes = (opts.skin == Skin::Mid).then(|| {
        let ts = offset::to_mid(&mut shell.mesh, faces, &looks, &sheet);
        remeasure(&mut shell, opts);
        ts
    });
    let index = |ks: &[usize]| -> Vec<usize> { ks.iter().map(|&k| faces[k].index).collect() };
    let report = SheetReport {
        skin: opts.skin,
        thickness: sheet.thickness,
        outer: index(&sheet.sides[0]),
        inner: index(&sheet.sides[1]),
        strips: index(&sheet.strips),
        node_thickness: at_nodes.as_ref().map(|ts| {
            ts.iter().fold([f64::INFINITY, 0.0f64], |[lo, hi], &t| {
                [lo.min(t), hi.max(t)]
            })
        }),
        welds_moved: moved,
        farthest_weld: farthest,
    };
    // a tapered sheet's decks take its thickness node by node
    if let Some(ts) = at_nodes.filter(|_| report.tapered()) {
        shell.mesh.thickness = ts;
    }
    shell.sheet = Some(report);
    Ok(shell)
}

/// Each weld moved to its foot on the skin `looks` (the nearest inside a face's trim); a
/// weld with no foot stays where it is. Also how many moved, and the farthest.
fn onto(looks: &[&Look], welds: &[Weld]) -> (Vec<Weld>, usize, f64) {
    let mut moved = 0;
    let mut farthest: f64 = 0.0;
    let out = welds
        .iter()
        .map(|w| {
            let foot = looks
                .iter()
                .filter_map(|l| l.foot(w.point))
                .map(|(_, q)| q)
                .min_by(|a, b| a.distance(w.point).total_cmp(&b.distance(w.point)));
            let Some(q) = foot else {
                return w.clone();
            };
            let d = q.distance(w.point);
            if d > 1e-9 * (1.0 + q.length()) {
                moved += 1;
                farthest = farthest.max(d);
            }
            Weld {
                point: q,
                ..w.clone()
            }
        })
        .collect();
    (out, moved, farthest)
}

/// The shell's and each face's quality measured again once the nodes moved.
fn remeasure(shell: &mut ShellMesh, opts: &MeshOptions) {
    let blocks = 0..shell.mesh.blocks.len();
    crate::shell::remeasure_blocks(&shell.mesh, &mut shell.reports, blocks, opts);
    shell.summary = shell.mesh.quality_summary(&opts.limits).0;
}
