//! The paper's method on one 4- or 3-sided patch: sides and corners, the Coons map and its
//! inverse (eqns 5, 11-16), soft points and seeding (eqns 17-19), counts, boundary-blended TFI
//! (eqns 20-21), the snap baseline and constrained smoothing.

pub mod coons;
pub mod counts;
pub mod grid;
pub mod seeding;
pub mod sides;
pub mod smooth;
pub mod snap;
