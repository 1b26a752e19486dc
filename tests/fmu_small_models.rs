//! Servo.fmu and Hull.fmu through their built libraries (the fin's library under their model
//! identifiers): the misuse the fin's FMU refuses is refused by theirs, through the same FMI
//! layer, with messages that name the variable, the value and the state; their numbers are the
//! physics library's servo and the hull's closed form; and one library serves all three models
//! side by side without mixing their instances or states.

mod fmu_common;

use fmu_common::*;
use lamfin::servo::Servo;
use std::ffi::{c_char, c_int, CString};

/// Asserts an fmi2Error whose logged messages contain all of `pieces`.
fn refused(i: &Inst, got: St, pieces: &[&str]) {
    assert_eq!(got, ERROR, "expected fmi2Error for {pieces:?}");
    let errors = i.take_errors();
    assert!(
        errors.iter().any(|m| pieces.iter().all(|p| m.contains(p))),
        "{errors:?} lacks {pieces:?}"
    );
}

/// Each small FMU with a parameter that must be positive, an input, an output that is no
/// state, and a fixed parameter (if any).
const CASES: [(&str, &str, &str, &str, Option<&str>); 2] = [
    ("Servo", "K_P", "theta", "tau_A", None),
    ("Hull", "M", "thrust", "hull_drag", Some("U_start")),
];

#[test]
fn bad_arguments_and_calls_are_refused_by_name() {
    for (id, param, input, output, fixed) in CASES {
        let api = api_of(id);
        for kind in [ME, CS] {
            let i = Inst::of(api, kind, false);
            i.init();
            let mut x = [0.0; 4];
            let mut n = [0 as c_int; 4];
            let out_vr = i.vr(output);
            // SAFETY: NULL arrays, unknown references and wrong types, to be refused.
            unsafe {
                refused(
                    &i,
                    (api.get_real)(i.c, std::ptr::null(), 2, x.as_mut_ptr()),
                    &["fmi2GetReal", "vr is NULL (n = 2)"],
                );
                assert_eq!(i.reset(), OK);
                i.init();
                refused(
                    &i,
                    (api.get_real)(i.c, &99_999, 1, x.as_mut_ptr()),
                    &["unknown value reference 99999"],
                );
                assert_eq!(i.reset(), OK);
                i.init();
                refused(
                    &i,
                    (api.get_integer)(i.c, &out_vr, 1, n.as_mut_ptr()),
                    &[output, "not of type Enumeration"],
                );
                assert_eq!(i.reset(), OK);
                i.init();
                let s = CString::new("x").unwrap();
                refused(
                    &i,
                    (api.set_string)(i.c, &out_vr, 1, &s.as_ptr()),
                    &["no String variables"],
                );
            }
            assert_eq!(i.reset(), OK);
            i.init();
            refused(&i, i.set1(output, 1.0), &[output, "cannot be set"]);
            assert_eq!(i.reset(), OK);
            i.init();
            let nan = format!("{input} = NaN is not finite");
            refused(&i, i.set1(input, f64::NAN), &["fmi2SetReal", &nan]);
            assert_eq!(i.reset(), OK);
            i.init();
            refused(&i, i.set1(param, f64::INFINITY), &[param, "must be finite"]);
            assert_eq!(i.reset(), OK);
            i.init();
            let refusal = i.set1(param, -1.0);
            let m = i.last_error().unwrap_or_default();
            assert!(
                m.contains("must be positive") || m.contains("must not be negative"),
                "{m}"
            );
            refused(&i, refusal, &[param, "must", "(got -1)"]);
            assert_eq!(i.reset(), OK);
            i.init();
            // The refused value was not applied.
            assert!(i.get1(param).unwrap() > 0.0, "{id}: {param}");
            if let Some(f) = fixed {
                let state = if kind == CS {
                    "StepComplete"
                } else {
                    "EventMode"
                };
                refused(&i, i.set1(f, 0.1), &[f, "cannot be set in state", state]);
                assert_eq!(i.reset(), OK);
                i.init();
            }
            if kind == CS {
                refused(&i, i.step(0.0, 0.0), &["communicationStepSize 0"]);
                assert_eq!(i.reset(), OK);
                i.init();
                refused(&i, i.step(1.0, 1e-3), &["differs from the FMU's time 0"]);
            } else {
                let nx = i.t.n_states();
                let mut dx = vec![0.0; nx + 1];
                // SAFETY: a count the FMU does not have.
                let got = unsafe { (api.get_derivatives)(i.c, dx.as_mut_ptr(), nx + 1) };
                refused(&i, got, &[&format!("nx = {}, the FMU has {nx}", nx + 1)]);
            }
        }
    }
}

