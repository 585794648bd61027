//! Through the FMI layer as a feedthrough master drives it (inputs set, commands read, then
//! the step), the controller takes the evaluation its fmi2GetReal made for the step's first
//! instant, and leaves the outputs at the step's end to the next get (pending.rs,
//! `CoSimModel::STEP_DEFERS_VALUES`). Checked bit for bit against the model stepped directly
//! (which, never given calculate_values before a step, evaluates afresh at each): at every point, with a tunable gain set between the
//! get and the step now and then, or the measured angles set again (then nothing kept may be
//! used), and with outputs read right
//! after a step, before any input is set (the deferred outputs then follow the old inputs).

use controller::{Controller, Mode};
use fmi_export::sys::*;
use fmi_export::testing::{initializing_instance, vr};
use fmi_export::{ffi, CoSimModel};
use model_description::{Causality, Kind};
use std::f64::consts::PI;

const TS: f64 = 1e-3;

fn demand(t: f64) -> [f64; 2] {
    let s = -20.0 - 40.0 * (2.0 * PI * 0.6 * t).cos();
    let e = 90.0 + 40.0 * (2.0 * PI * 0.3 * t).cos();
    [s.to_radians(), e.to_radians()]
}

fn real_outputs() -> Vec<u32> {
    Controller::variables()
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output && matches!(v.kind, Kind::Real(_)))
        .map(|(i, _)| i as u32)
        .collect()
}

#[test]
fn kept_and_deferred_evaluations_equal_fresh_ones_bit_for_bit() {
    let ok = fmi2Status_fmi2OK;
    let inputs = [
        vr::<Controller>("shoulder.angle_demand"),
        vr::<Controller>("elbow.angle_demand"),
        vr::<Controller>("shoulder.angle"),
        vr::<Controller>("elbow.angle"),
    ];
    let mode_vr = vr::<Controller>("mode");
    let outputs = real_outputs();
    let get = |m: &Controller| -> Vec<u64> {
        outputs
            .iter()
            .map(|&r| match &Controller::variables()[r as usize].kind {
                Kind::Real(rv) => (rv.get)(m).to_bits(),
                _ => unreachable!(),
            })
            .collect()
    };
    for mode in [Mode::Fpvc, Mode::Vpvc] {
        // SAFETY: the component lives until free_instance; every slice outlives its call.
        unsafe {
            let c = initializing_instance::<Controller>("kept");
            let m = mode as i32;
            assert_eq!(ffi::set_integer::<Controller>(c, &mode_vr, 1, &m), ok);
            let d = demand(0.0);
            let u = [d[0], d[1], d[0], d[1]];
            assert_eq!(
                ffi::set_real::<Controller>(c, inputs.as_ptr(), 4, u.as_ptr()),
                ok
            );
            assert_eq!(ffi::exit_initialization_mode::<Controller>(c), ok);

            let mut direct = Controller::new();
            direct.params.mode = mode;
            direct.inputs.angle_demand = d;
            direct.inputs.angle = d;
            direct.setup_experiment(0.0, None);
            direct.exit_initialization(0.0).unwrap();

            let mut out = vec![0.0; outputs.len()];
            // The shoulder's integral gain of this mode: a change shows in its integrator.
            let ki = vr::<Controller>(match mode {
                Mode::Fpvc => "fpvc.shoulder.ki",
                Mode::Vpvc => "vpvc.shoulder.ki",
            });
            let mut gain = direct.params.gains()[0].ki;
            let mut t = 0.0;
            for k in 0..3000u32 {
                let (d, y) = (demand(t), demand(t - 0.02));
                let u = [d[0], d[1], y[0], y[1]];
                assert_eq!(
                    ffi::set_real::<Controller>(c, inputs.as_ptr(), 4, u.as_ptr()),
                    ok
                );
                let st = ffi::get_real::<Controller>(
                    c,
                    outputs.as_ptr(),
                    outputs.len(),
                    out.as_mut_ptr(),
                );
                assert_eq!(st, ok);
                direct.inputs.angle_demand = d;
                direct.inputs.angle = y;
                // The reference's outputs from a copy, so that it never keeps an evaluation.
                let mut probe = direct.clone();
                probe.calculate_values(t);
                let bits: Vec<u64> = out.iter().map(|x| x.to_bits()).collect();
                assert_eq!(bits, get(&probe), "{mode:?} outputs at step {k}");
                if k % 7 == 3 {
                    // A gain set between the get and the step: the step must evaluate afresh.
                    gain *= 1.01;
                    assert_eq!(ffi::set_real::<Controller>(c, &ki, 1, &gain), ok);
                    match mode {
                        Mode::Fpvc => direct.params.fpvc_gains[0].ki = gain,
                        Mode::Vpvc => direct.params.vpvc_gains[0].ki = gain,
                    }
                }
                if k % 13 == 6 {
                    // The measured angles set again, otherwise, between the get and the step.
                    let y = [y[0] + 1e-3, y[1] - 1e-3];
                    assert_eq!(
                        ffi::set_real::<Controller>(c, &inputs[2], 2, y.as_ptr()),
                        ok
                    );
                    direct.inputs.angle = y;
                }
                assert_eq!(ffi::do_step::<Controller>(c, t, TS, 1), ok);
                direct.do_step(t, TS).unwrap();
                t = (k + 1) as f64 * TS;
                if k % 11 == 5 {
                    // Read before any input is set: the deferred outputs, from the old inputs.
                    let st = ffi::get_real::<Controller>(
                        c,
                        outputs.as_ptr(),
                        outputs.len(),
                        out.as_mut_ptr(),
                    );
                    assert_eq!(st, ok);
                    let bits: Vec<u64> = out.iter().map(|x| x.to_bits()).collect();
                    assert_eq!(bits, get(&direct), "{mode:?} outputs after step {k}");
                }
            }
            ffi::free_instance::<Controller>(c);
        }
    }
}
