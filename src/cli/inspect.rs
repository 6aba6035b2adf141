//! `weldmap inspect`: every face's surface, loops, vertex angles, corners and sides.

use super::out;
use std::path::Path;
use std::process::ExitCode;
use weldmap::blocks::{self, Layout};
use weldmap::model::Face;
use weldmap::sides::{analyse, Sides};
use weldmap::step;

/// The faces of each part as `mesh` meshes them: each shell, the consecutive shells of one
/// product instance (a solid and its voids) together, and any face in no shell.
fn part_groups(model: &step::StepModel) -> Vec<Vec<&Face>> {
    let mut groups: Vec<Vec<&Face>> = vec![];
    let name = |k: usize| model.parts.get(k).and_then(|p| p.name.as_ref());
    for (s, range) in model.shells.iter().enumerate() {
        let faces = model.faces.iter().filter(|f| range.contains(&f.index));
        match groups.last_mut() {
            Some(g) if s > 0 && name(s).is_some() && name(s) == name(s - 1) => g.extend(faces),
            _ => groups.push(faces.collect()),
        }
    }
    let alone: Vec<&Face> = model
        .faces
        .iter()
        .filter(|f| !model.shells.iter().any(|r| r.contains(&f.index)))
        .collect();
    if !alone.is_empty() {
        groups.push(alone);
    }
    groups
}

/// An assembly's product tree, each placed part under its parents with its faces and the box
/// round its vertices (where OpenCASCADE puts the same instance's vertices).
fn tree(model: &step::StepModel) {
    if model.parts.is_empty() {
        return;
    }
    out!(
        "assembly: {} placed shell(s), {} part(s) by product",
        model.parts.len(),
        model.parts.iter().filter(|p| p.name.is_some()).count()
    );
    let mut last: &[String] = &[];
    for (part, range) in model.parts.iter().zip(&model.shells) {
        let common = last
            .iter()
            .zip(&part.path)
            .take_while(|(a, b)| a == b)
            .count();
        for (depth, name) in part.path.iter().enumerate().skip(common) {
            out!("{}{name}", "  ".repeat(depth + 1));
        }
        last = &part.path;
        let (lo, hi) = model
            .faces
            .iter()
            .filter(|f| range.contains(&f.index))
            .flat_map(|f| f.vertices.iter())
            .fold(
                (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY),
                |(lo, hi), &p| (lo.min(p), hi.max(p)),
            );
        let fmt = |v: glam::DVec3| format!("({:.6}, {:.6}, {:.6})", v.x, v.y, v.z);
        out!(
            "{}part {}: faces {}..{}, origin {}, vertices within {} – {}",
            "  ".repeat(part.path.len() + 1),
            part.name.as_deref().unwrap_or("(no product)"),
            range.start,
            range.end,
            fmt(glam::DVec3::from_array(part.origin)),
            fmt(lo),
            fmt(hi)
        );
    }
}

