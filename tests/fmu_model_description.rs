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
