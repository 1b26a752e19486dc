//! Benchmarks of the physics for film refinements m = 1, 2, 4, 8, 16 (41 to 641 joints):
//! one derivative evaluation at a state in contact, one RK-Gill step, and 10 s of the
//! chapter's experiment (RK-Gill 1 ms, servo at 1 ms). `scripts/bench.py` prints the table.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use lamfin::experiment::Experiment;
use lamfin::model::{derivatives, Workspace};
use std::hint::black_box;

mod common;
use common::in_contact;
use std::time::Duration;

const REFINEMENTS: [usize; 5] = [1, 2, 4, 8, 16];

fn evaluation(c: &mut Criterion) {
    let mut g = c.benchmark_group("evaluation");
    for m in REFINEMENTS {
        let (sim, tau) = in_contact(m);
        let model = sim.model().clone();
        let y = sim.state().to_vec();
        let mut ws = Workspace::new(&model);
        let mut dy = vec![0.0; y.len()];
        derivatives(&model, &y, tau, &mut ws, &mut dy).unwrap();
        g.bench_with_input(BenchmarkId::from_parameter(m), &m, |b, _| {
            b.iter(|| {
                // Warm-started from the previous (identical) solve, as within a step.
                derivatives(&model, black_box(&y), tau, &mut ws, &mut dy).unwrap();
                black_box(&dy);
            })
        });
    }
    g.finish();
}

fn rk_gill_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("rk_gill_step");
    for m in REFINEMENTS {
        let (sim, _) = in_contact(m);
        g.bench_with_input(BenchmarkId::from_parameter(m), &m, |b, _| {
            b.iter_batched_ref(
                || sim.clone(),
                |s| s.advance(black_box(1e-3)).unwrap(),
                criterion::BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

fn experiment_10s(c: &mut Criterion) {
    let mut g = c.benchmark_group("experiment_10s");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(20));
    for m in REFINEMENTS {
        let exp = Experiment {
            refine: m,
            t_end: 10.0,
            ..Experiment::default()
        };
        g.bench_with_input(BenchmarkId::from_parameter(m), &m, |b, _| {
            b.iter(|| black_box(exp.run().unwrap().summary))
        });
    }
    g.finish();
}

criterion_group!(benches, evaluation, rk_gill_step, experiment_10s);
criterion_main!(benches);
