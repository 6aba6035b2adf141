//! STEP text → faces. The only module that touches truck-stepio.
//!
//! truck-stepio drops what it cannot convert with a line on stderr, so every face is converted
//! on its own and a face that does not come back is reported by its STEP id (docs/ARCHITECTURE.md, "STEP import").

use crate::cad::mend::KNOWN;
use crate::error::{Error, Result};
use crate::geometry::geom::{v3, FaceSurface, TruckCurve, TruckSurface};
use crate::geometry::model::{Edge, Face, LoopEdge};
use crate::geometry::spline::FastSpline;
use ruststep::ast::{EntityInstance, Name};
use ruststep::tables::PlaceHolder;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;
use truck_stepio::r#in::alias::Surface;
use truck_stepio::r#in::{PreferredSurfaceCurveRepresentation, ShellHolder, Table};

/// A face the importer could not convert.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DroppedFace {
    pub index: usize,
    pub step_id: Option<u64>,
    pub reason: String,
}

/// What a STEP file holds: the faces converted, and the ones that were not.
pub struct StepModel {
    pub faces: Vec<Face>,
    /// The faces of each shell of the file (OPEN_SHELL or CLOSED_SHELL, in entity order) by
    /// [`Face::index`]: a solid's closed shell is one entry.
    pub shells: Vec<std::ops::Range<usize>>,
    pub dropped: Vec<DroppedFace>,
    /// Millimetres per model length unit (1 for mm, 25.4 for inch, 1000 for m).
    pub mm_per_unit: f64,
    /// Wall time of parsing, building the entity table and converting faces, milliseconds.
    pub timings_ms: std::collections::BTreeMap<String, f64>,
    /// Entities left out and ends supplied while reading, each naming its line.
    pub warnings: Vec<String>,
    /// Per entry of `shells`: the part it is in an assembly (`product#k`) and its path in the
    /// product tree; empty for a file that places nothing.
    pub parts: Vec<PartOf>,
    /// The distance the file states its geometry is accurate to (the largest length
    /// UNCERTAINTY_MEASURE_WITH_UNIT, model units).
    pub tolerance: Option<f64>,
}

/// Where a shell sits in a file's product tree.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PartOf {
    /// `product#k`: the k-th instance of the product (None for a shell no product owns).
    pub name: Option<String>,
    /// Instance names from the root product down.
    pub path: Vec<String>,
    /// Where the instance's origin went, and its placement's rotation (rows).
    pub origin: [f64; 3],
    pub rotation: [[f64; 3]; 3],
}

fn entity_ref(p: &PlaceHolder<impl Clone>) -> Option<u64> {
    match p {
        PlaceHolder::Ref(Name::Entity(id)) => Some(*id),
        _ => None,
    }
}

/// The entity instances of a DATA section, in the chunks they were parsed in (joining them
/// would hold two copies at once).
type Chunks = Vec<Vec<EntityInstance>>;

/// Read and convert every face of every shell of a STEP file, or of a truck-modeling shape
/// saved as JSON (told apart by content: JSON starts with a brace).
pub fn read(path: &Path) -> Result<StepModel> {
    let bytes = std::fs::read(path).map_err(|source| Error::Read {
        path: path.into(),
        source,
    })?;
    // STEP text is ASCII; exporters write names in their own code page (Windows-1251,
    // Shift-JIS), which only names can hold: read as UTF-8 with those bytes replaced
    let (text, not_utf8) = match String::from_utf8(bytes) {
        Ok(t) => (t, None),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let bytes = e.into_bytes();
            let line = 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count();
            let text = String::from_utf8_lossy(&bytes).into_owned();
            (text, Some(line))
        }
    };
    // JSON opens with a brace (0x7b), STEP with ISO-10303-21
    let first = text
        .trim_start_matches('\u{feff}')
        .trim_start()
        .bytes()
        .next();
    if first == Some(0x7b) {
        let t0 = std::time::Instant::now();
        let (faces, shells) = crate::cad::truck_json::parse(&text, path)?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        return Ok(StepModel {
            faces,
            shells,
            dropped: vec![],
            mm_per_unit: 1.0,
            timings_ms: [("convert".to_string(), ms)].into_iter().collect(),
            warnings: vec![],
            parts: vec![],
            tolerance: None,
        });
    }
    let mut model = parse(&text, path)?;
    if let Some(line) = not_utf8 {
        model.warnings.insert(
            0,
            format!("line {line}: the text is not UTF-8 (names in a code page?): bytes that are not were replaced"),
        );
    }
    Ok(model)
}

