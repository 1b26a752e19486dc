//! `lamfin`: runs the chapter's experiment on the laminated fin model and prints its figures.
//!
//! `lamfin run` (EI = 3.14 gf cm^2, 3 s, RK-Gill 1 ms, the body held in still water;
//! `--swim-speed` sets it swimming), `lamfin run --all-films` (the chapter's three films, one
//! row each), `lamfin params` (the defaults as JSON, keyed by the FMU's variable names: the
//! file is a dictionary of FMU start values).
//!
//! Every numeric flag takes a value that starts with a hyphen (`--t-end -1` reaches the check
//! and is refused by flag and value, instead of clap reading `-1` as an unknown flag). clap's
//! `allow_negative_numbers` would not do: it takes `-1` but not `-1e-3` or `-inf`; a flag
//! given as the value (`--t-end --csv`) is refused by the number parser, naming the flag.

use clap::{Parser, Subcommand};
use lamfin::experiment::{Experiment, Run, Summary, CHAPTER_FILMS_GFCM2};
use lamfin::model::params::param_info;
use lamfin::model::{Integrator, Params, Powers, GF_CM2, REAL_PARAMS};
use lamfin::text::{shortest, significant};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "lamfin",
    version,
    about = "Laminated fin robot: the chapter's experiment"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the chapter's experiment (PD servo on a 10 deg, 2 Hz sine) and print its figures.
    Run(Box<RunArgs>),
    /// Print the default parameters as JSON: the FMU's variable names and SI units, the
    /// integrator as the FMU's enumeration value (1 rk_gill, 2 rk4, 3 dopri5).
    Params {
        /// Instead, a table of every parameter: default, unit, the range it accepts, meaning.
        #[arg(long)]
        describe: bool,
    },
}

#[derive(clap::Args)]
struct RunArgs {
    /// Flexural rigidity of the film in gf cm^2 (overrides the parameter file's `EI`, in N m^2).
    #[arg(long, allow_hyphen_values = true, value_parser = number, conflicts_with = "all_films")]
    ei_gfcm2: Option<Number>,
    /// Duration [s] (the amplitude, tracking and saturation figures need more than 0.5 s).
    #[arg(long, default_value = "3", allow_hyphen_values = true, value_parser = number)]
    t_end: Number,
    /// Largest internal step [s] (overrides the parameter file's `dt_internal`); the 1 ms
    /// servo period is divided into whole steps of at most this.
    #[arg(long, allow_hyphen_values = true, value_parser = number)]
    dt: Option<Number>,
    /// Integrator: rk_gill, rk4 or dopri5 (overrides the parameter file's).
    #[arg(long)]
    integrator: Option<String>,
    /// Film refinement m: every 5 mm link split into m links (2*20m+1 joints).
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    refine: usize,
    /// Parameter file (JSON, as `lamfin params` prints; missing fields take the defaults).
    #[arg(long)]
    params: Option<PathBuf>,
    /// Write the time series as CSV (with --all-films, one file per film: NAME_<EI>.csv).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Run the chapter's three films (3.14, 31.4, 314 gf cm^2) and print one table (not with
    /// --ei-gfcm2; a parameter file's EI is not used).
    #[arg(long)]
    all_films: bool,
    /// Swimming speed U of the body [m/s]: it moves toward -y (the fin points to +y, pivot to
    /// tail), so the water streams past at (0, U) and the film's drag acts on its speed
    /// relative to the water. 0 holds the body in still water; negative backs it up.
    #[arg(long, default_value = "0", allow_hyphen_values = true, value_parser = finite)]
    swim_speed: f64,
    /// Added-mass factor k_A of the outer water's reactive force (overrides the parameter
    /// file's `k_A`): 0 leaves it out (the chapter's model), 1 is Lighthill's elongated-body
    /// theory on the plate from the pivot to the bag's apex.
    #[arg(long, allow_hyphen_values = true, value_parser = number)]
    k_a: Option<Number>,
}

/// A number given on the command line, with the text typed (for the error messages).
#[derive(Debug, Clone)]
struct Number {
    text: String,
    value: f64,
}

fn number(s: &str) -> Result<Number, String> {
    let value = s.trim().parse::<f64>().map_err(|e| e.to_string())?;
    Ok(Number {
        text: s.to_string(),
        value,
    })
}

