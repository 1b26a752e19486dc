//! `lamfin-swim`: the swimming robot's co-simulation master, compiled. It runs the servo, fin
//! and hull FMUs of an SSP 1.0 file exactly as the Python master (`lamfin_sweep.swim`) does,
//! and prints the figures, the cycle means and what it ran as one JSON object on stdout.
//!
//! ```text
//! lamfin-swim SSP [--t-end S] [--step S] [--tolerance X] [--set component.parameter=VALUE]...
//!                 [--run-to-end] [--series FILE.csv]
//! ```
//!
//! Errors go to stderr as `lamfin-swim: error: <message>`. Exit status: 0 on success, 2 for
//! bad usage or an unreadable or refused `.ssp` (a parameter it cannot take, too short a
//! horizon), 1 for a run that failed (an FMU refused a call, non-finite outputs).
#![deny(unsafe_code)]

mod fmi2;
mod fmi3;
mod master;
mod plan;
mod ssp;
mod unpack;

use clap::Parser;
use master::{Failure, Options, Run};
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;
use ssp::Parameter;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The command line.
#[derive(Parser, Debug)]
#[command(
    name = "lamfin-swim",
    version,
    about = "Swim the robot of an SSP (servo + laminated fin + hull FMUs) from rest to steady swimming, \
             as lamfin_sweep.swim does, and print the figures of the last stroke cycle as JSON"
)]
struct Cli {
    /// The .ssp (SystemStructure.ssd, its parameter set and the three FMUs)
    ssp: PathBuf,
    /// Horizon [s] (default: the .ssd's DefaultExperiment stopTime)
    #[arg(long, value_name = "S")]
    t_end: Option<f64>,
    /// Communication step [s] (default: the .ssd's master annotation stepSize)
    #[arg(long, value_name = "S")]
    step: Option<f64>,
    /// Steadiness tolerance: relative change of the cycle-mean speed (default: the .ssd's)
    #[arg(long, value_name = "X")]
    tolerance: Option<f64>,
    /// A parameter value over the parameter set's (repeatable)
    #[arg(long = "set", value_name = "COMPONENT.PARAMETER=VALUE", value_parser = parse_set)]
    set: Vec<Parameter>,
    /// Run to the horizon even once steady
    #[arg(long)]
    run_to_end: bool,
    /// Write the sampled series as CSV: t, then the recorded columns
    #[arg(long, value_name = "FILE.csv")]
    series: Option<PathBuf>,
}

fn parse_set(text: &str) -> Result<Parameter, String> {
    let (name, value) = text
        .split_once('=')
        .ok_or("expected component.parameter=VALUE")?;
    let (component, parameter) = name
        .split_once('.')
        .filter(|(c, p)| !c.is_empty() && !p.is_empty())
        .ok_or("expected component.parameter=VALUE")?;
    let value = value
        .trim()
        .parse::<f64>()
        .map_err(|_| format!("{value:?} is not a number"))?;
    Ok(Parameter {
        component: component.to_string(),
        parameter: parameter.to_string(),
        value,
    })
}

/// `{name: value}` in the order given.
struct Ordered<'a>(&'a [(String, f64)]);

impl Serialize for Ordered<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

#[derive(Serialize)]
struct FiguresOut {
    steady_speed: f64,
    mean_thrust: f64,
    mean_power: f64,
    efficiency: f64,
    cost_of_transport: f64,
    strouhal: f64,
    t_steady: f64,
    steady: f64,
}

#[derive(Serialize)]
struct CyclesOut<'a> {
    t_end: &'a [f64],
    #[serde(rename = "U")]
    u: &'a [f64],
    thrust: &'a [f64],
    #[serde(rename = "P_actuator")]
    p_actuator: &'a [f64],
    #[serde(rename = "P_thrust")]
    p_thrust: &'a [f64],
    tail_excursion: &'a [f64],
    #[serde(skip_serializing_if = "Option::is_none")]
    drag: Option<&'a [f64]>,
}

/// The JSON result (NaN written as null).
#[derive(Serialize)]
struct Output<'a> {
    figures: FiguresOut,
    steady: bool,
    t_steady: f64,
    frequency: f64,
    step: f64,
    bounds: &'a [usize],
    cycles: CyclesOut<'a>,
    hull: Ordered<'a>,
    plan: &'a [String],
    columns: &'a [String],
    samples: usize,
}

