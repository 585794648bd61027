//! Load prediction (eqs 24-26): the joint torques of the demanded motion from the arm
//! model (hanging mount, arm-parameters.md 1.5), less what a known force on the hand
//! supplies, turned into cylinder forces.

use arm_model::ArmParams;

/// The largest hand force component the prediction takes, N (the declared range of
/// `hand.force_x/y`): a larger one is clamped to it, so that no finite input makes a
/// prediction overflow.
pub const HAND_FORCE_LIMIT: f64 = 1e6;

/// Hydraulic force each cylinder must produce (`F = pa Ap - pb Ar`), eq 26:
/// `F_i = tau_i / (dxp/dq)_i + Kf v_i` (`v_i = (dxp/dq)_i qd_i`), with the actuator torques of the filtered demand
/// under the hand force `f` (world frame: x horizontal, y up, N):
/// `tau = M qdd + C + G - J^T f` (`M qdd + C + G = tau + J^T f`: a force pushing the hand
/// the way the arm moves takes load off the cylinders). The paper divides by the lever arm
/// `l_i`; dividing by the signed `dxp/dq` carries the elbow cylinder's reversed sense
/// (virtual work: tau = F dxp/dq).
pub fn cylinder_forces(
    arm: &ArmParams,
    kf: f64,
    q: [f64; 2],
    qd: [f64; 2],
    qdd: [f64; 2],
    dxp_dq: [f64; 2],
    f: [f64; 2],
) -> [f64; 2] {
    let (tau, jtf) = torques(arm, q, qd, qdd, f);
    std::array::from_fn(|i| (tau[i] - jtf[i]) / dxp_dq[i] + kf * (dxp_dq[i] * qd[i]))
}

