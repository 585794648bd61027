//! External loads on the arm and other arms: the static equilibrium under a hand force, the
//! hand force against the joint torques it stands for, the arm's energy balance with the
//! external work, and a 1.5x scaled HyQ limb (/work/notes/second-arm.md) through the same
//! checks.

use fmi_export::model_description::Kind;
use fmi_export::CoSimModel;
use plant::arm::Loads;
use plant::integrator::Method;
use plant::model::idx;
use plant::{Params, Plant};
use std::f64::consts::PI;

/// Sets a Real by its FMI name, as a master would.
fn set(m: &mut Plant, name: &str, x: f64) {
    let v = Plant::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name} is no variable"));
    let Kind::Real(r) = &v.kind else {
        panic!("{name}")
    };
    (r.set.unwrap())(m, x);
}

fn get(m: &Plant, name: &str) -> f64 {
    let v = Plant::variables().iter().find(|v| v.name == name).unwrap();
    let Kind::Real(r) = &v.kind else {
        panic!("{name}")
    };
    (r.get)(m)
}

/// The HyQ limb scaled by 1.5 (second-arm.md 1): lengths s, masses s^3, inertias s^5,
/// areas s^2, volumes s^3, viscous friction s^2.5, angles kept.
fn scaled_arm(m: &mut Plant) {
    let s: f64 = 1.5;
    let scale = [
        ("upper_arm.mass", 3),
        ("upper_arm.inertia", 5),
        ("upper_arm.cog_distance", 1),
        ("upper_arm.length", 1),
        ("forearm.mass", 3),
        ("forearm.inertia", 5),
        ("forearm.cog_distance", 1),
        ("forearm.length", 1),
        ("shoulder.mount.a", 1),
        ("shoulder.mount.b", 1),
        ("shoulder.cylinder.retracted_length", 1),
        ("shoulder.cylinder.stroke", 1),
        ("shoulder.cylinder.piston_area", 2),
        ("shoulder.cylinder.annulus_area", 2),
        ("shoulder.cylinder.dead_volume", 3),
        ("elbow.mount.a", 1),
        ("elbow.mount.b", 1),
        ("elbow.cylinder.retracted_length", 1),
        ("elbow.cylinder.stroke", 1),
        ("elbow.cylinder.piston_area", 2),
        ("elbow.cylinder.annulus_area", 2),
        ("elbow.cylinder.dead_volume", 3),
        ("cylinder.viscous_friction", 5),
    ];
    for (name, n) in scale {
        let x = get(m, name);
        // n in half powers for the friction
        let f = if name == "cylinder.viscous_friction" {
            s.powf(n as f64 / 2.0)
        } else {
            s.powi(n)
        };
        set(m, name, x * f);
    }
}

/// A plant with locked oil (no leakage, valves closed, pump stopped), initialised.
fn locked(arm: fn(&mut Plant)) -> Plant {
    let mut m = Plant::new();
    arm(&mut m);
    set(&mut m, "valve.leakage", 0.0);
    set(&mut m, "pump.leakage", 0.0);
    m.exit_initialization(0.0).unwrap();
    m
}

fn hyq(_: &mut Plant) {}

#[test]
fn a_hand_force_changes_the_cylinder_forces_by_the_lever_arm_image_of_jt_f() {
    // The locked oil is a stiff spring: under a constant hand force the arm gives way a
    // little, rings (hydraulic mode, damped by the rods' viscous friction) and comes to rest
    // where the cylinders hold gravity less J^T F:  F_i dxp_i/dq_i = G_i(q) - (J^T F)_i(q).
    for (label, arm) in [("HyQ", hyq as fn(&mut Plant)), ("HyQ x1.5", scaled_arm)] {
        let mut m = locked(arm);
        let f0 = m.out.force;
        let q0 = m.out.angle;
        let hand = [40.0, -60.0];
        set(&mut m, "hand.force_x", hand[0]);
        set(&mut m, "hand.force_y", hand[1]);
        let mut t = 0.0;
        for _ in 0..3000 {
            m.do_step(t, 1e-3).unwrap();
            t += 1e-3;
        }
        let a = m.arm();
        let q = m.out.angle;
        let g = a.body.gravity(q);
        let jtf = a.body.hand_force_torques(q, hand);
        let k = a.kinematics(&arm_model::Pose::new(q), [0.0; 2]);
        for i in 0..2 {
            assert!(m.out.angular_velocity[i].abs() < 1e-7, "{label}: at rest");
            let expected = (g[i] - jtf[i]) / k.dxp_dq[i];
            let image = -jtf[i] / k.dxp_dq[i];
            let change = m.out.force[i] - f0[i];
            eprintln!(
                "{label} joint {i}: moved {:.3e} rad; force {:.3} -> {:.3} N (change {:.3} N, \
                 -(J^T F)/dxp = {image:.3} N), expected {expected:.3} N",
                q[i] - q0[i],
                f0[i],
                m.out.force[i],
                change
            );
            assert!(image.abs() > 100.0, "{label}: the load must matter");
            assert!(
                (m.out.force[i] - expected).abs() < 1e-6 * expected.abs().max(image.abs()),
                "{label} joint {i}: {} N against {expected} N",
                m.out.force[i]
            );
            // The change is the image of J^T F, up to what the small give moves gravity.
            assert!((change / image - 1.0).abs() < 0.01, "{label} joint {i}");
        }
        // The hand outputs are the frame's: hanging straight down the hand is at
        // (0, -L1 - L2), and this pose's from the kinematics.
        let h = a.body.hand_position(q);
        assert_eq!(m.out.hand_position, h);
        assert_eq!(get(&m, "hand.position_x"), h[0]);
        assert!(get(&m, "hand.velocity_x").abs() < 1e-6);
    }
}

