//! The floor under the chapter's experiment: what one derivative evaluation must compute, in
//! flops and bytes, and the least time this core can compute it in, next to the measured time.
//!
//! `floor [M [T]]` (film refinement M, default 1) runs T seconds (default 10) of the chapter's
//! experiment (RK-Gill 1 ms, servo at every step) and prints three tables:
//!
//! 1. the passes of one evaluation over the film's joints, links and rows, with their flops
//!    (counted from the code, per joint, link and row) at the least work an evaluation needs
//!    (one Newton factorisation, one four-column KKT solve, one convergence check) and at the
//!    pass counts measured along the run;
//! 2. this core's rates, measured here: packed (SSE2, the FMU's instruction set) add and
//!    multiply throughput, the latency of a dependent add, multiply and divide, and one `tan`;
//! 3. the floor of one evaluation, the larger of the throughput bound (flops at the packed
//!    peak, plus the `tan` calls) and the latency bound (the serial recursions along the
//!    longer chain, its two chains overlapped), scaled to the run's evaluations, against the
//!    run's wall time (median of 5). Beside it, an estimate that does not let a recursion
//!    overlap the passes that wait on it: each pass at the larger of its own two bounds, the
//!    passes one after another (a core overlaps neighbouring passes only within its reorder
//!    window, so this is an estimate, not a bound).
//!
//! The floor is optimistic by construction: it takes every flop at the packed peak and
//! nothing else (loads, stores, branches) as free. `scripts/bench.sh` prints it after
//! criterion's medians and the instruction counts.

use lamfin::experiment::Experiment;
use lamfin::integrate::Simulator;
use lamfin::model::Params;
use lamfin::servo::Servo;
use std::hint::black_box;
use std::time::Instant;

/// One pass of an evaluation: flops per joint, link, row and touching joint, plus a constant;
/// and the dependent operations it chains.
struct Pass {
    name: &'static str,
    joint: f64,
    link: f64,
    row: f64,
    contact: f64,
    fixed: f64,
    serial: Serial,
}

/// A pass's serial recursion: the adds, multiplies and divides on its dependency path at each
/// joint of the longer chain (the two chains run side by side), and the adds of a sum over
/// all the joints taken in order.
#[derive(Clone, Copy)]
struct Serial {
    add: f64,
    mul: f64,
    div: f64,
    sum: f64,
}

/// No recursion: every joint's (link's, row's) work is independent of the others'.
const PARALLEL: Serial = serial(0.0, 0.0, 0.0, 0.0);

const fn serial(add: f64, mul: f64, div: f64, sum: f64) -> Serial {
    Serial { add, mul, div, sum }
}

/// The passes of `derivatives` (src/model/dynamics.rs and the stages it calls), the flops of
/// each counted from the code: an addition, multiplication or division is one. Columns:
/// flops per joint, link, row, touching joint, and a constant; the serial recursion.
#[rustfmt::skip]
const ALWAYS: &[Pass] = &[
    // film.rs: d = q - rest, t^2, 1 + t^2, its inverse, cos and sin of d from t, the link
    // rotation composed (4 mul, 2 add), the angle's prefix sum, the next joint (2 mul, 2 add).
    pass("kinematics (without tan)", 20.0, 0.0, 0.0, 0.0, 0.0, serial(1.0, 1.0, 0.0, 0.0)),
    // film.rs: the closure residual and Jacobian (one difference per entry).
    pass("closure residual and Jacobian", 2.0, 0.0, 0.0, 0.0, 10.0, PARALLEL),
    // contact.rs: s = p . e, v = p . w (2 dot products) and the plate's depth.
    pass("contact geometry", 7.0, 0.0, 0.0, 0.0, 0.0, PARALLEL),
    // drag.rs: midpoint, normal, the row's features (p x n) and the stream offset.
    pass("drag links", 0.0, 13.0, 0.0, 0.0, 0.0, PARALLEL),
    // dynamics.rs: kappa = k t; a contact row's features and fin-rate offset.
    pass("rows", 1.0, 0.0, 0.0, 8.0, 0.0, PARALLEL),
    // rates.rs make_feasible: G G^T and G u (9 dot products), the 3x3 solve, u -= G^T y.
    pass("feasible warm start", 24.0, 0.0, 0.0, 0.0, 30.0, serial(0.0, 0.0, 0.0, 1.0)),
    // rates.rs gradient: prefix sums of u phi (6), row values (5 + offset), forces (3),
    // the rows' scatter (6), the backward sum and gradient entry (11); the backward sum and
    // the row values' prefix sums chain one add a joint each (five passes).
    pass("gradient", 17.0, 0.0, 15.0, 0.0, 0.0, serial(5.0, 0.0, 0.0, 0.0)),
    // dynamics.rs stage 5: joint velocities (prefix sums), per-contact outputs.
    pass("joint velocities, contact outputs", 10.0, 0.0, 0.0, 15.0, 0.0, PARALLEL),
    // fluid.rs: the area and first moment of every slice (two triangles from a corner: 83
    // flops a slice of two links, with the moment and its rate) and the scaling.
    pass("fluid inertia", 0.0, 41.5, 0.0, 0.0, 10.0, PARALLEL),
    // dynamics.rs stages 7-8: loads on the body, the power terms.
    pass("loads and powers", 4.0, 6.0, 0.0, 6.0, 30.0, PARALLEL),
];

