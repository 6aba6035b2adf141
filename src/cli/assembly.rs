//! `weldmap mesh A.step B.step …`: an assembly, each shell of each file a part, through
//! `mesh_assembly` into every output file (the connectors included) and the report.

use super::args::{metres_per_unit, MeshArgs, MeshJob};
use super::out;
use std::path::PathBuf;
use std::process::ExitCode;
use weldmap::assembly::{mesh_assembly, Part};
use weldmap::step::StepModel;
use weldmap::welds::WeldFile;
use weldmap::{export, Error};

/// A part's name in decks and messages: `P<k>_<file stem>`, with the shell's number when the
/// file holds several.
fn part_name(k: usize, file: &std::path::Path, shell: usize, shells: usize) -> String {
    let stem: String = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if shells > 1 {
        format!("P{}_{stem}_{}", k + 1, shell + 1)
    } else {
        format!("P{}_{stem}", k + 1)
    }
}

/// `--thickness` and `--material` give one value, or one per part.
fn per_part(job: &MeshJob, parts: usize) -> weldmap::Result<()> {
    let (t, m) = (
        job.export.part_thickness.len(),
        job.export.part_material.len(),
    );
    for (flag, n) in [("--thickness gives", t), ("--material is given", m)] {
        if n > 1 && n != parts {
            return Err(Error::Options(format!(
                "{flag} {n} values for {parts} parts (give one, or one per part)"
            )));
        }
    }
    Ok(())
}

/// How many parts a file holds: its shells with a face that converted.
pub fn parts_in(model: &StepModel) -> usize {
    model
        .shells
        .iter()
        .filter(|r| model.faces.iter().any(|f| r.contains(&f.index)))
        .count()
}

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
    let mut parts: Vec<Part> = vec![];
    let mut origin: Vec<(PathBuf, usize)> = vec![];
    for (file, model) in a.files.iter().zip(&models) {
        for w in &model.warnings {
            eprintln!("weldmap: warning: {}: {w}", file.display());
        }
        for (s, range) in model.shells.iter().enumerate() {
            let faces: Vec<_> = model
                .faces
                .iter()
                .filter(|f| range.contains(&f.index))
                .collect();
            if faces.is_empty() {
                continue;
            }
            // an assembly's part is named by its product and instance (`bracket#2`)
            let product = model.parts.get(s).and_then(|p| p.name.clone());
            let name = match &product {
                Some(n) if a.files.len() == 1 => n.clone(),
                Some(n) => format!("{}_{n}", part_name(parts.len(), file, 0, 1)),
                None => part_name(parts.len(), file, s, model.shells.len()),
            };
            // the shells of one instance (a solid and its voids, a part of several bodies)
            // are one part
            let same = |k: usize| model.parts.get(k).and_then(|p| p.name.as_ref());
            if product.is_some() && s > 0 && same(s - 1) == product.as_ref() {
                if let Some(last) = parts.last_mut().filter(|p| p.name == name) {
                    last.faces.extend(faces);
                    continue;
                }
            }
            parts.push(Part { name, faces });
            origin.push((file.clone(), s));
        }
    }
    per_part(job, parts.len())?;
    let mut asm = mesh_assembly(&parts, welds, &job.opts, job.weld_diameter)?;
    let mut mesh = std::mem::take(&mut asm.mesh);
    for b in &mut mesh.blocks {
        b.name = format!("{}_{}", parts[b.part].name, b.name);
    }
    let mut extra: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    if let Some(r) = &a.report {
        let mut json = report_json(a, job, &parts, &origin, &asm, &mesh);
        json["welds_not_used"] = weld_file
            .not_used
            .iter()
            .map(|(k, n)| serde_json::json!({"kind": k, "count": n}))
            .collect();
        let bytes = serde_json::to_vec_pretty(&json).map_err(|e| Error::Write {
            path: r.clone(),
            source: std::io::Error::other(e),
        })?;
        extra.push((r.clone(), bytes));
    }
    let export_opts = export::ExportOptions {
        metres_per_unit: metres_per_unit(job.units, &models[0]),
        ..job.export.clone()
    };
    export::write_all(&mesh, &export_opts, &a.output, &extra)?;
    for w in &asm.warnings {
        eprintln!("weldmap: warning: {w}");
    }
    for (p, s) in parts.iter().zip(&asm.parts) {
        out!(
            "{}: {} faces, {} quads, {} failing the limits, {} welds on nodes",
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
                super::dropped_line(d)
            );
        }
    }
    Ok(if failed.is_empty() && dropped == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

/// The assembly's report: inputs, options, each part (file, shell, thickness, quality, face
/// reports), each weld's joints and gaps, and the warnings.
fn report_json(
    a: &MeshArgs,
    job: &MeshJob,
    parts: &[Part],
    origin: &[(PathBuf, usize)],
    asm: &weldmap::assembly::AssemblyMesh,
    mesh: &weldmap::mesh::QuadMesh,
) -> serde_json::Value {
    let part = |k: usize| {
        let (p, s, o) = (&parts[k], &asm.parts[k], &origin[k]);
        serde_json::json!({
            "name": p.name,
            "file": o.0.display().to_string(),
            "shell": o.1,
            "thickness": job.export.thickness_of(k),
            "material": job.export.materials()[job.export.material_of(k)].0,
            "quads": s.mesh.quads.len(),
            "quality": s.summary,
            "faces": s.reports,
        })
    };
    serde_json::json!({
        "inputs": a.files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
        "welds_file": a.welds.as_ref().map(|p| p.display().to_string()),
        "method": job.opts.method,
        "size": job.opts.size,
        "connect": job.export.connect,
        "weld_diameter": job.weld_diameter,
        "nodes": mesh.nodes.len(),
        "quads": mesh.quads.len(),
        "triangles": mesh.tris.len(),
        "connectors": mesh.connectors.len(),
        "parts": (0..parts.len()).map(part).collect::<Vec<_>>(),
        "welds": asm.welds,
        "warnings": asm.warnings,
    })
}