/// Convert STEP text; `path` only names the file in errors.
pub fn parse(text: &str, path: &Path) -> Result<StepModel> {
    let step_err = |what: String| Error::Step {
        path: path.into(),
        what,
    };
    if text.trim().is_empty() {
        return Err(step_err("the file is empty".into()));
    }
    let t_start = std::time::Instant::now();
    // the scanner checks every entity and gives them as ruststep's parser would
    let mut prepared = crate::cad::stepscan::prepare(text).map_err(|e| step_err(e.to_string()))?;
    let (conic_warnings, halves, tessellated) = mend(&mut prepared.entities);
    let mut data: Chunks = vec![std::mem::take(&mut prepared.entities)];
    let text: &str = &prepared.text;
    let t_parse = t_start.elapsed().as_secs_f64() * 1e3;
    // the cycle check beside truck's table (which follows no reference)
    let (cycle, (mut names, mut table)) = rayon::join(
        || crate::cad::cycles::reference_cycles(data.iter().flatten()),
        || name_and_table(&data),
    );
    let mut cycle_warning = None;
    if !cycle.is_empty() {
        // truck would follow them without end: they are left out (and what needs them)
        let mut ids: Vec<u64> = cycle.iter().copied().collect();
        ids.sort_unstable();
        let shown: Vec<String> = ids.iter().take(8).map(|id| format!("#{id}")).collect();
        let (what, verb) = match ids.len() {
            1 => ("1 entity".to_string(), "refers back to itself"),
            n => (format!("{n} entities"), "refer back to themselves"),
        };
        cycle_warning = Some(format!(
            "{what} ({}{}) {verb} through references (a cycle): left out",
            shown.join(", "),
            if ids.len() > 8 { ", ..." } else { "" }
        ));
        data[0].retain(|e| !cycle.contains(&crate::cad::stepscan::id_of(e)));
        (names, table) = name_and_table(&data);
    }
    // surfaces bounded by curves, with no topology: faces of their own
    let bounded = crate::cad::bounded::bounded_surfaces(&data[0], &mut table);
    let mut shell_ids: Vec<u64> = table.shell.keys().copied().collect();
    shell_ids.sort_unstable();
    let placed = crate::cad::instances::instances(data.iter().flatten(), &shell_ids);
    drop(data);
    let mm_per_unit = crate::cad::file_units::length_unit_mm(
        names.values().any(|n| n.contains("LENGTH_UNIT")),
        text,
    );
    // OpenCASCADE marks surface curves .PCURVE_S1.; truck-stepio then rebuilds the edge from a
    // pcurve whose ends it finds by a global search, which takes the long way round on periodic
    // surfaces. The 3D curve is always written too: use it.
    for sc in table.surface_curve.values_mut() {
        sc.master_representation = PreferredSurfaceCurveRepresentation::Curve3D;
    }

    if shell_ids.is_empty() {
        // the faces written as triangles say why none of them was read
        let why = tessellated.warnings.first().map(|w| format!(" ({w})"));
        return Err(step_err(format!(
            "no shell (OPEN_SHELL or CLOSED_SHELL) in the file: nothing to mesh{}",
            why.unwrap_or_default()
        )));
    }
    let t_table = t_start.elapsed().as_secs_f64() * 1e3;
    let table = Arc::new(table);
    let (mut faces, mut dropped) = convert_faces(&table, &shell_ids, &Arc::new(names));
    let tolerance = crate::cad::file_units::uncertainty(text);
    // a face made of a CURVE_BOUNDED_SURFACE is named by it, a sphere's second half by the
    // face it halves
    let mut named_by = bounded.made_from;
    named_by.extend(halves);
    let rename = |id: &mut Option<u64>| *id = id.map(|i| *named_by.get(&i).unwrap_or(&i));
    for f in &mut faces {
        f.tolerance = tolerance.unwrap_or(0.0);
        if let Some(&hint) = f.step_id.and_then(|id| tessellated.hints.get(&id)) {
            crate::cad::tessellated::settle(f, hint);
        }
        rename(&mut f.step_id);
    }
    dropped.iter_mut().for_each(|d| rename(&mut d.step_id));
    let mut shells = Vec::with_capacity(shell_ids.len());
    for sid in &shell_ids {
        let start = shells.last().map_or(0, |r: &std::ops::Range<usize>| r.end);
        shells.push(start..start + table.shell[sid].cfs_faces.len());
    }
    let mut warnings = prepared.warnings;
    warnings.extend(cycle_warning);
    warnings.extend(bounded.warnings);
    warnings.extend(tessellated.warnings);
    warnings.extend(conic_warnings);
    let mut parts = vec![];
    if let Some(placed) = placed {
        warnings.extend(placed.warnings);
        let slot: HashMap<u64, usize> =
            shell_ids.iter().enumerate().map(|(k, &s)| (s, k)).collect();
        (faces, dropped, shells, parts) =
            place_instances(faces, dropped, &shells, &slot, &placed.instances);
    }
    let timings_ms = [
        ("parse", t_parse),
        ("table", t_table - t_parse),
        ("convert", t_start.elapsed().as_secs_f64() * 1e3 - t_table),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v))
    .collect();
    Ok(StepModel {
        faces,
        shells,
        dropped,
        mm_per_unit,
        timings_ms,
        warnings,
        parts,
        tolerance,
    })
}

