//! `weldmap._weldmap`: the library's job (docs/ARCHITECTURE.md, "Jobs") behind two functions,
//! [`mesh`] (a file's shell, or its parts as an assembly) and [`sweep`] (a solid's hexes).
//! The package round it (`weldmap/__init__.py`) turns cadquery, build123d and OCP shapes into
//! STEP, welds into rows, and what these return into numpy arrays and meshio/trimesh objects.
//! The meshing runs without the GIL; the arrays are views of the mesh this module keeps.

mod sweep;

use numpy::ndarray::ArrayView2;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use weldmap::export::{ColourBy, Connect, ExportOptions, Material};
use weldmap::job::assembly::{mesh_files, parts_in};
use weldmap::job::{dropped_line, metres_per_unit, ShellJob};
use weldmap::mesh::QuadMesh;
use weldmap::options::{Fallback, Skin};
use weldmap::quality::{Limits, METRICS};
use weldmap::welds::{Weld, WeldFile};
use weldmap::{mesh_sheet, step, welds, Error as WmError, MeshOptions, Method};

create_exception!(
    weldmap,
    Error,
    PyException,
    "Any weldmap failure; the message is the command line's one line."
);
create_exception!(
    weldmap,
    InputError,
    Error,
    "A file that cannot be read (STEP, welds, limits) or holds nothing to mesh."
);
create_exception!(
    weldmap,
    OptionsError,
    Error,
    "Options that cannot mesh anything."
);
create_exception!(
    weldmap,
    WeldError,
    Error,
    "A weld that cannot be placed (off every face, outside the face)."
);
create_exception!(
    weldmap,
    MeshError,
    Error,
    "A face that cannot be meshed, or a mesh over the node limit."
);

/// The exception of a library error, with the message the command line prints.
pub(crate) fn py_err(e: WmError) -> PyErr {
    let kind = match &e {
        WmError::InFile { source, .. } => source.as_ref(),
        e => e,
    };
    let msg = e.to_string();
    match kind {
        WmError::Read { .. } | WmError::Step { .. } | WmError::WeldFile { .. } => {
            InputError::new_err(msg)
        }
        WmError::Options(_) => OptionsError::new_err(msg),
        WmError::Weld { .. } => WeldError::new_err(msg),
        _ => MeshError::new_err(msg),
    }
}

/// The options of `weldmap.mesh` and `weldmap.sweep`, every key given by the package.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
struct Opts {
    size: Option<f64>,
    counts: Option<(usize, usize)>,
    method: Option<String>,
    fallback: String,
    /// Metres per model unit, overriding the STEP file's.
    units: Option<f64>,
    faces: Vec<usize>,
    corners: Option<Vec<usize>>,
    skip_bad_welds: bool,
    max_nodes: usize,
    smooth: usize,
    blocks: bool,
    /// A sheet solid's surface: mid, outer, inner or all.
    skin: String,
    node_tol: Option<f64>,
    edge_tol: Option<f64>,
    merge_tol: Option<f64>,
    weld_tol: Option<f64>,
    limits: Vec<(String, f64)>,
    thickness: Vec<f64>,
    material: Vec<String>,
    connect: String,
    colour_by: String,
    weld_diameter: f64,
}

impl Opts {
    /// The mesh options, checked; the method defaults to constrained when there are welds.
    fn mesh_options(&self, has_welds: bool) -> weldmap::Result<MeshOptions> {
        let fallback = match self.fallback.as_str() {
            "none" => Fallback::None,
            "quad" => Fallback::Quad,
            "tri" => Fallback::Tri,
            f => {
                return Err(WmError::Options(format!(
                    "unknown fallback '{f}' (none, quad, tri)"
                )))
            }
        };
        let skin = Skin::named(&self.skin).ok_or_else(|| {
            WmError::Options(format!(
                "unknown skin '{}' (mid, outer, inner, all)",
                self.skin
            ))
        })?;
        let opts = MeshOptions {
            size: self.size,
            counts: self.counts,
            skin,
            method: method_of(self.method.as_deref(), has_welds)?,
            skip_bad_welds: self.skip_bad_welds,
            max_nodes: self.max_nodes,
            fallback,
            node_tol: self.node_tol,
            edge_tol: self.edge_tol,
            smooth: self.smooth,
            blocks: self.blocks,
            merge_tol: self.merge_tol,
            weld_tol: self.weld_tol,
            limits: limits_of(&self.limits)?,
            corners: self.corners.clone(),
            ..Default::default()
        };
        opts.validate()?;
        Ok(opts)
    }

