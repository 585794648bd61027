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

use crate::error::{Error, Result};
use crate::fmu::{Causality, Fmu, VarType};
use crate::instance::Instance;
use crate::metrics::{self, RunMetrics};
use crate::scenario::{Mode, Scenario};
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
    real_out: Vec<f64>,
    int_out_vrs: Vec<u32>,
    int_out: Vec<i32>,
    extra_vrs: Vec<u32>,
    extra: Vec<f64>,
    in_vrs: Vec<u32>,
    in_vals: Vec<f64>,
}

impl Side {
    fn new(fmu: &Arc<Fmu>, label: &'static str, instance_name: &str) -> Result<Side> {
        let md = &fmu.description;
        let pick = |t: &[VarType]| -> Vec<u32> {
            md.with_causality(Causality::Output)
                .filter(|v| t.contains(&v.var_type))
                .map(|v| v.value_reference)
                .collect()
        };
        let real_out_vrs = pick(&[VarType::Real]);
        let int_out_vrs = pick(&[VarType::Integer, VarType::Enumeration]);
        let inputs: Vec<_> = md.with_causality(Causality::Input).collect();
        if let Some(v) = inputs.iter().find(|v| v.var_type != VarType::Real) {
            return Err(Error::Connection(format!(
                "{label} input {} is {:?}: the harness connects Real variables only",
                v.name, v.var_type
            )));
        }
        let in_vrs: Vec<u32> = inputs.iter().map(|v| v.value_reference).collect();
        Ok(Side {
            inst: Instance::new(fmu, instance_name)?,
            label,
            real_out: vec![0.0; real_out_vrs.len()],
            int_out: vec![0; int_out_vrs.len()],
            in_vals: inputs.iter().map(|v| v.start.unwrap_or(0.0)).collect(),
            real_out_vrs,
            int_out_vrs,
            extra_vrs: Vec::new(),
            extra: Vec::new(),
            in_vrs,
        })
    }

    fn md(&self) -> &crate::fmu::ModelDescription {
        &self.inst.fmu().description
    }