/// `(M qdd + C + G, J^T f)`: arm-model's [`ArmParams::inverse_dynamics`] and
/// [`ArmParams::hand_force_torques`] with each sine and cosine taken once. Apart, the two
/// take `sin q1` and `sin(q1 + q2)` twice (each is a libm call, about 90 instructions, and a
/// fifth of the controller's evaluation went to its 12 such calls). The same expressions in
/// the same order, so bit for bit theirs (`tests::torques_are_arm_models_bit_for_bit`).
fn torques(
    arm: &ArmParams,
    q: [f64; 2],
    qd: [f64; 2],
    qdd: [f64; 2],
    f: [f64; 2],
) -> ([f64; 2], [f64; 2]) {
    let ArmParams {
        m1,
        i1,
        c1,
        eps_m1,
        l1,
        m2,
        i2,
        c2,
        l2,
        m3,
        i3,
        g,
    } = *arm;
    let s = q[0] + q[1];
    let (sin1, cos1) = q[0].sin_cos();
    let (sin2, cos2) = q[1].sin_cos();
    let (sin12, cos12) = s.sin_cos();
    // mass_matrix
    let moment = m2 * c2 + m3 * l2;
    let j2 = i2 + i3 + m2 * c2 * c2 + m3 * l2 * l2;
    let h = l1 * moment * cos2;
    let m11 = i1 + m1 * c1 * c1 + (m2 + m3) * l1 * l1 + j2 + 2.0 * h;
    let m12 = j2 + h;
    // coriolis
    let sc = l1 * moment * sin2;
    let c = [
        -sc * (qd[1] * qd[1] + 2.0 * qd[0] * qd[1]),
        sc * qd[0] * qd[0],
    ];
    // gravity
    let g2 = g * moment * sin12;
    let g1 = g * (m1 * c1 * (q[0] + eps_m1).sin() + (m2 + m3) * l1 * sin1) + g2;
    let tau = [
        m11 * qdd[0] + m12 * qdd[1] + c[0] + g1,
        m12 * qdd[0] + j2 * qdd[1] + c[1] + g2,
    ];
    // hand_jacobian, then J^T f
    let (jc, js) = (l2 * cos12, l2 * sin12);
    let j = [[l1 * cos1 + jc, jc], [l1 * sin1 + js, js]];
    let jtf = [
        j[0][0] * f[0] + j[1][0] * f[1],
        j[0][1] * f[0] + j[1][1] * f[1],
    ];
    (tau, jtf)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::JointKinematics;

    use proptest::prelude::*;

    proptest! {
        /// The shared-trigonometry torques are arm-model's, to the bit, for any arm and motion.
        #[test]
        fn torques_are_arm_models_bit_for_bit(
            p in proptest::array::uniform12(0.0..3.0f64),
            q in proptest::array::uniform2(-4.0..4.0f64),
            qd in proptest::array::uniform2(-20.0..20.0f64),
            qdd in proptest::array::uniform2(-500.0..500.0f64),
            f in proptest::array::uniform2(-1e3..1e3f64),
        ) {
            let arm = ArmParams {
                m1: p[0], i1: p[1], c1: p[2], eps_m1: p[3] - 1.5, l1: p[4], m2: p[5],
                i2: p[6], c2: p[7], l2: p[8], m3: p[9], i3: p[10], g: p[11] * 4.0,
            };
            let (tau, jtf) = torques(&arm, q, qd, qdd, f);
            let (want_tau, want_jtf) = (arm.inverse_dynamics(q, qd, qdd), arm.hand_force_torques(q, f));
            for i in 0..2 {
                prop_assert_eq!(tau[i].to_bits(), want_tau[i].to_bits());
                prop_assert_eq!(jtf[i].to_bits(), want_jtf[i].to_bits());
            }
        }
    }

    #[test]
    fn static_forces_hold_gravity() {
        let arm = ArmParams::default();
        let k = JointKinematics::hyq();
        let q = [-30f64.to_radians(), 90f64.to_radians()];
        let d = [k[0].dxp_dq(q[0]), k[1].dxp_dq(q[1])];
        let f = cylinder_forces(&arm, 2500.0, q, [0.0; 2], [0.0; 2], d, [0.0; 2]);
        // Forearm at 60 deg from down: G2 = 9.81*0.881*0.1254*sin(60 deg) = 0.9386 N m,
        // over the elbow's dxp/dq = -44.7 mm: F2 = -21.0 N (the cylinder pulls).
        assert!((f[1] + 0.9386 / 0.0447).abs() < 0.1, "{}", f[1]);
        // Shoulder: G1 = 9.81 [2.638*0.153 sin(-20.12 deg) + 0.881*0.35 sin(-30 deg)
        //   + 0.1105 sin(60 deg)] = 9.81 (-0.1388 - 0.1542 + 0.0957) = -1.935 N m, over
        // dxp/dq = +43.2 mm: F1 = -44.8 N (the arm, raised backwards, pulls its cylinder out).
        assert!((f[0] + 44.8).abs() < 0.3, "{}", f[0]);
        // Virtual work: F dxp/dq gives back the holding torques.
        let g = arm.gravity(q);
        assert!((f[0] * d[0] - g[0]).abs() < 1e-9 && (f[1] * d[1] - g[1]).abs() < 1e-9);
    }

    #[test]
    fn damping_adds_kf_v() {
        let arm = ArmParams::default();
        let q = [0.0, 1.5];
        let d = [0.0437, -0.0447];
        // v = d qd = [0.1, -0.2] m/s.
        let qd = [0.1 / d[0], -0.2 / d[1]];
        let a = cylinder_forces(&arm, 0.0, q, qd, [0.0; 2], d, [0.0; 2]);
        let b = cylinder_forces(&arm, 2500.0, q, qd, [0.0; 2], d, [0.0; 2]);
        assert!((b[0] - a[0] - 250.0).abs() < 1e-9 && (b[1] - a[1] + 500.0).abs() < 1e-9);
    }

    #[test]
    fn a_downward_hand_force_loads_like_a_hand_mass() {
        // A weight m g on the hand and a force (0, -m g) on it load the cylinders alike
        // (the gravity code against J^T f), in any static pose.
        let k = JointKinematics::hyq();
        let m = 1.7;
        let heavy = ArmParams {
            m3: m,
            ..ArmParams::default()
        };
        let light = ArmParams::default();
        for q in [[-0.5, 1.6], [0.3, 0.4], [-1.0, 2.2]] {
            let d = [k[0].dxp_dq(q[0]), k[1].dxp_dq(q[1])];
            let z = [0.0; 2];
            let a = cylinder_forces(&heavy, 2500.0, q, z, z, d, z);
            let b = cylinder_forces(&light, 2500.0, q, z, z, d, [0.0, -m * light.g]);
            for i in 0..2 {
                assert!(
                    (a[i] - b[i]).abs() < 1e-9 * a[i].abs().max(1.0),
                    "{q:?}: {a:?} {b:?}"
                );
            }
        }
        // Upper arm hanging, forearm horizontal forward: a force along the forearm (+x)
        // turns the shoulder only, by L1 Fx, and the cylinder force changes by -L1 Fx / dxp/dq.
        let q = [0.0, std::f64::consts::FRAC_PI_2];
        let d = [k[0].dxp_dq(q[0]), k[1].dxp_dq(q[1])];
        let z = [0.0; 2];
        let a = cylinder_forces(&light, 0.0, q, z, z, d, z);
        let b = cylinder_forces(&light, 0.0, q, z, z, d, [100.0, 0.0]);
        assert!(
            (b[0] - a[0] + 0.35 * 100.0 / d[0]).abs() < 1e-9,
            "{a:?} {b:?}"
        );
        assert!((b[1] - a[1]).abs() < 1e-9, "{a:?} {b:?}");
    }
}