    /// Thickness, material, connectors and colours of the files written.
    fn export_options(&self) -> weldmap::Result<ExportOptions> {
        if let Some(t) = self
            .thickness
            .iter()
            .find(|t| !(t.is_finite() && **t > 0.0))
        {
            return Err(WmError::Options(format!(
                "thickness must be a positive number, got {t}"
            )));
        }
        if !(self.weld_diameter.is_finite() && self.weld_diameter > 0.0) {
            return Err(WmError::Options(format!(
                "weld_diameter must be a positive number, got {}",
                self.weld_diameter
            )));
        }
        let material = self
            .material
            .iter()
            .map(|m| Material::parse(m))
            .collect::<weldmap::Result<Vec<_>>>()?;
        let connect = match self.connect.as_str() {
            "cweld" => Connect::Cweld,
            "rbe2" => Connect::Rbe2,
            "bar" => Connect::Bar,
            "none" => Connect::None,
            c => {
                return Err(WmError::Options(format!(
                    "unknown connect '{c}' (cweld, rbe2, bar, none)"
                )))
            }
        };
        let colour_by = match self.colour_by.as_str() {
            "node" => ColourBy::Node,
            "element" => ColourBy::Element,
            c => {
                return Err(WmError::Options(format!(
                    "unknown colour_by '{c}' (node, element)"
                )))
            }
        };
        Ok(ExportOptions {
            thickness: self.thickness.first().copied().unwrap_or(1.0),
            part_thickness: self.thickness.clone(),
            material: material[0].clone(),
            part_material: material,
            connect,
            colour_by,
            ..Default::default()
        })
    }
}

/// The method named `m`; constrained by default when there are welds, else plain.
pub(crate) fn method_of(m: Option<&str>, has_welds: bool) -> weldmap::Result<Method> {
    match m {
        None => Ok(Method::default_for(has_welds)),
        Some(m) => Method::by_name(m).ok_or_else(|| {
            WmError::Options(format!("unknown method '{m}' (plain, snap, constrained)"))
        }),
    }
}

/// The default limits with those given by key (`min_distortion`, `max_skew`, …).
pub(crate) fn limits_of(given: &[(String, f64)]) -> weldmap::Result<Limits> {
    let mut limits = Limits::default();
    for (k, v) in given {
        if !v.is_finite() || !limits.set(k, *v) {
            let keys: Vec<&str> = METRICS.iter().map(|m| m.limit_key).collect();
            return Err(WmError::Options(format!(
                "limit {k}={v}: a limit is a number, keyed by one of {}",
                keys.join(", ")
            )));
        }
    }
    Ok(limits)
}

/// Welds from a file, from rows (id, x, y, z), or none.
pub(crate) fn weld_input(
    file: Option<&PathBuf>,
    rows: Option<Vec<(String, f64, f64, f64)>>,
) -> weldmap::Result<WeldFile> {
    if let Some(p) = file {
        return welds::read_file(p);
    }
    Ok(rows.map_or_else(WeldFile::default, |rows| WeldFile {
        welds: rows
            .into_iter()
            .enumerate()
            .map(|(k, (id, x, y, z))| Weld {
                id,
                point: glam::DVec3::new(x, y, z),
                line: k + 1,
                diameter: None,
            })
            .collect(),
        ..Default::default()
    }))
}

/// What a run made: the mesh and the report, for the `Mesh` object.
struct Made {
    mesh: QuadMesh,
    report: serde_json::Value,
    export: ExportOptions,
    parts: Vec<String>,
    failed: Vec<String>,
    warnings: Vec<String>,
}

