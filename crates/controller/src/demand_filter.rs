//! Demand pre-processing: a critically damped 3rd-order state-variable filter,
//! `H(s) = wc^3 / (s + wc)^3`, whose states are the filtered angle and its first two
//! derivatives, i.e. exactly what the feed-forward needs (the paper differentiates a filtered
//! demand). Discretised exactly for a demand held over each sample period (zero-order hold),
//! so the filter is stable and exact at any `wc * Ts`.

use serde::{Deserialize, Serialize};

/// The exact zero-order-hold discretisation `z[k+1] = ad z[k] + bd u[k]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Discretisation {
    pub ad: [[f64; 3]; 3],
    pub bd: [f64; 3],
}

impl Discretisation {
    /// For corner frequency `wc` (rad/s) and sample period `ts` (s).
    ///
    /// The companion matrix A has the triple eigenvalue -wc, so N = A + wc I is nilpotent
    /// (N^3 = 0 by Cayley-Hamilton) and exp(A T) = exp(-wc T) (I + N T + N^2 T^2 / 2) exactly.
    /// The filter has unit DC gain with equilibrium z = (u, 0, 0), hence bd = (I - ad) e1.
    pub fn new(wc: f64, ts: f64) -> Self {
        let w2 = wc * wc;
        let w3 = w2 * wc;
        let n = [[wc, 1.0, 0.0], [0.0, wc, 1.0], [-w3, -3.0 * w2, -2.0 * wc]];
        let mut n2 = [[0.0; 3]; 3];
        for (i, row) in n2.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|k| n[i][k] * n[k][j]).sum();
            }
        }
        let e = (-wc * ts).exp();
        let mut ad = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let id = if i == j { 1.0 } else { 0.0 };
                ad[i][j] = e * (id + n[i][j] * ts + n2[i][j] * ts * ts / 2.0);
            }
        }
        let bd = [1.0 - ad[0][0], -ad[1][0], -ad[2][0]];
        Discretisation { ad, bd }
    }
}

/// One joint's filter state: filtered angle (rad), velocity (rad/s), acceleration (rad/s^2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DemandFilter {
    pub z: [f64; 3],
}

impl DemandFilter {
    /// At rest at `u`.
    pub fn at_rest(u: f64) -> Self {
        DemandFilter { z: [u, 0.0, 0.0] }
    }
    pub fn angle(&self) -> f64 {
        self.z[0]
    }
    pub fn velocity(&self) -> f64 {
        self.z[1]
    }
    pub fn acceleration(&self) -> f64 {
        self.z[2]
    }
    /// One sample period with the demand `u` held.
    pub fn advance(&mut self, d: &Discretisation, u: f64) {
        let z = self.z;
        for i in 0..3 {
            self.z[i] = d.ad[i][0] * z[0] + d.ad[i][1] * z[1] + d.ad[i][2] * z[2] + d.bd[i] * u;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn step_response_is_the_analytic_one() {
        // y = 1 - e^-x (1 + x + x^2/2), y' = wc e^-x x^2/2, y'' = wc^2 e^-x (x - x^2/2), x = wc t.
        let wc = 2.0 * PI * 20.0;
        let ts = 1e-3;
        let d = Discretisation::new(wc, ts);
        let mut f = DemandFilter::at_rest(0.0);
        for k in 1..=200 {
            f.advance(&d, 1.0);
            let x = wc * ts * k as f64;
            let e = (-x).exp();
            let y = 1.0 - e * (1.0 + x + x * x / 2.0);
            let yd = wc * e * x * x / 2.0;
            let ydd = wc * wc * e * (x - x * x / 2.0);
            assert!((f.angle() - y).abs() < 1e-12, "k={k}");
            assert!((f.velocity() - yd).abs() < 1e-9 * wc);
            assert!((f.acceleration() - ydd).abs() < 1e-9 * wc * wc);
        }
        // Monotone (no overshoot), so the velocity never changes sign after a step.
        assert!(f.angle() <= 1.0 && f.velocity() >= 0.0);
    }

    #[test]
    fn ramp_lags_by_three_time_constants() {
        let wc = 2.0 * PI * 10.0;
        let ts = 1e-3;
        let d = Discretisation::new(wc, ts);
        let mut f = DemandFilter::at_rest(0.0);
        let rate = 0.5;
        let n = 2000;
        for k in 0..n {
            f.advance(&d, rate * ts * k as f64);
        }
        // Input held over [k Ts, (k+1) Ts): the ZOH adds half a sample of lag to 3/wc.
        let t = ts * n as f64;
        let lag = t - f.angle() / rate;
        assert!((lag - (3.0 / wc + ts / 2.0)).abs() < 1e-6, "lag {lag}");
        // At the sample instants the staircase input leaves a small periodic ripple on the
        // derivatives (its sawtooth, 0.25 mrad, through s H(s) and s^2 H(s) at 1 kHz).
        assert!((f.velocity() - rate).abs() < 1e-5);
        assert!(f.acceleration().abs() < 0.02);
    }

    #[test]
    fn stays_at_rest_and_is_stable_at_any_sampling() {
        for wc in [1.0, 100.0, 1e4, 1e6] {
            let d = Discretisation::new(wc, 1e-3);
            let mut f = DemandFilter::at_rest(0.7);
            f.advance(&d, 0.7);
            assert!((f.angle() - 0.7).abs() < 1e-15 && f.velocity().abs() < 1e-12);
            let mut f = DemandFilter::at_rest(0.0);
            let n = (60.0 / (wc * 1e-3)).ceil().max(10.0) as usize;
            for _ in 0..n {
                f.advance(&d, 1.0);
            }
            assert!((f.angle() - 1.0).abs() < 1e-9, "wc={wc}");
            assert!(f.z.iter().all(|x| x.is_finite()));
        }
    }
}
