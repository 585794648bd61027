//! Sampling and the CoSimModel contract: outputs at instants t0 + k Ts, held in between,
//! independent of how the master cuts time into steps.

use controller::{Controller, Mode, Params};
use fmi_export::CoSimModel;

const TS: f64 = 1e-3;

/// A controller initialised at rest at t0, then given a demand step, so its states move.
fn moving(mode: Mode, t0: f64) -> Controller {
    let mut c = Controller::new();
    c.params.mode = mode;
    c.setup_experiment(t0, None);
    c.exit_initialization(t0).unwrap();
    c.inputs.angle_demand = [-10f64.to_radians(), 70f64.to_radians()];
    c.inputs.angle = [-29f64.to_radians(), 91f64.to_radians()];
    c.calculate_values(t0);
    c
}

#[test]
fn one_long_step_equals_many_short_ones_bit_for_bit() {
    for mode in [Mode::Vpvc, Mode::Fpvc] {
        let t0 = 0.37;
        let mut a = moving(mode, t0);
        let mut b = a.clone();
        a.do_step(t0, 10.0 * TS).unwrap();
        let mut t = t0;
        for k in 0..10 {
            let t_next = t0 + (k + 1) as f64 * TS;
            b.do_step(t, t_next - t).unwrap();
            t = t_next;
        }
        assert_eq!(a, b, "{mode:?}");
        assert_eq!(a.next_sample_time(), t0 + 10.0 * TS);
        // The outputs moved: this is no comparison of two idle controllers.
        assert!(a.outputs.angle_demand_filtered_velocity[0] > 0.0);
    }
}

#[test]
fn short_steps_hold_outputs_between_instants() {
    let mut a = moving(Mode::Vpvc, 0.0);
    let mut b = a.clone();
    a.do_step(0.0, TS).unwrap();
    let after_first_instant = b.clone();
    // Four quarter steps: the first three end between instants and hold the outputs of
    // instant 0; the fourth ends on instant 1 and computes it.
    b.do_step(0.0, 0.25e-3).unwrap();
    let held = b.outputs;
    assert_eq!(held, after_first_instant.outputs);
    for k in 1..3 {
        let t = k as f64 * 0.25e-3;
        // Inputs set between instants change nothing until the next instant.
        b.inputs.angle[0] += 1e-3;
        b.calculate_values(t + 0.25e-3);
        b.do_step(t, 0.25e-3).unwrap();
        assert_eq!(b.outputs, held, "held at t = {}", t + 0.25e-3);
    }
    b.inputs.angle = a.inputs.angle;
    b.do_step(0.75e-3, 0.25e-3).unwrap();
    assert_eq!(a, b);
}

#[test]
fn one_and_a_half_then_half_equals_two_unit_steps() {
    let mut a = moving(Mode::Vpvc, 0.0);
    let mut b = a.clone();
    a.do_step(0.0, 1.5e-3).unwrap();
    let held = a.outputs;
    a.do_step(1.5e-3, 0.5e-3).unwrap();
    b.do_step(0.0, 1e-3).unwrap();
    // Between instants 1 and 2, the 1.5 ms step holds the outputs of instant 1.
    assert_eq!(held, b.outputs);
    b.do_step(1e-3, 1e-3).unwrap();
    assert_eq!(a, b);
}

#[test]
fn calculate_values_uses_new_inputs_without_advancing_states() {
    let mut a = moving(Mode::Vpvc, 0.0);
    a.do_step(0.0, TS).unwrap();
    let before = a.clone();
    a.inputs.angle[1] = 70.5f64.to_radians();
    a.calculate_values(TS);
    // Direct feedthrough: the elbow error and command change at once...
    assert_ne!(
        a.outputs.position_error[1],
        before.outputs.position_error[1]
    );
    assert_ne!(a.outputs.valve_command[1], before.outputs.valve_command[1]);
    // ...the feed-forward (states only) does not, and nothing advanced.
    assert_eq!(
        a.outputs.supply_pressure_prediction,
        before.outputs.supply_pressure_prediction
    );
    assert_eq!(
        a.outputs.valve_feedforward,
        before.outputs.valve_feedforward
    );
    assert_eq!(a.next_sample_time(), before.next_sample_time());
    a.calculate_values(TS);
    let again = a.outputs;
    a.calculate_values(TS);
    assert_eq!(a.outputs, again);
    // Off an instant it does nothing.
    a.inputs.angle[1] = 80f64.to_radians();
    a.calculate_values(TS * 1.5);
    assert_eq!(a.outputs, again);
}

#[test]
fn sample_instants_are_counted_not_accumulated() {
    let mut c = moving(Mode::Vpvc, 0.1);
    let mut t = 0.1;
    // 0.1 ms steps: ten thousand float additions drift, the counter does not.
    for _ in 0..10_000 {
        c.do_step(t, 1e-4).unwrap();
        t += 1e-4;
    }
    let k = ((c.next_sample_time() - 0.1) / TS).round();
    assert_eq!(c.next_sample_time(), 0.1 + k * TS);
    assert!((c.next_sample_time() - t).abs() < 1e-9 * TS + 1e-12);
}

#[test]
fn filter_starts_at_rest_at_the_initial_demand() {
    let mut c = Controller::new();
    c.inputs.angle_demand = [-0.4, 1.9];
    c.exit_initialization(0.0).unwrap();
    assert_eq!(c.outputs.angle_demand_filtered, [-0.4, 1.9]);
    assert_eq!(c.outputs.angle_demand_filtered_velocity, [0.0, 0.0]);
    assert_eq!(c.outputs.supply_pressure_rate, 0.0);
    assert_eq!(c.outputs.master_actuator, 0, "no motion: no master");
    assert_eq!(c.outputs.valve_feedforward, [0.0, 0.0]);
    // Held for a second with the demand unchanged: still at rest, no master.
    let mut t = 0.0;
    for _ in 0..1000 {
        c.do_step(t, TS).unwrap();
        t += TS;
    }
    assert_eq!(c.outputs.master_actuator, 0);
    assert!((c.outputs.angle_demand_filtered[0] + 0.4).abs() < 1e-15);
}

#[test]
fn parameters_are_checked_at_initialisation() {
    let mut c = Controller::new();
    c.params.hydraulics.kv = 0.0;
    assert!(c
        .exit_initialization(0.0)
        .unwrap_err()
        .contains("model.valve_constant"));
    let mut c = Controller::new();
    c.params = Params {
        sample_period: -1.0,
        ..Params::default()
    };
    assert!(c.exit_initialization(0.0).is_err());
    assert!(Controller::new().exit_initialization(0.0).is_ok());
}
