//! The cost of 1 ms of closed loop: `ArmSystem::do_step` (at a 1 ms and at a 10 ms
//! communication step) beside the pair it composes, a controller step and a plant step through
//! the Rust models with the harness's exchange between them. No FMI layer in either: what
//! differs is only where the loop runs. A VPVC Table-2 test-3 sine (shoulder -60..0 deg at
//! 0.5 Hz, elbow 70..130 deg at 0.6 Hz), 1 s from rest on the demand, the arm moving.

use controller::{Controller, Mode};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use fmi_export::CoSimModel;
use model_description::{Kind, Variable};
use plant::Plant;
use std::f64::consts::PI;
use std::hint::black_box;
use system::ArmSystem;

const TS: f64 = 1e-3;
const STEPS: usize = 1000;

/// Each joint's demand at `t` and its first derivative, rad and rad/s.
fn demand_and_rate(t: f64) -> [(f64, f64); 2] {
    let sine = |lo: f64, hi: f64, f: f64| {
        let (mid, amp, w) = (0.5 * (lo + hi), 0.5 * (hi - lo), 2.0 * PI * f);
        (
            (mid - amp * (w * t).cos()).to_radians(),
            (amp * w * (w * t).sin()).to_radians(),
        )
    };
    [sine(-60.0, 0.0, 0.5), sine(70.0, 130.0, 0.6)]
}

fn demand(t: f64) -> [f64; 2] {
    demand_and_rate(t).map(|(u, _)| u)
}

type Access<M> = (fn(&M) -> f64, Option<fn(&mut M, f64)>);

fn real<M: CoSimModel>(name: &str) -> Access<M> {
    let v: &Variable<M> = M::variables().iter().find(|v| v.name == name).unwrap();
    match &v.kind {
        Kind::Real(r) => (r.get, r.set),
        _ => panic!("{name} is not Real"),
    }
}

fn set<M: CoSimModel>(m: &mut M, name: &str, x: f64) {
    (real::<M>(name).1.unwrap())(m, x)
}

/// The system at rest on the demand at t = 0, initialised.
fn system() -> ArmSystem {
    let mut s = ArmSystem::new();
    s.controller.params.mode = Mode::Vpvc;
    let [q1, q2] = demand(0.0);
    for (name, x) in [
        ("plant.shoulder.angle_start", q1),
        ("plant.elbow.angle_start", q2),
        ("shoulder.angle_demand", q1),
        ("elbow.angle_demand", q2),
    ] {
        set(&mut s, name, x);
    }
    s.setup_experiment(0.0, None);
    s.exit_initialization(0.0).unwrap();
    s
}

/// `n` steps of the system at communication step `h`, the demand set at each point; its first
/// derivative too for steps of several sample periods (held, the demand filter would see a
/// staircase and the plant integrate its spikes: another run, not the same one cheaper).
fn run_system(mut s: ArmSystem, h: f64, n: usize) -> ArmSystem {
    let set =
        ["shoulder.angle_demand", "elbow.angle_demand"].map(|n| real::<ArmSystem>(n).1.unwrap());
    for k in 0..n {
        let t = k as f64 * h;
        for (j, (u, du)) in demand_and_rate(t).into_iter().enumerate() {
            set[j](&mut s, u);
            if h > TS {
                s.set_input_derivative(j, 1, du).unwrap();
            }
        }
        s.calculate_values(t);
        s.do_step(t, h).unwrap();
    }
    s
}

/// The pair, as the system composes it (and as the harness wires the two FMUs).
#[derive(Clone)]
struct Pair {
    c: Controller,
    p: Plant,
}

fn pair() -> Pair {
    let [q1, q2] = demand(0.0);
    let mut c = Controller::new();
    c.params.mode = Mode::Vpvc;
    let mut p = Plant::new();
    p.params.angle_start = [q1, q2];
    for (i, x) in [q1, q2, q1, q2].into_iter().enumerate() {
        c.set_input(i, x);
    }
    c.exit_initialization(0.0).unwrap();
    c.calculate_values(0.0);
    p.inputs.valve_command = c.outputs.valve_command;
    p.inputs.speed_command = c.outputs.motor_speed_command;
    p.params.supply_pressure_start = c.outputs.supply_pressure_prediction;
    p.exit_initialization(0.0).unwrap();
    p.calculate_values(0.0);
    Pair { c, p }
}

fn run_pair(mut m: Pair, n: usize) -> Pair {
    let angles = [
        real::<Plant>("shoulder.angle").0,
        real::<Plant>("elbow.angle").0,
    ];
    for k in 0..n {
        let t = k as f64 * TS;
        let [q1, q2] = demand(t);
        m.c.set_input(0, q1);
        m.c.set_input(1, q2);
        m.c.set_input(2, angles[0](&m.p));
        m.c.set_input(3, angles[1](&m.p));
        m.c.calculate_values(t);
        m.p.inputs.valve_command = m.c.outputs.valve_command;
        m.p.inputs.speed_command = m.c.outputs.motor_speed_command;
        m.p.calculate_values(t);
        // nothing set since calculate_values: the step takes its evaluation, as the export
        // layer's step does (and the system's)
        m.c.do_step_current(t, TS, true).unwrap();
        m.p.do_step(t, TS).unwrap();
    }
    m
}

fn bench(c: &mut Criterion) {
    let s0 = system();
    let p0 = pair();
    // Like with like: the system and the pair run the same closed loop, to the last bit.
    let angle = real::<Plant>("shoulder.angle").0;
    let (s1, p1) = (
        run_system(s0.clone(), TS, STEPS),
        run_pair(p0.clone(), STEPS),
    );
    assert_eq!(angle(&s1.plant).to_bits(), angle(&p1.p).to_bits());
    println!(
        "closed loop, 1 s: shoulder at {:.2} deg",
        angle(&p1.p).to_degrees()
    );
    let mut g = c.benchmark_group("closed_loop_1s");
    g.sample_size(20);
    g.bench_function("arm_system_do_step_1ms", |b| {
        b.iter_batched(
            || s0.clone(),
            |s| black_box(run_system(s, TS, STEPS)),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("arm_system_do_step_10ms", |b| {
        b.iter_batched(
            || s0.clone(),
            |s| black_box(run_system(s, 10.0 * TS, STEPS / 10)),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("pair_controller_and_plant_do_step_1ms", |b| {
        b.iter_batched(
            || p0.clone(),
            |m| black_box(run_pair(m, STEPS)),
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
