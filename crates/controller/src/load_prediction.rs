//! Load prediction (eqs 24-26): the joint torques of the demanded motion from the arm
//! model (hanging mount, arm-parameters.md 1.5), turned into cylinder forces.

use arm_model::ArmParams;

/// Hydraulic force each cylinder must produce (`F = pa Ap - pb Ar`), eq 26:
/// `F_i = tau_i / (dxp/dq)_i + Kf v_i`, with tau from the inverse dynamics of the filtered
/// demand. The paper divides by the lever arm `l_i`; dividing by the signed `dxp/dq`
/// carries the elbow cylinder's reversed sense (virtual work: tau = F dxp/dq).
pub fn cylinder_forces(
    arm: &ArmParams,
    kf: f64,
    q: [f64; 2],
    qd: [f64; 2],
    qdd: [f64; 2],
    dxp_dq: [f64; 2],
    v: [f64; 2],
) -> [f64; 2] {
    let tau = arm.inverse_dynamics(q, qd, qdd);
    [
        tau[0] / dxp_dq[0] + kf * v[0],
        tau[1] / dxp_dq[1] + kf * v[1],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::JointKinematics;

    #[test]
    fn static_forces_hold_gravity() {
        let arm = ArmParams::default();
        let k = JointKinematics::both();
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
        let a = cylinder_forces(&arm, 0.0, q, [0.0; 2], [0.0; 2], d, [0.1, -0.2]);
        let b = cylinder_forces(&arm, 2500.0, q, [0.0; 2], [0.0; 2], d, [0.1, -0.2]);
        assert!((b[0] - a[0] - 250.0).abs() < 1e-9 && (b[1] - a[1] + 500.0).abs() < 1e-9);
    }
}
