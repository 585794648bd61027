//! The co-simulation loop: one controller instance, one plant instance, a fixed communication
//! step `h` (1 ms by default), Gauss-Seidel with the controller first.
//!
//! At each communication point `t_k = k h` (k = 0..N):
//! 1. read the plant's outputs at `t_k` (the plant has no direct feedthrough: its outputs
//!    depend on its states only, so they are valid before its inputs are set);
//! 2. set the controller's inputs: measured angles <- plant outputs of the same name, angle
//!    demands <- the scenario's demands evaluated at `t_k`;
//! 3. read the controller's outputs (it has direct feedthrough at its sample instants: the
//!    commands at `t_k` are computed from the inputs at `t_k`, no extra delay);
//! 4. set the plant's inputs <- controller outputs of the same name;
//! 5. record `t_k` and every recorded variable (all outputs of both FMUs, the demands);
//! 6. `fmi2DoStep(t_k, h)` on the controller (advances its filter and integrators with the
//!    inputs of step 2), then on the plant (integrates over `[t_k, t_k + h]` with the commands of
//!    step 4 held: zero-order hold, as a sampled controller's DAC does).
//!
//! After the last step, 1-5 run once more at `t_N`, so the recording spans `[0, duration]`.
//! Before the loop: parameters are set (Instantiated state) and both FMUs enter
//! initialisation. The controller leaves it first, given the plant's start angles (parameters:
//! the plant starts at rest there) and the demands at t = 0, so its filter starts at rest on
//! the demand; its commands at t = 0 are set on the plant, and in VPVC the plant's
//! `supply.pressure_start` is set to the predicted supply pressure (unless the scenario sets
//! it); then the plant leaves initialisation in equilibrium with those commands. If a wired
//! plant output has no start parameter, the plant leaves first instead.
//!
//! [`CoSim`] is this loop, streaming (the values at the current point only); it is the one
//! loop of the workspace: [`run_scenario_with`] records each point of one, and the long-run
//! checks of crate fmu-checks step them for an hour in constant memory.

use crate::error::{Error, Result};
use crate::fmu::{Causality, Fmu, ScalarVariable, VarType};
use crate::instance::Instance;
use crate::metrics::{self, RunMetrics};
use crate::scenario::{Demand, Mode, Scenario};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

pub const CONTROLLER_FILE: &str = "arm_controller.fmu";
pub const PLANT_FILE: &str = "arm_plant.fmu";
/// FPVC's relief setting when a scenario does not give one (the paper's 38 bar).
pub const FPVC_RELIEF_PA: f64 = 38e5;

/// Where the FMUs are looked for by default: `$VPVC_FMU_DIR`, else `<workspace>/target/fmu`
/// (where `cargo xtask fmu` puts them).
pub fn default_fmu_dir() -> PathBuf {
    match std::env::var_os("VPVC_FMU_DIR") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/fmu"),
    }
}

/// Both FMUs, loaded once and shared by every run (each run makes its own instances).
#[derive(Debug, Clone)]
pub struct Fmus {
    pub controller: Arc<Fmu>,
    pub plant: Arc<Fmu>,
}

impl Fmus {
    pub fn load(dir: &Path) -> Result<Fmus> {
        Ok(Fmus {
            controller: Fmu::load(&dir.join(CONTROLLER_FILE))?,
            plant: Fmu::load(&dir.join(PLANT_FILE))?,
        })
    }
}

#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Folder holding arm_controller.fmu and arm_plant.fmu; None: `default_fmu_dir()`.
    pub fmu_dir: Option<PathBuf>,
    /// Advanced by the number of communication steps done.
    pub progress: Option<indicatif::ProgressBar>,
    /// Instantiate the FMUs with loggingOn = fmi2True (their logCalls and logEvents
    /// categories): an error then quotes the calls before it; every FMI call formats a message.
    pub fmu_debug_log: bool,
}

/// One recorded variable: `controller.<name>`, `plant.<name>` or `demand.<joint>.angle`.
#[derive(Debug, Clone)]
pub struct Channel {
    pub name: String,
    pub unit: String,
    pub data: Vec<f64>,
}

