//! The generic master: N FMI 2.0 CS components, Gauss-Seidel in dependency order (module doc
//! of [`super`]). [`SystemSetup`] names everything by component index and variable name;
//! [`System`] is the streaming loop over it. The controller + plant pair is a 2-component
//! system ([`super::CoSim`]), an SSP another ([`crate::ssp`]).

use super::clock;
use super::order::{self, Order};
use super::run::Histogram;
use super::side::Side;
use super::{Law, Parameters, TimeFunction};
use crate::error::{Error, Result};
use crate::fmu::{Causality, Fmu};
use std::sync::Arc;

// The accessors of the current point and of what the run measured.
mod access;

/// A variable of one component: (component index, variable name).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Var {
    pub component: usize,
    pub name: String,
}

impl Var {
    pub fn new(component: usize, name: impl Into<String>) -> Var {
        Var {
            component,
            name: name.into(),
        }
    }
}

/// One component: its name (prefix of its channels and of its instance's name), its FMU and
/// the parameters set before initialisation, in this order.
#[derive(Debug, Clone)]
pub struct ComponentSetup {
    pub name: String,
    pub fmu: Arc<Fmu>,
    pub parameters: Parameters,
}

/// A function of time feeding inputs (the system's demands), recorded as `channel`.
#[derive(Debug, Clone)]
pub struct SystemSignal {
    pub feeds: Vec<Var>,
    pub channel: String,
    pub unit: String,
    pub value: Arc<dyn TimeFunction>,
    /// With [`SystemSetup::signal_derivatives`], its inputs get its first derivative too.
    pub derivative: bool,
}

/// An output of a [`SystemElement`]: its channel and the inputs it drives.
#[derive(Debug, Clone)]
pub struct SystemPort {
    pub channel: String,
    pub unit: String,
    pub feeds: Vec<Var>,
}

/// A static law of the master's own (a wall): outputs from component outputs and time,
/// evaluated at each point from the outputs read at its start (those that depend on states
/// only), before any input is set.
#[derive(Debug, Clone)]
pub struct SystemElement {
    pub reads: Vec<Var>,
    pub outputs: Vec<SystemPort>,
    pub law: Arc<dyn Law>,
}

/// Everything a run of a system needs, spelled out.
#[derive(Debug, Clone)]
pub struct SystemSetup {
    /// Names the instances (`<name>-<component>`) and errors.
    pub name: String,
    pub step: f64,
    pub steps: usize,
    /// In the order they are listed; [`System::order`] is the order they are stepped in.
    pub components: Vec<ComponentSetup>,
    /// (output, input).
    pub connections: Vec<(Var, Var)>,
    pub signals: Vec<SystemSignal>,
    pub signal_derivatives: bool,
    pub elements: Vec<SystemElement>,
    /// Inputs that may have no source (and need not exist): they keep their start value.
    pub held_inputs: Vec<Var>,
    /// Every input without a source keeps its start value (SSP semantics); else such an
    /// input is an error.
    pub hold_unconnected: bool,
    /// Real outputs not recorded (absent ones ignored); extra variables recorded.
    pub unrecorded: Vec<Var>,
    pub record: Vec<Var>,
    /// Outputs' values at t = 0 known before their component's initialisation.
    pub output_starts: Vec<(Var, f64)>,
    /// (parameter, output): set from the output at t = 0 before the parameter's component
    /// leaves initialisation, when the output's component has left it first and both exist.
    pub initial_links: Vec<(Var, Var)>,
    /// Read a component's outputs again after its inputs are set at each point when it has
    /// direct feedthrough, so that the recorded outputs follow the inputs of the same point.
    /// Off, only the outputs a later component reads are read again (the pair's recording).
    pub settle_outputs: bool,
}

/// Where a source's value comes from: (component, Real output index), signal or port.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Source {
    Output(usize, usize),
    Signal(usize),
    Port(usize),
}

