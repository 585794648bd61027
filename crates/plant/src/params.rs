//! Every parameter of the plant, with its default and source (arm-parameters.md).

use crate::cylinder::CylinderParams;
use crate::motor::MotorParams;
use crate::supply::SupplyParams;
use crate::valve::{LandParams, SpoolParams};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    pub spool: SpoolParams,
    pub lands: LandParams,
    pub cylinder: CylinderParams,
    pub supply: SupplyParams,
    pub motor: MotorParams,
    /// Effective bulk modulus of the oil in every volume, Pa.
    pub bulk_modulus: f64,
    /// Return line pressure Pr (gauge), Pa.
    pub return_pressure: f64,
    /// Lowest pressure a volume can reach (vapour pressure, gauge), Pa.
    pub pressure_floor: f64,
    /// Initial supply pressure (capped by the relief cracking pressure), Pa.
    pub supply_pressure_start: f64,
    /// Initial joint angles, rad.
    pub angle_start: [f64; 2],
    /// Payload at the end of the forearm, kg.
    pub hand_mass: f64,
    /// Relative tolerance of the integrator.
    pub tolerance: f64,
    /// Largest internal step, s.
    pub max_step: f64,
}

impl Params {
    pub const DEFAULT: Params = Params {
        spool: SpoolParams {
            wn: 2.0 * PI * 150.0,
            zeta: 0.998,
            slew_rate: 1.0 / 0.012,
        },
        lands: LandParams {
            // 5 L/min at 35 bar per land
            kv: 5.0 / 60000.0 / 1870.8286933869706,
            leakage: 4.4e-13,
            delta: 1e4,
        },
        cylinder: CylinderParams {
            ap: 2.01e-4,
            ar: 1.23e-4,
            stroke: 0.08,
            dead_volume: 8.17e-6,
            piston_leakage: 0.0,
            viscous: 2500.0,
            coulomb: 0.0,
            coulomb_velocity: 1e-3,
            stop_stiffness: 5e7,
            stop_damping: 5e4,
        },
        supply: SupplyParams {
            hose_volume: 20e-6,
            displacement: 3.14e-6 / (2.0 * PI),
            pump_leakage: 7.5e-13,
            cracking_pressure: 100e5,
            relief_gain: 1.6e-9,
        },
        motor: MotorParams {
            inertia: 5.64e-5 + 1.5e-5 + 5e-6,
            kt: 0.82,
            resistance: 5.92,
            current_limit: 10.1,
            bus_voltage: 320.0,
            speed_max: 3000.0 * PI / 30.0,
            kp: 0.0192,
            ki: 0.965,
            pump_viscous: 0.0002,
            eta_hm: 0.9,
        },
        bulk_modulus: 0.15e9,
        return_pressure: 1e5,
        pressure_floor: -1e5,
        supply_pressure_start: 38e5,
        angle_start: [-30.0 * PI / 180.0, 90.0 * PI / 180.0],
        hand_mass: 0.0,
        tolerance: 1e-6,
        max_step: 1e-3,
    };

