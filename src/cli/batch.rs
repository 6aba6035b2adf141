//! `weldmap batch`: STEP files and directories of them meshed in parallel into one output
//! directory, with `summary.json` (every report) and `summary.csv` (a row per face).

use super::args::BatchArgs;
use super::dropped_line;
use super::{message, message_in, out};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use weldmap::export::{self, Format};
use weldmap::report::PlacementCounts;
use weldmap::{mesh_shell, step, welds, Error, FaceReport, MeshOptions, Method};

/// One input of a batch: what happened to it.
#[derive(serde::Serialize)]
struct FileSummary {
    input: String,
    welds_file: Option<String>,
    /// ok, partial (some faces not meshed or not converted) or failed.
    status: String,
    error: Option<String>,
    outputs: Vec<String>,
    nodes: usize,
    quads: usize,
    seconds: f64,
    /// How the file's welds ended up.
    weld_placements: PlacementCounts,
    /// Entities left out and ends supplied while reading the STEP file.
    step_warnings: Vec<String>,
    /// What `--strict` refuses in this file (merged or skipped welds, failing elements).
    strict_violations: Vec<String>,
    /// The method, element size or counts and quality limits the file was meshed with.
    method: Method,
    size: Option<f64>,
    counts: Option<(usize, usize)>,
    limits: weldmap::quality::Limits,
    /// Faces of the STEP file that could not be converted, so were not meshed.
    not_converted: Vec<NotConverted>,
    faces: Vec<FaceReport>,
}

/// A face of a batch input that could not be converted from STEP.
#[derive(serde::Serialize)]
struct NotConverted {
    face: usize,
    step_id: Option<u64>,
    reason: String,
}

impl FileSummary {
    fn new(path: &Path, welds_file: Option<&Path>, opts: &MeshOptions) -> FileSummary {
        FileSummary {
            input: path.display().to_string(),
            welds_file: welds_file.map(|p| p.display().to_string()),
            status: "ok".into(),
            error: None,
            outputs: vec![],
            nodes: 0,
            quads: 0,
            seconds: 0.0,
            weld_placements: PlacementCounts::default(),
            strict_violations: vec![],
            step_warnings: vec![],
            method: opts.method,
            size: opts.size,
            counts: opts.counts,
            limits: opts.limits,
            not_converted: vec![],
            faces: vec![],
        }
    }
}

pub fn run(b: &BatchArgs) -> weldmap::Result<ExitCode> {
    if b.jobs == Some(0) {
        return Err(Error::Options(
            "--jobs must be at least 1 (leave it out for one per core)".into(),
        ));
    }
    let opts = b.common.resolve(false)?;
    // the decks' options, checked before any file is read
    b.common.export()?;
    let formats = b.formats()?;
    let files = collect_inputs(&b.inputs)?;
    if files.is_empty() {
        return Err(Error::Options(
            "no STEP files (*.step, *.stp) among the inputs".into(),
        ));
    }
    std::fs::create_dir_all(&b.output).map_err(|source| Error::Write {
        path: b.output.clone(),
        source,
    })?;
    let pb = indicatif::ProgressBar::new(files.len() as u64);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} files, {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let totals = std::sync::Mutex::new((0usize, 0usize));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(b.jobs.unwrap_or(0))
        .build()
        .map_err(|e| Error::Options(format!("--jobs: {e}")))?;
    let summaries: Vec<FileSummary> = pool.install(|| {
        use rayon::prelude::*;
        files
            .par_iter()
            .map(|f| {
                let s = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    mesh_file(f, b, &opts, &formats)
                }))
                .unwrap_or_else(|_| FileSummary {
                    status: "failed".into(),
                    error: Some(
                        "internal error (panic); please report it with the input file".into(),
                    ),
                    ..FileSummary::new(&f.path, None, &opts)
                });
                if let Ok(mut t) = totals.lock() {
                    t.0 += s.faces.len();
                    t.1 += s.nodes;
                    pb.set_message(format!("{} faces, {} nodes", t.0, t.1));
                }
                pb.inc(1);
                s
            })
            .collect()
    });
    pb.finish_and_clear();
    write_summaries(&b.output, &summaries)?;
    Ok(print_outcome(&b.output, &summaries, b.common.strict))
}

