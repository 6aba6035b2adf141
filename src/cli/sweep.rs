//! `weldmap sweep`: one solid of a STEP file through `mesh_solid` (three runs with
//! `--compare`), into every output file and the report.

use super::args::{metres_per_unit, SweepArgs};
use super::{out, out_part};
use std::path::PathBuf;
use std::process::ExitCode;
use weldmap::model::Face;
use weldmap::solid::{mesh_solid, SolidMesh};
use weldmap::{export, step, svg, welds, Error};

pub fn run(a: &SweepArgs) -> weldmap::Result<ExitCode> {
    let (runs, counts) = a.resolve()?;
    let point_file = match &a.welds {
        Some(p) => welds::read_file(p)?,
        None => Default::default(),
    };
    let model = step::read(&a.file)?;
    let points = point_file.welds_in(1000.0 * metres_per_unit(a.units, &model));
    for w in &model.warnings {
        eprintln!("weldmap: warning: {}: {w}", a.file.display());
    }
    let label = format!("solid {}", a.solid);
    let range = model.shells.get(a.solid).cloned().ok_or_else(|| {
        Error::Options(format!(
            "{}: --solid {} does not exist (the file has {} shell(s), 0..{})",
            a.file.display(),
            a.solid,
            model.shells.len(),
            model.shells.len().saturating_sub(1)
        ))
    })?;
    if let Some(d) = model.dropped.iter().find(|d| range.contains(&d.index)) {
        return Err(Error::Unmappable {
            face: label,
            what: format!("its {}", super::dropped_line(d)),
        }
        .in_file(&a.file));
    }
    let faces: Vec<&Face> = model
        .faces
        .iter()
        .filter(|f| range.contains(&f.index))
        .collect();
    let meshes = runs
        .iter()
        .map(|o| mesh_solid(&label, &faces, &points, o, counts).map_err(|e| e.in_file(&a.file)))
        .collect::<weldmap::Result<Vec<SolidMesh>>>()?;
    let main = meshes.last().expect("one run at least");
    let mut extra: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    if let Some(r) = &a.report {
        let json = report_json(a, main, &meshes, &runs[runs.len() - 1]);
        let bytes = serde_json::to_vec_pretty(&json).map_err(|e| Error::Write {
            path: r.clone(),
            source: std::io::Error::other(e),
        })?;
        extra.push((r.clone(), bytes));
    }
    if let Some(p) = &a.svg {
        let skins: Vec<_> = meshes.iter().map(|m| m.hex.coloured_skin()).collect();
        let panels: Vec<svg::Panel> = meshes
            .iter()
            .zip(&skins)
            .map(|(m, s)| svg::Panel {
                title: m.method.name().into(),
                mesh: s,
                quality: &s.quality,
            })
            .collect();
        let mut buf = Vec::new();
        svg::write(&panels, Some(a.view_dir()?), &mut buf).map_err(|source| Error::Write {
            path: p.clone(),
            source,
        })?;
        extra.push((p.clone(), buf));
    }
    let export_opts = export::ExportOptions {
        metres_per_unit: metres_per_unit(a.units, &model),
        material: a.material.clone(),
        ..Default::default()
    };
    export::write_hex_all(&main.hex, &export_opts, &a.output, &extra)?;
    let h = &main.hex;
    out!(
        "{label}: {} x {} x {} = {} hexes, {} nodes, {} points on nodes (farthest {:.4}), method {}",
        h.counts[0],
        h.counts[1],
        h.counts[2],
        h.hexes.len(),
        h.nodes.len(),
        h.loads.len(),
        main.point_to_node,
        main.method.name()
    );
    out_part!("{}", main.summary.table());
    if a.compare {
        out_part!("{}", compare_table(&meshes));
    }
    for o in a.output.iter().chain(extra.iter().map(|e| &e.0)) {
        out!("wrote {}", o.display());
    }
    Ok(ExitCode::SUCCESS)
}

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

fn report_json(
    a: &SweepArgs,
    main: &SolidMesh,
    all: &[SolidMesh],
    opts: &weldmap::MeshOptions,
) -> serde_json::Value {
    let mut json = one_run(main);
    json["input"] = a.file.display().to_string().into();
    json["solid"] = a.solid.into();
    json["points_file"] = a.welds.as_ref().map(|p| p.display().to_string()).into();
    json["size"] = opts.size.into();
    json["limits"] = serde_json::to_value(opts.limits).unwrap_or_default();
    json["walls"] = serde_json::to_value(&main.shell.reports).unwrap_or_default();
    if a.compare {
        json["compare"] = all.iter().map(one_run).collect();
    }
    json
}

fn compare_table(runs: &[SolidMesh]) -> String {
    let mut s = format!("{:<34}", "");
    for r in runs {
        s += &format!("{:>16}", r.method.name());
    }
    s += "\n";
    let row = |name: &str, f: &dyn Fn(&SolidMesh) -> String| {
        let mut line = format!("{name:<34}");
        for r in runs {
            line += &format!("{:>16}", f(r));
        }
        line + "\n"
    };
    s += &row("hexes", &|r| r.hex.hexes.len().to_string());
    s += &row("min scaled Jacobian", &|r| {
        format!("{:.4}", r.summary.get("scaled_jacobian").min)
    });
    s += &row("min D", &|r| {
        format!("{:.4}", r.summary.get("distortion").min)
    });
    s += &row("hexes failing any limit", &|r| {
        r.summary.failing_any.to_string()
    });
    s += &row("largest point-to-node distance", &|r| {
        format!("{:.4}", r.point_to_node)
    });
    s += &row("largest node drag onto a point", &|r| {
        format!("{:.4}", r.max_snap)
    });
    s
}