    /// Checks the parameters a user may have set; the message names the bad one.
    pub fn validate(&self) -> Result<(), String> {
        let positive: [(&str, f64); 23] = [
            ("valve.natural_frequency", self.spool.wn),
            ("valve.damping_ratio", self.spool.zeta),
            ("valve.slew_rate", self.spool.slew_rate),
            ("valve.flow_gain", self.lands.kv),
            ("valve.regularisation_pressure", self.lands.delta),
            ("cylinder.piston_area", self.cylinder.ap),
            ("cylinder.annulus_area", self.cylinder.ar),
            ("cylinder.stroke", self.cylinder.stroke),
            ("cylinder.dead_volume", self.cylinder.dead_volume),
            ("cylinder.coulomb_velocity", self.cylinder.coulomb_velocity),
            ("supply.hose_volume", self.supply.hose_volume),
            ("pump.displacement", self.supply.displacement),
            ("relief.gain", self.supply.relief_gain),
            ("motor.inertia", self.motor.inertia),
            ("motor.torque_constant", self.motor.kt),
            ("motor.resistance", self.motor.resistance),
            ("motor.current_limit", self.motor.current_limit),
            ("motor.bus_voltage", self.motor.bus_voltage),
            ("motor.speed_max", self.motor.speed_max),
            ("pump.efficiency", self.motor.eta_hm),
            ("oil.bulk_modulus", self.bulk_modulus),
            ("solver.tolerance", self.tolerance),
            ("solver.max_step", self.max_step),
        ];
        for (name, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("{name} must be positive and finite, got {v}"));
            }
        }
        let non_negative: [(&str, f64); 10] = [
            ("valve.leakage", self.lands.leakage),
            ("cylinder.piston_leakage", self.cylinder.piston_leakage),
            ("cylinder.viscous_friction", self.cylinder.viscous),
            ("cylinder.coulomb_friction", self.cylinder.coulomb),
            ("cylinder.stop_stiffness", self.cylinder.stop_stiffness),
            ("cylinder.stop_damping", self.cylinder.stop_damping),
            ("pump.leakage", self.supply.pump_leakage),
            ("motor.speed_kp", self.motor.kp),
            ("motor.speed_ki", self.motor.ki),
            ("hand.mass", self.hand_mass),
        ];
        for (name, v) in non_negative {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(format!("{name} must be >= 0 and finite, got {v}"));
            }
        }
        // Not an FMI variable (the mounting geometry fixes it); only a forged state changes it.
        if self.cylinder.stroke > 1.0 {
            return Err(format!(
                "cylinder.stroke must be at most 1 m, got {}",
                self.cylinder.stroke
            ));
        }
        if self.cylinder.ar >= self.cylinder.ap {
            return Err("cylinder.annulus_area must be below cylinder.piston_area".into());
        }
        if self.motor.eta_hm > 1.0 {
            return Err("pump.efficiency must be at most 1".into());
        }
        if self.pressure_floor.is_nan() || self.pressure_floor >= self.return_pressure {
            return Err("cavitation.pressure_floor must be below the return pressure".into());
        }
        for v in [
            self.return_pressure,
            self.pressure_floor,
            self.supply.cracking_pressure,
            self.supply_pressure_start,
            self.angle_start[0],
            self.angle_start[1],
        ] {
            if !v.is_finite() {
                return Err("pressures and start angles must be finite".into());
            }
        }
        if self.supply.cracking_pressure <= self.return_pressure {
            return Err("relief.cracking_pressure must exceed the return pressure".into());
        }
        if self.tolerance > 1e-2 {
            return Err("solver.tolerance must be at most 1e-2".into());
        }
        // Below the integrator's smallest step the step-size clamp is empty (found by fuzzing).
        if self.max_step < crate::model::H_MIN {
            return Err(format!(
                "solver.max_step must be at least {} s, got {}",
                crate::model::H_MIN,
                self.max_step
            ));
        }
        Ok(())
    }
}

impl Default for Params {
    fn default() -> Self {
        Self::DEFAULT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_derived_values_match_the_paper() {
        let p = Params::default();
        p.validate().unwrap();
        assert!((p.lands.kv - 4.454e-8).abs() < 1e-11);
        assert!((p.supply.displacement - 4.998e-7).abs() < 1e-10);
        assert!((p.motor.kt * p.motor.current_limit - 8.28).abs() < 0.01);
    }

    #[test]
    fn validation_names_the_bad_parameter() {
        let mut p = Params::default();
        p.lands.kv = -1.0;
        assert!(p.validate().unwrap_err().contains("valve.flow_gain"));
        let p = Params {
            hand_mass: f64::NAN,
            ..Params::default()
        };
        assert!(p.validate().unwrap_err().contains("hand.mass"));
    }
}
