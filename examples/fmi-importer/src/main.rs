//! The FMU as an importer sees it: `target/fmu/LaminatedFin.fmu` (FMI 2.0) or
//! `target/fmu/fmi3/LaminatedFin.fmu` (FMI 3.0) loaded through the `fmi` crate
//! (<https://crates.io/crates/fmi>), instantiated for Co-Simulation, driven by the chapter's PD
//! servo at 1 ms (the torque computed at each communication point and held over the step).
//!
//! ```sh
//! cargo run --release -p fmu-build                     # builds target/fmu/LaminatedFin.fmu
//! cargo run --release -p fmi-importer                  # EI = 31.4 gf cm², 1 s, FMI 2.0
//! cargo run --release -p fmi-importer -- --fmi 3       # the same through the FMI 3.0 FMU
//! cargo run --release -p fmi-importer -- --t-end 3 --ei-gfcm2 3.14 --fmu PATH.fmu
//! ```
//!
//! The FMI version is the FMU's own (the `fmiVersion` of its modelDescription.xml); `--fmi 2` or
//! `--fmi 3` asks for one (and, without `--fmu`, picks that version's default FMU). FMI 2.0 goes
//! through the crate's `fmi2` import, FMI 3.0 through its `fmi3` import: the same servo loop
//! and the same printed figures. `--exact` adds the figures as round-trip f64 and `x_joint`
//! (41 joints) at the end of the run, for comparing two runs bit for bit (tests/figures.rs).
//! fmi 0.8 (fmi-schema 0.8.0) refuses our FMI 3.0 modelDescription.xml: its `<Float64>` lacks
//! the standard `unit` and `displayUnit` attributes and parses strictly (`unknown field "unit"
//! in element "FmiFloat64"`); a copy of the FMU without them runs, and prints the FMI 2.0 figures.
//!
//! Nothing of the lamfin library is used here: the variables are found by name in the FMU's
//! modelDescription.xml and the servo is written out below, as in any importer's code. A crate
//! of its own because the fmi crate's bindgen needs libclang (see Cargo.toml); its test
//! (tests/figures.rs) checks the printed figures against the library's.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation as _, Common as _};
use fmi::fmi3::import::Fmi3Import;
use fmi::fmi3::{CoSimulation as _, Common as _, Fmi3Model as _, GetSet as _};
use fmi::schema::traits::FmiModelDescription as _;
use fmi::schema::MajorVersion;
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
/// The default FMUs, relative to the workspace root.
const FMU2: &str = "target/fmu/LaminatedFin.fmu";
const FMU3: &str = "target/fmu/fmi3/LaminatedFin.fmu";
/// The film's joints R1 ... L20: the entries of the array `x_joint`.
const JOINTS: usize = 41;

fn reference(t: f64) -> f64 {
    FRAC_PI_2 - AMPLITUDE * (2.0 * PI * FREQUENCY * t).sin()
}

struct Options {
    fmu: Option<String>,
    /// 2 or 3; `None`: the FMU's own version.
    fmi: Option<u8>,
    t_end: f64,
    ei_gfcm2: f64,
    dt: f64,
    exact: bool,
}

const USAGE: &str =
    "usage: fmi-importer [--fmu PATH] [--fmi 2|3] [--t-end S] [--ei-gfcm2 X] [--dt S] [--exact]";

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        fmu: None,
        fmi: None,
        t_end: 1.0,
        ei_gfcm2: 31.4,
        dt: 1e-3,
        exact: false,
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
            "--fmu" => o.fmu = Some(value("--fmu")?),
            "--fmi" => {
                o.fmi = Some(match value("--fmi")?.as_str() {
                    "2" | "2.0" => 2,
                    "3" | "3.0" => 3,
                    v => return Err(format!("--fmi {v}: 2 or 3")),
                })
            }
            "--t-end" => o.t_end = number("--t-end", value("--t-end")?)?,
            "--ei-gfcm2" => o.ei_gfcm2 = number("--ei-gfcm2", value("--ei-gfcm2")?)?,
            "--dt" => o.dt = number("--dt", value("--dt")?)?,
            "--exact" => o.exact = true,
            other => return Err(format!("unknown argument {other:?}; {USAGE}")),
        }
    }
    Ok(o)
}

/// What the servo loop needs of a Co-Simulation instance, FMI 2.0 or 3.0.
trait Plant {
    /// theta, omega and I_F at the current communication point.
    fn outputs(&mut self) -> Result<[f64; 3], Box<dyn Error>>;
    /// Holds tau_A = `tau` over the step from `t` to `t + dt`.
    fn step(&mut self, t: f64, dt: f64, tau: f64) -> Result<(), Box<dyn Error>>;
    /// The film joints' x at the current communication point.
    fn x_joint(&mut self) -> Result<Vec<f64>, Box<dyn Error>>;
    fn terminate(&mut self) -> Result<(), Box<dyn Error>>;
}

/// The value references the loop uses.
struct Refs {
    tau_a: u32,
    /// theta, omega, I_F
    outputs: [u32; 3],
}

