//! The parts of STEP files as an assembly: each shell of each file a part (the shells of one
//! product instance one part), meshed through [`mesh_assembly`], and the assembly's report.

use crate::assembly::{mesh_assembly, AssemblyMesh, Part};
use crate::cad::step::StepModel;
use crate::cad::welds::Weld;
use crate::error::{Error, Result};
use crate::export::ExportOptions;
use crate::mesh::QuadMesh;
use crate::options::MeshOptions;
use std::path::{Path, PathBuf};

/// How many parts a file holds: its shells with a face that converted.
pub fn parts_in(model: &StepModel) -> usize {
    model
        .shells
        .iter()
        .filter(|r| model.faces.iter().any(|f| r.contains(&f.index)))
        .count()
}

/// A part's name in decks and messages: `P<k>_<file stem>`, with the shell's number when the
/// file holds several.
fn part_name(k: usize, file: &Path, shell: usize, shells: usize) -> String {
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

/// The parts of `files` (read as `models`), and each part's file and shell. An assembly's part
/// is named by its product and instance (`bracket#2`).
pub fn parts<'m>(
    files: &[PathBuf],
    models: &'m [StepModel],
) -> (Vec<Part<'m>>, Vec<(PathBuf, usize)>) {
    let mut parts: Vec<Part> = vec![];
    let mut origin: Vec<(PathBuf, usize)> = vec![];
    for (file, model) in files.iter().zip(models) {
        for (s, range) in model.shells.iter().enumerate() {
            let faces: Vec<_> = model
                .faces
                .iter()
                .filter(|f| range.contains(&f.index))
                .collect();
            if faces.is_empty() {
                continue;
            }
            let product = model.parts.get(s).and_then(|p| p.name.clone());
            let name = match &product {
                Some(n) if files.len() == 1 => n.clone(),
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
    (parts, origin)
}

/// Thickness and material give one value, or one per part.
pub fn check_per_part(export: &ExportOptions, parts: usize) -> Result<()> {
    let (t, m) = (export.part_thickness.len(), export.part_material.len());
    for (what, n) in [("thickness gives", t), ("material is given", m)] {
        if n > 1 && n != parts {
            return Err(Error::Options(format!(
                "{what} {n} values for {parts} parts (give one, or one per part)"
            )));
        }
    }
    Ok(())
}

/// An assembly meshed: each part's meshes and the welds' joints, and the one mesh of all
/// parts with its blocks named `<part>_<block>`.
pub struct AssemblyRun<'m> {
    pub parts: Vec<Part<'m>>,
    /// Each part's file and shell.
    pub origin: Vec<(PathBuf, usize)>,
    pub asm: AssemblyMesh,
    pub mesh: QuadMesh,
}

/// Mesh the parts of `files` with `welds` (in the first model's unit) joined by connectors of
/// `weld_diameter`.
pub fn mesh_files<'m>(
    files: &[PathBuf],
    models: &'m [StepModel],
    welds: &[Weld],
    opts: &MeshOptions,
    export: &ExportOptions,
    weld_diameter: f64,
) -> Result<AssemblyRun<'m>> {
    let (parts, origin) = parts(files, models);
    check_per_part(export, parts.len())?;
    let mut asm = mesh_assembly(&parts, welds, opts, weld_diameter)?;
    let mut mesh = std::mem::take(&mut asm.mesh);
    for b in &mut mesh.blocks {
        b.name = format!("{}_{}", parts[b.part].name, b.name);
    }
    Ok(AssemblyRun {
        parts,
        origin,
        asm,
        mesh,
    })
}

impl AssemblyRun<'_> {
    /// Each part's measured thickness: a sheet solid's mean, None for other parts.
    pub fn measured(&self) -> Vec<Option<f64>> {
        self.asm
            .parts
            .iter()
            .map(|s| s.measured_thickness())
            .collect()
    }

    /// The assembly's report: inputs, options, each part (file, shell, thickness, quality, face
    /// reports), each weld's joints and gaps, and the warnings.
    pub fn report(
        &self,
        files: &[PathBuf],
        welds_file: Option<&Path>,
        not_used: &[(String, usize)],
        opts: &MeshOptions,
        export: &ExportOptions,
        weld_diameter: f64,
    ) -> serde_json::Value {
        let part = |k: usize| {
            let (p, s, o) = (&self.parts[k], &self.asm.parts[k], &self.origin[k]);
            serde_json::json!({
                "name": p.name,
                "file": o.0.display().to_string(),
                "shell": o.1,
                "thickness": export.thickness_of(k),
                "material": export.materials()[export.material_of(k)].0,
                "quads": s.mesh.quads.len(),
                "sheet": s.sheet,
                "quality": s.summary,
                "faces": s.reports,
            })
        };
        let mesh = &self.mesh;
        serde_json::json!({
            "inputs": files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
            "welds_file": welds_file.map(|p| p.display().to_string()),
            "method": opts.method,
            "size": opts.size,
            "connect": export.connect,
            "weld_diameter": weld_diameter,
            "nodes": mesh.nodes.len(),
            "quads": mesh.quads.len(),
            "triangles": mesh.tris.len(),
            "connectors": mesh.connectors.len(),
            "parts": (0..self.parts.len()).map(part).collect::<Vec<_>>(),
            "welds": self.asm.welds,
            "warnings": self.asm.warnings,
            "welds_not_used": super::not_used_json(not_used),
        })
    }
}
