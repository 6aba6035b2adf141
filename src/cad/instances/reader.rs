//! Reading the entities the product tree is made of (docs/ARCHITECTURE.md, "STEP import":
//! instances): which entities the tree needs, their records by id, and what a placement, a
//! product's name or a representation's items are.

use super::{is_shape_rep, SOLIDS};
use crate::cad::params::{args, real, reference, references, text};
use glam::{DAffine3, DMat3, DVec3};
use ruststep::ast::{EntityInstance, Parameter, Record};
use std::collections::{HashMap, HashSet};

/// How OpenCASCADE names a product it made up for an unnamed shape (a compound's member):
/// such a part keeps the file's own part naming.
const UNNAMED: &str = "Open CASCADE STEP translator";

pub(super) type Records<'a> = HashMap<u64, &'a [Record]>;

/// Is an entity of these records one the product tree is read from (its shape representations,
/// relationships, products, placements and solids)? Points and directions are taken later, only
/// those the placements use: a B-spline file's million points stay out.
pub(super) fn wanted(records: &[Record]) -> bool {
    records.iter().any(|r| {
        let n = r.name.as_str();
        is_shape_rep(n)
            || n.contains("RELATIONSHIP")
            || n.starts_with("PRODUCT")
            || SOLIDS.contains(&n)
            || matches!(
                n,
                "SHAPE_DEFINITION_REPRESENTATION"
                    | "CONTEXT_DEPENDENT_SHAPE_REPRESENTATION"
                    | "NEXT_ASSEMBLY_USAGE_OCCURRENCE"
                    | "MAPPED_ITEM"
                    | "REPRESENTATION_MAP"
                    | "REPRESENTATION"
                    | "ITEM_DEFINED_TRANSFORMATION"
                    | "AXIS2_PLACEMENT_3D"
                    | "CARTESIAN_TRANSFORMATION_OPERATOR"
                    | "CARTESIAN_TRANSFORMATION_OPERATOR_3D"
            )
    })
}

pub(super) fn records_of(e: &EntityInstance) -> (u64, &[Record]) {
    match e {
        EntityInstance::Simple { id, record } => (*id, std::slice::from_ref(record)),
        EntityInstance::Complex { id, subsuper } => (*id, &subsuper.0),
    }
}

/// The entities the tree needs: first the wanted kinds, then the points and directions their
/// placements refer to.
pub(super) fn records<'a>(
    entities: impl Iterator<Item = &'a EntityInstance> + Clone,
) -> Records<'a> {
    let mut out: Records = entities
        .clone()
        .map(records_of)
        .filter(|(_, r)| wanted(r))
        .collect();
    let mut refs: HashSet<u64> = HashSet::new();
    for r in out.values().flat_map(|r| r.iter()) {
        if r.name == "AXIS2_PLACEMENT_3D" || r.name.starts_with("CARTESIAN_TRANSFORMATION") {
            for p in args(r) {
                refs.extend(references(Some(p)));
            }
        }
    }
    out.extend(entities.map(records_of).filter(|(id, _)| refs.contains(id)));
    out
}

pub(super) struct Reader<'a> {
    pub(super) rec: Records<'a>,
}

