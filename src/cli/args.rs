//! The command line: clap structs, and `resolve()` steps that check every argument before any
//! file is read (a bad `--view` or `--material` fails at once, not after meshing).

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use weldmap::export::{self, ExportOptions, Format, Material};
use weldmap::quality::{Limits, METRICS};
use weldmap::{Error, MeshOptions, Method, Result};

#[derive(Parser)]
#[command(
    name = "weldmap",
    version,
    about = "Structured quad meshes of CAD faces whose grid lines pass through spot welds"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// List the faces of a STEP file: surface, loops, corners, sides, and whether each is mappable.
    Inspect {
        /// STEP file (AP203/AP214/AP242 as OpenCASCADE writes it).
        file: PathBuf,
        /// Also show how each face would be split into blocks at this element size.
        #[arg(long)]
        size: Option<f64>,
        /// Also say how `sweep` would mesh each solid: a hex block, a sweep (its source,
        /// target and rows of linking faces), or why neither, naming the faces.
        #[arg(long)]
        solid: bool,
    },
    /// Mesh faces of a STEP file with structured quads.
    Mesh(Box<MeshArgs>),
    /// Mesh many STEP files (or directories of them) in parallel into one output directory.
    Batch(Box<BatchArgs>),
    /// Mesh a solid with hexahedra whose wall grid lines pass through the points on its
    /// faces: a logical hex block (six 4-sided faces meeting as a cube), or a sweep from a
    /// source face to a target through 4-sided linking faces.
    Sweep(Box<SweepArgs>),
}

/// `--method`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// TFI, welds ignored.
    Plain,
    /// Plain TFI, then each weld takes its nearest free interior node (the paper's baseline).
    Snap,
    /// The paper's method: soft points, re-seeded boundary, blended TFI, exact snap.
    Constrained,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Plain => Method::Plain,
            MethodArg::Snap => Method::Snap,
            MethodArg::Constrained => Method::Constrained,
        }
    }
}

/// `--connect`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ConnectArg {
    Cweld,
    Rbe2,
    Bar,
    None,
}

impl From<ConnectArg> for export::Connect {
    fn from(c: ConnectArg) -> export::Connect {
        match c {
            ConnectArg::Cweld => export::Connect::Cweld,
            ConnectArg::Rbe2 => export::Connect::Rbe2,
            ConnectArg::Bar => export::Connect::Bar,
            ConnectArg::None => export::Connect::None,
        }
    }
}

/// `--fallback`: what becomes of a face that cannot be mapped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Fallback {
    /// Leave it out and report it (exit 3).
    None,
    /// Fill it with quads conforming to its neighbours (the all-quad fill).
    Quad,
    /// Fill it with triangles conforming to its neighbours.
    Tri,
}

/// `--skin`: which surface of a sheet solid is meshed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SkinArg {
    Mid,
    Outer,
    Inner,
    All,
}

impl From<SkinArg> for weldmap::options::Skin {
    fn from(s: SkinArg) -> Self {
        use weldmap::options::Skin;
        match s {
            SkinArg::Mid => Skin::Mid,
            SkinArg::Outer => Skin::Outer,
            SkinArg::Inner => Skin::Inner,
            SkinArg::All => Skin::All,
        }
    }
}

/// `--units`: the model's length unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Units {
    Mm,
    Cm,
    M,
    #[value(alias = "inch")]
    In,
}

/// Metres per model length unit: `--units` when given, else the STEP file's.
pub fn metres_per_unit(units: Option<Units>, model: &weldmap::step::StepModel) -> f64 {
    weldmap::job::metres_per_unit(units.map(Units::metres), model)
}

impl Units {
    pub fn metres(self) -> f64 {
        match self {
            Units::Mm => 0.001,
            Units::Cm => 0.01,
            Units::M => 1.0,
            Units::In => 0.0254,
        }
    }
}