#[test]
fn fmu_states_round_trip_and_foreign_ones_are_refused() {
    for (id, _, input, output, _) in CASES {
        let api = api_of(id);
        let i = Inst::of(api, CS, false);
        i.init();
        assert_eq!(i.set1(input, 0.003), OK);
        assert_eq!(i.step(0.0, 0.01), OK);
        let mut s: C = std::ptr::null_mut();
        assert_eq!(i.get_state(&mut s), OK);
        let before = i.get1(output).unwrap();
        assert_eq!(i.set1(input, 0.5), OK);
        assert_eq!(i.step(0.01, 0.2), OK);
        assert_eq!(i.set_state(s), OK);
        assert_eq!(i.get1(output).unwrap(), before, "{id}: restored");
        let mut size = 0usize;
        // SAFETY: a live state; buffers of the sizes passed.
        unsafe {
            assert_eq!((api.serialized_size)(i.c, s, &mut size), OK);
            let mut b = vec![0u8; size];
            assert_eq!(
                (api.serialize)(i.c, s, b.as_mut_ptr() as *mut c_char, size),
                OK
            );
            let mut out: C = std::ptr::null_mut();
            let mut de = |bytes: &[u8], why: &str| {
                refused(
                    &i,
                    (api.deserialize)(i.c, bytes.as_ptr() as *const c_char, bytes.len(), &mut out),
                    &["fmi2DeSerializeFMUstate", why],
                );
                assert!(out.is_null());
                assert_eq!(i.set_state(s), OK);
            };
            de(&b[..size - 3], "truncated");
            let mut other = b.clone();
            other[8 + 8 + 5] ^= 1;
            de(&other, "of another FMU");
            // The last f64 of the model's bytes is its time.
            let mut nan = b.clone();
            nan[size - 8..].copy_from_slice(&f64::NAN.to_le_bytes());
            de(&nan, "t = NaN is not finite");
            assert_eq!(
                (api.deserialize)(i.c, b.as_ptr() as *const c_char, size, &mut out),
                OK
            );
            assert_eq!(i.set_state(out), OK);
            assert_eq!(i.get1(output).unwrap(), before, "{id}: de-serialized");
            assert_eq!(i.free_state(&mut out), OK);
        }
        assert_eq!(i.free_state(&mut s), OK);
    }
}

/// The fin's library (LaminatedFin.so) serves the hull's GUID too; a state of one model is
/// refused by an instance of another, by GUID, not misread.
#[test]
fn one_library_serves_the_three_models_and_keeps_their_states_apart() {
    let fin_api = api();
    let hull_api = api_of("Hull");
    let hull = Inst::with_api(fin_api, CS, false, &hull_api.guid, None, hull_api.table)
        .expect("the fin's library instantiates the hull");
    hull.init();
    assert_eq!(hull.set1("thrust", 0.004), OK);
    assert_eq!(hull.step(0.0, 0.5), OK);
    assert!(hull.get1("swim_speed").unwrap() > 0.0);
    let fin = Inst::new(CS, false);
    fin.init();
    let mut s: C = std::ptr::null_mut();
    assert_eq!(fin.get_state(&mut s), OK);
    refused(
        &hull,
        hull.set_state(s),
        &["fmi2SetFMUstate", "FMU state of another FMU"],
    );
    assert_eq!(fin.free_state(&mut s), OK);
}

