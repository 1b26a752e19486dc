//! The FMU as an importer sees it: `target/fmu/LaminatedFin.fmu` loaded through the `fmi` crate
//! (<https://crates.io/crates/fmi>), instantiated for Co-Simulation, driven by the chapter's PD
//! servo at 1 ms (the torque computed at each communication point and held over the step).
//!
//! ```sh
//! cargo run --release -p fmu-build                     # builds target/fmu/LaminatedFin.fmu
//! cargo run --release -p fmi-importer                  # EI = 31.4 gf cm², 1 s
//! cargo run --release -p fmi-importer -- --t-end 3 --ei-gfcm2 3.14 --fmu PATH.fmu
//! ```
//!
//! Nothing of the lamfin library is used here: the variables are found by name in the FMU's
//! modelDescription.xml and the servo is written out below, as in any importer's code. A crate
//! of its own because the fmi crate's bindgen needs libclang (see Cargo.toml); its test
//! (tests/figures.rs) checks the printed figures against the library's.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use std::error::Error;
use std::f64::consts::{FRAC_PI_2, PI};

/// The chapter's servo: K_P [N m/rad], K_D [N m s/rad], reference amplitude [rad] and
/// frequency [Hz] about theta = pi/2, torque limit [N m].
const KP: f64 = 30.0;
const KD: f64 = 0.1;
const AMPLITUDE: f64 = PI / 18.0;
const FREQUENCY: f64 = 2.0;
const TAU_MAX: f64 = 0.0588;
/// 1 gf cm² in N m² (the FMU's `EI` is in N m²).
const GF_CM2: f64 = 9.80665e-7;

fn reference(t: f64) -> f64 {
    FRAC_PI_2 - AMPLITUDE * (2.0 * PI * FREQUENCY * t).sin()
}

struct Options {
    fmu: String,
    t_end: f64,
    ei_gfcm2: f64,
    dt: f64,
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        fmu: "target/fmu/LaminatedFin.fmu".into(),
        t_end: 1.0,
        ei_gfcm2: 31.4,
        dt: 1e-3,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |name: &str| args.next().ok_or(format!("{name} needs a value"));
        let number = |name: &str, v: String| {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite() && *x > 0.0)
                .ok_or(format!("{name} {v}: must be a positive number"))
        };
        match a.as_str() {
            "--fmu" => o.fmu = value("--fmu")?,
            "--t-end" => o.t_end = number("--t-end", value("--t-end")?)?,
            "--ei-gfcm2" => o.ei_gfcm2 = number("--ei-gfcm2", value("--ei-gfcm2")?)?,
            "--dt" => o.dt = number("--dt", value("--dt")?)?,
            other => {
                return Err(format!(
                    "unknown argument {other:?}; usage: fmi-importer [--fmu PATH] [--t-end S] [--ei-gfcm2 X] [--dt S]"
                ))
            }
        }
    }
    Ok(o)
}

fn main() -> Result<(), Box<dyn Error>> {
    let o = parse_args()?;
    let import: Fmi2Import = fmi::import::from_path(&o.fmu).map_err(|e| {
        format!(
            "{}: {e} (build it: cargo run --release -p fmu-build)",
            o.fmu
        )
    })?;
    let md = import.model_description();
    let vr = |name: &str| -> Result<u32, String> {
        md.model_variable_by_name(name)
            .map(|v| v.value_reference)
            .map_err(|e| format!("{name}: {e}"))
    };
    let (ei, tau_a, theta, omega, i_f) = (
        vr("EI")?,
        vr("tau_A")?,
        vr("theta")?,
        vr("omega")?,
        vr("I_F")?,
    );
    println!(
        "fmi-importer: {} ({}, FMI {}, {} variables), Co-Simulation through the fmi crate",
        o.fmu,
        md.model_name,
        md.fmi_version,
        md.num_variables()
    );

    let mut cs = import.instantiate_cs("fin", false, true)?;
    cs.setup_experiment(None, 0.0, Some(o.t_end))?;
    cs.enter_initialization_mode()?;
    cs.set_real(&[ei], &[o.ei_gfcm2 * GF_CM2])?;
    cs.exit_initialization_mode()?;

    // The servo at every communication point t_k = k dt; the FMU holds tau_A over the step.
    let steps = (o.t_end / o.dt).round().max(1.0) as usize;
    let window_start = if o.t_end > 0.5 { 0.5 } else { 0.0 };
    let (mut max, mut min) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut sq_err, mut n_win, mut n_sat) = (0.0, 0usize, 0usize);
    let (mut peak_torque, mut i_f_max) = (0.0f64, 0.0f64);
    let mut y = [0.0; 3];
    for k in 0..=steps {
        let t = k as f64 * o.dt;
        cs.get_real(&[theta, omega, i_f], &mut y)?;
        let pd = KP * (reference(t) - y[0]) - KD * y[1];
        let tau = pd.clamp(-TAU_MAX, TAU_MAX);
        peak_torque = peak_torque.max(tau.abs());
        i_f_max = i_f_max.max(y[2]);
        if t >= window_start - 1e-12 {
            max = max.max(y[0]);
            min = min.min(y[0]);
            sq_err += (reference(t) - y[0]).powi(2);
            n_win += 1;
            n_sat += usize::from(pd.abs() >= TAU_MAX);
        }
        if k < steps {
            cs.set_real(&[tau_a], &[tau])?;
            cs.do_step(t, o.dt, true)?;
        }
    }
    cs.terminate()?;

    println!(
        "  EI = {} gf cm², the chapter's PD servo (K_P = {KP}, K_D = {KD}, ±10° at {FREQUENCY} Hz) every {} s for {} s",
        o.ei_gfcm2, o.dt, o.t_end
    );
    println!("  figures over t >= {window_start} s (theta - pi/2):");
    println!("amplitude_max_deg = {:+.6}", (max - FRAC_PI_2).to_degrees());
    println!("amplitude_min_deg = {:+.6}", (min - FRAC_PI_2).to_degrees());
    println!(
        "rms_error_deg     = {:.6}",
        (sq_err / n_win.max(1) as f64).sqrt().to_degrees()
    );
    println!(
        "saturated         = {:.1} %",
        100.0 * n_sat as f64 / n_win.max(1) as f64
    );
    println!("  over the whole run:");
    println!("peak_torque_Nm    = {peak_torque:.6}");
    println!("I_F_max_kgm2      = {i_f_max:.6e}");
    Ok(())
}
