//! The `arm_plant` FMU: the export layer's 34 FMI 2.0 functions for `plant::Plant`.

fmi_export::export_fmu!(plant::Plant);
