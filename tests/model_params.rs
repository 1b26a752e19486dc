//! `Params` as JSON: round trips, the FMU's names (and the old ones, with a note), and bad
//! files give errors that name the field and value.

use lamfin::fmi2::models::fin::table::{
    integrator_value, param_fmi_name, FinTable as Table, INTEGRATOR_ITEMS, INTEGRATOR_PARAM,
};
use lamfin::fmi2::variables::{Role, Type};
use lamfin::model::params::{param_info, FileErrorKind, REAL_PARAMS};
use lamfin::model::{Integrator, Params};

#[test]
fn json_round_trips() {
    let mut p = Params::with_ei_gfcm2(31.4);
    p.integrator = Integrator::Dopri5;
    p.dt = 2.5e-4;
    let back = Params::from_json(&p.to_json()).unwrap();
    assert_eq!(back, p);
    assert_eq!(
        Params::from_json(&Params::default().to_json()).unwrap(),
        Params::default()
    );
    let dir = std::env::temp_dir().join(format!("lamfin-params-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("p.json");
    p.save(&path).unwrap();
    assert_eq!(Params::load(&path).unwrap(), p);
}

#[test]
fn missing_fields_take_defaults() {
    let p = Params::from_json(r#"{"EI": 3.0793e-5}"#).unwrap();
    assert_eq!(p.ei, 3.0793e-5);
    assert_eq!(p.contact_stiffness, Params::default().contact_stiffness);
}

#[test]
fn the_file_keys_are_the_fmu_variables() {
    // Every key of the file is a parameter of the FMU's table with the same value, so the
    // file is a dictionary of start values; the integrator is the enumeration's value.
    let t = Table::new(1);
    for (i, info) in REAL_PARAMS.iter().enumerate() {
        assert_eq!(param_fmi_name(info.name), info.key, "{}", info.name);
        let v = t
            .by_name(info.key)
            .unwrap_or_else(|| panic!("{} not in the FMU", info.key));
        assert_eq!(v.role, Role::Param(i), "{}", info.key);
        assert_eq!(v.unit, info.unit, "{}", info.key);
    }
    let v = t.by_name("integrator").unwrap();
    assert_eq!(
        (v.role, v.ty),
        (Role::Param(INTEGRATOR_PARAM), Type::Enumeration(0))
    );
    for (k, i) in Integrator::ALL.into_iter().enumerate() {
        assert_eq!(i.value(), i64::from(integrator_value(i)));
        assert_eq!(i.name(), INTEGRATOR_ITEMS[k].0);
        assert_eq!(Integrator::from_value(i.value()), Some(i));
        assert_eq!(Integrator::from_name(i.name()), Some(i));
    }
    let json: serde_json::Value = serde_json::from_str(&Params::default().to_json()).unwrap();
    for (key, _) in json.as_object().unwrap() {
        assert!(t.by_name(key).is_some(), "{key} is not an FMU variable");
    }
    assert_eq!(json["integrator"], 1);
}

#[test]
fn old_names_are_read_with_a_note() {
    let f =
        Params::from_json_with_notes(r#"{"ei": 3.0793e-5, "dt": 5e-4, "integrator": "rk-gill"}"#)
            .unwrap();
    assert_eq!((f.params.ei, f.params.dt), (3.0793e-5, 5e-4));
    assert_eq!(f.params.integrator, Integrator::RkGill);
    assert_eq!(f.notes.len(), 3, "{:?}", f.notes);
    for want in [
        "`dt` is the old name of `dt_internal`",
        "`ei` is the old name of `EI`",
        "write `\"integrator\": 1`",
    ] {
        assert!(
            f.notes.iter().any(|n| n.contains(want)),
            "{want}: {:?}",
            f.notes
        );
    }
    // Every integrator spelling: the value, the FMU's item name (noted), the old name (noted).
    for (text, want, notes) in [
        ("3", Integrator::Dopri5, 0),
        ("\"rk4\"", Integrator::Rk4, 1),
        ("\"rk_gill\"", Integrator::RkGill, 1),
    ] {
        let f = Params::from_json_with_notes(&format!(r#"{{"integrator": {text}}}"#)).unwrap();
        assert_eq!(
            (f.params.integrator, f.notes.len()),
            (want, notes),
            "{text}"
        );
    }
    // The current format has no note.
    let f = Params::from_json_with_notes(&Params::default().to_json()).unwrap();
    assert!(f.notes.is_empty(), "{:?}", f.notes);
    // An old name next to its new one is refused (which would win?).
    let e = err(r#"{"EI": 3e-5, "ei": 3e-6}"#);
    assert!(e.contains("`ei` and `EI` are the same parameter"), "{e}");
}

fn err(text: &str) -> String {
    Params::from_json(text).unwrap_err().to_string()
}

#[test]
fn unknown_field_is_refused_by_name() {
    let e = err(r#"{"ei": 1e-6, "youngs_modulus": 3}"#);
    assert!(e.contains("youngs_modulus"), "{e}");
}

#[test]
fn invalid_values_are_refused_by_field_and_value() {
    for (field, value, reason) in [
        ("link_length", "-0.005", "positive"),
        ("EI", "0", "positive"),
        ("fluid_density", "-1", "negative"),
        ("dt_internal", "0", "positive"),
        ("contact_stiffness", "-300", "positive"),
    ] {
        let e = err(&format!(r#"{{"{field}": {value}}}"#));
        assert!(e.contains(field) && e.contains(reason), "{field}: {e}");
        let shown = value.parse::<f64>().unwrap().to_string();
        assert!(e.contains(&shown), "{field}: value {shown} not in {e}");
    }
    let e = err(r#"{"fin_half_thickness": 0.02}"#);
    assert!(
        e.contains("fin_half_thickness") && e.contains("base_half_width"),
        "{e}"
    );
}

#[test]
fn non_finite_values_are_refused_by_name() {
    // JSON has no NaN; values set in code (or through the FMU) are checked by validate().
    for info in REAL_PARAMS {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut p = Params::default();
            (info.set)(&mut p, bad);
            let e = p.validate().unwrap_err();
            assert_eq!(e.field, info.key);
            assert!(e.reason.contains("finite"), "{e}");
        }
    }
    assert!(param_info("ei").is_some() && param_info("nope").is_none());
    assert_eq!(param_info("EI").unwrap().name, "ei");
}

#[test]
fn wrong_types_and_broken_files_are_refused() {
    let e = err(r#"{"EI": "stiff"}"#);
    assert!(
        e.contains("`EI` = \"stiff\": expected a number in N.m2"),
        "{e}"
    );
    let e = err(r#"{"integrator": "euler"}"#);
    assert!(
        e.contains("euler") && e.contains("1 (rk_gill), 2 (rk4) or 3 (dopri5)"),
        "{e}"
    );
    assert!(err(r#"{"integrator": 4}"#).contains("`integrator` = 4"));
    assert!(err("{").contains("bad parameters: EOF"));
    assert!(err("3").contains("expected a JSON object"));
    let e = Params::load(std::path::Path::new("/nonexistent/lamfin.json")).unwrap_err();
    assert!(matches!(e.kind, FileErrorKind::Io(_)), "{e:?}");
    assert!(e.to_string().contains("/nonexistent/lamfin.json"), "{e}");
    // Errors of a file's content name the file too.
    let dir = std::env::temp_dir().join(format!("lamfin-params-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.json");
    std::fs::write(&path, r#"{"EI": 0}"#).unwrap();
    let e = Params::load(&path).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "bad parameter file {}: parameter `EI` = 0",
            path.display()
        )),
        "{e}"
    );
}
