//! How many trial steps (accepted + rejected) the plant's integrator takes per 1 ms
//! communication step in the closed loop: the work behind the doStep wall-time
//! distribution, counted from the plant's `solver.stats` instead of a clock. The controller
//! and the plant through the Rust models, as `benches/do_step.rs` pairs them; 20 s of the
//! Table-2 test-3 sine and of a 1 s square wave (-40/90 <-> -20/110 deg), VPVC and FPVC.
//! `cargo run --release -p system --example trial_steps [plant-param=value...]`, e.g.
//! `solver.method=1` for DP5.

use controller::{Controller, Mode};
use fmi_export::CoSimModel;
use model_description::Kind;
use plant::Plant;
use std::f64::consts::PI;

const TS: f64 = 1e-3;
const STEPS: usize = 20_000;
/// Histogram bins: trial steps 0..BINS-1, the last holding the rest.
const BINS: usize = 40;

/// The demand at `t`, rad.
fn demand(t: f64, square: bool) -> [f64; 2] {
    if square {
        let [a, b] = if (t * 0.5).fract() < 0.5 {
            [-20.0, 110.0]
        } else {
            [-40.0, 90.0]
        };
        return [f64::to_radians(a), f64::to_radians(b)];
    }
    let sine = |lo: f64, hi: f64, f: f64| {
        (0.5 * (lo + hi) - 0.5 * (hi - lo) * (2.0 * PI * f * t).cos()).to_radians()
    };
    [sine(-60.0, 0.0, 0.5), sine(70.0, 130.0, 0.6)]
}

/// Sets a plant parameter by its FMI name (an Integer or Boolean from the number).
fn set_param(p: &mut Plant, name: &str, x: f64) {
    let v = Plant::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no plant variable {name}"));
    match &v.kind {
        Kind::Real(r) => (r.set.expect("settable"))(p, x),
        Kind::Integer(i) => (i.set.expect("settable"))(p, x as i32),
        Kind::Boolean(b) => (b.set.expect("settable"))(p, x != 0.0),
    }
}

/// Trial steps per communication step over one run: the histogram, and the worst step.
fn run(mode: Mode, square: bool, params: &[(String, f64)]) -> ([usize; BINS], (usize, usize)) {
    let [q1, q2] = demand(0.0, square);
    let mut c = Controller::new();
    c.params.mode = mode;
    let mut p = Plant::new();
    p.params.angle_start = [q1, q2];
    for (name, x) in params {
        set_param(&mut p, name, *x);
    }
    for (i, x) in [q1, q2, q1, q2].into_iter().enumerate() {
        c.set_input(i, x);
    }
    c.exit_initialization(0.0).expect("controller initialises");
    c.calculate_values(0.0);
    p.inputs.valve_command = c.outputs.valve_command;
    p.inputs.speed_command = c.outputs.motor_speed_command;
    p.params.supply_pressure_start = c.outputs.supply_pressure_prediction;
    p.exit_initialization(0.0).expect("plant initialises");
    p.calculate_values(0.0);
    let mut hist = [0usize; BINS];
    let mut worst = (0, 0);
    for k in 0..STEPS {
        let t = k as f64 * TS;
        let [a, b] = demand(t, square);
        for (i, x) in [a, b, p.out.angle[0], p.out.angle[1]]
            .into_iter()
            .enumerate()
        {
            c.set_input(i, x);
        }
        c.calculate_values(t);
        p.inputs.valve_command = c.outputs.valve_command;
        p.inputs.speed_command = c.outputs.motor_speed_command;
        c.do_step(t, TS).expect("controller step");
        let before = p.solver.stats;
        p.do_step(t, TS).expect("plant step");
        p.calculate_values(t + TS);
        let s = p.solver.stats;
        let trials = (s.accepted + s.rejected - before.accepted - before.rejected) as usize;
        hist[trials.min(BINS - 1)] += 1;
        if trials > worst.0 {
            worst = (trials, k);
        }
    }
    (hist, worst)
}

/// The smallest trial count that `q` of the steps stay within.
fn quantile(hist: &[usize; BINS], q: f64) -> usize {
    let mut seen = 0;
    for (n, count) in hist.iter().enumerate() {
        seen += count;
        if seen as f64 >= q * STEPS as f64 {
            return n;
        }
    }
    BINS - 1
}

fn main() {
    let params: Vec<(String, f64)> = std::env::args()
        .skip(1)
        .map(|a| {
            let (n, v) = a.split_once('=').expect("plant-param=value");
            (n.to_string(), v.parse().expect("a number"))
        })
        .collect();
    println!("| run | mean | one trial | p99 | p99.9 | most (at step) |");
    println!("|---|---|---|---|---|---|");
    for square in [false, true] {
        for mode in [Mode::Vpvc, Mode::Fpvc] {
            let (hist, (most, at)) = run(mode, square, &params);
            let mean =
                hist.iter().enumerate().map(|(n, c)| n * c).sum::<usize>() as f64 / STEPS as f64;
            println!(
                "| {} {mode:?} | {mean:.3} | {:.2} % | {} | {} | {most} ({at}) |",
                if square { "square" } else { "sine test 3" },
                100.0 * hist[1] as f64 / STEPS as f64,
                quantile(&hist, 0.99),
                quantile(&hist, 0.999),
            );
        }
    }
}
