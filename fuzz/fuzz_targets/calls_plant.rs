//! Arbitrary FMI call sequences against the arm_plant FMU's exported functions.
#![no_main]

fmi_fuzz_driver::fuzz_fmu!(plant::Plant);

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fmi_fuzz_driver::calls::run::<plant::Plant>(&api(), data);
});
