//! Reading the parameters of a ruststep entity record: its argument list, references, text
//! and reals (the product tree and the conic rewrite read entities truck's table does not);
//! and writing new entities (the faces made of surface models, triangles and whole spheres).

use ruststep::ast::{EntityInstance, Name, Parameter, Record};

/// A record's arguments (none when its parameter is not a list).
pub fn args(r: &Record) -> &[Parameter] {
    match &r.parameter {
        Parameter::List(v) => v,
        _ => &[],
    }
}

/// The entity an argument refers to (through a typed parameter too).
pub fn reference(p: Option<&Parameter>) -> Option<u64> {
    match p? {
        Parameter::Ref(Name::Entity(id)) => Some(*id),
        Parameter::Typed { parameter, .. } => reference(Some(parameter)),
        _ => None,
    }
}

/// The entities a list argument (or a single reference) refers to.
pub fn references(p: Option<&Parameter>) -> Vec<u64> {
    match p {
        Some(Parameter::List(v)) => v.iter().filter_map(|x| reference(Some(x))).collect(),
        other => reference(other).into_iter().collect(),
    }
}

/// A string argument, trimmed; None when empty.
pub fn text(p: Option<&Parameter>) -> Option<&str> {
    match p? {
        Parameter::String(s) if !s.trim().is_empty() => Some(s.trim()),
        _ => None,
    }
}

/// The integers of a list argument (none when it is not a list).
pub fn ints(p: Option<&Parameter>) -> Vec<i64> {
    match p {
        Some(Parameter::List(v)) => v
            .iter()
            .filter_map(|x| match x {
                Parameter::Integer(i) => Some(*i),
                _ => None,
            })
            .collect(),
        _ => vec![],
    }
}

/// The reals of a list argument (its integers as reals too; none when it is not a list).
pub fn reals(p: Option<&Parameter>) -> Vec<f64> {
    match p {
        Some(Parameter::List(v)) => v.iter().filter_map(|x| real(Some(x))).collect(),
        _ => vec![],
    }
}

/// A simple entity's id and record (None for a complex one).
pub fn simple(e: &EntityInstance) -> Option<(u64, &Record)> {
    match e {
        EntityInstance::Simple { id, record } => Some((*id, record)),
        _ => None,
    }
}

/// A real (or integer) argument.
pub fn real(p: Option<&Parameter>) -> Option<f64> {
    match p? {
        Parameter::Real(x) => Some(*x),
        Parameter::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// New entities, numbered on from the file's largest id.
pub(crate) struct Maker {
    pub(crate) next: u64,
    pub(crate) made: Vec<EntityInstance>,
}

impl Maker {
    /// Numbered on from the largest id of `entities`.
    pub(crate) fn after(entities: &[EntityInstance]) -> Maker {
        Maker {
            next: 1 + entities
                .iter()
                .map(crate::cad::stepscan::id_of)
                .max()
                .unwrap_or(0),
            made: vec![],
        }
    }

    /// A complex instance of the named partial records.
    pub(crate) fn add_complex(&mut self, parts: Vec<(&str, Vec<Parameter>)>) -> u64 {
        let id = self.next;
        self.next += 1;
        let records = parts
            .into_iter()
            .map(|(name, args)| Record {
                name: name.into(),
                parameter: Parameter::List(args),
            })
            .collect();
        self.made.push(EntityInstance::Complex {
            id,
            subsuper: ruststep::ast::SubSuperRecord(records),
        });
        id
    }

    /// A CARTESIAN_POINT at `p`.
    pub(crate) fn point(&mut self, p: glam::DVec3) -> u64 {
        self.add("CARTESIAN_POINT", vec![name(), triple(p)])
    }

    /// A DIRECTION along `d`.
    pub(crate) fn direction(&mut self, d: glam::DVec3) -> u64 {
        self.add("DIRECTION", vec![name(), triple(d)])
    }

    /// An ORIENTED_EDGE on `edge`, with it or against it.
    pub(crate) fn oriented_edge(&mut self, edge: u64, sense: bool) -> u64 {
        self.add(
            "ORIENTED_EDGE",
            vec![
                name(),
                Parameter::NotProvided,
                Parameter::NotProvided,
                r(edge),
                flag(sense),
            ],
        )
    }

    pub(crate) fn add(&mut self, name: &str, args: Vec<Parameter>) -> u64 {
        let id = self.next;
        self.next += 1;
        self.made.push(EntityInstance::Simple {
            id,
            record: Record {
                name: name.into(),
                parameter: Parameter::List(args),
            },
        });
        id
    }
}

fn triple(p: glam::DVec3) -> Parameter {
    Parameter::List(p.to_array().map(Parameter::Real).to_vec())
}

pub(crate) fn r(id: u64) -> Parameter {
    Parameter::Ref(Name::Entity(id))
}

pub(crate) fn flag(b: bool) -> Parameter {
    Parameter::Enumeration(if b { "T" } else { "F" }.into())
}

pub(crate) fn name() -> Parameter {
    Parameter::String(String::new())
}
