//! The committed FMI 3.0 descriptions, `modelDescription/fmi3/{LaminatedFin,Servo,Hull}.xml`,
//! are the ones the variable tables render (regenerate with
//! `LAMFIN_BLESS=1 cargo test --release --test fmi3_model_description`), and what fmpy's
//! validation does not check: the arrays hold exactly the FMI 2.0 scalars with their value
//! references, the instantiation token is the FMI 2.0 GUID, the model structure lists what
//! the standard asks, with the dependencies of the FMI 2.0 description folded by array.

use lamfin::fmi::arrays::{Holds, View, INDICATORS_VR, TIME_VR};
use lamfin::fmi2::model_description::{guid, render as render2};
use lamfin::fmi2::models::fin::refinement::table;
use lamfin::fmi2::models::{hull, servo};
use lamfin::fmi2::variables::Table;
use lamfin::fmi3::model_description::render;
use std::collections::{BTreeSet, HashMap};
use std::path::PathBuf;

fn committed(id: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("modelDescription/fmi3/{id}.xml"))
}

/// Every value of attribute `attr` in the XML, in order.
fn attrs<'a>(xml: &'a str, attr: &str) -> Vec<&'a str> {
    let key = format!(" {attr}=\"");
    xml.split(&key)
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect()
}

/// The value of `attr` in the first element of `xml` that has `key="value"`.
fn attr_of<'a>(xml: &'a str, element: &str, key: &str, value: &str, attr: &str) -> Option<&'a str> {
    let needle = format!("<{element} {key}=\"{value}\"");
    let start = xml.find(&needle)?;
    let end = start + xml[start..].find('>')?;
    attrs(&xml[start..end], attr).first().copied()
}

fn tables() -> Vec<&'static Table> {
    vec![
        &table(1).unwrap().table,
        servo::resolved().table,
        hull::resolved().table,
    ]
}

#[test]
fn committed_fmi3_model_descriptions_are_not_stale() {
    for t in tables() {
        let want = render(t);
        let path = committed(t.info.identifier);
        if std::env::var_os("LAMFIN_BLESS").is_some() {
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(&path, &want).unwrap();
        }
        let got = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            got == want,
            "{} is stale: regenerate it with `LAMFIN_BLESS=1 cargo test --release --test \
             fmi3_model_description`",
            path.display()
        );
    }
}

#[test]
fn the_token_is_the_fmi2_guid() {
    for t in tables() {
        let xml = render(t);
        assert_eq!(attrs(&xml, "instantiationToken"), [guid(t).as_str()]);
        assert!(render2(t).contains(&guid(t)));
        assert_eq!(attrs(&xml, "fmiVersion"), ["3.0"]);
    }
}

#[test]
fn arrays_hold_the_fmi2_scalars_with_their_value_references() {
    let t = &table(1).unwrap().table;
    let xml = render(t);
    let view = View::new(t);
    let vrs = attrs(&xml, "valueReference");
    // One declaration per FMI 3.0 variable (the model structure repeats them after).
    let declared: Vec<&str> = xml
        .split("<ModelStructure>")
        .next()
        .map(|d| attrs(d, "valueReference"))
        .unwrap();
    assert_eq!(declared.len(), view.vars.len());
    let unique: BTreeSet<&str> = declared.iter().copied().collect();
    assert_eq!(unique.len(), declared.len(), "duplicate value references");
    assert!(vrs.len() > declared.len());
    for (name, element1) in [
        ("x_joint", "x_joint[1]"),
        ("y_joint", "y_joint[1]"),
        ("f_contact", "f_contact[1]"),
        ("q", "q[1]"),
        ("der(q)", "der(q[1])"),
    ] {
        let n = 41;
        let v = view.by_name(name).unwrap();
        let first = t.by_name(element1).unwrap();
        assert_eq!(v.vr, first.vr, "{name}");
        assert_eq!(
            attr_of(&xml, "Float64", "name", name, "valueReference"),
            Some(v.vr.to_string().as_str())
        );
        let decl_start = xml.find(&format!("<Float64 name=\"{name}\"")).unwrap();
        let decl = &xml[decl_start..decl_start + xml[decl_start..].find("</Float64>").unwrap()];
        assert!(
            decl.contains(&format!("<Dimension start=\"{n}\"/>")),
            "{decl}"
        );
    }
    // The derivative of q is q, as an array.
    let q = view.by_name("q").unwrap().vr.to_string();
    assert_eq!(
        attr_of(&xml, "Float64", "name", "der(q)", "derivative"),
        Some(q.as_str())
    );
    assert_eq!(
        attr_of(&xml, "Float64", "name", "time", "causality"),
        Some("independent")
    );
    assert_eq!(
        attr_of(&xml, "Float64", "name", "time", "valueReference"),
        Some(TIME_VR.to_string().as_str())
    );
    assert_eq!(
        attr_of(&xml, "Float64", "name", "contact_depth", "valueReference"),
        Some(INDICATORS_VR.to_string().as_str())
    );
    assert_eq!(
        attr_of(&xml, "Enumeration", "name", "integrator", "declaredType"),
        Some("IntegratorKind")
    );
}

