//! The control laws as the model applies them: VPVC feed-forward through the whole chain,
//! FPVC, anti-windup, and outputs finite and in range for any input.

use arm_model::{CylinderMount, MountTerms, SinCos};
use controller::feedforward::{self, AxisDemand};
use controller::{Controller, Mode};
use fmi_export::CoSimModel;
use proptest::prelude::*;

const TS: f64 = 1e-3;

fn run(c: &mut Controller, t: &mut f64, n: usize) {
    for _ in 0..n {
        c.do_step(*t, TS).unwrap();
        *t += TS;
    }
}

#[test]
fn vpvc_chain_matches_the_feedforward_module() {
    let mut c = Controller::new();
    c.exit_initialization(0.0).unwrap();
    let mut t = 0.0;
    // Table-2 motion, anti-phase: shoulder -60..0 deg, elbow 70..130 deg at 0.6 Hz.
    let w = 2.0 * std::f64::consts::PI * 0.6;
    c.params.arm.m3 = 0.0;
    c.inputs.angle_demand = [-60f64.to_radians(), 130f64.to_radians()];
    c.inputs.angle = c.inputs.angle_demand;
    c.exit_initialization(0.0).unwrap();
    for _ in 0..600 {
        let s = 30f64.to_radians() * (1.0 - (w * t).cos());
        c.inputs.angle_demand = [-60f64.to_radians() + s, 130f64.to_radians() - s];
        c.calculate_values(t);
        c.do_step(t, TS).unwrap();
        t += TS;
        let ps = c.outputs.supply_pressure_prediction;
        // Inside the band the parameter study gives for this motion (peak 32.4 bar).
        // The band of the parameter study for the Table-2 motions (27-45 bar peaks); the
        // start, from rest, lacks the sine's initial acceleration, so it peaks near 40 bar.
        assert!((5e5..45e5).contains(&ps), "PS = {ps} Pa at t = {t}");
    }
    let o = c.outputs;
    let (s, e) = (CylinderMount::shoulder(), CylinderMount::elbow());
    let q = o.angle_demand_filtered;
    let qd = o.angle_demand_filtered_velocity;
    // The lever arms by angle sums from the pose's sines and cosines, as the model takes them
    // (equal to CylinderMount::dxp_dq's libm form to rounding).
    let lever = |m: &CylinderMount, q: f64| MountTerms::new(m).at(SinCos::of(q)).dxp_dq;
    let v = [lever(&s, q[0]) * qd[0], lever(&e, q[1]) * qd[1]];
    assert_eq!(o.velocity_demand, v);
    let libm = [s.dxp_dq(q[0]) * qd[0], e.dxp_dq(q[1]) * qd[1]];
    assert!(
        (0..2).all(|i| (v[i] - libm[i]).abs() <= 1e-15 * libm[i].abs()),
        "{v:?} {libm:?}"
    );
    // The shoulder rises from -60 deg (its cylinder extends); the elbow straightens from
    // 130 deg (q2 falls, so its cylinder extends too).
    assert!(v[0] > 0.01 && v[1] > 0.01, "{v:?}");
    let h = c.params.hydraulics;
    let d = [
        AxisDemand {
            v: v[0],
            force: o.force_prediction[0],
        },
        AxisDemand {
            v: v[1],
            force: o.force_prediction[1],
        },
    ];
    let p = feedforward::predict(
        &h.actuators(),
        &h.pressures(),
        &d,
        c.params.supply_pressure_floor,
        c.params.supply_pressure_margin,
        c.params.rest_speed,
        c.params.supply_pressure_max,
    );
    assert_eq!(o.supply_pressure_prediction, p.supply_pressure);
    assert_eq!(o.valve_feedforward, p.openings);
    assert_eq!(o.master_actuator, p.pressure_setter as i32 + 1);
    let j = p.pressure_setter;
    assert!(o.valve_feedforward[j].abs() > 0.0);
    // Eq 19 from the exposed dPS/dt and leakage.
    let w = (o.supply_pressure_rate * h.supply_volume / h.bulk_modulus
        + p.total_flow()
        + o.leakage_flow)
        / h.pump_displacement;
    assert!((o.motor_speed_feedforward - w.clamp(0.0, c.params.max_motor_speed)).abs() < 1e-9);
    assert_eq!(
        o.leakage_flow,
        h.leakage_coefficient * o.supply_pressure_prediction
    );
}

#[test]
fn vpvc_returns_to_rest_after_a_step() {
    let mut c = Controller::new();
    c.exit_initialization(0.0).unwrap();
    let mut t = 0.0;
    c.inputs.angle_demand[1] = 100f64.to_radians();
    run(&mut c, &mut t, 25);
    // Only the elbow moves (retracting, decelerating). The resting shoulder still carries
    // the arm (and the elbow's reaction), and the pressure that would let it start against
    // that load, max(F/Ap + Pr/a, -F/Ar + a Pr), exceeds what the elbow needs as it
    // decelerates: the shoulder sets PS and is reported as master, with its feed-forward
    // opening closed, while the elbow meters by eq 18.
    let o = c.outputs;
    let h = c.params.hydraulics;
    let (ap, ar) = (h.ap[0], h.ar[0]);
    let a = ap / ar;
    let f = o.force_prediction[0];
    let hold = (f / ap + h.pr / a).max(-f / ar + a * h.pr);
    assert_eq!(o.velocity_demand[0], 0.0);
    assert!(o.velocity_demand[1] < -0.01);
    assert_eq!(o.master_actuator, 1);
    assert_eq!(o.valve_feedforward[0], 0.0);
    assert!(o.valve_feedforward[1] < 0.0 && o.valve_feedforward[1] > -1.0);
    // PS is that holding pressure plus the margin.
    let margin = c.params.supply_pressure_margin;
    assert!(
        (o.supply_pressure_prediction - (hold + margin)).abs() < 1e-6,
        "{o:?}"
    );
    assert!(hold > c.params.supply_pressure_floor);
    run(&mut c, &mut t, 1000);
    // The filter has settled: both axes at rest, no master, valves' feed-forward closed,
    // the motor feed-forward supplies the leakage only (dPS/dt = 0, up to the decaying tail
    // of the low-passed estimate: below 1 Pa/s, 3e-7 rad/s of motor speed).
    assert_eq!(c.outputs.master_actuator, 0);
    assert_eq!(c.outputs.valve_feedforward, [0.0, 0.0]);
    assert!(c.outputs.supply_pressure_rate.abs() < 1.0);
    let leak_speed = c.outputs.leakage_flow / c.params.hydraulics.pump_displacement;
    assert!((c.outputs.motor_speed_feedforward - leak_speed).abs() < 1e-6);
}

