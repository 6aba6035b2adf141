//! Reading what users bring: STEP files (scanned by our own bounded parser, converted through
//! truck-stepio), truck-modeling's JSON, the file's length unit, and weld files (CSV, MCF, xMCF).

pub mod bare;
pub mod bounded;
pub mod conics;
pub mod cycles;
pub mod file_units;
pub mod instances;
pub mod mend;
pub mod panels;
pub mod params;
pub mod spheres;
pub mod step;
pub mod stepscan;
pub mod tessellated;
pub mod truck_json;
pub mod units;
pub mod welds;
