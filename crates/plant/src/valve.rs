//! The proportional valve (Moog D633): spool dynamics and four metering lands.
//!
//! Spool: second order, `x'' = wn^2 (u - x) - 2 zeta wn x'`, whose 90 deg lag is exactly at
//! `wn` (150 Hz), damping 0.998 (paper, Table 1); its speed is slew-limited to
//! `|x'| <= 1/0.012 s^-1` (0 to 100 % in 12 ms, arm-parameters.md 1.4) and its travel to
//! `|x| <= 1`. The command `u` is clamped to -1..1.
//!
//! Lands (critically lapped 4/3 valve): `x > 0` opens P->A and B->T, `x < 0` opens P->B and
//! A->T, each `Q = Kv |x| regRoot(dP)` (see [`crate::orifice`]). Internal (null) leakage:
//! a laminar conductance `Cl` in parallel with each of the four lands, so that at null with
//! both chambers at mid pressure the valve leaks `Cl (PS - Pr)` from P to T
//! (0.1 L/min at 38 bar with `Cl = 4.4e-13`, **assumed**, arm-parameters.md 1.4).

use crate::orifice::turbulent_flow;
use serde::{Deserialize, Serialize};

/// Spool dynamics parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpoolParams {
    /// Natural frequency (rad/s): the frequency of 90 deg phase lag.
    pub wn: f64,
    /// Damping ratio.
    pub zeta: f64,
    /// Slew-rate limit of the spool (1/s).
    pub slew_rate: f64,
}

/// Spool state derivatives `(x', v')` for command `u`, position `x` and speed `v`.
/// The speed saturates at the slew limit and the position at the end of travel: in
/// either limit the derivative that would push further out is zeroed (the state itself
/// is projected back after each step by [`project_spool`]).
#[inline]
pub fn spool_derivatives(p: &SpoolParams, u: f64, x: f64, v: f64) -> (f64, f64) {
    let u = u.clamp(-1.0, 1.0);
    let mut dv = p.wn * p.wn * (u - x) - 2.0 * p.zeta * p.wn * v;
    if (v >= p.slew_rate && dv > 0.0) || (v <= -p.slew_rate && dv < 0.0) {
        dv = 0.0;
    }
    let mut dx = v.clamp(-p.slew_rate, p.slew_rate);
    if (x >= 1.0 && dx > 0.0) || (x <= -1.0 && dx < 0.0) {
        dx = 0.0;
        if dv * x > 0.0 {
            dv = 0.0;
        }
    }
    (dx, dv)
}

/// Keeps the spool inside its travel and slew limits after an integration step.
#[inline]
pub fn project_spool(p: &SpoolParams, x: &mut f64, v: &mut f64) {
    *v = v.clamp(-p.slew_rate, p.slew_rate);
    if *x > 1.0 {
        *x = 1.0;
        *v = v.min(0.0);
    } else if *x < -1.0 {
        *x = -1.0;
        *v = v.max(0.0);
    }
}

/// Metering parameters of one valve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LandParams {
    /// Flow gain per land at full opening, m^3/(s sqrt(Pa)).
    pub kv: f64,
    /// Laminar leakage conductance of each land (m^3/(s Pa)).
    pub leakage: f64,
    /// Regularisation pressure of the orifice root (Pa).
    pub delta: f64,
}

/// The flows through the four lands of one valve (m^3/s), turbulent (metered) and
/// laminar (leakage) parts separately, each positive in its nominal direction
/// (P->A, A->T, P->B, B->T).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ValveFlows {
    pub pa: f64,
    pub at: f64,
    pub pb: f64,
    pub bt: f64,
    pub leak_pa: f64,
    pub leak_at: f64,
    pub leak_pb: f64,
    pub leak_bt: f64,
}

impl ValveFlows {
    /// All the flow drawn from the supply port P (leakage included).
    #[inline]
    pub fn from_supply(&self) -> f64 {
        self.pa + self.pb + self.leak_pa + self.leak_pb
    }
    /// All the flow delivered to the return port T.
    #[inline]
    pub fn to_return(&self) -> f64 {
        self.at + self.bt + self.leak_at + self.leak_bt
    }
    /// Net flow into chamber A from the valve.
    #[inline]
    pub fn into_a(&self) -> f64 {
        self.pa + self.leak_pa - self.at - self.leak_at
    }
    /// Net flow into chamber B from the valve.
    #[inline]
    pub fn into_b(&self) -> f64 {
        self.pb + self.leak_pb - self.bt - self.leak_bt
    }
    /// Power dissipated by throttling in the metering lands (W), `sum dP * Q`, >= 0.
    #[inline]
    pub fn throttling_power(&self, ps: f64, pa: f64, pb: f64, pr: f64) -> f64 {
        (ps - pa) * self.pa + (pa - pr) * self.at + (ps - pb) * self.pb + (pb - pr) * self.bt
    }
    /// Power dissipated by the laminar internal leakage (W), >= 0.
    #[inline]
    pub fn leakage_power(&self, ps: f64, pa: f64, pb: f64, pr: f64) -> f64 {
        (ps - pa) * self.leak_pa
            + (pa - pr) * self.leak_at
            + (ps - pb) * self.leak_pb
            + (pb - pr) * self.leak_bt
    }
}

