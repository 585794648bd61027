//! The FMI 2.0 Co-Simulation export layer, written once for every FMU of the project.
//!
//! A model implements [`CoSimModel`]; `export_fmu!(MyModel);` in a `cdylib` crate then
//! defines all 34 FMI 2.0 common and Co-Simulation functions.

mod model;
pub use model::CoSimModel;
pub use model_description;
