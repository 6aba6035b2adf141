//! Reading the parameters of a ruststep entity record: its argument list, references, text
//! and reals (the product tree and the conic rewrite read entities truck's table does not).

use ruststep::ast::{Name, Parameter, Record};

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

/// A real (or integer) argument.
pub fn real(p: Option<&Parameter>) -> Option<f64> {
    match p? {
        Parameter::Real(x) => Some(*x),
        Parameter::Integer(i) => Some(*i as f64),
        _ => None,
    }
}