#[test]
fn the_hull_fmu_follows_the_closed_form_under_constant_thrust() {
    for kind in [CS, ME] {
        let i = Inst::of(api_of("Hull"), kind, false);
        i.init();
        let thrust = 0.003;
        assert_eq!(i.set1("thrust", thrust), OK);
        let (m, k) = (0.4, 0.5 * 1000.0 * 0.3 * 0.004);
        let mut t = 0.0;
        let h = 0.01;
        let mut x = vec![0.0; 2];
        if kind == ME {
            x = i.states().unwrap();
            assert_eq!(i.new_discrete_states(), OK);
            assert_eq!(i.enter_ct(), OK);
        }
        for _ in 0..500 {
            if kind == CS {
                assert_eq!(i.step(t, h), OK);
            } else {
                // Classical RK4 through fmi2SetContinuousStates / fmi2GetDerivatives.
                let f = |x: &[f64]| {
                    assert_eq!(i.set_states(x), OK);
                    i.derivatives().unwrap()
                };
                let add = |a: &[f64], s: f64, d: &[f64]| -> Vec<f64> {
                    a.iter().zip(d).map(|(a, d)| a + s * d).collect()
                };
                let k1 = f(&x);
                let k2 = f(&add(&x, h / 2.0, &k1));
                let k3 = f(&add(&x, h / 2.0, &k2));
                let k4 = f(&add(&x, h, &k3));
                for j in 0..2 {
                    x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                }
                assert_eq!(i.set_states(&x), OK);
            }
            t += h;
        }
        let s = (thrust * k).sqrt() / m;
        let u = (thrust / k).sqrt() * (s * t).tanh();
        let d = m / k * (s * t).cosh().ln();
        let got = [i.get1("swim_speed").unwrap(), i.get1("distance").unwrap()];
        // CS: RK4 at 1 ms internal steps; ME: RK4 at 10 ms here.
        let tol = if kind == CS { 1e-10 } else { 1e-8 };
        assert!(
            (got[0] / u - 1.0).abs() < tol,
            "{kind}: U {} vs {u}",
            got[0]
        );
        assert!(
            (got[1] / d - 1.0).abs() < tol,
            "{kind}: distance {} vs {d}",
            got[1]
        );
        let drag = i.get1("hull_drag").unwrap();
        assert!((drag - k * got[0] * got[0]).abs() < 1e-15, "{drag}");
    }
}

#[test]
fn a_hull_that_cannot_go_on_says_so_and_keeps_its_state() {
    let i = Inst::of(api_of("Hull"), CS, false);
    i.init();
    assert_eq!(i.set1("M", 1e-300), OK);
    assert_eq!(i.set1("thrust", 1e300), OK);
    refused(
        &i,
        i.step(0.0, 1.0),
        &[
            "the simulation cannot go on",
            "swim_speed",
            "not finite",
            "stays at t = 0",
        ],
    );
    // After fmi2Error the instance is in Error; its values are still those of t = 0.
    assert_eq!(i.get1("swim_speed").unwrap(), 0.0);
}

#[test]
fn the_servo_fmu_commands_the_libraries_servo_torque() {
    let s = Servo::default();
    for kind in [CS, ME] {
        let i = Inst::of(api_of("Servo"), kind, false);
        i.init();
        if kind == ME {
            assert_eq!(i.new_discrete_states(), OK);
            assert_eq!(i.enter_ct(), OK);
        }
        let mut t = 0.0;
        for k in 0..300 {
            let (theta, omega) = (1.5 + 0.001 * k as f64, (k as f64 * 0.1).sin());
            assert_eq!(i.set1("theta", theta), OK);
            assert_eq!(i.set1("omega", omega), OK);
            assert_eq!(
                i.get1("tau_A").unwrap(),
                s.torque(t, theta, omega),
                "t = {t}"
            );
            assert_eq!(i.get1("theta_ref").unwrap(), s.reference(t));
            t += 1e-3;
            if kind == CS {
                assert_eq!(i.step(t - 1e-3, 1e-3), OK);
            } else {
                // SAFETY: a live instance.
                assert_eq!(unsafe { (i.api.set_time)(i.c, t) }, OK);
            }
        }
        // Directional derivative of tau_A in the linear range: -K_P dtheta - K_D domega.
        assert_eq!(i.set1("theta", s.reference(t)), OK);
        assert_eq!(i.set1("omega", 0.0), OK);
        let (tau, knowns) = (i.vr("tau_A"), [i.vr("theta"), i.vr("omega")]);
        let mut d = 0.0;
        // SAFETY: arrays of the counts passed.
        let st = unsafe {
            (i.api.directional)(
                i.c,
                &tau,
                1,
                knowns.as_ptr(),
                2,
                [1.0, 2.0].as_ptr(),
                &mut d,
            )
        };
        assert_eq!(st, OK);
        assert_eq!(d, -s.kp - 2.0 * s.kd);
    }
}
