//! Regression: the film's rate solve reported false failures, "did not converge in 60 Newton
//! iterations (last step 4e-10 rad/s)", on states that CVode probed in Model Exchange and
//! at t = 10.188 s of a 40 s Co-Simulation run of the chapter's experiment (EI 314 gf cm^2,
//! 80 mm fin). The cause was the Armijo test on differences of Phi, which cancel to rounding
//! near the solution, so the line search could not accept a step that was already noise.
//!
//! Here the solve meets adversarial states: random perturbations off the closure manifold,
//! states on every contact and drag kink (bisected to the last bit), and the states a
//! solver's difference quotients probe (steps of 1e-8 relative). Every solve must succeed,
//! from a cold start and from a warm one, agree with the dense oracle, and be the minimiser
//! of Phi among the rates that satisfy the closure.

use lamfin::experiment::Experiment;
mod model_common;

use lamfin::integrate::Simulator;
use lamfin::model::params::PROTOTYPE_EI_GFCM2;
use lamfin::model::rates::RowKind;
use lamfin::model::{derivatives, Model, Params, Workspace};
use lamfin::servo::Servo;
use model_common::servo_states;
use nalgebra::DVector;

/// A small deterministic generator (xorshift), uniform in [-1, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Solves at (y, tau) cold, warm (from `warm`) and with the dense oracle; checks they agree
/// and that the solution minimises Phi on the closure's null space. Returns the iterations.
fn solve_checked(m: &Model, y: &[f64], tau: f64, warm: Option<&[f64]>, what: &str) -> usize {
    let mut dy = vec![0.0; y.len()];
    let mut cold = Workspace::new(m);
    derivatives(m, y, tau, &mut cold, &mut dy)
        .unwrap_or_else(|e| panic!("{what}: cold solve failed: {e}"));
    let iterations = cold.solver.iterations;
    let u = cold.solver.u.clone();
    let mut ws = Workspace::new(m);
    if let Some(w) = warm {
        ws.solver.u.as_mut_slice().copy_from_slice(w);
        derivatives(m, y, tau, &mut ws, &mut dy)
            .unwrap_or_else(|e| panic!("{what}: warm solve failed: {e}"));
        let d = (&ws.solver.u - &u).amax();
        assert!(
            d <= 1e-9 * (1.0 + u.amax()),
            "{what}: warm and cold differ by {d:e}"
        );
    }
    let mut dense = Workspace::new(m);
    dense.solver.dense = true;
    derivatives(m, y, tau, &mut dense, &mut dy)
        .unwrap_or_else(|e| panic!("{what}: dense solve failed: {e}"));
    let d = (&dense.solver.u - &u).amax();
    assert!(
        d <= 1e-9 * (1.0 + u.amax()),
        "{what}: dense and O(n) differ by {d:e}"
    );
    // Optimality: Phi does not decrease along directions that keep G u fixed.
    let s = &mut cold.solver;
    let nj = s.joints();
    let phi0 = s.objective(&u);
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ nj as u64);
    for _ in 0..4 {
        let mut d = DVector::from_fn(nj, |_, _| rng.next());
        // Project onto the null space of G (twice, to clean the first pass's rounding).
        let gm = nalgebra::DMatrix::from_row_slice(3, nj, &s.g);
        for _ in 0..2 {
            let y3 = (&gm * gm.transpose()).lu().solve(&(&gm * &d)).unwrap();
            d -= gm.transpose() * y3;
        }
        let eps = 1e-4 * (1.0 + u.amax()) / d.amax();
        // Strict convexity: Phi rises by at least b |step|^2 / 2 (the quadratic term alone).
        let rise = 0.5 * s.b * eps * eps * d.dot(&d);
        for sign in [-1.0, 1.0] {
            let phi = s.objective(&(&u + &d * (sign * eps)));
            assert!(
                phi - phi0 >= 0.5 * rise,
                "{what}: Phi goes from {phi0:e} to {phi:e} along a feasible direction (at least {rise:e} up expected)"
            );
        }
    }
    iterations
}

