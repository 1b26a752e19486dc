//! Renders modelDescription.xml from a model's variable table ([`super::variables`]); never
//! edited by hand. The GUID is a hash of the rendered interface, so the library (which renders
//! the same text for the model and variant it is instantiated for, see [`super::models`]) and
//! the XML always agree, and a GUID names one model and variant.

use super::variables::{Causality, Initial, Role, Table, Type, Variability};
use crate::model::GF_CM2;
use std::fmt::Write;

/// Log categories the FMU declares, in the order of [`super::instance::Category`].
pub const LOG_CATEGORIES: [(&str, &str); 4] = [
    (
        "logEvents",
        "Initialisation, mode changes, events and steps",
    ),
    (
        "logStatusWarning",
        "Messages of calls that return fmi2Warning",
    ),
    (
        "logStatusError",
        "Messages of calls that return fmi2Error or fmi2Discard (on by default)",
    ),
    ("logAll", "Everything, including a line for every fmi2 call"),
];

/// Exponents of the SI base units (kg, m, s, rad) of a unit used by the table.
pub fn base_unit(unit: &str) -> Option<[i32; 4]> {
    Some(match unit {
        "kg.m2" => [1, 2, 0, 0],
        "m" => [0, 1, 0, 0],
        "N.m2" => [1, 3, -2, 0],
        "N.m.s/rad" => [1, 2, -1, -1],
        "N/m" => [1, 0, -2, 0],
        "N.s/m" => [1, 0, -1, 0],
        "kg/m3" => [1, -3, 0, 0],
        "N.m" => [1, 2, -2, 0],
        "rad" => [0, 0, 0, 1],
        "rad/s" => [0, 0, -1, 1],
        "rad/s2" => [0, 0, -2, 1],
        "1/s" => [0, 0, -1, 0],
        "s" => [0, 0, 1, 0],
        "N" => [1, 1, -2, 0],
        "W" => [1, 2, -3, 0],
        "J" => [1, 2, -2, 0],
        "kg" => [1, 0, 0, 0],
        "m2" => [0, 2, 0, 0],
        "m/s" => [0, 1, -1, 0],
        "m/s2" => [0, 1, -2, 0],
        "N.m/rad" => [1, 2, -2, -1],
        "Hz" => [0, 0, -1, 0],
        "1" => [0, 0, 0, 0],
        _ => return None,
    })
}

/// Display units: (unit, display unit, factor) with display = factor * value.
pub const DISPLAY_UNITS: [(&str, &str, f64); 2] = [
    ("N.m2", "gf.cm2", 1.0 / GF_CM2),
    ("rad", "deg", 180.0 / std::f64::consts::PI),
];

pub(crate) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Shortest round-trip decimal of a real.
pub(crate) fn real(v: f64) -> String {
    let s = format!("{v:?}");
    s.strip_suffix(".0").map(str::to_string).unwrap_or(s)
}

pub(crate) fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

pub(crate) fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Continuous => "continuous",
    }
}

/// The GUID's place in the template.
pub(crate) const GUID_PLACEHOLDER: &str = "{GUID}";

