//! A controller + plant co-simulation that streams: the same order of calls as the harness's
//! `cosim::run_scenario_with` (Gauss-Seidel, controller first, by-name wiring, the same
//! parameters and initialisation), but it keeps only the current values, so a run of any
//! length uses constant memory. The long-run checks need that; the harness records everything.
//!
//! At communication point `t_k` ([`ClosedLoop::new`] for k = 0, then each [`ClosedLoop::step`]):
//! read the plant's outputs, set the controller's inputs (measured angles, demands at `t_k`),
//! read the controller's outputs, set the plant's inputs. A step then calls fmi2DoStep on the
//! controller, then the plant, and exchanges again at `t_{k+1}`.

use harness::cosim::{effective_parameters, Fmus};
use harness::fmu::{Causality, Fmu, VarType};
use harness::instance::Instance;
use harness::scenario::{Demand, Scenario};
use harness::{Error, Result};
use std::sync::Arc;

/// One FMU instance with its Real outputs and inputs (in model-description order).
struct Side {
    inst: Instance,
    out_vrs: Vec<u32>,
    out_names: Vec<String>,
    out: Vec<f64>,
    in_vrs: Vec<u32>,
    in_names: Vec<String>,
    in_vals: Vec<f64>,
}

impl Side {
    fn new(fmu: &Arc<Fmu>, instance_name: &str) -> Result<Side> {
        let md = &fmu.description;
        let outs: Vec<_> = md
            .with_causality(Causality::Output)
            .filter(|v| v.var_type == VarType::Real)
            .collect();
        let ins: Vec<_> = md.with_causality(Causality::Input).collect();
        Ok(Side {
            inst: Instance::new(fmu, instance_name)?,
            out_vrs: outs.iter().map(|v| v.value_reference).collect(),
            out_names: outs.iter().map(|v| v.name.clone()).collect(),
            out: vec![0.0; outs.len()],
            in_vrs: ins.iter().map(|v| v.value_reference).collect(),
            in_names: ins.iter().map(|v| v.name.clone()).collect(),
            in_vals: ins.iter().map(|v| v.start.unwrap_or(0.0)).collect(),
        })
    }

    fn read(&mut self) -> Result<()> {
        self.inst.get_reals(&self.out_vrs, &mut self.out)
    }

    fn write(&mut self) -> Result<()> {
        self.inst.set_reals(&self.in_vrs, &self.in_vals)
    }

    fn output_index(&self, name: &str) -> Option<usize> {
        self.out_names.iter().position(|n| n == name)
    }
}

pub struct ClosedLoop {
    ctrl: Side,
    plant: Side,
    demands: [Demand; 2],
    /// (controller input index, joint 0 shoulder / 1 elbow)
    demand_inputs: Vec<(usize, usize)>,
    /// (plant output index, controller input index)
    plant_to_ctrl: Vec<(usize, usize)>,
    /// (controller output index, plant input index)
    ctrl_to_plant: Vec<(usize, usize)>,
    h: f64,
    k: u64,
}