#[test]
fn perturbations_off_the_closure_manifold_solve() {
    let (m, states) = servo_states(Params::with_ei_gfcm2(31.4), 1, 1.0, 25);
    let mut rng = Rng(7);
    let mut worst = 0;
    for (y, tau) in &states {
        for sigma in [1e-8, 1e-6, 1e-4, 1e-3] {
            let mut yp = y.clone();
            for v in yp[2..].iter_mut() {
                *v += sigma * rng.next();
            }
            yp[1] += 10.0 * sigma * rng.next() / 1e-3;
            worst = worst.max(solve_checked(&m, &yp, *tau, None, "perturbed"));
        }
    }
    eprintln!("perturbed states: at most {worst} Newton iterations");
    // Measured: 5. Newton with the line search at the line's minimum converges fast; a
    // line search that stopped short (bisection to half the descent rate) took 31.
    assert!(worst <= 10, "{worst} Newton iterations");
}

/// The fin angle at which `indicator` changes sign between `a` and `b`, to the last bit.
fn bisect(mut a: f64, mut b: f64, indicator: impl Fn(f64) -> f64) -> (f64, f64) {
    let fa = indicator(a);
    for _ in 0..200 {
        let c = 0.5 * (a + b);
        if c == a || c == b {
            break;
        }
        if (indicator(c) > 0.0) == (fa > 0.0) {
            a = c;
        } else {
            b = c;
        }
    }
    (a, b)
}

/// The states on both sides (to the last bit) of every sign change of `indicator` as state
/// entry `i` moves by up to `span` either way from `y`.
fn states_across(y: &[f64], i: usize, span: f64, indicator: impl Fn(f64) -> f64) -> Vec<Vec<f64>> {
    let v0 = indicator(y[i]);
    let mut out = Vec::new();
    for dir in [-1.0, 1.0] {
        let far = y[i] + dir * span;
        if (indicator(far) > 0.0) == (v0 > 0.0) {
            continue;
        }
        let (a, b) = bisect(y[i], far, &indicator);
        for x in [a, b] {
            let mut yy = y.to_vec();
            yy[i] = x;
            out.push(yy);
        }
    }
    out
}

#[test]
fn states_on_contact_and_drag_kinks_solve() {
    let (m, states) = servo_states(Params::with_ei_gfcm2(31.4), 1, 1.0, 20);
    let (mut onsets, mut kinks, mut worst) = (0, 0, 0);
    for (y, tau) in &states {
        let mut ws = Workspace::new(&m);
        let mut dy = vec![0.0; y.len()];
        derivatives(&m, y, *tau, &mut ws, &mut dy).unwrap();
        let base = ws.clone();
        // Contact onsets: move theta until a joint near the fin touches exactly.
        for j in 0..m.film.joints() {
            let d0 = base.contacts[j].depth;
            if d0.abs() > 3e-4 {
                continue;
            }
            let depth_at = |th: f64| {
                let mut yy = y.clone();
                yy[0] = th;
                let mut w = Workspace::new(&m);
                let mut d = vec![0.0; y.len()];
                derivatives(&m, &yy, *tau, &mut w, &mut d).unwrap();
                w.contacts[j].depth
            };
            // Bracket the onset within 0.02 rad on either side.
            for yy in states_across(y, 0, 0.02, depth_at) {
                let it = solve_checked(&m, &yy, *tau, Some(base.film_rates()), "contact onset");
                worst = worst.max(it);
                onsets += 1;
            }
        }
        // Force clipping and drag switching: move omega until a row's force changes sign.
        let rows = base.solver.rows.clone();
        for (r, row) in rows.iter().enumerate() {
            let indicator = |om: f64| {
                let mut yy = y.clone();
                yy[1] = om;
                let mut w = Workspace::new(&m);
                let mut d = vec![0.0; y.len()];
                derivatives(&m, &yy, *tau, &mut w, &mut d).unwrap();
                // The same row, if it is still there (contacts depend on theta only).
                match row.kind {
                    RowKind::Drag => w.solver.value[r],
                    RowKind::Contact => w.solver.force[r] - 1e-300,
                }
            };
            for yy in states_across(y, 1, 2.0, indicator) {
                let it = solve_checked(&m, &yy, *tau, Some(base.film_rates()), "row kink");
                worst = worst.max(it);
                kinks += 1;
            }
        }
    }
    eprintln!("states solved: {onsets} on contact onsets, {kinks} on row kinks, at most {worst} Newton iterations");
    assert!(worst <= 10, "{worst} Newton iterations");
    assert!(
        onsets > 20 && kinks > 20,
        "too few kinks found: {onsets}, {kinks}"
    );
}