#[derive(Debug, Clone, Default)]
pub struct Recording {
    pub time: Vec<f64>,
    pub channels: Vec<Channel>,
}

impl Recording {
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .find(|c| c.name == name)
            .map(|c| c.data.as_slice())
    }
}

/// Where the wall time of a run went.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct StepTiming {
    pub steps: usize,
    /// The whole loop, s.
    pub loop_s: f64,
    /// Inside the controller's and the plant's fmi2DoStep, s.
    pub controller_do_step_s: f64,
    pub plant_do_step_s: f64,
}

impl StepTiming {
    /// The master's own cost per communication step (get/set, wiring, recording, the
    /// demands), s: the loop's time less the time inside doStep.
    pub fn master_per_step_s(&self) -> f64 {
        (self.loop_s - self.controller_do_step_s - self.plant_do_step_s) / self.steps.max(1) as f64
    }
}

#[derive(Debug, Clone)]
pub struct RunResult {
    pub scenario: Scenario,
    pub recording: Recording,
    pub metrics: RunMetrics,
    pub timing: StepTiming,
    /// What the FMUs logged during a successful run (warnings, information).
    pub log: Vec<String>,
}

/// Loads the FMUs (from `opts.fmu_dir` or the default) and runs `scenario`.
pub fn run_scenario(scenario: &Scenario, opts: &RunOptions) -> Result<RunResult> {
    let dir = opts.fmu_dir.clone().unwrap_or_else(default_fmu_dir);
    run_scenario_with(scenario, &Fmus::load(&dir)?, opts)
}

/// The outputs an instance reports each step, its inputs, and any extra recorded variables.
struct Side {
    inst: Instance,
    label: &'static str,
    real_out_vrs: Vec<u32>,
    real_out_names: Vec<String>,
    real_out: Vec<f64>,
    int_out_vrs: Vec<u32>,
    int_out: Vec<i32>,
    extra_vrs: Vec<u32>,
    /// (`<label>.<name>`, unit) of each extra, for the channel list.
    extra_channels: Vec<(String, String)>,
    extra: Vec<f64>,
    in_vrs: Vec<u32>,
    in_vals: Vec<f64>,
}

impl Side {
    fn new(
        fmu: &Arc<Fmu>,
        label: &'static str,
        instance_name: &str,
        debug_log: bool,
    ) -> Result<Side> {
        let md = &fmu.description;
        let pick = |t: &[VarType]| -> Vec<&ScalarVariable> {
            md.with_causality(Causality::Output)
                .filter(|v| t.contains(&v.var_type))
                .collect()
        };
        let real_outs = pick(&[VarType::Real]);
        let int_out_vrs: Vec<u32> = pick(&[VarType::Integer, VarType::Enumeration])
            .iter()
            .map(|v| v.value_reference)
            .collect();
        let inputs: Vec<_> = md.with_causality(Causality::Input).collect();
        if let Some(v) = inputs.iter().find(|v| v.var_type != VarType::Real) {
            return Err(Error::Connection(format!(
                "{label} input {} is {:?}: the harness connects Real variables only",
                v.name, v.var_type
            )));
        }
        let in_vrs: Vec<u32> = inputs.iter().map(|v| v.value_reference).collect();
        Ok(Side {
            inst: Instance::with_debug_log(fmu, instance_name, debug_log)?,
            label,
            real_out: vec![0.0; real_outs.len()],
            real_out_vrs: real_outs.iter().map(|v| v.value_reference).collect(),
            real_out_names: real_outs.iter().map(|v| v.name.clone()).collect(),
            int_out: vec![0; int_out_vrs.len()],
            in_vals: inputs.iter().map(|v| v.start.unwrap_or(0.0)).collect(),
            int_out_vrs,
            extra_vrs: Vec::new(),
            extra_channels: Vec::new(),
            extra: Vec::new(),
            in_vrs,
        })
    }

    fn md(&self) -> &crate::fmu::ModelDescription {
        &self.inst.fmu().description
    }

    fn output_index(&self, name: &str) -> Option<usize> {
        self.real_out_names.iter().position(|n| n == name)
    }

