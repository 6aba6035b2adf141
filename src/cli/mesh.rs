//! `weldmap mesh`: one STEP file's faces (all or those given) through `mesh_shell`, once per
//! method (three with `--compare`), into every output file, the report and the picture.

use super::args::{metres_per_unit, MeshArgs, MeshJob};
use super::{dropped_line, message_in, out, out_part};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use weldmap::model::Face;
use weldmap::shell::deferred::defer_shell;
use weldmap::shell::welds_on_selected;
use weldmap::step::StepModel;
use weldmap::{export, mesh_shell, step, svg, welds, Error, ShellMesh};

pub fn run(a: &MeshArgs) -> weldmap::Result<ExitCode> {
    let job = a.resolve()?;
    let weld_file = match &a.welds {
        Some(p) => welds::read_file(p)?,
        None => Default::default(),
    };
    for (kind, n) in &weld_file.not_used {
        eprintln!(
            "weldmap: note: {}: {n} {kind} connection(s) not used (only point welds are meshed)",
            a.welds
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        );
    }
    if weld_file.welds.is_empty() && a.common.method == Some(super::args::MethodArg::Constrained) {
        eprintln!("weldmap: note: --method constrained without welds meshes as plain TFI");
    }
    let t_start = Instant::now();
    if a.files.len() > 1 {
        let models = a
            .files
            .iter()
            .map(|f| step::read(f))
            .collect::<weldmap::Result<_>>()?;
        return super::assembly::run(a, &job, &weld_file, models);
    }
    let model = step::read(a.file())?;
    if super::assembly::parts_in(&model) > 1 {
        return super::assembly::run(a, &job, &weld_file, vec![model]);
    }
    let t_read = t_start.elapsed().as_secs_f64() * 1e3;
    let mut weld_list = weld_file.welds_in(1000.0 * metres_per_unit(job.units, &model));
    for w in &model.warnings {
        eprintln!("weldmap: warning: {}: {w}", a.file().display());
    }
    let selected = select_faces(a, &model)?;
    // a weld file of the whole shell with --face: only the selected faces' welds are placed
    let mut left_out = 0;
    if !a.faces.is_empty() && !weld_list.is_empty() {
        let all: Vec<&Face> = model.faces.iter().collect();
        let (kept, left) = welds_on_selected(&all, &weld_list, |f| a.faces.contains(&f.index));
        (weld_list, left_out) = (kept, left);
        if left > 0 {
            eprintln!(
                "weldmap: note: {left} weld(s) of {} lie on faces not selected with --face: left out",
                a.welds.as_ref().map(|p| p.display().to_string()).unwrap_or_default()
            );
        }
    }
    let export_opts = export::ExportOptions {
        metres_per_unit: metres_per_unit(job.units, &model),
        ..job.export.clone()
    };
    let ctx = Ran {
        a,
        job: &job,
        model: &model,
        weld_file: &weld_file,
        left_out,
        t_read,
        t_start,
    };
    if let Some(code) = deferred(&ctx, &selected, &weld_list, &export_opts)? {
        return Ok(code);
    }
    let runs = job
        .runs
        .iter()
        .map(|o| mesh_shell(&selected, &weld_list, o).map_err(|e| e.in_file(a.file())))
        .collect::<weldmap::Result<Vec<ShellMesh>>>()?;
    // the files hold the mesh of the method asked for (constrained by default with --welds)
    let main = runs
        .iter()
        .rfind(|r| r.method == job.opts.method)
        .unwrap_or(&runs[runs.len() - 1]);
    let mut extra = ctx.report(main, &runs)?;
    if let Some(p) = &a.svg {
        extra.push((p.clone(), picture(a, &job, &runs, p)?));
    }
    let t_write = Instant::now();
    export::write_all(&main.mesh, &export_opts, &a.output, &extra)?;
    let written: Vec<PathBuf> = extra.into_iter().map(|e| e.0).collect();
    Ok(ctx.conclude(main, &runs, t_write, &written))
}

