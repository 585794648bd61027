//! The paper's two pairings of the FMUs as SSP 1.0 parameter sets (SSV files), written beside
//! them from their model descriptions (so from the Rust declarations, never by hand): the
//! controller's `mode`, and the plant's `relief.cracking_pressure` at the supply pressure that
//! mode assumes the relief holds: FPVC's `fpvc.supply_pressure` (38 bar; against the plant's
//! default 100 bar FPVC limit-cycles), VPVC's ceiling `vpvc.supply_pressure_max` (100 bar).
//! Parameter names are `controller.<variable>` and `plant.<variable>`, the components'
//! names in the harness (bind the set at system level, or per component with that prefix).
//! The mode is written as `ssv:Integer`, its item's value, the item named in the parameter's
//! description: fmpy sets an `ssv:Enumeration` with `int()` of the item's name (and fails),
//! OMSimulator's importer refuses one (`Unknown ParameterBinding-type`); both set an
//! Integer on the Enumeration variable, as the harness does.

use crate::Result;
use quick_xml::escape::escape;
use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

/// (file name, the controller's `Mode` item, the controller's variable the relief is set to).
pub(crate) const PAIRINGS: &[(&str, &str, &str)] = &[
    ("arm_pair_fpvc", "FPVC", "fpvc.supply_pressure"),
    ("arm_pair_vpvc", "VPVC", "vpvc.supply_pressure_max"),
];
pub(crate) const MODE: &str = "mode";
pub(crate) const RELIEF: &str = "relief.cracking_pressure";

/// What a model description declares, as far as the pairings and the SSP need it.
#[derive(Debug, Default)]
pub(crate) struct Description {
    /// Variable name -> its type element's attributes (`unit`, `start`, `declaredType`, ...),
    /// and under [`TYPE`] the type element's name (`Real`, `Integer`, ...).
    pub(crate) variables: BTreeMap<String, BTreeMap<String, String>>,
    /// Variable name -> its ScalarVariable's attributes (`causality`, `variability`, ...).
    pub(crate) scalars: BTreeMap<String, BTreeMap<String, String>>,
    /// The variable names in declaration order.
    pub(crate) order: Vec<String>,
    /// Enumeration type -> its (item name, value), in order.
    pub(crate) enumerations: BTreeMap<String, Vec<(String, String)>>,
    /// Unit -> its `BaseUnit` attributes.
    pub(crate) units: BTreeMap<String, Vec<(String, String)>>,
    /// `DefaultExperiment` attributes.
    pub(crate) default_experiment: BTreeMap<String, String>,
}

/// The key under which [`Description::variables`] keeps the type element's name.
pub(crate) const TYPE: &str = "#type";

fn attributes(e: &BytesStart) -> Result<Vec<(String, String)>> {
    e.attributes()
        .map(|a| {
            let a = a.map_err(|e| e.to_string())?;
            let value = a.unescape_value().map_err(|e| e.to_string())?;
            Ok((
                String::from_utf8_lossy(a.key.as_ref()).into_owned(),
                value.into_owned(),
            ))
        })
        .collect()
}

fn attribute(attrs: &[(String, String)], key: &str) -> Option<String> {
    attrs.iter().find(|a| a.0 == key).map(|a| a.1.clone())
}

pub(crate) fn read(xml: &str) -> Result<Description> {
    let mut d = Description::default();
    let mut reader = Reader::from_str(xml);
    let (mut variable, mut simple_type, mut unit) = (None, None, None);
    loop {
        match reader.read_event().map_err(|e| e.to_string())? {
            Event::Start(e) | Event::Empty(e) => {
                let attrs = attributes(&e)?;
                let name = attribute(&attrs, "name");
                match (e.name().as_ref(), &variable) {
                    (b"ScalarVariable", _) => {
                        if let Some(n) = &name {
                            d.order.push(n.clone());
                            d.scalars.insert(n.clone(), attrs.into_iter().collect());
                        }
                        variable = name
                    }
                    (b"Real" | b"Integer" | b"Enumeration" | b"Boolean" | b"String", Some(v)) => {
                        let mut a: BTreeMap<String, String> = attrs.into_iter().collect();
                        a.insert(
                            TYPE.into(),
                            String::from_utf8_lossy(e.name().as_ref()).into_owned(),
                        );
                        d.variables.insert(v.clone(), a);
                    }
                    (b"DefaultExperiment", _) => {
                        d.default_experiment = attrs.into_iter().collect();
                    }
                    (b"SimpleType", _) => simple_type = name,
                    (b"Item", _) => {
                        let (Some(t), Some(n)) = (&simple_type, name) else {
                            continue;
                        };
                        let value = attribute(&attrs, "value").unwrap_or_default();
                        d.enumerations
                            .entry(t.clone())
                            .or_default()
                            .push((n, value));
                    }
                    (b"Unit", _) => unit = name,
                    (b"BaseUnit", _) => {
                        if let Some(u) = &unit {
                            d.units.insert(u.clone(), attrs);
                        }
                    }
                    _ => {}
                }
            }
            Event::End(e) => match e.name().as_ref() {
                b"ScalarVariable" => variable = None,
                b"SimpleType" => simple_type = None,
                b"Unit" => unit = None,
                _ => {}
            },
            Event::Eof => return Ok(d),
            _ => {}
        }
    }
}

impl Description {
    pub(crate) fn variable(&self, name: &str) -> Result<&BTreeMap<String, String>> {
        self.variables
            .get(name)
            .ok_or_else(|| format!("no variable {name}"))
    }
}

