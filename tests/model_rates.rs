//! The consistent rate solve: the solved film rates satisfy the rate equations
//! `B u + K tan(Dtheta/2) = tau_contact(u) + tau_drag(u) + G^T lambda`, with the generalized
//! forces rebuilt here from the forces and finite-difference Jacobians of the physical points
//! (not from the solver's rows); penetration rates and link speeds match differences along
//! the motion; the solution does not depend on the warm start; drag only resists outward
//! motion and always dissipates.

use lamfin::integrate::Simulator;
use lamfin::model::film::{film_kinematics, Kinematics};
use lamfin::model::params::PROTOTYPE_EI_GFCM2;
use lamfin::model::vec2::{add, dot, scale, sub};
use lamfin::model::{derivatives, Model, Params, Workspace};
use lamfin::servo::Servo;

/// The state of the chapter's experiment at `t_end` (servo at 1 ms), with its model.
fn experiment_state(params: Params, refine: usize, t_end: f64) -> (Model, Vec<f64>, f64) {
    let servo = Servo::default();
    let mut sim = Simulator::new(params, refine).unwrap();
    let steps = (t_end / 1e-3).round() as usize;
    let mut tau = 0.0;
    for k in 0..steps {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        tau = servo.torque(t, sim.state()[0], sim.state()[1]);
        sim.set_input(tau);
        sim.advance(1e-3).unwrap();
    }
    (sim.model().clone(), sim.state().to_vec(), tau)
}

fn eval(m: &Model, y: &[f64], tau: f64) -> (Workspace, Vec<f64>) {
    let mut ws = Workspace::new(m);
    let mut dy = vec![0.0; y.len()];
    derivatives(m, y, tau, &mut ws, &mut dy).unwrap();
    (ws, dy)
}

/// Physical points: every joint, then every physical link's midpoint.
fn points(m: &Model, q: &[f64]) -> Vec<[f64; 2]> {
    let f = &m.film;
    let mut kin = Kinematics::new(f);
    film_kinematics(f, q, &mut kin);
    let mut pts: Vec<[f64; 2]> = (0..f.joints()).map(|j| kin.joint(f, j)).collect();
    for k in 0..=f.n {
        pts.push(scale(0.5, add(kin.right[k], kin.right[k + 1])));
    }
    for k in 0..f.n - 1 {
        pts.push(scale(0.5, add(kin.left[k], kin.left[k + 1])));
    }
    pts
}

fn check_rate_equations(m: &Model, y: &[f64], tau: f64) -> (usize, usize) {
    let f = &m.film;
    let nj = f.joints();
    let (ws, dy) = eval(m, y, tau);
    let q = &y[2..];
    let u = &dy[2..];
    // Forces on the physical points: contact F n at joints, drag -f n_out at midpoints.
    let force: Vec<[f64; 2]> = (0..nj)
        .map(|j| scale(ws.contact_fn[j], ws.contacts[j].normal))
        .chain((0..f.links()).map(|k| scale(-ws.drag_force[k], ws.links[k].n_out)))
        .collect();
    let n_contacts = ws.contact_force.iter().filter(|&&v| v > 0.0).count();
    let n_drag = ws.drag_force.iter().filter(|&&v| v > 0.0).count();
    // Generalized forces by central differences of the points' positions.
    let h = 1e-7;
    let mut tau_ext = vec![0.0; nj];
    for (j, te) in tau_ext.iter_mut().enumerate() {
        let mut qp = q.to_vec();
        let mut qm = q.to_vec();
        qp[j] += h;
        qm[j] -= h;
        let (pp, pm) = (points(m, &qp), points(m, &qm));
        *te = (0..pp.len())
            .map(|i| dot(force[i], scale(0.5 / h, sub(pp[i], pm[i]))))
            .sum();
    }
    // Residual of the rate equations without the closure reaction; it must lie in the row
    // space of G (the reaction G^T lambda), so remove the least-squares lambda.
    let mut r: Vec<f64> = (0..nj)
        .map(|j| {
            let d = q[j] - f.rest[j];
            f.b * u[j] + f.k * (0.5 * d).tan() - tau_ext[j]
        })
        .collect();
    let g = &ws.solver.g;
    let gm = nalgebra::DMatrix::from_row_slice(3, nj, g);
    let rv = nalgebra::DVector::from_column_slice(&r);
    let lambda = (&gm * gm.transpose()).lu().solve(&(&gm * &rv)).unwrap();
    let reaction = gm.transpose() * lambda;
    let scale_t = tau_ext
        .iter()
        .chain(r.iter())
        .map(|v| v.abs())
        .fold(1e-12, f64::max);
    for j in 0..nj {
        r[j] -= reaction[j];
    }
    let worst = r.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(
        worst < 1e-6 * scale_t,
        "rate equation residual {worst:e} (scale {scale_t:e})"
    );
    // The closure constraint G u = -beta g holds exactly.
    for i in 0..3 {
        let gu: f64 = (0..nj).map(|j| g[i * nj + j] * u[j]).sum();
        assert!(
            (gu - ws.solver.rhs[i]).abs() < 1e-12,
            "G u - rhs = {:e}",
            gu - ws.solver.rhs[i]
        );
    }
    (n_contacts, n_drag)
}