/// What a run of `mesh` has read and decided, for its report and its ending.
struct Ran<'r> {
    a: &'r MeshArgs,
    job: &'r MeshJob,
    model: &'r StepModel,
    weld_file: &'r welds::WeldFile,
    /// Welds of the file on faces not selected.
    left_out: usize,
    t_read: f64,
    t_start: Instant,
}

impl Ran<'_> {
    /// The `--report` file's bytes, if one was asked for.
    fn report(
        &self,
        main: &ShellMesh,
        runs: &[ShellMesh],
    ) -> weldmap::Result<Vec<(PathBuf, Vec<u8>)>> {
        let Some(r) = &self.a.report else {
            return Ok(vec![]);
        };
        let mut json = report_json(self.a, self.job, self.model, main, runs)?;
        json["welds_left_out"] = self.left_out.into();
        json["welds_not_used"] = self
            .weld_file
            .not_used
            .iter()
            .map(|(k, n)| serde_json::json!({"kind": k, "count": n}))
            .collect();
        Ok(vec![(r.clone(), to_bytes(&json, r)?)])
    }

    /// Timings, warnings, the faces and their quality, the files written; the exit status.
    fn conclude(
        &self,
        main: &ShellMesh,
        runs: &[ShellMesh],
        t_write: Instant,
        extra: &[PathBuf],
    ) -> ExitCode {
        let (a, model) = (self.a, self.model);
        if a.timings {
            print_timings(model, main, self.t_read, t_write, self.t_start);
        }
        for d in &model.dropped {
            eprintln!(
                "weldmap: warning: {}: face {} (STEP #{}) not converted: {}",
                a.file().display(),
                d.index,
                d.step_id.unwrap_or(0),
                d.reason
            );
        }
        print_faces(main, a.file());
        if main.reports.len() > 1 || !a.compare {
            print_quality(main);
        }
        if a.compare {
            out_part!("{}", compare_table(runs));
        }
        for o in a.output.iter().chain(extra) {
            out!("wrote {}", o.display());
        }
        exit_status(a, model, main)
    }
}

/// The run as a deferred grid when it can be one (one face, one method, no welds, no
/// picture, every output binary glTF or msh; see `shell::deferred`): its rows are written as they
/// are made and never held. None: mesh it as usual.
fn deferred(
    ctx: &Ran,
    selected: &[&Face],
    weld_list: &[welds::Weld],
    export_opts: &export::ExportOptions,
) -> weldmap::Result<Option<ExitCode>> {
    let (a, job) = (ctx.a, ctx.job);
    let opts = match job.runs.as_slice() {
        [one] if a.svg.is_none() && export::can_defer(&a.output) => one,
        _ => return Ok(None),
    };
    let Some(face) = defer_shell(selected, weld_list, opts).map_err(|e| e.in_file(a.file()))?
    else {
        return Ok(None);
    };
    let t_write = Instant::now();
    let mut report_files = vec![];
    let summary = export::write_all_deferred(&face, &opts.limits, export_opts, &a.output, |q| {
        let shell = face.finish(q.clone(), 0.0);
        let files = ctx.report(&shell, std::slice::from_ref(&shell))?;
        report_files = files.iter().map(|f| f.0.clone()).collect();
        Ok(files)
    })?;
    let main = face.finish(summary, t_write.elapsed().as_secs_f64() * 1e3);
    Ok(Some(ctx.conclude(
        &main,
        std::slice::from_ref(&main),
        t_write,
        &report_files,
    )))
}

/// The faces `--face` names (all when none), each checked to exist and to have converted.
fn select_faces<'m>(a: &MeshArgs, model: &'m StepModel) -> weldmap::Result<Vec<&'m Face>> {
    let total = model.faces.len() + model.dropped.len();
    for &f in &a.faces {
        if f >= total {
            return Err(Error::Options(format!(
                "{}: --face {f} does not exist (the file has {total} faces, 0..{})",
                a.file().display(),
                total.saturating_sub(1)
            )));
        }
        if let Some(d) = model.dropped.iter().find(|d| d.index == f) {
            return Err(Error::Face {
                path: a.file().clone(),
                face: format!("face {} (STEP #{})", f, d.step_id.unwrap_or(0)),
                what: format!("not converted: {}", d.reason),
            });
        }
    }
    let selected: Vec<&Face> = model
        .faces
        .iter()
        .filter(|f| a.faces.is_empty() || a.faces.contains(&f.index))
        .collect();
    if selected.is_empty() {
        let why: Vec<String> = model.dropped.iter().map(dropped_line).collect();
        return Err(Error::Step {
            path: a.file().clone(),
            what: format!(
                "no face could be converted, nothing to mesh: {}",
                why.join("; ")
            ),
        });
    }
    Ok(selected)
}

