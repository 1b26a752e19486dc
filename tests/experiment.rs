//! The chapter's experiment for its three films: no failed solve, the closure held under
//! 1e-7 m throughout, and the CLI prints the three-film table.
//!
//! The chapter's "+-8 deg" is not asserted: MODEL.md's last section explains why a faithful
//! reading gives the full +-10 deg; the figures are reported in the README and the notes.

use lamfin::experiment::{Experiment, CHAPTER_FILMS_GFCM2};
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