/// What the file writes that truck would not read, or would read without end, made readable
/// before its table is built: the conics' warnings, each sphere's second half by the face it
/// halves, and the faces made of triangles.
fn mend(
    e: &mut Vec<EntityInstance>,
) -> (
    Vec<String>,
    HashMap<u64, u64>,
    crate::cad::tessellated::Tessellated,
) {
    // hyperbolas and parabolas as B-splines: truck's trimming of them can run without end
    let conic_warnings = crate::cad::conics::rewrite(e);
    // names written `$` (truck would leave such a shell or face out)
    crate::cad::mend::unset_names(e);
    // edges on their 3-D curves (truck reads no TRIMMED_CURVE, and every PCURVE's 2-D curve)
    crate::cad::mend::edge_curves(e);
    // placements on the x axis with no reference direction (truck's default is degenerate)
    crate::cad::mend::default_axes(e);
    // faces on a RECTANGULAR_TRIMMED_SURFACE, on its basis (truck reads none)
    crate::cad::mend::trimmed_surfaces(e);
    // a whole sphere (a ball) as its two hemispheres
    let halves = crate::cad::spheres::split(e);
    // AP242's faces of triangles, as the faces they stand for
    (conic_warnings, halves, crate::cad::tessellated::rewrite(e))
}

type Expanded = (
    Vec<Face>,
    Vec<DroppedFace>,
    Vec<std::ops::Range<usize>>,
    Vec<PartOf>,
);

/// Every shell once per instance, moved to its placement and renumbered in instance order
/// (a face that did not convert is reported once per instance too).
fn place_instances(
    faces: Vec<Face>,
    dropped: Vec<DroppedFace>,
    shells: &[std::ops::Range<usize>],
    slot: &HashMap<u64, usize>,
    instances: &[crate::cad::instances::Instance],
) -> Expanded {
    let by_index: HashMap<usize, &Face> = faces.iter().map(|f| (f.index, f)).collect();
    let lost: HashMap<usize, &DroppedFace> = dropped.iter().map(|d| (d.index, d)).collect();
    let (mut out, mut out_dropped, mut ranges, mut parts) = (vec![], vec![], vec![], vec![]);
    let mut next = 0;
    for inst in instances {
        let Some(range) = slot.get(&inst.shell).map(|&k| shells[k].clone()) else {
            continue;
        };
        let start = next;
        for i in range {
            if let Some(f) = by_index.get(&i) {
                out.push(if inst.placement == glam::DAffine3::IDENTITY {
                    Face {
                        index: next,
                        sampled: Default::default(),
                        ..(*f).clone()
                    }
                } else {
                    crate::geometry::placed::place(f, inst.placement, next)
                });
            } else if let Some(d) = lost.get(&i) {
                out_dropped.push(DroppedFace {
                    index: next,
                    ..(*d).clone()
                });
            }
            next += 1;
        }
        ranges.push(start..next);
        let m = inst.placement.matrix3;
        parts.push(PartOf {
            name: inst.name.clone(),
            path: inst.path.clone(),
            origin: inst.placement.translation.to_array(),
            rotation: [0, 1, 2].map(|r| m.row(r).to_array()),
        });
    }
    (out, out_dropped, ranges, parts)
}