/// A finite number (clap names the flag and the value it refuses).
fn finite(s: &str) -> Result<f64, String> {
    let value = number(s)?.value;
    if value.is_finite() {
        Ok(value)
    } else {
        Err("must be finite".into())
    }
}

fn main() -> ExitCode {
    match try_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lamfin: {e}");
            ExitCode::FAILURE
        }
    }
}

fn try_main() -> Result<(), String> {
    let cli = Cli::parse();
    match cli.command {
        Command::Params { describe: false } => {
            println!("{}", Params::default().to_json());
            Ok(())
        }
        Command::Params { describe: true } => {
            print!("{}", describe_params());
            Ok(())
        }
        Command::Run(args) => run(*args),
    }
}

/// The parameter table for a reader: name (the file's key), default, unit, range, meaning.
fn describe_params() -> String {
    let defaults = Params::default();
    let mut out = format!(
        "{:<20} {:>12} {:<10} {:<28} meaning\n",
        "name", "default", "unit", "range"
    );
    for info in REAL_PARAMS {
        out += &format!(
            "{:<20} {:>12} {:<10} {:<28} {}\n",
            info.key,
            significant((info.get)(&defaults), 7),
            info.unit,
            info.declared().interval(),
            info.meaning(),
        );
    }
    out += &format!(
        "{:<20} {:>12} {:<10} {:<28} integrator: {}\n",
        "integrator",
        defaults.integrator.value(),
        "",
        "1, 2 or 3",
        Integrator::expected()
    );
    out += "fin_length's upper end is the chapter's bag at theta_start = 90 deg (docs/model.md);\n\
            a run checks each range at the parameters it is given.\n";
    out
}

/// Refuses a flag's value outside the range of the parameter it sets, naming the flag and the
/// value as typed.
fn check_flag(flag: &str, n: &Number, param: &str) -> Result<(), String> {
    let info = param_info(param).expect("the flag's parameter is in the table");
    info.check_value(n.value)
        .map_err(|e| format!("{flag} {}: {}", n.text, e.reason))
}

fn check_flags(args: &RunArgs) -> Result<(), String> {
    let t = &args.t_end;
    if !t.value.is_finite() {
        return Err(format!("--t-end {}: must be finite", t.text));
    }
    if t.value <= 0.0 {
        return Err(format!("--t-end {}: must be positive", t.text));
    }
    if let Some(dt) = &args.dt {
        check_flag("--dt", dt, "dt")?;
    }
    if let Some(ei) = &args.ei_gfcm2 {
        // EI's check is its sign and finiteness: the same in gf cm^2 as in N m^2.
        check_flag("--ei-gfcm2", ei, "ei")?;
    }
    if let Some(k_a) = &args.k_a {
        check_flag("--k-a", k_a, "added_mass_factor")?;
    }
    if args.refine == 0 {
        return Err("--refine 0: must be at least 1".into());
    }
    Ok(())
}

fn base_params(args: &RunArgs) -> Result<Params, String> {
    let mut p = match &args.params {
        Some(path) => {
            let file = Params::load_with_notes(path).map_err(|e| e.to_string())?;
            for note in &file.notes {
                eprintln!("lamfin: warning: {}: {note}", path.display());
            }
            file.params
        }
        None => Params::default(),
    };
    if let Some(dt) = &args.dt {
        p.dt = dt.value;
    }
    if let Some(k_a) = &args.k_a {
        p.added_mass_factor = k_a.value;
    }
    if let Some(name) = &args.integrator {
        p.integrator = Integrator::from_name(name).ok_or_else(|| {
            format!(
                "--integrator {name}: unknown integrator (expected {})",
                Integrator::ALL.map(|i| i.name()).join(", ")
            )
        })?;
        if p.integrator.old_name() == Some(name.as_str()) {
            eprintln!(
                "lamfin: warning: --integrator {name} is deprecated: write --integrator {} (the FMU's name)",
                p.integrator.name()
            );
        }
    }
    Ok(p)
}