impl ClosedLoop {
    /// Instantiates both FMUs, sets the scenario's parameters (as the harness does: mode,
    /// start angles on the demand, relief), initialises them and exchanges at t = 0.
    /// `tag` makes the instance names unique.
    pub fn new(s: &Scenario, fmus: &Fmus, tag: &str) -> Result<ClosedLoop> {
        s.validate().map_err(|reason| Error::Scenario {
            origin: s.name.clone(),
            reason,
        })?;
        let mut ctrl = Side::new(&fmus.controller, &format!("{}-{tag}-controller", s.name))?;
        let mut plant = Side::new(&fmus.plant, &format!("{}-{tag}-plant", s.name))?;

        let mut demand_inputs = Vec::new();
        let mut plant_to_ctrl = Vec::new();
        for (i, name) in ctrl.in_names.iter().enumerate() {
            if let Some(j) = ["shoulder.angle_demand", "elbow.angle_demand"]
                .iter()
                .position(|d| d == name)
            {
                demand_inputs.push((i, j));
            } else if let Some(o) = plant.output_index(name) {
                plant_to_ctrl.push((o, i));
            } else {
                return Err(Error::Connection(format!(
                    "controller.{name} has no source"
                )));
            }
        }
        let mut ctrl_to_plant = Vec::new();
        for (i, name) in plant.in_names.iter().enumerate() {
            let o = ctrl
                .output_index(name)
                .ok_or_else(|| Error::Connection(format!("plant.{name} has no source")))?;
            ctrl_to_plant.push((o, i));
        }

        let (cp, pp) = effective_parameters(s);
        for (k, v) in &cp {
            ctrl.inst.set_by_name(k, *v)?;
        }
        for (k, v) in &pp {
            plant.inst.set_by_name(k, *v)?;
        }
        let stop = s.steps() as f64 * s.step;
        for side in [&mut ctrl, &mut plant] {
            side.inst.setup_experiment(0.0, Some(stop))?;
            side.inst.enter_initialization_mode()?;
        }
        let mut cl = ClosedLoop {
            ctrl,
            plant,
            demands: [s.demands.shoulder.clone(), s.demands.elbow.clone()],
            demand_inputs,
            plant_to_ctrl,
            ctrl_to_plant,
            h: s.step,
            k: 0,
        };
        // The plant leaves initialisation first; the controller starts on its angles.
        cl.plant.inst.exit_initialization_mode()?;
        cl.plant.read()?;
        cl.set_controller_inputs();
        cl.ctrl.write()?;
        cl.ctrl.inst.exit_initialization_mode()?;
        cl.exchange()?;
        Ok(cl)
    }

    fn set_controller_inputs(&mut self) {
        let t = self.time();
        for &(o, i) in &self.plant_to_ctrl {
            self.ctrl.in_vals[i] = self.plant.out[o];
        }
        for &(i, j) in &self.demand_inputs {
            self.ctrl.in_vals[i] = self.demands[j].angle(t);
        }
    }

    /// Steps 1-4 at the current communication point.
    fn exchange(&mut self) -> Result<()> {
        self.plant.read()?;
        self.set_controller_inputs();
        self.ctrl.write()?;
        self.ctrl.read()?;
        for &(o, i) in &self.ctrl_to_plant {
            self.plant.in_vals[i] = self.ctrl.out[o];
        }
        self.plant.write()
    }

    /// fmi2DoStep on the controller then the plant over one communication step, then the
    /// exchange at the new communication point.
    pub fn step(&mut self) -> Result<()> {
        let t = self.time();
        self.ctrl.inst.do_step(t, self.h)?;
        self.plant.inst.do_step(t, self.h)?;
        self.k += 1;
        self.exchange()
    }

    /// The current communication point `k h`, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.h
    }

    pub fn steps_done(&self) -> u64 {
        self.k
    }

    /// The demanded angle of joint `j` (0 shoulder, 1 elbow) at the current point, rad.
    pub fn demand(&self, j: usize) -> f64 {
        self.demands[j].angle(self.time())
    }

    /// Index of a plant Real output, for [`ClosedLoop::plant_outputs`].
    pub fn plant_index(&self, name: &str) -> Option<usize> {
        self.plant.output_index(name)
    }

    /// Index of a controller Real output, for [`ClosedLoop::controller_outputs`].
    pub fn controller_index(&self, name: &str) -> Option<usize> {
        self.ctrl.output_index(name)
    }

    /// Every Real output of the plant at the current point, model-description order.
    pub fn plant_outputs(&self) -> &[f64] {
        &self.plant.out
    }

    pub fn controller_outputs(&self) -> &[f64] {
        &self.ctrl.out
    }

    pub fn plant_output_names(&self) -> &[String] {
        &self.plant.out_names
    }

    pub fn controller_output_names(&self) -> &[String] {
        &self.ctrl.out_names
    }
}