    fn input_index(&self, name: &str) -> Option<usize> {
        let vr = self
            .md()
            .get(name)
            .filter(|v| v.causality == Causality::Input)?
            .value_reference;
        self.in_vrs.iter().position(|&r| r == vr)
    }

    fn input_names(&self) -> Vec<String> {
        self.in_vrs
            .iter()
            .map(|&vr| {
                self.md()
                    .variables
                    .iter()
                    .find(|v| v.value_reference == vr && v.causality == Causality::Input)
                    .map(|v| v.name.clone())
                    .unwrap_or_default()
            })
            .collect()
    }

    /// Records `name` (a variable of this FMU) too: a Real that is not an output (those are
    /// recorded anyway) is read each step as an extra.
    fn add_extra(&mut self, full_name: &str, name: &str) -> Result<()> {
        let v = self.md().variable(name)?.clone();
        if v.var_type != VarType::Real {
            return Err(Error::BadVariableUse {
                fmu: self.inst.fmu().name().into(),
                name: name.into(),
                problem: "is not Real: only Real extras can be recorded (Integer outputs are recorded anyway)".into(),
            });
        }
        if v.causality != Causality::Output {
            self.extra_vrs.push(v.value_reference);
            self.extra.push(0.0);
            self.extra_channels
                .push((full_name.to_string(), v.unit.unwrap_or_default()));
        }
        Ok(())
    }

    #[inline]
    fn read_outputs(&mut self) -> Result<()> {
        self.inst
            .get_reals(&self.real_out_vrs, &mut self.real_out)?;
        if !self.int_out_vrs.is_empty() {
            self.inst
                .get_integers(&self.int_out_vrs, &mut self.int_out)?;
        }
        if !self.extra_vrs.is_empty() {
            self.inst.get_reals(&self.extra_vrs, &mut self.extra)?;
        }
        Ok(())
    }

    #[inline]
    fn write_inputs(&mut self) -> Result<()> {
        self.inst.set_reals(&self.in_vrs, &self.in_vals)
    }

    /// Channel names and units, in the order `values` yields them.
    fn channels(&self) -> Vec<Channel> {
        let md = self.md();
        let output = |vr: u32| {
            md.variables
                .iter()
                .find(|v| v.value_reference == vr && v.causality == Causality::Output)
                .expect("vr from this description")
        };
        let outputs = self
            .real_out_vrs
            .iter()
            .map(|&vr| {
                let v = output(vr);
                (v.name.clone(), v.unit.clone().unwrap_or_default())
            })
            .chain(
                self.int_out_vrs
                    .iter()
                    .map(|&vr| (output(vr).name.clone(), String::new())),
            )
            .map(|(n, unit)| (format!("{}.{n}", self.label), unit));
        outputs
            .chain(self.extra_channels.iter().cloned())
            .map(|(name, unit)| Channel {
                name,
                unit,
                data: Vec::new(),
            })
            .collect()
    }

    /// The current values: Real outputs, Integer outputs, extras.
    #[inline]
    fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.real_out
            .iter()
            .copied()
            .chain(self.int_out.iter().map(|&i| i as f64))
            .chain(self.extra.iter().copied())
    }
}

/// Wiring: (index in the source's Real outputs, index in the destination's inputs).
#[derive(Default)]
struct Wiring {
    plant_to_controller: Vec<(usize, usize)>,
    controller_to_plant: Vec<(usize, usize)>,
    /// (controller input index, joint index 0 shoulder / 1 elbow)
    demands: Vec<(usize, usize)>,
}