/// 128-bit FNV-1a of the text, formatted as a GUID whose third group is the model's variant
/// (the fin's refinement m; four hex digits) instead of hash bits: a GUID then names its m at a
/// glance, and the library finds the m of a GUID by rendering one interface, not all of them
/// (the size of the fin's interface grows as m squared: rendering m = 1..=50 takes some 15 s).
/// The other 112 bits still change with every byte of the interface.
pub(crate) fn guid_of(text: &str, m: usize) -> String {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for b in text.bytes() {
        h ^= b as u128;
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    let x = format!("{h:032x}");
    format!(
        "{{{}-{}-{m:04x}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[16..20],
        &x[20..32]
    )
}

/// The variant (the fin's refinement) a GUID of this scheme names (its third group), without checking the rest:
/// compare with [`guid`] of that refinement's table for that.
pub fn guid_refinement(g: &str) -> Option<usize> {
    let group = g.strip_prefix('{')?.split('-').nth(2)?;
    if group.len() != 4 {
        return None;
    }
    usize::from_str_radix(group, 16).ok()
}

/// The GUID of the FMU of the table.
pub fn guid(table: &Table) -> String {
    guid_of(&render_template(table), table.info.variant)
}

/// `<UnitDefinitions>` (the same in FMI 2.0 and 3.0): every unit the table uses and the
/// `extra` ones, sorted, with its SI base units and display units.
pub(crate) fn unit_definitions(w: &mut String, table: &Table, extra: &[&'static str]) {
    let mut units: Vec<&str> = table
        .vars
        .iter()
        .map(|v| v.unit)
        .chain(extra.iter().copied())
        .filter(|u| !u.is_empty())
        .collect();
    units.sort_unstable();
    units.dedup();
    let _ = writeln!(w, "  <UnitDefinitions>");
    for u in units {
        let e = base_unit(u).unwrap_or_else(|| panic!("unit {u} has no base-unit definition"));
        let mut attrs = String::new();
        for (name, exp) in ["kg", "m", "s", "rad"].iter().zip(e) {
            if exp != 0 {
                let _ = write!(attrs, r#" {name}="{exp}""#);
            }
        }
        let displays: Vec<_> = DISPLAY_UNITS.iter().filter(|d| d.0 == u).collect();
        if displays.is_empty() {
            let _ = writeln!(
                w,
                r#"    <Unit name="{}"><BaseUnit{attrs}/></Unit>"#,
                esc(u)
            );
        } else {
            let _ = writeln!(w, r#"    <Unit name="{}">"#, esc(u));
            let _ = writeln!(w, r#"      <BaseUnit{attrs}/>"#);
            for d in displays {
                let _ = writeln!(
                    w,
                    r#"      <DisplayUnit name="{}" factor="{}"/>"#,
                    esc(d.1),
                    real(d.2)
                );
            }
            let _ = writeln!(w, "    </Unit>");
        }
    }
    let _ = writeln!(w, "  </UnitDefinitions>");
}

/// modelDescription.xml for the table.
pub fn render(table: &Table) -> String {
    let t = render_template(table);
    t.replacen(GUID_PLACEHOLDER, &guid_of(&t, table.info.variant), 1)
}

fn render_template(table: &Table) -> String {
    let mut x = String::new();
    let w = &mut x;
    let caps = "canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"true\" \
                canSerializeFMUstate=\"true\" providesDirectionalDerivative=\"true\"";
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let id = table.info.identifier;
    let _ = writeln!(
        w,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{id}" guid="{GUID_PLACEHOLDER}" description="{}" author="lamfin" version="{}" generationTool="lamfin fmu-build" variableNamingConvention="structured" numberOfEventIndicators="{}">"#,
        esc(&table.info.description),
        env!("CARGO_PKG_VERSION"),
        table.n_event_indicators()
    );
    let _ = writeln!(
        w,
        r#"  <ModelExchange modelIdentifier="{id}" needsExecutionTool="false" completedIntegratorStepNotNeeded="false" canBeInstantiatedOnlyOncePerProcess="false" {caps}/>"#
    );
    let _ = writeln!(
        w,
        r#"  <CoSimulation modelIdentifier="{id}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" {caps}/>"#
    );

    unit_definitions(w, table, &[]);

    if !table.enumerations.is_empty() {
        let _ = writeln!(w, "  <TypeDefinitions>");
        for e in &table.enumerations {
            let _ = writeln!(w, r#"    <SimpleType name="{}">"#, esc(e.name));
            let _ = writeln!(w, "      <Enumeration>");
            for (k, (name, desc)) in e.items.iter().enumerate() {
                let _ = writeln!(
                    w,
                    r#"        <Item name="{name}" value="{}" description="{}"/>"#,
                    k + 1,
                    esc(desc)
                );
            }
            let _ = writeln!(w, "      </Enumeration>");
            let _ = writeln!(w, "    </SimpleType>");
        }
        let _ = writeln!(w, "  </TypeDefinitions>");
    }

    let _ = writeln!(w, "  <LogCategories>");
    for (name, desc) in LOG_CATEGORIES {
        let _ = writeln!(
            w,
            r#"    <Category name="{name}" description="{}"/>"#,
            esc(desc)
        );
    }
    let _ = writeln!(w, "  </LogCategories>");

    let [start, stop, step] = table.info.default_experiment;
    let _ = writeln!(
        w,
        r#"  <DefaultExperiment startTime="{}" stopTime="{}" stepSize="{}"/>"#,
        real(start),
        real(stop),
        real(step)
    );

    let _ = writeln!(w, "  <ModelVariables>");
    for v in &table.vars {
        let _ = writeln!(w, "    <!-- index {} -->", v.vr + 1);
        let mut a = format!(
            r#"name="{}" valueReference="{}" description="{}" causality="{}" variability="{}""#,
            esc(&v.name),
            v.vr,
            esc(&v.description),
            causality(v.causality),
            variability(v.variability)
        );
        if let Some(i) = v.initial {
            a += match i {
                Initial::Exact => r#" initial="exact""#,
                Initial::Calculated => r#" initial="calculated""#,
            };
        }
        let _ = writeln!(w, "    <ScalarVariable {a}>");
        let mut inner = String::new();
        if !v.unit.is_empty() {
            let _ = write!(inner, r#" unit="{}""#, esc(v.unit));
        }
        if let Some(d) = v.display_unit {
            let _ = write!(inner, r#" displayUnit="{}""#, esc(d));
        }
        // FMI's bounds are closed: an open end is written as its value (the FMU refuses it).
        if let Some(r) = v.range {
            if let Some(min) = r.fmi_min() {
                let _ = write!(inner, r#" min="{}""#, real(min));
            }
            if let Some(max) = r.fmi_max() {
                let _ = write!(inner, r#" max="{}""#, real(max));
            }
        }
        if let Role::Derivative(i) = v.role {
            let _ = write!(inner, r#" derivative="{}""#, table.state_vr[i] + 1);
        }
        match v.ty {
            Type::Real => {
                if let Some(s) = v.start {
                    let _ = write!(inner, r#" start="{}""#, real(s));
                }
                let _ = writeln!(w, "      <Real{inner}/>");
            }
            Type::Enumeration(k) => {
                let _ = writeln!(
                    w,
                    r#"      <Enumeration declaredType="{}" start="{}"/>"#,
                    esc(table.enumerations[k].name),
                    v.start.unwrap_or(1.0) as i64
                );
            }
        }
        let _ = writeln!(w, "    </ScalarVariable>");
    }
    let _ = writeln!(w, "  </ModelVariables>");

    let _ = writeln!(w, "  <ModelStructure>");
    let deps = |vr: u32| -> String {
        let d = table
            .dependencies(&table.vars[vr as usize])
            .unwrap_or_default();
        d.iter()
            .map(|v| (v + 1).to_string())
            .collect::<Vec<_>>()
            .join(" ")
    };
    // FMI 2.0's schema wants each list, when present, to hold an Unknown: an empty one is left
    // out (the servo has no states, hence no derivatives).
    let outputs: Vec<u32> = table
        .vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();
    let initial: Vec<u32> = table
        .vars
        .iter()
        .filter(|v| v.initial == Some(Initial::Calculated))
        .map(|v| v.vr)
        .collect();
    // Every output, state and derivative is calculated at initialisation, from the parameters
    // and the inputs: no dependencies attribute for the initial unknowns (they depend on all
    // the knowns).
    for (element, vrs, with_deps) in [
        ("Outputs", &outputs, true),
        ("Derivatives", &table.derivative_vr, true),
        ("InitialUnknowns", &initial, false),
    ] {
        if vrs.is_empty() {
            continue;
        }
        let _ = writeln!(w, "    <{element}>");
        for &vr in vrs {
            if with_deps {
                let _ = writeln!(
                    w,
                    r#"      <Unknown index="{}" dependencies="{}"/>"#,
                    vr + 1,
                    deps(vr)
                );
            } else {
                let _ = writeln!(w, r#"      <Unknown index="{}"/>"#, vr + 1);
            }
        }
        let _ = writeln!(w, "    </{element}>");
    }
    let _ = writeln!(w, "  </ModelStructure>");
    let _ = writeln!(w, "</fmiModelDescription>");
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::models::fin::FinTable as Table;

    #[test]
    fn guid_is_stable_and_depends_on_refinement() {
        let a = guid(&Table::new(1));
        assert_eq!(a, guid(&Table::new(1)));
        assert_ne!(a, guid(&Table::new(2)));
        assert_eq!(a.len(), 38);
        assert!(render(&Table::new(1)).contains(&a));
        assert_eq!(guid_refinement(&a), Some(1));
        assert_eq!(guid_refinement(&guid(&Table::new(12))), Some(12));
        assert_eq!(&guid(&Table::new(12))[15..20], "000c-");
        for bad in [
            "",
            "{wrong}",
            "{0-0-0-0-0}",
            "{00000000-0000-00x1-0000-000000000000}",
        ] {
            assert_eq!(guid_refinement(bad), None, "{bad}");
        }
    }

    #[test]
    fn every_unit_is_defined() {
        for v in &Table::new(1).vars {
            assert!(
                v.unit.is_empty() || base_unit(v.unit).is_some(),
                "{}",
                v.unit
            );
        }
    }
}
