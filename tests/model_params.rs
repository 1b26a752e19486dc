//! `Params` as JSON: round trips, and bad files give errors that name the field and value.

use lamfin::model::params::{param_info, ParamsFileError, REAL_PARAMS};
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
    let p = Params::from_json(r#"{"ei": 3.0793e-5}"#).unwrap();
    assert_eq!(p.ei, 3.0793e-5);
    assert_eq!(p.contact_stiffness, Params::default().contact_stiffness);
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
        ("ei", "0", "positive"),
        ("fluid_density", "-1", "negative"),
        ("dt", "0", "positive"),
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
            assert_eq!(e.field, info.name);
            assert!(e.reason.contains("finite"), "{e}");
        }
    }
    assert!(param_info("ei").is_some() && param_info("nope").is_none());
}

#[test]
fn wrong_types_and_broken_files_are_refused() {
    assert!(err(r#"{"ei": "stiff"}"#).contains("invalid type"));
    assert!(err(r#"{"integrator": "euler"}"#).contains("euler"));
    assert!(err("{").contains("bad parameter file"));
    let e = Params::load(std::path::Path::new("/nonexistent/lamfin.json")).unwrap_err();
    assert!(
        matches!(e, ParamsFileError::Io(_)) && e.to_string().contains("/nonexistent/lamfin.json")
    );
}