/// The streaming loop over a [`SystemSetup`]: the values at the current point only.
pub struct System {
    pub(super) sides: Vec<Side>,
    order: Order,
    /// Per component: (input index, source).
    feeds: Vec<Vec<(usize, Source)>>,
    signals: Vec<Arc<dyn TimeFunction>>,
    signal_now: Vec<f64>,
    signal_channels: Vec<(String, String)>,
    laws: Vec<Arc<dyn Law>>,
    law_in: Vec<Vec<f64>>,
    /// Per element: the (component, Real output index) it reads.
    law_reads: Vec<Vec<(usize, usize)>>,
    law_ports: Vec<std::ops::Range<usize>>,
    port_now: Vec<f64>,
    port_channels: Vec<(String, String)>,
    /// Per component: derivative value references, orders, their signals and values.
    deriv_vrs: Vec<Vec<u32>>,
    deriv_orders: Vec<Vec<i32>>,
    deriv_signals: Vec<Vec<usize>>,
    deriv_now: Vec<Vec<f64>>,
    h: f64,
    n: usize,
    k: usize,
    do_step_s: Vec<f64>,
    /// Per component: the distribution of one fmi2DoStep's wall time.
    do_step_times: Vec<Histogram>,
    /// The clock before the first doStep of a step and after each (in stepping order).
    stamps: Vec<u64>,
    /// Points recorded: every `record_every`-th and the last; at the others only the
    /// outputs something reads are read ([`System::set_record_every`]).
    record_every: usize,
    /// `k % record_every`, kept by counting (the loop asks at every point; a division
    /// each time costs more than the question).
    record_phase: usize,
    /// Per component, `feeds` split by kind: the exchange copies without a match per input.
    gather: Vec<Gather>,
    /// Time the get/set calls too ([`System::set_time_exchange`]): per component, s.
    time_exchange: bool,
    exchange_s: Vec<f64>,
    /// The get/set calls so timed (each added two clock readings to the loop).
    exchange_calls: usize,
}

/// A component's inputs by the kind of their source: (input, component, output),
/// (input, signal), (input, port).
#[derive(Debug, Clone, Default)]
struct Gather {
    outputs: Vec<(usize, usize, usize)>,
    signals: Vec<(usize, usize)>,
    ports: Vec<(usize, usize)>,
}

impl Gather {
    fn of(feeds: &[(usize, Source)]) -> Gather {
        let mut g = Gather::default();
        for &(i, src) in feeds {
            match src {
                Source::Output(d, o) => g.outputs.push((i, d, o)),
                Source::Signal(j) => g.signals.push((i, j)),
                Source::Port(p) => g.ports.push((i, p)),
            }
        }
        g
    }
}

/// Runs `f`, adding its wall time to `acc` and one to `calls` when `on`.
#[inline]
fn timed<R>(on: bool, acc: &mut f64, calls: &mut usize, f: impl FnOnce() -> R) -> R {
    if !on {
        return f();
    }
    let t0 = clock::now_ns();
    let r = f();
    *acc += clock::seconds(t0, clock::now_ns());
    *calls += 1;
    r
}

const _: fn() = || {
    fn send<T: Send>() {}
    send::<System>();
};

fn full(sides: &[Side], v: &Var) -> String {
    sides[v.component].channel(&v.name)
}