/// A chain solve's step at a joint (6 adds and 5 multiplies on its path), then a sum over
/// all the joints that waits on it (the Schur complement's, or the check's G x).
const SOLVE: Serial = serial(6.0, 5.0, 0.0, 1.0);

/// A factorisation: the rows' 3x3 inertias (15 a row), then per joint A += Q (6), U = A phi
/// (15), D (6), 1/D, U/D (3), A -= U U^T / D (12); on its path 6 adds, 4 multiplies and the
/// divide.
const FACTOR: Pass = pass(
    "factorisation",
    43.0,
    0.0,
    15.0,
    0.0,
    0.0,
    serial(6.0, 4.0, 1.0, 0.0),
);
/// A four-column KKT solve: backward (51 a joint) and forward (52) recursions, the Schur
/// complement G H^-1 G^T and G H^-1 r (24), the step's assembly (7), a 3x3 LDL^T.
const KKT4: Pass = pass("KKT solve, 4 columns", 134.0, 0.0, 0.0, 0.0, 30.0, SOLVE);
/// The Newton decrement: the step's row values (6 a joint, 5 a row), two dot products.
const DECREMENT: Pass = pass("Newton decrement", 10.0, 0.0, 8.0, 0.0, 0.0, PARALLEL);
/// A simplified-Newton (convergence) step with the last factorisation: forces and gradient
/// at the new rates (11 a joint, 10 a row), the one-column solve (28), G x (6), the step's
/// assembly (7), its row values (6, 5 a row) and the final forces (3 a row).
const CHORD: Pass = pass(
    "convergence check (1 column)",
    58.0,
    0.0,
    18.0,
    0.0,
    20.0,
    SOLVE,
);

const fn pass(
    name: &'static str,
    joint: f64,
    link: f64,
    row: f64,
    contact: f64,
    fixed: f64,
    serial: Serial,
) -> Pass {
    Pass {
        name,
        joint,
        link,
        row,
        contact,
        fixed,
        serial,
    }
}

impl Pass {
    fn flops(&self, d: &Dims) -> f64 {
        self.joint * d.joints
            + self.link * d.links
            + self.row * d.rows
            + self.contact * d.contacts
            + self.fixed
    }

    /// The time of its serial recursion [ns].
    fn latency(&self, d: &Dims, r: &Rates) -> f64 {
        let s = self.serial;
        d.chain * (s.add * r.add + s.mul * r.mul + s.div * r.div) + d.joints * s.sum * r.add
    }
}

/// The problem's sizes, per evaluation (rows and contacts averaged along the run).
struct Dims {
    joints: f64,
    links: f64,
    rows: f64,
    contacts: f64,
    /// Joints of the longer chain (the recursions' length with the chains overlapped).
    chain: f64,
    /// State entries integrated (state and energy terms).
    integrated: f64,
}

/// Per evaluation along the run.
struct Counts {
    factorisations: f64,
    chords: f64,
    evaluations: f64,
}

/// This core's measured rates [ns].
struct Rates {
    /// Packed (2 x f64) adds and multiplies, independent: ns per flop at the peak.
    flop: f64,
    add: f64,
    mul: f64,
    div: f64,
    tan: f64,
}

fn best_of(runs: usize, mut f: impl FnMut() -> f64) -> f64 {
    (0..runs).map(|_| f()).fold(f64::INFINITY, f64::min)
}