fn run(args: RunArgs) -> Result<(), String> {
    check_flags(&args)?;
    let base = base_params(&args)?;
    let films: Vec<Option<f64>> = if args.all_films {
        CHAPTER_FILMS_GFCM2.iter().map(|&e| Some(e)).collect()
    } else {
        vec![args.ei_gfcm2.as_ref().map(|n| n.value)]
    };
    let setup = Experiment {
        params: base.clone(),
        refine: args.refine,
        t_end: args.t_end.value,
        swim_speed: args.swim_speed,
        ..Experiment::default()
    };
    let mut rows = Vec::new();
    for ei in films {
        let mut exp = setup.clone();
        if let Some(ei) = ei {
            exp.params.ei = ei * GF_CM2;
        }
        exp.params.validate().map_err(|e| e.to_string())?;
        let start = Instant::now();
        let result = exp.run().map_err(|e| e.to_string())?;
        let wall = start.elapsed().as_secs_f64();
        if let Some(path) = &args.csv {
            let path = if args.all_films {
                suffixed(path, &format!("{}", result.summary.ei_gfcm2))
            } else {
                path.clone()
            };
            write_csv(&path, &result).map_err(|e| format!("{}: {e}", path.display()))?;
        }
        rows.push((result.summary, wall));
    }
    println!(
        "laminated fin, chapter's experiment: {}, {}, refine m = {} ({} joints)",
        duration_text(&setup),
        step_text(&setup),
        setup.refine,
        40 * setup.refine + 1
    );
    let window = rows
        .first()
        .map_or(setup.window_start, |r| r.0.window_start);
    if window < setup.window_start {
        println!(
            "window for amplitude, tracking, saturation and thrust: the whole run (it ends before \
             t = {} s, where the periodic motion starts: these figures include the start-up \
             transient); other figures: whole run",
            setup.window_start
        );
    } else {
        println!(
            "window for amplitude, tracking, saturation and thrust: t >= {window} s; other figures: whole run"
        );
    }
    println!("{}", settings_text(&base, args.all_films));
    print_table(&rows);
    print_thrust(&rows, setup.swim_speed, base.added_mass_factor);
    Ok(())
}

/// The parameters that differ from the chapter's, so that a saved table says what it ran
/// (with --all-films, EI is the table's first column and the file's is not used).
fn settings_text(p: &Params, all_films: bool) -> String {
    let mut changed = p.differences(&Params::default());
    let file_ei = changed.iter().position(|c| c.starts_with("EI ="));
    let mut note = String::new();
    if let (true, Some(k)) = (all_films, file_ei) {
        note = format!(
            " ({} from the parameter file is not used: the films are the chapter's)",
            changed.remove(k)
        );
    }
    if changed.is_empty() {
        format!("parameters: the chapter's (lamfin params){note}")
    } else {
        format!(
            "parameters: the chapter's (lamfin params) but {}{note}",
            changed.join(", ")
        )
    }
}

/// The duration run: t_end, or the whole number of servo periods it was rounded to.
fn duration_text(exp: &Experiment) -> String {
    let run = exp.control_steps() as f64 * exp.control_period;
    if (run - exp.t_end).abs() <= 1e-9 * exp.t_end {
        format!("{} s", exp.t_end)
    } else {
        format!(
            "{} s (t_end = {} s asked; rounded to whole {} s servo periods)",
            shortest(run),
            exp.t_end,
            exp.control_period
        )
    }
}

/// The integrator and the step actually taken, with the reason where it is not the `dt` asked
/// for: the servo period is divided into whole steps of at most dt.
fn step_text(exp: &Experiment) -> String {
    let (p, h, period) = (&exp.params, exp.internal_step(), exp.control_period);
    let same = (h - p.dt).abs() <= 1e-9 * p.dt;
    let name = p.integrator.name();
    match (p.integrator, same) {
        (Integrator::Dopri5, true) => format!("{name} adaptive, steps of at most dt = {h} s"),
        (Integrator::Dopri5, false) => format!(
            "{name} adaptive, steps of at most {h} s (dt = {} s asked; capped by the {period} s servo period)",
            p.dt
        ),
        (_, true) => format!("{name} dt = {h} s"),
        // One step per servo period, not the dt asked: dt is above the period.
        (_, false) if h >= period => format!(
            "{name} dt = {h} s (dt = {} s asked; capped by the {period} s servo period)",
            p.dt
        ),
        (_, false) => format!(
            "{name} dt = {h} s (dt = {} s asked; the {period} s servo period is divided into whole steps of at most dt)",
            p.dt
        ),
    }
}

