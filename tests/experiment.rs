//! The chapter's experiment for its three films: no failed solve, the closure held under
//! 1e-7 m throughout, and the CLI prints the three-film table. A run shorter than the figures'
//! window takes them over the whole run; the internal step is the one the simulator takes; a
//! film too stiff for the step fails with the remedy.
//!
//! The chapter's "+-8 deg" is not asserted: docs/model.md (the chapter's experiment) explains
//! why a faithful reading gives the full +-10 deg; docs/experiment.md reports the figures.

use lamfin::experiment::{
    Experiment, RunError, TooStiff, CHAPTER_FILMS_GFCM2, FIXED_STEP_STIFFNESS_LIMIT,
};
use lamfin::model::Integrator;
use std::process::Command;

#[test]
fn chapter_films_run_cleanly() {
    for ei in CHAPTER_FILMS_GFCM2 {
        let run = Experiment::chapter(ei).run().unwrap();
        let s = run.summary;
        assert_eq!(run.samples.len(), 3001);
        assert!(
            s.closure_max < 1e-7,
            "EI {ei}: closure {:e} m",
            s.closure_max
        );
        assert!(
            s.amplitude_max_deg > 5.0 && s.amplitude_min_deg < -5.0,
            "EI {ei}: {s:?}"
        );
        assert!(
            s.inertia_fluid_min > 0.0 && s.peak_contact_force > 0.0,
            "EI {ei}: {s:?}"
        );
        assert!(s.rms_tracking_error_deg.is_finite());
    }
}

#[test]
fn a_run_shorter_than_the_window_takes_the_figures_over_the_whole_run() {
    let short = Experiment {
        t_end: 0.3,
        ..Experiment::default()
    };
    let run = short.run().unwrap();
    let s = run.summary;
    assert_eq!(s.window_start, 0.0);
    // Before: the empty window gave max -inf, min inf, RMS 0.
    assert!(s.amplitude_max_deg.is_finite() && s.amplitude_min_deg.is_finite());
    let theta: Vec<f64> = run.samples.iter().map(|x| x.theta).collect();
    let top = theta.iter().cloned().fold(f64::MIN, f64::max);
    assert_eq!(
        s.amplitude_max_deg,
        (top - std::f64::consts::FRAC_PI_2).to_degrees()
    );
    assert!(s.rms_tracking_error_deg > 0.0);
    // From 0.5 s on, the window is the experiment's.
    let long = Experiment {
        t_end: 0.5,
        ..Experiment::default()
    };
    assert_eq!(long.run().unwrap().summary.window_start, 0.5);
}

#[test]
fn internal_step_is_the_simulators() {
    for (dt, integrator, want) in [
        (1e-3, Integrator::RkGill, 1e-3),
        (1.0, Integrator::RkGill, 1e-3),
        (3e-4, Integrator::Rk4, 2.5e-4),
        (1e-4, Integrator::RkGill, 1e-4),
    ] {
        let mut exp = Experiment {
            t_end: 0.01,
            ..Experiment::default()
        };
        exp.params.dt = dt;
        exp.params.integrator = integrator;
        let h = exp.internal_step();
        assert!((h - want).abs() <= 1e-15, "dt {dt}: {h}");
        // The simulator's step count over the run: 10 control periods of 1 ms / h steps.
        let steps = exp.run().unwrap().summary.stats.steps;
        assert_eq!(steps, (0.01 / h).round() as u64, "dt {dt}");
    }
}

#[test]
fn a_film_too_stiff_for_the_step_names_the_stable_step_and_ei() {
    let mut exp = Experiment::chapter(1e9);
    exp.t_end = 0.01;
    let e = exp.run().unwrap_err();
    let RunError::TooStiff(TooStiff {
        ei_limit_gfcm2,
        step_limit,
        step,
        ..
    }) = e
    else {
        panic!("not TooStiff: {e}")
    };
    assert_eq!(step, 1e-3);
    // The limit's stiffness number is the constant: 2 EI h / (l b) = 5.5.
    let s = 2.0 * ei_limit_gfcm2 * lamfin::model::GF_CM2 * step / (0.005 * 0.004);
    assert!((s - FIXED_STEP_STIFFNESS_LIMIT).abs() < 1e-9, "{s}");
    assert!((step_limit - 5.6085e-8).abs() < 1e-11, "{step_limit:e}");
    let msg = e.to_string();
    assert!(
        msg.contains("give dt_internal <= 5.61e-8 s") && msg.contains("or EI <= 56100 gf cm^2"),
        "{msg}"
    );
    // The constant is measured (RK-Gill's limit: 5.54, EI = 56,540 gf cm^2 at 1 ms): 2 % below
    // it a 1 s run is clean, 2 % above it the run fails, with the remedy.
    for (ei, ok) in [(55_400.0, true), (57_700.0, false)] {
        let mut exp = Experiment::chapter(ei);
        exp.t_end = 1.0;
        match exp.run() {
            Ok(_) => assert!(ok, "EI {ei} gf cm^2 ran"),
            Err(e) => assert!(!ok && matches!(e, RunError::TooStiff(_)), "EI {ei}: {e}"),
        }
    }
}

