//! The servomotor (Baldor BSM63N-375AF) and its drive, turning the pump.
//!
//! Drive: a PI speed loop `T* = Kp (w_cmd - w) + I`, `I' = Ki (w_cmd - w)` (wc = 40 Hz,
//! arm-parameters.md 1.6, **assumed** design), with conditional-integration anti-windup at
//! the torque limit. The current loop (1 kHz, tau_e = L/R = 0.23 ms) is taken as ideal:
//! the torque follows `T*` within the limit `|T| <= Kt i_max = 8.28 Nm`, reduced further
//! where the back-EMF leaves less than `R i_max` of the 320 V bus (DC-equivalent model,
//! `ke = Kt`; it only binds near 3000 rpm).
//! Mechanics: `J w' = T - T_pump`, `T_pump = Dp PS / eta_hm + b w` (pump viscous
//! 0.0002 Nm s/rad from Table 1, eta_hm = 0.9 **assumed**), `J` = motor + pump + coupling.
//! Speed limits: the pump cannot turn backwards (w >= 0) and is rated to 3000 rpm.
//! Electrical power of the DC-equivalent machine: `P = R i^2 + Kt i w`, `i = T / Kt`, plus
//! the drive's further losses ([`crate::drive_losses`]): friction and iron loss as a drag
//! torque the motor also supplies, the inverter's conduction and switching from the bus.

use crate::drive_losses::{DriveLosses, LossTerms};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MotorParams {
    /// Inertia of motor, pump and coupling, kg m^2.
    pub inertia: f64,
    /// Torque constant (= back-EMF constant), N m/A.
    pub kt: f64,
    /// Winding resistance, ohm.
    pub resistance: f64,
    /// Drive current limit, A.
    pub current_limit: f64,
    /// DC bus voltage, V.
    pub bus_voltage: f64,
    /// Maximum speed (pump rating), rad/s.
    pub speed_max: f64,
    /// Speed loop proportional gain, N m s/rad.
    pub kp: f64,
    /// Speed loop integral gain, N m/rad.
    pub ki: f64,
    /// Pump viscous friction, N m s/rad.
    pub pump_viscous: f64,
    /// Pump hydro-mechanical efficiency.
    pub eta_hm: f64,
    /// Motor and inverter losses beyond the copper loss ([`DriveLosses::NONE`]: none).
    pub losses: DriveLosses,
}

/// What the motor does at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotorState {
    /// Shaft speed derivative, rad/s^2.
    pub dw: f64,
    /// Speed-loop integrator derivative, N m/s.
    pub di: f64,
    /// Motor torque, N m.
    pub torque: f64,
    /// Motor current, A.
    pub current: f64,
    /// Electrical power drawn from the bus, W.
    pub electrical_power: f64,
    /// Its loss terms, W.
    pub losses: LossTerms,
}

impl MotorParams {
    /// Torque the pump needs at supply pressure `ps` and speed `w`.
    #[inline]
    pub fn pump_torque(&self, displacement: f64, ps: f64, w: f64) -> f64 {
        let hydraulic = displacement * ps;
        // losses always add to the torque the shaft must give
        let t = if hydraulic >= 0.0 {
            hydraulic / self.eta_hm
        } else {
            hydraulic * self.eta_hm
        };
        t + self.pump_viscous * w
    }

    /// Torque limit at speed `w`: current limit, and what the bus voltage leaves.
    #[inline]
    pub fn torque_limit(&self, w: f64) -> f64 {
        let by_voltage = self.kt * (self.bus_voltage - self.kt * w.max(0.0)) / self.resistance;
        (self.kt * self.current_limit).min(by_voltage).max(0.0)
    }

    /// The speed command as the drive accepts it: 0..speed_max.
    #[inline]
    pub fn clamp_command(&self, w_cmd: f64) -> f64 {
        if w_cmd.is_nan() {
            0.0
        } else {
            w_cmd.clamp(0.0, self.speed_max)
        }
    }

    /// Speed loop, torque limit and shaft dynamics for command `w_cmd`, speed `w`,
    /// integrator state `integ` and pump load torque `load`.
    #[inline]
    pub fn evaluate(&self, w_cmd: f64, w: f64, integ: f64, load: f64) -> MotorState {
        let w_cmd = self.clamp_command(w_cmd);
        let err = w_cmd - w;
        let t_unsat = self.kp * err + integ;
        let t_lim = self.torque_limit(w);
        let torque = t_unsat.clamp(-t_lim, t_lim);
        // conditional integration: stop integrating into the limit
        let saturated = (t_unsat > t_lim && err > 0.0) || (t_unsat < -t_lim && err < 0.0);
        let di = if saturated { 0.0 } else { self.ki * err };
        let mut dw = (torque - load - self.losses.drag_torque(w)) / self.inertia;
        // one-way pump and speed rating: the shaft stops at the limits
        if (w <= 0.0 && dw < 0.0) || (w >= self.speed_max && dw > 0.0) {
            dw = 0.0;
        }
        let current = torque / self.kt;
        let losses = self
            .losses
            .terms(w, current, self.resistance, self.bus_voltage);
        MotorState {
            dw,
            di,
            torque,
            current,
            electrical_power: losses.copper + self.kt * current * w + losses.inverter(),
            losses,
        }
    }

