//! Writes the seed corpus of `state_plant`: `seeds_plant OUT_DIR`.
fmi_fuzz_driver::fuzz_fmu!(plant::Plant);

fn main() {
    fmi_fuzz_driver::seeds::main::<plant::Plant>(&api());
}