#[test]
fn difference_quotient_probes_solve() {
    // What CVode's difference-quotient Jacobian does: every state moved by 1e-8 relative.
    let (m, states) = servo_states(Params::with_ei_gfcm2(31.4), 1, 1.0, 100);
    let mut worst = 0;
    for (y, tau) in &states {
        for i in 0..y.len() {
            for sign in [-1.0, 1.0] {
                let mut yy = y.clone();
                yy[i] += sign * 1e-8 * y[i].abs().max(1e-6);
                worst = worst.max(solve_checked(&m, &yy, *tau, None, "probe"));
            }
        }
    }
    eprintln!("difference-quotient probes: at most {worst} Newton iterations");
    assert!(worst <= 10, "{worst} Newton iterations (measured: 6)");
}

#[test]
fn long_run_of_the_stiffest_film_finishes() {
    // The sweep's failing case: EI 314 gf cm^2, 80 mm fin, which stopped at t = 10.188 s.
    let run = Experiment {
        t_end: 12.0,
        ..Experiment::chapter(314.0)
    }
    .run()
    .unwrap();
    let s = &run.summary;
    eprintln!(
        "EI 314, 12 s: amplitude {:+.3} / {:+.3} deg, closure {:e} m",
        s.amplitude_max_deg, s.amplitude_min_deg, s.closure_max
    );
    assert!(
        s.amplitude_max_deg > 9.5 && s.amplitude_min_deg < -9.5,
        "{s:?}"
    );
    assert!(s.closure_max < 1e-8, "{s:?}");
}

#[test]
fn a_warm_start_at_the_solution_takes_one_iteration_and_a_bad_one_is_reset() {
    let (m, states) = servo_states(Params::with_ei_gfcm2(31.4), 1, 0.5, 100);
    for (y, tau) in &states {
        let mut ws = Workspace::new(&m);
        let mut dy = vec![0.0; y.len()];
        derivatives(&m, y, *tau, &mut ws, &mut dy).unwrap();
        let (cold, u) = (ws.solver.iterations, ws.solver.u.clone());
        assert_eq!(ws.solver.total_iterations, cold as u64);
        derivatives(&m, y, *tau, &mut ws, &mut dy).unwrap();
        assert_eq!(
            ws.solver.iterations, 1,
            "warm start at the solution (cold: {cold})"
        );
        assert_eq!(ws.solver.total_iterations, cold as u64 + 1);
        assert!((&ws.solver.u - &u).amax() <= 1e-12 * (1.0 + u.amax()));
        // A non-finite warm start is dropped for a cold one: the same solution.
        ws.solver.u[3] = f64::NAN;
        derivatives(&m, y, *tau, &mut ws, &mut dy).unwrap();
        assert_eq!(ws.solver.iterations, cold);
        assert!((&ws.solver.u - &u).amax() <= 1e-12 * (1.0 + u.amax()));
    }
}

#[test]
fn warm_started_newton_takes_about_one_factorisation_per_evaluation() {
    // Along the chapter's run the warm start is extrapolated from the last stages' rates: about
    // one Newton factorisation per solve (measured: 1.013 at 3.14 gf cm^2, 1.010 at 314), the
    // convergence then checked, and the last digits gained, by simplified-Newton steps with
    // that factorisation (0.89 and 1.43 a solve). Before the simplified-Newton check and the
    // extrapolation: 2.03 and 2.48 factorisations, the second ending on a step that was
    // rounding noise. A solve that refactors where it need not, skips the check, or iterates
    // on past the tolerance shows here.
    for ei in [PROTOTYPE_EI_GFCM2, 314.0] {
        let servo = Servo::default();
        let mut sim = Simulator::new(Params::with_ei_gfcm2(ei), 1).unwrap();
        for k in 0..1000 {
            let t = k as f64 * 1e-3;
            sim.set_time(t);
            sim.set_input(servo.torque(t, sim.state()[0], sim.state()[1]));
            sim.advance(1e-3).unwrap();
        }
        let s = &sim.workspace().solver;
        let per_eval = s.total_iterations as f64 / sim.stats().evaluations as f64;
        let solves = s.total_solves as f64;
        let (factorisations, chords) = (
            s.total_factorisations as f64 / solves,
            s.total_chord_steps as f64 / solves,
        );
        eprintln!(
            "EI {ei}: {per_eval:.3} Newton iterations per evaluation; per solve {factorisations:.3} factorisations, {chords:.3} simplified-Newton steps"
        );
        assert!(
            per_eval < 1.1 && factorisations < 1.1,
            "EI {ei}: {per_eval} iterations per evaluation, {factorisations} factorisations a solve"
        );
        assert!(
            (0.5..2.0).contains(&chords),
            "EI {ei}: {chords} simplified-Newton steps a solve"
        );
    }
}
