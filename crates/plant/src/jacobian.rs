//! The Jacobian of the plant's stiff block, in closed form, for the Rosenbrock-W method
//! ([`crate::integrator::rosenbrock`]).
//!
//! The block is the first [`M`] states: the two spools (position, speed), the four chamber
//! pressures, the supply pressure, the motor speed and its speed-loop integrator. Every stiff
//! mode of the plant lives there (arm-parameters.md 1.5). Left out, as zero: the columns of
//! the joint angles and rates (the chambers' volumes and the pistons' flows `A v`, the
//! 11/36 Hz hydraulic-mechanical coupling) and the rows of the arm and of the energy
//! integrals. A W-method keeps its order with this approximation; the modes it leaves out
//! are treated explicitly, and are far from their stability limit at the steps taken.
//!
//! Each partial follows the branch `model::evaluate` takes at this state (spool slew and
//! stroke limits, cavitation floor, relief cracking, torque limit and anti-windup); at a
//! branch point either side is a valid approximation. `jacobian_matches_finite_differences`
//! checks it against the derivative function.

use crate::arm::Arm;
use crate::integrator::rosenbrock::LinearlyImplicit;
use crate::model::{idx, Inputs, N};
use crate::params::Params;
use nalgebra::{SMatrix, SVector, LU, U7};

/// Size of the stiff block: the states `0..M` of [`idx`].
pub const M: usize = idx::INTEG + 1;
/// The spools' states, `0..SPOOLS`: nothing else enters their equations, so `J` is block
/// lower triangular (spools, then pressures and motor).
const SPOOLS: usize = 4;
/// The pressures and the motor, `SPOOLS..M`.
const P: usize = M - SPOOLS;

/// The Rosenbrock-W method's linear algebra for the plant: `J` from [`stiff_block`],
/// `d I - J` solved by blocks: each spool's 2 x 2 in closed form, then the 7 x 7 of the
/// pressures and the motor (LU with partial pivoting, nalgebra, on the stack) with the
/// spools' flows moved to the right-hand side.
pub struct StiffSolver<'a> {
    params: &'a Params,
    arm: &'a Arm,
    inputs: &'a Inputs,
    j: SMatrix<f64, M, M>,
    /// Inverse of each spool's `d I - J` block (rows x, x').
    spool_inv: [[[f64; 2]; 2]; 2],
    lu: Option<LU<f64, U7, U7>>,
}

impl<'a> StiffSolver<'a> {
    pub fn new(params: &'a Params, arm: &'a Arm, inputs: &'a Inputs) -> Self {
        StiffSolver {
            params,
            arm,
            inputs,
            j: SMatrix::zeros(),
            spool_inv: [[[0.0; 2]; 2]; 2],
            lu: None,
        }
    }
}

impl LinearlyImplicit<N> for StiffSolver<'_> {
    fn jacobian(&mut self, y: &[f64; N]) {
        stiff_block(self.params, self.arm, self.inputs, y, &mut self.j);
    }

    fn factor(&mut self, d: f64) -> bool {
        use idx::{X, XD};
        let j = &self.j;
        let mut ok = true;
        for i in 0..2 {
            let (a, b) = (d - j[(X[i], X[i])], -j[(X[i], XD[i])]);
            let (c, e) = (-j[(XD[i], X[i])], d - j[(XD[i], XD[i])]);
            let det = a * e - b * c;
            ok &= det != 0.0 && det.is_finite();
            self.spool_inv[i] = [[e / det, -b / det], [-c / det, a / det]];
        }
        let w = SMatrix::<f64, P, P>::from_fn(|r, c| {
            let diag = if r == c { d } else { 0.0 };
            diag - j[(SPOOLS + r, SPOOLS + c)]
        });
        let lu = w.lu();
        ok &= lu.is_invertible();
        self.lu = Some(lu);
        ok
    }

    fn solve(&self, d: f64, r: &mut [f64; N]) {
        use idx::{X, XD};
        for i in 0..2 {
            let (rx, rv) = (r[X[i]], r[XD[i]]);
            let m = &self.spool_inv[i];
            r[X[i]] = m[0][0] * rx + m[0][1] * rv;
            r[XD[i]] = m[1][0] * rx + m[1][1] * rv;
        }
        let mut b = SVector::<f64, P>::from_fn(|k, _| {
            let row = SPOOLS + k;
            let mut v = r[row];
            for (c, rc) in r[..SPOOLS].iter().enumerate() {
                v += self.j[(row, c)] * rc;
            }
            v
        });
        if let Some(lu) = &self.lu {
            lu.solve_mut(&mut b);
        }
        r[SPOOLS..M].copy_from_slice(b.as_slice());
        for v in &mut r[M..] {
            *v /= d;
        }
    }
}

