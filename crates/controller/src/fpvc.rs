//! The FPVC baseline (eq 23): PI valve control with no feed-forward, a constant motor
//! speed and the relief valve holding the supply at `fpvc.supply_pressure`.

use crate::feedback::{ValveCommand, ValvePi};
use crate::params::Params;

/// What FPVC commands at one sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FpvcCommand {
    pub valves: [ValveCommand; 2],
    /// The constant speed, limited to the motor's range (it is the whole command, and all
    /// of it open-loop, so it is reported as the motor feed-forward too).
    pub motor_speed: f64,
    /// The relief setting, reported as the supply pressure "prediction".
    pub supply_pressure: f64,
}

/// Eq 23: `x_i = (Kp_i + Ki_i / s) e_i`.
pub fn command(params: &Params, pi: &[ValvePi; 2], e: [f64; 2]) -> FpvcCommand {
    let g = params.fpvc_gains;
    FpvcCommand {
        valves: [
            pi[0].command(0.0, &g[0], e[0]),
            pi[1].command(0.0, &g[1], e[1]),
        ],
        motor_speed: params.fpvc_motor_speed.clamp(0.0, params.max_motor_speed),
        supply_pressure: params.fpvc_supply_pressure,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pi_only_constant_speed() {
        let p = Params {
            mode: crate::params::Mode::Fpvc,
            ..Params::default()
        };
        let pi = [ValvePi { integral: 0.01 }, ValvePi::default()];
        let c = command(&p, &pi, [0.001, -0.002]);
        // 70 * 0.001 + 0.01 = 0.08; 90 * -0.002 = -0.18
        assert!((c.valves[0].command - 0.08).abs() < 1e-15);
        assert!((c.valves[1].command + 0.18).abs() < 1e-15);
        assert!((c.motor_speed - 1500.0 * std::f64::consts::PI / 30.0).abs() < 1e-12);
        assert_eq!(c.supply_pressure, 38e5);
    }
}
