//! `weldmap.sweep`: one solid's hexes through `mesh_solid`, as `weldmap sweep` meshes them,
//! and `HexMesh`, whose arrays are views of the hex mesh.

use crate::{json_path, limits_of, method_of, py_err, view, weld_input};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use weldmap::export::{ExportOptions, Material};
use weldmap::job::metres_per_unit;
use weldmap::job::solid::solid_faces;
use weldmap::solid::quality::HEX_METRICS;
use weldmap::solid::{mesh_solid_from, SolidMesh};
use weldmap::{step, Error as WmError, MeshOptions};

/// The options of `weldmap.sweep`, every key given by the package.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub(crate) struct SweepOpts {
    solid: usize,
    size: Option<f64>,
    counts: Option<[usize; 3]>,
    source: Option<usize>,
    method: Option<String>,
    units: Option<f64>,
    skip_bad_welds: bool,
    max_nodes: usize,
    merge_tol: Option<f64>,
    weld_tol: Option<f64>,
    limits: Vec<(String, f64)>,
    material: String,
}

/// A hex mesh made by [`sweep`] and its report.
struct MadeHex {
    solid: SolidMesh,
    report: serde_json::Value,
    export: ExportOptions,
    warnings: Vec<String>,
}

/// Solid `o.solid` of `file` through `mesh_solid`, as `weldmap sweep` meshes it.
fn run_sweep(
    file: PathBuf,
    point_file: Option<PathBuf>,
    rows: Option<Vec<(String, f64, f64, f64)>>,
    o: SweepOpts,
) -> weldmap::Result<MadeHex> {
    let has_points = point_file.is_some() || rows.is_some();
    let pf = weld_input(point_file.as_ref(), rows)?;
    let opts = MeshOptions {
        size: o.size,
        method: method_of(o.method.as_deref(), has_points)?,
        skip_bad_welds: o.skip_bad_welds,
        max_nodes: o.max_nodes,
        merge_tol: o.merge_tol,
        weld_tol: o.weld_tol,
        limits: limits_of(&o.limits)?,
        ..Default::default()
    };
    match (o.size, o.counts) {
        (Some(_), _) => opts.validate()?,
        (None, None) => return Err(WmError::Options("give a size or counts L,M,N".into())),
        (None, Some(_)) => {}
    }
    let mut export = ExportOptions {
        material: Material::parse(&o.material)?,
        ..Default::default()
    };
    let model = step::read(&file)?;
    export.metres_per_unit = metres_per_unit(o.units, &model);
    let points = pf.welds_in(1000.0 * export.metres_per_unit);
    let warnings = model
        .warnings
        .iter()
        .map(|w| format!("{}: {w}", file.display()))
        .collect();
    let (label, faces) = solid_faces(&file, &model, o.solid)?;
    let solid = mesh_solid_from(&label, &faces, &points, &opts, o.counts, o.source)
        .map_err(|e| e.in_file(&file))?;
    let report =
        weldmap::job::solid::report(&file, o.solid, point_file.as_deref(), &opts, &solid, None);
    Ok(MadeHex {
        solid,
        report,
        export,
        warnings,
    })
}

/// Mesh solid `options["solid"]` of STEP `file` with hexes, as `weldmap sweep` does: points
/// (loads, welds) from `point_file` or rows (id, x, y, z).
#[pyfunction]
#[pyo3(signature = (file, point_file, points, options))]
pub(crate) fn sweep(
    py: Python<'_>,
    file: PathBuf,
    point_file: Option<PathBuf>,
    points: Option<Vec<(String, f64, f64, f64)>>,
    options: SweepOpts,
) -> PyResult<HexMesh> {
    let made = py
        .detach(move || run_sweep(file, point_file, points, options))
        .map_err(py_err)?;
    Ok(HexMesh { made })
}

/// A hex mesh made by [`sweep`]: arrays are views of it.
#[pyclass(frozen, module = "weldmap._weldmap")]
pub(crate) struct HexMesh {
    made: MadeHex,
}

#[pymethods]
impl HexMesh {
    /// Node coordinates, N × 3 float64: the skin's nodes first, then the interior's.
    #[getter]
    fn points<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<f64>> {
        let n = &slf.get().made.solid.hex.nodes;
        // SAFETY: DVec3 is three f64 (repr(C)); the mesh is frozen inside `slf`
        unsafe { view(slf.as_any(), n.as_ptr().cast::<f64>(), n.len(), 3) }
    }

    /// Hexahedra, H × 8 int64 node indices in VTK order, positive volume.
    #[getter]
    fn hexes<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<i64>> {
        let h = &slf.get().made.solid.hex.hexes;
        // SAFETY: usize is 64 bits (checked in `Mesh::quads`) and every index fits an i64
        unsafe { view(slf.as_any(), h.as_ptr().cast::<i64>(), h.len(), 8) }
    }

    /// The skin's quads (the six walls), S × 4 int64 indices into `points`.
    #[getter]
    fn skin_quads<'py>(slf: &Bound<'py, Self>) -> Bound<'py, PyArray2<i64>> {
        let q = &slf.get().made.solid.hex.skin.quads;
        // SAFETY: as for hexes
        unsafe { view(slf.as_any(), q.as_ptr().cast::<i64>(), q.len(), 4) }
    }

    /// Hexes along the block's three directions.
    #[getter]
    fn counts(&self) -> [usize; 3] {
        self.made.solid.hex.counts
    }

    /// Each point (load, weld) on a node: id → node index.
    #[getter]
    fn load_nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for w in &self.made.solid.hex.loads {
            d.set_item(&w.id, w.node)?;
        }
        Ok(d)
    }

    /// Per-hex quality: metric key → H float64 values.
    #[getter]
    fn quality<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let q = &self.made.solid.hex.quality;
        let d = PyDict::new(py);
        for (key, f) in HEX_METRICS {
            d.set_item(key, PyArray1::from_vec(py, q.iter().map(f).collect()))?;
        }
        Ok(d)
    }

    /// The JSON report (as `sweep --report` writes it), as text.
    #[getter]
    fn report_json(&self) -> String {
        self.made.report.to_string()
    }

    /// The STEP reader's warnings.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.made.warnings.clone()
    }

    /// Write the hexes to `path` (.vtu .inp .bdf .msh, or .glb/.gltf of the skin), or the
    /// report to a `.json`.
    fn write(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| {
            let hex = &self.made.solid.hex;
            match json_path(&path) {
                true => {
                    let bytes = weldmap::job::json_bytes(&self.made.report, &path)?;
                    weldmap::export::write_hex_all(hex, &self.made.export, &[], &[(path, bytes)])
                }
                false => weldmap::export::write_hex_all(hex, &self.made.export, &[path], &[]),
            }
        })
        .map_err(py_err)
    }

    fn __repr__(&self) -> String {
        format!("<weldmap.HexMesh: {}>", self.made.solid.hex.counts_text())
    }
}
