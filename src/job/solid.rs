//! One solid of a STEP file for `mesh_solid` (`weldmap sweep`, `weldmap.sweep`): its faces
//! found and checked, and the report of its hex mesh.

use crate::cad::step::StepModel;
use crate::error::{Error, Result};
use crate::geometry::model::Face;
use crate::options::MeshOptions;
use crate::solid::SolidMesh;
use std::path::Path;

/// The label (`solid N`) and faces of solid `solid` (the file's closed shell of that index),
/// each face converted.
pub fn solid_faces<'m>(
    file: &Path,
    model: &'m StepModel,
    solid: usize,
) -> Result<(String, Vec<&'m Face>)> {
    let label = format!("solid {solid}");
    let range = model.shells.get(solid).cloned().ok_or_else(|| {
        Error::Options(format!(
            "{}: solid {solid} does not exist (the file has {} shell(s), 0..{})",
            file.display(),
            model.shells.len(),
            model.shells.len().saturating_sub(1)
        ))
    })?;
    if let Some(d) = model.dropped.iter().find(|d| range.contains(&d.index)) {
        return Err(Error::Unmappable {
            face: label,
            what: format!("its {}", super::dropped_line(d)),
        }
        .in_file(file));
    }
    let faces = model
        .faces
        .iter()
        .filter(|f| range.contains(&f.index))
        .collect();
    Ok((label, faces))
}

/// One run's part of the report: counts, quality, each point's node.
fn one_run(m: &SolidMesh) -> serde_json::Value {
    serde_json::json!({
        "method": m.method,
        "counts": m.hex.counts,
        "nodes": m.hex.nodes.len(),
        "hexes": m.hex.hexes.len(),
        "quality": m.summary,
        "point_to_node": m.point_to_node,
        "max_snap": m.max_snap,
        "points": m.hex.loads.iter().map(|w| serde_json::json!({
            "id": w.id,
            "node": w.node + 1,
            "position": [w.position.x, w.position.y, w.position.z],
            "node_distance": m.hex.nodes[w.node].distance(w.position),
        })).collect::<Vec<_>>(),
    })
}

/// The sweep's report: `main` meshed with `opts` from solid `solid` of `file`, and every run
/// of `compare` (`--compare`).
pub fn report(
    file: &Path,
    solid: usize,
    points_file: Option<&Path>,
    opts: &MeshOptions,
    main: &SolidMesh,
    compare: Option<&[SolidMesh]>,
) -> serde_json::Value {
    let mut json = one_run(main);
    json["input"] = file.display().to_string().into();
    json["solid"] = solid.into();
    json["points_file"] = points_file.map(|p| p.display().to_string()).into();
    json["size"] = opts.size.into();
    json["limits"] = serde_json::to_value(opts.limits).unwrap_or_default();
    json["walls"] = serde_json::to_value(&main.shell.reports).unwrap_or_default();
    if let Some(all) = compare {
        json["compare"] = all.iter().map(one_run).collect();
    }
    json
}