    fn output_index(&self, name: &str) -> Option<usize> {
        let vr = self
            .md()
            .get(name)
            .filter(|v| v.causality == Causality::Output && v.var_type == VarType::Real)?
            .value_reference;
        self.real_out_vrs.iter().position(|&r| r == vr)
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

    /// Channel names and units, in the order `record_into` pushes values.
    fn channels(&self) -> Vec<Channel> {
        let md = self.md();
        let by_vr = |vr: u32, want_output: bool| {
            md.variables
                .iter()
                .find(|v| {
                    v.value_reference == vr && (!want_output || v.causality == Causality::Output)
                })
                .expect("vr from this description")
        };
        let mut ch = Vec::new();
        for &vr in &self.real_out_vrs {
            let v = by_vr(vr, true);
            ch.push((v.name.clone(), v.unit.clone().unwrap_or_default()));
        }
        for &vr in &self.int_out_vrs {
            ch.push((by_vr(vr, true).name.clone(), String::new()));
        }
        ch.into_iter()
            .map(|(n, unit)| Channel {
                name: format!("{}.{n}", self.label),
                unit,
                data: Vec::new(),
            })
            .collect()
    }

    fn record_into(&self, channels: &mut [Channel]) {
        let vals = self
            .real_out
            .iter()
            .copied()
            .chain(self.int_out.iter().map(|&i| i as f64))
            .chain(self.extra.iter().copied());
        for (c, v) in channels.iter_mut().zip(vals) {
            c.data.push(v);
        }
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

/// Runs `scenario` with already loaded FMUs.
pub fn run_scenario_with(scenario: &Scenario, fmus: &Fmus, opts: &RunOptions) -> Result<RunResult> {
    scenario.validate().map_err(|reason| Error::Scenario {
        origin: scenario.name.clone(),
        reason,
    })?;
    let mut ctrl = Side::new(
        &fmus.controller,
        "controller",
        &format!("{}-controller", scenario.name),
    )?;
    let mut plant = Side::new(&fmus.plant, "plant", &format!("{}-plant", scenario.name))?;
    let wiring = wire(scenario, &ctrl, &plant)?;

    // Extra recorded variables (locals, parameters...): Real only, read each step.
    let mut extra_channels: [Vec<Channel>; 2] = [Vec::new(), Vec::new()];
    for name in &scenario.record {
        let (side, k, n) = match name.split_once('.') {
            Some(("controller", n)) => (&mut ctrl, 0, n),
            Some(("plant", n)) => (&mut plant, 1, n),
            _ => {
                return Err(Error::Connection(format!(
                    "record `{name}`: write controller.<name> or plant.<name>"
                )))
            }
        };
        let v = side.md().variable(n)?.clone();
        if v.var_type != VarType::Real {
            return Err(Error::BadVariableUse { fmu: side.inst.fmu().name().into(), name: n.into(), problem: "is not Real: only Real extras can be recorded (Integer outputs are recorded anyway)".into() });
        }
        if v.causality == Causality::Output {
            continue; // recorded already
        }
        side.extra_vrs.push(v.value_reference);
        side.extra.push(0.0);
        extra_channels[k].push(Channel {
            name: name.clone(),
            unit: v.unit.unwrap_or_default(),
            data: Vec::new(),
        });
    }

    let (ctrl_params, plant_params) = effective_parameters(scenario);
    for (k, v) in &ctrl_params {
        ctrl.inst.set_by_name(k, *v)?;
    }
    for (k, v) in &plant_params {
        plant.inst.set_by_name(k, *v)?;
    }

    let h = scenario.step;
    let n = scenario.steps();
    let stop = n as f64 * h;
    for s in [&mut ctrl, &mut plant] {
        s.inst.setup_experiment(0.0, Some(stop))?;
        s.inst.enter_initialization_mode()?;
    }
    let demands = [&scenario.demands.shoulder, &scenario.demands.elbow];
    let set_controller_inputs = |ctrl: &mut Side, plant: &Side, t: f64| {
        for &(o, i) in &wiring.plant_to_controller {
            ctrl.in_vals[i] = plant.real_out[o];
        }
        for &(i, j) in &wiring.demands {
            ctrl.in_vals[i] = demands[j].angle(t);
        }
    };

    // Initialisation, controller first where it can be: the plant starts at rest at its
    // start angles, so the controller is initialised with those as its measured angles, and
    // its commands at t = 0 reach the plant before the plant computes its initial state (the
    // motor at the commanded speed; in VPVC the supply at the predicted pressure unless the
    // scenario sets `supply.pressure_start`). Neither FMU then starts with a jerk.
    let start_angle = |o: usize| -> Option<f64> {
        let vr = plant.real_out_vrs[o];
        let name = &plant
            .md()
            .variables
            .iter()
            .find(|v| v.value_reference == vr)?
            .name;
        let key = format!("{}.angle_start", name.strip_suffix(".angle")?);
        plant_params
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, v)| *v)
    };
    let starts: Option<Vec<f64>> = wiring
        .plant_to_controller
        .iter()
        .map(|&(o, _)| start_angle(o))
        .collect();
    if let Some(starts) = starts {
        for (&(_, i), q) in wiring.plant_to_controller.iter().zip(starts) {
            ctrl.in_vals[i] = q;
        }
        for &(i, j) in &wiring.demands {
            ctrl.in_vals[i] = demands[j].angle(0.0);
        }
        ctrl.write_inputs()?;
        ctrl.inst.exit_initialization_mode()?;
        ctrl.read_outputs()?;
        for &(o, i) in &wiring.controller_to_plant {
            plant.in_vals[i] = ctrl.real_out[o];
        }
        plant.write_inputs()?;
        let sets_supply = plant_params
            .iter()
            .any(|(k, _)| k == "supply.pressure_start");
        if scenario.mode == Mode::Vpvc
            && !sets_supply
            && plant.md().get("supply.pressure_start").is_some()
        {
            let predicted = ctrl
                .md()
                .get("supply_pressure_prediction")
                .map(|v| v.value_reference);
            if let Some(k) =
                predicted.and_then(|vr| ctrl.real_out_vrs.iter().position(|&r| r == vr))
            {
                plant
                    .inst
                    .set_by_name("supply.pressure_start", ctrl.real_out[k])?;
            }
        }
        plant.inst.exit_initialization_mode()?;
        plant.read_outputs()?;
    } else {
        plant.inst.exit_initialization_mode()?;
        plant.read_outputs()?;
        set_controller_inputs(&mut ctrl, &plant, 0.0);
        ctrl.write_inputs()?;
        ctrl.inst.exit_initialization_mode()?;
    }

    // Recording, preallocated for every point.
    let mut channels: Vec<Channel> = ["shoulder", "elbow"]
        .iter()
        .map(|j| Channel {
            name: format!("demand.{j}.angle"),
            unit: "rad".into(),
            data: Vec::with_capacity(n + 1),
        })
        .collect();
    let c0 = channels.len();
    channels.extend(ctrl.channels());
    channels.extend(std::mem::take(&mut extra_channels[0]));
    let p0 = channels.len();
    channels.extend(plant.channels());
    channels.extend(std::mem::take(&mut extra_channels[1]));
    for c in &mut channels {
        c.data.reserve_exact(n + 1);
    }
    let mut time = Vec::with_capacity(n + 1);

    let mut timing = StepTiming {
        steps: n,
        ..Default::default()
    };
    let start = Instant::now();
    const PROGRESS_EVERY: usize = 1000;
    for k in 0..=n {
        let t = k as f64 * h;
        if k > 0 {
            plant.read_outputs()?; // 1
        }
        set_controller_inputs(&mut ctrl, &plant, t); // 2
        ctrl.write_inputs()?;
        ctrl.read_outputs()?; // 3
        for &(o, i) in &wiring.controller_to_plant {
            plant.in_vals[i] = ctrl.real_out[o];
        }
        plant.write_inputs()?; // 4

        time.push(t); // 5
        for (c, j) in channels[..c0].iter_mut().zip(0..) {
            c.data.push(ctrl.in_vals[wiring.demands[j].0]);
        }
        ctrl.record_into(&mut channels[c0..p0]);
        plant.record_into(&mut channels[p0..]);

        if k == n {
            break;
        }
        let t0 = Instant::now(); // 6
        ctrl.inst.do_step(t, h)?;
        let t1 = Instant::now();
        plant.inst.do_step(t, h)?;
        let t2 = Instant::now();
        timing.controller_do_step_s += (t1 - t0).as_secs_f64();
        timing.plant_do_step_s += (t2 - t1).as_secs_f64();
        if (k + 1) % PROGRESS_EVERY == 0 {
            if let Some(p) = &opts.progress {
                p.inc(PROGRESS_EVERY as u64);
            }
        }
    }
    timing.loop_s = start.elapsed().as_secs_f64();
    if let Some(p) = &opts.progress {
        p.inc((n % PROGRESS_EVERY) as u64);
    }

    let mut log = ctrl.inst.take_log();
    log.extend(plant.inst.take_log());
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
