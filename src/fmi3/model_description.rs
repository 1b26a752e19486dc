//! Renders the FMI 3.0 modelDescription.xml of a model from the same variable table as FMI
//! 2.0's, seen through [`View`]: the indexed scalars are arrays with a `<Dimension>`, `time`
//! is the independent variable, the event indicators are one array. The instantiation token
//! is the FMI 2.0 GUID of the table: it names the same model and variant, and
//! fmi3Instantiate* finds the model by it as fmi2Instantiate does.

use crate::fmi::arrays::{Holds, Var3, View};
use crate::fmi::variables::{Causality, Initial, Role, Table, Type, Variable};
use crate::fmi2::model_description::{
    causality, esc, guid, real, unit_definitions, variability, LOG_CATEGORIES,
};
use std::fmt::Write;

/// The FMI 3.0 wording of the log categories' descriptions (the names are FMI 2.0's).
fn category_description(name: &str, fmi2: &str) -> String {
    match name {
        "logStatusWarning" => "Messages of calls that return fmi3Warning".into(),
        "logStatusError" => {
            "Messages of calls that return fmi3Error or fmi3Discard (on by default)".into()
        }
        "logAll" => "Everything, including a line for every fmi3 call".into(),
        _ => fmi2.into(),
    }
}

/// The capabilities both interfaces declare.
const CAPS: &str = "needsExecutionTool=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\" \
    canGetAndSetFMUState=\"true\" canSerializeFMUState=\"true\" \
    providesDirectionalDerivatives=\"true\" providesAdjointDerivatives=\"true\" \
    providesPerElementDependencies=\"true\" providesEvaluateDiscreteStates=\"false\"";