fn wire(scenario: &Scenario, ctrl: &Side, plant: &Side) -> Result<Wiring> {
    let mut w = Wiring::default();
    let mut ctrl_done = vec![false; ctrl.in_vrs.len()];
    let mut plant_done = vec![false; plant.in_vrs.len()];
    for (j, (joint, _)) in scenario.demands.joints().iter().enumerate() {
        let name = format!("{joint}.angle_demand");
        let i = ctrl
            .input_index(&name)
            .ok_or_else(|| match ctrl.md().variable(&name) {
                Err(e) => e,
                Ok(_) => Error::Connection(format!("controller variable {name} is not an input")),
            })?;
        w.demands.push((i, j));
        ctrl_done[i] = true;
    }
    let check_units = |from: &Side, fname: &str, to: &Side, tname: &str| -> Result<()> {
        let fu = from.md().variable(fname)?.unit.clone();
        let tu = to.md().variable(tname)?.unit.clone();
        if let (Some(a), Some(b)) = (&fu, &tu) {
            if a != b {
                return Err(Error::Connection(format!(
                    "{}.{fname} [{a}] -> {}.{tname} [{b}]: units differ",
                    from.label, to.label
                )));
            }
        }
        Ok(())
    };
    match &scenario.connections {
        None => {
            // By name: every input takes the other FMU's output of the same name.
            for (i, name) in ctrl.input_names().iter().enumerate() {
                if ctrl_done[i] {
                    continue;
                }
                if let Some(o) = plant.output_index(name) {
                    check_units(plant, name, ctrl, name)?;
                    w.plant_to_controller.push((o, i));
                    ctrl_done[i] = true;
                }
            }
            for (i, name) in plant.input_names().iter().enumerate() {
                if let Some(o) = ctrl.output_index(name) {
                    check_units(ctrl, name, plant, name)?;
                    w.controller_to_plant.push((o, i));
                    plant_done[i] = true;
                }
            }
        }
        Some(list) => {
            for c in list {
                let split = |s: &str| -> Result<(&str, String)> {
                    match s.split_once('.') {
                        Some(("controller", n)) => Ok(("controller", n.to_string())),
                        Some(("plant", n)) => Ok(("plant", n.to_string())),
                        _ => Err(Error::Connection(format!(
                            "`{s}`: write controller.<name> or plant.<name>"
                        ))),
                    }
                };
                let (fs, fname) = split(&c.from)?;
                let (ts, tname) = split(&c.to)?;
                let (from, to) = match (fs, ts) {
                    ("plant", "controller") => (plant, ctrl),
                    ("controller", "plant") => (ctrl, plant),
                    _ => {
                        return Err(Error::Connection(format!(
                            "{} -> {}: connect one FMU's output to the other's input",
                            c.from, c.to
                        )))
                    }
                };
                from.md().variable(&fname)?;
                to.md().variable(&tname)?;
                let o = from
                    .output_index(&fname)
                    .ok_or_else(|| Error::Connection(format!("{} is not a Real output", c.from)))?;
                let i = to
                    .input_index(&tname)
                    .ok_or_else(|| Error::Connection(format!("{} is not an input", c.to)))?;
                check_units(from, &fname, to, &tname)?;
                if fs == "plant" {
                    if std::mem::replace(&mut ctrl_done[i], true) {
                        return Err(Error::Connection(format!("{} is driven twice", c.to)));
                    }
                    w.plant_to_controller.push((o, i));
                } else {
                    if std::mem::replace(&mut plant_done[i], true) {
                        return Err(Error::Connection(format!("{} is driven twice", c.to)));
                    }
                    w.controller_to_plant.push((o, i));
                }
            }
        }
    }
    let missing: Vec<String> = ctrl
        .input_names()
        .into_iter()
        .zip(&ctrl_done)
        .filter(|(_, d)| !**d)
        .map(|(n, _)| format!("controller.{n}"))
        .chain(
            plant
                .input_names()
                .into_iter()
                .zip(&plant_done)
                .filter(|(_, d)| !**d)
                .map(|(n, _)| format!("plant.{n}")),
        )
        .collect();
    if !missing.is_empty() {
        return Err(Error::Connection(format!(
            "inputs with no source (no output of the same name on the other FMU, no connection): {}",
            missing.join(", ")
        )));
    }
    Ok(w)
}

/// (name, value) pairs, in the order they are set.
pub type Parameters = Vec<(String, f64)>;

/// Parameters as the run sets them: the scenario's, plus the defaults that make it start at
/// rest on the demand (start angles) and FPVC's 38 bar relief, unless the scenario sets them.
pub fn effective_parameters(s: &Scenario) -> (Parameters, Parameters) {
    let controller: Vec<(String, f64)> =
        std::iter::once(("mode".to_string(), s.mode.enumeration_value() as f64))
            .chain(s.controller.iter().map(|(k, v)| (k.clone(), *v)))
            .collect();
    let mut plant = s.plant.clone();
    for (joint, d) in s.demands.joints() {
        plant
            .entry(format!("{joint}.angle_start"))
            .or_insert_with(|| d.angle(0.0));
    }
    if s.mode == Mode::Fpvc {
        plant
            .entry("relief.cracking_pressure".into())
            .or_insert(FPVC_RELIEF_PA);
    }
    (controller, plant.into_iter().collect())
}

