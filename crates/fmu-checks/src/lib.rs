//! `fmu-checks`: hardening checks of `arm_controller.fmu` and `arm_plant.fmu` (issue
//! "Hardening", items 3 and 4) through the real packaged binaries, loaded with the harness.
//!
//! - [`fmus`]: where the FMUs are, loaded once, with a clear message when they are missing;
//! - [`long_run`]: per-window statistics (power, tracking, pressure, energy balance, RSS) of
//!   a long run of the harness's own loop, `harness::cosim::CoSim`, which streams (keeps no
//!   recording), so an hour of simulated time runs in constant memory;
//! - [`memory`]: the process's resident set size;
//! - [`source_scan`]: the check that the FMU crates hold no global mutable state.
//!
//! The tests in `tests/` assert on these; the one-hour runs are `#[ignore]`d (README.md).

pub mod fmus;
pub mod long_run;
pub mod memory;
pub mod source_scan;