/// How long one face's conversion may take. truck-stepio's searches are not all bounded: a
/// face past this is left out, named, and the run goes on (its thread is left to finish alone).
pub const FACE_BUDGET: std::time::Duration = std::time::Duration::from_secs(10);

/// Convert every face of the shells `shell_ids`, each on its own (so in parallel, and each
/// within [`FACE_BUDGET`]): the faces, and those that did not convert with the reason.
/// truck-stepio's stderr chatter is gagged once around the lot.
fn convert_faces(
    table: &Arc<Table>,
    shell_ids: &[u64],
    names: &Arc<Names>,
) -> (Vec<Face>, Vec<DroppedFace>) {
    let todo: Vec<(usize, &PlaceHolder<_>)> = shell_ids
        .iter()
        .flat_map(|sid| table.shell[sid].cfs_faces.iter())
        .enumerate()
        .collect();
    let gag = gag::Gag::stderr().ok();
    let converted: Vec<(usize, Option<u64>, std::result::Result<Face, String>)> = {
        use rayon::prelude::*;
        todo.par_iter()
            .map(|&(index, f)| {
                let step_id = entity_ref(f);
                let single = ShellHolder {
                    label: String::new(),
                    cfs_faces: vec![f.clone()],
                };
                let (table, names) = (table.clone(), names.clone());
                let (tx, rx) = std::sync::mpsc::channel();
                let spawned = std::thread::Builder::new()
                    .name(format!("convert face {index}"))
                    .spawn(move || {
                        let _ = tx.send(convert_face(&table, &single, &names, step_id, index));
                    });
                let r = match spawned {
                    Err(e) => Err(format!("no thread to convert it in ({e})")),
                    Ok(_) => match rx.recv_timeout(FACE_BUDGET) {
                        Ok(r) => r,
                        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Err(format!(
                            "its conversion ran over the {} s budget (truck-stepio did not finish): left out",
                            FACE_BUDGET.as_secs()
                        )),
                        Err(_) => Err("the STEP converter failed on it".into()),
                    },
                };
                (index, step_id, r)
            })
            .collect()
    };
    drop(gag);
    let mut faces = Vec::new();
    let mut dropped = Vec::new();
    for (index, step_id, r) in converted {
        match r {
            Ok(face) => faces.push(face),
            Err(reason) => dropped.push(DroppedFace {
                index,
                step_id,
                reason,
            }),
        }
    }
    (faces, dropped)
}

/// Entity names by id (complex ones joined by `+`).
type Names = HashMap<u64, std::sync::Arc<str>>;

/// Every entity's name (complex ones joined by `+`), and truck-stepio's table of those that
/// deserialise. One that does not stays out of the table; the faces using it are then reported
/// by STEP id, so the error itself is not needed here.
fn name_and_table(chunks: &Chunks) -> (Names, Table) {
    use rayon::prelude::*;
    let is_point = |inst: &&EntityInstance| matches!(inst, EntityInstance::Simple { record, .. } if record.name == "CARTESIAN_POINT");
    // the points (half a B-spline file's entities) are read into their own tables in
    // parallel, beside the rest
    let points: Vec<&EntityInstance> = chunks.iter().flatten().filter(is_point).collect();
    let (rest, cartesian_point) = rayon::join(
        || {
            let rest = chunks.iter().flatten().filter(|i| !is_point(i));
            (names_of(chunks), table_of(rest))
        },
        || {
            points
                .par_chunks(4096)
                .map(|c| table_of(c.iter().copied()).cartesian_point)
                .reduce(HashMap::new, |mut a, b| {
                    a.extend(b);
                    a
                })
        },
    );
    let (names, mut table) = rest;
    table.cartesian_point = cartesian_point;
    (names, table)
}