/// What `mesh` and `batch` share: the element size, the method, and what to do with bad
/// welds, big meshes and faces that cannot be mapped.
#[derive(clap::Args)]
pub struct CommonArgs {
    /// Target element size, in model units (mm for cadquery files).
    #[arg(long, conflicts_with = "counts", allow_hyphen_values = true)]
    pub size: Option<f64>,
    /// Element counts M,N along the P/Q and R/S pairs of sides.
    #[arg(long, value_parser = parse_counts)]
    pub counts: Option<(usize, usize)>,
    /// constrained (default with welds), snap (nearest-node baseline) or plain (welds ignored).
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Skip bad welds with a warning instead of failing (the face, or the file in a batch).
    #[arg(long)]
    pub skip_bad_welds: bool,
    /// Refuse meshes with more nodes than this, per face.
    #[arg(long, default_value_t = 20_000_000)]
    pub max_nodes: usize,
    /// What to do with a face no block layout covers: leave it out (none, exit 3), fill it
    /// with quads (quad) or with triangles (tri), conforming to its neighbours.
    #[arg(long, value_enum, default_value = "quad")]
    pub fallback: Fallback,
    /// A sheet solid (two skins at a thickness, joined by narrow strips): mesh its mid-surface
    /// (mid), its larger skin (outer), its smaller (inner), or every face as it is (all).
    #[arg(long, value_enum, default_value = "mid")]
    pub skin: SkinArg,
    /// A weld this near its node is on-node (default 1e-6 × size).
    #[arg(long)]
    pub node_tol: Option<f64>,
    /// A weld nearer the face boundary than this takes the boundary node at its foot instead
    /// of a sliver row of elements (default 0.25 × size).
    #[arg(long)]
    pub edge_tol: Option<f64>,
    /// Exit 4 when any weld is merged or skipped, or any element fails the quality limits
    /// (the files are written all the same).
    #[arg(long)]
    pub strict: bool,
    /// Sweeps of constrained smoothing round the welds whose nodes were dragged onto them;
    /// a move is kept only if it improves the worst element round the node (0 = off).
    #[arg(long, default_value_t = MeshOptions::DEFAULT_SMOOTH)]
    pub smooth: usize,
    /// Mesh every face as one map: do not split faces without four real corners, rings and
    /// bent strips into blocks (O-grids, strips; see `inspect --size`).
    #[arg(long)]
    pub no_blocks: bool,
    /// Soft points closer than this merge (default 0.5 × size).
    #[arg(long)]
    pub merge_tol: Option<f64>,
    /// Welds farther than this from the face are refused (default 0.5 × size).
    #[arg(long)]
    pub weld_tol: Option<f64>,
    /// Quality limits from a TOML file (keys as in the report's limits object).
    #[arg(long)]
    pub limits: Option<PathBuf>,
    #[command(flatten)]
    pub limit_flags: LimitArgs,
    /// Length unit of the model, overriding the STEP file's.
    #[arg(long, value_enum)]
    pub units: Option<Units>,
    /// Shell thickness for the solver decks, in model units: one for all, or one per part
    /// (comma separated, in part order). Default: a sheet solid's measured thickness, else 1.0.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub thickness: Vec<f64>,
    /// Shell material for the solver decks: steel, aluminium, or E=…,nu=…,rho=…,system=S with
    /// S one of mm-t-s, m-kg-s, cm-g-s, in-lbf-s (the system E and rho are given in). Decks
    /// are written in the model's unit system with the material converted. Repeat it once per
    /// part of an assembly, in part order (or give one for all).
    #[arg(long, default_value = "steel", value_parser = parse_material)]
    pub material: Vec<Material>,
    /// glTF colours: node (each node the worst quality round it, compact) or element (each
    /// element one flat colour; vertices repeated).
    #[arg(long, value_enum, default_value = "node")]
    pub colour_by: ColourByArg,
}

/// `--colour-by`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ColourByArg {
    Node,
    Element,
}