impl System {
    pub fn new(setup: &SystemSetup, debug_log: bool) -> Result<System> {
        let name = &setup.name;
        let mut sides = setup
            .components
            .iter()
            .map(|c| Side::new(&c.fmu, &c.name, &format!("{name}-{}", c.name), debug_log))
            .collect::<Result<Vec<_>>>()?;
        let count = sides.len();
        let check = |v: &Var| -> Result<()> {
            if v.component < count {
                Ok(())
            } else {
                Err(Error::Connection(format!(
                    "{}: no component {} in {name}",
                    v.name, v.component
                )))
            }
        };
        let mut feeds: Vec<Vec<(usize, Source)>> = vec![Vec::new(); sides.len()];
        let mut done: Vec<Vec<bool>> = sides.iter().map(|s| vec![false; s.in_vrs.len()]).collect();
        // Claims input `to` for `source`; every input has one source at most.
        let mut claim = |sides: &[Side], to: &Var, source: Source| -> Result<()> {
            check(to)?;
            let side = &sides[to.component];
            let i =
                side.input_index(&to.name)
                    .ok_or_else(|| match side.md().variable(&to.name) {
                        Err(e) => e,
                        Ok(v) if v.causality == Causality::Input => Error::Connection(format!(
                            "{} is {:?}: the harness connects Real variables only",
                            full(sides, to),
                            v.var_type
                        )),
                        Ok(v) => Error::Connection(format!(
                            "{} is not an input (its causality is {:?})",
                            full(sides, to),
                            v.causality
                        )),
                    })?;
            if std::mem::replace(&mut done[to.component][i], true) {
                return Err(Error::Connection(format!(
                    "{} is driven twice",
                    full(sides, to)
                )));
            }
            feeds[to.component].push((i, source));
            Ok(())
        };
        for (j, s) in setup.signals.iter().enumerate() {
            for to in &s.feeds {
                claim(&sides, to, Source::Signal(j))?;
            }
        }
        let output = |sides: &[Side], v: &Var| -> Result<usize> {
            check(v)?;
            let side = &sides[v.component];
            let var = side.md().variable(&v.name)?;
            side.output_index(&v.name).ok_or_else(|| {
                Error::Connection(format!(
                    "{} is not a Real output (it is a {:?} {:?})",
                    full(sides, v),
                    var.causality,
                    var.var_type
                ))
            })
        };
        let mut law_reads = Vec::new();
        let mut port = 0;
        for e in &setup.elements {
            for p in &e.outputs {
                for to in &p.feeds {
                    claim(&sides, to, Source::Port(port))?;
                }
                port += 1;
            }
            law_reads.push(
                e.reads
                    .iter()
                    .map(|v| Ok((v.component, output(&sides, v)?)))
                    .collect::<Result<Vec<_>>>()?,
            );
        }
        for (from, to) in &setup.connections {
            let o = output(&sides, from)?;
            check(to)?;
            let fu = sides[from.component]
                .md()
                .variable(&from.name)?
                .unit
                .clone();
            let tu = sides[to.component].md().variable(&to.name)?.unit.clone();
            if let (Some(a), Some(b)) = (&fu, &tu) {
                if a != b {
                    return Err(Error::Connection(format!(
                        "{} [{a}] -> {} [{b}]: units differ",
                        full(&sides, from),
                        full(&sides, to)
                    )));
                }
            }
            claim(&sides, to, Source::Output(from.component, o))?;
        }
        for v in &setup.held_inputs {
            if let Some(i) = sides.get(v.component).and_then(|s| s.input_index(&v.name)) {
                done[v.component][i] = true;
            }
        }
        if !setup.hold_unconnected {
            let missing: Vec<String> = sides
                .iter()
                .zip(&done)
                .flat_map(|(s, d)| {
                    s.input_names()
                        .into_iter()
                        .zip(d)
                        .filter(|(_, d)| !**d)
                        .map(|(n, _)| s.channel(&n))
                        .collect::<Vec<_>>()
                })
                .collect();
            if !missing.is_empty() {
                return Err(Error::Connection(format!(
                    "inputs with no source (no output of the same name on the other FMU, no connection): {}",
                    missing.join(", ")
                )));
            }
        }
        let starts: Vec<Vec<bool>> = sides
            .iter()
            .enumerate()
            .map(|(c, s)| {
                s.real_out_names
                    .iter()
                    .map(|o| {
                        setup
                            .output_starts
                            .iter()
                            .any(|(v, _)| v.component == c && &v.name == o)
                    })
                    .collect()
            })
            .collect();
        let order = order::order(&sides, &feeds, &law_reads, &starts, setup.settle_outputs)?;

        for v in &setup.unrecorded {
            check(v)?;
            sides[v.component].skip_recording(&v.name);
        }
        for v in &setup.record {
            check(v)?;
            let f = full(&sides, v);
            sides[v.component].add_extra(&f, &v.name)?;
        }
        for (side, c) in sides.iter_mut().zip(&setup.components) {
            for (k, v) in &c.parameters {
                side.inst.set_by_name(k, *v)?;
            }
        }
        let n = setup.steps;
        let stop = n as f64 * setup.step;
        for s in &mut sides {
            s.inst.setup_experiment(0.0, Some(stop))?;
            s.inst.enter_initialization_mode()?;
        }
        let mut sys = System {
            order,
            gather: feeds.iter().map(|f| Gather::of(f)).collect(),
            feeds,
            signals: setup.signals.iter().map(|s| s.value.clone()).collect(),
            signal_now: vec![0.0; setup.signals.len()],
            signal_channels: setup
                .signals
                .iter()
                .map(|s| (s.channel.clone(), s.unit.clone()))
                .collect(),
            laws: setup.elements.iter().map(|e| e.law.clone()).collect(),
            law_in: setup
                .elements
                .iter()
                .map(|e| vec![0.0; e.reads.len()])
                .collect(),
            law_reads,
            law_ports: setup
                .elements
                .iter()
                .scan(0, |start, e| {
                    let r = *start..*start + e.outputs.len();
                    *start = r.end;
                    Some(r)
                })
                .collect(),
            port_now: vec![0.0; port],
            port_channels: setup
                .elements
                .iter()
                .flat_map(|e| &e.outputs)
                .map(|p| (p.channel.clone(), p.unit.clone()))
                .collect(),
            deriv_vrs: vec![Vec::new(); count],
            deriv_orders: vec![Vec::new(); count],
            deriv_signals: vec![Vec::new(); count],
            deriv_now: vec![Vec::new(); count],
            h: setup.step,
            n,
            k: 0,
            do_step_s: vec![0.0; count],
            do_step_times: vec![Histogram::default(); count],
            stamps: vec![0; count + 1],
            record_every: 1,
            record_phase: 0,
            time_exchange: false,
            exchange_s: vec![0.0; count],
            exchange_calls: 0,
            sides,
        };
        if setup.signal_derivatives {
            for c in 0..count {
                for &(i, src) in &sys.feeds[c] {
                    if let Source::Signal(j) = src {
                        if setup.signals[j].derivative {
                            sys.deriv_signals[c].push(j);
                            sys.deriv_vrs[c].push(sys.sides[c].in_vrs[i]);
                            sys.deriv_orders[c].push(1);
                            sys.deriv_now[c].push(0.0);
                        }
                    }
                }
            }
        }
        // The outputs read at every point: the sources of inputs, and the elements' reads.
        let linked: Vec<(usize, usize)> = sys
            .feeds
            .iter()
            .flatten()
            .filter_map(|&(_, src)| match src {
                Source::Output(d, o) => Some((d, o)),
                _ => None,
            })
            .chain(sys.law_reads.iter().flatten().copied())
            .collect();
        for (d, o) in linked {
            sys.sides[d].link_output(o);
        }
        sys.initialise(setup)?;
        // The exchange at t = 0: every output was read on leaving initialisation.
        sys.evaluate_sources();
        sys.settle()?;
        Ok(sys)
    }

