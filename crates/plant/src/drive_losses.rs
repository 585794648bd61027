//! Losses of the servomotor and its inverter beyond the DC-equivalent machine's copper loss.
//!
//! The DC-equivalent machine of [`crate::motor`] draws `P = R i^2 + Kt i w` with `i = T / Kt`
//! (copper loss plus the electromagnetic power). This module adds, as functions of speed `w`
//! and current `i`:
//!
//! - **motor friction** (bearings, shaft seal): a Coulomb torque `Tf`, power `Tf |w|`;
//! - **motor iron loss** (stator hysteresis and eddy currents, the field turning at `p w`):
//!   `P_fe = kh |w| + ke w^2` (Steinmetz at constant flux: hysteresis ~ frequency, eddy ~
//!   frequency^2). Both friction and iron loss are drag torques on the shaft, `Tf + kh + ke |w|`
//!   (signed with `w`), which the motor's electromagnetic torque must also supply: they reach
//!   the bus through `Kt i w` and raise the current, and so the copper loss;
//! - **inverter conduction** (the two switches in the current path of the DC-equivalent
//!   bridge, each a threshold `V0` plus a slope resistance `r_on`):
//!   `P_cond = 2 (V0 |i| + r_on i^2)`;
//! - **inverter switching** (each of the two switching legs turns on and off once per PWM
//!   period; the datasheet's total switching energy `Ets` at `I_ref`, `V_ref`, scaled linearly
//!   in current and bus voltage, the usual first-order fit of the Eon/Eoff curves):
//!   `P_sw = 2 f_sw Ets (|i| / I_ref) (V_bus / V_ref)`.
//!
//! The inverter's losses come from the bus on top of the motor's terminal power; they do not
//! load the shaft. The plant's default is [`DriveLosses::BSM63N_CLASS`]; every coefficient at 0
//! ([`DriveLosses::NONE`]) gives the DC-equivalent model
//! exactly: no drag, no inverter loss (`tests` below).
//!
//! Data ([`DriveLosses::BSM63N_CLASS`]): the motor's Kt = 0.82 N m/A and R = 5.92 ohm are the
//! paper's (Table 1). The friction and iron coefficients are **assumed** for a 0.6 kW-class
//! servomotor (no Baldor loss data found): 1.6 W of friction and about 8 W of iron loss at
//! 3000 rpm, some 2 % of the rated power each. The inverter's devices: a 600 V, 10 A
//! trench/field-stop IGBT (Infineon IGB10N60T, VCE(sat) 1.5 V typ. at 10 A, 25 C; a threshold of
//! about 0.9 V and a slope of 0.06 ohm fit it) and a total switching energy of 0.49 mJ at
//! 12 A, 480 V (ST STGW12NB60H, Ets typ., 25 C); a 10 kHz PWM is **assumed**.

use serde::{Deserialize, Serialize};

/// Coefficients of the losses (all >= 0; all 0: the DC-equivalent model).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DriveLosses {
    /// Motor Coulomb friction torque, N m.
    pub friction_torque: f64,
    /// Iron loss, hysteresis coefficient, W per rad/s (= a drag torque, N m).
    pub iron_hysteresis: f64,
    /// Iron loss, eddy-current coefficient, W per (rad/s)^2 (= N m s/rad).
    pub iron_eddy: f64,
    /// Inverter switch threshold voltage, V.
    pub switch_threshold: f64,
    /// Inverter switch slope resistance, ohm.
    pub switch_resistance: f64,
    /// Total switching energy (on + off) of one switch at the reference point, J.
    pub switching_energy: f64,
    /// Current of the switching-energy reference point, A.
    pub switching_reference_current: f64,
    /// Voltage of the switching-energy reference point, V.
    pub switching_reference_voltage: f64,
    /// PWM switching frequency, Hz.
    pub switching_frequency: f64,
}

/// The loss terms at one instant, W.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LossTerms {
    pub copper: f64,
    pub iron: f64,
    pub friction: f64,
    pub conduction: f64,
    pub switching: f64,
}

impl LossTerms {
    /// The inverter's part (drawn from the bus on top of the motor's terminal power).
    #[inline]
    pub fn inverter(&self) -> f64 {
        self.conduction + self.switching
    }
}

/// Speed below which the Coulomb and hysteresis drags fade linearly to 0, rad/s: a
/// continuous drag through standstill (the pump turns one way; it only starts and stops).
const DRAG_FADE_SPEED: f64 = 1.0;

impl DriveLosses {
    /// The DC-equivalent model: no loss beyond the copper loss.
    pub const NONE: DriveLosses = DriveLosses {
        friction_torque: 0.0,
        iron_hysteresis: 0.0,
        iron_eddy: 0.0,
        switch_threshold: 0.0,
        switch_resistance: 0.0,
        switching_energy: 0.0,
        switching_reference_current: 10.0,
        switching_reference_voltage: 320.0,
        switching_frequency: 10e3,
    };