fn measure_rates() -> Rates {
    const N: usize = 20_000_000;
    fn chain(op: impl Fn(f64, f64) -> f64, seed: f64, by: f64) -> f64 {
        best_of(5, || {
            let (mut x, d) = (black_box(seed), black_box(by));
            let t = Instant::now();
            for _ in 0..N {
                x = op(x, d);
            }
            black_box(x);
            t.elapsed().as_secs_f64() * 1e9 / N as f64
        })
    }
    let add = chain(|x, d| x + d, 1.0, 1e-9);
    let mul = chain(|x, d| x * d, 1.0, 1.000_000_001);
    let div = chain(|x, d| x / d, 1.0, 1.000_000_001);
    // 24 independent accumulators, multiply then add: the compiler packs them two to a
    // register (SSE2), and nothing waits on anything.
    let flop = best_of(5, || {
        let mut acc = black_box([1.0f64; 24]);
        let (m, c) = (black_box(0.999_999_9), black_box(1e-9));
        let t = Instant::now();
        for _ in 0..N / 24 {
            for a in acc.iter_mut() {
                *a = *a * m + c;
            }
        }
        black_box(acc);
        t.elapsed().as_secs_f64() * 1e9 / (2.0 * (N / 24 * 24) as f64)
    });
    let tan = best_of(5, || {
        let x = black_box(0.3f64);
        let t = Instant::now();
        let mut s = 0.0;
        for k in 0..N / 10 {
            s += (x + k as f64 * 1e-9).tan();
        }
        black_box(s);
        t.elapsed().as_secs_f64() * 1e9 / (N / 10) as f64
    });
    Rates {
        flop,
        add,
        mul,
        div,
        tan,
    }
}

/// The passes of one evaluation with `factorisations` Newton factorisations (each with its
/// four-column solve and decrement) and `chords` convergence checks, with their counts.
fn passes(factorisations: f64, chords: f64) -> impl Iterator<Item = (&'static Pass, f64)> {
    ALWAYS.iter().map(|p| (p, 1.0)).chain([
        (&FACTOR, factorisations),
        (&KKT4, factorisations),
        (&DECREMENT, factorisations),
        (&CHORD, chords),
    ])
}

/// RK-Gill's stage states and combination, a quarter of a step's: 18 flops an entry.
fn integrator_flops(d: &Dims) -> f64 {
    18.0 * d.integrated / 4.0
}

fn flops(d: &Dims, factorisations: f64, chords: f64) -> f64 {
    passes(factorisations, chords)
        .map(|(p, n)| n * p.flops(d))
        .sum::<f64>()
        + integrator_flops(d)
}

/// The bounds on one evaluation [ns]: `throughput`, every flop at the packed peak and the
/// `tan` calls; `latency`, the passes' serial recursions one after another (the dependency
/// path through the evaluation); and `phased`, each pass the larger of its two, in order.
struct Bounds {
    throughput: f64,
    latency: f64,
    phased: f64,
}

impl Bounds {
    fn new(d: &Dims, r: &Rates, factorisations: f64, chords: f64) -> Self {
        let tan = d.joints * r.tan;
        let rk = integrator_flops(d) * r.flop;
        let each = || {
            passes(factorisations, chords).map(|(p, n)| (n, p.flops(d) * r.flop, p.latency(d, r)))
        };
        Bounds {
            throughput: each().map(|(n, t, _)| n * t).sum::<f64>() + rk + tan,
            latency: each().map(|(n, _, l)| n * l).sum(),
            phased: each().map(|(n, t, l)| n * t.max(l)).sum::<f64>() + rk + tan,
        }
    }

    /// The floor: the larger of the throughput and latency bounds (a core that overlaps every
    /// pass's independent work with every recursion).
    fn floor(&self) -> f64 {
        self.throughput.max(self.latency)
    }
}