    // Initialisation in the order of `Order::init`: a component leaves initialisation given
    // what is known of its sources by then (the outputs of those that left before it, the
    // start values of `output_starts`, the signals at t = 0, the elements whose reads are
    // known); an input whose source is not known yet keeps its start value.
    fn initialise(&mut self, setup: &SystemSetup) -> Result<()> {
        let count = self.sides.len();
        let mut known: Vec<Vec<bool>> = self
            .sides
            .iter()
            .map(|s| vec![false; s.real_out.len()])
            .collect();
        for (v, x) in &setup.output_starts {
            if let Some(o) = self
                .sides
                .get(v.component)
                .and_then(|s| s.output_index(&v.name))
            {
                self.sides[v.component].real_out[o] = *x;
                known[v.component][o] = true;
            }
        }
        for (j, f) in self.signals.iter().enumerate() {
            self.signal_now[j] = f.value(0.0);
        }
        let mut port_known = vec![false; self.port_now.len()];
        let mut initialised = vec![false; count];
        for &c in &self.order.init.clone() {
            for (e, law) in self.laws.iter().enumerate() {
                let reads = &self.law_reads[e];
                if reads.iter().all(|&(d, o)| known[d][o]) {
                    let x = &mut self.law_in[e];
                    for (v, &(d, o)) in x.iter_mut().zip(reads) {
                        *v = self.sides[d].real_out[o];
                    }
                    let r = self.law_ports[e].clone();
                    law.eval(0.0, x, &mut self.port_now[r.clone()]);
                    port_known[r].fill(true);
                }
            }
            for &(i, src) in &self.feeds[c] {
                let value = match src {
                    Source::Signal(j) => Some(self.signal_now[j]),
                    Source::Port(p) => port_known[p].then(|| self.port_now[p]),
                    Source::Output(d, o) => known[d][o].then(|| self.sides[d].real_out[o]),
                };
                if let Some(x) = value {
                    self.sides[c].in_vals[i] = x;
                }
            }
            self.sides[c].write_inputs()?;
            for (param, out) in &setup.initial_links {
                if param.component != c
                    || out.component >= count
                    || !initialised[out.component]
                    || self.sides[c].md().get(&param.name).is_none()
                {
                    continue;
                }
                if let Some(o) = self.sides[out.component].output_index(&out.name) {
                    let x = self.sides[out.component].real_out[o];
                    self.sides[c].inst.set_by_name(&param.name, x)?;
                }
            }
            self.sides[c].inst.exit_initialization_mode()?;
            self.sides[c].read_outputs()?;
            known[c].fill(true);
            initialised[c] = true;
        }
        Ok(())
    }