/// Every entity's name (a complex one's records joined by `+`), each distinct name held once.
fn names_of(chunks: &Chunks) -> Names {
    let mut names: Names = HashMap::with_capacity(chunks.iter().map(|c| c.len()).sum());
    let mut interned: HashMap<String, std::sync::Arc<str>> = HashMap::new();
    for inst in chunks.iter().flatten() {
        let (id, name) = match inst {
            EntityInstance::Simple { id, record } => (*id, std::borrow::Cow::from(&record.name)),
            EntityInstance::Complex { id, subsuper } => (
                *id,
                subsuper
                    .0
                    .iter()
                    .map(|r| r.name.as_str())
                    .collect::<Vec<_>>()
                    .join("+")
                    .into(),
            ),
        };
        let name = match interned.get(name.as_ref()) {
            Some(n) => n.clone(),
            None => {
                let n: std::sync::Arc<str> = std::sync::Arc::from(name.as_ref());
                interned.insert(name.into_owned(), n.clone());
                n
            }
        };
        names.insert(id, name);
    }
    names
}

/// truck-stepio's table of `entities`. It keeps an entity it does not know as the Debug
/// text of its record: for a simple one nothing here needs it, so it stays out (a reference
/// to it fails alike).
fn table_of<'e>(entities: impl Iterator<Item = &'e EntityInstance>) -> Table {
    let mut table = Table::default();
    for inst in entities {
        if let EntityInstance::Simple { record, .. } = inst {
            if KNOWN.binary_search(&record.name.as_str()).is_err() {
                continue;
            }
        }
        let _ = table.push_instance(inst);
    }
    table
}

/// The ADVANCED_FACE behind a face reference (through an ORIENTED_FACE if need be).
fn face_surface_id(table: &Table, id: u64) -> Option<u64> {
    if table.face_surface.contains_key(&id) {
        return Some(id);
    }
    table
        .oriented_face
        .get(&id)
        .and_then(|of| entity_ref(&of.face_element))
}

/// Why a face did not convert: the first entity below it that truck-stepio does not support.
fn why_dropped(table: &Table, names: &Names, face_id: Option<u64>) -> String {
    let Some(fid) = face_id.and_then(|id| face_surface_id(table, id)) else {
        return "the face entity could not be read".into();
    };
    let fs = &table.face_surface[&fid];
    if let Some(sid) = entity_ref(&fs.face_geometry) {
        let name = names.get(&sid).map(|n| n.to_string()).unwrap_or_default();
        return format!("surface #{sid} ({name}) is not supported");
    }
    "its surface could not be converted".into()
}

/// Number of oriented edges in each bound of a face, as written in the STEP file.
fn step_loop_lengths(table: &Table, face_id: Option<u64>) -> Option<Vec<usize>> {
    let fid = face_surface_id(table, face_id?)?;
    let fs = table.face_surface.get(&fid)?;
    fs.bounds
        .iter()
        .map(|b| {
            let bid = entity_ref(b)?;
            let fb = table.face_bound.get(&bid)?;
            let lid = entity_ref(&fb.bound)?;
            Some(table.edge_loop.get(&lid)?.edge_list.len())
        })
        .collect()
}

