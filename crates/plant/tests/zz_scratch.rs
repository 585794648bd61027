use plant::integrator::Method;
use plant::{Params, Plant};
use std::f64::consts::PI;

fn run(sub: usize, method: Method, tol: f64) -> (Vec<[f64; 4]>, plant::integrator::Stats) {
    let mut p = Params::default();
    p.supply.cracking_pressure = 38e5;
    p.supply_pressure_start = 38e5;
    p.method = method;
    p.tolerance = tol;
    p.angle_start = [-30f64.to_radians(), 100f64.to_radians()];
    let mut m = Plant::with_params(p);
    m.inputs.speed_command = 250.0;
    m.initialise().unwrap();
    let mut out = Vec::new();
    for k in 0..200 {
        let t = k as f64 * 1e-2;
        m.inputs.valve_command = [
            0.3 * (2.0 * PI * 0.5 * t).sin(),
            -0.3 * (2.0 * PI * 0.6 * t).sin(),
        ];
        for _ in 0..sub {
            m.advance(1e-2 / sub as f64).unwrap();
        }
        out.push([
            m.out.angle[0],
            m.out.angle[1],
            m.out.supply_pressure,
            m.out.pressure_a[0],
        ]);
    }
    (out, m.solver.stats)
}
fn md(a: &[[f64; 4]], b: &[[f64; 4]]) -> [f64; 4] {
    let mut d = [0.0f64; 4];
    for (x, y) in a.iter().zip(b) {
        for i in 0..4 {
            d[i] = d[i].max((x[i] - y[i]).abs());
        }
    }
    d
}
#[test]
fn scratch() {
    let (r, _) = run(10, Method::Dopri5, 1e-10);
    for (sub, m, tol) in [
        (1, Method::Rosenbrock, 1e-4),
        (10, Method::Rosenbrock, 1e-4),
        (1, Method::Rosenbrock, 1e-5),
        (10, Method::Rosenbrock, 1e-5),
        (1, Method::Dopri5, 1e-6),
        (10, Method::Dopri5, 1e-6),
    ] {
        let (a, s) = run(sub, m, tol);
        eprintln!("{sub} {m:?} {tol}: vs ref {:?} stats {s:?}", md(&a, &r));
    }
}
