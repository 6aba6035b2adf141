//! Thin CLI: arguments → options → pipeline → files and report.

use clap::{Parser, Subcommand};

/// println! that does not panic when stdout is closed (`weldmap ... | head`).
macro_rules! out {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// print! likewise.
macro_rules! out_part {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stdout(), $($t)*);
    }};
}
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use weldmap::pipeline::{FaceReport, MeshOptions, Method};
use weldmap::quality::{summary, Limits, QualitySummary};
use weldmap::sides::{analyse, Sides};
use weldmap::{export, step, svg, welds, Error, QuadMesh};

#[derive(Parser)]
#[command(
    name = "weldmap",
    version,
    about = "Structured quad meshes of CAD faces whose grid lines pass through spot welds"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the faces of a STEP file: surface, loops, corners, sides, and whether each is mappable.
    Inspect {
        /// STEP file (AP203/AP214/AP242 as OpenCASCADE writes it).
        file: PathBuf,
    },
    /// Mesh faces of a STEP file with structured quads.
    Mesh(Box<MeshArgs>),
    /// Mesh many STEP files (or directories of them) in parallel into one output directory.
    Batch(Box<BatchArgs>),
}

#[derive(clap::Args)]
struct BatchArgs {
    /// STEP files, or directories searched (recursively) for *.step / *.stp.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Output directory (created if missing): one file per input and format, summary.json and summary.csv.
    #[arg(short, long = "output")]
    output: PathBuf,
    /// Target element size, in model units.
    #[arg(long, conflicts_with = "counts", allow_hyphen_values = true)]
    size: Option<f64>,
    /// Element counts M,N per face.
    #[arg(long, value_parser = parse_counts)]
    counts: Option<(usize, usize)>,
    /// Output formats, comma separated: obj, glb, gltf, bdf, inp, vtu, msh.
    #[arg(long, value_delimiter = ',', default_value = "glb")]
    format: Vec<String>,
    /// Files meshed at once (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// constrained (default where a weld file is found), snap or plain.
    #[arg(long, value_enum)]
    method: Option<Method>,
    #[command(flatten)]
    face: FaceArgs,
}

/// What `mesh` and `batch` do with bad welds, big meshes and faces that cannot be mapped.
#[derive(clap::Args)]
struct FaceArgs {
    /// Skip bad welds with a warning instead of failing (the face, or the file in a batch).
    #[arg(long)]
    skip_bad_welds: bool,
    /// Refuse meshes with more nodes than this, per face.
    #[arg(long, default_value_t = 20_000_000)]
    max_nodes: usize,
    /// What to do with a face that cannot be mapped (a hole, not 3 or 4 corners): leave it
    /// out (none, exit 3) or fill it with triangles conforming to its neighbours (tri).
    #[arg(long, value_enum, default_value = "none")]
    fallback: Fallback,
}

/// `--fallback`: what becomes of a face that cannot be mapped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Fallback {
    /// Leave it out and report it (exit 3).
    None,
    /// Fill it with triangles conforming to its neighbours.
    Tri,
}

#[derive(clap::Args)]
struct MeshArgs {
    /// STEP file.
    file: PathBuf,
    /// Weld CSV (header with x,y,z and optional id).
    #[arg(long)]
    welds: Option<PathBuf>,
    /// Target element size, in model units (mm for cadquery files).
    #[arg(long, conflicts_with = "counts", allow_hyphen_values = true)]
    size: Option<f64>,
    /// Element counts M,N along the P/Q and R/S pairs of sides.
    #[arg(long, value_parser = parse_counts)]
    counts: Option<(usize, usize)>,
    /// Mesh only these faces (0-based index as `inspect` lists them); repeatable.
    #[arg(long = "face")]
    faces: Vec<usize>,
    /// Corner vertex indices i,j,k,l (or i,j,k) of the outer loop.
    #[arg(long, value_delimiter = ',')]
    corners: Option<Vec<usize>>,
    /// constrained (default with --welds), snap (nearest-node baseline) or plain (welds ignored).
    #[arg(long, value_enum)]
    method: Option<Method>,
    /// Soft points closer than this merge (default 0.5 × size).
    #[arg(long)]
    merge_tol: Option<f64>,
    /// Welds farther than this from the face are refused (default 0.5 × size).
    #[arg(long)]
    weld_tol: Option<f64>,
    #[command(flatten)]
    face: FaceArgs,
    /// Output file(s); the format follows the extension: .obj .glb .gltf .bdf .inp .vtu .msh.
    /// Repeatable.
    #[arg(short, long = "output", required = true)]
    output: Vec<PathBuf>,
    /// JSON report.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Length unit of the model, overriding the STEP file's: mm, cm, m or in.
    #[arg(long)]
    units: Option<String>,
    /// Shell thickness for the solver decks, in model units.
    #[arg(long, default_value_t = 1.0)]
    thickness: f64,
    /// Shell material for the solver decks: steel or aluminium (mm-t-s units).
    #[arg(long, default_value = "steel")]
    material: String,
    /// Print the wall time of each stage on stderr.
    #[arg(long)]
    timings: bool,
    /// Mesh with plain, snap and constrained and print one table side by side.
    #[arg(long)]
    compare: bool,
    /// SVG picture of the mesh coloured by distortion D (three panels with --compare).
    #[arg(long)]
    svg: Option<PathBuf>,
    /// View direction x,y,z for the picture (default: the mesh's mean normal).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    view: Option<Vec<f64>>,
    /// Quality limits from a TOML file (keys as in the report's limits object).
    #[arg(long)]
    limits: Option<PathBuf>,
    /// Limit: minimum distortion D (default 0.7).
    #[arg(long)]
    min_distortion: Option<f64>,
    /// Limit: minimum scaled Jacobian (default 0.5).
    #[arg(long)]
    min_scaled_jacobian: Option<f64>,
    /// Limit: maximum aspect ratio (default 5).
    #[arg(long)]
    max_aspect: Option<f64>,
    /// Limit: maximum skew in degrees (default 45).
    #[arg(long)]
    max_skew: Option<f64>,
    /// Limit: maximum warp in degrees (default 15).
    #[arg(long)]
    max_warp: Option<f64>,
    /// Limit: maximum taper (default 0.5).
    #[arg(long)]
    max_taper: Option<f64>,
    /// Limit: minimum interior angle in degrees (default 45).
    #[arg(long)]
    min_angle: Option<f64>,
    /// Limit: maximum interior angle in degrees (default 135).
    #[arg(long)]
    max_angle: Option<f64>,
}

