//! What a valid plant is: parameters within their declarations and the rules between them,
//! and a state (restored by fmi2SetFMUstate or fmi2DeSerializeFMUstate) the integrator can
//! step from.

use super::{idx, project, Plant};

/// Largest pressure a restored state may hold, Pa (10 kbar: far above any relief setting,
/// far below where `p^2` in the stored energy overflows).
const P_MAX: f64 = 1e9;
/// Largest joint rate and energy integral a restored state may hold.
const QD_MAX: f64 = 1e3;
const E_MAX: f64 = 1e30;

impl Plant {
    /// Every parameter within its declaration, and the rules between them.
    pub fn check_parameters(&self) -> Result<(), String> {
        use fmi_export::CoSimModel;
        model_description::check_parameters(Self::variables(), Self::info().enumerations, self)?;
        self.check_relations()
    }

    /// The rules between parameters: [`crate::params::RULES`] and the geometry's
    /// ([`crate::params::Params::check_geometry`]).
    pub fn check_relations(&self) -> Result<(), String> {
        use fmi_export::CoSimModel;
        model_description::check_rules(Self::variables(), self, crate::params::RULES)?;
        self.params.check_geometry()
    }

    /// A restored state must be one the integrator can leave in range: what `project`
    /// enforces after every step, plus [`Self::check_bounds`].
    pub fn check_physical(&self) -> Result<(), String> {
        let mut y = self.y;
        if project(&self.params, &mut y) {
            return Err(
                "the state vector is outside its physical range (spools, pressures, motor)".into(),
            );
        }
        self.check_bounds()
    }

    /// Bounds `project` does not need to enforce (pressures, joint angles and rates, energy
    /// integrals), whose overflow fuzzed states reached (`energy.stored = inf`, then NaN);
    /// also checked after every step, which parameters within their declarations can still
    /// make diverge. NaN is out of bounds.
    pub fn check_bounds(&self) -> Result<(), String> {
        use idx::*;
        if self.within_bounds() {
            return Ok(());
        }
        let y = &self.y;
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(format!("state {i} is not finite"));
        }
        if [PA[0], PB[0], PA[1], PB[1], PS]
            .iter()
            .any(|&i| !at_most(y[i], P_MAX))
        {
            return Err(format!("a pressure in the state exceeds {P_MAX} Pa"));
        }
        if Q.iter()
            .any(|&i| !at_most(y[i].abs(), 2.0 * std::f64::consts::PI))
        {
            return Err("a joint angle in the state is beyond one turn".into());
        }
        if QD.iter().any(|&i| !at_most(y[i].abs(), QD_MAX)) {
            return Err(format!("a joint rate in the state exceeds {QD_MAX} rad/s"));
        }
        if y[E..].iter().any(|e| !at_most(e.abs(), E_MAX)) {
            return Err(format!("an energy integral in the state exceeds {E_MAX} J"));
        }
        // within_bounds tests the same bounds: were the two ever to disagree, refuse.
        Err("the state is outside its bounds".into())
    }

    /// `check_bounds`' test without its messages or early exits (0.2 k instructions), for every
    /// step; each comparison is false for NaN.
    fn within_bounds(&self) -> bool {
        use idx::*;
        let y = &self.y;
        let mut ok = true;
        for v in y {
            ok &= v.is_finite();
        }
        for i in [PA[0], PB[0], PA[1], PB[1], PS] {
            ok &= y[i] <= P_MAX;
        }
        for i in Q {
            ok &= y[i].abs() <= 2.0 * std::f64::consts::PI;
        }
        for i in QD {
            ok &= y[i].abs() <= QD_MAX;
        }
        for e in &y[E..] {
            ok &= e.abs() <= E_MAX;
        }
        ok
    }
}

/// `x <= max`, false for NaN: the bounds' test, NaN out of bounds.
fn at_most(x: f64, max: f64) -> bool {
    x <= max
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{idx::*, N};

    /// The fast test and the messages' tests agree at each bound, on both sides of it, and on
    /// every state component's NaN and infinity.
    #[test]
    fn within_bounds_agrees_with_the_messages_tests() {
        let plant = Plant::default();
        assert!(plant.within_bounds() && plant.check_bounds().is_ok());
        let tau = 2.0 * std::f64::consts::PI;
        let mut cases: Vec<(usize, f64, bool)> = vec![];
        for i in [PA[0], PB[0], PA[1], PB[1], PS] {
            cases.extend([(i, P_MAX, true), (i, P_MAX * (1.0 + 1e-15), false)]);
        }
        for i in Q {
            cases.extend([(i, -tau, true), (i, tau * (1.0 + 1e-15), false)]);
        }
        for i in QD {
            cases.extend([(i, -QD_MAX, true), (i, QD_MAX * (1.0 + 1e-15), false)]);
        }
        for i in E..N {
            cases.extend([(i, -E_MAX, true), (i, -E_MAX * (1.0 + 1e-15), false)]);
        }
        for i in 0..N {
            cases.extend([(i, f64::NAN, false), (i, f64::NEG_INFINITY, false)]);
        }
        for (i, v, ok) in cases {
            let mut p = plant.clone();
            p.y[i] = v;
            assert_eq!(p.within_bounds(), ok, "state {i} = {v}");
            assert_eq!(p.check_bounds().is_ok(), ok, "state {i} = {v}");
        }
    }
}