/// A controller + plant co-simulation that streams: it keeps only the values at the current
/// communication point, so a run of any length uses constant memory. [`run_scenario_with`]
/// records each point of one; the long-run checks (crate fmu-checks) summarise them.
///
/// [`CoSim::new`] validates the scenario, instantiates both FMUs, wires them, sets the
/// parameters, initialises them (module doc) and exchanges at t = 0 (steps 1-4); each
/// [`CoSim::step`] does step 6 and the exchange at the next point. After `new` and after each
/// `step`, the accessors give the values at [`CoSim::time`] that step 5 records.
/// Several `CoSim`s may live and be stepped in any order in one thread, or move between
/// threads: each owns its instances.
pub struct CoSim {
    ctrl: Side,
    plant: Side,
    wiring: Wiring,
    demands: [Demand; 2],
    /// The demands at the current point (shoulder, elbow), rad: what the controller was given.
    demand_now: [f64; 2],
    h: f64,
    /// The scenario's number of communication steps.
    n: usize,
    k: usize,
    /// Wall time inside fmi2DoStep so far (controller, plant), s.
    do_step_s: [f64; 2],
}

// A campaign moves runs between threads: a CoSim must stay Send (Instance is).
const _: fn() = || {
    fn send<T: Send>() {}
    send::<CoSim>();
};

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
        let name = &scenario.name;
        let mut ctrl = Side::new(
            &fmus.controller,
            "controller",
            &format!("{name}-controller"),
            debug_log,
        )?;
        let mut plant = Side::new(&fmus.plant, "plant", &format!("{name}-plant"), debug_log)?;
        let wiring = wire(scenario, &ctrl, &plant)?;

        // Extra recorded variables (locals, parameters...): Real only, read each step.
        for full in &scenario.record {
            match full.split_once('.') {
                Some(("controller", n)) => ctrl.add_extra(full, n)?,
                Some(("plant", n)) => plant.add_extra(full, n)?,
                _ => {
                    return Err(Error::Connection(format!(
                        "record `{full}`: write controller.<name> or plant.<name>"
                    )))
                }
            }
        }

        let (ctrl_params, plant_params) = effective_parameters(scenario);
        for (k, v) in &ctrl_params {
            ctrl.inst.set_by_name(k, *v)?;
        }
        for (k, v) in &plant_params {
            plant.inst.set_by_name(k, *v)?;
        }

        let n = scenario.steps();
        let stop = n as f64 * scenario.step;
        for s in [&mut ctrl, &mut plant] {
            s.inst.setup_experiment(0.0, Some(stop))?;
            s.inst.enter_initialization_mode()?;
        }
        let mut cs = CoSim {
            ctrl,
            plant,
            wiring,
            demands: [
                scenario.demands.shoulder.clone(),
                scenario.demands.elbow.clone(),
            ],
            demand_now: [0.0; 2],
            h: scenario.step,
            n,
            k: 0,
            do_step_s: [0.0; 2],
        };
        cs.initialise(&plant_params, scenario.mode)?;
        // Steps 2-4 at t = 0 (step 1: the plant's outputs were read on leaving initialisation).
        cs.exchange();
        cs.ctrl.write_inputs()?;
        cs.ctrl.read_outputs()?;
        cs.set_plant_inputs();
        cs.plant.write_inputs()?;
        Ok(cs)
    }

    // Initialisation, controller first where it can be: the plant starts at rest at its
    // start angles, so the controller is initialised with those as its measured angles, and
    // its commands at t = 0 reach the plant before the plant computes its initial state (the
    // motor at the commanded speed; in VPVC the supply at the predicted pressure unless the
    // scenario sets `supply.pressure_start`). Neither FMU then starts with a jerk.
    fn initialise(&mut self, plant_params: &Parameters, mode: Mode) -> Result<()> {
        let (ctrl, plant) = (&mut self.ctrl, &mut self.plant);
        let start_angle = |o: usize| -> Option<f64> {
            let key = format!(
                "{}.angle_start",
                plant.real_out_names[o].strip_suffix(".angle")?
            );
            plant_params
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| *v)
        };
        let starts: Option<Vec<f64>> = self
            .wiring
            .plant_to_controller
            .iter()
            .map(|&(o, _)| start_angle(o))
            .collect();
        let Some(starts) = starts else {
            // A wired plant output without a start parameter: the plant leaves first.
            plant.inst.exit_initialization_mode()?;
            plant.read_outputs()?;
            self.exchange();
            self.ctrl.write_inputs()?;
            return self.ctrl.inst.exit_initialization_mode();
        };
        for (&(_, i), q) in self.wiring.plant_to_controller.iter().zip(starts) {
            ctrl.in_vals[i] = q;
        }
        for &(i, j) in &self.wiring.demands {
            ctrl.in_vals[i] = self.demands[j].angle(0.0);
        }
        ctrl.write_inputs()?;
        ctrl.inst.exit_initialization_mode()?;
        ctrl.read_outputs()?;
        for &(o, i) in &self.wiring.controller_to_plant {
            plant.in_vals[i] = ctrl.real_out[o];
        }
        plant.write_inputs()?;
        let sets_supply = plant_params
            .iter()
            .any(|(k, _)| k == "supply.pressure_start");
        if mode == Mode::Vpvc && !sets_supply && plant.md().get("supply.pressure_start").is_some() {
            if let Some(k) = ctrl.output_index("supply_pressure_prediction") {
                plant
                    .inst
                    .set_by_name("supply.pressure_start", ctrl.real_out[k])?;
            }
        }
        plant.inst.exit_initialization_mode()?;
        plant.read_outputs()
    }

    /// Step 2's values: the controller's measured angles <- the plant's outputs, its angle
    /// demands <- the scenario's at the current point.
    #[inline]
    fn exchange(&mut self) {
        let t = self.time();
        for &(o, i) in &self.wiring.plant_to_controller {
            self.ctrl.in_vals[i] = self.plant.real_out[o];
        }
        for &(i, j) in &self.wiring.demands {
            let q = self.demands[j].angle(t);
            self.demand_now[j] = q;
            self.ctrl.in_vals[i] = q;
        }
    }

    /// Step 4's values: the plant's inputs <- the controller's outputs.
    #[inline]
    fn set_plant_inputs(&mut self) {
        for &(o, i) in &self.wiring.controller_to_plant {
            self.plant.in_vals[i] = self.ctrl.real_out[o];
        }
    }

    /// One communication step: fmi2DoStep on the controller then the plant from the current
    /// point over `h` (step 6), then steps 1-4 at the next point. Allocates nothing unless
    /// an FMU fails.
    pub fn step(&mut self) -> Result<()> {
        let t = self.time();
        let t0 = Instant::now();
        self.ctrl.inst.do_step(t, self.h)?;
        let t1 = Instant::now();
        self.plant.inst.do_step(t, self.h)?;
        let t2 = Instant::now();
        self.do_step_s[0] += (t1 - t0).as_secs_f64();
        self.do_step_s[1] += (t2 - t1).as_secs_f64();
        self.k += 1;
        self.plant.read_outputs()?; // 1
        self.exchange(); // 2
        self.ctrl.write_inputs()?;
        self.ctrl.read_outputs()?; // 3
        self.set_plant_inputs(); // 4
        self.plant.write_inputs()
    }

    /// The current communication point `k h`, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.h
    }

    /// Communication steps done so far (`k`).
    pub fn steps_done(&self) -> usize {
        self.k
    }

    /// The scenario's number of communication steps (its duration over `h`). Stepping past
    /// it runs past the stop time given to fmi2SetupExperiment, which an FMU may refuse.
    pub fn steps(&self) -> usize {
        self.n
    }

    /// The communication step `h`, s.
    pub fn step_size(&self) -> f64 {
        self.h
    }

    /// The demanded angle of joint `j` (0 shoulder, 1 elbow) at the current point, rad.
    pub fn demand(&self, j: usize) -> f64 {
        self.demand_now[j]
    }

    /// Every Real output of the controller at the current point, model-description order.
    pub fn controller_outputs(&self) -> &[f64] {
        &self.ctrl.real_out
    }

    /// Every Real output of the plant at the current point, model-description order.
    pub fn plant_outputs(&self) -> &[f64] {
        &self.plant.real_out
    }

    /// Names of [`CoSim::controller_outputs`], same order.
    pub fn controller_output_names(&self) -> &[String] {
        &self.ctrl.real_out_names
    }

    /// Names of [`CoSim::plant_outputs`], same order.
    pub fn plant_output_names(&self) -> &[String] {
        &self.plant.real_out_names
    }

    /// Index of a controller Real output in [`CoSim::controller_outputs`].
    pub fn controller_index(&self, name: &str) -> Option<usize> {
        self.ctrl.output_index(name)
    }

    /// Index of a plant Real output in [`CoSim::plant_outputs`].
    pub fn plant_index(&self, name: &str) -> Option<usize> {
        self.plant.output_index(name)
    }

    /// The recorded variables, with no data: `demand.<joint>.angle`, then the controller's
    /// outputs (Real, then Integer) and extras, then the plant's; the order of `values`.
    pub fn channels(&self) -> Vec<Channel> {
        ["shoulder", "elbow"]
            .iter()
            .map(|j| Channel {
                name: format!("demand.{j}.angle"),
                unit: "rad".into(),
                data: Vec::new(),
            })
            .chain(self.ctrl.channels())
            .chain(self.plant.channels())
            .collect()
    }

    /// Every recorded variable's value at the current point, in the order of `channels`.
    #[inline]
    pub fn values(&self) -> impl Iterator<Item = f64> + '_ {
        self.demand_now
            .iter()
            .copied()
            .chain(self.ctrl.values())
            .chain(self.plant.values())
    }

    /// Wall time spent inside fmi2DoStep so far: (controller, plant), s.
    pub fn do_step_seconds(&self) -> (f64, f64) {
        (self.do_step_s[0], self.do_step_s[1])
    }

    /// What both FMUs logged since the last call (controller's first).
    pub fn take_log(&self) -> Vec<String> {
        let mut log = self.ctrl.inst.take_log();
        log.extend(self.plant.inst.take_log());
        log
    }
}