/// Each part that is a sheet solid: its thickness, skins and strips (`mesh` meshes its
/// mid-surface); for a solid that is not, why.
fn sheets(model: &step::StepModel) {
    let list = |faces: &[usize]| -> String {
        faces
            .iter()
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let groups = part_groups(model);
    for (k, g) in groups.iter().enumerate() {
        let part = if groups.len() > 1 {
            format!("part {}: ", k + 1)
        } else {
            String::new()
        };
        match weldmap::sheet::recognise(g) {
            Ok(s) => {
                let [lo, mean, hi] = s.thickness;
                let index =
                    |ks: &[usize]| -> Vec<usize> { ks.iter().map(|&i| g[i].index).collect() };
                out!("{part}sheet solid, thickness {mean:.4} (from {lo:.4} to {hi:.4})");
                out!("  outer skin: faces {}", list(&index(&s.sides[0])));
                out!("  inner skin: faces {}", list(&index(&s.sides[1])));
                out!("  strips: faces {}", list(&index(&s.strips)));
            }
            Err(why) if g.len() >= 3 => out!("{part}not a sheet solid: {why}"),
            Err(_) => {}
        }
    }
}

/// How `sweep` would mesh each closed shell: a hex block, a sweep, or why neither.
fn solids(model: &step::StepModel) {
    for (s, range) in model.shells.iter().enumerate() {
        let faces: Vec<&Face> = model
            .faces
            .iter()
            .filter(|f| range.contains(&f.index))
            .collect();
        let label = format!("solid {s}");
        match weldmap::solid::plan_solid(&label, &faces, &[], None) {
            Ok(None) => out!("{label} ({} faces): a hex block", faces.len()),
            Ok(Some(c)) => {
                let rows = weldmap::solid::sweep::caps::rows(&faces, c).unwrap_or_default();
                out!(
                    "{label} ({} faces): a sweep from {} to {}, {} linking face(s) in {} row(s)",
                    faces.len(),
                    faces[c.source].label(),
                    faces[c.target].label(),
                    faces.len() - 2,
                    rows.len()
                )
            }
            Err(e) => out!("{e}"),
        }
    }
}

pub fn run(file: &Path, size: Option<f64>, solid: bool) -> weldmap::Result<ExitCode> {
    let model = step::read(file)?;
    for w in &model.warnings {
        eprintln!("weldmap: warning: {}: {w}", file.display());
    }
    out!(
        "{}: {} face(s), length unit {} mm{}",
        file.display(),
        model.faces.len() + model.dropped.len(),
        model.mm_per_unit,
        model
            .tolerance
            .map(|t| format!(", stated tolerance {t:e}"))
            .unwrap_or_default()
    );
    tree(&model);
    sheets(&model);
    if solid {
        solids(&model);
    }
    for d in &model.dropped {
        out!(
            "face {} (STEP #{}): NOT CONVERTED: {}",
            d.index,
            d.step_id.map(|i| i.to_string()).unwrap_or("?".into()),
            d.reason
        );
    }
    // split as `mesh` splits: each part on its own (chords do not run from part to part; all
    // 2046 faces of an 18-part file at once held 7.6 GB)
    let split: Vec<Face> = size
        .map(|s| {
            part_groups(&model)
                .iter()
                .flat_map(|g| blocks::split_faces(g, Some(s)))
                .collect()
        })
        .unwrap_or_default();
    for face in &model.faces {
        describe(face);
        let Some(size) = size else { continue };
        match blocks::layout(face, size, &|_| true) {
            Layout::Single => {
                let an = analyse(face, None);
                if an.holes > 0 && blocks::washers_fit(face, size) {
                    out!(
                        "  layout at size {size}: one block (its own corners) with a washer round each of its {} hole(s)",
                        an.holes
                    )
                } else if an.sides.is_err() {
                    out!("  layout at size {size}: no block layout: the fill (--fallback quad, or tri)")
                } else {
                    out!("  layout at size {size}: one block (its own corners)")
                }
            }
            Layout::Polygon {
                corners,
                depth,
                cut_edges,
            } => out!(
                "  layout at size {size}: polygon O-grid ({} corners by turning at vertices {corners:?}, the inner polygon split at its sides' middles and centre; {cut_edges} edge(s) cut at the middle of their turn; ring depth {depth:.3})",
                corners.len()
            ),
            Layout::OGrid {
                corners,
                depth,
                cut_edges,
            } => out!(
                "  layout at size {size}: O-grid (no four real corners: the turning splits evenly at vertices {corners:?}; {cut_edges} edge(s) cut at the middle of their turn, the cut running on through any neighbour sharing it; ring depth {depth:.3})"
            ),
            Layout::Disc { depth, cut_edges } => out!(
                "  layout at size {size}: O-grid of a round loop (its ring meets the loop at the quarter points of its turning; {cut_edges} edge(s) cut there; ring depth {depth:.3})"
            ),
            Layout::Strip { blocks, caps } => out!(
                "  layout at size {size}: strip of {blocks} blocks (cut across at its long sides' vertices; {caps} round end(s) capped with three blocks)"
            ),
            Layout::Concave { cuts } => out!(
                "  layout at size {size}: concave cuts ({} cut(s) from the sharp concave corners at vertices {:?}, straight on to the loop; each piece four corners)",
                cuts.len(),
                cuts.iter().map(|c| c.0).collect::<Vec<_>>()
            ),
            Layout::Ring { outer, inner } => out!(
                "  layout at size {size}: ring of {} blocks (cuts from outer vertices {outer:?} to hole vertices {inner:?})",
                outer.len()
            ),
        }
        let mine: Vec<&Face> = split
            .iter()
            .filter(|b| b.index == face.index && b.block.is_some())
            .collect();
        if !mine.is_empty() {
            out!(
                "  split into {} blocks (its own layout, and chords from its neighbours' cuts):",
                mine.len()
            );
        }
        for b in mine {
            describe(b);
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// One face's surface, outer loop, vertex angles, corners and sides.
fn describe(face: &Face) {
    let an = analyse(face, None);
    out!(
        "{}: {}, {} loop(s), {} edge(s) in the outer loop, bounding-box diagonal {:.4}",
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
            "  vertex {k}: ({:.6}, {:.6}, {:.6}) interior angle {:.1}°",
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