struct Fmi2Plant {
    cs: fmi::fmi2::instance::InstanceCS,
    refs: Refs,
    /// The scalars x_joint[1] ... x_joint[41].
    x_joint: Vec<u32>,
}

impl Plant for Fmi2Plant {
    fn outputs(&mut self) -> Result<[f64; 3], Box<dyn Error>> {
        let mut y = [0.0; 3];
        self.cs.get_real(&self.refs.outputs, &mut y)?;
        Ok(y)
    }

    fn step(&mut self, t: f64, dt: f64, tau: f64) -> Result<(), Box<dyn Error>> {
        self.cs.set_real(&[self.refs.tau_a], &[tau])?;
        self.cs.do_step(t, dt, true)?;
        Ok(())
    }

    fn x_joint(&mut self) -> Result<Vec<f64>, Box<dyn Error>> {
        let mut x = vec![0.0; self.x_joint.len()];
        self.cs.get_real(&self.x_joint, &mut x)?;
        Ok(x)
    }

    fn terminate(&mut self) -> Result<(), Box<dyn Error>> {
        self.cs.terminate()?;
        Ok(())
    }
}

struct Fmi3Plant {
    cs: fmi::fmi3::instance::InstanceCS,
    refs: Refs,
    /// The array x_joint: one value reference, `x_joint_len` values.
    x_joint: u32,
    x_joint_len: usize,
}

impl Plant for Fmi3Plant {
    fn outputs(&mut self) -> Result<[f64; 3], Box<dyn Error>> {
        let mut y = [0.0; 3];
        self.cs.get_float64(&self.refs.outputs, &mut y)?;
        Ok(y)
    }

    fn step(&mut self, t: f64, dt: f64, tau: f64) -> Result<(), Box<dyn Error>> {
        self.cs.set_float64(&[self.refs.tau_a], &[tau])?;
        // Instantiated with eventModeUsed = false and earlyReturnAllowed = false: the FMU
        // neither asks for Event Mode nor returns early; it may still ask to terminate.
        let (mut event_needed, mut terminate, mut early_return) = (false, false, false);
        let mut last_time = t;
        self.cs.do_step(
            t,
            dt,
            true,
            &mut event_needed,
            &mut terminate,
            &mut early_return,
            &mut last_time,
        )?;
        if terminate || early_return {
            return Err(format!(
                "fmi3DoStep at t = {t}: terminateSimulation = {terminate}, earlyReturn = \
                 {early_return} (lastSuccessfulTime = {last_time})"
            )
            .into());
        }
        Ok(())
    }

    fn x_joint(&mut self) -> Result<Vec<f64>, Box<dyn Error>> {
        let mut x = vec![0.0; self.x_joint_len];
        self.cs.get_float64(&[self.x_joint], &mut x)?;
        Ok(x)
    }

