//! The packaged FMUs under test: `$VPVC_FMU_DIR`, else `<workspace>/target/fmu`.

use harness::cosim::{Fmus, CONTROLLER_FILE, PLANT_FILE};
use std::path::{Path, PathBuf};

/// `$VPVC_FMU_DIR`, else `<workspace>/target/fmu` (where `cargo xtask fmu` writes them).
pub fn fmu_dir() -> PathBuf {
    match std::env::var_os("VPVC_FMU_DIR") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/fmu"),
    }
}

/// Loads both FMUs (each load unpacks and dlopens its own copy of the binary).
///
/// # Panics
/// If a file is missing or does not load: these checks fail, never skip, without the FMUs.
pub fn load() -> Fmus {
    let dir = fmu_dir();
    for f in [CONTROLLER_FILE, PLANT_FILE] {
        let p = dir.join(f);
        assert!(
            p.is_file(),
            "{} is missing: build the FMUs with `cargo xtask fmu` (or set VPVC_FMU_DIR to the folder holding them)",
            p.display()
        );
    }
    Fmus::load(&dir).unwrap_or_else(|e| panic!("loading the FMUs from {}: {e}", dir.display()))
}
