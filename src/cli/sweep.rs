//! `weldmap sweep`: one solid of a STEP file through `mesh_solid` (three runs with
//! `--compare`), into every output file and the report.

use super::args::{metres_per_unit, SweepArgs};
use super::{out, out_part};
use std::path::PathBuf;
use std::process::ExitCode;
use weldmap::job::json_bytes;
use weldmap::job::solid::{report, solid_faces};
use weldmap::solid::{mesh_solid_from, SolidMesh};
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
    let (label, faces) = solid_faces(&a.file, &model, a.solid).map_err(|e| match e {
        // the library names the solid, the user knows the flag
        Error::Options(m) => Error::Options(m.replacen(": solid ", ": --solid ", 1)),
        e => e,
    })?;
    let meshes = runs
        .iter()
        .map(|o| {
            mesh_solid_from(&label, &faces, &points, o, counts, a.source)
                .map_err(|e| e.in_file(&a.file))
        })
        .collect::<weldmap::Result<Vec<SolidMesh>>>()?;
    let main = meshes.last().expect("one run at least");
    let mut extra: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    if let Some(r) = &a.report {
        let compare = a.compare.then_some(meshes.as_slice());
        let opts = &runs[runs.len() - 1];
        let json = report(&a.file, a.solid, a.welds.as_deref(), opts, main, compare);
        extra.push((r.clone(), json_bytes(&json, r)?));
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
        "{label}: {} (farthest {:.4}), method {}",
        h.counts_text(),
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