impl CommonArgs {
    /// The decks' thickness and material (one, or one per part), checked; the length unit is
    /// the model's unless `units` is given.
    pub fn export(&self) -> Result<ExportOptions> {
        if let Some(t) = self
            .thickness
            .iter()
            .find(|t| !(t.is_finite() && **t > 0.0))
        {
            return Err(Error::Options(format!(
                "--thickness must be a positive number, got {t}"
            )));
        }
        Ok(ExportOptions {
            thickness: self.thickness.first().copied().unwrap_or(1.0),
            part_thickness: self.thickness.clone(),
            material: self.material[0].clone(),
            part_material: self.material.clone(),
            colour_by: match self.colour_by {
                ColourByArg::Node => weldmap::export::ColourBy::Node,
                ColourByArg::Element => weldmap::export::ColourBy::Element,
            },
            ..Default::default()
        })
    }

    /// The mesh options, checked; the method defaults to constrained when there are welds.
    pub fn resolve(&self, has_welds: bool) -> Result<MeshOptions> {
        if let Some(s) = self.size {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::Options(format!(
                    "--size must be a positive number, got {s}"
                )));
            }
        } else if self.counts.is_none() {
            return Err(Error::Options("give --size S or --counts M,N".into()));
        }
        let opts = MeshOptions {
            size: self.size,
            counts: self.counts,
            method: self
                .method
                .map_or(Method::default_for(has_welds), Method::from),
            skip_bad_welds: self.skip_bad_welds,
            max_nodes: self.max_nodes,
            fallback: match self.fallback {
                Fallback::None => weldmap::options::Fallback::None,
                Fallback::Quad => weldmap::options::Fallback::Quad,
                Fallback::Tri => weldmap::options::Fallback::Tri,
            },
            node_tol: self.node_tol,
            edge_tol: self.edge_tol,
            smooth: self.smooth,
            blocks: !self.no_blocks,
            skin: self.skin.into(),
            merge_tol: self.merge_tol,
            weld_tol: self.weld_tol,
            limits: self.limit_flags.apply(read_limits(self.limits.as_ref())?)?,
            ..Default::default()
        };
        non_negative(&[
            ("--node-tol", self.node_tol),
            ("--edge-tol", self.edge_tol),
            ("--merge-tol", self.merge_tol),
            ("--weld-tol", self.weld_tol),
        ])?;
        opts.validate()?;
        Ok(opts)
    }
}

#[derive(clap::Args)]
pub struct BatchArgs {
    /// STEP files, or directories searched (recursively) for *.step / *.stp.
    #[arg(required = true)]
    pub inputs: Vec<PathBuf>,
    /// Output directory (created if missing): one file per input and format, summary.json and summary.csv.
    #[arg(short, long = "output")]
    pub output: PathBuf,
    /// Output formats, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "glb", long_help = format!("Output formats, comma separated: {}", export::formats_help()))]
    pub format: Vec<String>,
    /// Files meshed at once (default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    #[command(flatten)]
    pub common: CommonArgs,
}

impl BatchArgs {
    /// The formats, checked.
    pub fn formats(&self) -> Result<Vec<Format>> {
        self.format
            .iter()
            .map(|f| Format::from_name(f).map_err(|e| Error::Options(format!("--format: {e}"))))
            .collect()
    }
}

#[derive(clap::Args)]
pub struct MeshArgs {
    /// STEP file; several files (or a file of several shells) are an assembly, each shell a
    /// part, joined by connectors at the welds.
    #[arg(required = true, num_args = 1..)]
    pub files: Vec<PathBuf>,
    /// Weld CSV (header with x,y,z and optional id).
    #[arg(long)]
    pub welds: Option<PathBuf>,
    /// Mesh only these faces (0-based index as `inspect` lists them); repeatable.
    #[arg(long = "face")]
    pub faces: Vec<usize>,
    /// Corner vertex indices i,j,k,l (or i,j,k) of the outer loop.
    #[arg(long, value_delimiter = ',')]
    pub corners: Option<Vec<usize>>,
    #[command(flatten)]
    pub common: CommonArgs,
    /// Output file(s), repeatable; the format follows the extension.
    #[arg(short, long = "output", required = true, long_help = format!("Output file(s), repeatable; the format follows the extension: {}", export::formats_help()))]
    pub output: Vec<PathBuf>,
    /// JSON report.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Connectors between the parts at each weld: cweld (Nastran CWELD + PWELD, Abaqus
    /// CONN3D2 BEAM), rbe2 (RBE2, *MPC BEAM), bar (CBAR + PBAR, B31), or none.
    #[arg(long, value_enum, default_value = "cweld")]
    pub connect: ConnectArg,
    /// Spot-weld diameter for the connectors, model units.
    #[arg(long, default_value_t = 5.0)]
    pub weld_diameter: f64,
    /// Print the wall time of each stage on stderr.
    #[arg(long)]
    pub timings: bool,
    /// Mesh with plain, snap and constrained and print one table side by side.
    #[arg(long)]
    pub compare: bool,
    /// SVG picture of the mesh coloured by distortion D (three panels with --compare).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// View direction x,y,z for the picture (default: the mesh's mean normal).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub view: Option<Vec<f64>>,
}

