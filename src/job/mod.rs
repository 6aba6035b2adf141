//! A run from files to a mesh and its report, as the command line and the Python package both
//! do it: the faces chosen, the welds in the model's unit, the shell's report
//! ([`ShellJob`]); the parts of an assembly and its report ([`assembly`]); a solid's faces and
//! its hex mesh's report ([`solid`]). Printing and exit
//! statuses stay with the callers (docs/ARCHITECTURE.md, "Jobs").

pub mod assembly;
pub mod solid;

use crate::cad::step::StepModel;
use crate::cad::welds::{Weld, WeldFile};
use crate::error::{Error, Result};
use crate::geometry::model::Face;
use crate::options::MeshOptions;
use crate::shell::{welds_on_selected, ShellMesh};
use std::path::Path;

/// Metres per model length unit: `units` (metres per unit) when given, else the STEP file's.
pub fn metres_per_unit(units: Option<f64>, model: &StepModel) -> f64 {
    units.unwrap_or(model.mm_per_unit / 1000.0)
}

/// `face N (STEP #id): reason` for a face the STEP reader could not convert.
pub fn dropped_line(d: &crate::cad::step::DroppedFace) -> String {
    format!(
        "face {} (STEP #{}): {}",
        d.index,
        d.step_id.unwrap_or(0),
        d.reason
    )
}

/// The faces `faces` names (all when empty), each checked to exist and to have converted.
pub fn select_faces<'m>(
    path: &Path,
    model: &'m StepModel,
    faces: &[usize],
) -> Result<Vec<&'m Face>> {
    let total = model.faces.len() + model.dropped.len();
    for &f in faces {
        if f >= total {
            return Err(Error::Options(format!(
                "{}: face {f} does not exist (the file has {total} faces, 0..{})",
                path.display(),
                total.saturating_sub(1)
            )));
        }
        if let Some(d) = model.dropped.iter().find(|d| d.index == f) {
            return Err(Error::Face {
                path: path.into(),
                face: format!("face {} (STEP #{})", f, d.step_id.unwrap_or(0)),
                what: format!("not converted: {}", d.reason),
            });
        }
    }
    let selected: Vec<&Face> = model
        .faces
        .iter()
        .filter(|f| faces.is_empty() || faces.contains(&f.index))
        .collect();
    if selected.is_empty() {
        let why: Vec<String> = model.dropped.iter().map(dropped_line).collect();
        return Err(Error::Step {
            path: path.into(),
            what: format!(
                "no face could be converted, nothing to mesh: {}",
                why.join("; ")
            ),
        });
    }
    Ok(selected)
}

/// One file's shell to mesh: its faces chosen and its welds, with what the report says of
/// where they came from.
pub struct ShellJob<'m> {
    pub file: &'m Path,
    pub welds_file: Option<&'m Path>,
    pub model: &'m StepModel,
    pub faces: Vec<&'m Face>,
    pub welds: Vec<Weld>,
    /// Welds of the weld file on faces not chosen.
    pub left_out: usize,
    /// The weld file's connections that are not point welds, by kind.
    pub not_used: Vec<(String, usize)>,
}

impl<'m> ShellJob<'m> {
    /// The faces `faces` names (all when empty) and the welds of `weld_file` (read from
    /// `welds_path`, if from a file) on them, scaled to the model's unit (`metres_per_unit`).
    pub fn new(
        file: &'m Path,
        model: &'m StepModel,
        faces: &[usize],
        weld_file: &WeldFile,
        welds_path: Option<&'m Path>,
        metres_per_unit: f64,
    ) -> Result<ShellJob<'m>> {
        let selected = select_faces(file, model, faces)?;
        let mut welds = weld_file.welds_in(1000.0 * metres_per_unit);
        // a weld file of the whole shell with chosen faces: only their welds are placed
        let mut left_out = 0;
        if !faces.is_empty() && !welds.is_empty() {
            let all: Vec<&Face> = model.faces.iter().collect();
            (welds, left_out) = welds_on_selected(&all, &welds, |f| faces.contains(&f.index));
        }
        Ok(ShellJob {
            file,
            welds_file: welds_path,
            model,
            faces: selected,
            welds,
            left_out,
            not_used: weld_file.not_used.clone(),
        })
    }

    /// The report of `main` meshed with `opts`, and of every run of `compare` (`--compare`).
    pub fn report(
        &self,
        opts: &MeshOptions,
        main: &ShellMesh,
        compare: Option<&[ShellMesh]>,
    ) -> serde_json::Value {
        let mut json = serde_json::json!({
            "input": self.file.display().to_string(),
            "welds_file": self.welds_file.map(|p| p.display().to_string()),
            "method": opts.method,
            "size": opts.size,
            "counts": opts.counts.map(|(m, n)| [m, n]),
            "limits": opts.limits,
            "nodes": main.counts()[0],
            "quads": main.counts()[1],
            "triangles": main.counts()[2],
            "quality": main.summary,
            "triangle_quality": main.triangle_summary(),
            "dropped_faces": self.model.dropped,
            "step_warnings": self.model.warnings,
            "faces": main.reports,
            "sheet": main.sheet,
        });
        if let Some(runs) = compare {
            let one = |run: &ShellMesh| {
                serde_json::json!({
                    "method": run.label(),
                    "nodes": run.counts()[0],
                    "quads": run.counts()[1],
                    "quality": run.summary,
                    "faces": run.reports,
                })
            };
            json["compare"] = serde_json::Value::Array(runs.iter().map(one).collect());
        }
        json["welds_left_out"] = self.left_out.into();
        json["welds_not_used"] = not_used_json(&self.not_used);
        json
    }
}

/// A weld file's connections that are not point welds, as the reports list them.
pub fn not_used_json(not_used: &[(String, usize)]) -> serde_json::Value {
    not_used
        .iter()
        .map(|(k, n)| serde_json::json!({"kind": k, "count": n}))
        .collect()
}

/// JSON as the bytes of the file `path`.
pub fn json_bytes(json: &serde_json::Value, path: &Path) -> Result<Vec<u8>> {
    serde_json::to_vec_pretty(json).map_err(|e| Error::Write {
        path: path.into(),
        source: std::io::Error::other(e),
    })
}