impl<'a> Reader<'a> {
    /// The record `name` of entity `id` (a simple entity's only record, or one of a complex's);
    /// a subtype that only adds attributes after its supertype's counts as it (I-DEAS writes
    /// PRODUCT_DEFINITION_WITH_ASSOCIATED_DOCUMENTS for every product definition).
    pub(super) fn get(&self, id: u64, name: &str) -> Option<&'a Record> {
        let is = |r: &&Record| {
            r.name == name
                || (name == "PRODUCT_DEFINITION"
                    && r.name == "PRODUCT_DEFINITION_WITH_ASSOCIATED_DOCUMENTS")
        };
        self.rec.get(&id)?.iter().find(is)
    }
    pub(super) fn args_of(&self, id: u64, name: &str) -> Option<&'a [Parameter]> {
        self.get(id, name).map(args)
    }
    pub(super) fn name_of(&self, id: u64) -> Option<&'a str> {
        let r = self.rec.get(&id)?;
        (r.len() == 1).then(|| r[0].name.as_str())
    }
    pub(super) fn triple(&self, id: Option<u64>, name: &str) -> Option<DVec3> {
        let a = self.args_of(id?, name)?;
        match a.get(1)? {
            Parameter::List(v) => {
                let c: Vec<f64> = v.iter().filter_map(|x| real(Some(x))).collect();
                (c.len() == 3 && c.iter().all(|x| x.is_finite()))
                    .then(|| DVec3::new(c[0], c[1], c[2]))
            }
            _ => None,
        }
    }
    pub(super) fn direction(&self, id: Option<u64>) -> Option<DVec3> {
        self.triple(id, "DIRECTION").and_then(|d| d.try_normalize())
    }

    /// The local → parent map of a placement: AXIS2_PLACEMENT_3D (or a
    /// CARTESIAN_TRANSFORMATION_OPERATOR_3D, with its scale).
    pub(super) fn frame(&self, id: u64) -> Option<DAffine3> {
        if let Some(a) = self.args_of(id, "AXIS2_PLACEMENT_3D") {
            let origin = self.triple(reference(a.get(1)), "CARTESIAN_POINT")?;
            let z = match reference(a.get(2)) {
                Some(d) => self.direction(Some(d))?,
                None => DVec3::Z,
            };
            let x = match reference(a.get(3)) {
                Some(d) => self.direction(Some(d))?,
                None => DVec3::X,
            };
            return Some(DAffine3::from_mat3_translation(axes(z, x)?, origin));
        }
        let r = self.rec.get(&id)?.iter().find(|r| {
            r.name == "CARTESIAN_TRANSFORMATION_OPERATOR_3D"
                || r.name == "CARTESIAN_TRANSFORMATION_OPERATOR"
        })?;
        // name, description (strings), then axis1, axis2, local_origin, scale, axis3
        let a: Vec<&Parameter> = args(r)
            .iter()
            .skip_while(|p| matches!(p, Parameter::String(_)))
            .collect();
        let dir = |k: usize, or: DVec3| match reference(a.get(k).copied()) {
            Some(d) => self.direction(Some(d)),
            None => Some(or),
        };
        let (x, z) = (dir(0, DVec3::X)?, dir(4, DVec3::Z)?);
        let origin = self.triple(reference(a.get(2).copied()), "CARTESIAN_POINT")?;
        let scale = real(a.get(3).copied()).unwrap_or(1.0);
        if !(scale.is_finite() && scale > 0.0) {
            return None;
        }
        Some(DAffine3::from_mat3_translation(axes(z, x)? * scale, origin))
    }

    /// The map of a transformation operator, from its first representation into its second.
    pub(super) fn transformation(&self, id: u64) -> Option<DAffine3> {
        if let Some(a) = self.args_of(id, "ITEM_DEFINED_TRANSFORMATION") {
            let from = self.frame(reference(a.get(2))?)?;
            let to = self.frame(reference(a.get(3))?)?;
            return Some(to * from.inverse());
        }
        self.frame(id)
    }

    /// What a PRODUCT_DEFINITION_SHAPE is the shape of (a product definition or an occurrence).
    pub(super) fn definition(&self, pds: Option<u64>) -> Option<u64> {
        reference(self.args_of(pds?, "PRODUCT_DEFINITION_SHAPE")?.get(2))
    }

    /// An ITEM_DEFINED_TRANSFORMATION `op` whose first item is an item of `rep2` and whose
    /// second is one of `rep1` (the relationship's representations the other way round from
    /// its items, as some exporters write): its map then takes `rep2` into `rep1`. OpenCASCADE
    /// goes by which representation holds each item, not by their order.
    pub(super) fn items_swapped(&self, op: u64, rep1: u64, rep2: u64) -> bool {
        let Some(a) = self.args_of(op, "ITEM_DEFINED_TRANSFORMATION") else {
            return false;
        };
        let (Some(i1), Some(i2)) = (reference(a.get(2)), reference(a.get(3))) else {
            return false;
        };
        let (in1, in2) = (self.items(rep1), self.items(rep2));
        in2.contains(&i1) && in1.contains(&i2) && !(in1.contains(&i1) && in2.contains(&i2))
    }

    /// A representation's items.
    pub(super) fn items(&self, id: u64) -> Vec<u64> {
        let rec = &self.rec[&id];
        let rep = rec
            .iter()
            .find(|x| x.name == "REPRESENTATION")
            .or_else(|| rec.iter().find(|x| is_shape_rep(&x.name)));
        rep.map(|x| references(args(x).get(1))).unwrap_or_default()
    }

    /// The product's name behind a PRODUCT_DEFINITION (through its formation).
    pub(super) fn product_name(&self, pd: u64) -> Option<String> {
        let pdf = reference(self.args_of(pd, "PRODUCT_DEFINITION")?.get(2))?;
        let r = self.rec.get(&pdf)?.first()?;
        let product = reference(args(r).get(2))?;
        let a = self.args_of(product, "PRODUCT")?;
        text(a.get(1))
            .or(text(a.first()))
            .filter(|n| !n.starts_with(UNNAMED))
            .map(clean)
    }
}

/// Names as decks take them: letters, digits, `_`, `-` and `.`, the rest `_`.
pub(super) fn clean(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "_-.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// A right-handed frame from its z axis and a reference direction for x (ISO 10303-42
/// build_axes: x is the reference made normal to z).
pub(crate) fn axes(z: DVec3, x_ref: DVec3) -> Option<DMat3> {
    let mut x = x_ref - z * x_ref.dot(z);
    if x.length() < 1e-9 {
        x = z.any_orthonormal_vector();
    }
    let x = x.try_normalize()?;
    Some(DMat3::from_cols(x, z.cross(x), z))
}
