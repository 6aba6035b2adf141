//! Shapes built in code with truck-modeling and saved as its serde JSON (a `Solid`, `Shell` or
//! `Face`, as `serde_json::to_writer(file, &shape)` writes them): read wherever a STEP file is,
//! each shell one shell of the model (the STEP reader tells the two apart). truck's
//! shapes carry no unit: lengths are taken as mm.

use crate::error::{Error, Result};
use crate::geometry::model::Face;
use std::path::Path;

/// The faces of a truck-modeling JSON shape and each shell's range of them (one shell per
/// shell of a solid; a face or shell is one shell). Faces are numbered in order, like a STEP
/// file's.
pub fn parse(text: &str, path: &Path) -> Result<(Vec<Face>, Vec<std::ops::Range<usize>>)> {
    let shells: Vec<Vec<truck_modeling::Face>> =
        if let Ok(solid) = serde_json::from_str::<truck_modeling::Solid>(text) {
            solid
                .boundaries()
                .iter()
                .map(|s| s.face_iter().cloned().collect())
                .collect()
        } else if let Ok(shell) = serde_json::from_str::<truck_modeling::Shell>(text) {
            vec![shell.face_iter().cloned().collect()]
        } else {
            match serde_json::from_str::<truck_modeling::Face>(text) {
                Ok(face) => vec![vec![face]],
                Err(e) => {
                    return Err(Error::Step {
                        path: path.into(),
                        what: format!(
                            "not a truck-modeling Solid, Shell or Face in JSON (line {}: {e})",
                            e.line()
                        ),
                    })
                }
            }
        };
    let mut faces = vec![];
    let mut ranges = vec![];
    for shell in &shells {
        let start = faces.len();
        for f in shell {
            let index = faces.len();
            faces.push(Face::from_truck(f, index));
        }
        ranges.push(start..faces.len());
    }
    if faces.is_empty() {
        return Err(Error::Step {
            path: path.into(),
            what: "the truck-modeling shape has no face: nothing to mesh".into(),
        });
    }
    Ok((faces, ranges))
}