/// The `--report` JSON.
fn report_json(
    a: &MeshArgs,
    job: &MeshJob,
    model: &StepModel,
    main: &ShellMesh,
    runs: &[ShellMesh],
) -> weldmap::Result<serde_json::Value> {
    let mut json = serde_json::json!({
        "input": a.file().display().to_string(),
        "welds_file": a.welds.as_ref().map(|p| p.display().to_string()),
        "method": job.opts.method,
        "size": job.opts.size,
        "counts": job.opts.counts.map(|(m, n)| [m, n]),
        "limits": job.opts.limits,
        "nodes": main.counts()[0],
        "quads": main.counts()[1],
        "triangles": main.counts()[2],
        "quality": main.summary,
        "triangle_quality": main.triangle_summary(),
        "dropped_faces": model.dropped,
        "step_warnings": model.warnings,
        "faces": main.reports,
    });
    if a.compare {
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
    Ok(json)
}

fn to_bytes(json: &serde_json::Value, path: &Path) -> weldmap::Result<Vec<u8>> {
    serde_json::to_vec_pretty(json).map_err(|e| Error::Write {
        path: path.into(),
        source: std::io::Error::other(e),
    })
}

/// The `--svg` picture: the main method's mesh, or a panel per method with `--compare`.
fn picture(
    a: &MeshArgs,
    job: &MeshJob,
    runs: &[ShellMesh],
    path: &Path,
) -> weldmap::Result<Vec<u8>> {
    let quals: Vec<Vec<_>> = runs.iter().map(|r| r.mesh.quality().into_owned()).collect();
    let panels: Vec<svg::Panel> = runs
        .iter()
        .zip(&quals)
        .filter(|(r, _)| a.compare || r.method == job.opts.method)
        .map(|(r, q)| svg::Panel {
            title: r.label(),
            mesh: &r.mesh,
            quality: q,
        })
        .collect();
    let mut buf = Vec::new();
    svg::write(&panels, job.view, &mut buf).map_err(|source| Error::Write {
        path: path.into(),
        source,
    })?;
    Ok(buf)
}

/// `--timings`: the STEP read, the plan, each face stage summed over the faces, the writing.
fn print_timings(
    model: &StepModel,
    main: &ShellMesh,
    t_read: f64,
    t_write: Instant,
    t_start: Instant,
) {
    eprintln!("timing: read STEP {t_read:.1} ms");
    for (k, v) in &model.timings_ms {
        eprintln!("timing:   STEP {k} {v:.1} ms");
    }
    let mut sum: std::collections::BTreeMap<&str, f64> = Default::default();
    for r in &main.reports {
        for (k, v) in &r.timings_ms {
            *sum.entry(k.as_str()).or_default() += v;
        }
    }
    if main.reports.len() > 1 {
        eprintln!(
            "timing: plan {:.1} ms (every face's boundary analysis and the shell's chains)",
            main.plan_ms
        );
    }
    for (k, v) in sum {
        eprintln!("timing: {k} {v:.1} ms over {} face(s)", main.reports.len());
    }
    eprintln!(
        "timing: write {:.1} ms, total {:.1} ms",
        t_write.elapsed().as_secs_f64() * 1e3,
        t_start.elapsed().as_secs_f64() * 1e3
    );
}

/// A line per face and its warnings, or one summary line for a big shell (the report has
/// every face).
fn print_faces(main: &ShellMesh, file: &Path) {
    let reports = &main.reports;
    if reports.len() > 20 {
        out!(
            "{} faces meshed ({} not): {} nodes, {} quads",
            main.meshed(),
            reports.len() - main.meshed(),
            main.counts()[0],
            main.counts()[1],
        );
        print_placements(main);
        return;
    }
    for r in reports {
        let max_snap = r.welds.iter().map(|w| w.snap_distance).fold(0.0, f64::max);
        let (kind, elements) = if r.triangles > 0 {
            (
                "not mappable, filled with triangles".to_string(),
                format!("{} triangles", r.triangles),
            )
        } else {
            (
                format!("{} sides, counts {:?}", r.sides, r.counts),
                format!("{} quads", r.quads),
            )
        };
        let step_id = r
            .step_id
            .map(|i| format!(" (STEP #{i})"))
            .unwrap_or_default();
        out!(
            "face {}{step_id}: {kind}, {} nodes, {elements}, welds {}, merged groups {}, largest snap distance {:.4}",
            r.face,
            r.nodes,
            r.weld_placements.text(),
            r.merged_groups.len(),
            max_snap
        );
        for w in &r.warnings {
            eprintln!(
                "weldmap: warning: {}: face {}{step_id}: {w}",
                file.display(),
                r.face
            );
        }
    }
    if reports.len() > 1 {
        print_placements(main);
    }
}

/// The file's weld placements in one line, with the farthest weld from its node.
fn print_placements(main: &ShellMesh) {
    let c = main.placements();
    if c.honoured() + c.merged + c.skipped > 0 {
        out!(
            "welds: {}; farthest from its node {:.4}",
            c.text(),
            main.farthest_weld()
        );
    }
}

/// The quality tables of quads and of triangles.
fn print_quality(main: &ShellMesh) {
    out!("quality ({} quads):", main.counts()[1]);
    out_part!("{}", main.summary.table());
    if let Some(t) = main.triangle_summary() {
        out!(
            "triangle quality ({} triangles of filled faces):",
            main.counts()[2]
        );
        out_part!("{}", t.tri_table());
    }
}

/// The `--compare` table: a column per method.
fn compare_table(runs: &[ShellMesh]) -> String {
    let mut s = format!("{:<34}", "");
    for r in runs {
        s += &format!("{:>20}", r.label());
    }
    s += "\n";
    let row = |name: &str, f: &dyn Fn(&ShellMesh) -> String| {
        let mut line = format!("{name:<34}");
        for r in runs {
            line += &format!("{:>20}", f(r));
        }
        line + "\n"
    };
    let d = |r: &ShellMesh| r.summary.get("distortion");
    s += &row("elements", &|r| r.counts()[1].to_string());
    s += &row("min D", &|r| format!("{:.4}", d(r).min));
    s += &row("mean D", &|r| format!("{:.4}", d(r).mean));
    s += &row("worst skew (deg)", &|r| {
        format!("{:.2}", r.summary.get("skew_deg").max)
    });
    s += &row("worst aspect ratio", &|r| {
        format!("{:.3}", r.summary.get("aspect_ratio").max)
    });
    s += &row("elements failing any limit", &|r| {
        r.summary.failing_any.to_string()
    });
    s += &row("largest weld-to-node distance", &|r| {
        format!("{:.4}", r.weld_to_node)
    });
    s += &row("largest node drag onto a weld", &|r| {
        format!("{:.4}", r.max_snap)
    });
    s
}

/// Exit 3 (with the reasons on stderr) when a selected face was not meshed.
fn exit_status(a: &MeshArgs, model: &StepModel, main: &ShellMesh) -> ExitCode {
    let dropped_selected = model
        .dropped
        .iter()
        .filter(|d| a.faces.is_empty() || a.faces.contains(&d.index))
        .count();
    let not_meshed = main.failed.len() + dropped_selected;
    if not_meshed == 0 {
        let violations = main.strict_violations();
        if a.common.strict && !violations.is_empty() {
            eprintln!("weldmap: --strict: {}", violations.join("; "));
            return ExitCode::from(4);
        }
        return ExitCode::SUCCESS;
    }
    for f in &main.failed {
        eprintln!("weldmap: {}", message_in(f, a.file()));
    }
    eprintln!(
        "weldmap: {} of {} faces not meshed; the files hold the others",
        not_meshed,
        not_meshed + main.meshed()
    );
    ExitCode::from(3)
}