/// The shell of one file, or its parts as an assembly (several files, or one of several parts),
/// as `weldmap mesh` meshes them.
fn run_mesh(
    files: Vec<PathBuf>,
    weld_file: Option<PathBuf>,
    rows: Option<Vec<(String, f64, f64, f64)>>,
    o: Opts,
) -> weldmap::Result<Made> {
    // as on the command line, welds given (even none) make the method constrained
    let opts = o.mesh_options(weld_file.is_some() || rows.is_some())?;
    let wf = weld_input(weld_file.as_ref(), rows)?;
    let mut export = o.export_options()?;
    let models = files
        .iter()
        .map(|f| step::read(f))
        .collect::<weldmap::Result<Vec<_>>>()?;
    let mut warnings = vec![];
    let mut failed = vec![];
    for (f, m) in files.iter().zip(&models) {
        warnings.extend(m.warnings.iter().map(|w| format!("{}: {w}", f.display())));
        failed.extend(
            m.dropped
                .iter()
                .map(|d| format!("{}: {} not converted", f.display(), dropped_line(d))),
        );
    }
    export.metres_per_unit = metres_per_unit(o.units, &models[0]);
    let welds_file = weld_file.as_deref();
    if models.len() > 1 || parts_in(&models[0]) > 1 {
        if !o.faces.is_empty() || o.corners.is_some() {
            return Err(WmError::Options(
                "faces and corners mesh one part: not with several parts".into(),
            ));
        }
        let welds = wf.welds_in(1000.0 * export.metres_per_unit);
        let run = mesh_files(&files, &models, &welds, &opts, &export, o.weld_diameter)?;
        let export = export.with_measured(&run.measured());
        let report = run.report(
            &files,
            welds_file,
            &wf.not_used,
            &opts,
            &export,
            o.weld_diameter,
        );
        warnings.extend(run.asm.warnings.iter().cloned());
        let failures = run.asm.parts.iter().flat_map(|s| &s.failed);
        failed.extend(failures.map(|e| e.to_string()));
        return Ok(Made {
            mesh: run.mesh,
            report,
            export,
            parts: run.parts.iter().map(|p| p.name.clone()).collect(),
            failed,
            warnings,
        });
    }
    let model = &models[0];
    let job = ShellJob::new(
        &files[0],
        model,
        &o.faces,
        &wf,
        welds_file,
        export.metres_per_unit,
    )?;
    let shell = mesh_sheet(&job.faces, &job.welds, &opts).map_err(|e| e.in_file(&files[0]))?;
    let export = export.with_measured(&[shell.measured_thickness()]);
    let report = job.report(&opts, &shell, None);
    for r in shell.reports.iter().filter(|r| r.is_ok()) {
        for w in &r.warnings {
            warnings.push(format!("{}: face {}: {w}", files[0].display(), r.face));
        }
    }
    failed.extend(shell.failed.iter().map(|e| match e.needs_file() {
        true => format!("{}: {e}", files[0].display()),
        false => e.to_string(),
    }));
    let stem = files[0]
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    Ok(Made {
        mesh: shell.mesh,
        report,
        export,
        parts: vec![stem],
        failed,
        warnings,
    })
}

/// Mesh STEP `files` as `weldmap mesh` does: welds from `weld_file` or `welds` rows
/// (id, x, y, z), options as the package's `mesh` documents them.
#[pyfunction]
#[pyo3(signature = (files, weld_file, welds, options))]
fn mesh(
    py: Python<'_>,
    files: Vec<PathBuf>,
    weld_file: Option<PathBuf>,
    welds: Option<Vec<(String, f64, f64, f64)>>,
    options: Opts,
) -> PyResult<Mesh> {
    if files.is_empty() {
        return Err(OptionsError::new_err("no STEP file given"));
    }
    let made = py
        .detach(move || run_mesh(files, weld_file, welds, options))
        .map_err(py_err)?;
    Ok(Mesh::from(made))
}

/// A mesh made by [`mesh`]: arrays are views of it, kept alive by the numpy arrays.
#[pyclass(frozen, module = "weldmap._weldmap")]
struct Mesh {
    made: Made,
}

impl From<Made> for Mesh {
    fn from(made: Made) -> Mesh {
        Mesh { made }
    }
}

impl Mesh {
    /// `of` its block for each quad.
    fn per_quad<'py>(
        &self,
        py: Python<'py>,
        of: impl Fn(&weldmap::mesh::Block) -> usize,
    ) -> Bound<'py, PyArray1<i64>> {
        let mut p = vec![0i64; self.made.mesh.quads.len()];
        for b in &self.made.mesh.blocks {
            p[b.quads.clone()].fill(of(b) as i64);
        }
        PyArray1::from_vec(py, p)
    }
}

/// A read-only numpy view of `n × k` values at `ptr`, owned by `owner`.
///
/// # Safety
/// `ptr` must point to `n * k` initialised values that live as long as `owner` and never move.
pub(crate) unsafe fn view<'py, T: numpy::Element>(
    owner: &Bound<'py, PyAny>,
    ptr: *const T,
    n: usize,
    k: usize,
) -> Bound<'py, PyArray2<T>> {
    let data: &[T] = if n * k == 0 {
        &[]
    } else {
        std::slice::from_raw_parts(ptr, n * k)
    };
    let a = ArrayView2::from_shape((n, k), data).expect("n × k values");
    let arr = PyArray2::borrow_from_array(&a, owner.clone());
    arr.readwrite().make_nonwriteable();
    arr
}

#[pymethods]
impl Mesh {
    /// Node coordinates, N × 3 float64 (a read-only view).
    #[getter]
    fn points<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<f64>> {
        let n = &slf.get().made.mesh.nodes;
        // SAFETY: DVec3 is three f64 (repr(C)); the mesh is frozen inside `slf`
        unsafe { view(slf.as_any(), n.as_ptr().cast::<f64>(), n.len(), 3) }
    }

    /// Unit surface normals at the nodes, N × 3 float64.
    #[getter]
    fn normals<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<f64>> {
        let n = &slf.get().made.mesh.normals;
        // SAFETY: as for points
        unsafe { view(slf.as_any(), n.as_ptr().cast::<f64>(), n.len(), 3) }
    }

