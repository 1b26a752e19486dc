//! The importer run on the built FMU (`cargo run --release -p fmu-build`, or `LAMFIN_FMU`) on a
//! short horizon (0.75 s: the figures' window from 0.5 s holds half a cycle): the figures it
//! prints are the library's own `Experiment::chapter` figures, for the stiffest and the
//! softest of the chapter's films.

use lamfin::experiment::CHAPTER_FILMS_GFCM2;
use std::path::Path;
use std::process::Command;

#[path = "../../../tests/printed/mod.rs"]
mod printed;
use printed::{chapter, close, stdout_of, PRINTED, T_END};

/// The workspace root: the importer's default FMU path is relative to it.
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn run(args: &[&str]) -> String {
    stdout_of(
        "fmi-importer",
        Command::new(env!("CARGO_BIN_EXE_fmi-importer"))
            .current_dir(ROOT)
            .args(args),
    )
}

/// `key = value` lines of the importer's output.
fn value(out: &str, key: &str) -> f64 {
    out.lines()
        .find_map(|l| {
            let (k, v) = l.split_once('=')?;
            (k.trim() == key).then(|| v.trim().trim_end_matches('%').trim().parse().unwrap())
        })
        .unwrap_or_else(|| panic!("no line {key} = ... in\n{out}"))
}

#[test]
fn fmi_importer_reproduces_the_library_through_the_fmu() {
    let fmu = std::env::var("LAMFIN_FMU")
        .unwrap_or_else(|_| format!("{ROOT}/target/fmu/LaminatedFin.fmu"));
    assert!(
        Path::new(&fmu).is_file(),
        "{fmu} missing: cargo run --release -p fmu-build"
    );
    for ei in [CHAPTER_FILMS_GFCM2[0], CHAPTER_FILMS_GFCM2[2]] {
        let out = run(&[
            "--fmu",
            &fmu,
            "--t-end",
            &T_END.to_string(),
            "--ei-gfcm2",
            &ei.to_string(),
        ]);
        // The FMU's CS loop at 1 ms is the library's experiment bit for bit: only printing rounds.
        let s = chapter(ei);
        close(
            "max",
            value(&out, "amplitude_max_deg"),
            s.amplitude_max_deg,
            PRINTED,
        );
        close(
            "min",
            value(&out, "amplitude_min_deg"),
            s.amplitude_min_deg,
            PRINTED,
        );
        close(
            "rms",
            value(&out, "rms_error_deg"),
            s.rms_tracking_error_deg,
            PRINTED,
        );
        close(
            "saturated",
            value(&out, "saturated"),
            100.0 * s.saturation_fraction,
            0.06,
        );
        close(
            "I_F max",
            value(&out, "I_F_max_kgm2"),
            s.inertia_fluid_max,
            1e-6 * s.inertia_fluid_max,
        );
    }
}