#[derive(clap::Args)]
pub struct SweepArgs {
    /// STEP file holding the solid.
    pub file: PathBuf,
    /// Points (loads, welds) on the solid's faces: CSV with x,y,z and optional id.
    #[arg(long)]
    pub welds: Option<PathBuf>,
    /// Which solid (closed shell) of the file, 0-based.
    #[arg(long, default_value_t = 0)]
    pub solid: usize,
    /// A sweep's source face (its index as `inspect` prints it); by default the caps are
    /// found (`inspect --solid` says which).
    #[arg(long)]
    pub source: Option<usize>,
    /// Target element size, in model units.
    #[arg(long, conflicts_with = "counts", allow_hyphen_values = true)]
    pub size: Option<f64>,
    /// Hexes L,M,N along the block's three directions, as `sweep` reports them.
    #[arg(long, value_parser = parse_counts3)]
    pub counts: Option<[usize; 3]>,
    /// constrained (default with points), snap (plain, then the nearest wall node moves onto
    /// each point: the paper's Fig. 7) or plain (points ignored).
    #[arg(long, value_enum)]
    pub method: Option<MethodArg>,
    /// Mesh with plain, snap and constrained and print one table side by side.
    #[arg(long)]
    pub compare: bool,
    /// Skip bad points with a warning instead of failing.
    #[arg(long)]
    pub skip_bad_welds: bool,
    /// Points farther than this from every face are refused (default 0.5 × size).
    #[arg(long)]
    pub weld_tol: Option<f64>,
    /// Soft points closer than this merge (default 0.5 × size).
    #[arg(long)]
    pub merge_tol: Option<f64>,
    /// Refuse meshes with more nodes than this.
    #[arg(long, default_value_t = 20_000_000)]
    pub max_nodes: usize,
    /// Output file(s), repeatable: .vtu .inp .bdf .msh, or .glb/.gltf of the skin.
    #[arg(short, long = "output", required = true)]
    pub output: Vec<PathBuf>,
    /// JSON report.
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Length unit of the model, overriding the STEP file's.
    #[arg(long, value_enum)]
    pub units: Option<Units>,
    /// Material for the solver decks (as for `mesh`).
    #[arg(long, default_value = "steel", value_parser = parse_material)]
    pub material: Material,
    /// SVG picture of the skin coloured by the adjacent hex's D (a panel per method with
    /// --compare).
    #[arg(long)]
    pub svg: Option<PathBuf>,
    /// View direction x,y,z for the picture (default 1,1,1).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
    pub view: Option<Vec<f64>>,
    /// Quality limits from a TOML file (keys as in the report's limits object).
    #[arg(long)]
    pub limits: Option<PathBuf>,
    #[command(flatten)]
    pub limit_flags: LimitArgs,
}

impl SweepArgs {
    /// The picture's view direction, checked.
    pub fn view_dir(&self) -> Result<glam::DVec3> {
        let v = self.view.clone().unwrap_or(vec![1.0, 1.0, 1.0]);
        let d = (v.len() == 3).then(|| glam::DVec3::new(v[0], v[1], v[2]));
        d.filter(|d| d.is_finite() && d.length() > 0.0)
            .ok_or_else(|| Error::Options("--view takes a non-zero direction x,y,z".into()))
    }