#[test]
fn the_model_structure_folds_the_fmi2_dependencies_by_array() {
    for t in tables() {
        let xml = render(t);
        let view = View::new(t);
        let s = &xml[xml.find("<ModelStructure>").unwrap()..];
        let listed = |element: &str| -> HashMap<u32, Option<BTreeSet<u32>>> {
            s.split(&format!("<{element} "))
                .skip(1)
                .map(|e| {
                    let e = &e[..e.find("/>").unwrap()];
                    let vr: u32 = attrs(&format!(" {e}"), "valueReference")[0]
                        .parse()
                        .unwrap();
                    let deps = attrs(&format!(" {e}"), "dependencies")
                        .first()
                        .map(|d| d.split_whitespace().map(|x| x.parse().unwrap()).collect());
                    (vr, deps)
                })
                .collect()
        };
        let outputs = listed("Output");
        let derivatives = listed("ContinuousStateDerivative");
        let initial = listed("InitialUnknown");
        for v in &view.vars {
            let Holds::Rows(rows) = &v.holds else {
                continue;
            };
            let first = &t.vars[rows[0] as usize];
            let output = first.causality == lamfin::fmi2::variables::Causality::Output;
            let derivative = matches!(first.role, lamfin::fmi2::variables::Role::Derivative(_));
            let state = matches!(first.role, lamfin::fmi2::variables::Role::State(_));
            assert_eq!(outputs.contains_key(&v.vr), output, "{}", v.name);
            assert_eq!(derivatives.contains_key(&v.vr), derivative, "{}", v.name);
            assert_eq!(
                initial.contains_key(&v.vr),
                output || derivative || state,
                "{}",
                v.name
            );
            if output || derivative {
                // The union over the rows of their FMI 2.0 dependencies, each by its variable,
                // and FMI 3.0's further knowns: every parameter unless the unknown is a state,
                // and time where it enters.
                let mut want: BTreeSet<u32> = rows
                    .iter()
                    .flat_map(|&r| t.dependencies(&t.vars[r as usize]).unwrap())
                    .map(|d| view.owner(d).vr)
                    .collect();
                if !state {
                    want.extend(
                        t.vars
                            .iter()
                            .filter(|p| {
                                p.causality == lamfin::fmi2::variables::Causality::Parameter
                            })
                            .map(|p| p.vr),
                    );
                }
                let timed = rows
                    .iter()
                    .any(|&r| t.vars[r as usize].deps.as_ref().is_some_and(|d| d.time));
                if timed {
                    want.insert(TIME_VR);
                }
                assert_eq!(timed, t.info.identifier == "Servo", "{}", v.name);
                let got = outputs
                    .get(&v.vr)
                    .or(derivatives.get(&v.vr))
                    .unwrap()
                    .clone()
                    .unwrap();
                assert_eq!(got, want, "{}", v.name);
            }
        }
        assert_eq!(
            outputs.len(),
            view.vars.iter().filter(|v| view.is_output(t, v)).count()
        );
        assert_eq!(
            s.matches("<EventIndicator ").count(),
            usize::from(t.n_event_indicators() > 0)
        );
    }
}

#[test]
fn units_come_through_their_types_as_in_fmi2() {
    for t in tables() {
        let xml = render(t);
        for v in &t.vars {
            let Some(view_var) = View::new(t).vars.into_iter().find(|x| x.vr == v.vr) else {
                continue; // an array's later element: its first one is checked
            };
            let element = if matches!(v.ty, lamfin::fmi2::variables::Type::Real) {
                "Float64"
            } else {
                "Enumeration"
            };
            let declared = attr_of(&xml, element, "name", &view_var.name, "declaredType");
            if element == "Enumeration" || v.unit.is_empty() {
                assert!(element == "Enumeration" || declared.is_none(), "{}", v.name);
                continue;
            }
            let ty = declared.unwrap_or_else(|| panic!("{} has no declaredType", v.name));
            assert_eq!(
                attr_of(&xml, "Float64Type", "name", ty, "unit"),
                Some(v.unit),
                "{}",
                v.name
            );
            assert_eq!(
                attr_of(&xml, "Float64Type", "name", ty, "displayUnit"),
                v.display_unit,
                "{}",
                v.name
            );
            // No unit of its own on the variable.
            let start = xml
                .find(&format!("<Float64 name=\"{}\"", view_var.name))
                .unwrap();
            let decl = &xml[start..start + xml[start..].find('>').unwrap()];
            assert!(
                !decl.contains(" unit=") && !decl.contains(" displayUnit="),
                "{decl}"
            );
        }
    }
}
