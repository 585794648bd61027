//! The arm's constants are kept between steps (`Plant::arm_now`): a parameter they come from,
//! set between two steps, must reach both the next step and the outputs after it.

use arm_model::Pose;
use plant::Plant;

/// A plant moving (valves open), stepped `n` times by 1 ms.
fn moving(n: usize) -> Plant {
    let mut p = Plant::default();
    p.inputs.valve_command = [0.3, -0.2];
    p.inputs.speed_command = 150.0;
    p.initialise().unwrap();
    for _ in 0..n {
        p.advance(1e-3).unwrap();
    }
    p
}

#[test]
fn a_mass_set_between_steps_changes_the_next_step() {
    let mut same = moving(20);
    let mut changed = same.clone();
    changed.params.arm.m3 = 2.0; // a payload at the hand
    for _ in 0..5 {
        same.advance(1e-3).unwrap();
        changed.advance(1e-3).unwrap();
    }
    // 2 kg at the hand slows the shoulder: well beyond rounding after 5 ms
    let dq = changed.out.angular_velocity[0] - same.out.angular_velocity[0];
    assert!(dq.abs() > 1e-4, "the payload did not reach the step: {dq}");
}

#[test]
fn a_mount_set_between_steps_moves_the_rod() {
    let mut same = moving(20);
    let mut changed = same.clone();
    changed.params.cylinders[0].mount.a += 0.01;
    same.advance(1e-3).unwrap();
    changed.advance(1e-3).unwrap();
    let dx = changed.out.cylinder_position[0] - same.out.cylinder_position[0];
    // 10 mm more between the shoulder's pivots: about as much more rod extension
    assert!(dx > 5e-3, "the mount did not reach the outputs: {dx}");
}

#[test]
fn a_length_set_between_steps_moves_the_hand_in_the_outputs() {
    let mut p = moving(20);
    p.params.arm.l2 = 0.4;
    p.advance(1e-3).unwrap();
    let pose = Pose::new(p.out.angle);
    assert_eq!(p.out.hand_position, p.arm().body.hand_position_at(&pose));
}