#[test]
fn the_start_holds_gravity_and_the_loads_present_at_initialisation() {
    let mut m = Plant::new();
    set(&mut m, "valve.leakage", 0.0);
    set(&mut m, "pump.leakage", 0.0);
    set(&mut m, "hand.force_x", -25.0);
    set(&mut m, "hand.force_y", 80.0);
    set(&mut m, "elbow.external_torque", 3.0);
    m.exit_initialization(0.0).unwrap();
    let d = m.derivatives();
    for i in 0..2 {
        assert!(d[idx::QD[i]].abs() < 1e-9, "start acceleration {d:?}");
    }
    let q0 = m.out.angle;
    let mut t = 0.0;
    for _ in 0..500 {
        m.do_step(t, 1e-3).unwrap();
        t += 1e-3;
    }
    for (q, q0) in m.out.angle.iter().zip(q0) {
        assert!((q - q0).abs() < 1e-9);
    }
}

/// Accelerations at `m`'s state with `loads` applied.
fn accelerations(m: &Plant, loads: Loads) -> [f64; 2] {
    let mut m = m.clone();
    m.inputs.loads = loads;
    let d = m.derivatives();
    [d[idx::QD[0]], d[idx::QD[1]]]
}

#[test]
fn joint_torques_equal_to_jt_f_act_as_the_hand_force() {
    // At states along a moving run: the same accelerations to rounding.
    let mut m = Plant::new();
    m.exit_initialization(0.0).unwrap();
    m.inputs.speed_command = 250.0;
    let hand = [35.0, -20.0];
    let mut t: f64 = 0.0;
    let mut worst: f64 = 0.0;
    for k in 0..400 {
        m.inputs.valve_command = [0.3 * (3.0 * t).sin(), -0.25 * (4.0 * t).cos()];
        m.do_step(t, 1e-3).unwrap();
        t += 1e-3;
        if k % 20 == 0 {
            let q = m.out.angle;
            let a = accelerations(
                &m,
                Loads {
                    hand_force: hand,
                    joint_torque: [0.0; 2],
                },
            );
            let b = accelerations(
                &m,
                Loads {
                    hand_force: [0.0; 2],
                    joint_torque: m.arm().body.hand_force_torques(q, hand),
                },
            );
            for i in 0..2 {
                worst = worst.max((a[i] - b[i]).abs() / a[i].abs().max(1.0));
            }
        }
    }
    assert!(worst < 1e-12, "{worst}");
    // Over 1 s, with the torques recomputed from the angle at each communication point (held
    // in between), against the force applied throughout.
    let run = |as_torques: bool, hold: f64| {
        let mut m = Plant::new();
        m.exit_initialization(0.0).unwrap();
        m.inputs.speed_command = 250.0;
        let mut t: f64 = 0.0;
        let mut out = Vec::new();
        let n = (1.0 / hold).round() as usize;
        for k in 0..n {
            let f = [60.0 * (2.0 * PI * t).sin(), -40.0 + 30.0 * (5.0 * t).cos()];
            m.inputs.valve_command = [0.1 * (2.0 * t).sin(), -0.1 * (3.0 * t).sin()];
            m.inputs.loads = if as_torques {
                Loads {
                    hand_force: [0.0; 2],
                    joint_torque: m.arm().body.hand_force_torques(m.out.angle, f),
                }
            } else {
                Loads {
                    hand_force: f,
                    joint_torque: [0.0; 2],
                }
            };
            m.do_step(t, hold).unwrap();
            t += hold;
            if (k + 1) % (n / 100) == 0 {
                out.push(m.out.angle);
            }
        }
        out
    };
    let apart = |hold: f64| {
        let (force, torques) = (run(false, hold), run(true, hold));
        force
            .iter()
            .zip(&torques)
            .flat_map(|(a, b)| [(a[0] - b[0]).abs(), (a[1] - b[1]).abs()])
            .fold(0.0, f64::max)
    };
    let rest = run(false, 1e-3);
    let swing = rest
        .iter()
        .flat_map(|a| [(a[0] - rest[0][0]).abs(), (a[1] - rest[0][1]).abs()])
        .fold(0.0, f64::max);
    let (d1, d2) = (apart(1e-3), apart(1e-4));
    eprintln!(
        "hand force against its J^T F as torques held over 1 ms: {d1:.3e} rad apart, over \
         0.1 ms: {d2:.3e} rad (swing {swing:.3} rad)"
    );
    assert!(swing > 0.1, "the arm must move: {swing}");
    // First order in the hold time: the held torques converge to the force's.
    assert!(d2 < 1e-5 && d1 / d2 > 7.0, "{d1} {d2}");
}

