//! The `arm_controller` FMU: the export layer's 34 FMI 2.0 functions for `controller::Controller`.

fmi_export::export_fmu!(controller::Controller);