    /// The runs' options (three with `--compare`, the one asked for last of its method),
    /// every argument checked; nothing is read but the limits file.
    pub fn resolve(&self) -> Result<(Vec<MeshOptions>, Option<[usize; 3]>)> {
        self.view_dir()?;
        for o in &self.output {
            let ext = o.extension().and_then(|e| e.to_str()).unwrap_or_default();
            let known = export::hexes::HEX_FORMATS
                .iter()
                .any(|(e, _)| e.eq_ignore_ascii_case(ext));
            if !known {
                return Err(Error::Options(format!(
                    "{}: unknown output format '{ext}' for a hex mesh (known: {})",
                    o.display(),
                    export::hexes::hex_extensions()
                )));
            }
        }
        match self.size {
            Some(s) if !(s.is_finite() && s > 0.0) => {
                return Err(Error::Options(format!(
                    "--size must be a positive number, got {s}"
                )))
            }
            None if self.counts.is_none() => {
                return Err(Error::Options("give --size S or --counts L,M,N".into()))
            }
            _ => {}
        }
        non_negative(&[
            ("--merge-tol", self.merge_tol),
            ("--weld-tol", self.weld_tol),
        ])?;
        let method = self
            .method
            .map_or(Method::default_for(self.welds.is_some()), Method::from);
        let opts = MeshOptions {
            size: self.size,
            method,
            skip_bad_welds: self.skip_bad_welds,
            max_nodes: self.max_nodes,
            merge_tol: self.merge_tol,
            weld_tol: self.weld_tol,
            limits: self.limit_flags.apply(read_limits(self.limits.as_ref())?)?,
            ..Default::default()
        };
        if self.size.is_some() {
            opts.validate()?;
        }
        let runs = if self.compare {
            let mut runs: Vec<MeshOptions> = Method::ALL
                .iter()
                .filter(|&&m| m != method)
                .map(|&m| opts.with_method(m))
                .collect();
            runs.push(opts);
            runs
        } else {
            vec![opts]
        };
        Ok((runs, self.counts))
    }
}

impl MeshArgs {
    /// The first (or only) file.
    pub fn file(&self) -> &PathBuf {
        &self.files[0]
    }
}

/// A `mesh` run, every argument checked.
pub struct MeshJob {
    pub opts: MeshOptions,
    /// Thickness and material; the length unit is the STEP file's unless `units` is given.
    pub export: ExportOptions,
    pub units: Option<Units>,
    pub view: Option<glam::DVec3>,
    /// The runs (plain, snap, constrained and constrained+smooth with `--compare`); the
    /// files hold the last one of the method asked for.
    pub runs: Vec<MeshOptions>,
    /// Spot-weld diameter for an assembly's connectors.
    pub weld_diameter: f64,
}

impl MeshArgs {
    /// Check every argument; nothing is read but the limits file.
    pub fn resolve(&self) -> Result<MeshJob> {
        for o in &self.output {
            Format::from_path(o)?;
        }
        if let Some(c) = &self.corners {
            if !(c.len() == 3 || c.len() == 4) {
                return Err(Error::Options(format!(
                    "--corners takes 3 or 4 vertex indices, got {}",
                    c.len()
                )));
            }
        }
        if !(self.weld_diameter.is_finite() && self.weld_diameter > 0.0) {
            return Err(Error::Options(format!(
                "--weld-diameter must be a positive number, got {}",
                self.weld_diameter
            )));
        }
        let view = match &self.view {
            Some(v) if v.len() != 3 => {
                return Err(Error::Options(format!(
                    "--view takes x,y,z, got {} values",
                    v.len()
                )))
            }
            Some(v) => {
                let d = glam::DVec3::new(v[0], v[1], v[2]);
                if !(d.is_finite() && d.length() > 0.0) {
                    return Err(Error::Options(format!(
                        "--view must be a non-zero direction, got {},{},{}",
                        v[0], v[1], v[2]
                    )));
                }
                Some(d)
            }
            None => None,
        };
        let mut opts = self.common.resolve(self.welds.is_some())?;
        opts.corners = self.corners.clone();
        let export = ExportOptions {
            connect: self.connect.into(),
            ..self.common.export()?
        };
        let runs = if self.compare {
            let mut runs: Vec<MeshOptions> = Method::ALL
                .iter()
                .map(|&m| MeshOptions {
                    smooth: 0,
                    ..opts.with_method(m)
                })
                .collect();
            if opts.smooth > 0 {
                runs.push(opts.with_method(Method::Constrained));
            }
            runs
        } else {
            vec![opts.clone()]
        };
        Ok(MeshJob {
            opts,
            export,
            units: self.common.units,
            view,
            runs,
            weld_diameter: self.weld_diameter,
        })
    }
}