/// The SSV text of one pairing.
pub(crate) fn parameter_set(
    name: &str,
    item: &str,
    source: &str,
    controller: &Description,
    plant: &Description,
) -> Result<String> {
    let mode = controller.variable(MODE)?;
    let mode_type = mode
        .get("declaredType")
        .ok_or("the controller's mode has no declaredType")?;
    let items = controller
        .enumerations
        .get(mode_type)
        .ok_or_else(|| format!("no enumeration type {mode_type}"))?;
    let Some((_, item_value)) = items.iter().find(|i| i.0 == item) else {
        return Err(format!("{mode_type} has no item {item}"));
    };
    let listing = items
        .iter()
        .map(|(n, v)| format!("{v} {n}"))
        .collect::<Vec<_>>()
        .join(", ");
    let from = controller.variable(source)?;
    let relief = plant.variable(RELIEF)?;
    let unit = relief.get("unit").ok_or("the plant's relief has no unit")?;
    if from.get("unit") != Some(unit) {
        return Err(format!(
            "{source} and {RELIEF} are declared in different units"
        ));
    }
    let value: f64 = from
        .get("start")
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| format!("{source} has no start value"))?;
    let bound = |k: &str| relief.get(k).and_then(|s| s.parse::<f64>().ok());
    if bound("min").is_some_and(|m| value < m) || bound("max").is_some_and(|m| value > m) {
        return Err(format!(
            "{source} = {value} is outside the range of {RELIEF}"
        ));
    }
    let base = plant
        .units
        .get(unit)
        .ok_or_else(|| format!("the plant does not define unit {unit}"))?;
    let base: String = base
        .iter()
        .map(|(k, v)| format!(" {k}=\"{}\"", escape(v)))
        .collect();
    Ok(format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="{name}" description="The paper's {item} pairing of arm_controller.fmu (component controller) and arm_plant.fmu (component plant): the plant's relief at the controller's {source}" generationTool="cargo xtask fmu">
  <ssv:Parameters>
    <ssv:Parameter name="controller.{MODE}" description="{item}: the value of item {item} of the controller's enumeration {mode_type} ({listing})">
      <ssv:Integer value="{item_value}"/>
    </ssv:Parameter>
    <ssv:Parameter name="plant.{RELIEF}">
      <ssv:Real value="{value}" unit="{unit}"/>
    </ssv:Parameter>
  </ssv:Parameters>
  <ssv:Units>
    <ssc:Unit name="{unit}">
      <ssc:BaseUnit{base}/>
    </ssc:Unit>
  </ssv:Units>
</ssv:ParameterSet>
"#,
        mode_type = escape(mode_type),
        listing = escape(&listing),
        item_value = escape(item_value),
        unit = escape(unit),
    ))
}

/// Writes `<out>/<pairing>.ssv` for every pairing from the staged model descriptions.
/// Reads the model description at `p`.
pub(crate) fn load(p: &Path) -> Result<Description> {
    read(&fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?)
        .map_err(|e| format!("{}: {e}", p.display()))
}

pub fn write(out: &Path, controller_md: &Path, plant_md: &Path) -> Result<Vec<PathBuf>> {
    let (controller, plant) = (load(controller_md)?, load(plant_md)?);
    PAIRINGS
        .iter()
        .map(|(name, item, source)| {
            let text = parameter_set(name, item, source, &controller, &plant)
                .map_err(|e| format!("parameter set {name}: {e}"))?;
            let path = out.join(format!("{name}.ssv"));
            fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
            Ok(path)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const CONTROLLER: &str = r#"<fmiModelDescription>
  <UnitDefinitions><Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Mode"><Enumeration>
    <Item name="FPVC" value="1"/><Item name="VPVC" value="2"/>
  </Enumeration></SimpleType></TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="mode"><Enumeration declaredType="Mode" start="2"/></ScalarVariable>
    <ScalarVariable name="fpvc.supply_pressure"><Real unit="Pa" start="3800000.0"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    fn plant(min: &str) -> Description {
        read(&format!(
            r#"<fmiModelDescription>
  <UnitDefinitions><Unit name="Pa"><BaseUnit kg="1" m="-1" s="-2"/></Unit></UnitDefinitions>
  <ModelVariables><ScalarVariable name="relief.cracking_pressure">
    <Real unit="Pa" min="{min}" start="10000000.0"/></ScalarVariable></ModelVariables>
</fmiModelDescription>"#
        ))
        .unwrap()
    }

    #[test]
    fn the_pairing_takes_its_values_from_the_descriptions() {
        let c = read(CONTROLLER).unwrap();
        let s = parameter_set("p", "FPVC", "fpvc.supply_pressure", &c, &plant("5e5")).unwrap();
        assert!(s.contains(r#"<ssv:Integer value="1"/>"#), "{s}");
        assert!(s.contains(r#"description="FPVC: the value of item FPVC of the controller's enumeration Mode (1 FPVC, 2 VPVC)""#), "{s}");
        assert!(
            s.contains(r#"<ssv:Real value="3800000" unit="Pa"/>"#),
            "{s}"
        );
        assert!(s.contains(r#"<ssc:BaseUnit kg="1" m="-1" s="-2"/>"#), "{s}");
        // A pairing the plant would refuse, or an item the controller lacks, is no file.
        let e = parameter_set("p", "FPVC", "fpvc.supply_pressure", &c, &plant("5e6"));
        assert!(e.unwrap_err().contains("outside the range"));
        let e = parameter_set("p", "LS", "fpvc.supply_pressure", &c, &plant("5e5"));
        assert_eq!(e.unwrap_err(), "Mode has no item LS");
    }
}
