//! The chapter's experiment through the physics library directly, no FMU: for each of the
//! chapter's three films, the PD servo drives the plant at 1 ms for 3 s, and one table row of
//! the figures (as `lamfin run --all-films` prints them).
//!
//! ```sh
//! cargo run --release --example library                # 3 s
//! cargo run --release --example library -- --t-end 1
//! ```

use lamfin::experiment::{Experiment, CHAPTER_FILMS_GFCM2};
use std::error::Error;

fn main() -> Result<(), Box<dyn Error>> {
    let mut t_end = 3.0;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--t-end" => {
                let v = args.next().ok_or("--t-end needs a value")?;
                t_end = v
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite() && *x > 0.0)
                    .ok_or(format!("--t-end {v}: must be a positive number"))?;
            }
            other => {
                return Err(
                    format!("unknown argument {other:?}; usage: library [--t-end S]").into(),
                )
            }
        }
    }

    // The chapter's window starts at 0.5 s (the second cycle); a shorter run uses all of it.
    let window_start = if t_end > 0.5 { 0.5 } else { 0.0 };
    println!("library: the chapter's experiment for {t_end} s; amplitude, RMS error and saturation over t >= {window_start} s, the rest over the whole run");
    println!("| EI [gf cm²] | max [deg] | min [deg] | RMS error [deg] | saturated [%] | peak joint force [N] | I_F min [kg m²] | I_F max [kg m²] |");
    println!("|---|---|---|---|---|---|---|---|");
    for ei in CHAPTER_FILMS_GFCM2 {
        let mut exp = Experiment::chapter(ei);
        exp.t_end = t_end;
        exp.window_start = window_start;
        let s = exp.run()?.summary;
        println!(
            "| {ei} | {:+.6} | {:+.6} | {:.6} | {:.1} | {:.6} | {:.6e} | {:.6e} |",
            s.amplitude_max_deg,
            s.amplitude_min_deg,
            s.rms_tracking_error_deg,
            100.0 * s.saturation_fraction,
            s.peak_contact_force,
            s.inertia_fluid_min,
            s.inertia_fluid_max
        );
    }
    Ok(())
}
