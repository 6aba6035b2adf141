//! `weldmap mesh A.step B.step …`: an assembly, each shell of each file a part, through
//! `mesh_assembly` into every output file (the connectors included) and the report.

use super::args::{metres_per_unit, MeshArgs, MeshJob};
use super::out;
use std::path::PathBuf;
use std::process::ExitCode;
use weldmap::job::assembly::mesh_files;
use weldmap::job::{dropped_line, json_bytes};
use weldmap::step::StepModel;
use weldmap::welds::WeldFile;
use weldmap::{export, Error};

pub fn run(
    a: &MeshArgs,
    job: &MeshJob,
    weld_file: &WeldFile,
    models: Vec<StepModel>,
) -> weldmap::Result<ExitCode> {
    let welds = &weld_file.welds_in(1000.0 * metres_per_unit(job.units, &models[0]));
    if !a.faces.is_empty() || a.corners.is_some() || a.compare || a.svg.is_some() {
        return Err(Error::Options(
            "--face, --corners, --compare and --svg mesh one part: not with several parts".into(),
        ));
    }
    for (file, model) in a.files.iter().zip(&models) {
        for w in &model.warnings {
            eprintln!("weldmap: warning: {}: {w}", file.display());
        }
    }
    let run = mesh_files(
        &a.files,
        &models,
        welds,
        &job.opts,
        &job.export,
        job.weld_diameter,
    )?;
    let (parts, asm, mesh) = (&run.parts, &run.asm, &run.mesh);
    // sheet solids' decks take their measured thickness unless --thickness gives one
    let export_opts = export::ExportOptions {
        metres_per_unit: metres_per_unit(job.units, &models[0]),
        ..job.export.clone()
    }
    .with_measured(&run.measured());
    let mut extra: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    if let Some(r) = &a.report {
        let json = run.report(
            &a.files,
            a.welds.as_deref(),
            &weld_file.not_used,
            &job.opts,
            &export_opts,
            job.weld_diameter,
        );
        extra.push((r.clone(), json_bytes(&json, r)?));
    }
    export::write_all(mesh, &export_opts, &a.output, &extra)?;
    for w in &asm.warnings {
        eprintln!("weldmap: warning: {w}");
    }
    for (k, (p, s)) in parts.iter().zip(&asm.parts).enumerate() {
        let sheet = match &s.sheet {
            Some(t) => format!(
                ", a sheet {:.4} thick ({} skin, thickness {:.4} in the decks)",
                t.thickness[1],
                t.skin.name(),
                export_opts.thickness_of(k)
            ),
            None => String::new(),
        };
        out!(
            "{}: {} faces, {} quads, {} failing the limits, {} welds on nodes{sheet}",
            p.name,
            p.faces.len(),
            s.mesh.quads.len(),
            s.summary.failing_any,
            s.mesh.welds.len()
        );
    }
    out!(
        "{} welds, {} connectors ({:?}); widest gap {:.3}",
        asm.welds.len(),
        mesh.connectors.len(),
        job.export.connect,
        asm.welds
            .iter()
            .flat_map(|w| w.gaps.iter())
            .fold(0.0f64, |a, &b| a.max(b))
    );
    for o in a.output.iter().chain(extra.iter().map(|e| &e.0)) {
        out!("wrote {}", o.display());
    }
    let failed: Vec<&weldmap::Error> = asm.parts.iter().flat_map(|s| s.failed.iter()).collect();
    for f in &failed {
        eprintln!("weldmap: {}", super::message(f));
    }
    let mut dropped = 0;
    for (file, model) in a.files.iter().zip(&models) {
        for d in &model.dropped {
            dropped += 1;
            eprintln!(
                "weldmap: {}: {} not converted; the files hold the others",
                file.display(),
                dropped_line(d)
            );
        }
    }
    Ok(if failed.is_empty() && dropped == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}
