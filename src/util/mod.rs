//! Small pieces every stage may use: ordered parallel chunks and the union-find.

pub mod par;
pub mod unionfind;