fn convert_face(
    table: &Table,
    single: &ShellHolder,
    names: &Names,
    step_id: Option<u64>,
    index: usize,
) -> std::result::Result<Face, String> {
    // truck-stepio reports what it cannot convert on stderr (gagged by the caller); we report
    // it by STEP id instead
    let converted = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        table.to_compressed_shell(single)
    }));
    let cs = converted
        .map_err(|_| "the STEP converter failed on it (truck-stepio panicked)".to_string())?
        .map_err(|e| format!("conversion failed: {e}"))?;
    let Some(cf) = cs.faces.into_iter().next() else {
        return Err(why_dropped(table, names, step_id));
    };
    if let Some(expected) = step_loop_lengths(table, step_id) {
        let got: Vec<usize> = cf.boundaries.iter().map(|b| b.len()).collect();
        if got != expected {
            return Err(format!(
                "some of its edges could not be converted (loops of {expected:?} edges, {got:?} converted)"
            ));
        }
    }
    // dangling references leave indices pointing past what was converted
    let nv = cs.vertices.len();
    if cs
        .edges
        .iter()
        .any(|e| e.vertices.0 >= nv || e.vertices.1 >= nv)
    {
        return Err("an edge refers to a vertex that could not be read".into());
    }
    if cf
        .boundaries
        .iter()
        .flatten()
        .any(|ei| ei.index >= cs.edges.len())
    {
        return Err("a loop refers to an edge that could not be read".into());
    }
    if cf.boundaries.iter().all(|b| b.is_empty()) {
        return Err("the face has no boundary edges".into());
    }
    let kind = step_id
        .and_then(|id| face_surface_id(table, id))
        .and_then(|fid| entity_ref(&table.face_surface[&fid].face_geometry))
        .and_then(|sid| names.get(&sid).map(|n| n.to_string()))
        .unwrap_or_else(|| "SURFACE".into());
    // only B-spline kinds have a real parameter range to stay inside
    let clamp = ["B_SPLINE", "BEZIER", "RATIONAL", "UNIFORM_SURFACE"]
        .iter()
        .any(|k| kind.contains(k));
    let edges = cs
        .edges
        .into_iter()
        .map(|e| Edge {
            curve: Arc::new(TruckCurve(e.curve)),
            vertices: e.vertices,
        })
        .collect();
    let loops = cf
        .boundaries
        .iter()
        .map(|b| {
            b.iter()
                .map(|ei| LoopEdge {
                    edge: ei.index,
                    forward: ei.orientation,
                })
                .collect()
        })
        .collect();
    let face = Face {
        index,
        step_id,
        kind,
        surface: fast_surface(cf.surface, clamp),
        vertices: cs.vertices.into_iter().map(v3).collect(),
        edges,
        loops,
        orientation: cf.orientation,
        tolerance: 0.0,
        block: None,
        corners: None,
        sampled: Default::default(),
    };
    // a sphere face round or through a pole gets a chart without one
    let face = seamed(face);
    Ok(crate::blocks::pole::charted(&face).unwrap_or(face))
}

/// The face with a seam of its own when it is a band round a periodic surface written without
/// one ([`crate::blocks::seam`]); on its B-spline read as periodic where the spline closes on
/// itself (a band written as one, its seam run both ways) when its loops then close, as it was
/// when they do not (a cap round a pole of a closed spline winds round it, where read as
/// bounded it closes).
fn seamed(face: Face) -> Face {
    use crate::geometry::param::sample_loops;
    let seam = |f: Face| crate::blocks::seam::seamed(&f).unwrap_or(f);
    let Some(c) = crate::geometry::closed::Closed::of(&face.surface) else {
        return seam(face);
    };
    let periodic = seam(Face {
        surface: Arc::new(c),
        sampled: Default::default(),
        ..face.clone()
    });
    match sample_loops(&periodic).iter().all(|l| l.closes) {
        true => periodic,
        false => seam(face),
    }
}