fn limits(a: &MeshArgs) -> weldmap::Result<Limits> {
    let mut l = match &a.limits {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|source| Error::Read {
                path: p.clone(),
                source,
            })?;
            toml::from_str::<Limits>(&text).map_err(|e| {
                Error::Options(format!(
                    "{}: {}",
                    p.display(),
                    e.to_string()
                        .lines()
                        .next()
                        .unwrap_or("invalid limits")
                        .trim()
                ))
            })?
        }
        None => Limits::default(),
    };
    let set = |dst: &mut f64, v: Option<f64>| {
        if let Some(v) = v {
            *dst = v;
        }
    };
    set(&mut l.min_distortion, a.min_distortion);
    set(&mut l.min_scaled_jacobian, a.min_scaled_jacobian);
    set(&mut l.max_aspect, a.max_aspect);
    set(&mut l.max_skew, a.max_skew);
    set(&mut l.max_warp, a.max_warp);
    set(&mut l.max_taper, a.max_taper);
    set(&mut l.min_angle, a.min_angle);
    set(&mut l.max_angle, a.max_angle);
    Ok(l)
}

fn parse_counts(s: &str) -> Result<(usize, usize), String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 2 {
        return Err(format!("expected M,N, got '{s}'"));
    }
    let p = |x: &str| {
        x.trim()
            .parse::<usize>()
            .map_err(|_| format!("'{x}' is not a whole number"))
    };
    let (m, n) = (p(parts[0])?, p(parts[1])?);
    if m == 0 || n == 0 {
        return Err(format!("counts must be at least 1, got {m},{n}"));
    }
    if m > 100_000 || n > 100_000 {
        return Err(format!(
            "counts above 100000 per side are not sensible, got {m},{n}"
        ));
    }
    Ok((m, n))
}

/// The message a caught panic carried.
fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}

