//! Reference results in the FMI Cross-Check layout, written next to the FMU:
//! `<Model>_in.csv` (the inputs over time: tau_A, and swim_speed 0), `<Model>_ref.csv` (time
//! and outputs) and `<Model>_ref.opt` (start, stop, step, relative tolerance), so that another
//! importer can check itself against ours.
//!
//! The reference is the physics library's [`Simulator`] with the FMU's default parameters, run
//! the way the FMU runs in Co-Simulation at a 1 ms communication step: at each communication
//! point t_k the input is set (the right-hand value at the step of the signal) and held over the
//! step. The outputs recorded (theta, omega, tau_p, I_F) depend on the state only, so a master
//! that reads them after `fmi2DoStep`, before setting the next input, sees the same values.

use lamfin::integrate::Simulator;
use lamfin::model::Params;
use std::f64::consts::PI;
use std::fmt::Write;

/// StartTime [s].
pub const START_TIME: f64 = 0.0;
/// StopTime [s].
pub const STOP_TIME: f64 = 2.0;
/// StepSize: the communication step of the reference and the spacing of both CSV files [s].
pub const STEP_SIZE: f64 = 1e-3;
/// RelTol: every output within RelTol times its peak-to-peak range of the reference, at every
/// sample (the tests in tests/python/test_fmu_crosscheck.py use the same norm).
pub const REL_TOL: f64 = 1e-4;
/// Where the input steps [s].
pub const STEP_TIME: f64 = 1.0;
/// The step's height [N m].
pub const STEP_TORQUE: f64 = 0.003;
/// The outputs in `_ref.csv`, named as in modelDescription.xml.
pub const OUTPUTS: [&str; 4] = ["theta", "omega", "tau_p", "I_F"];

/// The input torque tau_A [N m]: a 2 Hz cosine of 0.04 N m (a cosine, so the fin swings about
/// its rest angle instead of drifting), plus a step of 0.003 N m at 1 s (the swing, about -12 to
/// +18 degrees from rest before it, reaches +30 degrees after it). `after` selects the
/// right-hand value at the step.
pub fn input(t: f64, after: bool) -> f64 {
    let step = if t > STEP_TIME || (after && t >= STEP_TIME) {
        STEP_TORQUE
    } else {
        0.0
    };
    0.04 * (2.0 * PI * 2.0 * t).cos() + step
}

/// The three files' contents.
pub struct Files {
    /// `_in.csv`.
    pub input_csv: String,
    /// `_ref.csv`.
    pub ref_csv: String,
    /// `_ref.opt`.
    pub ref_opt: String,
}

/// Runs the reference for film refinement `refine`.
pub fn reference(refine: usize) -> Result<Files, String> {
    let steps = ((STOP_TIME - START_TIME) / STEP_SIZE).round() as usize;
    let time = |k: usize| START_TIME + k as f64 * STEP_SIZE;

    // Every input has a column: the body is held in still water (swim_speed 0).
    let mut input_csv = String::from("\"time\",\"tau_A\",\"swim_speed\"\n");
    for k in 0..=steps {
        let t = time(k);
        let (before, after) = (input(t, false), input(t, true));
        if before != after {
            let _ = writeln!(input_csv, "{t:?},{before:?},0");
        }
        let _ = writeln!(input_csv, "{t:?},{after:?},0");
    }

    let mut sim = Simulator::new(Params::default(), refine).map_err(|e| e.to_string())?;
    let mut ref_csv = String::from("\"time\"");
    for name in OUTPUTS {
        let _ = write!(ref_csv, ",\"{name}\"");
    }
    ref_csv.push('\n');
    for k in 0..=steps {
        let t = time(k);
        sim.set_time(t);
        sim.set_input(input(t, true));
        let ws = sim
            .evaluate()
            .map_err(|e| format!("cross-check reference at t = {t}: {e}"))?;
        let (tau_p, i_f) = (ws.fin.tau_p, ws.fin.inertia_fluid);
        let (theta, omega) = (sim.state()[0], sim.state()[1]);
        let _ = writeln!(ref_csv, "{t:?},{theta:?},{omega:?},{tau_p:?},{i_f:?}");
        if k < steps {
            sim.advance(STEP_SIZE)
                .map_err(|e| format!("cross-check reference at t = {t}: {e}"))?;
        }
    }

    let ref_opt = format!(
        "StartTime, {START_TIME:?}\nStopTime, {STOP_TIME:?}\nStepSize, {STEP_SIZE:?}\nRelTol, {REL_TOL:?}\n"
    );
    Ok(Files {
        input_csv,
        ref_csv,
        ref_opt,
    })
}
