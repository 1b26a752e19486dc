//! Film kinematics and closure: the rest shape, the projection, the closure Jacobian, the
//! joint velocities and the fluid inertia's rate against central finite differences.

use lamfin::model::film::{
    closure_jacobian, closure_norm, closure_residual, film_kinematics, FilmLayout, Kinematics,
};
use lamfin::model::{derivatives, Model, Params, State, Workspace};

fn model(refine: usize) -> Model {
    Model::new(Params::default(), refine).unwrap()
}

/// A film configuration off the rest shape (deterministic), projected onto closure.
fn deformed(m: &Model, amp: f64) -> Vec<f64> {
    let mut q = m.film.rest.clone();
    for (j, v) in q.iter_mut().enumerate() {
        *v += amp * ((j as f64) * 1.7).sin();
    }
    lamfin::model::film::project_closure(&m.film, &mut q, 1e-14);
    q
}

#[test]
fn rest_shape_closes_after_projection_and_moves_little() {
    for refine in [1, 2, 4] {
        let m = model(refine);
        let s = State::initial(&m);
        let q = &s.y[2..];
        let mut kin = Kinematics::new(&m.film);
        film_kinematics(&m.film, q, &mut kin);
        let res = closure_norm(&m.film, &closure_residual(&m.film, &kin));
        assert!(res < 1e-9, "m = {refine}: residual {res:e} m");
        let moved = q
            .iter()
            .zip(&m.film.rest)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        // docs/model.md: the minimal-norm correction moves no angle by more than 1e-3 deg.
        assert!(
            moved.to_degrees() < 1e-3,
            "m = {refine}: moved {} deg",
            moved.to_degrees()
        );
    }
}

#[test]
fn unprojected_rest_shape_misses_by_micrometres_and_errata_base_by_centimetres() {
    let m = model(1);
    let mut kin = Kinematics::new(&m.film);
    film_kinematics(&m.film, &m.film.rest, &mut kin);
    let g = closure_residual(&m.film, &kin);
    let miss = (g[0] * g[0] + g[1] * g[1]).sqrt();
    assert!(miss > 1e-7 && miss < 5e-5, "miss {miss:e}");
    // Table 1's base at +-1 mm does not close: the erratum of docs/model.md.
    let p = Params {
        base_half_width: 0.001,
        fin_half_thickness: 0.0005,
        ..Params::default()
    };
    let f = FilmLayout::new(&p, 1);
    film_kinematics(&f, &f.rest, &mut kin);
    let g = closure_residual(&f, &kin);
    let miss = (g[0] * g[0] + g[1] * g[1]).sqrt();
    assert!(
        miss > 0.01,
        "Table 1's base should miss by ~18 mm, got {miss:e}"
    );
}

#[test]
fn closure_jacobian_matches_central_differences() {
    for refine in [1, 3] {
        let m = model(refine);
        let f = &m.film;
        let nj = f.joints();
        let q = deformed(&m, 0.05);
        let mut kin = Kinematics::new(f);
        film_kinematics(f, &q, &mut kin);
        let mut jac = vec![0.0; 3 * nj];
        closure_jacobian(f, &kin, &mut jac);
        let h = 1e-6;
        for j in 0..nj {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[j] += h;
            qm[j] -= h;
            film_kinematics(f, &qp, &mut kin);
            let gp = closure_residual(f, &kin);
            film_kinematics(f, &qm, &mut kin);
            let gm = closure_residual(f, &kin);
            for i in 0..3 {
                let fd = (gp[i] - gm[i]) / (2.0 * h);
                let an = jac[i * nj + j];
                assert!(
                    (fd - an).abs() < 1e-8,
                    "m={refine} G[{i},{j}] = {an}, fd {fd}"
                );
            }
        }
    }
}

/// Evaluates at (theta, omega, q) and returns the workspace and the derivative.
fn eval(m: &Model, theta: f64, omega: f64, q: &[f64], tau: f64) -> (Workspace, Vec<f64>) {
    let mut ws = Workspace::new(m);
    let mut y = vec![theta, omega];
    y.extend_from_slice(q);
    let mut dy = vec![0.0; y.len()];
    derivatives(m, &y, tau, &mut ws, &mut dy).unwrap();
    (ws, dy)
}

#[test]
fn joint_velocities_and_fluid_inertia_rate_match_differences_along_the_rates() {
    // Move the film along its own solved rates u: positions and I_F change at the rates the
    // evaluation reports.
    let m = model(1);
    let q = deformed(&m, 0.03);
    let theta = 1.5;
    let (ws, dy) = eval(&m, theta, 2.0, &q, 0.02);
    let u = &dy[2..];
    let h = 1e-6;
    let qp: Vec<f64> = q.iter().zip(u).map(|(a, b)| a + h * b).collect();
    let qm: Vec<f64> = q.iter().zip(u).map(|(a, b)| a - h * b).collect();
    let (wp, _) = eval(&m, theta, 2.0, &qp, 0.02);
    let (wm, _) = eval(&m, theta, 2.0, &qm, 0.02);
    let f = &m.film;
    for j in 0..f.joints() {
        let (pp, pm) = (wp.kin.joint(f, j), wm.kin.joint(f, j));
        for c in 0..2 {
            let fd = (pp[c] - pm[c]) / (2.0 * h);
            assert!(
                (fd - ws.vel[j][c]).abs() < 1e-8,
                "joint {j} v[{c}] {} fd {fd}",
                ws.vel[j][c]
            );
        }
    }
    let fd = (wp.fin.inertia_fluid - wm.fin.inertia_fluid) / (2.0 * h);
    let an = ws.fin.inertia_fluid_rate;
    assert!(
        (fd - an).abs() < 1e-9 + 1e-6 * an.abs(),
        "dI_F/dt {an:e}, fd {fd:e}"
    );
    assert!(
        an.abs() > 1e-7,
        "the test needs a moving film (dI_F/dt = {an:e})"
    );
}
