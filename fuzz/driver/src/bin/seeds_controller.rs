//! Writes the seed corpus of `state_controller`: `seeds_controller OUT_DIR`.
fmi_fuzz_driver::fuzz_fmu!(controller::Controller);

fn main() {
    fmi_fuzz_driver::seeds::main::<controller::Controller>(&api());
}
