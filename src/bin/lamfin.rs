//! `lamfin`: runs the chapter's experiment on the laminated fin model and prints its figures.
//!
//! `lamfin run` (EI = 3.14 gf cm^2, 3 s, RK-Gill 1 ms), `lamfin run --all-films` (the
//! chapter's three films, one row each), `lamfin params` (the defaults as JSON).

use clap::{Parser, Subcommand};
use lamfin::experiment::{Experiment, Run, Summary, CHAPTER_FILMS_GFCM2};
use lamfin::model::{Integrator, Params, Powers, GF_CM2};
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
    Run(RunArgs),
    /// Print the default parameters as JSON (SI units).
    Params,
}

#[derive(clap::Args)]
struct RunArgs {
    /// Flexural rigidity of the film in gf cm^2 (overrides the parameter file's `ei`).
    #[arg(long)]
    ei_gfcm2: Option<f64>,
    /// Duration [s].
    #[arg(long, default_value_t = 3.0)]
    t_end: f64,
    /// Largest internal step [s] (overrides the parameter file's `dt`).
    #[arg(long)]
    dt: Option<f64>,
    /// Integrator: rk-gill, rk4 or dopri5 (overrides the parameter file's).
    #[arg(long)]
    integrator: Option<String>,
    /// Film refinement m: every 5 mm link split into m links (2*20m+1 joints).
    #[arg(long, default_value_t = 1)]
    refine: usize,
    /// Parameter file (JSON, as `lamfin params` prints; missing fields take the defaults).
    #[arg(long)]
    params: Option<PathBuf>,
    /// Write the time series as CSV (with --all-films, one file per film: NAME_<EI>.csv).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Run the chapter's three films (3.14, 31.4, 314 gf cm^2) and print one table.
    #[arg(long)]
    all_films: bool,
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
        Command::Params => {
            println!("{}", Params::default().to_json());
            Ok(())
        }
        Command::Run(args) => run(args),
    }
}

fn base_params(args: &RunArgs) -> Result<Params, String> {
    let mut p = match &args.params {
        Some(path) => Params::load(path).map_err(|e| e.to_string())?,
        None => Params::default(),
    };
    if let Some(dt) = args.dt {
        p.dt = dt;
    }
    if let Some(name) = &args.integrator {
        p.integrator = Integrator::from_name(name).ok_or_else(|| {
            format!("unknown integrator `{name}` (expected rk-gill, rk4 or dopri5)")
        })?;
    }
    Ok(p)
}

fn run(args: RunArgs) -> Result<(), String> {
    if args.refine == 0 {
        return Err("--refine must be at least 1".into());
    }
    let base = base_params(&args)?;
    let films: Vec<Option<f64>> = if args.all_films {
        CHAPTER_FILMS_GFCM2.iter().map(|&e| Some(e)).collect()
    } else {
        vec![args.ei_gfcm2]
    };
    let mut rows = Vec::new();
    for ei in films {
        let mut params = base.clone();
        if let Some(ei) = ei {
            if !(ei.is_finite() && ei > 0.0) {
                return Err(format!("--ei-gfcm2 = {ei}: must be finite and positive"));
            }
            params.ei = ei * GF_CM2;
        }
        params.validate().map_err(|e| e.to_string())?;
        let exp = Experiment {
            params,
            refine: args.refine,
            t_end: args.t_end,
            ..Experiment::default()
        };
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
    let p = &base;
    println!(
        "laminated fin, chapter's experiment: {} s, {} dt = {} s, refine m = {} ({} joints)",
        args.t_end,
        p.integrator.name(),
        p.dt,
        args.refine,
        40 * args.refine + 1
    );
    println!(
        "window for amplitude, tracking and saturation: t >= {} s; other figures: whole run",
        Experiment::default().window_start
    );
    print_table(&rows);
    Ok(())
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
            s.ei_gfcm2,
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
}

fn write_csv(path: &Path, run: &Run) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    let powers: Vec<String> = Powers::NAMES.iter().map(|n| format!("P_{n}")).collect();
    writeln!(
        w,
        "t,theta,omega,theta_d,tau_A,tau_p,I_F,{}",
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
        .map(|v| v.to_string())
        .collect::<Vec<_>>()
        .join(",");
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    w.flush()
}
