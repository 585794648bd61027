//! The turbulent orifice, `Q = Kv * x * sqrt(dP)`, regularised near `dP = 0`.
//!
//! The plain square root has an infinite slope at `dP = 0`, which makes the chamber
//! equations infinitely stiff whenever a land is open and its pressure drop crosses zero.
//! We use Modelica's `regRoot` (Modelica.Fluid.Utilities, the same form as Hopsan's
//! `signedSquareL`): `regRoot(dP, delta) = dP / (dP^2 + delta^2)^(1/4)`. It is odd, smooth,
//! monotone, behaves like `dP / sqrt(delta)` (laminar-like) for `|dP| << delta` and like the
//! signed square root for `|dP| >> delta`: 16 % low at `dP = delta`, 0.25 % low at
//! `10 delta`, 0.0025 % at `100 delta`. With `delta = 1e4 Pa` (0.1 bar,
//! arm-parameters.md 1.4 and 3) the error is negligible at the several-bar drops of normal
//! metering, and the stiffest open-land mode stays near -8e3 /s.

/// Regularised signed square root `x / (x^2 + delta^2)^(1/4)` (Modelica `regRoot`).
#[inline]
pub fn reg_root(x: f64, delta: f64) -> f64 {
    x / (x * x + delta * delta).sqrt().sqrt()
}

/// Flow through one metering land of normalised opening `opening >= 0` (0..1) under a
/// pressure drop `dp` (upstream minus downstream, Pa): `Q = Kv * x * regRoot(dP)`.
/// Positive in the direction of the drop: flow reverses with the drop, as in a real orifice.
#[inline]
pub fn turbulent_flow(kv: f64, opening: f64, dp: f64, delta: f64) -> f64 {
    kv * opening * reg_root(dp, delta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn approaches_the_square_root_outside_the_band() {
        let d = 1e4;
        assert!((reg_root(d, d) / d.sqrt() - 2f64.powf(-0.25)).abs() < 1e-12);
        let e10 = 1.0 - reg_root(10.0 * d, d) / (10.0 * d).sqrt();
        assert!(e10 > 0.0 && e10 < 0.0026, "{e10}");
        let e100 = 1.0 - reg_root(100.0 * d, d) / (100.0 * d).sqrt();
        assert!(e100 < 3e-5);
    }

    #[test]
    fn odd_finite_slope_and_monotone() {
        let d = 1e4;
        assert_eq!(reg_root(0.0, d), 0.0);
        assert_eq!(reg_root(-3e5, d), -reg_root(3e5, d));
        // slope at zero is 1/sqrt(delta): finite
        let s = reg_root(1e-3, d) / 1e-3;
        assert!((s - 1.0 / d.sqrt()).abs() < 1e-9);
        let mut last = f64::NEG_INFINITY;
        for k in -200..=200 {
            let x = k as f64 * 1e3;
            let y = reg_root(x, d);
            assert!(y > last);
            last = y;
        }
    }

    #[test]
    fn rated_flow_of_the_valve() {
        // 5 L/min at 35 bar per land (Moog D633), Kv from arm-parameters.md 1.4.
        let kv = 5.0 / 60000.0 / 35e5f64.sqrt();
        let q = turbulent_flow(kv, 1.0, 35e5, 1e4);
        assert!((q * 60000.0 - 5.0).abs() < 1e-4);
    }
}
