//! The supply: fixed-displacement pump, its leakage, the hose volume and the relief valve.
//!
//! Supply continuity (eq 19's mass balance, arm-parameters.md 2.4):
//!   `(Vps/B) dPS/dt = Dp w - Clp PS - Q_relief - sum_i Q_P,i`
//! with `Dp = 3.14 cm^3/rev`, `Vps = 20 cm^3`, `B = 0.15 GPa` (paper, Table 1), the pump's
//! laminar leakage to its case drain `Clp PS` (Hopsan's fixed-displacement pump form,
//! `Clp` **assumed**) and a direct-acting relief valve modelled by its static
//! characteristic: closed below the cracking pressure, then `Q = Kr (PS - Pc)`.
//! `Kr = 1.6e-9 m^3/(s Pa)` (9.6 L/min per bar of override, **assumed**) holds PS within
//! about 1 bar of the cracking pressure at the full pump flow; with the hose it makes the
//! fastest mode of the plant, `-Kr B/Vps = -1.2e4 /s` (arm-parameters.md 1.5).
//! Relief and pump leakage discharge to the tank (0 Pa gauge).

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SupplyParams {
    /// Supply hose volume Vps, m^3.
    pub hose_volume: f64,
    /// Pump displacement Dp, m^3/rad.
    pub displacement: f64,
    /// Pump leakage conductance Clp, m^3/(s Pa).
    pub pump_leakage: f64,
    /// Relief valve cracking pressure Pc, Pa.
    pub cracking_pressure: f64,
    /// Relief valve flow gain above cracking Kr, m^3/(s Pa).
    pub relief_gain: f64,
}

impl SupplyParams {
    /// Geometric pump flow `Dp w` (m^3/s); the pump cannot turn backwards.
    #[inline]
    pub fn pump_flow(&self, w: f64) -> f64 {
        self.displacement * w.max(0.0)
    }
    /// Pump leakage to the case drain (m^3/s).
    #[inline]
    pub fn pump_leak(&self, ps: f64) -> f64 {
        self.pump_leakage * ps
    }
    /// Relief valve flow to tank (m^3/s).
    #[inline]
    pub fn relief_flow(&self, ps: f64) -> f64 {
        self.relief_gain * (ps - self.cracking_pressure).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relief_characteristic() {
        let s = SupplyParams {
            hose_volume: 20e-6,
            displacement: 3.14e-6 / (2.0 * std::f64::consts::PI),
            pump_leakage: 7.5e-13,
            cracking_pressure: 38e5,
            relief_gain: 1.6e-9,
        };
        assert_eq!(s.relief_flow(37.9e5), 0.0);
        // full pump flow at 3000 rpm (9.42 L/min) passes at about 1 bar of override
        let q = s.pump_flow(3000.0 * std::f64::consts::PI / 30.0);
        assert!((q * 6e4 - 9.42).abs() < 0.01);
        let dp = q / s.relief_gain;
        assert!(dp > 0.9e5 && dp < 1.0e5, "{dp}");
        assert_eq!(s.pump_flow(-1.0), 0.0);
        // 10 % leakage at 210 bar and full flow
        assert!((s.pump_leak(210e5) / q - 0.1).abs() < 0.01);
    }
}