    fn terminate(&mut self) -> Result<(), Box<dyn Error>> {
        self.cs.terminate()?;
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let o = parse_args()?;
    let fmu = o
        .fmu
        .clone()
        .unwrap_or_else(|| if o.fmi == Some(3) { FMU3 } else { FMU2 }.into());
    if !std::path::Path::new(&fmu).is_file() {
        return Err(
            format!("{fmu}: no such file (build it: cargo run --release -p fmu-build)").into(),
        );
    }
    let version = fmi::import::peek_descr_path(&fmu)
        .map_err(|e| format!("{fmu}: {e}"))?
        .major_version()
        .map_err(|e| format!("{fmu}: fmiVersion: {e}"))?;
    let fmi = match (version, o.fmi) {
        (MajorVersion::FMI2, None | Some(2)) => 2,
        (MajorVersion::FMI3, None | Some(3)) => 3,
        (v, Some(asked)) => return Err(format!("{fmu} is {v:?}, not FMI {asked}.0").into()),
        (v, None) => return Err(format!("{fmu}: {v:?} is neither FMI 2.0 nor 3.0").into()),
    };
    // The import (its temporary directory, the unpacked shared library) outlives the instance.
    let (_import2, _import3);
    let mut plant: Box<dyn Plant> = if fmi == 2 {
        let import: Fmi2Import = fmi::import::from_path(&fmu)
            .map_err(|e| format!("{fmu}: the fmi crate's FMI 2.0 import: {e}"))?;
        let md = import.model_description();
        let vr = |name: &str| -> Result<u32, String> {
            md.model_variable_by_name(name)
                .map(|v| v.value_reference)
                .map_err(|e| format!("{name}: {e}"))
        };
        let ei = vr("EI")?;
        let refs = Refs {
            tau_a: vr("tau_A")?,
            outputs: [vr("theta")?, vr("omega")?, vr("I_F")?],
        };
        let x_joint = (1..=JOINTS)
            .map(|i| vr(&format!("x_joint[{i}]")))
            .collect::<Result<_, _>>()?;
        println!(
            "fmi-importer: {fmu} ({}, FMI {}, {} variables), Co-Simulation through the fmi crate",
            md.model_name,
            md.fmi_version,
            md.num_variables()
        );
        let mut cs = import.instantiate_cs("fin", false, true)?;
        cs.setup_experiment(None, 0.0, Some(o.t_end))?;
        cs.enter_initialization_mode()?;
        cs.set_real(&[ei], &[o.ei_gfcm2 * GF_CM2])?;
        cs.exit_initialization_mode()?;
        _import2 = import;
        Box::new(Fmi2Plant { cs, refs, x_joint })
    } else {
        let import: Fmi3Import = fmi::import::from_path(&fmu)
            .map_err(|e| format!("{fmu}: the fmi crate's FMI 3.0 import: {e}"))?;
        let md = import.model_description();
        let vr = |name: &str| -> Result<u32, String> {
            md.model_variables
                .find_by_name(name)
                .map(|v| v.value_reference())
                .ok_or(format!("{name}: no such variable in {fmu}"))
        };
        let ei = vr("EI")?;
        let refs = Refs {
            tau_a: vr("tau_A")?,
            outputs: [vr("theta")?, vr("omega")?, vr("I_F")?],
        };
        let x_joint = vr("x_joint")?;
        println!(
            "fmi-importer: {fmu} ({}, FMI {}, {} variables), Co-Simulation through the fmi crate",
            md.model_name,
            md.fmi_version,
            md.model_variables.len()
        );
        // Co-Simulation without Event Mode (the FMU's hasEventMode is false), no early return,
        // no intermediate update.
        let mut cs = import.instantiate_cs("fin", false, true, false, false, &[])?;
        // The array's size as the crate reads it from <Dimension start="41"/>.
        let x_joint_len = cs.get_variable_dimensions(md, &[x_joint]);
        if x_joint_len != JOINTS {
            return Err(format!("x_joint has {x_joint_len} entries, not {JOINTS}").into());
        }
        cs.enter_initialization_mode(None, 0.0, Some(o.t_end))?;
        cs.set_float64(&[ei], &[o.ei_gfcm2 * GF_CM2])?;
        cs.exit_initialization_mode()?;
        _import3 = import;
        Box::new(Fmi3Plant {
            cs,
            refs,
            x_joint,
            x_joint_len,
        })
    };

    // The servo at every communication point t_k = k dt; the FMU holds tau_A over the step.
    let steps = (o.t_end / o.dt).round().max(1.0) as usize;
    let window_start = if o.t_end > 0.5 { 0.5 } else { 0.0 };
    let (mut max, mut min) = (f64::NEG_INFINITY, f64::INFINITY);
    let (mut sq_err, mut n_win, mut n_sat) = (0.0, 0usize, 0usize);
    let (mut peak_torque, mut i_f_max) = (0.0f64, 0.0f64);
    for k in 0..=steps {
        let t = k as f64 * o.dt;
        let y = plant.outputs()?;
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
            plant.step(t, o.dt, tau)?;
        }
    }
    let end = o.exact.then(|| plant.x_joint()).transpose()?;
    plant.terminate()?;

    let amplitude_max_deg = (max - FRAC_PI_2).to_degrees();
    let amplitude_min_deg = (min - FRAC_PI_2).to_degrees();
    let rms_error_deg = (sq_err / n_win.max(1) as f64).sqrt().to_degrees();
    let saturated = 100.0 * n_sat as f64 / n_win.max(1) as f64;
    println!(
        "  EI = {} gf cm², the chapter's PD servo (K_P = {KP}, K_D = {KD}, ±10° at {FREQUENCY} Hz) every {} s for {} s",
        o.ei_gfcm2, o.dt, o.t_end
    );
    println!("  figures over t >= {window_start} s (theta - pi/2):");
    println!("amplitude_max_deg = {amplitude_max_deg:+.6}");
    println!("amplitude_min_deg = {amplitude_min_deg:+.6}");
    println!("rms_error_deg     = {rms_error_deg:.6}");
    println!("saturated         = {saturated:.1} %");
    println!("  over the whole run:");
    println!("peak_torque_Nm    = {peak_torque:.6}");
    println!("I_F_max_kgm2      = {i_f_max:.6e}");
    if let Some(x_joint) = end {
        // `{:?}` of an f64 is its shortest round-trip form: equal text, equal bits.
        println!(
            "  exact (f64 round-trip), and x_joint [m] of R1 ... L20 at t = {} s:",
            o.t_end
        );
        println!("exact amplitude_max_deg = {amplitude_max_deg:?}");
        println!("exact amplitude_min_deg = {amplitude_min_deg:?}");
        println!("exact rms_error_deg = {rms_error_deg:?}");
        println!("exact saturated = {saturated:?}");
        println!("exact peak_torque_Nm = {peak_torque:?}");
        println!("exact I_F_max_kgm2 = {i_f_max:?}");
        let x: Vec<String> = x_joint.iter().map(|x| format!("{x:?}")).collect();
        println!("exact x_joint_m = {}", x.join(" "));
    }
    Ok(())
}