fn output(run: &Run) -> Output<'_> {
    let f = &run.figures;
    let c = &run.cycles;
    Output {
        figures: FiguresOut {
            steady_speed: f.steady_speed,
            mean_thrust: f.mean_thrust,
            mean_power: f.mean_power,
            efficiency: f.efficiency,
            cost_of_transport: f.cost_of_transport,
            strouhal: f.strouhal,
            t_steady: f.t_steady,
            steady: f.steady,
        },
        steady: run.steady,
        t_steady: run.t_steady,
        frequency: run.frequency,
        step: run.step,
        bounds: &run.bounds,
        cycles: CyclesOut {
            t_end: &c.t_end,
            u: &c.u,
            thrust: &c.thrust,
            p_actuator: &c.p_actuator,
            p_thrust: &c.p_thrust,
            tail_excursion: &c.tail_excursion,
            drag: c.drag.as_deref(),
        },
        hull: Ordered(&run.hull),
        plan: &run.plan,
        columns: &run.columns,
        samples: run.samples,
    }
}

/// The series as CSV: `t,` and the columns, one row per sample, shortest round-trip numbers.
fn write_series(run: &Run, file: std::fs::File, path: &Path) -> Result<(), Failure> {
    let failed = |e: std::io::Error| Failure::Run(format!("{}: {e}", path.display()));
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "t,{}", run.columns.join(",")).map_err(failed)?;
    for k in 0..run.samples {
        write!(w, "{:?}", k as f64 * run.step).map_err(failed)?;
        for c in 0..run.columns.len() {
            write!(w, ",{:?}", run.at(k, c)).map_err(failed)?;
        }
        writeln!(w).map_err(failed)?;
    }
    w.flush().map_err(failed)
}

fn swim(cli: Cli) -> Result<(), Failure> {
    for (i, p) in cli.set.iter().enumerate() {
        if cli.set[..i]
            .iter()
            .any(|q| q.component == p.component && q.parameter == p.parameter)
        {
            return Err(Failure::Refused(format!(
                "--set {}.{} is given twice",
                p.component, p.parameter
            )));
        }
    }
    // The series file is opened before the run, so that an unwritable one is bad usage.
    let series = match &cli.series {
        Some(path) => Some(
            std::fs::File::create(path)
                .map(|f| (f, path.clone()))
                .map_err(|e| Failure::Refused(format!("--series {}: {e}", path.display())))?,
        ),
        None => None,
    };
    let result = (|| {
        let system = master::load(&cli.ssp).map_err(Failure::Refused)?;
        let options = Options {
            t_end: cli.t_end,
            step: cli.step,
            tolerance: cli.tolerance,
            set: cli.set,
            run_to_end: cli.run_to_end,
        };
        master::run(&system, &options)
    })();
    let run = match (result, &series) {
        (Ok(run), _) => run,
        (Err(e), Some((_, path))) => {
            let _ = std::fs::remove_file(path);
            return Err(e);
        }
        (Err(e), None) => return Err(e),
    };
    if let Some((file, path)) = series {
        write_series(&run, file, &path)?;
    }
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    serde_json::to_writer(&mut out, &output(&run))
        .map_err(|e| Failure::Run(format!("stdout: {e}")))?;
    writeln!(out)
        .and_then(|()| out.flush())
        .map_err(|e| Failure::Run(format!("stdout: {e}")))
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                print!("{e}");
                return ExitCode::SUCCESS;
            }
            let text = e.to_string();
            let text = text.strip_prefix("error: ").unwrap_or(&text).trim_end();
            eprintln!("lamfin-swim: error: {text}");
            return ExitCode::from(2);
        }
    };
    std::panic::set_hook(Box::new(|info| {
        eprintln!("lamfin-swim: error: internal error: {info}");
    }));
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| swim(cli))) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(failure)) => {
            eprintln!("lamfin-swim: error: {}", failure.message());
            ExitCode::from(match failure {
                Failure::Refused(_) => 2,
                Failure::Run(_) => 1,
            })
        }
        Err(_) => ExitCode::from(1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_set() {
        assert_eq!(
            parse_set("fin.EI=3.1e-5").unwrap(),
            Parameter {
                component: "fin".into(),
                parameter: "EI".into(),
                value: 3.1e-5
            }
        );
        assert_eq!(parse_set("hull.U_start=-0.1").unwrap().value, -0.1);
        assert_eq!(parse_set("a.b.c=1").unwrap().parameter, "b.c");
        assert!(parse_set("EI=1").is_err());
        assert!(parse_set("fin.EI").is_err());
        assert!(parse_set(".x=1").is_err());
        assert_eq!(parse_set("fin.EI=x").unwrap_err(), "\"x\" is not a number");
    }

    #[test]
    fn nan_is_null_and_the_hull_keeps_its_order() {
        let hull = vec![("M".to_string(), 0.4), ("C_hull".to_string(), f64::NAN)];
        let text = serde_json::to_string(&Ordered(&hull)).unwrap();
        assert_eq!(text, r#"{"M":0.4,"C_hull":null}"#);
    }
}
