//! The units this project's FMUs use, with their SI base-unit exponents and display units.
//!
//! Every `unit` a variable declares must be listed here; the model description carries the
//! definitions of exactly the units its variables use.

use std::f64::consts::PI;

/// Exponents of the FMI 2.0 base units (kg, m, s, A, K, mol, cd, rad).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub rad: i32,
}

#[derive(Debug, Clone, Copy)]
pub struct UnitDefinition {
    pub name: &'static str,
    /// None for units FMI cannot express with integer exponents (e.g. a valve constant in
    /// m^3/(s Pa^0.5)).
    pub base: Option<BaseUnit>,
    /// (name, factor, offset): display value = factor * value + offset.
    pub display_units: &'static [(&'static str, f64, f64)],
}

const fn b(kg: i32, m: i32, s: i32, a: i32, rad: i32) -> Option<BaseUnit> {
    Some(BaseUnit { kg, m, s, a, rad })
}

const DEG: f64 = 180.0 / PI;
const RPM: f64 = 30.0 / PI;

pub static UNITS: &[UnitDefinition] = &[
    UnitDefinition {
        name: "1",
        base: b(0, 0, 0, 0, 0),
        display_units: &[("%", 100.0, 0.0)],
    },
    UnitDefinition {
        name: "s",
        base: b(0, 0, 1, 0, 0),
        display_units: &[("ms", 1e3, 0.0)],
    },
    UnitDefinition {
        name: "Hz",
        base: b(0, 0, -1, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "1/s",
        base: b(0, 0, -1, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "rad",
        base: b(0, 0, 0, 0, 1),
        display_units: &[("deg", DEG, 0.0)],
    },
    UnitDefinition {
        name: "rad/s",
        base: b(0, 0, -1, 0, 1),
        display_units: &[("rpm", RPM, 0.0), ("deg/s", DEG, 0.0)],
    },
    UnitDefinition {
        name: "rad/s2",
        base: b(0, 0, -2, 0, 1),
        display_units: &[("deg/s2", DEG, 0.0)],
    },
    UnitDefinition {
        name: "m",
        base: b(0, 1, 0, 0, 0),
        display_units: &[("mm", 1e3, 0.0)],
    },
    UnitDefinition {
        name: "m/s",
        base: b(0, 1, -1, 0, 0),
        display_units: &[("mm/s", 1e3, 0.0)],
    },
    UnitDefinition {
        name: "m/s2",
        base: b(0, 1, -2, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "m2",
        base: b(0, 2, 0, 0, 0),
        display_units: &[("cm2", 1e4, 0.0)],
    },
    UnitDefinition {
        name: "m3",
        base: b(0, 3, 0, 0, 0),
        display_units: &[("cm3", 1e6, 0.0), ("L", 1e3, 0.0)],
    },
    UnitDefinition {
        name: "m3/s",
        base: b(0, 3, -1, 0, 0),
        display_units: &[("L/min", 6e4, 0.0)],
    },
    UnitDefinition {
        name: "m3/rad",
        base: b(0, 3, 0, 0, -1),
        display_units: &[("cm3/rev", 2.0 * PI * 1e6, 0.0)],
    },
    UnitDefinition {
        name: "m3/(s.Pa)",
        base: b(-1, 4, 1, 0, 0),
        display_units: &[("L/(min.bar)", 6e4 * 1e5, 0.0)],
    },
    UnitDefinition {
        name: "m3/(s.Pa0.5)",
        base: None,
        display_units: &[],
    },
    UnitDefinition {
        name: "kg",
        base: b(1, 0, 0, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "kg.m2",
        base: b(1, 2, 0, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "kg/m3",
        base: b(1, -3, 0, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "Pa",
        base: b(1, -1, -2, 0, 0),
        display_units: &[("bar", 1e-5, 0.0), ("MPa", 1e-6, 0.0)],
    },
    UnitDefinition {
        name: "Pa.s",
        base: b(1, -1, -1, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "Pa/s",
        base: b(1, -1, -3, 0, 0),
        display_units: &[("bar/s", 1e-5, 0.0)],
    },
    UnitDefinition {
        name: "Pa/m3",
        base: b(1, -4, -2, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "N",
        base: b(1, 1, -2, 0, 0),
        display_units: &[("kN", 1e-3, 0.0)],
    },
    UnitDefinition {
        name: "N/m",
        base: b(1, 0, -2, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "N.s/m",
        base: b(1, 0, -1, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "N.m",
        base: b(1, 2, -2, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "N.m.s/rad",
        base: b(1, 2, -1, 0, -1),
        display_units: &[],
    },
    UnitDefinition {
        name: "N.m/A",
        base: b(1, 2, -2, -1, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "N.m/rad",
        base: b(1, 2, -2, 0, -1),
        display_units: &[],
    },
    UnitDefinition {
        name: "W",
        base: b(1, 2, -3, 0, 0),
        display_units: &[("kW", 1e-3, 0.0)],
    },
    UnitDefinition {
        name: "J",
        base: b(1, 2, -2, 0, 0),
        display_units: &[("kJ", 1e-3, 0.0), ("Wh", 1.0 / 3600.0, 0.0)],
    },
    UnitDefinition {
        name: "A",
        base: b(0, 0, 0, 1, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "V",
        base: b(1, 2, -3, -1, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "Ohm",
        base: b(1, 2, -3, -2, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "H",
        base: b(1, 2, -2, -2, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "V/A",
        base: b(1, 2, -3, -2, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "V/(A.s)",
        base: b(1, 2, -4, -2, 0),
        display_units: &[],
    },
    // Controller gains: valve opening per metre of position error, and its integral gain.
    UnitDefinition {
        name: "1/m",
        base: b(0, -1, 0, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "1/(m.s)",
        base: b(0, -1, -1, 0, 0),
        display_units: &[],
    },
    UnitDefinition {
        name: "rad/(s.m)",
        base: b(0, -1, -1, 0, 1),
        display_units: &[],
    },
    UnitDefinition {
        name: "rad/(s.Pa)",
        base: b(-1, 1, 1, 0, 1),
        display_units: &[("rpm/bar", RPM * 1e5, 0.0)],
    },
];

/// The definition of a unit by name.
pub fn unit_definition(name: &str) -> Option<&'static UnitDefinition> {
    UNITS.iter().find(|u| u.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_names_are_unique() {
        for (i, u) in UNITS.iter().enumerate() {
            assert!(
                UNITS[i + 1..].iter().all(|w| w.name != u.name),
                "{} twice",
                u.name
            );
        }
    }

    #[test]
    fn display_factors() {
        let rpm = unit_definition("rad/s").unwrap().display_units[0];
        assert_eq!(rpm.0, "rpm");
        assert!((rpm.1 * 2.0 * PI - 60.0).abs() < 1e-12);
        let lmin = unit_definition("m3/s").unwrap().display_units[0];
        assert!((lmin.1 * 5.0 / 60000.0 - 5.0).abs() < 1e-12);
        assert_eq!(
            unit_definition("Pa").unwrap().display_units[0],
            ("bar", 1e-5, 0.0)
        );
    }
}