/// The face's surface as the mesher evaluates it: B-splines and NURBS by our allocation-free
/// evaluator, everything else by truck.
fn fast_surface(s: Surface, clamp: bool) -> Arc<dyn FaceSurface> {
    let fast = match &s {
        Surface::BSplineSurface(b) => Some(b.as_ref().clone()).map(|b| (Some(b), None)),
        Surface::NurbsSurface(n) => Some(n.as_ref().clone()).map(|n| (None, Some(n))),
        _ => None,
    };
    let slow: Arc<dyn FaceSurface> = Arc::new(TruckSurface::new(s, clamp));
    match fast {
        Some((Some(b), _)) => FastSpline::from_bspline(&b, slow.clone())
            .map(|f| Arc::new(f) as Arc<dyn FaceSurface>)
            .unwrap_or(slow),
        Some((_, Some(n))) => FastSpline::from_nurbs(&n, slow.clone())
            .map(|f| Arc::new(f) as Arc<dyn FaceSurface>)
            .unwrap_or(slow),
        _ => slow,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scanner's entities are those ruststep parses, for every fixture and every STEP file
    /// of the fuzz corpus that ruststep reads.
    #[test]
    fn the_scanner_parses_what_ruststep_parses() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut files: Vec<std::path::PathBuf> = vec![];
        for dir in [
            "models",
            "fuzz/corpus/step_faces",
            "fuzz/regressions/step_faces",
        ] {
            if let Ok(rd) = std::fs::read_dir(root.join(dir)) {
                files.extend(rd.flatten().map(|e| e.path()));
            }
        }
        let mut compared = 0;
        for f in files
            .iter()
            .filter(|f| f.extension().is_none_or(|e| e == "step"))
        {
            let Ok(text) = std::fs::read_to_string(f) else {
                continue;
            };
            let Ok(prepared) = crate::cad::stepscan::prepare(&text) else {
                continue;
            };
            // an id defined twice: ruststep keeps both, we the first
            if prepared
                .warnings
                .iter()
                .any(|w| w.contains("is defined again"))
            {
                continue;
            }
            let parsed = std::panic::catch_unwind(|| ruststep::parser::parse(&prepared.text));
            let Some(data) = parsed.ok().and_then(|p| p.ok()?.data.into_iter().next()) else {
                continue;
            };
            let theirs: Vec<&EntityInstance> = data.entities.iter().collect();
            let ours: Vec<&EntityInstance> = prepared.entities.iter().collect();
            assert_eq!(ours.len(), theirs.len(), "{}", f.display());
            for (a, b) in ours.iter().zip(&theirs) {
                assert_eq!(a, b, "{}", f.display());
            }
            compared += 1;
        }
        assert!(compared >= 300, "{compared} files compared");
    }

    #[test]
    fn the_known_entities_are_sorted_for_binary_search() {
        assert!(KNOWN.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn entities_on_a_reference_cycle_are_left_out_and_the_rest_read() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/models/trimmed_bspline.step"
        ))
        .unwrap();
        let bad = text.replacen(
            "#104 = SURFACE_CURVE('',#105,",
            "#104 = SURFACE_CURVE('',#104,",
            1,
        );
        assert_ne!(bad, text);
        let m = parse(&bad, Path::new("x.step")).unwrap();
        let w = m.warnings.join("\n");
        assert!(w.contains("1 entity (#104) refers back to itself"), "{w}");
        assert_eq!(m.faces.len(), 0);
        assert_eq!(m.dropped.len(), 1);
    }

    #[test]
    fn empty_and_non_step_are_refused() {
        let p = Path::new("x.step");
        assert!(parse("", p).err().unwrap().to_string().contains("empty"));
        assert!(parse("hello", p)
            .err()
            .unwrap()
            .to_string()
            .contains("not a STEP file"));
    }

    #[test]
    fn semi_annulus_reads_one_plane_face() {
        let m = read(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/models/semi_annulus.step"
        )))
        .unwrap();
        assert_eq!(m.faces.len(), 1);
        assert!(m.dropped.is_empty());
        assert_eq!(m.faces[0].kind, "PLANE");
        assert_eq!(m.faces[0].step_id, Some(17));
        assert_eq!(m.faces[0].loops[0].len(), 4);
        assert_eq!(m.mm_per_unit, 1.0);
    }

    /// A length unit based on another by a factor whatever its name (the CAx-IF f1 and t2
    /// files assign a CONVERSION_BASED_UNIT 'UNKNOWN' of ten millimetres): the factor times
    /// that unit.
    #[test]
    fn a_conversion_based_length_unit_is_its_factor_in_its_base_unit() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/models/semi_annulus.step"
        ))
        .unwrap();
        let cm = text.replace(
            "#96 = ( LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.) );",
            "#96 = ( LENGTH_UNIT() NAMED_UNIT(*) SI_UNIT(.MILLI.,.METRE.) );\n\
             #9001 = LENGTH_MEASURE_WITH_UNIT(LENGTH_MEASURE(1.E+01),#96);\n\
             #9002 = ( CONVERSION_BASED_UNIT('UNKNOWN',#9001) LENGTH_UNIT() NAMED_UNIT(#9003) );\n\
             #9003 = DIMENSIONAL_EXPONENTS(1.,0.,0.,0.,0.,0.,0.);",
        );
        let cm = cm.replacen("(#96,#97,#98))", "(#9002,#97,#98))", 1);
        assert!(cm.contains("(#9002,#97,#98))"));
        let m = parse(&cm, Path::new("cm.step")).unwrap();
        assert_eq!(m.mm_per_unit, 10.0);
    }
}
