//! A fixed amount of the hot work, for counting its instructions under valgrind's callgrind
//! (`scripts/instructions.sh`): `instructions evaluation|step M COUNT` does COUNT derivative
//! evaluations (warm-started, as within a step) or COUNT RK-Gill steps of 1 ms from the state
//! the criterion benchmarks use (t = 0.25 s of the chapter's experiment, the fin pressing the
//! film), at film refinement M; `instructions experiment M COUNT` runs the chapter's
//! experiment (servo at every 1 ms step) for COUNT steps. The difference between two counts,
//! divided by the difference in COUNT, is the cost of one, without the set-up.

use lamfin::model::{derivatives, Workspace};
use std::hint::black_box;
use std::process::ExitCode;

#[path = "../benches/common/mod.rs"]
mod common;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parsed = match args.as_slice() {
        [what, m, count] => m
            .parse::<usize>()
            .ok()
            .filter(|&m| m >= 1)
            .zip(count.parse::<usize>().ok())
            .map(|(m, count)| (what.as_str(), m, count)),
        _ => None,
    };
    let Some((what, m, count)) = parsed else {
        eprintln!("usage: instructions evaluation|step|experiment M COUNT");
        return ExitCode::FAILURE;
    };
    let (mut sim, tau) = common::in_contact(m);
    match what {
        "evaluation" => {
            let model = sim.model().clone();
            let y = sim.state().to_vec();
            let mut ws = Workspace::new(&model);
            let mut dy = vec![0.0; y.len()];
            for _ in 0..count {
                if let Err(e) = derivatives(&model, black_box(&y), tau, &mut ws, &mut dy) {
                    eprintln!("instructions: {e}");
                    return ExitCode::FAILURE;
                }
                black_box(&dy);
            }
        }
        "experiment" => {
            let exp = lamfin::experiment::Experiment {
                refine: m,
                t_end: count as f64 * 1e-3,
                ..lamfin::experiment::Experiment::default()
            };
            if let Err(e) = exp.run() {
                eprintln!("instructions: {e}");
                return ExitCode::FAILURE;
            }
        }
        "step" => {
            for _ in 0..count {
                if let Err(e) = sim.advance(black_box(1e-3)) {
                    eprintln!("instructions: {e}");
                    return ExitCode::FAILURE;
                }
            }
        }
        other => {
            eprintln!("instructions: {other:?}: evaluation, step or experiment");
            return ExitCode::FAILURE;
        }
    }
    ExitCode::SUCCESS
}
