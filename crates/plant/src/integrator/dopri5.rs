//! Dormand-Prince 5(4) with error control: the reference method.
//!
//! Why an explicit embedded pair: the fastest modes (-1.2e4 /s hose + relief, -8e3 /s open
//! land in the orifice's regularisation band, spools -941 +- 60j /s) are stiff for a 1 ms
//! communication step but not for a 100-300 us internal step, and the right-hand side is
//! cheap (no Jacobian, no linear solves). Error control picks the step: on smooth stretches
//! accuracy decides it, while a stiff mode is active the controller settles at DP5's stability
//! limit (about 3.3/|lambda|) and the local error estimate keeps it there, so the
//! result never silently rings the way a fixed RK4 step above its bound does
//! (arm-parameters.md 1.5). Discontinuities (end-stop contact, cavitation, relief
//! cracking, spool slew) are handled by step rejection.
//!
//! The step size is carried across communication steps; a step is clipped to land on the
//! communication point, and the clipped size does not replace the carried one. Error norm:
//! RMS over the controlled components of `err_i / (atol_i + rtol |y_i|)`, with
//! `atol_i = rtol * nominal_i`; components with nominal 0 (energy quadratures) are not
//! controlled. PI step control after Hairer, Norsett & Wanner (DOPRI5).

use super::{bump, Integrator, Tolerance};

const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