fn suffixed(path: &Path, tag: &str) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("csv");
    path.with_file_name(format!("{stem}_{tag}.{ext}"))
}

fn print_table(rows: &[(Summary, f64)]) {
    println!(
        "{:>9} {:>9} {:>9} {:>9} {:>7} {:>10} {:>11} {:>11} {:>10} {:>8}",
        "EI", "max", "min", "RMS err", "sat", "peak f", "I_F min", "I_F max", "closure", "wall"
    );
    println!(
        "{:>9} {:>9} {:>9} {:>9} {:>7} {:>10} {:>11} {:>11} {:>10} {:>8}",
        "gf.cm2", "deg", "deg", "deg", "%", "N", "kg.m2", "kg.m2", "m", "s"
    );
    for (s, wall) in rows {
        println!(
            "{:>9} {:>9.3} {:>9.3} {:>9.4} {:>7.2} {:>10.4} {:>11.4e} {:>11.4e} {:>10.2e} {:>8.3}",
            shortest(s.ei_gfcm2),
            s.amplitude_max_deg,
            s.amplitude_min_deg,
            s.rms_tracking_error_deg,
            100.0 * s.saturation_fraction,
            s.peak_contact_force,
            s.inertia_fluid_min,
            s.inertia_fluid_max,
            s.closure_max,
            wall
        );
    }
    for line in [
        "max, min  fin angle from rest (theta - 90 deg), extremes over the window",
        "RMS err   tracking error over the window; sat: servo samples at the torque limit, same window",
        "peak f    largest contact force on one film joint; I_F: inertia of the enclosed fluid on the fin",
        "closure   largest film loop closure residual (these three over the whole run); wall: wall time",
    ] {
        println!("{line}");
    }
}

/// The thrust on the body over the figures' window, and the useful power when swimming; with
/// the reactive force (k_A > 0), its reactive part too.
fn print_thrust(rows: &[(Summary, f64)], swim_speed: f64, k_a: f64) {
    let (what, reactive) = if k_a == 0.0 {
        ("-F_hydro_y", false)
    } else {
        ("-F_hydro_y - F_reactive_y; reactive: -F_reactive_y", true)
    };
    let swimming = swim_speed != 0.0;
    let at = if swimming {
        format!("swimming at U = {} m/s", shortest(swim_speed))
    } else {
        "in still water (--swim-speed sets U)".to_string()
    };
    println!("thrust on the body ({what}), time mean over the window, {at}:");
    let mut head = vec![("EI", "gf.cm2"), ("thrust", "N")];
    if reactive {
        head.push(("reactive", "N"));
    }
    if swimming {
        head.push(("U thrust", "W"));
    }
    let line = |cells: Vec<String>| {
        let mut out = format!("{:>9}", cells[0]);
        for c in &cells[1..] {
            out += &format!(" {c:>11}");
        }
        println!("{out}");
    };
    line(head.iter().map(|h| h.0.to_string()).collect());
    line(head.iter().map(|h| h.1.to_string()).collect());
    for (s, _) in rows {
        let mut cells = vec![shortest(s.ei_gfcm2), format!("{:.4e}", s.mean_thrust)];
        if reactive {
            cells.push(format!("{:.4e}", s.mean_thrust_reactive));
        }
        if swimming {
            cells.push(format!("{:.4e}", swim_speed * s.mean_thrust));
        }
        line(cells);
    }
}

fn write_csv(path: &Path, run: &Run) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    let powers: Vec<String> = Powers::NAMES.iter().map(|n| format!("P_{n}")).collect();
    writeln!(
        w,
        "t,theta,omega,theta_d,tau_A,tau_p,I_F,{},thrust,thrust_reactive",
        powers.join(",")
    )?;
    for s in &run.samples {
        let mut line = [
            s.t,
            s.theta,
            s.omega,
            s.theta_d,
            s.tau_a,
            s.tau_p,
            s.inertia_fluid,
        ]
        .iter()
        .chain(s.powers.terms().iter())
        .chain([s.thrust, s.thrust_reactive].iter())
        .map(|&v| shortest(v))
        .collect::<Vec<_>>()
        .join(",");
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    w.flush()
}
