use plant::{Params, Plant};
fn main() {
    let mut p = Params::default();
    p.supply.cracking_pressure = 38e5;
    p.supply_pressure_start = 38e5;
    let mut m = Plant::with_params(p);
    m.initialise().unwrap();
    m.inputs.speed_command = 200.0;
    let t0 = std::time::Instant::now();
    let n = 20000;
    for k in 0..n {
        let t = k as f64 * 1e-3;
        m.inputs.valve_command = [
            0.25 * (2.0 * std::f64::consts::PI * 0.5 * t).sin(),
            -0.25 * (2.0 * std::f64::consts::PI * 0.6 * t).sin(),
        ];
        m.advance(1e-3).unwrap();
        if k % 500 == 0 {
            let o = &m.out;
            println!("t={:.2} q=({:.1},{:.1}) xp=({:.1},{:.1})mm pa/pb=({:.1},{:.1}|{:.1},{:.1}) ps={:.2} w={:.0} relief={:.2}L/min P={:.1} res={:.3e} h={:.2e}",
              t, o.angle[0].to_degrees(), o.angle[1].to_degrees(), o.cylinder_position[0]*1e3, o.cylinder_position[1]*1e3,
              o.pressure_a[0]/1e5, o.pressure_b[0]/1e5, o.pressure_a[1]/1e5, o.pressure_b[1]/1e5, o.supply_pressure/1e5, o.motor_speed, o.relief_flow*6e4, o.powers.hydraulic, m.energy_residual(), m.solver.h);
        }
    }
    let el = t0.elapsed().as_secs_f64();
    println!("{:?} elapsed {el:.3}s RTF {:.0}", m.solver.stats, 20.0 / el);
    let e = m.energies();
    println!("{e:?} stored {}", m.stored_energy());
}