/// Each length given must be a non-negative number.
fn non_negative(lengths: &[(&str, Option<f64>)]) -> Result<()> {
    for &(name, v) in lengths {
        if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(Error::Options(format!(
                "{name} must be a non-negative number, got {v}"
            )));
        }
    }
    Ok(())
}

/// The limits of a TOML file (keys as in the report's `limits`), or the defaults.
fn read_limits(path: Option<&PathBuf>) -> Result<Limits> {
    let Some(p) = path else {
        return Ok(Limits::default());
    };
    let text = std::fs::read_to_string(p).map_err(|source| Error::Read {
        path: p.clone(),
        source,
    })?;
    toml::from_str::<Limits>(&text).map_err(|e| {
        let first = e.to_string();
        let first = first
            .lines()
            .next()
            .unwrap_or("invalid limits")
            .trim()
            .to_string();
        Error::Options(format!("{}: {first}", p.display()))
    })
}

/// One `--<limit>` flag per row of the metric table (`--min-distortion`, `--max-skew`, …).
#[derive(Default)]
pub struct LimitArgs {
    given: Vec<(&'static str, f64)>,
}

/// The flag of a limit key: `max_skew` → `max-skew`.
fn flag_of(limit_key: &str) -> String {
    limit_key.replace('_', "-")
}

impl LimitArgs {
    /// `limits` with the flags given set.
    pub fn apply(&self, mut limits: Limits) -> Result<Limits> {
        for &(key, v) in &self.given {
            if !v.is_finite() {
                return Err(Error::Options(format!(
                    "--{} must be a number, got {v}",
                    flag_of(key)
                )));
            }
            limits.set(key, v);
        }
        Ok(limits)
    }
}

impl clap::FromArgMatches for LimitArgs {
    fn from_arg_matches(m: &clap::ArgMatches) -> std::result::Result<Self, clap::Error> {
        let given = METRICS
            .iter()
            .filter_map(|d| Some((d.limit_key, *m.get_one::<f64>(d.limit_key)?)))
            .collect();
        Ok(LimitArgs { given })
    }

    fn update_from_arg_matches(
        &mut self,
        m: &clap::ArgMatches,
    ) -> std::result::Result<(), clap::Error> {
        *self = LimitArgs::from_arg_matches(m)?;
        Ok(())
    }
}

impl clap::Args for LimitArgs {
    fn augment_args(cmd: clap::Command) -> clap::Command {
        METRICS.iter().fold(cmd, |cmd, d| {
            cmd.arg(
                clap::Arg::new(d.limit_key)
                    .long(flag_of(d.limit_key))
                    .value_parser(clap::value_parser!(f64))
                    .allow_hyphen_values(true)
                    .help(format!("Limit: {} (default {})", d.help, d.default_limit)),
            )
        })
    }

    fn augment_args_for_update(cmd: clap::Command) -> clap::Command {
        Self::augment_args(cmd)
    }
}

fn parse_counts(s: &str) -> std::result::Result<(usize, usize), String> {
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

fn parse_counts3(s: &str) -> std::result::Result<[usize; 3], String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("expected L,M,N, got '{s}'"));
    }
    let mut c = [0; 3];
    for (k, x) in parts.iter().enumerate() {
        c[k] = x
            .trim()
            .parse::<usize>()
            .map_err(|_| format!("'{x}' is not a whole number"))?;
        if !(1..=10_000).contains(&c[k]) {
            return Err(format!("counts must be 1 to 10000, got {s}"));
        }
    }
    Ok(c)
}

fn parse_material(s: &str) -> std::result::Result<Material, String> {
    Material::parse(s).map_err(|e| e.to_string())
}