#[test]
fn fpvc_is_pi_only_with_fixed_supply() {
    let mut c = Controller::new();
    c.params.mode = Mode::Fpvc;
    c.exit_initialization(0.0).unwrap();
    let t = 0.0;
    c.inputs.angle_demand[0] = -25f64.to_radians();
    c.calculate_values(t);
    let o = c.outputs;
    assert_eq!(o.valve_feedforward, [0.0, 0.0]);
    assert_eq!(o.master_actuator, 0);
    assert_eq!(o.supply_pressure_prediction, 38e5);
    assert_eq!(o.motor_speed_command, 1500.0 * std::f64::consts::PI / 30.0);
    // First sample: integral still empty, x = Kp e = 70 * e.
    assert_eq!(
        o.valve_command[0],
        (70.0 * o.position_error[0]).clamp(-1.0, 1.0)
    );
    assert!(o.position_error[0] > 0.0);
}

#[test]
fn fpvc_anti_windup_releases_at_once() {
    let mut c = Controller::new();
    c.params.mode = Mode::Fpvc;
    c.exit_initialization(0.0).unwrap();
    let mut t = 0.0;
    // A 30 deg error held for 5 s (the arm is blocked): saturated throughout.
    c.inputs.angle_demand[0] = 0.0;
    c.inputs.angle[0] = -30f64.to_radians();
    run(&mut c, &mut t, 5000);
    assert_eq!(c.outputs.valve_command[0], 1.0);
    // Released just past the target: without windup the command reverses at once,
    // to Kp e plus at most what the brief unsaturated start integrated.
    c.inputs.angle[0] = 1f64.to_radians();
    c.calculate_values(t);
    let e = c.outputs.position_error[0];
    assert!(e < 0.0);
    assert!(
        c.outputs.valve_command[0] < 0.0,
        "{}",
        c.outputs.valve_command[0]
    );
    assert!((c.outputs.valve_command[0] - 70.0 * e).abs() < 1e-3);
}

fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        -3.0..3.0f64,
        -1e300..1e300f64,
        Just(0.0),
        Just(f64::MAX),
        Just(-f64::MAX)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any finite inputs (angles and hand forces), any mode, random hand mass and floor:
    /// every output finite, the commands within their ranges.
    #[test]
    fn outputs_finite_and_in_range(
        demands in proptest::collection::vec((angle(), angle(), angle(), angle()), 1..40),
        forces in proptest::collection::vec((angle(), angle()), 40),
        vpvc in any::<bool>(),
        hand in 0.0..5.0f64,
        floor in 0.0..50e5f64,
        step in prop_oneof![Just(1e-3), Just(0.25e-3), Just(3.7e-3)],
    ) {
        let mut c = Controller::new();
        c.params.mode = if vpvc { Mode::Vpvc } else { Mode::Fpvc };
        c.params.arm.m3 = hand;
        c.params.supply_pressure_floor = floor;
        c.inputs.angle_demand = [demands[0].0, demands[0].1];
        c.exit_initialization(0.0).unwrap();
        let mut t = 0.0;
        for ((a, b, m1, m2), (fx, fy)) in demands.into_iter().zip(forces) {
            c.inputs.angle_demand = [a, b];
            c.inputs.angle = [m1, m2];
            c.inputs.hand_force = [fx, fy];
            c.calculate_values(t);
            c.do_step(t, step).unwrap();
            t += step;
            let o = c.outputs;
            let reals = [
                o.valve_command[0], o.valve_command[1], o.valve_feedforward[0],
                o.valve_feedforward[1], o.motor_speed_command, o.motor_speed_feedforward,
                o.supply_pressure_prediction, o.supply_pressure_rate, o.leakage_flow,
                o.force_prediction[0], o.force_prediction[1], o.velocity_demand[0],
                o.velocity_demand[1], o.angle_demand_filtered[0], o.angle_demand_filtered[1],
                o.angle_demand_filtered_velocity[0], o.angle_demand_filtered_velocity[1],
                o.angle_demand_filtered_acceleration[0], o.angle_demand_filtered_acceleration[1],
                o.position_error[0], o.position_error[1],
            ];
            prop_assert!(reals.iter().all(|x| x.is_finite()), "{o:?}");
            for x in o.valve_command.iter().chain(&o.valve_feedforward) {
                prop_assert!((-1.0..=1.0).contains(x));
            }
            prop_assert!((0.0..=c.params.max_motor_speed).contains(&o.motor_speed_command));
            prop_assert!((0.0..=c.params.max_motor_speed).contains(&o.motor_speed_feedforward));
            prop_assert!((0..=2).contains(&o.master_actuator));
            if vpvc {
                prop_assert!(o.supply_pressure_prediction >= floor);
            }
        }
    }
}