impl Integrator {
    /// Integrates the autonomous system `y' = f(y)` from `t` over `span` (> 0).
    /// `project` puts a state back into its physical range after each accepted step and
    /// says whether it changed anything. Does not allocate.
    pub fn dopri5<const N: usize>(
        &mut self,
        y: &mut [f64; N],
        span: f64,
        tol: &Tolerance<N>,
        mut f: impl FnMut(&[f64; N], &mut [f64; N]),
        mut project: impl FnMut(&mut [f64; N]) -> bool,
    ) -> Result<(), String> {
        let mut k1 = [0.0; N];
        let mut k2 = [0.0; N];
        let mut k3 = [0.0; N];
        let mut k4 = [0.0; N];
        let mut k5 = [0.0; N];
        let mut k6 = [0.0; N];
        let mut k7 = [0.0; N];
        let mut ys = [0.0; N];
        let mut y_new = [0.0; N];
        let mut n_controlled = 0usize;
        for &n in tol.nominal.iter() {
            if n > 0.0 {
                n_controlled += 1;
            }
        }
        let inv_n = 1.0 / n_controlled.max(1) as f64;

        f(y, &mut k1);
        bump(&mut self.stats.evaluations, 1);
        let mut done = 0.0;
        let mut h = self.h.clamp(tol.h_min, tol.h_max);
        let mut rejected_last = false;
        // A bound on the work of one call: normal runs take a few steps per millisecond, so
        // only parameters or states far outside the design (a fuzzed state took hours) reach
        // it, and the master gets an error instead of a hang.
        let max_trials = 10_000 + (100.0 * (span / tol.h_max).ceil()).min(1e9) as usize;
        let mut trials = 0usize;
        while done < span {
            trials += 1;
            if trials > max_trials {
                return Err(format!(
                    "integrator: more than {max_trials} steps for a communication step of {span} s (the system is too stiff for these parameters and this tolerance)"
                ));
            }
            let remaining = span - done;
            // land exactly on the communication point (avoid a sliver step after it)
            let last = h >= remaining * (1.0 - 1e-9);
            let hs = if last { remaining } else { h };

            macro_rules! stage {
                ($out:ident, $($a:expr, $k:ident),+) => {
                    for i in 0..N {
                        ys[i] = y[i] + hs * (0.0 $(+ $a * $k[i])+);
                    }
                    f(&ys, &mut $out);
                };
            }
            stage!(k2, A21, k1);
            stage!(k3, A31, k1, A32, k2);
            stage!(k4, A41, k1, A42, k2, A43, k3);
            stage!(k5, A51, k1, A52, k2, A53, k3, A54, k4);
            stage!(k6, A61, k1, A62, k2, A63, k3, A64, k4, A65, k5);
            for i in 0..N {
                y_new[i] = y[i]
                    + hs * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
            }
            f(&y_new, &mut k7);
            bump(&mut self.stats.evaluations, 6);

            let mut err = 0.0;
            for i in 0..N {
                let nom = tol.nominal[i];
                if nom > 0.0 {
                    let e = hs
                        * (E1 * k1[i]
                            + E3 * k3[i]
                            + E4 * k4[i]
                            + E5 * k5[i]
                            + E6 * k6[i]
                            + E7 * k7[i]);
                    let sc = tol.rtol * (nom + y[i].abs().max(y_new[i].abs()));
                    let r = e / sc;
                    err += r * r;
                }
            }
            let err = (err * inv_n).sqrt();
            if !err.is_finite() {
                // a non-finite trial state: retry smaller, never accept it
                bump(&mut self.stats.rejected, 1);
                h = (hs * 0.1).max(tol.h_min);
                if hs <= tol.h_min {
                    return Err("integrator: non-finite state at the minimum step".into());
                }
                rejected_last = true;
                continue;
            }

            // PI controller (Hairer's DOPRI5: beta = 0.04, safety 0.9, factors 0.2..10)
            let fac11 = err.powf(0.17);
            if err <= 1.0 || hs <= tol.h_min {
                let mut fac = fac11 / self.err_old.powf(0.04) / 0.9;
                fac = fac.clamp(0.1, 5.0);
                let mut h_new = hs / fac;
                if rejected_last {
                    h_new = h_new.min(hs);
                }
                self.err_old = err.max(1e-4);
                bump(&mut self.stats.accepted, 1);
                done += hs;
                *y = y_new;
                if project(y) {
                    f(y, &mut k1);
                    bump(&mut self.stats.evaluations, 1);
                } else {
                    k1 = k7; // FSAL
                }
                // a clipped last step does not shrink the carried step size
                if !(last && h_new < h) {
                    h = h_new.clamp(tol.h_min, tol.h_max);
                }
                rejected_last = false;
            } else {
                bump(&mut self.stats.rejected, 1);
                h = (hs / (fac11 / 0.9).min(5.0)).max(tol.h_min);
                rejected_last = true;
            }
        }
        self.h = h;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fifth_order_on_a_smooth_problem() {
        // y' = -y, y'' harmonic: y = [cos t, -sin t] for the oscillator, exp(-t) for decay
        let f = |y: &[f64; 3], d: &mut [f64; 3]| {
            d[0] = y[1];
            d[1] = -y[0];
            d[2] = -y[2];
        };
        for rtol in [1e-6, 1e-9] {
            let mut s = Integrator::default();
            let mut y = [1.0, 0.0, 1.0];
            let tol = Tolerance {
                rtol,
                nominal: &[1.0, 1.0, 1.0],
                h_max: 1.0,
                h_min: 1e-12,
            };
            for _ in 0..10 {
                s.dopri5(&mut y, 1.0, &tol, f, |_| false).unwrap();
            }
            let e = (y[0] - 10f64.cos()).abs() + (y[2] - (-10f64).exp()).abs();
            assert!(e < 50.0 * rtol, "rtol {rtol}: error {e}");
        }
    }

    #[test]
    fn a_hopelessly_stiff_system_fails_the_step_instead_of_hanging() {
        // y' = -2e9 y is stable only for steps below ~1.6e-9 s: the solver would crawl
        // through a millisecond in some 700 000 steps.
        let mut s = Integrator::default();
        let mut y = [1.0];
        let tol = Tolerance {
            rtol: 1e-6,
            nominal: &[1.0],
            h_max: 1e-3,
            h_min: 1e-9,
        };
        let e = s
            .dopri5(&mut y, 1e-3, &tol, |y, d| d[0] = -2e9 * y[0], |_| false)
            .unwrap_err();
        assert!(e.contains("more than"), "{e}");
        assert!(
            s.stats.evaluations < 200_000,
            "{} evaluations",
            s.stats.evaluations
        );
    }

    #[test]
    fn stiff_linear_mode_stays_stable_over_a_long_span() {
        // lambda = -1.2e4 /s (the hose + relief mode) forced by a slow input: the step
        // must settle near the stability limit, not blow up.
        let f = |y: &[f64; 1], d: &mut [f64; 1]| d[0] = -1.2e4 * (y[0] - 1.0);
        let mut s = Integrator::default();
        let mut y = [0.0];
        let tol = Tolerance {
            rtol: 1e-6,
            nominal: &[1.0],
            h_max: 1e-3,
            h_min: 1e-12,
        };
        for _ in 0..1000 {
            s.dopri5(&mut y, 1e-3, &tol, f, |_| false).unwrap();
        }
        assert!((y[0] - 1.0).abs() < 1e-6);
        // 1 s in steps near 3.3/1.2e4 = 275 us: a few thousand steps, not millions
        assert!(s.stats.accepted < 10_000, "{:?}", s.stats);
    }

    #[test]
    fn lands_on_the_communication_point() {
        let f = |_: &[f64; 1], d: &mut [f64; 1]| d[0] = 1.0;
        let mut s = Integrator::default();
        let mut y = [0.0];
        let tol = Tolerance {
            rtol: 1e-6,
            nominal: &[1.0],
            h_max: 0.3,
            h_min: 1e-12,
        };
        s.dopri5(&mut y, 1.0, &tol, f, |_| false).unwrap();
        assert!((y[0] - 1.0).abs() < 1e-14);
    }
}