/// Mesh one file of the batch and write its outputs; a failure is its summary, not an error.
fn mesh_file(input: &Input, b: &BatchArgs, opts: &MeshOptions, formats: &[Format]) -> FileSummary {
    let t = std::time::Instant::now();
    let path = input.path.as_path();
    let wf = welds_beside(path);
    let mut s = FileSummary::new(path, wf.as_deref(), opts);
    let res = (|| -> weldmap::Result<()> {
        let weld_file = match &wf {
            Some(p) => welds::read_file(p)?,
            None => Default::default(),
        };
        let model = step::read(path)?;
        let metres = super::args::metres_per_unit(b.common.units, &model);
        let weld_list = weld_file.welds_in(1000.0 * metres);
        s.step_warnings = model.warnings.clone();
        s.not_converted = model
            .dropped
            .iter()
            .map(|d| NotConverted {
                face: d.index,
                step_id: d.step_id,
                reason: d.reason.clone(),
            })
            .collect();
        let faces: Vec<&weldmap::model::Face> = model.faces.iter().collect();
        if faces.is_empty() {
            return Err(Error::Step {
                path: path.into(),
                what: "no face could be converted, nothing to mesh".into(),
            });
        }
        let mut opts = opts.clone();
        if b.common.method.is_none() && wf.is_some() {
            opts.method = Method::Constrained;
            s.method = opts.method;
        }
        // one solid's shell may be a sheet: its mid-surface (or the skin asked for)
        let r = if weldmap::job::assembly::parts_in(&model) == 1 {
            weldmap::mesh_sheet(&faces, &weld_list, &opts)
        } else {
            mesh_shell(&faces, &weld_list, &opts)
        }
        .map_err(|e| e.in_file(path))?;
        let stem = b.output.join(&input.stem);
        if let Some(dir) = stem.parent() {
            std::fs::create_dir_all(dir).map_err(|source| Error::Write {
                path: dir.into(),
                source,
            })?;
        }
        let outs: Vec<PathBuf> = formats
            .iter()
            .map(|f| {
                let mut name = stem.clone().into_os_string();
                name.push(format!(".{}", f.extension()));
                PathBuf::from(name)
            })
            .collect();
        let eo = export::ExportOptions {
            metres_per_unit: metres,
            ..b.common.export()?
        }
        .with_measured(&[r.measured_thickness()]);
        export::write_all(&r.mesh, &eo, &outs, &[])?;
        s.outputs = outs.iter().map(|p| p.display().to_string()).collect();
        s.nodes = r.mesh.nodes.len();
        s.quads = r.mesh.quads.len();
        s.weld_placements = r.placements();
        s.strict_violations = r.strict_violations();
        if !r.failed.is_empty() || !model.dropped.is_empty() {
            s.status = "partial".into();
            let mut why: Vec<String> = r.failed.iter().map(|e| message_in(e, path)).collect();
            why.extend(model.dropped.iter().map(dropped_line));
            s.error = Some(why.join("; "));
        }
        s.faces = r.reports;
        Ok(())
    })();
    if let Err(e) = res {
        s.status = "failed".into();
        s.error = Some(message(&e));
    }
    s.seconds = t.elapsed().as_secs_f64();
    s
}

/// One STEP file of a batch and where its outputs go: `OUTDIR/<stem>.<ext>`, `stem` being its
/// path relative to the directory it was found under (its bare name when named directly).
struct Input {
    path: PathBuf,
    stem: PathBuf,
}

/// STEP files named directly, or found under directories (sorted, for a stable order), each
/// once. Two that would write the same outputs are refused, naming both.
fn collect_inputs(inputs: &[PathBuf]) -> weldmap::Result<Vec<Input>> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
        for e in std::fs::read_dir(dir)? {
            let p = e?.path();
            if p.is_dir() {
                walk(&p, out)?;
            } else if p
                .extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| x.eq_ignore_ascii_case("step") || x.eq_ignore_ascii_case("stp"))
            {
                out.push(p);
            }
        }
        Ok(())
    }
    let mut files: Vec<Input> = Vec::new();
    for i in inputs {
        if i.is_dir() {
            let mut found = Vec::new();
            walk(i, &mut found).map_err(|source| Error::Read {
                path: i.clone(),
                source,
            })?;
            found.sort();
            files.extend(found.into_iter().map(|path| Input {
                stem: path.strip_prefix(i).unwrap_or(&path).with_extension(""),
                path,
            }));
        } else if i.exists() {
            let name = i
                .file_name()
                .map(PathBuf::from)
                .unwrap_or_else(|| i.clone());
            files.push(Input {
                stem: name.with_extension(""),
                path: i.clone(),
            });
        } else {
            return Err(Error::Read {
                path: i.clone(),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "no such file or directory",
                ),
            });
        }
    }
    // the same file reached twice (a directory and a file in it) is meshed once
    let mut seen = std::collections::HashSet::new();
    files.retain(|f| seen.insert(std::fs::canonicalize(&f.path).unwrap_or(f.path.clone())));
    let mut by_stem: std::collections::HashMap<&Path, &Path> = Default::default();
    for f in &files {
        if let Some(other) = by_stem.insert(&f.stem, &f.path) {
            return Err(Error::Options(format!(
                "{} and {} would both write {}.*: rename one, or give their common directory as the input",
                other.display(),
                f.path.display(),
                f.stem.display()
            )));
        }
    }
    Ok(files)
}

/// `X_welds.csv` or `X.welds.csv` beside `X.step`.
fn welds_beside(step: &Path) -> Option<PathBuf> {
    let stem = step.file_stem()?.to_str()?;
    let dir = step.parent().unwrap_or(Path::new("."));
    ["_welds", ".welds"]
        .iter()
        .flat_map(|sep| ["csv", "mcf", "xml"].map(|ext| format!("{stem}{sep}.{ext}")))
        .map(|n| dir.join(n))
        .find(|p| p.exists())
}

