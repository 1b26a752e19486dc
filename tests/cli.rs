//! The `lamfin` CLI as a new user meets it: negative values reach the checks and are refused by
//! flag, a run shorter than the figures' window says it uses the whole run, the header shows
//! the step actually taken, the CSV holds the shortest exact numbers, parameter files use the
//! FMU's names (the old ones with a warning) and every file error names the file, and a film
//! too stiff for the step says what to change.

use lamfin::experiment::Experiment;
use lamfin::model::{Params, Powers};
use std::path::PathBuf;
use std::process::{Command, Output};

fn lamfin(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lamfin"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A fresh directory for this test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lamfin-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The failure's message, asserting the run failed.
fn failure(args: &[&str]) -> String {
    let out = lamfin(args);
    let err = stderr(&out);
    assert!(
        !out.status.success(),
        "{args:?} succeeded:\n{}",
        stdout(&out)
    );
    err
}

#[test]
fn negative_values_reach_the_checks_and_name_the_flag() {
    for (flag, value, reason) in [
        ("--t-end", "-1", "must be positive"),
        ("--t-end", "inf", "must be finite"),
        ("--t-end", "-inf", "must be finite"),
        ("--ei-gfcm2", "-1e9", "must be positive"),
        ("--t-end", "-1e-3", "must be positive"),
        ("--dt", "-0.001", "must be positive"),
        ("--ei-gfcm2", "-3.14", "must be positive"),
        ("--ei-gfcm2", "0", "must be positive"),
    ] {
        let err = failure(&["run", flag, value]);
        assert!(
            err.contains(&format!("{flag} {value}: {reason}")),
            "{flag} {value}: {err}"
        );
        assert!(!err.contains("unexpected argument"), "{err}");
    }
    // --refine is a count: clap's own message, which names the flag and the value.
    let err = failure(&["run", "--refine", "-2"]);
    assert!(err.contains("'-2'") && err.contains("--refine"), "{err}");
    // A flag where the value should be: the number parser names the flag.
    let err = failure(&["run", "--t-end", "--all-films"]);
    assert!(
        err.contains("'--all-films'") && err.contains("--t-end"),
        "{err}"
    );
    let err = failure(&["run", "--refine", "0"]);
    assert!(err.contains("--refine 0: must be at least 1"), "{err}");
}

/// The table's data rows (10 numbers each).
fn rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter_map(|l| {
            l.split_whitespace()
                .map(|w| w.parse::<f64>().ok())
                .collect::<Option<Vec<_>>>()
        })
        .filter(|r| r.len() == 10)
        .collect()
}