/// Bytes each evaluation's passes keep live: per joint the features, factorisation, four and
/// one columns with their scratch, closure Jacobian, rates, gradient and steps, prefix sums,
/// kinematics, contact geometry and velocities; per row its description and five values.
fn working_set(d: &Dims) -> f64 {
    let per_joint = 8.0 * (3.0 + 3.0 + 1.0 + 6.0 + 8.0 + 8.0 + 2.0 + 3.0 + 5.0 + 6.0 + 6.0 + 9.0);
    let per_row = 64.0 + 5.0 * 8.0;
    d.joints * per_joint + d.rows * per_row
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let parsed = match args.as_slice() {
        [] => Some((1, 10.0)),
        [m] => m.parse().ok().map(|m| (m, 10.0)),
        [m, t] => m.parse().ok().zip(t.parse().ok()),
        _ => None,
    };
    let Some((refine, t_end)) = parsed.filter(|&(m, t): &(usize, f64)| m >= 1 && t > 0.0) else {
        eprintln!("usage: floor [M [T]]: film refinement M >= 1 (1), T > 0 seconds of the experiment (10)");
        std::process::exit(2);
    };
    let servo = Servo::default();
    // The chapter's experiment, timed whole (median of 5 runs, as criterion's benchmark).
    let exp = Experiment {
        refine,
        t_end,
        ..Experiment::default()
    };
    let mut walls: Vec<f64> = (0..5)
        .map(|_| {
            let start = Instant::now();
            black_box(exp.run().expect("the chapter's experiment").summary);
            start.elapsed().as_secs_f64()
        })
        .collect();
    walls.sort_by(f64::total_cmp);
    let wall = walls[walls.len() / 2];
    // The same run on a simulator, as the experiment drives it (servo, then the outputs, at
    // every 1 ms step), for the rate solver's counts.
    let mut sim = Simulator::new(Params::default(), refine).expect("default parameters");
    for k in 0..(t_end / 1e-3_f64).round() as usize {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        sim.set_input(servo.torque(t, sim.state()[0], sim.state()[1]));
        black_box(sim.evaluate().expect("evaluation").fin.tau_p);
        sim.advance(1e-3).expect("step");
    }
    let s = &sim.workspace().solver;
    let f = &sim.model().film;
    let solves = s.total_solves as f64;
    let counts = Counts {
        factorisations: s.total_factorisations as f64 / solves,
        chords: s.total_chord_steps as f64 / solves,
        evaluations: sim.stats().evaluations as f64,
    };
    let rows = s.total_rows as f64 / solves;
    let d = Dims {
        joints: f.joints() as f64,
        links: f.links() as f64,
        rows,
        contacts: rows - f.links() as f64,
        chain: (f.n + 1) as f64,
        integrated: sim.state().len() as f64 + 7.0,
    };
    println!(
        "Film refinement m = {refine}: {} joints, {} links, {:.2} rows a solve ({:.2} touching joints), over {} evaluations in {t_end} s.",
        f.joints(),
        f.links(),
        d.rows,
        d.contacts,
        counts.evaluations
    );
    println!();
    println!("| pass | flops, least | flops, as run |");
    println!("|---|---|---|");
    for p in ALWAYS {
        println!("| {} | {:.0} | {:.0} |", p.name, p.flops(&d), p.flops(&d));
    }
    for (p, n) in [
        (&FACTOR, counts.factorisations),
        (&KKT4, counts.factorisations),
        (&DECREMENT, counts.factorisations),
        (&CHORD, counts.chords),
    ] {
        println!(
            "| {} (x1 least, x{n:.2} as run) | {:.0} | {:.0} |",
            p.name,
            p.flops(&d),
            n * p.flops(&d)
        );
    }
    let least_flops = flops(&d, 1.0, 1.0);
    let run_flops = flops(&d, counts.factorisations, counts.chords);
    println!(
        "| total (and {} tan) | {least_flops:.0} | {run_flops:.0} |",
        f.joints()
    );
    println!();
    println!(
        "Working set of an evaluation: {:.1} KiB (in the first-level cache: memory traffic bounds nothing here).",
        working_set(&d) / 1024.0
    );

    let r = measure_rates();
    println!();
    println!("| this core (measured here) | ns |");
    println!("|---|---|");
    println!(
        "| a flop at the packed peak (SSE2 multiply-add, independent) | {:.4} |",
        r.flop
    );
    println!(
        "| dependent add / multiply / divide | {:.3} / {:.3} / {:.3} |",
        r.add, r.mul, r.div
    );
    println!("| one tan | {:.2} |", r.tan);

    let least = Bounds::new(&d, &r, 1.0, 1.0);
    let run = Bounds::new(&d, &r, counts.factorisations, counts.chords);
    let per_eval = wall / counts.evaluations * 1e9;
    println!();
    println!("| one evaluation | throughput bound | latency bound | floor (the larger) | for {t_end} s | real-time factor | each pass at its larger bound, in order | for {t_end} s |");
    println!("|---|---|---|---|---|---|---|---|");
    let seconds = |ns: f64| ns * counts.evaluations * 1e-9;
    let row = |label: &str, b: &Bounds| {
        let total = seconds(b.floor());
        println!(
            "| {label} | {:.0} ns | {:.0} ns | {:.0} ns | {:.1} ms | {:.0}x | {:.0} ns | {:.1} ms |",
            b.throughput,
            b.latency,
            b.floor(),
            total * 1e3,
            t_end / total,
            b.phased,
            seconds(b.phased) * 1e3
        );
    };
    row("the least work (1 factorisation, 1 check)", &least);
    row("the work as run", &run);
    println!(
        "| measured (median of 5 runs) | | | {per_eval:.0} ns | {:.1} ms | {:.0}x | | |",
        wall * 1e3,
        t_end / wall
    );
    println!();
    println!(
        "Measured / floor of the least work: {:.2}; measured / floor of the work as run: {:.2}.",
        per_eval / least.floor(),
        per_eval / run.floor()
    );
    println!(
        "Measured / the passes in order, the least work: {:.2}; as run: {:.2}.",
        per_eval / least.phased,
        per_eval / run.phased
    );
}
