//! No parameter value the model description allows makes an output NaN: every Real
//! parameter at its min, at its max and (where 0 is allowed) at a subnormal, one at a time,
//! with a moving demand.

use controller::Controller;
use fmi_export::model_description::{Causality, Kind};
use fmi_export::CoSimModel;

fn outputs_finite(c: &Controller) -> Result<(), String> {
    for v in Controller::variables() {
        if let Kind::Real(r) = &v.kind {
            let x = (r.get)(c);
            if !x.is_finite() {
                return Err(format!("{} = {x}", v.name));
            }
        }
    }
    Ok(())
}

fn run(name: &str, value: f64) -> Result<(), String> {
    let mut c = Controller::new();
    let v = Controller::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap();
    let Kind::Real(r) = &v.kind else {
        unreachable!()
    };
    (r.set.unwrap())(&mut c, value);
    c.inputs.angle_demand = [-0.5, 1.6];
    c.inputs.angle = [-0.5, 1.6];
    c.exit_initialization(0.0)?;
    let mut t = 0.0;
    for k in 0..400 {
        let s = (k as f64 * 0.01).sin();
        c.inputs.angle_demand = [-0.5 + 0.4 * s, 1.6 - 0.4 * s];
        c.inputs.angle = [-0.5 + 0.3 * s, 1.6 - 0.35 * s];
        c.calculate_values(t);
        outputs_finite(&c).map_err(|e| format!("t = {t}: {e}"))?;
        c.do_step(t, 1e-3)?;
        t += 1e-3;
    }
    outputs_finite(&c)
}

#[test]
fn every_parameter_at_its_limits_keeps_outputs_finite() {
    let mut failures = Vec::new();
    for v in Controller::variables() {
        if v.causality != Causality::Parameter {
            continue;
        }
        let Kind::Real(r) = &v.kind else { continue };
        let mut values = vec![];
        values.extend(r.min);
        values.extend(r.max);
        if r.min == Some(0.0) {
            values.push(1e-310);
        }
        for x in values {
            if let Err(e) = run(v.name, x) {
                failures.push(format!("{} = {x:e}: {e}", v.name));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