#[test]
fn a_run_shorter_than_the_window_uses_the_whole_run_and_says_so() {
    let out = lamfin(&["run", "--t-end", "0.3"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("the whole run"), "{text}");
    assert!(text.contains("start-up"), "{text}");
    let rows = rows(&text);
    assert_eq!(rows.len(), 1, "{text}");
    // Before: max -inf, min inf, RMS -0.0000 from an empty window.
    for v in &rows[0] {
        assert!(v.is_finite(), "{text}");
    }
    assert!(rows[0][1] > rows[0][2] && rows[0][3] > 0.0, "{text}");
    // A run past the window keeps the window.
    let text = stdout(&lamfin(&["run", "--t-end", "0.6"]));
    assert!(
        text.contains("t >= 0.5 s") && !text.contains("whole run ("),
        "{text}"
    );
}

#[test]
fn the_header_shows_the_step_taken_and_why_it_differs() {
    let text = stdout(&lamfin(&["run", "--t-end", "0.05", "--dt", "1"]));
    assert!(
        text.contains("dt = 0.001 s (dt = 1 s asked; capped by the 0.001 s servo period)"),
        "{text}"
    );
    let text = stdout(&lamfin(&["run", "--t-end", "0.05", "--dt", "3e-4"]));
    assert!(
        text.contains("dt = 0.00025 s (dt = 0.0003 s asked; the 0.001 s servo period is divided"),
        "{text}"
    );
    let text = stdout(&lamfin(&["run", "--t-end", "0.05"]));
    assert!(
        text.contains("experiment: 0.05 s, rk_gill dt = 0.001 s,") && !text.contains("asked"),
        "{text}"
    );
    // The duration too: the run is whole servo periods (the samples say so).
    let text = stdout(&lamfin(&["run", "--t-end", "0.0526"]));
    assert!(
        text.contains(
            "experiment: 0.053 s (t_end = 0.0526 s asked; rounded to whole 0.001 s servo periods)"
        ),
        "{text}"
    );
    // "The same" is to rounding of the numbers asked for, relative to them: a step or a
    // duration that differs by 1e-10 s is said to differ.
    let text = stdout(&lamfin(&["run", "--t-end", "0.05", "--dt", "0.0005000001"]));
    assert!(
        text.contains("dt = 0.0005 s (dt = 0.0005000001 s asked;"),
        "{text}"
    );
    let text = stdout(&lamfin(&["run", "--t-end", "0.0500000001"]));
    assert!(
        text.contains("experiment: 0.05 s (t_end = 0.0500000001 s asked;"),
        "{text}"
    );
    let text = stdout(&lamfin(&[
        "run",
        "--t-end",
        "0.05",
        "--dt",
        "0.5",
        "--integrator",
        "dopri5",
    ]));
    assert!(
        text.contains("dopri5 adaptive, steps of at most 0.001 s (dt = 0.5 s asked"),
        "{text}"
    );
}

#[test]
fn csv_numbers_are_the_shortest_exact_ones() {
    let dir = scratch("csv");
    let csv = dir.join("run.csv");
    let out = lamfin(&["run", "--csv", csv.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(&csv).unwrap();
    // The same run through the library: every number must be the sample's value exactly.
    let run = Experiment::default().run().unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t,theta,omega,theta_d,tau_A,tau_p,I_F,P_"));
    let (mut n, mut plain_bytes, mut longest) = (0, header.len() + 1, 0);
    for (line, s) in lines.zip(&run.samples) {
        plain_bytes += line.len() + 1;
        let want: Vec<f64> = [
            s.t,
            s.theta,
            s.omega,
            s.theta_d,
            s.tau_a,
            s.tau_p,
            s.inertia_fluid,
        ]
        .into_iter()
        .chain(s.powers.terms())
        .chain([s.thrust, s.thrust_reactive])
        .collect();
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), want.len(), "{line}");
        for (cell, &w) in cells.iter().zip(&want) {
            let v: f64 = cell.parse().unwrap();
            assert!(v == w, "{cell} is not {w:e} exactly");
            assert!(!cell.starts_with("-0") || v != 0.0, "{cell}: negative zero");
            let plain = format!("{v}").len();
            let sci = format!("{v:e}").len();
            assert!(
                cell.len() <= plain.min(sci),
                "{cell} is longer than {v} or {v:e}"
            );
            // The size of the same row with `{}` (the old format), for the comparison below.
            plain_bytes += plain - cell.len();
            longest = longest.max(cell.len());
            n += 1;
        }
    }
    // t, 6 quantities, the power terms, the thrust and its reactive part.
    assert_eq!(n, run.samples.len() * (9 + Powers::NAMES.len()));
    // 3001 rows of 16 numbers (before P_wake and thrust_reactive): 915,911 bytes with `{}` (up to 68 characters a number), 850,012
    // as written (of 14 numbers, before the thrust and its power: 838,561 and 780,440); most
    // numbers are 17 significant digits either way, the tiny powers are not.
    eprintln!(
        "CSV of 3 s at the defaults: {} bytes ({plain_bytes} with plain digits), longest number {longest} characters",
        text.len()
    );
    assert!(text.len() < plain_bytes, "{} bytes", text.len());
    assert!(longest <= 24, "a number of {longest} characters");
}

#[test]
fn lamfin_params_prints_the_fmu_names_and_reads_back() {
    let out = lamfin(&["params"]);
    assert!(out.status.success());
    let text = stdout(&out);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["EI"], Params::default().ei);
    assert_eq!(v["dt_internal"], 1e-3);
    assert_eq!(v["integrator"], 1);
    assert!(v.get("ei").is_none() && v.get("dt").is_none());
    assert_eq!(Params::from_json(&text).unwrap(), Params::default());
    // The printed file runs as it stands, without a warning.
    let dir = scratch("params");
    let file = dir.join("p.json");
    std::fs::write(&file, &text).unwrap();
    let out = lamfin(&["run", "--t-end", "0.05", "--params", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
}

#[test]
fn old_parameter_names_run_with_a_deprecation_warning() {
    let dir = scratch("old");
    let file = dir.join("old.json");
    std::fs::write(
        &file,
        r#"{"ei": 3.0793e-5, "dt": 5e-4, "integrator": "rk-gill"}"#,
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let out = lamfin(&["run", "--t-end", "0.05", "--params", f]);
    let err = stderr(&out);
    assert!(out.status.success(), "{err}");
    for want in [
        format!("warning: {f}: `ei` is the old name of `EI`"),
        format!("warning: {f}: `dt` is the old name of `dt_internal`"),
        "write `\"integrator\": 1`".to_string(),
    ] {
        assert!(err.contains(&want), "{want} not in {err}");
    }
    let text = stdout(&out);
    assert!(
        text.contains("dt = 0.0005 s") && text.contains("31.4"),
        "{text}"
    );
    let err = stderr(&lamfin(&[
        "run",
        "--t-end",
        "0.05",
        "--integrator",
        "rk-gill",
    ]));
    assert!(err.contains("--integrator rk-gill is deprecated"), "{err}");
}

#[test]
fn every_parameter_file_error_names_the_file() {
    let dir = scratch("bad");
    for (name, text, what) in [
        ("unknown.json", r#"{"youngs_modulus": 3}"#, "youngs_modulus"),
        (
            "range.json",
            r#"{"EI": -3e-5}"#,
            "`EI` = -0.00003: must be positive",
        ),
        (
            "type.json",
            r#"{"EI": "stiff"}"#,
            "`EI` = \"stiff\": expected a number",
        ),
        ("both.json", r#"{"EI": 3e-5, "ei": 3e-5}"#, "give only `EI`"),
        (
            "enum.json",
            r#"{"integrator": "euler"}"#,
            "expected 1 (rk_gill)",
        ),
        ("syntax.json", "{", "EOF"),
        ("array.json", "[1, 2]", "expected a JSON object"),
    ] {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let f = file.to_str().unwrap();
        let err = failure(&["run", "--params", f]);
        assert!(
            err.contains(&format!("bad parameter file {f}: ")) && err.contains(what),
            "{name}: {err}"
        );
    }
    let missing = dir.join("missing.json");
    let err = failure(&["run", "--params", missing.to_str().unwrap()]);
    assert!(
        err.contains(&format!(
            "cannot access parameter file {}",
            missing.display()
        )),
        "{err}"
    );
    // The FMU's name is the one file format: {"EI": 3e-5} runs.
    let file = dir.join("ok.json");
    std::fs::write(&file, r#"{"EI": 3e-5}"#).unwrap();
    let out = lamfin(&["run", "--t-end", "0.05", "--params", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn a_film_too_stiff_for_the_step_says_what_to_change() {
    let err = failure(&["run", "--ei-gfcm2", "1e9", "--t-end", "0.01"]);
    // The numbers of the remedy: 5.5 / (2 EI dt / (l b)) of the step and of EI.
    for want in [
        "too stiff for rk_gill steps of 0.001 s",
        "EI = 1e9 gf cm^2",
        "stable up to about 56100 gf cm^2",
        "give dt_internal <= 5.61e-8 s, or EI <= 56100 gf cm^2",
        "(on the command line: --dt, --ei-gfcm2)",
    ] {
        assert!(err.contains(want), "{want} not in {err}");
    }
    // The step it names is a stable one: the same film runs at it (one control period).
    let out = lamfin(&[
        "run",
        "--ei-gfcm2",
        "1e9",
        "--t-end",
        "0.001",
        "--dt",
        "5e-8",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    // And so does the EI it names, at the default step.
    let out = lamfin(&["run", "--ei-gfcm2", "5e4", "--t-end", "0.6"]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn refine_reaches_the_run_and_all_films_writes_one_csv_per_film() {
    let text = stdout(&lamfin(&["run", "--t-end", "0.01", "--refine", "2"]));
    assert!(text.contains("refine m = 2 (81 joints)"), "{text}");
    let dir = scratch("all-films");
    let csv = dir.join("run.csv");
    let out = lamfin(&[
        "run",
        "--all-films",
        "--t-end",
        "0.01",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for ei in ["3.14", "31.4", "314"] {
        let f = dir.join(format!("run_{ei}.csv"));
        let text = std::fs::read_to_string(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        // A header and one row per 1 ms sample from t = 0.
        assert_eq!(text.lines().count(), 12, "{}", f.display());
    }
    assert!(!csv.exists(), "the un-suffixed name is not written");
}

/// The first row of `cells` numbers after the thrust table's heading in a run's output.
fn thrust_row(text: &str, cells: usize) -> Vec<f64> {
    text.lines()
        .skip_while(|l| !l.starts_with("thrust on the body"))
        .filter_map(|l| {
            l.split_whitespace()
                .map(|w| w.parse::<f64>().ok())
                .collect::<Option<Vec<_>>>()
        })
        .find(|r| r.len() == cells)
        .unwrap_or_else(|| panic!("no thrust row of {cells} numbers in\n{text}"))
}

/// `--swim-speed`: refused unless finite (by flag and value), negative values reach the model,
/// and the thrust table prints the library's window mean and U times it.
#[test]
fn swim_speed_reaches_the_run_and_the_thrust_table_prints_the_librarys_figure() {
    for bad in ["nan", "inf", "-inf"] {
        let err = failure(&["run", "--t-end", "0.05", "--swim-speed", bad]);
        assert!(
            err.contains("--swim-speed") && err.contains(bad) && err.contains("must be finite"),
            "{err}"
        );
    }
    for u in [0.05, -0.05] {
        let text = stdout(&lamfin(&[
            "run",
            "--t-end",
            "0.75",
            "--swim-speed",
            &u.to_string(),
        ]));
        assert!(text.contains(&format!("swimming at U = {u} m/s")), "{text}");
        let row = thrust_row(&text, 3);
        let want = Experiment {
            t_end: 0.75,
            swim_speed: u,
            ..Experiment::default()
        }
        .run()
        .unwrap()
        .summary
        .mean_thrust;
        assert_eq!(row[0], lamfin::model::params::PROTOTYPE_EI_GFCM2);
        assert!(
            (row[1] - want).abs() <= 5e-5 * want.abs(),
            "{row:?} vs {want}"
        );
        assert!((row[2] - u * want).abs() <= 5e-5 * want.abs(), "{row:?}");
    }
}

/// `--k-a`: refused unless finite and not negative (by flag and value); it reaches the run,
/// whose header names it, and the thrust table adds the reactive part of the library's mean.
#[test]
fn k_a_reaches_the_run_and_the_thrust_table_prints_its_reactive_part() {
    for (bad, why) in [("-0.5", "must not be negative"), ("nan", "must be finite")] {
        let err = failure(&["run", "--t-end", "0.05", "--k-a", bad]);
        assert!(
            err.contains("--k-a") && err.contains(bad) && err.contains(why),
            "{err}"
        );
    }
    let text = stdout(&lamfin(&[
        "run",
        "--t-end",
        "0.75",
        "--k-a",
        "1",
        "--swim-speed",
        "0.2",
    ]));
    assert!(text.contains("k_A = 1"), "{text}");
    assert!(text.contains("reactive: -F_reactive_y"), "{text}");
    let row = thrust_row(&text, 4);
    let want = Experiment {
        params: Params {
            added_mass_factor: 1.0,
            ..Params::default()
        },
        t_end: 0.75,
        swim_speed: 0.2,
        ..Experiment::default()
    }
    .run()
    .unwrap()
    .summary;
    assert!(
        want.mean_thrust_reactive > 0.9 * want.mean_thrust,
        "{want:?}"
    );
    for (got, want) in row[1..].iter().zip([
        want.mean_thrust,
        want.mean_thrust_reactive,
        0.2 * want.mean_thrust,
    ]) {
        assert!((got - want).abs() <= 5e-5 * want.abs(), "{row:?} vs {want}");
    }
}

/// `--all-films` runs the chapter's films: `--ei-gfcm2` with it is refused (it was ignored), a
/// parameter file's EI is named as not used, and the header lists what differs from the
/// chapter's parameters, so that a saved table says what it ran.
#[test]
fn the_header_names_the_parameters_that_differ_and_all_films_takes_no_ei() {
    let err = failure(&["run", "--all-films", "--ei-gfcm2", "10", "--t-end", "0.01"]);
    assert!(
        err.contains("'--all-films' cannot be used with '--ei-gfcm2"),
        "{err}"
    );
    let text = stdout(&lamfin(&["run", "--t-end", "0.01"]));
    assert!(
        text.lines()
            .any(|l| l == "parameters: the chapter's (lamfin params)"),
        "{text}"
    );
    // Held in still water the thrust table has no useful-power column (it would be 0).
    assert!(
        text.contains("in still water") && !text.contains("U thrust"),
        "{text}"
    );
    let dir = scratch("header");
    let file = dir.join("p.json");
    std::fs::write(
        &file,
        r#"{"EI": 1e-5, "fin_length": 0.09, "integrator": 2}"#,
    )
    .unwrap();
    let path = file.to_str().unwrap();
    let text = stdout(&lamfin(&["run", "--t-end", "0.01", "--params", path]));
    assert!(
        text.contains(
            "parameters: the chapter's (lamfin params) but fin_length = 0.09 m, EI = 1e-5 N.m2, integrator = rk4\n"
        ),
        "{text}"
    );
    let all = ["run", "--all-films", "--t-end", "0.01", "--params", path];
    let text = stdout(&lamfin(&all));
    assert!(
        text.contains(
            "but fin_length = 0.09 m, integrator = rk4 (EI = 1e-5 N.m2 from the parameter file is not used: the films are the chapter's)\n"
        ),
        "{text}"
    );
    // A fin longer than the bag is refused with its range and the reason.
    std::fs::write(&file, r#"{"fin_length": 0.2}"#).unwrap();
    let err = failure(&["run", "--t-end", "0.01", "--params", path]);
    assert!(
        err.contains("`fin_length` = 0.2: must be in (0, 0.0979") && err.contains("inside the bag"),
        "{err}"
    );
}

/// `lamfin params --describe`: every parameter with its unit and range, the same ranges the
/// checks use (the JSON of `lamfin params` stays the parameter file).
#[test]
fn params_describe_lists_every_parameter_with_unit_and_range() {
    let text = stdout(&lamfin(&["params", "--describe"]));
    for info in lamfin::model::REAL_PARAMS {
        let row = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(info.key))
            .unwrap_or_else(|| panic!("no row for {}: {text}", info.key));
        assert!(row.contains(&format!(" {} ", info.unit)), "{row}");
        assert!(row.contains(&info.declared().interval()), "{row}");
    }
    let reach = lamfin::model::bag::fin_reach(&lamfin::model::Params::default());
    assert!(text.contains(&format!("(0, {reach}]")), "{text}");
    let json = stdout(&lamfin(&["params"]));
    assert!(json.trim_start().starts_with('{'), "{json}");
}