/// Flows through the valve at spool position `x` (-1..1) with supply `ps`, chambers `pa`,
/// `pb` and return `pr` (Pa).
#[inline]
pub fn valve_flows(p: &LandParams, x: f64, ps: f64, pa: f64, pb: f64, pr: f64) -> ValveFlows {
    let open_pos = x.max(0.0);
    let open_neg = (-x).max(0.0);
    ValveFlows {
        pa: turbulent_flow(p.kv, open_pos, ps - pa, p.delta),
        bt: turbulent_flow(p.kv, open_pos, pb - pr, p.delta),
        pb: turbulent_flow(p.kv, open_neg, ps - pb, p.delta),
        at: turbulent_flow(p.kv, open_neg, pa - pr, p.delta),
        leak_pa: p.leakage * (ps - pa),
        leak_at: p.leakage * (pa - pr),
        leak_pb: p.leakage * (ps - pb),
        leak_bt: p.leakage * (pb - pr),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn spool() -> SpoolParams {
        SpoolParams {
            wn: 2.0 * PI * 150.0,
            zeta: 0.998,
            slew_rate: 1.0 / 0.012,
        }
    }

    /// Integrates the spool alone with a fine fixed RK4 step (the spool is linear between
    /// its limits, so this is a reference, not the plant's integrator).
    fn run(u: impl Fn(f64) -> f64, t_end: f64, h: f64, mut rec: impl FnMut(f64, f64, f64)) {
        let p = spool();
        let (mut x, mut v) = (0.0, 0.0);
        let n = (t_end / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            let f = |t: f64, x: f64, v: f64| spool_derivatives(&p, u(t), x, v);
            let k1 = f(t, x, v);
            let k2 = f(t + h / 2.0, x + h / 2.0 * k1.0, v + h / 2.0 * k1.1);
            let k3 = f(t + h / 2.0, x + h / 2.0 * k2.0, v + h / 2.0 * k2.1);
            let k4 = f(t + h, x + h * k3.0, v + h * k3.1);
            x += h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            v += h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            project_spool(&p, &mut x, &mut v);
            rec(t + h, x, v);
        }
    }

    #[test]
    fn frequency_response_90_deg_lag_at_150_hz() {
        // Small amplitude (1 %) so the slew limit (83 /s) is not reached: peak speed
        // 0.01 * 2 pi 150 = 9.4 /s.
        let f = 150.0;
        let w = 2.0 * PI * f;
        let a = 0.01;
        let (mut s, mut c, mut n) = (0.0, 0.0, 0);
        let t0 = 20.0 / f; // skip the transient (time constant ~1 ms)
        run(
            |t| a * (w * t).sin(),
            t0 + 20.0 / f,
            1e-6,
            |t, x, _| {
                if t > t0 {
                    s += x * (w * t).sin();
                    c += x * (w * t).cos();
                    n += 1;
                }
            },
        );
        let (s, c) = (2.0 * s / n as f64, 2.0 * c / n as f64);
        let gain = s.hypot(c) / a;
        let phase = c.atan2(s).to_degrees();
        assert!((phase + 90.0).abs() < 0.5, "phase {phase} deg");
        // |G(j wn)| = 1 / (2 zeta) for a second-order system.
        assert!((gain - 1.0 / (2.0 * 0.998)).abs() < 0.005, "gain {gain}");
    }

    #[test]
    fn slew_limited_full_stroke_in_12_ms() {
        let p = spool();
        let mut vmax: f64 = 0.0;
        let mut x_at = [0.0; 3];
        run(
            |_| 1.0,
            0.03,
            1e-6,
            |t, x, v| {
                vmax = vmax.max(v.abs());
                for (k, tk) in [0.004, 0.008, 0.012].iter().enumerate() {
                    if (t - tk).abs() < 0.5e-6 {
                        x_at[k] = x;
                    }
                }
                assert!(x <= 1.0);
            },
        );
        assert!(vmax <= p.slew_rate * (1.0 + 1e-12));
        // In the middle of the stroke the spool moves at the slew rate exactly.
        let slope = (x_at[1] - x_at[0]) / 0.004;
        assert!((slope - p.slew_rate).abs() < 1e-6 * p.slew_rate, "{slope}");
        // A full stroke at 83.3 /s takes 12 ms plus the short second-order run-in and tail.
        assert!(x_at[2] > 0.85 && x_at[2] < 1.0, "x(12 ms) = {}", x_at[2]);
    }

    #[test]
    fn lands_and_leakage() {
        let lp = LandParams {
            kv: 4.454e-8,
            leakage: 4.4e-13,
            delta: 1e4,
        };
        let (ps, pr) = (38e5, 1e5);
        // Null: only leakage, P->T total Cl (PS - Pr) when both chambers sit at mid pressure.
        let mid = 0.5 * (ps + pr);
        let f = valve_flows(&lp, 0.0, ps, mid, mid, pr);
        assert_eq!(f.pa + f.pb + f.at + f.bt, 0.0);
        assert!((f.from_supply() - 4.4e-13 * (ps - pr)).abs() < 1e-20);
        assert!((f.from_supply() * 6e4 - 0.1).abs() < 0.003);
        // Opening +0.5 meters P->A and B->T only.
        let f = valve_flows(&lp, 0.5, ps, 20e5, 10e5, pr);
        assert!(f.pb == 0.0 && f.at == 0.0 && f.pa > 0.0 && f.bt > 0.0);
        assert!(f.throttling_power(ps, 20e5, 10e5, pr) > 0.0);
        let f = valve_flows(&lp, -0.5, ps, 20e5, 10e5, pr);
        assert!(f.pa == 0.0 && f.bt == 0.0 && f.pb > 0.0 && f.at > 0.0);
    }
}
