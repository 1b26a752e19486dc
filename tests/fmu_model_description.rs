//! The committed `modelDescription/modelDescription.xml` is the one the variable table renders
//! (regenerate with `LAMFIN_BLESS=1 cargo test --test fmu_model_description`), and what
//! fmpy's validation does not check: unique value references, the GUID the binary expects,
//! and the number of event indicators.

use lamfin::fmi2::model_description::{guid, render};
use lamfin::fmi2::models::fin::refinement::{refinement_of_guid, table};
use lamfin::fmi2::models::fin::FinTable as Table;
use lamfin::integrate::Simulator;
use lamfin::model::Params;
use std::collections::HashSet;
use std::path::PathBuf;

fn committed_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription/modelDescription.xml")
}

/// Every value of attribute `attr` in the XML, in order.
fn attrs<'a>(xml: &'a str, attr: &str) -> Vec<&'a str> {
    let key = format!(" {attr}=\"");
    xml.split(&key)
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect()
}

#[test]
fn committed_model_description_is_not_stale() {
    let want = render(&Table::new(1));
    let path = committed_path();
    if std::env::var_os("LAMFIN_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &want).unwrap();
    }
    let got = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        got == want,
        "{} is stale: regenerate it with `LAMFIN_BLESS=1 cargo test --test fmu_model_description` \
         (or `cargo run --release -p fmu-build` and copy modelDescription.xml out of the .fmu)",
        path.display()
    );
}

/// Servo.fmu's and Hull.fmu's, as `modelDescription/Servo.xml` and `Hull.xml`.
#[test]
fn committed_model_descriptions_of_the_servo_and_the_hull_are_not_stale() {
    use lamfin::fmi2::models::{hull, servo};
    for b in [servo::table(), hull::table()] {
        let want = render(&b.table);
        assert_eq!(attrs(&want, "guid"), [b.guid.as_str()]);
        let path = committed_path().with_file_name(format!("{}.xml", b.table.info.identifier));
        if std::env::var_os("LAMFIN_BLESS").is_some() {
            std::fs::write(&path, &want).unwrap();
        }
        let got = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            got == want,
            "{} is stale: regenerate it with `LAMFIN_BLESS=1 cargo test --test fmu_model_description`",
            path.display()
        );
    }
}

#[test]
fn value_references_are_unique() {
    let xml = render(table(1).unwrap());
    let vrs = attrs(&xml, "valueReference");
    let unique: HashSet<&str> = vrs.iter().copied().collect();
    assert_eq!(vrs.len(), unique.len(), "duplicate value references");
    assert_eq!(vrs.len(), table(1).unwrap().vars.len());
    let names = attrs(&xml, "name");
    assert_eq!(
        xml.matches("<ScalarVariable ").count(),
        table(1).unwrap().vars.len()
    );
    assert!(names.contains(&"f_contact[41]") && names.contains(&"der(q[41])"));
}

#[test]
fn guid_of_the_xml_is_the_one_the_binary_checks() {
    for m in [1, 2, 7] {
        let t = table(m).unwrap();
        let xml = render(t);
        assert_eq!(attrs(&xml, "guid"), [guid(t)]);
        // The binary identifies the refinement of the XML's GUID, and only that one.
        assert_eq!(refinement_of_guid(&guid(t)), Some(m));
    }
    // A different interface has a different GUID.
    assert_ne!(guid(table(1).unwrap()), guid(table(2).unwrap()));
}

#[test]
fn number_of_event_indicators_is_the_number_of_film_joints() {
    let xml = render(table(1).unwrap());
    let n: usize = attrs(&xml, "numberOfEventIndicators")[0].parse().unwrap();
    let mut sim = Simulator::new(Params::default(), 1).unwrap();
    assert_eq!(n, sim.evaluate().unwrap().contacts.len());
    assert_eq!(n, 41);
    assert_eq!(table(1).unwrap().n_event_indicators(), n);
    let m2 = render(&Table::new(2));
    assert_eq!(attrs(&m2, "numberOfEventIndicators"), ["81"]);
}