/// The FMI 3.0 modelDescription.xml of a table.
pub fn render(table: &Table) -> String {
    let view = View::new(table);
    let mut x = String::new();
    let w = &mut x;
    let id = table.info.identifier;
    let _ = writeln!(w, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        w,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{id}" instantiationToken="{}" description="{}" author="lamfin" version="{}" generationTool="lamfin fmu-build" variableNamingConvention="structured">"#,
        guid(table),
        esc(&table.info.description),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        w,
        r#"  <ModelExchange modelIdentifier="{id}" {CAPS} needsCompletedIntegratorStep="true"/>"#
    );
    let _ = writeln!(
        w,
        r#"  <CoSimulation modelIdentifier="{id}" {CAPS} canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="false" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="false"/>"#
    );
    unit_definitions(w, table, &["s", table.indicators.unit]);
    let _ = writeln!(w, "  <TypeDefinitions>");
    for u in units_used(table) {
        let (name, quantity) = quantity(u);
        let display = table
            .vars
            .iter()
            .find(|v| v.unit == u)
            .and_then(|v| v.display_unit)
            .map(|d| format!(r#" displayUnit="{}""#, esc(d)))
            .unwrap_or_default();
        let _ = writeln!(
            w,
            r#"    <Float64Type name="{name}" quantity="{quantity}" unit="{}"{display}/>"#,
            esc(u)
        );
    }
    {
        for e in &table.enumerations {
            let _ = writeln!(w, r#"    <EnumerationType name="{}">"#, esc(e.name));
            for (k, (name, desc)) in e.items.iter().enumerate() {
                let _ = writeln!(
                    w,
                    r#"      <Item name="{name}" value="{}" description="{}"/>"#,
                    k + 1,
                    esc(desc)
                );
            }
            let _ = writeln!(w, "    </EnumerationType>");
        }
    }
    let _ = writeln!(w, "  </TypeDefinitions>");
    let _ = writeln!(w, "  <LogCategories>");
    for (name, desc) in LOG_CATEGORIES {
        let _ = writeln!(
            w,
            r#"    <Category name="{name}" description="{}"/>"#,
            esc(&category_description(name, desc))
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
    for v in &view.vars {
        variable(w, table, &view, v);
    }
    let _ = writeln!(w, "  </ModelVariables>");
    model_structure(w, table, &view);
    let _ = writeln!(w, "</fmiModelDescription>");
    x
}

/// Every unit the variables use (time's and the event indicators' too), sorted; panics if two
/// variables of one unit differ in display unit (a unit's type carries its display unit).
fn units_used(table: &Table) -> Vec<&'static str> {
    let mut units: Vec<&'static str> = table
        .vars
        .iter()
        .map(|v| v.unit)
        .chain(["s", table.indicators.unit])
        .filter(|u| !u.is_empty())
        .collect();
    units.sort_unstable();
    units.dedup();
    for u in &units {
        let mut displays: Vec<_> = table
            .vars
            .iter()
            .filter(|v| v.unit == *u)
            .map(|v| v.display_unit)
            .collect();
        displays.dedup();
        assert!(
            displays.len() <= 1,
            "unit {u} has variables with different display units"
        );
    }
    units
}

/// The `Float64Type` of a unit: its name and quantity. The variables declare their unit
/// through it (`declaredType`) rather than with a `unit` attribute of their own: the same
/// meaning in the standard, and the form the `fmi` crate's FMI 3.0 import reads (it refuses
/// `unit` on a variable).
pub fn quantity(unit: &str) -> (&'static str, &'static str) {
    match unit {
        "1" => ("Dimensionless", "Dimensionless"),
        "1/s" => ("InverseTime", "InverseTime"),
        "Hz" => ("Frequency", "Frequency"),
        "J" => ("Energy", "Energy"),
        "N" => ("Force", "Force"),
        "N.m" => ("Torque", "Torque"),
        "N.m.s/rad" => ("RotationalDampingConstant", "RotationalDampingConstant"),
        "N.m/rad" => ("RotationalSpringConstant", "RotationalSpringConstant"),
        "N.m2" => ("FlexuralRigidity", "FlexuralRigidity"),
        "N.s/m" => (
            "TranslationalDampingConstant",
            "TranslationalDampingConstant",
        ),
        "N/m" => ("TranslationalSpringConstant", "TranslationalSpringConstant"),
        "W" => ("Power", "Power"),
        "kg" => ("Mass", "Mass"),
        "kg.m2" => ("MomentOfInertia", "MomentOfInertia"),
        "kg/m3" => ("Density", "Density"),
        "m" => ("Length", "Length"),
        "m/s" => ("Velocity", "Velocity"),
        "m/s2" => ("Acceleration", "Acceleration"),
        "m2" => ("Area", "Area"),
        "rad" => ("Angle", "Angle"),
        "rad/s" => ("AngularVelocity", "AngularVelocity"),
        "rad/s2" => ("AngularAcceleration", "AngularAcceleration"),
        "s" => ("Time", "Time"),
        _ => panic!("unit {unit} has no FMI 3.0 type"),
    }
}

/// One variable's element.
fn variable(w: &mut String, table: &Table, view: &View, v: &Var3) {
    let mut a = format!(
        r#"name="{}" valueReference="{}" description="{}""#,
        esc(&v.name),
        v.vr,
        esc(&v.description)
    );
    let element = match (&v.holds, v.first(table)) {
        (Holds::Time, _) => {
            let _ = write!(
                a,
                r#" causality="independent" variability="continuous" declaredType="{}""#,
                quantity("s").0
            );
            "Float64"
        }
        (Holds::Indicators(_), _) => {
            a += r#" causality="local" variability="continuous" initial="calculated""#;
            if !table.indicators.unit.is_empty() {
                let _ = write!(
                    a,
                    r#" declaredType="{}""#,
                    quantity(table.indicators.unit).0
                );
            }
            "Float64"
        }
        (Holds::Rows(_), Some(f)) => row_attributes(&mut a, table, view, f),
        (Holds::Rows(_), None) => unreachable!("a view's rows are the table's"),
    };
    if v.array {
        let _ = writeln!(w, "    <{element} {a}>");
        let _ = writeln!(w, r#"      <Dimension start="{}"/>"#, v.len());
        let _ = writeln!(w, "    </{element}>");
    } else {
        let _ = writeln!(w, "    <{element} {a}/>");
    }
}

/// The attributes of a variable of table rows (those of its first row: the others share
/// them), and its element's name.
fn row_attributes(a: &mut String, table: &Table, view: &View, f: &Variable) -> &'static str {
    let _ = write!(
        a,
        r#" causality="{}" variability="{}""#,
        causality(f.causality),
        variability(f.variability)
    );
    if let Some(i) = f.initial {
        *a += match i {
            Initial::Exact => r#" initial="exact""#,
            Initial::Calculated => r#" initial="calculated""#,
        };
    }
    match f.ty {
        Type::Real => {
            // The unit and display unit through the unit's type (the same for every variable
            // of the unit: checked by `units_used`).
            if !f.unit.is_empty() {
                let _ = write!(a, r#" declaredType="{}""#, quantity(f.unit).0);
            }
            // FMI's bounds are closed: an open end is written as its value (the FMU refuses it).
            if let Some(r) = f.range {
                if let Some(min) = r.fmi_min() {
                    let _ = write!(a, r#" min="{}""#, real(min));
                }
                if let Some(max) = r.fmi_max() {
                    let _ = write!(a, r#" max="{}""#, real(max));
                }
            }
            if let Some(s) = f.start {
                let _ = write!(a, r#" start="{}""#, real(s));
            }
            if let Role::Derivative(i) = f.role {
                let _ = write!(a, r#" derivative="{}""#, view.owner(table.state_vr[i]).vr);
            }
            "Float64"
        }
        Type::Enumeration(k) => {
            let _ = write!(
                a,
                r#" declaredType="{}" start="{}""#,
                esc(table.enumerations[k].name),
                f.start.unwrap_or(1.0) as i64
            );
            "Enumeration"
        }
    }
}

/// `<ModelStructure>`: the outputs and the state derivatives with their dependencies (by
/// variable: an array depends on what any of its elements depends on), the initial unknowns
/// (the calculated outputs, the states and their derivatives: all from every known), the
/// event indicators.
fn model_structure(w: &mut String, table: &Table, view: &View) {
    let _ = writeln!(w, "  <ModelStructure>");
    let deps = |v: &Var3| -> String {
        view.dependencies(table, v)
            .unwrap_or_default()
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(" ")
    };
    let first = |v: &Var3| v.first(table).cloned();
    for v in &view.vars {
        if first(v).is_some_and(|f| f.causality == Causality::Output) {
            let _ = writeln!(
                w,
                r#"    <Output valueReference="{}" dependencies="{}"/>"#,
                v.vr,
                deps(v)
            );
        }
    }
    for v in &view.vars {
        if first(v).is_some_and(|f| matches!(f.role, Role::Derivative(_))) {
            let _ = writeln!(
                w,
                r#"    <ContinuousStateDerivative valueReference="{}" dependencies="{}"/>"#,
                v.vr,
                deps(v)
            );
        }
    }
    for v in &view.vars {
        let initial = first(v).is_some_and(|f| {
            (f.causality == Causality::Output && f.initial == Some(Initial::Calculated))
                || matches!(f.role, Role::State(_) | Role::Derivative(_))
        });
        if initial {
            let _ = writeln!(w, r#"    <InitialUnknown valueReference="{}"/>"#, v.vr);
        }
    }
    for v in &view.vars {
        if matches!(v.holds, Holds::Indicators(_)) {
            let _ = writeln!(w, r#"    <EventIndicator valueReference="{}"/>"#, v.vr);
        }
    }
    let _ = writeln!(w, "  </ModelStructure>");
}
