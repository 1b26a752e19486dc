//! The examples run on a short horizon (0.75 s: the figures' window from 0.5 s holds half a
//! cycle), and the numbers they print are the library's own `Experiment::chapter` figures.
//! (The FMU through the fmi crate is a crate of its own, examples/fmi-importer, with its test:
//! its bindgen needs libclang.)

use lamfin::experiment::CHAPTER_FILMS_GFCM2;
use std::path::{Path, PathBuf};
use std::process::Command;

mod printed;
use printed::{chapter, close, stdout_of, PRINTED, T_END};

/// The example's binary, built by `cargo test` next to this test's (target/<profile>/examples/).
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().and_then(Path::parent).unwrap();
    let bin = profile_dir.join("examples").join(name);
    if !bin.is_file() {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let release = profile_dir.file_name().is_some_and(|d| d == "release");
        let mut c = Command::new(cargo);
        c.args(["build", "--example", name]);
        if release {
            c.arg("--release");
        }
        assert!(
            c.status().unwrap().success(),
            "cargo build --example {name}"
        );
    }
    bin
}

fn run(name: &str, args: &[&str]) -> String {
    stdout_of(
        name,
        Command::new(example(name))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args(args),
    )
}

#[test]
fn library_example_prints_the_chapters_figures_for_three_films() {
    let out = run("library", &["--t-end", &T_END.to_string()]);
    let rows: Vec<Vec<f64>> = out
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| EI"))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), 3, "three films in\n{out}");
    for (row, ei) in rows.iter().zip(CHAPTER_FILMS_GFCM2) {
        let s = chapter(ei);
        assert_eq!(row[0], ei);
        close("max", row[1], s.amplitude_max_deg, PRINTED);
        close("min", row[2], s.amplitude_min_deg, PRINTED);
        close("rms", row[3], s.rms_tracking_error_deg, PRINTED);
        close("saturated", row[4], 100.0 * s.saturation_fraction, 0.06);
        close("peak force", row[5], s.peak_contact_force, PRINTED);
        close(
            "I_F min",
            row[6],
            s.inertia_fluid_min,
            1e-6 * s.inertia_fluid_min,
        );
        close(
            "I_F max",
            row[7],
            s.inertia_fluid_max,
            1e-6 * s.inertia_fluid_max,
        );
    }
}

#[test]
fn instructions_runs_what_it_is_asked_and_refuses_nonsense() {
    for what in ["evaluation", "step", "experiment"] {
        run("instructions", &[what, "1", "3"]);
    }
    for bad in [
        &["evaluation", "0", "3"][..],
        &["walk", "1", "3"],
        &["step", "1"],
    ] {
        let out = Command::new(example("instructions"))
            .args(bad)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{bad:?} succeeded");
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("evaluation"),
            "{bad:?}"
        );
    }
}

/// The floor's tables on a short run: the flops of the least work and of the run, this core's
/// rates, and the measured run against the floor, every figure positive.
#[test]
fn floor_prints_the_floor_beside_the_measured_run() {
    let out = run("floor", &["1", "0.05"]);
    for needle in [
        "| total (and 41 tan) |",
        "| one tan |",
        "| the least work (1 factorisation, 1 check) |",
        "| measured (median of 5 runs) |",
        "Measured / floor of the least work: ",
    ] {
        assert!(out.contains(needle), "{needle:?} missing from:\n{out}");
    }
    let ratio: f64 = out
        .split("Measured / floor of the least work: ")
        .nth(1)
        .and_then(|r| r.split(';').next())
        .and_then(|r| r.trim().parse().ok())
        .unwrap_or_else(|| panic!("no ratio in:\n{out}"));
    // The floor takes every flop at the packed peak: no run can beat it.
    assert!(
        ratio > 1.0 && ratio.is_finite(),
        "measured / floor = {ratio}"
    );
    for bad in [&["0"][..], &["1", "-1"], &["x"], &["1", "2", "3"]] {
        let st = Command::new(example("floor")).args(bad).output().unwrap();
        assert!(!st.status.success(), "{bad:?} succeeded");
        assert!(
            String::from_utf8_lossy(&st.stderr).contains("usage"),
            "{bad:?}"
        );
    }
}
