//! `fmu-checks`: hardening checks of `arm_controller.fmu` and `arm_plant.fmu` (issue
//! "Hardening", items 3 and 4) through the real packaged binaries, loaded with the harness.
//!
//! - [`fmus`]: where the FMUs are, loaded once, with a clear message when they are missing;
//! - [`closed_loop`]: a streaming controller + plant co-simulation (the harness's Gauss-Seidel
//!   order) that keeps no recording, so an hour of simulated time runs in constant memory;
//! - [`long_run`]: per-window statistics of such a run (power, tracking, pressure, energy
//!   balance, RSS) for the drift checks;
//! - [`memory`]: the process's resident set size;
//! - [`source_scan`]: the check that the FMU crates hold no global mutable state.
//!
//! The tests in `tests/` assert on these; the one-hour runs are `#[ignore]`d (README.md).

pub mod closed_loop;
pub mod fmus;
pub mod long_run;
pub mod memory;
pub mod source_scan;
