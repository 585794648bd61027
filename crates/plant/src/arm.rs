//! The arm: two-link rigid-body dynamics and cylinder kinematics from `arm_model`
//! (Lagrange, eqs 24-25 with the hanging-mount gravity of arm-parameters.md 1.5), driven by
//! the two cylinders through their mounting triangles: joint torque `tau = F dxp/dq`.

use arm_model::{ArmParams, CylinderMount};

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

/// The arm and its two cylinder mounts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arm {
    pub body: ArmParams,
    pub mounts: [CylinderMount; 2],
}

impl Arm {
    /// The HyQ limb with a point-mass hand of `hand_mass` kg at the forearm's end.
    pub fn hyq(hand_mass: f64) -> Self {
        Arm {
            body: ArmParams {
                m3: hand_mass,
                ..ArmParams::default()
            },
            mounts: [CylinderMount::shoulder(), CylinderMount::elbow()],
        }
    }

    #[inline]
    pub fn kinematics(&self, q: [f64; 2], qd: [f64; 2]) -> CylinderKinematics {
        let mut k = CylinderKinematics::default();
        for i in 0..2 {
            k.xp[i] = self.mounts[i].extension(q[i]);
            k.dxp_dq[i] = self.mounts[i].dxp_dq(q[i]);
            k.v[i] = k.dxp_dq[i] * qd[i];
        }
        k
    }

    /// Joint accelerations under the rod forces `f` (N, positive pushing out).
    #[inline]
    pub fn accelerations(
        &self,
        q: [f64; 2],
        qd: [f64; 2],
        k: &CylinderKinematics,
        f: [f64; 2],
    ) -> [f64; 2] {
        let tau = [f[0] * k.dxp_dq[0], f[1] * k.dxp_dq[1]];
        self.body.forward_dynamics(q, qd, tau)
    }

    /// Rod forces that hold the arm still at `q` (statics: `F = G(q) / (dxp/dq)`).
    pub fn holding_forces(&self, q: [f64; 2]) -> [f64; 2] {
        let g = self.body.gravity(q);
        [
            g[0] / self.mounts[0].dxp_dq(q[0]),
            g[1] / self.mounts[1].dxp_dq(q[1]),
        ]
    }

    /// Mechanical energy (kinetic + potential) of the arm, J.
    pub fn energy(&self, q: [f64; 2], qd: [f64; 2]) -> f64 {
        self.body.kinetic_energy(q, qd) + self.body.potential_energy(q)
    }
}
