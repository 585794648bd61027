//! The outputs read from the state (`from_state` in variables.rs: angles, rates, spools,
//! pressures, motor speed) need no evaluation of the outputs, so a get of only those skips
//! it (`fmi_export`'s fmi2GetReal, once initialised). Checked: (1) each such getter gives
//! bit for bit what the outputs' evaluation gives, over a run with the relief and the
//! cavitation floor in play; (2) through the FMI layer, gets of only those between steps,
//! with a full get now and then, leave every value as the plant advanced directly gives it.

use fmi_export::sys::*;
use fmi_export::testing::{assert_gets, got_bits, initializing_instance, model_bits, reals, vr};
use fmi_export::{ffi, CoSimModel};
use model_description::Kind;
use plant::model::Outputs;
use plant::Plant;

const H: f64 = 1e-3;
const OK: fmi2Status = fmi2Status_fmi2OK;

/// The direct plant with its outputs evaluated at its state and inputs as they are (what a
/// get through the FMI layer evaluates).
fn evaluated(p: &Plant) -> Plant {
    let mut q = p.clone();
    q.update_outputs();
    q
}

type Field = fn(&Outputs) -> f64;

/// Each variable read from the state, and the evaluated output it stands for.
const FROM_STATE: [(&str, Field); 12] = [
    ("shoulder.angle", |o| o.angle[0]),
    ("elbow.angle", |o| o.angle[1]),
    ("shoulder.angular_velocity", |o| o.angular_velocity[0]),
    ("elbow.angular_velocity", |o| o.angular_velocity[1]),
    ("shoulder.spool_position", |o| o.spool_position[0]),
    ("elbow.spool_position", |o| o.spool_position[1]),
    ("shoulder.pressure_a", |o| o.pressure_a[0]),
    ("shoulder.pressure_b", |o| o.pressure_b[0]),
    ("elbow.pressure_a", |o| o.pressure_a[1]),
    ("elbow.pressure_b", |o| o.pressure_b[1]),
    ("supply_pressure", |o| o.supply_pressure),
    ("motor.speed", |o| o.motor_speed),
];

/// Step k's commands: valves shut with the pump running (the relief opens), then both
/// valves wide open, then shut again on the moving arm (the expanding chambers cavitate),
/// then swinging.
fn commands(k: u32) -> [f64; 3] {
    let t = k as f64 * H;
    let s = (2.0 * std::f64::consts::PI * 0.8 * t).sin();
    match k {
        0..300 => [0.0, 0.0, 300.0],
        300..500 => [1.0, 1.0, 300.0],
        500..800 => [0.0, 0.0, 300.0],
        _ => [0.9 * s, -0.8 * s, 150.0],
    }
}

#[test]
fn the_declared_list_is_the_tested_one() {
    let declared: Vec<&str> = Plant::variables()
        .iter()
        .filter(|v| matches!(&v.kind, Kind::Real(r) if r.from_state))
        .map(|v| v.name)
        .collect();
    let tested: Vec<&str> = FROM_STATE.iter().map(|(n, _)| *n).collect();
    assert_eq!(declared, tested);
}

#[test]
fn outputs_read_from_the_state_are_the_evaluated_ones() {
    let mut p = Plant::new();
    p.setup_experiment(0.0, None);
    p.exit_initialization(0.0).unwrap();
    let (mut floor_reached, mut relief_flowed) = (false, false);
    for k in 0..1200 {
        let u = commands(k);
        (p.inputs.valve_command, p.inputs.speed_command) = ([u[0], u[1]], u[2]);
        p.advance(H).unwrap();
        for (name, field) in FROM_STATE {
            let read = model_bits(&p, &[vr::<Plant>(name)]);
            assert_eq!(read, [field(&p.out).to_bits()], "{name} at step {k}");
        }
        floor_reached |= p.out.cavitation.iter().any(|&c| c);
        relief_flowed |= p.out.relief_flow > 0.0;
    }
    assert!(floor_reached, "the run must reach the cavitation floor");
    assert!(relief_flowed, "the run must open the relief");
}

#[test]
fn gets_of_state_outputs_only_keep_the_direct_plants_values() {
    let inputs = [
        vr::<Plant>("shoulder.valve_command"),
        vr::<Plant>("elbow.valve_command"),
        vr::<Plant>("motor.speed_command"),
    ];
    // What the controller reads: the angles and the pressures.
    let coupling: Vec<u32> = [
        "shoulder.angle",
        "elbow.angle",
        "shoulder.pressure_a",
        "shoulder.pressure_b",
        "elbow.pressure_a",
        "elbow.pressure_b",
        "supply_pressure",
    ]
    .map(vr::<Plant>)
    .to_vec();
    let all = reals::<Plant>();
    // SAFETY: the component lives until free_instance; every slice outlives its call.
    unsafe {
        let c = initializing_instance::<Plant>("from_state");
        assert_eq!(ffi::exit_initialization_mode::<Plant>(c), OK);
        let mut direct = Plant::new();
        direct.setup_experiment(0.0, None);
        direct.exit_initialization(0.0).unwrap();
        for k in 0..1200u32 {
            let u = commands(k);
            assert_eq!(
                ffi::set_real::<Plant>(c, inputs.as_ptr(), 3, u.as_ptr()),
                OK
            );
            (direct.inputs.valve_command, direct.inputs.speed_command) = ([u[0], u[1]], u[2]);
            assert_gets(c, &direct, &coupling, &format!("step {k}"));
            if k % 7 == 3 {
                assert_gets(
                    c,
                    &evaluated(&direct),
                    &all,
                    &format!("full get at step {k}"),
                );
            }
            assert_eq!(ffi::do_step::<Plant>(c, k as f64 * H, H, 1), OK);
            direct.advance(H).unwrap();
        }
        assert_gets(c, &direct, &all, "at the end");
        ffi::free_instance::<Plant>(c);
    }
}

/// Before initialisation ends the state follows the parameters only through the outputs'
/// evaluation, so a get of state outputs alone must still make it.
#[test]
fn before_initialisation_ends_a_state_get_follows_the_parameters() {
    let (start, angle) = (
        vr::<Plant>("shoulder.angle_start"),
        vr::<Plant>("shoulder.angle"),
    );
    // SAFETY: the component lives until free_instance; every slice outlives its call.
    unsafe {
        let c = initializing_instance::<Plant>("from_state_init");
        for q in [-0.4, 0.3] {
            assert_eq!(ffi::set_real::<Plant>(c, &start, 1, &q), OK);
            assert_eq!(got_bits::<Plant>(c, &[angle]), vec![f64::to_bits(q)]);
        }
        ffi::free_instance::<Plant>(c);
    }
}