fn lamfin(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lamfin"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn cli_prints_the_three_film_table() {
    let out = lamfin(&["run", "--all-films", "--t-end", "1"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .filter_map(|l| {
            l.split_whitespace()
                .map(|w| w.parse::<f64>().ok())
                .collect::<Option<Vec<_>>>()
        })
        .filter(|r| r.len() == 10)
        .collect();
    assert_eq!(rows.len(), 3, "{text}");
    for (row, ei) in rows.iter().zip(CHAPTER_FILMS_GFCM2) {
        assert_eq!(row[0], ei);
        assert!(row[1] > 5.0 && row[2] < -5.0, "amplitudes {row:?}");
    }
}

#[test]
fn cli_writes_csv_and_refuses_bad_input() {
    let dir = std::env::temp_dir().join(format!("lamfin-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let out = lamfin(&["run", "--t-end", "0.05", "--csv", csv.to_str().unwrap()]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "t",
        "theta",
        "omega",
        "theta_d",
        "tau_A",
        "tau_p",
        "I_F",
        "P_actuator",
        "P_drag",
    ] {
        assert!(header.contains(&col), "{col} missing");
    }
    assert_eq!(lines.count(), 51);

    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"link_length": -1}"#).unwrap();
    let out = lamfin(&["run", "--params", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("link_length"),
        "{err}"
    );
    let out = lamfin(&["run", "--integrator", "euler"]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("euler"));
    let out = lamfin(&["params"]);
    assert!(out.status.success());
    lamfin::model::Params::from_json(&String::from_utf8(out.stdout).unwrap()).unwrap();
}

#[test]
fn settings_out_of_range_are_refused_by_name() {
    for (t_end, period, what) in [
        (0.0, 1e-3, "t_end = 0 must be positive"),
        (-1.0, 1e-3, "t_end = -1 must be positive"),
        (f64::INFINITY, 1e-3, "t_end = inf must be positive"),
        (0.01, 0.0, "control period = 0 must be positive"),
        (0.01, -1e-3, "control period = -0.001 must be positive"),
        (0.01, f64::NAN, "control period = NaN must be positive"),
        (0.01, f64::INFINITY, "control period = inf must be positive"),
    ] {
        let exp = Experiment {
            t_end,
            control_period: period,
            ..Experiment::default()
        };
        match exp.run() {
            Err(RunError::Settings(m)) => assert_eq!(m, what),
            other => panic!("{what}: {:?}", other.map(|r| r.samples.len())),
        }
    }
}

#[test]
fn saturation_is_the_fraction_of_the_window_at_the_torque_limit() {
    // 0.3 s: the start-up, where the servo saturates, and the whole run is the window.
    let run = Experiment {
        t_end: 0.3,
        ..Experiment::default()
    }
    .run()
    .unwrap();
    let n = run.samples.len();
    let at_limit = run.samples.iter().filter(|s| s.saturated).count();
    assert!(0 < at_limit && at_limit < n, "{at_limit} of {n}");
    assert_eq!(run.summary.saturation_fraction, at_limit as f64 / n as f64);
    // And the RMS tracking error over the same samples.
    let sq: f64 = run
        .samples
        .iter()
        .map(|s| (s.theta_d - s.theta).powi(2))
        .sum();
    let rms = (sq / n as f64).sqrt().to_degrees();
    assert!(
        (run.summary.rms_tracking_error_deg - rms).abs() <= 1e-12 * rms,
        "{} vs {rms}",
        run.summary.rms_tracking_error_deg
    );
}

#[test]
fn a_failure_far_from_the_stiffness_limit_is_not_called_stiff() {
    // A film of 1e4 gf cm^2 (stiffness number 0.98, a fifth of the limit's 5.5) and the fin
    // whipped far past what the film can follow (a 90 deg swing at 5 Hz, a thousand times the
    // gain and the torque): the loop tears within 0.04 s, and that is not the stiffness. (A
    // number above the classifier's margin, 0.9 of the limit, would be called stiff.)
    let mut exp = Experiment::chapter(1e4);
    exp.servo.amplitude = std::f64::consts::FRAC_PI_2;
    exp.servo.frequency = 5.0;
    exp.servo.kp = 3e4;
    exp.servo.tau_max = 60.0;
    exp.params.tau_max = 60.0;
    exp.t_end = 1.0;
    let s = exp.stiffness_number();
    assert!(0.9 < s && s < 0.2 * FIXED_STEP_STIFFNESS_LIMIT, "{s}");
    match exp.run() {
        Err(RunError::Sim(e)) => assert!(e.to_string().contains("closure"), "{e}"),
        other => panic!("{:?}", other.map(|r| r.summary)),
    }
}

#[test]
fn dopri5_has_its_own_stiffness_limit() {
    let mut exp = Experiment::chapter(1e9);
    exp.params.integrator = Integrator::Dopri5;
    exp.t_end = 0.01;
    let e = exp.run().unwrap_err();
    let RunError::TooStiff(TooStiff {
        integrator,
        ei_limit_gfcm2,
        ..
    }) = e
    else {
        panic!("not TooStiff: {e}")
    };
    assert_eq!(integrator, Integrator::Dopri5);
    // Its own remedy: the first trial step, not a stable EI (dopri5's steps adapt).
    let msg = e.to_string();
    assert!(
        msg.contains("too stiff for dopri5's first trial step of dt_internal = 0.001 s")
            && msg.contains("give dt_internal <= ")
            && !msg.contains("or EI <="),
        "{msg}"
    );
    // The limit is DOPRI5_STIFFNESS_LIMIT / stiffness number of EI: 3000 / 1.1e5 of 1e9.
    let want = 1e9 * lamfin::experiment::DOPRI5_STIFFNESS_LIMIT / exp.stiffness_number();
    assert!(
        (ei_limit_gfcm2 / want - 1.0).abs() < 1e-12,
        "{ei_limit_gfcm2}"
    );
}