    /// A tapered sheet's thickness at the nodes, N × 1 float64 (NaN on other parts' nodes);
    /// None when no part is one.
    #[getter]
    fn thickness<'py>(slf: &Bound<'py, Self>) -> Option<Bound<'py, PyArray2<f64>>> {
        let t = &slf.get().made.mesh.thickness;
        // SAFETY: as for points, one column
        (!t.is_empty()).then(|| unsafe { view(slf.as_any(), t.as_ptr(), t.len(), 1) })
    }

    /// Surface parameters (u, v) of the nodes, N × 2 float64.
    #[getter]
    fn uv<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<f64>> {
        let n = &slf.get().made.mesh.uv;
        // SAFETY: DVec2 is two f64 (repr(C))
        unsafe { view(slf.as_any(), n.as_ptr().cast::<f64>(), n.len(), 2) }
    }

    /// Quads, M × 4 int64 node indices (0-based, counter-clockwise about the normal).
    #[getter]
    fn quads<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<i64>> {
        let q = &slf.get().made.mesh.quads;
        // SAFETY: usize is 64 bits here (checked below) and every index fits an i64
        const { assert!(std::mem::size_of::<usize>() == 8) };
        unsafe { view(slf.as_any(), q.as_ptr().cast::<i64>(), q.len(), 4) }
    }

    /// Triangles of faces filled with triangles, T × 3 int64 node indices.
    #[getter]
    fn triangles<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<i64>> {
        let t = &slf.get().made.mesh.tris;
        // SAFETY: as for quads
        unsafe { view(slf.as_any(), t.as_ptr().cast::<i64>(), t.len(), 3) }
    }

    /// Each weld on a node: id → node index.
    #[getter]
    fn weld_nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for w in &self.made.mesh.welds {
            d.set_item(&w.id, w.node)?;
        }
        Ok(d)
    }

    /// Per-quad quality: metric key → M float64 values (the report's metrics).
    #[getter]
    fn quality<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let q = self.made.mesh.quality();
        let d = PyDict::new(py);
        for m in &METRICS {
            let v: Vec<f64> = q.iter().map(m.of_quad).collect();
            d.set_item(m.key, PyArray1::from_vec(py, v))?;
        }
        Ok(d)
    }

    /// Which part each quad belongs to (an index into `part_names`), M int64.
    #[getter]
    fn quad_parts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.per_quad(py, |b| b.part)
    }

    /// Which CAD face each quad was meshed on (its index in the STEP file), M int64.
    #[getter]
    fn quad_faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        self.per_quad(py, |b| b.face)
    }

    /// The parts' names, in part order.
    #[getter]
    fn part_names(&self) -> Vec<String> {
        self.made.parts.clone()
    }

    /// The JSON report (as `--report` writes it), as text.
    #[getter]
    fn report_json(&self) -> String {
        self.made.report.to_string()
    }

    /// One message per face not meshed (the mesh holds the others).
    #[getter]
    fn failed(&self) -> Vec<String> {
        self.made.failed.clone()
    }

    /// The warnings of the run (STEP reader, faces, assembly).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.made.warnings.clone()
    }

    /// Connectors between sheets: C × 2 node indices (empty for one part).
    #[getter]
    fn connectors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let c = &self.made.mesh.connectors;
        let flat: Vec<i64> = c.iter().flat_map(|c| [c.a as i64, c.b as i64]).collect();
        PyArray1::from_vec(py, flat).reshape([c.len(), 2])
    }

    /// Write the mesh to `path`, its format by extension (every format `weldmap mesh -o`
    /// writes), or the report to a `.json`. Nothing is left behind when it fails.
    fn write(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| {
            if json_path(&path) {
                let bytes = weldmap::job::json_bytes(&self.made.report, &path)?;
                weldmap::export::write_all(
                    &QuadMesh::default(),
                    &self.made.export,
                    &[],
                    &[(path, bytes)],
                )
            } else {
                weldmap::export::write_all(&self.made.mesh, &self.made.export, &[path], &[])
            }
        })
        .map_err(py_err)
    }

    fn __repr__(&self) -> String {
        let m = &self.made.mesh;
        format!(
            "<weldmap.Mesh: {} nodes, {} quads, {} triangles, {} welds on nodes>",
            m.nodes.len(),
            m.quads.len(),
            m.tris.len(),
            m.welds.len()
        )
    }
}

/// A `.json` path: the report, not a mesh.
pub(crate) fn json_path(path: &std::path::Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

/// The extension module: `mesh`, `sweep`, their classes and the exceptions.
#[pymodule]
fn _weldmap(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(mesh, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_class::<Mesh>()?;
    m.add_class::<sweep::HexMesh>()?;
    let py = m.py();
    m.add("Error", py.get_type::<Error>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("OptionsError", py.get_type::<OptionsError>())?;
    m.add("WeldError", py.get_type::<WeldError>())?;
    m.add("MeshError", py.get_type::<MeshError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
