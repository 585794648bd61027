//! The arm: two-link rigid-body dynamics and cylinder kinematics from `arm_model`
//! (Lagrange, eqs 24-25 with the hanging-mount gravity of arm-parameters.md 1.5), driven by
//! the two cylinders through their mounting triangles (joint torque `tau = F dxp/dq`) and
//! loaded from outside: `M(q) q'' + C + G = tau_cylinders + J^T F + tau_ext`, a force `F` on
//! the hand point in the world frame of [`ArmParams::hand_position`] and torques on the
//! joints, positive towards a positive angle.

use arm_model::{ArmParams, Body, CylinderMount, MountTerms, Pose};
use serde::{Deserialize, Serialize};

/// Where the cylinders are for a joint state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CylinderKinematics {
    /// Rod extension xp (m), 0..stroke inside the end stops.
    pub xp: [f64; 2],
    /// dxp/dq (m/rad), signed: + shoulder, - elbow.
    pub dxp_dq: [f64; 2],
    /// Rod speed v = dxp/dq * qd (m/s), extension positive.
    pub v: [f64; 2],
}

/// The arm and its two cylinder mounts, with their constants taken once ([`Body`],
/// [`MountTerms`]): every function of a state takes a [`Pose`] (two `sin_cos`), the rest
/// is products of those (angle sums), no further libm call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arm {
    pub body: ArmParams,
    pub mounts: [CylinderMount; 2],
    dynamics: Body,
    levers: [MountTerms; 2],
}

/// What acts on the arm from outside (the plant's load inputs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Loads {
    /// Force on the hand point, world frame (x horizontal, y up), N.
    pub hand_force: [f64; 2],
    /// Torques on the joints, positive towards a positive joint angle, N m.
    pub joint_torque: [f64; 2],
}

impl Arm {
    pub fn new(body: ArmParams, mounts: [CylinderMount; 2]) -> Self {
        Arm {
            body,
            mounts,
            dynamics: Body::new(body),
            levers: [MountTerms::new(&mounts[0]), MountTerms::new(&mounts[1])],
        }
    }

    /// The generalized forces of the loads at `pose`: `J^T F + tau_ext`, N m. Without a hand
    /// force the Jacobian is not evaluated (and the sum is the torques exactly).
    #[inline]
    pub fn load_torques(&self, pose: &Pose, loads: &Loads) -> [f64; 2] {
        let t = loads.joint_torque;
        if loads.hand_force == [0.0; 2] {
            return t;
        }
        let f = self.body.hand_force_torques_at(pose, loads.hand_force);
        [f[0] + t[0], f[1] + t[1]]
    }

    /// The cylinders at `pose` with the joint rates `qd`.
    #[inline]
    pub fn kinematics(&self, pose: &Pose, qd: [f64; 2]) -> CylinderKinematics {
        let l = [
            self.levers[0].at(pose.joint[0]),
            self.levers[1].at(pose.joint[1]),
        ];
        CylinderKinematics {
            xp: [l[0].extension, l[1].extension],
            dxp_dq: [l[0].dxp_dq, l[1].dxp_dq],
            v: [l[0].dxp_dq * qd[0], l[1].dxp_dq * qd[1]],
        }
    }

    /// Joint accelerations under the rod forces `f` (N, positive pushing out) and the
    /// loads' generalized forces `load` ([`Self::load_torques`]).
    #[inline]
    pub fn accelerations(
        &self,
        pose: &Pose,
        qd: [f64; 2],
        k: &CylinderKinematics,
        f: [f64; 2],
        load: [f64; 2],
    ) -> [f64; 2] {
        let tau = [f[0] * k.dxp_dq[0] + load[0], f[1] * k.dxp_dq[1] + load[1]];
        self.dynamics.forward_dynamics(pose, qd, tau)
    }

    /// Rod forces that hold the arm still at `q` under gravity and the loads (statics:
    /// `F dxp/dq = G(q) - J^T F_hand - tau_ext`).
    pub fn holding_forces(&self, q: [f64; 2], loads: &Loads) -> [f64; 2] {
        let pose = Pose::new(q);
        let g = self.dynamics.gravity(&pose);
        let l = self.load_torques(&pose, loads);
        let k = self.kinematics(&pose, [0.0; 2]);
        [(g[0] - l[0]) / k.dxp_dq[0], (g[1] - l[1]) / k.dxp_dq[1]]
    }

    /// Mechanical energy (kinetic + potential) of the arm, J.
    pub fn energy(&self, q: [f64; 2], qd: [f64; 2]) -> f64 {
        let pose = Pose::new(q);
        self.body.kinetic_energy_at(&pose, qd) + self.dynamics.potential_energy(&pose)
    }
}
