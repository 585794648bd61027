//! Feedback (eqs 21-22): PI on each valve, P on the motor through the master actuator.
//! Errors are cylinder positions in metres, `e = yd - y` (extension positive).

use crate::feedforward::sign;

use crate::params::PiGains;
use serde::{Deserialize, Serialize};

/// Bound of the integral term, in valve opening: one full opening. Conditional integration
/// already stops windup while the command saturates; the bound also caps the integral when
/// no saturation can occur (Kp = 0, or the valve far off its target for long).
pub const INTEGRAL_LIMIT: f64 = 1.0;

/// One valve's PI loop. The state is the integral term itself, `Ki * integral(e)` (in
/// valve opening), so tuning Ki between steps changes its rate, never its value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ValvePi {
    pub integral: f64,
}

/// A valve command before and after saturation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValveCommand {
    pub unsaturated: f64,
    pub command: f64,
}

impl ValvePi {
    /// Eq 22: `x = x_ff + Kp e + Ki integral(e)`, saturated to -1..1.
    pub fn command(&self, x_ff: f64, gains: &PiGains, e: f64) -> ValveCommand {
        let u = x_ff + gains.kp * e + self.integral;
        ValveCommand {
            unsaturated: u,
            command: u.clamp(-1.0, 1.0),
        }
    }

    /// Integrate the error over one sample (forward Euler), by conditional integration:
    /// not while the unsaturated command is beyond a limit and the error pushes it further.
    pub fn advance(&mut self, cmd: &ValveCommand, gains: &PiGains, e: f64, ts: f64) {
        let winding_up = (cmd.unsaturated > 1.0 && e > 0.0) || (cmd.unsaturated < -1.0 && e < 0.0);
        if !winding_up {
            self.integral =
                (self.integral + gains.ki * e * ts).clamp(-INTEGRAL_LIMIT, INTEGRAL_LIMIT);
        }
    }
}

/// Eq 21: `w = w_ff + Kp_motor e_j sgn(x_j)` with the master's valve command x_j (its sign
/// says which chamber the pump flow reaches), clamped to 0..w_max.
pub fn motor_speed_command(w_ff: f64, kp_motor: f64, e_j: f64, x_j: f64, max_speed: f64) -> f64 {
    (w_ff + kp_motor * e_j * sign(x_j)).clamp(0.0, max_speed)
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: PiGains = PiGains { kp: 70.0, ki: 10.0 };

    #[test]
    fn pi_law_and_saturation() {
        let pi = ValvePi { integral: 0.05 };
        // 0.2 + 70 * 0.004 + 0.05 = 0.53
        let c = pi.command(0.2, &G, 0.004);
        assert!((c.command - 0.53).abs() < 1e-15);
        let c = pi.command(0.0, &G, 0.02); // 1.4 + 0.05
        assert_eq!(c.command, 1.0);
        assert!((c.unsaturated - 1.45).abs() < 1e-15);
    }

    #[test]
    fn conditional_integration_stops_windup() {
        let mut pi = ValvePi::default();
        let e = 0.02; // 20 mm: 70 * 0.02 = 1.4, saturated
        for _ in 0..10_000 {
            let c = pi.command(0.0, &G, e);
            pi.advance(&c, &G, e, 1e-3);
        }
        assert_eq!(
            pi.integral, 0.0,
            "no integration while saturated and pushing outwards"
        );
        // Inside the limits it integrates: 10 s of 1 mm error at Ki = 10 gives 0.1.
        let e = 0.001;
        for _ in 0..10_000 {
            let c = pi.command(0.0, &G, e);
            pi.advance(&c, &G, e, 1e-3);
        }
        assert!((pi.integral - 0.1).abs() < 1e-9, "{}", pi.integral);
        // Saturated but the error pulls back inwards: it integrates (unwinds).
        let mut pi = ValvePi { integral: 0.5 };
        let c = pi.command(1.0, &G, -0.001);
        assert!(c.unsaturated > 1.0);
        pi.advance(&c, &G, -0.001, 1e-3);
        assert!((pi.integral - (0.5 - 1e-5)).abs() < 1e-15);
        // The integral term is bounded even with Kp = 0.
        let g = PiGains { kp: 0.0, ki: 1e3 };
        let mut pi = ValvePi::default();
        for _ in 0..1000 {
            let c = pi.command(0.0, &g, 0.01);
            pi.advance(&c, &g, 0.01, 1e-3);
        }
        assert!(pi.integral <= INTEGRAL_LIMIT);
    }

    #[test]
    fn motor_feedback_follows_the_master_valve_direction() {
        // Master extending (x > 0) and lagging (e > 0): more flow. 100 + 3000 * 0.002 = 106.
        assert_eq!(motor_speed_command(100.0, 3000.0, 0.002, 1.0, 314.0), 106.0);
        // Master retracting (x < 0) and lagging (e < 0): more flow too.
        assert_eq!(
            motor_speed_command(100.0, 3000.0, -0.002, -0.3, 314.0),
            106.0
        );
        // Ahead while retracting: less flow, never negative, never above the limit.
        assert_eq!(motor_speed_command(100.0, 3000.0, 0.05, -1.0, 314.0), 0.0);
        assert_eq!(motor_speed_command(300.0, 3000.0, 0.05, 1.0, 314.0), 314.0);
        assert_eq!(motor_speed_command(50.0, 3000.0, 0.05, 0.0, 314.0), 50.0);
    }
}