    /// The signals and the elements at the current point (from the outputs read so far).
    #[inline]
    fn evaluate_sources(&mut self) {
        let t = self.time();
        for (j, f) in self.signals.iter().enumerate() {
            self.signal_now[j] = f.value(t);
        }
        for (e, law) in self.laws.iter().enumerate() {
            let x = &mut self.law_in[e];
            for (v, &(d, o)) in x.iter_mut().zip(&self.law_reads[e]) {
                *v = self.sides[d].real_out[o];
            }
            law.eval(t, x, &mut self.port_now[self.law_ports[e].clone()]);
        }
    }

    /// Gauss-Seidel at the current point: each component in order gets its inputs from its
    /// sources' current values, then (if `Order::reread`) its outputs are read again.
    #[inline]
    fn settle(&mut self) -> Result<()> {
        let t = self.time();
        let full = self.recorded_point();
        for k in 0..self.order.step.len() {
            let c = self.order.step[k];
            let g = &self.gather[c];
            for &(i, d, o) in &g.outputs {
                let x = self.sides[d].real_out[o];
                self.sides[c].in_vals[i] = x;
            }
            let in_vals = &mut self.sides[c].in_vals;
            for &(i, j) in &g.signals {
                in_vals[i] = self.signal_now[j];
            }
            for &(i, p) in &g.ports {
                in_vals[i] = self.port_now[p];
            }
            let side = &mut self.sides[c];
            timed(
                self.time_exchange,
                &mut self.exchange_s[c],
                &mut self.exchange_calls,
                || side.write_inputs(),
            )?;
            if !self.deriv_vrs[c].is_empty() {
                for (d, &j) in self.deriv_now[c].iter_mut().zip(&self.deriv_signals[c]) {
                    *d = self.signals[j].rate(t);
                }
                let side = &mut self.sides[c];
                let (vrs, orders, now) = (
                    &self.deriv_vrs[c],
                    &self.deriv_orders[c],
                    &self.deriv_now[c],
                );
                timed(
                    self.time_exchange,
                    &mut self.exchange_s[c],
                    &mut self.exchange_calls,
                    || side.inst.set_real_input_derivatives(vrs, orders, now),
                )?;
            }
            if self.order.reread[c] {
                self.read_side(c, full)?;
            }
        }
        Ok(())
    }

    /// Reads component `c`'s outputs: all of them at a recorded point (`full`), else only
    /// those another component takes.
    fn read_side(&mut self, c: usize, full: bool) -> Result<()> {
        let side = &mut self.sides[c];
        timed(
            self.time_exchange,
            &mut self.exchange_s[c],
            &mut self.exchange_calls,
            || {
                if full {
                    side.read_outputs()
                } else {
                    side.read_linked()
                }
            },
        )
    }

    /// One communication step: fmi2DoStep on each component in order, the outputs read at
    /// the new point's start (`Order::early`), then its exchange. Allocates nothing unless
    /// an FMU fails.
    pub fn step(&mut self) -> Result<()> {
        let t = self.time();
        // One clock reading between two doSteps ends the first's interval and starts the
        // second's (what lies between is a few instructions): N + 1 readings for N FMUs.
        // The bookkeeping waits until every doStep is done, so that none of it is timed.
        let count = self.order.step.len();
        self.stamps[0] = clock::now_ns();
        for k in 0..count {
            self.sides[self.order.step[k]].inst.do_step(t, self.h)?;
            self.stamps[k + 1] = clock::now_ns();
        }
        for k in 0..count {
            let c = self.order.step[k];
            let dt = clock::seconds(self.stamps[k], self.stamps[k + 1]);
            self.do_step_s[c] += dt;
            self.do_step_times[c].add(dt);
        }
        self.k += 1;
        self.record_phase += 1;
        if self.record_phase == self.record_every {
            self.record_phase = 0;
        }
        let full = self.recorded_point();
        for k in 0..self.order.step.len() {
            let c = self.order.step[k];
            if self.order.early[c] {
                self.read_side(c, full)?;
            }
        }
        self.evaluate_sources();
        self.settle()
    }
}
