//! The importer run on the built FMUs (`cargo run --release -p fmu-build`, or `LAMFIN_FMU` and
//! `LAMFIN_FMU3`) on a short horizon (0.75 s: the figures' window from 0.5 s holds half a
//! cycle): the figures it prints are the library's own `Experiment::chapter` figures, for the
//! stiffest and the softest of the chapter's films; through the FMI 3.0 FMU (the fmi crate's
//! FMI 3.0 import) they are the FMI 2.0 run's, bit for bit, and so is `x_joint` at the end.

use lamfin::experiment::CHAPTER_FILMS_GFCM2;
use std::path::Path;
use std::process::Command;

#[path = "../../../tests/printed/mod.rs"]
mod printed;
use printed::{chapter, close, stdout_of, PRINTED, T_END};

/// The workspace root: the importer's default FMU paths are relative to it.
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn importer() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_fmi-importer"));
    cmd.current_dir(ROOT);
    cmd
}

fn run(args: &[&str]) -> String {
    stdout_of("fmi-importer", importer().args(args))
}

/// The built FMU: `env` if set, otherwise `default` under the workspace root.
fn fmu(env: &str, default: &str) -> String {
    let fmu = std::env::var(env).unwrap_or_else(|_| format!("{ROOT}/{default}"));
    assert!(
        Path::new(&fmu).is_file(),
        "{fmu} missing: cargo run --release -p fmu-build"
    );
    fmu
}

/// The value of the `key = value` line of the importer's output.
fn text<'a>(out: &'a str, key: &str) -> &'a str {
    out.lines()
        .find_map(|l| {
            let (k, v) = l.split_once('=')?;
            (k.trim() == key).then(|| v.trim())
        })
        .unwrap_or_else(|| panic!("no line {key} = ... in\n{out}"))
}

/// A `key = number` line of the importer's output.
fn value(out: &str, key: &str) -> f64 {
    text(out, key).trim_end_matches('%').trim().parse().unwrap()
}

/// The printed figures are the library's (the FMU's CS loop at 1 ms is the library's
/// experiment bit for bit: only printing rounds).
fn assert_library_figures(out: &str, ei: f64) {
    let s = chapter(ei);
    close(
        "max",
        value(out, "amplitude_max_deg"),
        s.amplitude_max_deg,
        PRINTED,
    );
    close(
        "min",
        value(out, "amplitude_min_deg"),
        s.amplitude_min_deg,
        PRINTED,
    );
    close(
        "rms",
        value(out, "rms_error_deg"),
        s.rms_tracking_error_deg,
        PRINTED,
    );
    close(
        "saturated",
        value(out, "saturated"),
        100.0 * s.saturation_fraction,
        0.06,
    );
    close(
        "I_F max",
        value(out, "I_F_max_kgm2"),
        s.inertia_fluid_max,
        1e-6 * s.inertia_fluid_max,
    );
}

fn args<'a>(fmu: &'a str, t_end: &'a str, ei: &'a str) -> Vec<&'a str> {
    vec!["--fmu", fmu, "--t-end", t_end, "--ei-gfcm2", ei]
}

#[test]
fn fmi_importer_reproduces_the_library_through_the_fmu() {
    let fmu = fmu("LAMFIN_FMU", "target/fmu/LaminatedFin.fmu");
    for ei in [CHAPTER_FILMS_GFCM2[0], CHAPTER_FILMS_GFCM2[2]] {
        let out = run(&args(&fmu, &T_END.to_string(), &ei.to_string()));
        assert_library_figures(&out, ei);
    }
}

/// The figures' lines (`name = value`, the header's EI line aside), as printed.
fn figure_lines(out: &str) -> Vec<&str> {
    out.lines()
        .filter(|l| l.contains('=') && !l.starts_with(' '))
        .collect()
}

/// `x_joint` at the end of the run, as the f64 the importer read.
fn x_joint(out: &str) -> Vec<f64> {
    text(out, "exact x_joint_m")
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect()
}

/// The fmi crate's own FMI 3.0 import, a second importer nobody on the project wrote. (It
/// reads a variable's unit only through its declared type: fmi-schema 0.8.0's `<Float64>`
/// refuses the standard `unit` attribute, so the FMU declares its units by `Float64Type`.)
#[test]
fn fmi3_import_prints_the_fmi2_figures_bit_for_bit() {
    let fmu2 = fmu("LAMFIN_FMU", "target/fmu/LaminatedFin.fmu");
    let fmu3 = fmu("LAMFIN_FMU3", "target/fmu/fmi3/LaminatedFin.fmu");
    let t_end = T_END.to_string();
    for ei in [CHAPTER_FILMS_GFCM2[0], CHAPTER_FILMS_GFCM2[2]] {
        let ei = ei.to_string();
        // The version from each FMU's modelDescription (fmiVersion) for the FMI 2.0 one, asked
        // for (and checked against the FMU's) for the FMI 3.0 one.
        let out2 = run(&[args(&fmu2, &t_end, &ei), vec!["--exact"]].concat());
        let out3 = run(&[args(&fmu3, &t_end, &ei), vec!["--fmi", "3", "--exact"]].concat());
        assert!(
            out2.contains(", FMI 2.0, "),
            "not the FMI 2.0 import:\n{out2}"
        );
        assert!(
            out3.contains(", FMI 3.0, "),
            "not the FMI 3.0 import:\n{out3}"
        );
        assert_library_figures(&out3, ei.parse().unwrap());
        // The same lines, the round-trip f64 ones included: the same numbers, bit for bit.
        let (figures2, figures3) = (figure_lines(&out2), figure_lines(&out3));
        assert_eq!(figures2.len(), 6 + 7, "{out2}");
        assert_eq!(figures2, figures3, "FMI 2.0:\n{out2}\nFMI 3.0:\n{out3}");
        // x_joint: 41 FMI 2.0 scalars x_joint[1] ... x_joint[41], one FMI 3.0 array.
        let (x2, x3) = (x_joint(&out2), x_joint(&out3));
        assert_eq!(x2.len(), 41);
        assert!(
            x2.iter().all(|x| x.is_finite() && x.abs() < 0.2) && x2.iter().any(|x| *x != 0.0),
            "x_joint {x2:?}"
        );
        let bits = |x: &[f64]| x.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&x2),
            bits(&x3),
            "x_joint: FMI 2.0 {x2:?}, FMI 3.0 {x3:?}"
        );
    }
}

#[test]
fn fmi_version_asked_for_must_be_the_fmus() {
    let fmu3 = fmu("LAMFIN_FMU3", "target/fmu/fmi3/LaminatedFin.fmu");
    let out = importer()
        .args(["--fmi", "2", "--fmu", &fmu3])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("not FMI 2.0"),
        "{}: {stderr}",
        out.status
    );
}
