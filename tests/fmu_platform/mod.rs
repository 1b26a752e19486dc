//! Runs through a built FMU's C API that give the same records on every platform: the fin in
//! Co-Simulation (the chapter's experiment for 1 s) and in Model Exchange (a fixed-step RK4
//! master, the tangent at the end), the servo and the hull, a part of the misuse table
//! (calls in the wrong state, NULL and bad arguments, FMU state get/set and serialization),
//! and the fin through its FMI 3.0 functions (the FMI 3.0 FMU's binary of the platform).
//!
//! Shared by `tests/fmu_win64.rs`, which runs them on the Linux library in its own process,
//! and by `fmu-drive`, the same code built for Windows and run under wine on the FMU's
//! `win64` DLL. Each run returns [`Record`]s, which `fmu-drive` prints and the test parses
//! back: the statuses must be equal, the numbers equal to a relative 1e-12 of each series.
#![allow(dead_code)]

use crate::fmi3_common::{Args as Args3, Inst3, Kind as Kind3};
use crate::fmu_common::*;
use lamfin::servo::Servo;
use std::ffi::{c_char, CString};

/// One named series: the statuses of the calls that made it and the numbers they returned.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub label: String,
    pub statuses: Vec<St>,
    pub values: Vec<f64>,
}

impl Record {
    fn new(label: &str) -> Record {
        Record {
            label: label.into(),
            statuses: Vec::new(),
            values: Vec::new(),
        }
    }

    /// One line: `label|s,s,...|hex,hex,...` (each number's bits, so nothing is rounded).
    pub fn line(&self) -> String {
        let s: Vec<String> = self.statuses.iter().map(|s| s.to_string()).collect();
        let v: Vec<String> = self
            .values
            .iter()
            .map(|x| format!("{:016x}", x.to_bits()))
            .collect();
        format!("{}|{}|{}", self.label, s.join(","), v.join(","))
    }

    /// The record of a [`Record::line`].
    pub fn parse(line: &str) -> Result<Record, String> {
        let mut parts = line.trim_end().split('|');
        let (Some(label), Some(s), Some(v), None) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            return Err(format!("not label|statuses|values: {line:?}"));
        };
        let statuses = s
            .split(',')
            .filter(|x| !x.is_empty())
            .map(|x| x.parse().map_err(|e| format!("status {x:?}: {e}")))
            .collect::<Result<_, _>>()?;
        let values = v
            .split(',')
            .filter(|x| !x.is_empty())
            .map(|x| {
                u64::from_str_radix(x, 16)
                    .map(f64::from_bits)
                    .map_err(|e| format!("value {x:?}: {e}"))
            })
            .collect::<Result<_, _>>()?;
        Ok(Record {
            label: label.into(),
            statuses,
            values,
        })
    }
}

/// The runs by name, in the order they are made.
pub const RUNS: [&str; 6] = ["cs_chapter", "me_rk4", "servo", "hull", "misuse", "fmi3"];

/// The records of run `name` on the FMUs the loader finds (`LAMFIN_FMU`).
pub fn run(name: &str) -> Vec<Record> {
    match name {
        "cs_chapter" => cs_chapter(),
        "me_rk4" => me_rk4(),
        "servo" => servo(),
        "hull" => hull(),
        "misuse" => misuse(),
        "fmi3" => fmi3(),
        other => panic!("no run {other:?} (the runs: {RUNS:?})"),
    }
}

/// The fin's outputs recorded along a run.
const FIN_OUTPUTS: [&str; 5] = ["theta", "omega", "tau_applied", "tau_p", "thrust"];

/// The series of [`FIN_OUTPUTS`], named `<run> <output>`.
fn output_records(run: &str) -> Vec<Record> {
    FIN_OUTPUTS
        .iter()
        .map(|o| Record::new(&format!("{run} {o}")))
        .collect()
}

fn read_outputs(i: &Inst, records: &mut [Record]) {
    let vrs: Vec<u32> = FIN_OUTPUTS.iter().map(|o| i.vr(o)).collect();
    let (status, values) = match i.get(&vrs) {
        Ok(v) => (OK, v),
        Err(s) => (s, vec![f64::NAN; vrs.len()]),
    };
    for (r, v) in records.iter_mut().zip(values) {
        r.statuses.push(status);
        r.values.push(v);
    }
}