#[test]
fn derivatives_point_at_states_and_every_unit_is_defined() {
    let t = table(1).unwrap();
    let xml = render(t);
    let derivs = attrs(&xml, "derivative");
    assert_eq!(derivs.len(), t.n_states());
    for (i, d) in derivs.iter().enumerate() {
        assert_eq!(d.parse::<u32>().unwrap(), t.state_vr[i] + 1);
    }
    let defined: HashSet<&str> = xml
        .split("<Unit name=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    for u in attrs(&xml, "unit") {
        assert!(defined.contains(u), "unit {u} used but not defined");
    }
    // FMI: display value = factor * value, so 1 gf.cm2 = 9.80665e-7 N.m2 is a factor 1/9.80665e-7.
    let gf = xml
        .split(r#"<DisplayUnit name="gf.cm2" factor=""#)
        .nth(1)
        .unwrap();
    let factor: f64 = gf.split('"').next().unwrap().parse().unwrap();
    assert!((factor * 9.80665e-7 - 1.0).abs() < 1e-15, "{factor}");
}

/// The attribute `attr` of the ScalarVariable named `name`, if it has it.
fn attr_of<'a>(xml: &'a str, name: &str, attr: &str) -> Option<&'a str> {
    let start = xml.find(&format!("<ScalarVariable name=\"{name}\""))?;
    let block = &xml[start..];
    let block = &block[..block.find("</ScalarVariable>").unwrap()];
    attrs(block, attr).first().copied()
}

/// Every parameter carries the `min` and `max` its table states (closed ends: an open end is
/// written as its value), and no other variable has any.
#[test]
fn every_parameter_carries_the_range_its_table_states() {
    use lamfin::fmi2::models::fin::table::param_fmi_name;
    use lamfin::fmi2::models::{hull, servo};
    use lamfin::model::REAL_PARAMS;
    let fin = Table::new(1);
    let xml = render(&fin);
    let number = |s: Option<&str>| s.map(|s| s.parse::<f64>().unwrap());
    for info in REAL_PARAMS {
        let name = param_fmi_name(info.name);
        let r = info.declared();
        assert_eq!(
            number(attr_of(&xml, name, "min")),
            r.fmi_min(),
            "{name} min"
        );
        assert_eq!(
            number(attr_of(&xml, name, "max")),
            r.fmi_max(),
            "{name} max"
        );
    }
    // The ranges that matter to a designer, as stated.
    assert_eq!(number(attr_of(&xml, "EI", "min")), Some(0.0));
    let reach = lamfin::model::bag::fin_reach(&Params::default());
    assert_eq!(number(attr_of(&xml, "fin_length", "max")), Some(reach));
    assert!((0.0979..0.0980).contains(&reach), "{reach}");
    assert_eq!(
        number(attr_of(&xml, "theta_start", "max")),
        Some(std::f64::consts::PI)
    );
    assert_eq!(attr_of(&xml, "omega_start", "min"), None);
    for (b, params) in [
        (servo::table(), &servo::PARAMS[..]),
        (hull::table(), &hull::PARAMS[..]),
    ] {
        let xml = render(&b.table);
        // An enumeration's values are its items, not a range (Servo.fmu's `reference`).
        let params: Vec<_> = params.iter().filter(|p| p.enumeration.is_none()).collect();
        for p in &params {
            assert_eq!(
                number(attr_of(&xml, p.name, "min")),
                p.range.fmi_min(),
                "{}",
                p.name
            );
            assert_eq!(
                number(attr_of(&xml, p.name, "max")),
                p.range.fmi_max(),
                "{}",
                p.name
            );
        }
        assert_eq!(
            xml.matches(" min=\"").count(),
            params
                .iter()
                .filter(|p| p.range.fmi_min().is_some())
                .count()
        );
    }
    let bounded = REAL_PARAMS
        .iter()
        .filter(|i| i.declared().fmi_min().is_some());
    assert_eq!(xml.matches(" min=\"").count(), bounded.count());
}