    /// Steady state at speed `w` against load `load`: the integrator value that holds it
    /// (the motor's own drag included).
    pub fn steady_integrator(&self, w: f64, load: f64) -> f64 {
        let t = load + self.losses.drag_torque(w);
        t.clamp(-self.torque_limit(w), self.torque_limit(w))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// The default drive (arm-parameters.md 1.1, 1.6).
    pub(crate) fn baldor() -> MotorParams {
        crate::params::Params::DEFAULT.motor
    }

    #[test]
    fn torque_limit_and_voltage() {
        let m = baldor();
        assert!((m.torque_limit(0.0) - 8.282).abs() < 1e-9);
        // at 3000 rpm the bus still leaves > 10.1 A (arm-parameters.md 1.6: 318 V needed)
        assert!((m.torque_limit(m.speed_max) - 8.282).abs() < 1e-9);
        assert!(m.torque_limit(380.0) < 8.0);
    }

    #[test]
    fn speed_loop_reaches_command_and_holds_it() {
        // integrate motor + constant load with a fine explicit Euler step
        let m = baldor();
        let dp = 3.14e-6 / (2.0 * PI);
        let load = m.pump_torque(dp, 38e5, 0.0);
        let (mut w, mut i) = (0.0, m.steady_integrator(0.0, load));
        let h = 1e-6;
        let mut peak_torque: f64 = 0.0;
        for _ in 0..200_000 {
            let s = m.evaluate(200.0, w, i, m.pump_torque(dp, 38e5, w));
            peak_torque = peak_torque.max(s.torque.abs());
            w += h * s.dw;
            i += h * s.di;
        }
        assert!((w - 200.0).abs() < 0.01, "{w}");
        assert!(peak_torque <= m.torque_limit(0.0) + 1e-12);
        // steady electrical power = mechanical + copper loss, > pump hydraulic power
        let s = m.evaluate(200.0, w, i, m.pump_torque(dp, 38e5, w));
        assert!(s.electrical_power > dp * 38e5 * w);
        // the motor supplies the pump and its own drag (friction, iron loss)
        let drag = m.losses.drag_torque(w);
        assert!(drag > 0.01, "{drag}");
        assert!((s.torque - m.pump_torque(dp, 38e5, w) - drag).abs() < 1e-3);
    }

    #[test]
    fn pump_never_turns_backwards() {
        let m = baldor();
        let s = m.evaluate(0.0, 0.0, 0.0, 5.0);
        assert_eq!(s.dw, 0.0);
        assert_eq!(m.clamp_command(-5.0), 0.0);
        assert_eq!(m.clamp_command(1e9), m.speed_max);
        assert_eq!(m.clamp_command(f64::NAN), 0.0);
    }

    #[test]
    fn without_losses_the_dc_equivalent_model_exactly() {
        let m = MotorParams {
            losses: DriveLosses::NONE,
            ..baldor()
        };
        let dp = 3.14e-6 / (2.0 * PI);
        for &w in &[0.0, 0.4, 37.0, 120.0, 314.0] {
            for &(cmd, integ) in &[(0.0, 0.0), (150.0, 1.2), (300.0, -0.5), (20.0, 9.0)] {
                let load = m.pump_torque(dp, 40e5, w);
                let s = m.evaluate(cmd, w, integ, load);
                // the formulas of the DC-equivalent model, bit for bit
                let i = s.torque / m.kt;
                assert_eq!(s.current, i);
                assert_eq!(s.electrical_power, m.resistance * i * i + m.kt * i * w);
                let dw = (s.torque - load) / m.inertia;
                if !((w <= 0.0 && dw < 0.0) || (w >= m.speed_max && dw > 0.0)) {
                    assert_eq!(s.dw, dw);
                }
                assert_eq!(s.losses.copper, m.resistance * i * i);
                assert_eq!(s.losses.inverter() + s.losses.iron + s.losses.friction, 0.0);
            }
            assert_eq!(m.steady_integrator(w, 1.7), 1.7);
        }
    }

    #[test]
    fn with_losses_the_bus_pays_every_loss_in_steady_state() {
        let m = baldor();
        assert_eq!(m.losses, DriveLosses::BSM63N_CLASS, "the default");
        let dp = 3.14e-6 / (2.0 * PI);
        let ideal = MotorParams {
            losses: DriveLosses::NONE,
            ..baldor()
        };
        for &(w, ps) in &[(100.0, 20e5), (200.0, 38e5), (300.0, 60e5)] {
            let load = m.pump_torque(dp, ps, w);
            let integ = m.steady_integrator(w, load);
            let s = m.evaluate(w, w, integ, load);
            // steady: the motor supplies the pump and its own drag
            assert!(s.dw.abs() < 1e-9, "{}", s.dw);
            assert!((s.torque - load - m.losses.drag_torque(w)).abs() < 1e-12);
            // bus power = pump shaft power + copper + iron + friction + inverter
            let l = s.losses;
            let sum = load * w + l.copper + l.iron + l.friction + l.conduction + l.switching;
            assert!(
                (s.electrical_power - sum).abs() < 1e-9 * sum,
                "{} {}",
                s.electrical_power,
                sum
            );
            // and more than the DC-equivalent drive draws for the same pump
            let d = ideal.evaluate(w, w, ideal.steady_integrator(w, load), load);
            assert!(s.electrical_power > d.electrical_power + l.inverter());
        }
    }
}