/// The chapter's experiment in Co-Simulation for 1 s: the FMU's defaults (the 31.4 gf cm²
/// film), the chapter's PD servo computed at each 1 ms communication point and held over the
/// step; the outputs every 10 ms.
fn cs_chapter() -> Vec<Record> {
    let i = Inst::new(CS, false);
    let servo = Servo::default();
    let mut records = output_records("cs");
    let mut steps = Record::new("cs steps");
    i.init();
    let (theta, omega, tau) = (i.vr("theta"), i.vr("omega"), i.vr("tau_A"));
    let h = 1e-3;
    let mut done = 0;
    for k in 0..1000 {
        let t = k as f64 * h;
        let x = i.get(&[theta, omega]).expect("theta, omega");
        steps
            .statuses
            .push(i.set(&[tau], &[servo.torque(t, x[0], x[1])]));
        let s = i.step(t, h);
        if s != OK {
            steps.statuses.push(s);
            break;
        }
        done += 1;
        if (k + 1) % 10 == 0 {
            read_outputs(&i, &mut records);
        }
    }
    steps.values.push(done as f64);
    records.push(steps);
    records
}

/// Model Exchange through a fixed-step RK4 master (1 ms, 0.2 s): the torque of the servo at
/// each step's start, held over it; the states and outputs every 10 ms, then the exact
/// directional derivatives of the derivatives by every state.
fn me_rk4() -> Vec<Record> {
    let i = Inst::new(ME, false);
    let servo = Servo::default();
    let mut records = output_records("me");
    let mut calls = Record::new("me calls");
    i.init();
    calls.statuses.push(i.new_discrete_states());
    calls.statuses.push(i.enter_ct());
    let tau = i.vr("tau_A");
    let api = i.api;
    let n = i.t.n_states();
    let mut x = i.states().expect("the states");
    let h = 1e-3;
    let deriv = |t: f64, x: &[f64], calls: &mut Record| -> Vec<f64> {
        // SAFETY: a live instance.
        calls.statuses.push(unsafe { (api.set_time)(i.c, t) });
        calls.statuses.push(i.set_states(x));
        i.derivatives().unwrap_or_else(|s| {
            calls.statuses.push(s);
            vec![f64::NAN; n]
        })
    };
    for k in 0..200 {
        let t = k as f64 * h;
        let u = servo.torque(t, x[0], x[1]);
        calls.statuses.push(i.set(&[tau], &[u]));
        let k1 = deriv(t, &x, &mut calls);
        let x2: Vec<f64> = (0..n).map(|j| x[j] + 0.5 * h * k1[j]).collect();
        let k2 = deriv(t + 0.5 * h, &x2, &mut calls);
        let x3: Vec<f64> = (0..n).map(|j| x[j] + 0.5 * h * k2[j]).collect();
        let k3 = deriv(t + 0.5 * h, &x3, &mut calls);
        let x4: Vec<f64> = (0..n).map(|j| x[j] + h * k3[j]).collect();
        let k4 = deriv(t + h, &x4, &mut calls);
        for j in 0..n {
            x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        deriv(t + h, &x, &mut calls);
        let (mut enter_event, mut terminate) = (0, 0);
        // SAFETY: valid out-pointers.
        calls
            .statuses
            .push(unsafe { (api.completed_step)(i.c, 1, &mut enter_event, &mut terminate) });
        calls.statuses.push(enter_event);
        calls.statuses.push(terminate);
        if (k + 1) % 10 == 0 {
            read_outputs(&i, &mut records);
            let mut z = vec![0.0; i.t.n_event_indicators()];
            // SAFETY: room for every event indicator.
            calls
                .statuses
                .push(unsafe { (api.get_event_indicators)(i.c, z.as_mut_ptr(), z.len()) });
            calls.values.extend(z);
        }
    }
    let mut states = Record::new("me states");
    states.values = x.clone();
    records.push(states);
    let mut tangent = Record::new("me tangent");
    for (j, &seed_vr) in i.t.state_vr.iter().enumerate() {
        let mut dz = vec![0.0; n];
        // SAFETY: arrays of the lengths passed.
        let s = unsafe {
            (api.directional)(
                i.c,
                i.t.derivative_vr.as_ptr(),
                n,
                &seed_vr,
                1,
                &1.0,
                dz.as_mut_ptr(),
            )
        };
        tangent.statuses.push(s);
        if j < 4 {
            tangent.values.extend(dz);
        }
    }
    records.push(tangent);
    records.push(calls);
    records
}

/// The servo's FMU in Co-Simulation: its outputs for a fin held at a few angles.
fn servo() -> Vec<Record> {
    let i = Inst::of(api_of("Servo"), CS, false);
    let mut r = Record::new("servo tau_A theta_ref");
    r.statuses.push(i.set1("K_P", 20.0));
    i.init();
    let (theta, omega) = (i.vr("theta"), i.vr("omega"));
    let out = [i.vr("tau_A"), i.vr("theta_ref")];
    for k in 0..50 {
        let t = k as f64 * 0.01;
        r.statuses
            .push(i.set(&[theta, omega], &[1.5 + 0.1 * (3.0 * t).sin(), 0.2]));
        r.statuses.push(i.step(t, 0.01));
        match i.get(&out) {
            Ok(v) => r.values.extend(v),
            Err(s) => r.statuses.push(s),
        }
    }
    vec![r]
}

/// The hull's FMU in Co-Simulation: pushed by a constant thrust for 2 s.
fn hull() -> Vec<Record> {
    let i = Inst::of(api_of("Hull"), CS, false);
    let mut r = Record::new("hull swim_speed distance hull_drag");
    i.init();
    let out = [i.vr("swim_speed"), i.vr("distance"), i.vr("hull_drag")];
    r.statuses.push(i.set1("thrust", 3e-3));
    for k in 0..200 {
        r.statuses.push(i.step(k as f64 * 0.01, 0.01));
        if (k + 1) % 10 == 0 {
            match i.get(&out) {
                Ok(v) => r.values.extend(v),
                Err(s) => r.statuses.push(s),
            }
        }
    }
    vec![r]
}

/// A part of the misuse table: each call's status, in order, and the numbers an FMU state
/// brings back.
fn misuse() -> Vec<Record> {
    let api = api();
    let mut wrong_state = Record::new("misuse wrong state");
    let cs = Inst::new(CS, false);
    // Before initialisation: no step (the instance is then in the Error state, which only
    // fmi2Reset leaves here).
    wrong_state.statuses.push(cs.step(0.0, 1e-3));
    wrong_state.statuses.push(cs.step(0.0, 1e-3));
    wrong_state.statuses.push(cs.reset());
    let me = Inst::new(ME, false);
    wrong_state.statuses.push(me.enter_ct());
    wrong_state.statuses.push(me.reset());
    me.init();
    // A Co-Simulation call on a Model Exchange instance, and the other way round.
    wrong_state.statuses.push(me.step(0.0, 1e-3));
    wrong_state.statuses.push(me.reset());
    cs.init();
    wrong_state
        .statuses
        .push(cs.derivatives().err().unwrap_or(OK));
    wrong_state.statuses.push(cs.reset());
    cs.init();
    // Initialisation Mode again after it.
    wrong_state.statuses.push(cs.enter_init());
    wrong_state.statuses.push(cs.reset());
    cs.init();
    wrong_state.statuses.push(cs.step(0.0, 1e-3));
    wrong_state.statuses.push(cs.terminate());
    wrong_state.statuses.push(cs.step(1e-3, 1e-3));

    let mut bad = Record::new("misuse bad arguments");
    let i = Inst::new(CS, false);
    i.init();
    let tau = i.vr("tau_A");
    bad.statuses.push(i.set1("tau_A", f64::NAN));
    bad.statuses.push(i.set1("tau_A", f64::INFINITY));
    bad.statuses.push(i.set(&[u32::MAX], &[0.0]));
    bad.statuses.push(i.set1("theta", 1.0));
    // SAFETY: NULL arrays with a count: the FMU must refuse them before reading.
    unsafe {
        bad.statuses
            .push((api.set_real)(i.c, std::ptr::null(), 1, std::ptr::null()));
        let mut v = 0.0;
        bad.statuses
            .push((api.get_real)(i.c, std::ptr::null(), 1, &mut v));
        bad.statuses
            .push((api.get_real)(i.c, &tau, 1, std::ptr::null_mut()));
        // A NULL instance.
        bad.statuses
            .push((api.do_step)(std::ptr::null_mut(), 0.0, 1e-3, 0));
        bad.statuses
            .push((api.get_real)(std::ptr::null_mut(), &tau, 1, &mut v));
    }
    bad.statuses.push(i.step(0.0, -1e-3));
    bad.statuses.push(i.reset());
    i.init();
    bad.statuses.push(i.step(0.0, f64::NAN));
    bad.statuses.push(i.reset());
    i.init();
    bad.statuses.push(i.step(0.5, 1e-3));
    bad.statuses.push(i.reset());
    i.init();
    // A wrong GUID: no instance.
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    let refused = Inst::with(CS, false, &wrong, Some(&api.resources), api.table);
    bad.statuses.push(if refused.is_err() { ERROR } else { OK });
    bad.statuses.push(i.step(0.0, 1e-3));

    let mut state = Record::new("misuse fmu state");
    let i = Inst::new(CS, false);
    i.init();
    let theta = i.vr("theta");
    state.statuses.push(i.set(&[tau], &[0.05]));
    for k in 0..20 {
        state.statuses.push(i.step(k as f64 * 1e-3, 1e-3));
    }
    let mut saved: C = std::ptr::null_mut();
    state.statuses.push(i.get_state(&mut saved));
    let run = |i: &Inst, state: &mut Record| {
        for k in 20..40 {
            state.statuses.push(i.step(k as f64 * 1e-3, 1e-3));
        }
        state
            .values
            .push(i.get(&[theta]).map_or(f64::NAN, |v| v[0]));
    };
    run(&i, &mut state);
    state.statuses.push(i.set_state(saved));
    run(&i, &mut state);
    let mut size = 0usize;
    // SAFETY: the state is the instance's own; the buffer has the size asked for.
    unsafe {
        state
            .statuses
            .push((api.serialized_size)(i.c, saved, &mut size));
        let mut bytes = vec![0u8; size];
        state.statuses.push((api.serialize)(
            i.c,
            saved,
            bytes.as_mut_ptr() as *mut c_char,
            size,
        ));
        let mut back: C = std::ptr::null_mut();
        state.statuses.push((api.deserialize)(
            i.c,
            bytes.as_ptr() as *const c_char,
            size,
            &mut back,
        ));
        state.statuses.push(i.set_state(back));
        run(&i, &mut state);
        state.statuses.push(i.free_state(&mut back));
        // A corrupted serialization, a truncated one, NULL: refused.
        bytes[size / 2] ^= 0x55;
        let mut junk: C = std::ptr::null_mut();
        state.statuses.push((api.deserialize)(
            i.c,
            bytes.as_ptr() as *const c_char,
            size,
            &mut junk,
        ));
        state.statuses.push((api.deserialize)(
            i.c,
            bytes.as_ptr() as *const c_char,
            size / 2,
            &mut junk,
        ));
        state
            .statuses
            .push((api.deserialize)(i.c, std::ptr::null(), size, &mut junk));
        state.statuses.push(i.set_state(std::ptr::null_mut()));
    }
    state.statuses.push(i.reset());
    i.init();
    state.statuses.push(i.free_state(&mut saved));
    state.statuses.push(i.step(0.0, 1e-3));
    vec![wrong_state, bad, state]
}

/// The fin through its FMI 3.0 functions: the chapter's experiment for 0.5 s in
/// Co-Simulation (the PD servo at each 1 ms point), theta, omega and thrust every 10 ms and
/// `x_joint` read as one array; then Model Exchange at rest under a torque: the derivatives,
/// a directional derivative by the array `q` and an adjoint one; then two refusals
/// (`eventModeUsed`, a clock function).
fn fmi3() -> Vec<Record> {
    let mut cs = Record::new("fmi3 cs");
    let mut xj = Record::new("fmi3 cs x_joint");
    let i = Inst3::new(Kind3::Cs);
    i.init();
    let servo = Servo::default();
    let [theta, omega, tau, thrust, x] =
        ["theta", "omega", "tau_A", "thrust", "x_joint"].map(|n| i.vr(n));
    let h = 1e-3;
    for k in 0..500 {
        let t = k as f64 * h;
        let y = i.get(&[theta, omega]).unwrap_or_else(|_| vec![f64::NAN; 2]);
        cs.statuses
            .push(i.set(&[tau], &[servo.torque(t, y[0], y[1])]));
        cs.statuses.push(i.step(t, h));
        if k % 10 == 9 {
            let (s, v) = match i.get(&[theta, omega, thrust]) {
                Ok(v) => (OK, v),
                Err(s) => (s, vec![f64::NAN; 3]),
            };
            cs.statuses.push(s);
            cs.values.extend(v);
            let (s, v) = match i.get(&[x]) {
                Ok(v) => (OK, v),
                Err(s) => (s, Vec::new()),
            };
            xj.statuses.push(s);
            xj.values.extend(v);
        }
    }
    let mut me = Record::new("fmi3 me");
    let m = Inst3::new(Kind3::Me);
    m.init_ct();
    me.statuses.push(m.set(&[m.vr("tau_A")], &[0.03]));
    let mut push = |r: Result<Vec<f64>, St>| match r {
        Ok(v) => {
            me.statuses.push(OK);
            me.values.extend(v);
        }
        Err(s) => me.statuses.push(s),
    };
    push(m.derivatives());
    let [q, dq, dw, th] = ["q", "der(q)", "der(omega)", "thrust"].map(|n| m.vr(n));
    let n = m.md().count(&[q]);
    let seed: Vec<f64> = (0..n).map(|k| (k as f64 * 0.37).sin()).collect();
    push(m.directional(&[dq, dw], &[q], &seed));
    let knowns = [m.vr("theta"), m.vr("omega"), m.vr("tau_A")];
    push(m.adjoint(&[dw, th], &knowns, &[1.0, -0.5]));
    let mut refusals = Record::new("fmi3 refusals");
    let args = Args3 {
        event_mode_used: true,
        ..Args3::valid(i.api, Kind3::Cs)
    };
    refusals
        .statuses
        .push(if Inst3::with(i.api, &args).is_err() {
            ERROR
        } else {
            OK
        });
    // SAFETY: a live instance of the library.
    refusals
        .statuses
        .push(unsafe { (i.api.enter_configuration_mode)(i.c) });
    vec![cs, xj, me, refusals]
}