/// `summary.json` (everything) and `summary.csv` (a row per face, or per file that failed).
fn write_summaries(dir: &Path, summaries: &[FileSummary]) -> weldmap::Result<()> {
    let werr = |name: &str| {
        let p = dir.join(name);
        move |e: &dyn std::fmt::Display| Error::Write {
            path: p.clone(),
            source: std::io::Error::other(e.to_string()),
        }
    };
    let json = serde_json::to_vec_pretty(summaries).map_err(|e| werr("summary.json")(&e))?;
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in csv_rows(summaries) {
        w.write_record(&row).map_err(|e| werr("summary.csv")(&e))?;
    }
    let csv_bytes = w.into_inner().map_err(|e| werr("summary.csv")(&e))?;
    export::write_all(
        &weldmap::QuadMesh::default(),
        &export::ExportOptions::default(),
        &[],
        &[
            (dir.join("summary.json"), json),
            (dir.join("summary.csv"), csv_bytes),
        ],
    )
}

/// The rows of `summary.csv`, header first.
fn csv_rows(summaries: &[FileSummary]) -> Vec<Vec<String>> {
    let head = [
        "input",
        "file_status",
        "face",
        "step_id",
        "status",
        "counts",
        "nodes",
        "quads",
        "triangles",
        "welds_honoured",
        "welds_on_node",
        "welds_merged",
        "welds_on_boundary",
        "welds_skipped",
        "min_distortion",
        "failing_elements",
        "seconds",
        "error",
    ];
    let mut rows = vec![head.map(String::from).to_vec()];
    for s in summaries {
        if s.faces.is_empty() && s.not_converted.is_empty() {
            let mut row = vec![String::new(); head.len()];
            row[0] = s.input.clone();
            row[1] = s.status.clone();
            row[4] = s.status.clone();
            row[6..14].fill("0".into());
            row[16] = format!("{:.3}", s.seconds);
            row[17] = s.error.clone().unwrap_or_default();
            rows.push(row);
        }
        for d in &s.not_converted {
            let mut row = vec![String::new(); head.len()];
            row[0] = s.input.clone();
            row[1] = s.status.clone();
            row[2] = d.face.to_string();
            row[3] = d.step_id.map(|i| i.to_string()).unwrap_or_default();
            row[4] = "not converted".into();
            row[6..14].fill("0".into());
            row[17] = d.reason.clone();
            rows.push(row);
        }
        for f in &s.faces {
            let counts: Vec<String> = f.counts.iter().map(|c| c.to_string()).collect();
            let ms: f64 = f.timings_ms.values().sum();
            let tri_failing = f.triangle_quality.as_ref().map_or(0, |t| t.failing_any);
            rows.push(vec![
                s.input.clone(),
                s.status.clone(),
                f.face.to_string(),
                f.step_id.map(|i| i.to_string()).unwrap_or_default(),
                f.status.name().to_string(),
                counts.join("x"),
                f.nodes.to_string(),
                f.quads.to_string(),
                f.triangles.to_string(),
                f.weld_placements.honoured().to_string(),
                f.weld_placements.on_node.to_string(),
                f.weld_placements.merged.to_string(),
                f.weld_placements.on_boundary.to_string(),
                f.weld_placements.skipped.to_string(),
                if f.quads > 0 {
                    format!("{:.4}", f.quality.get("distortion").min)
                } else {
                    String::new()
                },
                (f.quality.failing_any + tri_failing).to_string(),
                format!("{:.3}", ms / 1e3),
                f.warnings.join("; "),
            ]);
        }
    }
    rows
}

/// The closing line, a line per file that failed, and the exit code: 3 when any did, else 4
/// with `--strict` when any file has what it refuses.
fn print_outcome(dir: &Path, summaries: &[FileSummary], strict: bool) -> ExitCode {
    let failed: Vec<&FileSummary> = summaries.iter().filter(|s| s.status != "ok").collect();
    let faces: usize = summaries.iter().map(|s| s.faces.len()).sum();
    let nodes: usize = summaries.iter().map(|s| s.nodes).sum();
    out!(
        "{} files: {} ok, {} not; {} faces, {} nodes; summary in {}",
        summaries.len(),
        summaries.len() - failed.len(),
        failed.len(),
        faces,
        nodes,
        dir.join("summary.json").display()
    );
    for s in &failed {
        let why = s.error.as_deref().unwrap_or("");
        let why = why.strip_prefix(&format!("{}: ", s.input)).unwrap_or(why);
        eprintln!("weldmap: {}: {} ({})", s.input, why, s.status);
    }
    let mut welds = PlacementCounts::default();
    for s in summaries {
        welds.add(&s.weld_placements);
    }
    out!("welds: {}", welds.text());
    if !failed.is_empty() {
        return ExitCode::from(3);
    }
    let refused: Vec<&FileSummary> = summaries
        .iter()
        .filter(|s| !s.strict_violations.is_empty())
        .collect();
    if strict && !refused.is_empty() {
        for s in &refused {
            eprintln!(
                "weldmap: --strict: {}: {}",
                s.input,
                s.strict_violations.join("; ")
            );
        }
        return ExitCode::from(4);
    }
    ExitCode::SUCCESS
}