/// Runs `scenario` with already loaded FMUs: a [`CoSim`], each communication point recorded.
pub fn run_scenario_with(scenario: &Scenario, fmus: &Fmus, opts: &RunOptions) -> Result<RunResult> {
    let mut cs = CoSim::with_debug_log(scenario, fmus, opts.fmu_debug_log)?;
    let n = cs.steps();

    // Recording, preallocated for every point: the loop does not allocate.
    let mut channels = cs.channels();
    for c in &mut channels {
        c.data.reserve_exact(n + 1);
    }
    let mut time = Vec::with_capacity(n + 1);

    const PROGRESS_EVERY: usize = 1000;
    let start = Instant::now();
    loop {
        time.push(cs.time()); // 5
        for (c, v) in channels.iter_mut().zip(cs.values()) {
            c.data.push(v);
        }
        if cs.steps_done() == n {
            break;
        }
        cs.step()?; // 6, then 1-4 at the next point
        if cs.steps_done() % PROGRESS_EVERY == 0 {
            if let Some(p) = &opts.progress {
                p.inc(PROGRESS_EVERY as u64);
            }
        }
    }
    let (controller_do_step_s, plant_do_step_s) = cs.do_step_seconds();
    let timing = StepTiming {
        steps: n,
        loop_s: start.elapsed().as_secs_f64(),
        controller_do_step_s,
        plant_do_step_s,
    };
    if let Some(p) = &opts.progress {
        p.inc((n % PROGRESS_EVERY) as u64);
    }

    let log = cs.take_log();
    let recording = Recording { time, channels };
    let metrics = metrics::run_metrics(scenario, &recording);
    Ok(RunResult {
        scenario: scenario.clone(),
        recording,
        metrics,
        timing,
        log,
    })
}