    /// A Baldor BSM63N-375AF-class motor on a 10 kHz IGBT inverter (sources and assumptions
    /// in the module documentation).
    pub const BSM63N_CLASS: DriveLosses = DriveLosses {
        friction_torque: 0.005,
        iron_hysteresis: 0.01,
        iron_eddy: 5e-5,
        switch_threshold: 0.9,
        switch_resistance: 0.06,
        switching_energy: 0.49e-3,
        switching_reference_current: 12.0,
        switching_reference_voltage: 480.0,
        switching_frequency: 10e3,
    };

    /// Drag torque of friction and iron loss on the shaft at speed `w`, N m (signed with `w`).
    #[inline]
    pub fn drag_torque(&self, w: f64) -> f64 {
        let fade = (w / DRAG_FADE_SPEED).clamp(-1.0, 1.0);
        (self.friction_torque + self.iron_hysteresis) * fade + self.iron_eddy * w
    }

    /// `d drag_torque / dw` at `w` (the stiff solver's Jacobian), N m s/rad.
    #[inline]
    pub fn drag_slope(&self, w: f64) -> f64 {
        let fading = if w.abs() < DRAG_FADE_SPEED {
            (self.friction_torque + self.iron_hysteresis) / DRAG_FADE_SPEED
        } else {
            0.0
        };
        fading + self.iron_eddy
    }

    /// The loss terms at speed `w`, current `i`, winding resistance `r`, bus voltage `v_bus`.
    #[inline]
    pub fn terms(&self, w: f64, i: f64, r: f64, v_bus: f64) -> LossTerms {
        let fade = (w / DRAG_FADE_SPEED).clamp(-1.0, 1.0);
        let ia = i.abs();
        LossTerms {
            copper: r * i * i,
            iron: (self.iron_hysteresis * fade + self.iron_eddy * w) * w,
            friction: self.friction_torque * fade * w,
            conduction: 2.0 * (self.switch_threshold * ia + self.switch_resistance * i * i),
            switching: 2.0
                * self.switching_frequency
                * self.switching_energy
                * (ia / self.switching_reference_current)
                * (v_bus / self.switching_reference_voltage),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 5.92;
    const V: f64 = 320.0;

    #[test]
    fn none_has_no_loss_but_copper() {
        let l = DriveLosses::NONE;
        for &(w, i) in &[(0.0, 0.0), (100.0, 2.0), (314.0, -3.0), (0.3, 10.0)] {
            let t = l.terms(w, i, R, V);
            assert_eq!(t.copper, R * i * i);
            assert_eq!(
                (t.iron, t.friction, t.conduction, t.switching),
                (0.0, 0.0, 0.0, 0.0)
            );
            assert_eq!(l.drag_torque(w), 0.0);
        }
    }

    #[test]
    fn copper_and_conduction_grow_with_current_squared_iron_with_speed() {
        let l = DriveLosses::BSM63N_CLASS;
        let a = l.terms(200.0, 2.0, R, V);
        let b = l.terms(200.0, 4.0, R, V);
        // copper ~ i^2, exactly
        assert!((b.copper / a.copper - 4.0).abs() < 1e-12);
        // conduction: the threshold part ~ |i|, the resistive ~ i^2
        let cond = |i: f64| 2.0 * (0.9 * i + 0.06 * i * i);
        assert!((b.conduction - cond(4.0)).abs() < 1e-12);
        // switching ~ |i| and ~ bus voltage, independent of speed
        assert!((b.switching / a.switching - 2.0).abs() < 1e-12);
        let c = l.terms(50.0, 2.0, R, 2.0 * V);
        assert!((c.switching / a.switching - 2.0).abs() < 1e-12);
        // iron and friction: independent of current, grow with speed, iron faster than linear
        assert_eq!((a.iron, a.friction), (b.iron, b.friction));
        let d = l.terms(400.0, 2.0, R, V);
        assert!((d.friction / a.friction - 2.0).abs() < 1e-12);
        assert!(d.iron / a.iron > 2.0 && d.iron / a.iron < 4.0);
        // the shaft's drag carries friction + iron: P = T_drag w
        assert!((l.drag_torque(200.0) * 200.0 - (a.iron + a.friction)).abs() < 1e-12);
        // every term is a loss, whichever way the current flows
        let n = l.terms(200.0, -4.0, R, V);
        assert_eq!(
            (n.copper, n.conduction, n.switching),
            (b.copper, b.conduction, b.switching)
        );
    }

    #[test]
    fn bsm63n_class_magnitudes() {
        let l = DriveLosses::BSM63N_CLASS;
        let w = 3000.0 * std::f64::consts::PI / 30.0;
        let t = l.terms(w, 0.0, R, V);
        // about 8 W iron and 1.6 W friction at 3000 rpm, no load
        assert!(t.iron > 7.0 && t.iron < 9.0, "{}", t.iron);
        assert!((t.friction - 0.005 * w).abs() < 1e-12);
        // at 2.55 A (the motor's 2.09 N m continuous rating): conduction + switching ~ 6.5 W
        let t = l.terms(w, 2.09 / 0.82, R, V);
        assert!(t.inverter() > 5.0 && t.inverter() < 8.0, "{}", t.inverter());
        // the drag fades through standstill, continuously
        assert_eq!(l.drag_torque(0.0), 0.0);
        assert!((l.drag_torque(0.5) - 0.5 * 0.015 - 0.5 * 5e-5).abs() < 1e-15);
    }
}
