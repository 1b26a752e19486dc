//! The O(n) chain recursion of the rate solve against the dense Cholesky oracle: the same
//! rates to 1e-10 relative, at states with contacts and drag, for refinements 1 to 8.

mod model_common;

use lamfin::model::{derivatives, Model, Params, Workspace};
use model_common::servo_states;

fn solve(m: &Model, y: &[f64], tau: f64, dense: bool) -> (Vec<f64>, usize) {
    let mut ws = Workspace::new(m);
    ws.solver.dense = dense;
    let mut dy = vec![0.0; y.len()];
    derivatives(m, y, tau, &mut ws, &mut dy).unwrap();
    let contacts = ws.contact_force.iter().filter(|f| **f > 0.0).count();
    (dy, contacts)
}

#[test]
fn chain_recursion_matches_dense_oracle() {
    for (refine, every) in [(1, 7), (2, 13), (4, 29), (8, 61)] {
        let (m, states) = servo_states(Params::default(), refine, 0.7, every);
        let mut with_contact = 0;
        for (y, tau) in &states {
            let (fast, nc) = solve(&m, y, *tau, false);
            let (oracle, _) = solve(&m, y, *tau, true);
            let scale = oracle.iter().map(|v| v.abs()).fold(1e-3, f64::max);
            let diff = fast
                .iter()
                .zip(&oracle)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                diff <= 1e-10 * scale,
                "m = {refine}: differs by {diff:e} (scale {scale:e})"
            );
            if nc > 0 {
                with_contact += 1;
            }
        }
        assert!(
            with_contact > 0,
            "m = {refine}: no state with contact was compared"
        );
    }
}

#[test]
fn linear_solve_matches_dense_oracle() {
    for (refine, every) in [(1, 3), (2, 13), (8, 61)] {
        let (m, states) = servo_states(Params::default(), refine, 0.6, every);
        for (y, tau) in &states {
            let mut ws = Workspace::new(&m);
            let mut dy = vec![0.0; y.len()];
            derivatives(&m, y, *tau, &mut ws, &mut dy).unwrap();
            let solver = &mut ws.solver;
            let nr = solver.rows.len();
            let nj = solver.joints();
            // Weights of every size, including zero, on every row; a right-hand side with
            // entries on both chains.
            let w: Vec<f64> = (0..nr)
                .map(|r| [0.0, 1e-4, 0.3, 2.0][r % 4] * (1.0 + r as f64))
                .collect();
            let v = nalgebra::DVector::from_fn(nj, |j, _| ((j * 7 + 3) as f64).sin());
            let mut fast = v.clone();
            solver.dense = false;
            solver.solve_linear(&w, &mut fast).unwrap();
            let mut oracle = v.clone();
            solver.dense = true;
            solver.solve_linear(&w, &mut oracle).unwrap();
            let scale = oracle.amax();
            let diff = (&fast - &oracle).amax();
            assert!(
                diff <= 1e-10 * scale,
                "m = {refine}: {nr} rows, differs by {diff:e} of {scale:e}"
            );
        }
    }
}