#[test]
fn the_arm_balance_closes_with_the_external_work() {
    // Valves moving, the pump running, a time-varying hand force and joint torques:
    // actuator work + external work = friction + end stops + change of the arm's energy.
    // The residual is the integrators' error on the quadratures against the states. The
    // Rosenbrock method (the default) treats the end stops (5e7 N/m) implicitly, so they are
    // stable, but never steps below 1/16 ms (its work bound): across an impact's kink its
    // steps sit at that floor, accepted above their error estimate, and the balance closes
    // to 0.8-2.5e-5 of the work involved whatever the tolerance (DP5 shrinks its step
    // instead). Where in the impact the floor steps fall sets the figure: with the spool
    // speed's error nominal at 100, 300, 1e3, 3e3 and 1e4 /s it was 3.6, 5.4, 11.7, 3.9 and
    // 3.8 mJ of 464 J at rtol 1e-6, and 3.6 mJ at 1e-9 (every step at the floor).
    for (method, tol, bound) in [
        (Method::Dopri5, 1e-6, 1e-6),
        (Method::Dopri5, 1e-9, 1e-6),
        (Method::Rosenbrock, 1e-6, 3e-5),
        (Method::Rosenbrock, 1e-9, 1e-5),
    ] {
        let mut p = Params {
            tolerance: tol,
            method,
            ..Params::default()
        };
        p.cylinder.coulomb = 20.0;
        let mut m = Plant::with_params(p);
        m.exit_initialization(0.0).unwrap();
        m.inputs.speed_command = 300.0;
        let mut t: f64 = 0.0;
        let mut worst: f64 = 0.0;
        for _ in 0..4000 {
            m.inputs.valve_command = [0.5 * (2.0 * PI * 0.7 * t).sin(), 0.6 * (2.0 * PI * t).cos()];
            m.inputs.loads = Loads {
                hand_force: [
                    50.0 * (2.0 * PI * 1.3 * t).sin(),
                    -30.0 + 40.0 * (7.0 * t).cos(),
                ],
                joint_torque: [4.0 * (3.0 * t).cos(), -2.0 * (5.0 * t).sin()],
            };
            m.do_step(t, 1e-3).unwrap();
            t += 1e-3;
            worst = worst.max(m.arm_energy_residual().abs());
        }
        let e = m.energies();
        let involved = [e.actuator, e.external, e.friction, e.end_stops]
            .iter()
            .map(|x| x.abs())
            .fold(m.arm_energy_change().abs(), f64::max);
        eprintln!(
            "{method:?} rtol {tol:e}: actuator {:.4} J, external {:.4} J, friction {:.4} J, end stops \
             {:.4} J, arm {:.4} J; largest |residual| {worst:.3e} J; {:?}",
            e.actuator,
            e.external,
            e.friction,
            e.end_stops,
            m.arm_energy_change(),
            m.solver.stats
        );
        assert!(e.external.abs() > 1.0 && e.friction > 1.0, "{e:?}");
        assert!(e.end_stops > 0.0, "a stop must be hit: {e:?}");
        assert!(
            worst <= bound * involved,
            "{method:?} {tol}: {worst} J of {involved} J"
        );
        // The oil's own balance is untouched by the loads.
        assert!(m.energy_residual().abs() < 1e-2 * e.pump);
        // The outputs show the same numbers.
        assert_eq!(get(&m, "energy.external_work"), e.external);
        assert_eq!(
            get(&m, "energy.arm_balance_residual"),
            m.arm_energy_residual()
        );
    }
}

#[test]
fn a_scaled_arm_starts_at_rest_and_its_outputs_follow_its_geometry() {
    let m = locked(scaled_arm);
    let d = m.derivatives();
    assert!(d[idx::QD[0]].abs() < 1e-9 && d[idx::QD[1]].abs() < 1e-9);
    // The rods are 1.5x as far out as HyQ's at the same angles.
    let h = locked(hyq);
    for i in 0..2 {
        assert!((m.out.cylinder_position[i] / h.out.cylinder_position[i] - 1.5).abs() < 1e-12);
    }
    let [x, y] = m.out.hand_position;
    let q = m.out.angle;
    let (l1, l2) = (0.35 * 1.5, 0.341 * 1.5);
    assert!((x - (l1 * q[0].sin() + l2 * (q[0] + q[1]).sin())).abs() < 1e-12);
    assert!((y + l1 * q[0].cos() + l2 * (q[0] + q[1]).cos()).abs() < 1e-12);
}
