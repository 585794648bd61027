//! The FMI 2.0 function table of one FMU, as a C master holds it after dlsym.

use fmi_export::sys::*;

/// Pointers to the 34 exported functions (the FMI headers' `*TYPE`s). Built by
/// [`crate::fuzz_fmu!`]; every pointer is `Some`.
pub struct Api {
    pub get_types_platform: fmi2GetTypesPlatformTYPE,
    pub get_version: fmi2GetVersionTYPE,
    pub set_debug_logging: fmi2SetDebugLoggingTYPE,
    pub instantiate: fmi2InstantiateTYPE,
    pub free_instance: fmi2FreeInstanceTYPE,
    pub setup_experiment: fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    pub exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    pub terminate: fmi2TerminateTYPE,
    pub reset: fmi2ResetTYPE,
    pub get_real: fmi2GetRealTYPE,
    pub get_integer: fmi2GetIntegerTYPE,
    pub get_boolean: fmi2GetBooleanTYPE,
    pub get_string: fmi2GetStringTYPE,
    pub set_real: fmi2SetRealTYPE,
    pub set_integer: fmi2SetIntegerTYPE,
    pub set_boolean: fmi2SetBooleanTYPE,
    pub set_string: fmi2SetStringTYPE,
    pub get_fmu_state: fmi2GetFMUstateTYPE,
    pub set_fmu_state: fmi2SetFMUstateTYPE,
    pub free_fmu_state: fmi2FreeFMUstateTYPE,
    pub serialized_fmu_state_size: fmi2SerializedFMUstateSizeTYPE,
    pub serialize_fmu_state: fmi2SerializeFMUstateTYPE,
    pub deserialize_fmu_state: fmi2DeSerializeFMUstateTYPE,
    pub get_directional_derivative: fmi2GetDirectionalDerivativeTYPE,
    pub set_real_input_derivatives: fmi2SetRealInputDerivativesTYPE,
    pub get_real_output_derivatives: fmi2GetRealOutputDerivativesTYPE,
    pub do_step: fmi2DoStepTYPE,
    pub cancel_step: fmi2CancelStepTYPE,
    pub get_status: fmi2GetStatusTYPE,
    pub get_real_status: fmi2GetRealStatusTYPE,
    pub get_integer_status: fmi2GetIntegerStatusTYPE,
    pub get_boolean_status: fmi2GetBooleanStatusTYPE,
    pub get_string_status: fmi2GetStringStatusTYPE,
}

/// The function `$api.$f` (panics if the table lacks it, which `fuzz_fmu!` never builds).
#[macro_export]
macro_rules! f {
    ($api:expr, $f:ident) => {
        $api.$f.expect(stringify!($f))
    };
}

/// Checks the invariant "every status is a valid fmi2Status" and returns it. fmi2Pending
/// is invalid too: these FMUs step synchronously.
#[track_caller]
pub fn checked(what: &str, s: fmi2Status) -> fmi2Status {
    assert!(
        s <= fmi2Status_fmi2Fatal,
        "{what} returned {s}, not an fmi2Status an FMU stepping synchronously may return"
    );
    crate::logger::assert_no_internal_error(what);
    s
}

pub const OK: fmi2Status = fmi2Status_fmi2OK;
pub const WARNING: fmi2Status = fmi2Status_fmi2Warning;

/// fmi2OK or fmi2Warning: the call did what it was asked.
pub fn succeeded(s: fmi2Status) -> bool {
    s == OK || s == WARNING
}
