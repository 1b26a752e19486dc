//! fmu-reference: the chapter's experiment run by the physics library directly, for the three
//! films, as JSON (the reference the fmpy tests compare the FMU against).
//!
//! `cargo run --release -p fmu-build --bin fmu-reference [-- PATH]` (stdout without PATH).
//! Per film: the summary figures (window from `window_start`) and theta at every control
//! instant, with the servo's settings so the importer-side loop can mirror them.

use lamfin::experiment::{Experiment, CHAPTER_FILMS_GFCM2};
use std::fmt::Write;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut json = String::from("{\n  \"films\": [\n");
    for (k, ei) in CHAPTER_FILMS_GFCM2.iter().enumerate() {
        let exp = Experiment::chapter(*ei);
        let run = match exp.run() {
            Ok(r) => r,
            Err(e) => {
                eprintln!("fmu-reference: EI = {ei} gf cm2: {e}");
                return ExitCode::FAILURE;
            }
        };
        let s = &run.summary;
        let sv = &exp.servo;
        let theta: Vec<String> = run
            .samples
            .iter()
            .map(|x| format!("{:?}", x.theta))
            .collect();
        let tau: Vec<String> = run
            .samples
            .iter()
            .map(|x| format!("{:?}", x.tau_a))
            .collect();
        let _ = write!(
            json,
            concat!(
                "    {{\"ei_gfcm2\": {:?}, \"t_end\": {:?}, \"control_period\": {:?}, \"window_start\": {:?},\n",
                "     \"servo\": {{\"kp\": {:?}, \"kd\": {:?}, \"amplitude\": {:?}, \"frequency\": {:?}, \"center\": {:?}, \"tau_max\": {:?}}},\n",
                "     \"amplitude_max_deg\": {:?}, \"amplitude_min_deg\": {:?}, \"rms_tracking_error_deg\": {:?},\n",
                "     \"saturation_fraction\": {:?}, \"peak_contact_force\": {:?},\n",
                "     \"inertia_fluid_min\": {:?}, \"inertia_fluid_max\": {:?},\n",
                "     \"theta\": [{}],\n     \"tau_a\": [{}]}}{}\n"
            ),
            s.ei_gfcm2,
            exp.t_end,
            exp.control_period,
            exp.window_start,
            sv.kp,
            sv.kd,
            sv.amplitude,
            sv.frequency,
            sv.center,
            sv.tau_max,
            s.amplitude_max_deg,
            s.amplitude_min_deg,
            s.rms_tracking_error_deg,
            s.saturation_fraction,
            s.peak_contact_force,
            s.inertia_fluid_min,
            s.inertia_fluid_max,
            theta.join(", "),
            tau.join(", "),
            if k + 1 < CHAPTER_FILMS_GFCM2.len() { "," } else { "" }
        );
    }
    json += "  ]\n}\n";
    match std::env::args().nth(1) {
        Some(path) => {
            if let Err(e) = std::fs::write(&path, json) {
                eprintln!("fmu-reference: {path}: {e}");
                return ExitCode::FAILURE;
            }
            println!("fmu-reference: wrote {path}");
        }
        None => print!("{json}"),
    }
    ExitCode::SUCCESS
}