/// Slope of [`crate::orifice::reg_root`]: `(x^2/2 + d^2) (x^2 + d^2)^(-5/4)`.
#[inline]
fn reg_root_slope(x: f64, delta: f64) -> f64 {
    let s = x * x + delta * delta;
    let r = s.sqrt().sqrt();
    (0.5 * x * x + delta * delta) / (s * r)
}

/// `df/dy` of the stiff block at `y` with the inputs `u` (already clamped), into `j`.
pub fn stiff_block(p: &Params, arm: &Arm, u: &Inputs, y: &[f64; N], j: &mut SMatrix<f64, M, M>) {
    use crate::orifice::reg_root;
    use idx::*;
    j.fill(0.0);
    let floor = p.pressure_floor;
    let pr = p.return_pressure;
    let bulk = p.bulk_modulus;
    let (kv, cl, delta) = (p.lands.kv, p.lands.leakage, p.lands.delta);
    let cp = p.cylinder.piston_leakage;
    let ps = y[PS].max(floor);
    let s = &p.supply;
    // net inflow of the supply node and its partials (the valves' draw subtracted below)
    let w = y[W];
    let q_relief = s.relief_flow(ps);
    let mut q_supply = s.pump_flow(w) - s.pump_leak(ps) - q_relief;
    let mut d_supply_ps = -s.pump_leakage - if q_relief > 0.0 { s.relief_gain } else { 0.0 };
    if w > 0.0 {
        j[(PS, W)] = s.displacement; // scaled below
    }

    for i in 0..2 {
        // spool: mirrors valve::spool_derivatives
        let sp = &p.spool;
        let (x, v) = (y[X[i]], y[XD[i]]);
        let uc = u.valve_command[i].clamp(-1.0, 1.0);
        let dv = sp.wn * sp.wn * (uc - x) - 2.0 * sp.zeta * sp.wn * v;
        let (mut jvx, mut jvv) = (-sp.wn * sp.wn, -2.0 * sp.zeta * sp.wn);
        let mut dv_eff = dv;
        if (v >= sp.slew_rate && dv > 0.0) || (v <= -sp.slew_rate && dv < 0.0) {
            (jvx, jvv, dv_eff) = (0.0, 0.0, 0.0);
        }
        let dx = v.clamp(-sp.slew_rate, sp.slew_rate);
        let mut jxv = if v.abs() < sp.slew_rate { 1.0 } else { 0.0 };
        if (x >= 1.0 && dx > 0.0) || (x <= -1.0 && dx < 0.0) {
            jxv = 0.0;
            if dv_eff * x > 0.0 {
                (jvx, jvv) = (0.0, 0.0);
            }
        }
        j[(X[i], XD[i])] = jxv;
        j[(XD[i], X[i])] = jvx;
        j[(XD[i], XD[i])] = jvv;

        // lands and leakage: mirrors valve::valve_flows (x clamped to the stroke)
        let xc = x.clamp(-1.0, 1.0);
        let inside = x.abs() < 1.0;
        let (op, on) = (xc.max(0.0), (-xc).max(0.0));
        let pa = y[PA[i]].max(floor);
        let pb = y[PB[i]].max(floor);
        let (r_pa, r_at) = (reg_root(ps - pa, delta), reg_root(pa - pr, delta));
        let (r_pb, r_bt) = (reg_root(ps - pb, delta), reg_root(pb - pr, delta));
        let (g_pa, g_at) = (
            kv * op * reg_root_slope(ps - pa, delta),
            kv * on * reg_root_slope(pa - pr, delta),
        );
        let (g_pb, g_bt) = (
            kv * on * reg_root_slope(ps - pb, delta),
            kv * op * reg_root_slope(pb - pr, delta),
        );
        // d/dx of each land's flow (zero outside the stroke, one side of the null)
        let (dx_pos, dx_neg) = if !inside {
            (0.0, 0.0)
        } else if xc >= 0.0 {
            (kv, 0.0)
        } else {
            (0.0, kv)
        };
        let into_a = kv * op * r_pa + cl * (ps - pa) - kv * on * r_at - cl * (pa - pr);
        let into_b = kv * on * r_pb + cl * (ps - pb) - kv * op * r_bt - cl * (pb - pr);
        let drawn = kv * op * r_pa + kv * on * r_pb + cl * (ps - pa) + cl * (ps - pb);
        q_supply -= drawn;

        // chambers: mirrors cylinder::pressure_rate (no change below the floor while emptying)
        let c = &p.cylinders[i];
        let q_i = [y[Q[0]], y[Q[1]]];
        let xp = arm.mounts[i].extension(q_i[i]);
        let vel = arm.mounts[i].dxp_dq(q_i[i]) * y[QD[i]];
        let (va, vb) = c.chamber_volumes(xp);
        let ql = cp * (pa - pb);
        let qa = into_a - ql - c.ap * vel;
        let qb = into_b + ql + c.ar * vel;
        if !(y[PA[i]] <= floor && qa < 0.0) {
            let k = bulk / va;
            j[(PA[i], X[i])] = k * (dx_pos * r_pa + dx_neg * r_at);
            j[(PA[i], PS)] = k * (g_pa + cl);
            j[(PA[i], PA[i])] = k * (-g_pa - g_at - 2.0 * cl - cp);
            j[(PA[i], PB[i])] = k * cp;
        }
        if !(y[PB[i]] <= floor && qb < 0.0) {
            let k = bulk / vb;
            j[(PB[i], X[i])] = k * (-dx_neg * r_pb - dx_pos * r_bt);
            j[(PB[i], PS)] = k * (g_pb + cl);
            j[(PB[i], PB[i])] = k * (-g_pb - g_bt - 2.0 * cl - cp);
            j[(PB[i], PA[i])] = k * cp;
        }
        // the supply loses what the valve draws (unscaled here)
        j[(PS, X[i])] = -(dx_pos * r_pa - dx_neg * r_pb);
        j[(PS, PA[i])] = g_pa + cl;
        j[(PS, PB[i])] = g_pb + cl;
        d_supply_ps -= g_pa + g_pb + 2.0 * cl;
    }
    j[(PS, PS)] = d_supply_ps;
    if y[PS] <= floor && q_supply < 0.0 {
        for k in 0..M {
            j[(PS, k)] = 0.0;
        }
    } else {
        let k = bulk / s.hose_volume;
        for c in 0..M {
            j[(PS, c)] *= k;
        }
    }

    // servomotor and speed loop: mirrors motor::MotorParams::evaluate and pump_torque
    let m = &p.motor;
    let w_cmd = m.clamp_command(u.speed_command);
    let err = w_cmd - w;
    let t_unsat = m.kp * err + y[INTEG];
    let t_lim = m.torque_limit(w);
    let hydraulic = s.displacement * ps;
    let dload_dps = if hydraulic >= 0.0 {
        s.displacement / m.eta_hm
    } else {
        s.displacement * m.eta_hm
    };
    // the pump's viscous drag and the motor's own (friction and iron loss, drive_losses.rs)
    let dload_dw = if w > 0.0 { m.pump_viscous } else { 0.0 } + m.losses.drag_slope(w);
    let load = m.pump_torque(s.displacement, ps, w.max(0.0)) + m.losses.drag_torque(w);
    let torque = t_unsat.clamp(-t_lim, t_lim);
    let dw = (torque - load) / m.inertia;
    if !((w <= 0.0 && dw < 0.0) || (w >= m.speed_max && dw > 0.0)) {
        let in_range = t_unsat.abs() < t_lim;
        j[(W, W)] = (if in_range { -m.kp } else { 0.0 } - dload_dw) / m.inertia;
        j[(W, INTEG)] = if in_range { 1.0 / m.inertia } else { 0.0 };
        j[(W, PS)] = if y[PS] > floor {
            -dload_dps / m.inertia
        } else {
            0.0
        };
    }
    let saturated = (t_unsat > t_lim && err > 0.0) || (t_unsat < -t_lim && err < 0.0);
    if !saturated {
        j[(INTEG, W)] = -m.ki;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::evaluate;
    use crate::Plant;

    /// Central differences of `evaluate` over the stiff block.
    fn numeric(p: &Params, arm: &Arm, u: &Inputs, y: &[f64; N]) -> SMatrix<f64, M, M> {
        let mut j = SMatrix::<f64, M, M>::zeros();
        let scale = [1e-6, 1e-4, 1e-6, 1e-4, 1.0, 1.0, 1.0, 1.0, 1.0, 1e-4, 1e-6];
        for c in 0..M {
            let (mut yp, mut ym) = (*y, *y);
            yp[c] += scale[c];
            ym[c] -= scale[c];
            let (mut fp, mut fm) = ([0.0; N], [0.0; N]);
            evaluate(p, arm, u, &yp, &mut fp);
            evaluate(p, arm, u, &ym, &mut fm);
            for r in 0..M {
                j[(r, c)] = (fp[r] - fm[r]) / (2.0 * scale[c]);
            }
        }
        j
    }

    #[test]
    fn block_solve_is_the_dense_solve() {
        let mut m = Plant::default();
        m.inputs.valve_command = [0.4, -0.3];
        m.inputs.speed_command = 200.0;
        m.initialise().unwrap();
        let arm = m.arm();
        let mut y = m.y;
        y[idx::X[0]] = 0.3;
        y[idx::X[1]] = -0.2;
        let mut s = StiffSolver::new(&m.params, &arm, &m.inputs);
        s.jacobian(&y);
        let d = 1.0 / (1e-3 * 0.4358);
        assert!(s.factor(d));
        let mut r = [0.0; N];
        for (k, v) in r.iter_mut().enumerate() {
            *v = (k as f64 * 0.37).sin() * 10f64.powi(k as i32 % 5);
        }
        let mut u = r;
        s.solve(d, &mut u);
        let w = SMatrix::<f64, M, M>::identity() * d - s.j;
        let dense = w
            .lu()
            .solve(&SVector::<f64, M>::from_column_slice(&r[..M]))
            .unwrap();
        for k in 0..M {
            assert!((u[k] - dense[k]).abs() <= 1e-12 * dense.amax(), "u[{k}]");
        }
        for k in M..N {
            assert_eq!(u[k], r[k] / d);
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        // states away from the branch points: metering either way, the relief flowing or
        // not, the motor in its linear range
        let cases: [(f64, [f64; 2], f64, f64); 4] = [
            (100e5, [0.3, -0.2], 150.0, 30e5),
            (38e5, [-0.5, 0.7], 300.0, 38.6e5),
            (38e5, [0.02, -0.01], 250.0, 38.2e5),
            (100e5, [0.05, -0.04], 20.0, 10e5),
        ];
        for (crack, cmd, w_cmd, ps) in cases {
            let mut p = Params::default();
            p.supply.cracking_pressure = crack;
            p.supply_pressure_start = ps.min(crack);
            let mut m = Plant::with_params(p);
            m.inputs.valve_command = cmd;
            m.inputs.speed_command = w_cmd;
            m.initialise().unwrap();
            // move off the initial equilibrium: open spools, moving arm, a pressure off
            let mut y = m.y;
            y[idx::X[0]] = cmd[0] * 0.8;
            y[idx::X[1]] = cmd[1] * 0.8;
            y[idx::XD[0]] = 5.0;
            y[idx::XD[1]] = -3.0;
            y[idx::PS] = ps;
            y[idx::QD[0]] = 0.2;
            y[idx::W] = w_cmd * 0.97;
            let arm = m.arm();
            let mut a = SMatrix::<f64, M, M>::zeros();
            stiff_block(&m.params, &arm, &m.inputs, &y, &mut a);
            let n = numeric(&m.params, &arm, &m.inputs, &y);
            for r in 0..M {
                // entries relative to the row's largest
                let row_max = (0..M).map(|c| n[(r, c)].abs()).fold(1e-300, f64::max);
                for c in 0..M {
                    let d = (a[(r, c)] - n[(r, c)]).abs();
                    assert!(
                        d <= 1e-5 * row_max,
                        "PS {ps}, cmd {cmd:?}: J[{r},{c}] = {} analytic, {} numeric",
                        a[(r, c)],
                        n[(r, c)]
                    );
                }
            }
        }
    }
}
