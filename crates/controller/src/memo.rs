//! A one-entry memo of a pure function of `f64`s, keyed by their bits.
//!
//! `CoSimModel::do_step` (the model stepped directly, as the system model does) evaluates the
//! control law twice per 1 ms step: at the sample instant it processes (the inputs just set)
//! and at the pending instant it ends on. (Through the FMI layer each instant is evaluated
//! once, pending.rs; there the memos rarely hit.) Between the pending
//! evaluation and the next step's first one the demand filters do not move, so what depends
//! only on their states and the parameters (the cylinder kinematics, the inverse dynamics,
//! the filter discretisation) is the same computation on the same numbers; and within a
//! step the inputs stay as set, so the feedback errors' cylinder positions are too. A memo returns
//! the earlier result when every argument has the same bits (so -0.0 and 0.0, or NaNs, are
//! never taken for each other): bit-for-bit what computing it again gives.
//!
//! A cache, not state: it is left out of serialization (an FMU state restores with it empty),
//! never makes two controllers unequal, and a clone keeps an entry that still matches its key.

use crate::demand_filter::Discretisation;
use crate::feedforward::{Actuator, AxisDemand, Prediction, Pressures};
use arm_model::{ArmParams, Body};
use std::cell::Cell;
use std::fmt;

/// The last key (`N` bit patterns) and the value computed from it.
///
/// Key and value sit in separate cells and the key is compared in place, element by
/// element: through the FMI layer most look-ups miss (pending.rs), and a miss is then decided
/// by the first element (a filter state or an angle, new every sample) without copying the
/// entry out and back (a `Cell<Option<(key, value)>>` copied 130-210 bytes twice per call:
/// about 0.7 k instructions per evaluation, a quarter of it).
#[derive(Clone)]
pub struct Memo<const N: usize, V: Copy> {
    key: Cell<[u64; N]>,
    value: Cell<Option<V>>,
}

impl<const N: usize, V: Copy> Memo<N, V> {
    /// `f()` for the arguments `key`, computed only if the last call had other bits.
    #[inline]
    pub fn get(&self, key: [f64; N], f: impl FnOnce() -> V) -> V {
        let bits = key.map(f64::to_bits);
        let cells: &Cell<[u64]> = &self.key;
        let same = cells
            .as_slice_of_cells()
            .iter()
            .zip(&bits)
            .all(|(c, &b)| c.get() == b);
        if same {
            if let Some(v) = self.value.get() {
                return v;
            }
        }
        let v = f();
        self.key.set(bits);
        self.value.set(Some(v));
        v
    }

    /// Forgets the entry (when something outside the key changes, e.g. the kinematics).
    pub fn clear(&self) {
        self.value.set(None);
    }
}

impl<const N: usize, V: Copy> Default for Memo<N, V> {
    fn default() -> Self {
        Memo {
            key: Cell::new([0; N]),
            value: Cell::new(None),
        }
    }
}

/// A cache never makes two models differ.
impl<const N: usize, V: Copy> PartialEq for Memo<N, V> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl<const N: usize, V: Copy> fmt::Debug for Memo<N, V> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Memo")
    }
}

/// The controller's memos (cleared, by a new value, when the kinematics are set).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Memos {
    /// The cylinder kinematics and forces of the filter states (`dxp/dq`, force), of the
    /// last evaluation: the next step's first evaluation has the same filter states (memo.rs).
    pub forces: Memo<FORCE_KEY, ([f64; 2], [f64; 2])>,
    /// The feedback errors of the last evaluation (compared and measured angles): a step's
    /// pending evaluation has the inputs of its first one.
    pub errors: Memo<4, [f64; 2]>,
    /// The feed-forward of the last evaluation (its demands and parameters): it follows from
    /// the filter states like the forces.
    pub prediction: Memo<16, Prediction<2>>,
    /// The dPS/dt estimate's decay of the last evaluation (sample period, time constant).
    pub rate_decay: Memo<2, Option<f64>>,
    /// The filter discretisation of the last sample (bandwidth, sample period).
    pub discretisation: Memo<2, Discretisation>,
    /// The arm's body (its CoG angle's `sin_cos`) of the last load prediction's CoG angle,
    /// for [`arm_model::Body::with_params`]: the angle is a parameter, where a payload
    /// estimate changes the masses of every prediction.
    pub body: Memo<1, Body>,
}

/// The arguments of the load prediction: q, qd, qdd, hand force, Kf, the arm parameters.
pub const FORCE_KEY: usize = 9 + 12;

/// Every argument of [`crate::feedforward::predict`], destructured like [`force_key`]'s;
/// `limits`: floor, margin, rest speed, ceiling.
pub fn prediction_key(
    acts: &[Actuator; 2],
    p: &Pressures,
    d: &[AxisDemand; 2],
    limits: [f64; 4],
) -> [f64; 16] {
    let [Actuator {
        ap: ap0,
        ar: ar0,
        kv: kv0,
    }, Actuator {
        ap: ap1,
        ar: ar1,
        kv: kv1,
    }] = *acts;
    let Pressures { pr, pth } = *p;
    let [AxisDemand { v: v0, force: f0 }, AxisDemand { v: v1, force: f1 }] = *d;
    let [floor, margin, rest, ceiling] = limits;
    [
        v0, v1, f0, f1, ap0, ar0, kv0, ap1, ar1, kv1, pr, pth, floor, margin, rest, ceiling,
    ]
}

/// Every argument of [`crate::load_prediction::cylinder_forces`] (the kinematics aside:
/// fixed after initialisation, the memos are cleared when they are set), for the memo's key.
pub fn force_key(arm: &ArmParams, kf: f64, z: [[f64; 2]; 3], f: [f64; 2]) -> [f64; FORCE_KEY] {
    // Destructured, so that a new arm parameter cannot be left out of the key.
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
    let [q, qd, qdd] = z;
    [
        q[0], q[1], qd[0], qd[1], qdd[0], qdd[1], f[0], f[1], kf, m1, i1, c1, eps_m1, l1, m2, i2,
        c2, l2, m3, i3, g,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recomputes_only_on_other_bits() {
        let m = Memo::<2, f64>::default();
        let calls = Cell::new(0);
        let f = |x: f64| {
            calls.set(calls.get() + 1);
            x.sin()
        };
        assert_eq!(m.get([1.0, 2.0], || f(1.0)), 1f64.sin());
        assert_eq!(m.get([1.0, 2.0], || f(1.0)), 1f64.sin());
        assert_eq!(calls.get(), 1);
        // -0.0 == 0.0, but sin keeps the sign: a different key.
        assert_eq!(m.get([0.0, 2.0], || f(0.0)).to_bits(), 0f64.to_bits());
        assert_eq!(m.get([-0.0, 2.0], || f(-0.0)).to_bits(), (-0f64).to_bits());
        assert_eq!(calls.get(), 3);
        m.clear();
        m.get([-0.0, 2.0], || f(-0.0));
        assert_eq!(calls.get(), 4);
    }
}