fn main() -> ExitCode {
    // panics are caught per face and reported as one line; the default hook would print more
    std::panic::set_hook(Box::new(|_| {}));
    let cli = Cli::parse();
    let res = std::panic::catch_unwind(move || match cli.command {
        Command::Inspect { file } => inspect(&file),
        Command::Mesh(args) => mesh(*args),
        Command::Batch(args) => batch(*args),
    })
    .unwrap_or_else(|p| {
        Err(Error::Internal {
            face: "weldmap".into(),
            what: panic_message(p.as_ref()),
        })
    });
    match res {
        Ok(code) => code,
        Err(e) => {
            eprintln!("weldmap: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
    }
}

fn inspect(file: &Path) -> weldmap::Result<ExitCode> {
    let model = step::read(file)?;
    out!(
        "{}: {} face(s), length unit {} mm",
        file.display(),
        model.faces.len() + model.dropped.len(),
        model.mm_per_unit
    );
    for d in &model.dropped {
        out!(
            "face {} (STEP #{}): NOT CONVERTED: {}",
            d.index,
            d.step_id.map(|i| i.to_string()).unwrap_or("?".into()),
            d.reason
        );
    }
    for face in &model.faces {
        let an = analyse(face, None);
        out!(
            "{}: {}, {} loop(s), {} edge(s) in the outer loop, size {:.4}",
            face.label(),
            face.kind,
            face.loops.len(),
            an.outer.edges.len(),
            an.size
        );
        let n = an.outer.pts.len();
        for (k, &vi) in an.outer.vertex_at.iter().enumerate() {
            let p = an.outer.pts[vi % n.max(1)].p;
            out!(
                "  vertex {k}: ({:.4}, {:.4}, {:.4}) interior angle {:.1}°",
                p.x,
                p.y,
                p.z,
                an.angles[k]
            );
        }
        match &an.sides {
            Ok(Sides::Four {
                corners,
                p,
                q,
                r,
                s,
            }) => {
                out!("  corners {corners:?}: 4 sides, mappable");
                for (name, c) in [
                    ("P (bottom)", p),
                    ("S (right)", s),
                    ("Q (top)", q),
                    ("R (left)", r),
                ] {
                    out!("    side {name}: length {:.4}", c.length());
                }
            }
            Ok(Sides::Three { corners, sides }) => {
                out!("  corners {corners:?}: 3 sides, mappable by the tri-primitive split");
                for (k, c) in sides.iter().enumerate() {
                    out!("    side {k}: length {:.4}", c.length());
                }
            }
            Err(why) => out!("  not mappable: {why}"),
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn mesh(a: MeshArgs) -> weldmap::Result<ExitCode> {
    for o in &a.output {
        export::Format::from_path(o)?;
    }
    for (name, v) in [("--merge-tol", a.merge_tol), ("--weld-tol", a.weld_tol)] {
        if let Some(v) = v {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::Options(format!(
                    "{name} must be a non-negative number, got {v}"
                )));
            }
        }
    }
    // sizes are checked before the STEP file is read, by the rule the pipeline applies
    MeshOptions {
        size: a.size,
        counts: a.counts,
        ..Default::default()
    }
    .validate()?;
    let weld_list = match &a.welds {
        Some(p) => welds::read(p)?,
        None => Vec::new(),
    };
    let method = a.method.unwrap_or(if a.welds.is_some() {
        Method::Constrained
    } else {
        Method::Plain
    });
    let t_start = std::time::Instant::now();
    let model = step::read(&a.file)?;
    let t_read = t_start.elapsed().as_secs_f64() * 1e3;
    let opts = MeshOptions {
        size: a.size,
        counts: a.counts,
        corners: a.corners.clone(),
        method,
        merge_tol: a.merge_tol,
        weld_tol: a.weld_tol,
        skip_bad_welds: a.face.skip_bad_welds,
        max_nodes: a.face.max_nodes,
        fallback_tri: a.face.fallback == Fallback::Tri,
        limits: limits(&a)?,
    };
    let total = model.faces.len() + model.dropped.len();
    for &f in &a.faces {
        if f >= total {
            return Err(Error::Options(format!(
                "{}: --face {f} does not exist (the file has {total} faces, 0..{})",
                a.file.display(),
                total.saturating_sub(1)
            )));
        }
        if let Some(d) = model.dropped.iter().find(|d| d.index == f) {
            return Err(Error::Face {
                path: a.file.clone(),
                face: format!("face {} (STEP #{})", f, d.step_id.unwrap_or(0)),
                what: format!("not converted: {}", d.reason),
            });
        }
    }
    let selected: Vec<_> = model
        .faces
        .iter()
        .filter(|f| a.faces.is_empty() || a.faces.contains(&f.index))
        .collect();
    if selected.is_empty() {
        let why: Vec<String> = model
            .dropped
            .iter()
            .map(|d| {
                format!(
                    "face {} (STEP #{}): {}",
                    d.index,
                    d.step_id.unwrap_or(0),
                    d.reason
                )
            })
            .collect();
        return Err(Error::Step {
            path: a.file.clone(),
            what: format!(
                "no face could be converted, nothing to mesh: {}",
                why.join("; ")
            ),
        });
    }
    let methods: Vec<Method> = if a.compare {
        vec![Method::Plain, Method::Snap, Method::Constrained]
    } else {
        vec![method]
    };
    let mut runs: Vec<Run> = Vec::new();
    for &mt in &methods {
        let o = MeshOptions {
            method: mt,
            ..opts.clone()
        };
        runs.push(run(&a.file, &selected, &weld_list, &o)?);
    }
    // the files hold the mesh of the method asked for (constrained by default with --welds)
    let main_run = runs
        .iter()
        .find(|r| r.method == method)
        .unwrap_or(&runs[runs.len() - 1]);
    let all = &main_run.mesh;
    let reports = &main_run.reports;
    let mut extra: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    if let Some(r) = &a.report {
        let one = |run: &Run| {
            serde_json::json!({
                "method": run.method,
                "nodes": run.mesh.nodes.len(),
                "quads": run.mesh.quads.len(),
                "quality": run.summary,
                "faces": run.reports,
            })
        };
        let mut json = serde_json::json!({
            "input": a.file.display().to_string(),
            "welds_file": a.welds.as_ref().map(|p| p.display().to_string()),
            "method": method,
            "size": a.size,
            "counts": a.counts.map(|(m, n)| [m, n]),
            "limits": opts.limits,
            "nodes": all.nodes.len(),
            "quads": all.quads.len(),
            "triangles": all.tris.len(),
            "quality": main_run.summary,
            "triangle_quality": (!all.tris.is_empty())
                .then(|| weldmap::quality::tri_summary(&weldmap::quality::mesh_tri_quality(all))),
            "dropped_faces": model.dropped,
            "faces": reports,
        });
        if a.compare {
            json["compare"] = serde_json::Value::Array(runs.iter().map(one).collect());
        }
        let text = serde_json::to_string_pretty(&json).map_err(|e| Error::Write {
            path: r.clone(),
            source: std::io::Error::other(e),
        })?;
        extra.push((r.clone(), text.into_bytes()));
    }
    if let Some(p) = &a.svg {
        let view = match &a.view {
            Some(v) if v.len() == 3 => Some(glam::DVec3::new(v[0], v[1], v[2])),
            Some(v) => {
                return Err(Error::Options(format!(
                    "--view takes x,y,z, got {} values",
                    v.len()
                )))
            }
            None => None,
        };
        let quals: Vec<Vec<_>> = runs
            .iter()
            .map(|r| weldmap::quality::cached(&r.mesh).into_owned())
            .collect();
        let panels: Vec<svg::Panel> = runs
            .iter()
            .zip(&quals)
            .filter(|(r, _)| a.compare || r.method == method)
            .map(|(r, q)| svg::Panel {
                title: format!("{:?}", r.method).to_lowercase(),
                mesh: &r.mesh,
                quality: q,
            })
            .collect();
        let mut buf = Vec::new();
        svg::write(&panels, view, &mut buf).map_err(|source| Error::Write {
            path: p.clone(),
            source,
        })?;
        extra.push((p.clone(), buf));
    }
    let metres_per_unit = match a.units.as_deref() {
        None => model.mm_per_unit / 1000.0,
        Some(u) => match u.to_ascii_lowercase().as_str() {
            "mm" => 0.001,
            "cm" => 0.01,
            "m" => 1.0,
            "in" | "inch" => 0.0254,
            _ => {
                return Err(Error::Options(format!(
                    "--units: unknown unit '{u}' (known: mm, cm, m, in)"
                )))
            }
        },
    };
    let export_opts = export::ExportOptions {
        metres_per_unit,
        thickness: a.thickness,
        material: export::Material::named(&a.material).ok_or_else(|| {
            Error::Options(format!(
                "--material: unknown material '{}' (known: steel, aluminium)",
                a.material
            ))
        })?,
    };
    if !(a.thickness.is_finite() && a.thickness > 0.0) {
        return Err(Error::Options(format!(
            "--thickness must be a positive number, got {}",
            a.thickness
        )));
    }
    let t_write0 = std::time::Instant::now();
    export::write_all(all, &export_opts, &a.output, &extra)?;
    if a.timings {
        eprintln!("timing: read STEP {t_read:.1} ms");
        for (k, v) in &model.timings_ms {
            eprintln!("timing:   STEP {k} {v:.1} ms");
        }
        // per stage, summed over the faces
        let mut sum: std::collections::BTreeMap<&str, f64> = Default::default();
        for r in reports {
            for (k, v) in &r.timings_ms {
                *sum.entry(k.as_str()).or_default() += v;
            }
        }
        if reports.len() > 1 {
            eprintln!(
                "timing: plan {:.1} ms (every face's boundary analysis and the shell's chains)",
                main_run.plan_ms
            );
        }
        for (k, v) in sum {
            eprintln!("timing: {k} {v:.1} ms over {} face(s)", reports.len());
        }
        eprintln!(
            "timing: write {:.1} ms, total {:.1} ms",
            t_write0.elapsed().as_secs_f64() * 1e3,
            t_start.elapsed().as_secs_f64() * 1e3
        );
    }
    for d in &model.dropped {
        eprintln!(
            "weldmap: warning: {}: face {} (STEP #{}) not converted: {}",
            a.file.display(),
            d.index,
            d.step_id.unwrap_or(0),
            d.reason
        );
    }
    // a line per face, or a summary for a big shell (the report has every face)
    let brief = reports.len() > 20;
    if brief {
        let ok = reports.iter().filter(|r| r.status == "ok").count();
        out!(
            "{} faces meshed ({} not): {} nodes, {} quads, {} welds honoured",
            ok,
            reports.len() - ok,
            all.nodes.len(),
            all.quads.len(),
            reports.iter().map(|r| r.welds.len()).sum::<usize>()
        );
    }
    for r in reports.iter().filter(|_| !brief) {
        let max_snap = r.welds.iter().map(|w| w.snap_distance).fold(0.0, f64::max);
        out!(
            "face {}{}: {}, {} nodes, {}, welds honoured {}, merged groups {}, largest snap distance {:.3e}",
            r.face,
            r.step_id.map(|i| format!(" (STEP #{i})")).unwrap_or_default(),
            if r.triangles > 0 {
                "not mappable, filled with triangles".to_string()
            } else {
                format!("{} sides, counts {:?}", r.sides, r.counts)
            },
            r.nodes,
            if r.triangles > 0 {
                format!("{} triangles", r.triangles)
            } else {
                format!("{} quads", r.quads)
            },
            r.welds.len(),
            r.merged_groups.len(),
            max_snap
        );
        for w in &r.warnings {
            eprintln!("weldmap: warning: face {}: {w}", r.face);
        }
    }
    if reports.len() > 1 || !a.compare {
        out!("quality ({} quads):", all.quads.len());
        out_part!("{}", main_run.summary.table());
        if !all.tris.is_empty() {
            let t = weldmap::quality::tri_summary(&weldmap::quality::mesh_tri_quality(all));
            out!(
                "triangle quality ({} triangles of filled faces):",
                all.tris.len()
            );
            out_part!("{}", t.table());
        }
    }
    if a.compare {
        out_part!("{}", compare_table(&runs));
    }
    for o in a.output.iter().chain(extra.iter().map(|e| &e.0)) {
        out!("wrote {}", o.display());
    }
    let dropped_selected = model
        .dropped
        .iter()
        .filter(|d| a.faces.is_empty() || a.faces.contains(&d.index))
        .count();
    let not_meshed = main_run.failed.len() + dropped_selected;
    if not_meshed > 0 {
        for f in &main_run.failed {
            eprintln!("weldmap: {f}");
        }
        eprintln!(
            "weldmap: {} of {} faces not meshed; the files hold the others",
            not_meshed,
            not_meshed + main_run.reports.iter().filter(|r| r.status == "ok").count()
        );
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

/// Run `f` for `face`; a panic inside becomes that face's internal error, so the others go on.
fn guarded<T>(
    face: &weldmap::model::Face,
    f: impl FnOnce() -> weldmap::Result<T>,
) -> weldmap::Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|p| {
        Err(Error::Internal {
            face: face.label(),
            what: panic_message(p.as_ref()),
        })
    })
}

/// The meshes and reports of one method over the selected faces.
struct Run {
    /// Faces that could not be meshed (the others were), one message each.
    failed: Vec<String>,
    method: Method,
    mesh: QuadMesh,
    reports: Vec<FaceReport>,
    summary: QualitySummary,
    /// Largest distance from a weld to its nearest node (plain) or to its node.
    weld_to_node: f64,
    /// Largest distance a node moved to take a weld.
    max_snap: f64,
    /// Wall time of the shell plan (every face's boundary analysis and the chains), ms.
    plan_ms: f64,
}

fn run(
    file: &Path,
    selected: &[&weldmap::model::Face],
    weld_list: &[welds::Weld],
    opts: &MeshOptions,
) -> weldmap::Result<Run> {
    let mut all = QuadMesh::default();
    let mut reports: Vec<FaceReport> = Vec::new();
    let mut failed: Vec<Error> = Vec::new();
    let per_face = weldmap::pipeline::assign_welds(selected, weld_list);
    // several faces: one plan of counts over the shell, so shared edges conform. A face whose
    // merged soft point would invert an element asks for those welds to be solo: plan again
    // (each pass adds at least one weld, so this ends).
    let mut solo: std::collections::BTreeSet<String> = Default::default();
    let mut plan_ms = 0.0;
    let results = loop {
        let t_plan = std::time::Instant::now();
        let plans = if selected.len() > 1 {
            weldmap::pipeline::plan_shell_solo(selected, &per_face, opts, &solo)
        } else {
            vec![None]
        };
        plan_ms += t_plan.elapsed().as_secs_f64() * 1e3;
        // faces mesh in parallel (each catches its own panic), then join in file order
        let results: Vec<weldmap::Result<(QuadMesh, FaceReport)>> = {
            use rayon::prelude::*;
            selected
                .par_iter()
                .zip(per_face.par_iter())
                .zip(plans.par_iter())
                .map(|((&face, fw), plan)| {
                    guarded(face, || {
                        weldmap::pipeline::mesh_face_planned(face, fw, opts, plan.as_ref())
                    })
                })
                .collect()
        };
        let before = solo.len();
        for (_, r) in results.iter().flatten() {
            solo.extend(r.needs_solo.iter().cloned());
        }
        if solo.len() == before {
            break results;
        }
    };
    let mut results = results;
    if !solo.is_empty() {
        let ids: Vec<String> = solo.iter().cloned().collect();
        for (_, r) in results.iter_mut().flatten() {
            let here: Vec<&String> = ids
                .iter()
                .filter(|id| r.welds.iter().any(|w| &&w.id == id))
                .collect();
            if !here.is_empty() {
                r.warnings.push(format!(
                    "welds {} kept their own grid lines across the shell: merging them would have inverted elements",
                    here.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")
                ));
            }
        }
    }
    // faces that cannot be mapped are filled afterwards (--fallback tri), once the mapped
    // faces' boundary nodes are known; reports stay in file order
    let mut slots: Vec<Option<FaceReport>> = Vec::with_capacity(selected.len());
    let mut to_fill: Vec<(usize, Error)> = Vec::new();
    for (k, (face, res)) in selected.iter().copied().zip(results).enumerate() {
        match res {
            Ok((m, mut rep)) => {
                let offset = all.nodes.len();
                for w in &mut rep.welds {
                    w.node += offset;
                }
                all.append(m);
                slots.push(Some(rep));
            }
            Err(e @ Error::Unmappable { .. }) if opts.fallback_tri => {
                to_fill.push((k, e));
                slots.push(None);
            }
            Err(e) if selected.len() == 1 => return Err(e.in_file(file)),
            Err(e) => {
                slots.push(Some(FaceReport::failed(face, &e)));
                failed.push(e.in_file(file));
            }
        }
    }
    let mut fixed: Vec<[glam::DVec3; 2]> = all
        .boundary_edges()
        .into_iter()
        .map(|[a, b]| [all.nodes[a], all.nodes[b]])
        .collect();
    for (k, why) in to_fill {
        let face = selected[k];
        let what = match &why {
            Error::Unmappable { what, .. } => what.clone(),
            e => e.to_string(),
        };
        let t_fill = std::time::Instant::now();
        let filled = opts.fill_size(face).and_then(|size| {
            guarded(face, || {
                weldmap::fill::fill_face(
                    face,
                    &per_face[k],
                    size,
                    &fixed,
                    opts.weld_tol.unwrap_or(0.5 * size),
                    opts.skip_bad_welds,
                    opts.max_nodes,
                    &what,
                )
            })
        });
        match filled {
            Ok(f) => {
                let offset = all.nodes.len();
                let mut rep = f.report;
                rep.timings_ms
                    .insert("fill".into(), t_fill.elapsed().as_secs_f64() * 1e3);
                for w in &mut rep.welds {
                    w.node += offset;
                }
                fixed.extend(
                    f.mesh
                        .boundary_edges()
                        .into_iter()
                        .map(|[a, b]| [f.mesh.nodes[a], f.mesh.nodes[b]]),
                );
                all.append(f.mesh);
                slots[k] = Some(rep);
            }
            Err(e) if selected.len() == 1 => return Err(e.in_file(file)),
            Err(e) => {
                slots[k] = Some(FaceReport::failed(face, &e));
                failed.push(e.in_file(file));
            }
        }
    }
    reports.extend(slots.into_iter().flatten());
    if reports.iter().all(|r| r.status != "ok") && !failed.is_empty() {
        return Err(failed.remove(0));
    }
    // faces that share an edge share its nodes: written once
    if selected.len() > 1 && !all.nodes.is_empty() {
        let (lo, hi) = all.nodes.iter().fold(
            (
                glam::DVec3::splat(f64::INFINITY),
                glam::DVec3::splat(f64::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let map = all.merge_coincident_boundary(1e-7 * (hi - lo).length());
        for r in &mut reports {
            for w in &mut r.welds {
                w.node = map[w.node];
            }
        }
    }
    // every weld given to a face that meshed is honoured or listed as skipped there
    if opts.method != Method::Plain {
        for (fw, r) in per_face.iter().zip(&reports) {
            if r.status != "ok" {
                continue;
            }
            for w in fw {
                let there = r.welds.iter().any(|x| x.id == w.id)
                    || r.skipped_welds.iter().any(|x| x.id == w.id);
                if !there {
                    return Err(Error::Weld {
                        face: format!("{}: face {}", file.display(), r.face),
                        weld: w.id.clone(),
                        what: "could not be given a node (no free interior node left)".into(),
                    });
                }
            }
        }
    }
    // one face: its summary is the file's
    let summary = match reports.as_slice() {
        [one] if one.status == "ok" => one.quality.clone(),
        _ => summary(&weldmap::quality::cached(&all), &opts.limits),
    };
    let max_snap = reports
        .iter()
        .flat_map(|r| r.welds.iter().map(|w| w.snap_distance))
        .fold(0.0, f64::max);
    let weld_to_node = if opts.method == Method::Plain {
        weld_list
            .iter()
            .map(|w| {
                all.nodes
                    .iter()
                    .map(|n| n.distance(w.point))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    } else {
        reports
            .iter()
            .flat_map(|r| r.welds.iter().map(|w| w.node_distance))
            .fold(0.0, f64::max)
    };
    Ok(Run {
        failed: failed.iter().map(|e| e.to_string()).collect(),
        method: opts.method,
        mesh: all,
        reports,
        summary,
        weld_to_node,
        max_snap,
        plan_ms,
    })
}

fn compare_table(runs: &[Run]) -> String {
    let mut s = format!("{:<34}", "");
    for r in runs {
        s += &format!("{:>14}", format!("{:?}", r.method).to_lowercase());
    }
    s += "\n";
    let row = |name: &str, f: &dyn Fn(&Run) -> String| {
        let mut line = format!("{name:<34}");
        for r in runs {
            line += &format!("{:>14}", f(r));
        }
        line + "\n"
    };
    s += &row("elements", &|r| r.mesh.quads.len().to_string());
    s += &row("min D", &|r| format!("{:.4}", r.summary.distortion.min));
    s += &row("mean D", &|r| format!("{:.4}", r.summary.distortion.mean));
    s += &row("worst skew (deg)", &|r| {
        format!("{:.2}", r.summary.skew_deg.max)
    });
    s += &row("worst aspect ratio", &|r| {
        format!("{:.3}", r.summary.aspect_ratio.max)
    });
    s += &row("elements failing any limit", &|r| {
        r.summary.failing_any.to_string()
    });
    s += &row("largest weld-to-node distance", &|r| {
        format!("{:.3e}", r.weld_to_node)
    });
    s += &row("largest node drag onto a weld", &|r| {
        format!("{:.3e}", r.max_snap)
    });
    s
}

/// STEP files named directly, or found under directories (sorted, for a stable order).
fn collect_inputs(inputs: &[PathBuf]) -> weldmap::Result<Vec<PathBuf>> {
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
    let mut files = Vec::new();
    for i in inputs {
        if i.is_dir() {
            let mut found = Vec::new();
            walk(i, &mut found).map_err(|source| Error::Read {
                path: i.clone(),
                source,
            })?;
            found.sort();
            files.extend(found);
        } else if i.exists() {
            files.push(i.clone());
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
    Ok(files)
}

/// `X_welds.csv` or `X.welds.csv` beside `X.step`.
fn welds_beside(step: &Path) -> Option<PathBuf> {
    let stem = step.file_stem()?.to_str()?;
    let dir = step.parent().unwrap_or(Path::new("."));
    [format!("{stem}_welds.csv"), format!("{stem}.welds.csv")]
        .into_iter()
        .map(|n| dir.join(n))
        .find(|p| p.exists())
}

/// One input of a batch: what happened to it.
#[derive(serde::Serialize)]
struct FileSummary {
    input: String,
    welds_file: Option<String>,
    status: String,
    error: Option<String>,
    outputs: Vec<String>,
    nodes: usize,
    quads: usize,
    seconds: f64,
    faces: Vec<FaceReport>,
}

fn batch_one(path: &Path, b: &BatchArgs, out_dir: &Path) -> FileSummary {
    let t = std::time::Instant::now();
    let wf = welds_beside(path);
    let mut s = FileSummary {
        input: path.display().to_string(),
        welds_file: wf.as_ref().map(|p| p.display().to_string()),
        status: "ok".into(),
        error: None,
        outputs: vec![],
        nodes: 0,
        quads: 0,
        seconds: 0.0,
        faces: vec![],
    };
    let res = (|| -> weldmap::Result<()> {
        let weld_list = match &wf {
            Some(p) => welds::read(p)?,
            None => vec![],
        };
        let model = step::read(path)?;
        let faces: Vec<&weldmap::model::Face> = model.faces.iter().collect();
        if faces.is_empty() {
            return Err(Error::Step {
                path: path.into(),
                what: "no face could be converted, nothing to mesh".into(),
            });
        }
        let opts = MeshOptions {
            size: b.size,
            counts: b.counts,
            method: b.method.unwrap_or(if wf.is_some() {
                Method::Constrained
            } else {
                Method::Plain
            }),
            skip_bad_welds: b.face.skip_bad_welds,
            max_nodes: b.face.max_nodes,
            fallback_tri: b.face.fallback == Fallback::Tri,
            ..Default::default()
        };
        let r = run(path, &faces, &weld_list, &opts)?;
        let stem = path.file_stem().and_then(|x| x.to_str()).unwrap_or("mesh");
        let outs: Vec<PathBuf> = b
            .format
            .iter()
            .map(|f| out_dir.join(format!("{stem}.{f}")))
            .collect();
        let eo = export::ExportOptions {
            metres_per_unit: model.mm_per_unit / 1000.0,
            ..Default::default()
        };
        export::write_all(&r.mesh, &eo, &outs, &[])?;
        s.outputs = outs.iter().map(|p| p.display().to_string()).collect();
        s.nodes = r.mesh.nodes.len();
        s.quads = r.mesh.quads.len();
        s.faces = r.reports;
        let not_meshed = r.failed.len() + model.dropped.len();
        if not_meshed > 0 {
            s.status = "partial".into();
            let mut why = r.failed.clone();
            why.extend(model.dropped.iter().map(|d| {
                format!(
                    "face {} (STEP #{}): {}",
                    d.index,
                    d.step_id.unwrap_or(0),
                    d.reason
                )
            }));
            s.error = Some(why.join("; "));
        }
        Ok(())
    })();
    if let Err(e) = res {
        s.status = "failed".into();
        s.error = Some(e.to_string());
    }
    s.seconds = t.elapsed().as_secs_f64();
    s
}

fn batch(b: BatchArgs) -> weldmap::Result<ExitCode> {
    MeshOptions {
        size: b.size,
        counts: b.counts,
        ..Default::default()
    }
    .validate()?;
    for f in &b.format {
        export::Format::from_path(Path::new(&format!("x.{f}"))).map_err(|_| {
            Error::Options(format!(
                "--format: unknown format '{f}' (known: obj, glb, gltf, bdf, inp, vtu, msh)"
            ))
        })?;
    }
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
                    batch_one(f, &b, &b.output)
                }))
                .unwrap_or_else(|_| FileSummary {
                    input: f.display().to_string(),
                    welds_file: None,
                    status: "failed".into(),
                    error: Some(
                        "internal error (panic); please report it with the input file".into(),
                    ),
                    outputs: vec![],
                    nodes: 0,
                    quads: 0,
                    seconds: 0.0,
                    faces: vec![],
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
    // summaries: JSON with everything, CSV a row per face (or per file that failed)
    let json = serde_json::to_string_pretty(&summaries).map_err(|e| Error::Write {
        path: b.output.join("summary.json"),
        source: std::io::Error::other(e),
    })?;
    let mut csv_out = csv::Writer::from_writer(Vec::new());
    let werr = |path: &str| {
        let p = b.output.join(path);
        move |e: csv::Error| Error::Write {
            path: p.clone(),
            source: std::io::Error::other(e),
        }
    };
    csv_out
        .write_record([
            "input",
            "face",
            "step_id",
            "status",
            "counts",
            "nodes",
            "quads",
            "triangles",
            "welds_honoured",
            "min_distortion",
            "failing_elements",
            "seconds",
            "error",
        ])
        .map_err(werr("summary.csv"))?;
    for s in &summaries {
        if s.faces.is_empty() {
            csv_out
                .write_record([
                    s.input.as_str(),
                    "",
                    "",
                    s.status.as_str(),
                    "",
                    "0",
                    "0",
                    "0",
                    "0",
                    "",
                    "",
                    &format!("{:.3}", s.seconds),
                    s.error.as_deref().unwrap_or(""),
                ])
                .map_err(werr("summary.csv"))?;
        }
        for f in &s.faces {
            let counts = f
                .counts
                .iter()
                .map(|c| c.to_string())
                .collect::<Vec<_>>()
                .join("x");
            let ms: f64 = f.timings_ms.values().fold(0.0, |a, b| a + b);
            let tri_failing = f.triangle_quality.as_ref().map_or(0, |t| t.failing_any);
            csv_out
                .write_record([
                    s.input.clone(),
                    f.face.to_string(),
                    f.step_id.map(|i| i.to_string()).unwrap_or_default(),
                    f.status.clone(),
                    counts,
                    f.nodes.to_string(),
                    f.quads.to_string(),
                    f.triangles.to_string(),
                    f.welds.len().to_string(),
                    if f.quads > 0 {
                        format!("{:.4}", f.quality.distortion.min)
                    } else {
                        String::new()
                    },
                    (f.quality.failing_any + tri_failing).to_string(),
                    format!("{:.3}", ms / 1e3),
                    f.warnings.join("; "),
                ])
                .map_err(werr("summary.csv"))?;
        }
    }
    let csv_bytes = csv_out
        .into_inner()
        .map_err(|e| Error::Options(e.to_string()))?;
    let dummy = QuadMesh::default();
    export::write_all(
        &dummy,
        &export::ExportOptions::default(),
        &[],
        &[
            (b.output.join("summary.json"), json.into_bytes()),
            (b.output.join("summary.csv"), csv_bytes),
        ],
    )?;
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
        b.output.join("summary.json").display()
    );
    for s in &failed {
        let why = s.error.as_deref().unwrap_or("");
        let why = why.strip_prefix(&format!("{}: ", s.input)).unwrap_or(why);
        eprintln!("weldmap: {}: {} ({})", s.input, why, s.status);
    }
    Ok(if failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}
