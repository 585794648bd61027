//! ROS34PW2 (Rang & Angermann 2005): a 4-stage Rosenbrock-W method of order 3 with an
//! embedded order-2 solution, L-stable, stiffly accurate; linearly implicit in the first `M`
//! components of the state (the plant's 15 physical states), explicit in the rest (the
//! energy quadratures). Why this method, the Jacobian's reuse and the bound on the work
//! per call: the module docs of [`crate::integrator`].
//!
//! Written in the transformed variables of Hairer & Wanner (IV.7, `u_i = sum_j gamma_ij
//! k_j`), so that the Jacobian enters only through `W = I/(h gamma) - J`:
//!
//!   W u_i = f(y + sum_j a_ij u_j) + sum_j (c_ij / h) u_j,   y_new = y + sum_i m_i u_i,
//!
//! and the error estimate is `sum_i e_i u_i`. For the explicit components (rows and columns
//! of `J` taken as zero) `W` is the diagonal `1/(h gamma)`.

use super::{
    bump, Integrator, Tolerance, BUDGET_INTERVAL, JACOBIAN_REUSE, MAX_SUBSTEPS, MAX_TRIALS,
};
use nalgebra::{Const, DimMin, SMatrix, SVector, LU};

/// The diagonal of ROS34PW2's gamma.
pub const GAMMA: f64 = 0.435866521508459;
/// Transformed stage coefficients `a_ij` (row i, j < i), from the published alpha and gamma
/// (`A = alpha Gamma^-1`; recomputed in the tests).
const A: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [2.0, 0.0, 0.0],
    [1.4192173174557647, -0.2592322116729697, 0.0],
    [4.18476048231916, -0.28519201735549593, 2.294280360279042],
];
/// Transformed coupling coefficients `c_ij` (`C = diag(1/gamma) - Gamma^-1`, j < i).
const C: [[f64; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [-4.588560720558084, 0.0, 0.0],
    [-4.18476048231916, 0.28519201735549593, 0.0],
    [-6.368179200128358, -6.795620944466837, 2.870098604331056],
];
/// Weights of the order-3 solution (`m = b Gamma^-1`).
const M_SOL: [f64; 4] = [
    4.1847604823191595,
    -0.2851920173554956,
    2.2942803602790414,
    1.0,
];
/// Weights of the error estimate (order 3 minus embedded order 2).
const E_ERR: [f64; 4] = [
    0.27774994764796723,
    -1.4032398951759988,
    1.7726301276675507,
    0.5,
];

/// The linear algebra of a Rosenbrock-W step: an approximation `J` of `df/dy` and
/// solutions of `(d I - J) u = r`. Components outside the approximation's stiff block have
/// zero rows and columns in `J`, so for them `u = r / d`. `J` and its factorisation are
/// kept between steps (and calls): the integrator says when to evaluate `J` again.
pub trait LinearlyImplicit<const N: usize> {
    /// Evaluates the approximation of `df/dy` at `y` (its age is then 0).
    fn jacobian(&mut self, y: &[f64; N]);
    /// Accepted steps taken with the current `J`; None if there is none yet.
    fn age(&self) -> Option<u32>;
    /// One more step accepted with the current `J`.
    fn aged(&mut self);
    /// Factorises `d I - J`, or keeps the factorisation of the same `J` and `d`. Returns
    /// (invertible, newly factorised).
    fn factor(&mut self, d: f64) -> (bool, bool);
    /// Overwrites `r` with the solution `u` of `(d I - J) u = r` (after [`Self::factor`]
    /// with the same `d`).
    fn solve(&self, d: f64, r: &mut [f64; N]);
}

/// A dense stiff block: the first `M` components, `J` an `M x M` matrix from a function,
/// LU-factorised with partial pivoting (nalgebra, on the stack).
pub struct DenseBlock<F, const M: usize>
where
    Const<M>: DimMin<Const<M>, Output = Const<M>>,
{
    pub jac: F,
    pub j: SMatrix<f64, M, M>,
    age: Option<u32>,
    lu: Option<(f64, LU<f64, Const<M>, Const<M>>)>,
}

impl<F, const M: usize> DenseBlock<F, M>
where
    Const<M>: DimMin<Const<M>, Output = Const<M>>,
{
    pub fn new(jac: F) -> Self {
        DenseBlock {
            jac,
            j: SMatrix::zeros(),
            age: None,
            lu: None,
        }
    }
}

impl<F, const N: usize, const M: usize> LinearlyImplicit<N> for DenseBlock<F, M>
where
    F: FnMut(&[f64; N], &mut SMatrix<f64, M, M>),
    Const<M>: DimMin<Const<M>, Output = Const<M>>,
{
    fn jacobian(&mut self, y: &[f64; N]) {
        (self.jac)(y, &mut self.j);
        self.age = Some(0);
        self.lu = None;
    }
    fn age(&self) -> Option<u32> {
        self.age
    }
    fn aged(&mut self) {
        self.age = self.age.map(|a| a.saturating_add(1));
    }
    fn factor(&mut self, d: f64) -> (bool, bool) {
        if let Some((d0, lu)) = &self.lu {
            if *d0 == d {
                return (lu.is_invertible(), false);
            }
        }
        let mut w = -self.j;
        for k in 0..M {
            w[(k, k)] += d;
        }
        let lu = w.lu();
        let ok = lu.is_invertible();
        self.lu = Some((d, lu));
        (ok, true)
    }
    fn solve(&self, d: f64, r: &mut [f64; N]) {
        let mut b = SVector::<f64, M>::from_column_slice(&r[..M]);
        if let Some((_, lu)) = &self.lu {
            lu.solve_mut(&mut b);
        }
        r[..M].copy_from_slice(b.as_slice());
        for v in &mut r[M..] {
            *v /= d;
        }
    }
}

/// Trial steps allowed for a call over `span`: [`MAX_TRIALS`] per started
/// [`BUDGET_INTERVAL`] (a span a hair over a whole number of intervals does not start one).
pub fn trial_budget(span: f64) -> usize {
    let intervals = (span / BUDGET_INTERVAL * (1.0 - 1e-9)).ceil().max(1.0);
    // saturating: a span beyond usize::MAX intervals is bounded by the substep floor anyway
    MAX_TRIALS.saturating_mul(intervals as usize)
}

impl Integrator {
    /// Integrates the autonomous system `y' = f(y)` from `t` over `span` (> 0) with
    /// ROS34PW2. `w` gives an approximation of `df/dy` and its linear solves (any
    /// approximation keeps order 3; the closer, the larger the stable steps of what it
    /// leaves out). `project` puts a state back into its physical range after each accepted
    /// step and says whether it changed anything. At most [`trial_budget`]`(span)` trial
    /// steps, none shorter than `min(span, BUDGET_INTERVAL) / MAX_SUBSTEPS` (or than
    /// `tol.h_min`, if larger). Does not allocate.
    pub fn rosenbrock<const N: usize>(
        &mut self,
        y: &mut [f64; N],
        span: f64,
        tol: &Tolerance<N>,
        mut f: impl FnMut(&[f64; N], &mut [f64; N]),
        w: &mut impl LinearlyImplicit<N>,
        mut project: impl FnMut(&mut [f64; N]) -> bool,
    ) -> Result<(), String> {
        let h_floor = (span.min(BUDGET_INTERVAL) / MAX_SUBSTEPS as f64).max(tol.h_min);
        let budget = trial_budget(span);
        let mut u = [[0.0; N]; 4];
        let mut f0 = [0.0; N];
        f(y, &mut f0);
        bump(&mut self.stats.evaluations, 1);

        let mut done = 0.0;
        let mut h = self.h.clamp(h_floor.min(tol.h_max), tol.h_max);
        let mut rejected_last = false;
        let mut trials = 0usize;
        while done < span {
            let remaining = span - done;
            let trials_left = budget - trials;
            trials += 1;
            // Out of budget for the rest at the smallest substep: finish in equal substeps,
            // each accepted (the bound on the work, by design).
            let forced = trials_left as f64 * h_floor <= remaining * (1.0 + 1e-12);
            let (hs, last) = if forced {
                (remaining / trials_left as f64, trials_left == 1)
            } else if h >= remaining * (1.0 - 1e-9) {
                (remaining, true)
            } else {
                (h, false)
            };

            // J is kept for JACOBIAN_REUSE accepted steps, and evaluated again at the
            // current state after a rejection (unless it is from there already)
            let stale = w
                .age()
                .is_none_or(|a| a >= JACOBIAN_REUSE || (rejected_last && a > 0));
            if stale {
                w.jacobian(y);
                bump(&mut self.stats.jacobians, 1);
            }
            let d = 1.0 / (hs * GAMMA);
            let (invertible, fresh) = w.factor(d);
            let singular = !invertible;
            bump(&mut self.stats.factorizations, fresh as u64);
            // each stage built, evaluated and solved in place in its u
            for s in 0..4 {
                let (prev, rest) = u.split_at_mut(s);
                let us = &mut rest[0];
                if s == 0 {
                    *us = f0;
                } else {
                    // one earlier stage at a time over all components (a loop the compiler
                    // vectorises), each sum still taken in the order of the stages
                    let mut ys = *y;
                    for (a, uk) in A[s].iter().zip(prev.iter()) {
                        for (v, x) in ys.iter_mut().zip(uk) {
                            *v += a * x;
                        }
                    }
                    f(&ys, us);
                    for (c, uk) in C[s].iter().zip(prev.iter()) {
                        let c = c / hs;
                        for (v, x) in us.iter_mut().zip(uk) {
                            *v += c * x;
                        }
                    }
                }
                w.solve(d, us);
            }
            bump(&mut self.stats.evaluations, 3);
            let mut y_new = *y;
            let mut e = [0.0; N];
            for ((m, er), us) in M_SOL.iter().zip(&E_ERR).zip(&u) {
                for ((v, x), ei) in y_new.iter_mut().zip(us).zip(e.iter_mut()) {
                    *v += m * x;
                    *ei += er * x;
                }
            }
            let err = if singular {
                f64::NAN
            } else {
                tol.error_norm(&e, y, &y_new)
            };
            let at_floor = hs <= h_floor * (1.0 + 1e-9);
            if !err.is_finite() || y_new.iter().any(|v| !v.is_finite()) {
                bump(&mut self.stats.rejected, 1);
                if forced || at_floor {
                    return Err(format!(
                        "integrator: non-finite state at the smallest substep ({hs} s)"
                    ));
                }
                h = (hs * 0.1).max(h_floor);
                rejected_last = true;
                continue;
            }
            // order-3 solution, order-2 estimate: the error scales as h^3
            let fac = (0.9 * err.powf(-1.0 / 3.0)).clamp(0.2, 5.0);
            if err <= 1.0 || forced || at_floor {
                bump(&mut self.stats.accepted, 1);
                if err > 1.0 {
                    bump(&mut self.stats.forced, 1);
                }
                // the last step ends exactly on the communication point
                done = if last { span } else { done + hs };
                *y = y_new;
                project(y);
                w.aged();
                let mut h_new = hs * fac;
                if rejected_last {
                    h_new = h_new.min(hs);
                }
                self.err_old = err.max(1e-4);
                // a clipped last step does not shrink the carried step size
                if !(last && h_new < h) {
                    h = h_new.clamp(h_floor.min(tol.h_max), tol.h_max);
                }
                rejected_last = false;
                if done < span {
                    f(y, &mut f0);
                    bump(&mut self.stats.evaluations, 1);
                }
            } else {
                bump(&mut self.stats.rejected, 1);
                h = (hs * fac).max(h_floor);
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

    /// The published coefficients (Rang & Angermann 2005, ROS34PW2).
    const ALPHA: [[f64; 4]; 4] = [
        [0.0; 4],
        [0.871_733_043_016_918, 0.0, 0.0, 0.0],
        [0.844_570_600_153_694_2, -0.11299064236484185, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ];
    const GAMMA_LOWER: [[f64; 4]; 4] = [
        [GAMMA, 0.0, 0.0, 0.0],
        [-0.871_733_043_016_918, GAMMA, 0.0, 0.0],
        [-0.903_380_570_130_440_8, 0.054180672388095326, GAMMA, 0.0],
        [
            0.24212380706095346,
            -1.2232505839045147,
            0.545_260_255_335_102_1,
            GAMMA,
        ],
    ];
    const B: [f64; 4] = [
        0.24212380706095346,
        -1.2232505839045147,
        1.545_260_255_335_102,
        GAMMA,
    ];
    const B_HAT: [f64; 4] = [
        0.378_109_031_458_193_7,
        -0.096_042_292_212_423_18,
        0.5,
        0.2179332607542295,
    ];

    #[test]
    fn transformed_coefficients_follow_from_the_published_ones() {
        let g = SMatrix::<f64, 4, 4>::from_fn(|i, j| GAMMA_LOWER[i][j]);
        let gi = g.try_inverse().unwrap();
        let al = SMatrix::<f64, 4, 4>::from_fn(|i, j| ALPHA[i][j]);
        let a = al * gi;
        for i in 0..4 {
            for k in 0..i {
                assert!((a[(i, k)] - A[i][k]).abs() < 1e-13, "a{i}{k}");
                assert!((-gi[(i, k)] - C[i][k]).abs() < 1e-13, "c{i}{k}");
            }
            let m: f64 = (0..4).map(|r| B[r] * gi[(r, i)]).sum();
            let mh: f64 = (0..4).map(|r| B_HAT[r] * gi[(r, i)]).sum();
            assert!((m - M_SOL[i]).abs() < 1e-13, "m{i}");
            assert!((m - mh - E_ERR[i]).abs() < 1e-13, "e{i}");
        }
        // order conditions up to 3 of the solution (b.1, b.beta 1, b.alpha^2, b.beta^2 1)
        let beta = al + g;
        let one = SVector::<f64, 4>::repeat(1.0);
        let bv = SVector::<f64, 4>::from_column_slice(&B);
        let c = al * one;
        assert!((bv.dot(&one) - 1.0).abs() < 1e-14);
        assert!((bv.dot(&(beta * one)) - 0.5).abs() < 1e-14);
        assert!((bv.dot(&c.component_mul(&c)) - 1.0 / 3.0).abs() < 1e-14);
        assert!((bv.dot(&(beta * beta * one)) - 1.0 / 6.0).abs() < 1e-14);
        // L-stable: R(z) = 1 + z b^T (I - z beta)^-1 1 vanishes at z -> -inf
        let r = |z: f64| {
            let m = SMatrix::<f64, 4, 4>::identity() - beta * z;
            1.0 + z * bv.dot(&m.lu().solve(&one).unwrap())
        };
        assert!(r(-1e12).abs() < 1e-9, "{}", r(-1e12));
        for z in [-1e4, -100.0, -10.0, -1.0, -0.1] {
            assert!(r(z).abs() < 1.0, "|R({z})| = {}", r(z).abs());
        }
    }

    fn tol(rtol: f64, nominal: &[f64; 3], h_max: f64) -> Tolerance<'_, 3> {
        Tolerance {
            rtol,
            nominal,
            h_max,
            h_min: 1e-12,
        }
    }

    #[test]
    fn third_order_with_an_exact_and_without_a_jacobian() {
        // oscillator + decay; the W-method keeps its order with J = 0 too
        let f = |y: &[f64; 3], d: &mut [f64; 3]| {
            d[0] = y[1];
            d[1] = -y[0];
            d[2] = -y[2];
        };
        let exact = |j: &mut SMatrix<f64, 3, 3>| {
            *j = SMatrix::<f64, 3, 3>::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
        };
        for use_j in [true, false] {
            let mut errs = [0.0; 2];
            for (n, h) in [0.02, 0.01].iter().enumerate() {
                // fixed steps: a tolerance so loose that every step is accepted
                let mut s = Integrator {
                    h: *h,
                    ..Integrator::default()
                };
                let mut y = [1.0, 0.0, 1.0];
                let t = tol(1e6, &[1.0; 3], *h);
                for _ in 0..(1.0 / h) as usize {
                    let mut w = DenseBlock::new(
                        |_: &[f64; 3], j: &mut SMatrix<f64, 3, 3>| {
                            if use_j {
                                exact(j)
                            } else {
                                j.fill(0.0)
                            }
                        },
                    );
                    s.rosenbrock(&mut y, *h, &t, f, &mut w, |_| false).unwrap();
                }
                errs[n] = (y[0] - 1f64.cos()).abs() + (y[2] - (-1f64).exp()).abs();
            }
            let order = (errs[0] / errs[1]).log2();
            assert!(order > 2.8 && order < 3.4, "J {use_j}: order {order}");
        }
    }

    #[test]
    fn a_stiff_mode_does_not_bound_the_step() {
        // lambda = -1.2e4 /s (hose + relief) forced by a slow input, at 1 ms steps
        let f = |y: &[f64; 3], d: &mut [f64; 3]| {
            d[0] = -1.2e4 * (y[0] - y[1].sin());
            d[1] = 1.0;
            d[2] = 0.0;
        };
        let mut jac =
            DenseBlock::new(|_: &[f64; 3], j: &mut SMatrix<f64, 1, 1>| j[(0, 0)] = -1.2e4);
        let mut s = Integrator::default();
        let mut y = [0.0, 0.0, 0.0];
        let t = tol(1e-6, &[1.0, 1.0, 0.0], 1e-3);
        for _ in 0..1000 {
            s.rosenbrock(&mut y, 1e-3, &t, f, &mut jac, |_| false)
                .unwrap();
        }
        // quasi-steady: y0 = sin(t) - cos(t)/1.2e4 + ...
        let expect = 1f64.sin() - 1f64.cos() / 1.2e4;
        assert!((y[0] - expect).abs() < 1e-6, "{} vs {expect}", y[0]);
        // a few steps per millisecond at most, not DP5's four (3.3/1.2e4 = 275 us)
        assert!(s.stats.accepted < 2000, "{:?}", s.stats);
        assert_eq!(s.stats.forced, 0);
    }

    #[test]
    fn the_work_of_one_call_is_bounded() {
        // an error estimate that is never met (stiff and badly approximated): the call
        // still ends after MAX_TRIALS trials, and stays stable
        let f = |y: &[f64; 3], d: &mut [f64; 3]| {
            d[0] = -2e9 * y[0] + 1e3 * (1e5 * y[2]).sin();
            d[1] = 0.0;
            d[2] = 1.0;
        };
        let mut jac = DenseBlock::new(|_: &[f64; 3], j: &mut SMatrix<f64, 1, 1>| j[(0, 0)] = -2e9);
        let mut s = Integrator::default();
        let mut y = [1.0, 0.0, 0.0];
        let t = tol(1e-12, &[1e-12, 0.0, 0.0], 1e-3);
        s.rosenbrock(&mut y, 1e-3, &t, f, &mut jac, |_| false)
            .unwrap();
        let trials = s.stats.accepted + s.stats.rejected;
        assert!(trials <= MAX_TRIALS as u64, "{:?}", s.stats);
        assert!(s.stats.forced > 0, "{:?}", s.stats);
        assert!(y[0].abs() < 1e-5, "{}", y[0]);
        assert!((y[2] - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn a_long_communication_step_is_not_integrated_more_coarsely() {
        // the budget and the substep floor refer to BUDGET_INTERVAL, not to the call: ten
        // 1 ms calls and one 10 ms call take the same steps on a smooth problem
        assert_eq!(trial_budget(1e-3), MAX_TRIALS);
        assert_eq!(trial_budget(1e-3 * (1.0 + 1e-12)), MAX_TRIALS);
        assert_eq!(trial_budget(1e-2), 10 * MAX_TRIALS);
        assert_eq!(trial_budget(1e-4), MAX_TRIALS);
        let f = |y: &[f64; 3], d: &mut [f64; 3]| {
            d[0] = -50.0 * (y[0] - (30.0 * y[2]).sin());
            d[1] = 0.0;
            d[2] = 1.0;
        };
        let run = |calls: usize| {
            let mut s = Integrator::default();
            let mut y = [0.0; 3];
            let t = tol(1e-8, &[1.0, 0.0, 0.0], 1e-3);
            let mut w =
                DenseBlock::new(|_: &[f64; 3], j: &mut SMatrix<f64, 1, 1>| j[(0, 0)] = -50.0);
            for _ in 0..calls {
                s.rosenbrock(&mut y, 1e-2 / calls as f64, &t, f, &mut w, |_| false)
                    .unwrap();
            }
            (y[0], s.stats)
        };
        let ((a, sa), (b, sb)) = (run(1), run(10));
        assert_eq!(sa.forced + sb.forced, 0, "{sa:?} {sb:?}");
        assert!((a - b).abs() < 1e-7, "{a} vs {b}");
    }

    #[test]
    fn lands_on_the_communication_point() {
        let f = |_: &[f64; 3], d: &mut [f64; 3]| *d = [1.0, 2.0, 0.0];
        let mut s = Integrator::default();
        let mut y = [0.0; 3];
        let t = tol(1e-6, &[1.0; 3], 0.3);
        let mut w = DenseBlock::new(|_: &[f64; 3], j: &mut SMatrix<f64, 2, 2>| j.fill(0.0));
        s.rosenbrock(&mut y, 1.0, &t, f, &mut w, |_| false).unwrap();
        assert!((y[0] - 1.0).abs() < 1e-14 && (y[1] - 2.0).abs() < 1e-14);
    }
}
