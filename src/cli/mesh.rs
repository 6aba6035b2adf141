//! `weldmap mesh`: one STEP file's faces (all or those given) through `mesh_shell`, once per
//! method (three with `--compare`), into every output file, the report and the picture.

use super::args::{metres_per_unit, MeshArgs, MeshJob};
use super::{message_in, out, out_part};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use weldmap::job::assembly::parts_in;
use weldmap::job::{json_bytes, ShellJob};
use weldmap::options::Skin;
use weldmap::shell::deferred::defer_shell;
use weldmap::step::StepModel;
use weldmap::{export, mesh_sheet, step, svg, welds, Error, ShellMesh};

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
    if parts_in(&model) > 1 {
        return super::assembly::run(a, &job, &weld_file, vec![model]);
    }
    let t_read = t_start.elapsed().as_secs_f64() * 1e3;
    for w in &model.warnings {
        eprintln!("weldmap: warning: {}: {w}", a.file().display());
    }
    let mpu = metres_per_unit(job.units, &model);
    let shell = ShellJob::new(
        a.file(),
        &model,
        &a.faces,
        &weld_file,
        a.welds.as_deref(),
        mpu,
    )
    .map_err(|e| match e {
        // the library names the face, the user knows the flag
        Error::Options(m) => Error::Options(m.replacen(": face ", ": --face ", 1)),
        e => e,
    })?;
    if shell.left_out > 0 {
        eprintln!(
            "weldmap: note: {} weld(s) of {} lie on faces not selected with --face: left out",
            shell.left_out,
            a.welds
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default()
        );
    }
    let export_opts = export::ExportOptions {
        metres_per_unit: metres_per_unit(job.units, &model),
        ..job.export.clone()
    };
    let ctx = Ran {
        a,
        job: &job,
        shell: &shell,
        t_read,
        t_start,
    };
    if let Some(code) = deferred(&ctx, &export_opts)? {
        return Ok(code);
    }
    let runs = job
        .runs
        .iter()
        .map(|o| mesh_sheet(&shell.faces, &shell.welds, o).map_err(|e| e.in_file(a.file())))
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
    // a sheet solid's decks take its measured thickness unless --thickness gives one
    let export_opts = export_opts.with_measured(&[main.measured_thickness()]);
    let t_write = Instant::now();
    export::write_all(&main.mesh, &export_opts, &a.output, &extra)?;
    let written: Vec<PathBuf> = extra.into_iter().map(|e| e.0).collect();
    Ok(ctx.conclude(main, &runs, t_write, &written))
}

/// What a run of `mesh` has read and decided, for its report and its ending.
struct Ran<'r> {
    a: &'r MeshArgs,
    job: &'r MeshJob,
    shell: &'r ShellJob<'r>,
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
        let compare = self.a.compare.then_some(runs);
        let json = self.shell.report(&self.job.opts, main, compare);
        Ok(vec![(r.clone(), json_bytes(&json, r)?)])
    }

    /// Timings, warnings, the faces and their quality, the files written; the exit status.
    fn conclude(
        &self,
        main: &ShellMesh,
        runs: &[ShellMesh],
        t_write: Instant,
        extra: &[PathBuf],
    ) -> ExitCode {
        let (a, model) = (self.a, self.shell.model);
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
        if let Some(s) = &main.sheet {
            print_sheet(s, a.file(), &self.job.export);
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
fn deferred(ctx: &Ran, export_opts: &export::ExportOptions) -> weldmap::Result<Option<ExitCode>> {
    let (a, job) = (ctx.a, ctx.job);
    let opts = match job.runs.as_slice() {
        [one] if a.svg.is_none() && export::can_defer(&a.output) => one,
        _ => return Ok(None),
    };
    let Some(face) =
        defer_shell(&ctx.shell.faces, &ctx.shell.welds, opts).map_err(|e| e.in_file(a.file()))?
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
        // a face not meshed has its error as its warning: printed once, with the failures
        for w in r.warnings.iter().filter(|_| r.is_ok()) {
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

/// What was recognised of a sheet solid and which surface was meshed; a warning when its
/// thickness varies.
fn print_sheet(s: &weldmap::report::SheetReport, file: &Path, export: &export::ExportOptions) {
    let [lo, mean, hi] = s.thickness;
    let inner = s.skin == Skin::Inner;
    let what = match s.skin {
        Skin::Mid => "its mid-surface, the outer skin moved half the thickness inward",
        Skin::Inner => "its inner skin",
        _ => "its outer skin",
    };
    let deck = if export.part_thickness.is_empty() {
        format!("the decks' thickness {mean:.4}")
    } else {
        "the decks' thickness as given".to_string()
    };
    out!(
        "sheet solid: thickness {mean:.4} (from {lo:.4} to {hi:.4}); meshed {what} ({} faces); {} inner faces and {} strips left out; {deck}",
        if inner { s.inner.len() } else { s.outer.len() },
        if inner { s.outer.len() } else { s.inner.len() },
        s.strips.len(),
    );
    if s.welds_moved > 0 {
        out!(
            "sheet solid: {} weld(s) moved onto the skin, the farthest {:.4}",
            s.welds_moved,
            s.farthest_weld
        );
    }
    if s.tapered() {
        eprintln!(
            "weldmap: warning: {}: the sheet's thickness varies from {lo:.4} to {hi:.4}, over 10 % of its mean {mean:.4}",
            file.display()
        );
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
