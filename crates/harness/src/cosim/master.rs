//! [`CoSim`]: the loop of the module doc, streaming: the pair as a 2-component [`System`].

use super::system::System;
use super::{pair, Channel, Fmus, Percentiles, Setup};
use crate::error::{Error, Result};
use crate::scenario::Scenario;

/// A controller + plant co-simulation that streams: it keeps only the values at the current
/// communication point, so a run of any length uses constant memory. [`super::run_scenario_with`]
/// records each point of one; the long-run checks (crate fmu-checks) summarise them.
///
/// [`CoSim::with_setup`] instantiates both FMUs, wires them, sets the parameters, initialises
/// them (module doc) and exchanges at t = 0 (steps 1-4); [`CoSim::new`] does so for a
/// scenario, validated and turned into a [`Setup`] by [`crate::arm_pair::setup`]. Each
/// [`CoSim::step`] does step 6 and the exchange at the next point. After `new` and after each
/// `step`, the accessors give the values at [`CoSim::time`] that step 5 records.
/// Several `CoSim`s may live and be stepped in any order in one thread, or move between
/// threads: each owns its instances.
pub struct CoSim {
    sys: System,
}

// A campaign moves runs between threads: a CoSim must stay Send (Instance is).
const _: fn() = || {
    fn send<T: Send>() {}
    send::<CoSim>();
};

/// The components' indices in the pair's system.
const CONTROLLER: usize = 0;
const PLANT: usize = 1;

impl CoSim {
    /// Both FMUs instantiated with loggingOn = fmi2False (errors and warnings are logged).
    pub fn new(scenario: &Scenario, fmus: &Fmus) -> Result<CoSim> {
        CoSim::with_debug_log(scenario, fmus, false)
    }

    /// As [`CoSim::new`], with the FMUs' debug log categories on (`debug_log`): an error then
    /// quotes the calls that led to it, at the cost of a formatted message per FMI call.
    pub fn with_debug_log(scenario: &Scenario, fmus: &Fmus, debug_log: bool) -> Result<CoSim> {
        scenario.validate().map_err(|reason| Error::Scenario {
            origin: scenario.name.clone(),
            reason,
        })?;
        CoSim::with_setup(&crate::arm_pair::setup(scenario), fmus, debug_log)
    }

    /// The co-simulation `setup` describes, on `fmus` (`debug_log`: as [`CoSim::with_debug_log`]).
    pub fn with_setup(setup: &Setup, fmus: &Fmus, debug_log: bool) -> Result<CoSim> {
        let sys = System::new(&pair::system_setup(setup, fmus)?, debug_log)?;
        Ok(CoSim { sys })
    }

    /// One communication step: fmi2DoStep on the controller then the plant from the current
    /// point over `h` (step 6), then steps 1-4 at the next point. Allocates nothing unless
    /// an FMU fails.
    pub fn step(&mut self) -> Result<()> {
        self.sys.step()
    }

    /// The current communication point `k h`, s.
    pub fn time(&self) -> f64 {
        self.sys.time()
    }

    /// Record every `n`-th point only ([`System::set_record_every`]): at the points between,
    /// only the outputs the other FMU (or an element) reads are current.
    pub fn set_record_every(&mut self, n: usize) {
        self.sys.set_record_every(n)
    }

    /// Time the get/set calls too ([`System::set_time_exchange`]).
    pub fn set_time_exchange(&mut self, on: bool) {
        self.sys.set_time_exchange(on)
    }

    /// Wall time inside the get/set calls so far: (controller, plant), s.
    pub fn exchange_seconds(&self) -> (f64, f64) {
        let s = self.sys.exchange_seconds();
        (s[CONTROLLER], s[PLANT])
    }

    /// The get/set calls timed so far ([`System::exchange_calls`]).
    pub fn exchange_calls(&self) -> usize {
        self.sys.exchange_calls()
    }

    /// Whether every value is current at this point ([`CoSim::set_record_every`]).
    pub fn recorded_point(&self) -> bool {
        self.sys.recorded_point()
    }

    /// Communication steps done so far (`k`).
    pub fn steps_done(&self) -> usize {
        self.sys.steps_done()
    }

    /// The scenario's number of communication steps (its duration over `h`). Stepping past
    /// it runs past the stop time given to fmi2SetupExperiment, which an FMU may refuse.
    pub fn steps(&self) -> usize {
        self.sys.steps()
    }

    /// The communication step `h`, s.
    pub fn step_size(&self) -> f64 {
        self.sys.step_size()
    }

    /// Signal `j` at the current point, in the setup's order (for a scenario: the demanded
    /// angle of joint 0 shoulder, 1 elbow, rad; then its loads).
    pub fn demand(&self, j: usize) -> f64 {
        self.sys.signal(j)
    }

    /// The elements' outputs at the current point, in the setup's order (element by element).
    pub fn element_outputs(&self) -> &[f64] {
        self.sys.element_outputs()
    }

    /// Every Real output of the controller at the current point, model-description order.
    pub fn controller_outputs(&self) -> &[f64] {
        self.sys.outputs(CONTROLLER)
    }

    /// Every Real output of the plant at the current point, model-description order.
    pub fn plant_outputs(&self) -> &[f64] {
        self.sys.outputs(PLANT)
    }

    /// Names of [`CoSim::controller_outputs`], same order.
    pub fn controller_output_names(&self) -> &[String] {
        self.sys.output_names(CONTROLLER)
    }

    /// Names of [`CoSim::plant_outputs`], same order.
    pub fn plant_output_names(&self) -> &[String] {
        self.sys.output_names(PLANT)
    }

    /// Index of a controller Real output in [`CoSim::controller_outputs`].
    pub fn controller_index(&self, name: &str) -> Option<usize> {
        self.sys.output_index(CONTROLLER, name)
    }

    /// Index of a plant Real output in [`CoSim::plant_outputs`].
    pub fn plant_index(&self, name: &str) -> Option<usize> {
        self.sys.output_index(PLANT, name)
    }

    /// The recorded variables, with no data: the signals, the elements' outputs, then the
    /// controller's outputs (Real, then Integer) and extras, then the plant's; the order of
    /// `values`.
    pub fn channels(&self) -> Vec<Channel> {
        self.sys.channels()
    }

    /// Every recorded variable's value at the current point, in the order of `channels`.
    #[inline]
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.sys.values()
    }

    /// [`CoSim::values`] written to `row` (one value per channel): copies only.
    #[inline]
    pub fn write_values(&self, row: &mut [f64]) {
        self.sys.write_values(row)
    }

    /// Wall time spent inside fmi2DoStep so far: (controller, plant), s.
    pub fn do_step_seconds(&self) -> (f64, f64) {
        let s = self.sys.do_step_seconds();
        (s[CONTROLLER], s[PLANT])
    }

    /// The distribution of the wall times of fmi2DoStep so far: (controller, plant).
    pub fn do_step_percentiles(&self) -> (Percentiles, Percentiles) {
        let t = self.sys.do_step_times();
        (t[CONTROLLER].percentiles(), t[PLANT].percentiles())
    }

    /// What both FMUs logged since the last call (controller's first).
    pub fn take_log(&self) -> Vec<String> {
        self.sys.take_log()
    }
}
