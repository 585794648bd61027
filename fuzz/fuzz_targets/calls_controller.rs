//! Arbitrary FMI call sequences against the arm_controller FMU's exported functions.
#![no_main]

fmi_fuzz_driver::fuzz_fmu!(controller::Controller);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fmi_fuzz_driver::calls::run::<controller::Controller>(&api(), data);
});