#[test]
fn solved_rates_satisfy_the_rate_equations_in_contact() {
    // t = 0.25 s and 0.3 s of the chapter's experiment: the fin presses the film.
    let e = PROTOTYPE_EI_GFCM2;
    for (ei, t) in [(e, 0.25), (314.0, 0.3), (e, 0.62)] {
        let (m, y, tau) = experiment_state(Params::with_ei_gfcm2(ei), 1, t);
        let (nc, nd) = check_rate_equations(&m, &y, tau);
        assert!(
            nc > 0 && nd > 0,
            "EI {ei} t {t}: the state should have contacts ({nc}) and drag ({nd})"
        );
    }
}

#[test]
fn refined_film_satisfies_the_rate_equations() {
    let (m, y, tau) = experiment_state(Params::default(), 2, 0.25);
    let (nc, nd) = check_rate_equations(&m, &y, tau);
    assert!(nc > 0 && nd > 0);
}

#[test]
fn penetration_rates_and_link_speeds_match_differences_along_the_motion() {
    let (m, y, tau) = experiment_state(Params::default(), 1, 0.25);
    let (ws, dy) = eval(&m, &y, tau);
    let h = 1e-7;
    let yp: Vec<f64> = y.iter().zip(&dy).map(|(a, b)| a + h * b).collect();
    let ym: Vec<f64> = y.iter().zip(&dy).map(|(a, b)| a - h * b).collect();
    let (wp, _) = eval(&m, &yp, tau);
    let (wm, _) = eval(&m, &ym, tau);
    let mut checked = 0;
    for j in 0..m.film.joints() {
        if ws.contacts[j].depth > 0.0 {
            let fd = (wp.contacts[j].depth - wm.contacts[j].depth) / (2.0 * h);
            assert!(
                (fd - ws.depth_rate[j]).abs() < 1e-7,
                "joint {j}: dD/dt {} fd {fd}",
                ws.depth_rate[j]
            );
            checked += 1;
        }
    }
    assert!(checked > 0);
    for k in 0..m.film.links() {
        let fd = dot(
            scale(0.5 / h, sub(wp.links[k].mid, wm.links[k].mid)),
            ws.links[k].n_out,
        );
        assert!(
            (fd - ws.link_speed[k]).abs() < 1e-7,
            "link {k}: v_perp {} fd {fd}",
            ws.link_speed[k]
        );
    }
}

#[test]
fn solution_does_not_depend_on_the_warm_start() {
    let (m, y, tau) = experiment_state(Params::default(), 1, 0.25);
    let (_, reference) = eval(&m, &y, tau);
    for seed in 0..5u32 {
        let mut ws = Workspace::new(&m);
        for (j, u) in ws.solver.u.iter_mut().enumerate() {
            *u = 50.0 * ((j as f64 + 1.0) * (seed as f64 + 0.3)).sin();
        }
        let mut dy = vec![0.0; y.len()];
        derivatives(&m, &y, tau, &mut ws, &mut dy).unwrap();
        let diff = dy
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let scale_u = reference.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(diff < 1e-9 * scale_u, "seed {seed}: differs by {diff:e}");
    }
}

#[test]
fn drag_acts_only_outward_and_always_dissipates() {
    let servo = Servo::default();
    let mut sim = Simulator::new(Params::default(), 1).unwrap();
    let mut outward_seen = 0;
    let mut inward_seen = 0;
    let f = sim.model().film.clone();
    for k in 0..600 {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        let tau = servo.torque(t, sim.state()[0], sim.state()[1]);
        sim.set_input(tau);
        let ws = sim.evaluate().unwrap();
        for (v, f) in ws.link_speed.iter().zip(&ws.drag_force) {
            if *v > 0.0 {
                outward_seen += 1;
                assert!(*f >= 0.0);
            } else {
                inward_seen += 1;
                assert_eq!(*f, 0.0, "drag on a link moving inward (v_perp = {v})");
            }
        }
        assert!(ws.powers.drag >= 0.0, "drag power {}", ws.powers.drag);
        assert!(ws.powers.joint_damping >= 0.0 && ws.powers.contact_damping >= -1e-15);
        // Outward normals point away from the loop's centroid.
        let c = (0..f.joints()).fold([0.0, 0.0], |a, j| add(a, ws.kin.joint(&f, j)));
        let c = scale(1.0 / f.joints() as f64, c);
        for l in &ws.links {
            assert!(
                dot(sub(l.mid, c), l.n_out) > 0.0,
                "inward-pointing normal at {:?}",
                l.mid
            );
        }
        sim.advance(1e-3).unwrap();
    }
    assert!(
        outward_seen > 100 && inward_seen > 100,
        "{outward_seen} {inward_seen}"
    );
}
