//! The exact tangent (`model::tangent`) against Richardson-extrapolated central differences.
//!
//! States come from a real run of the chapter's experiment (the PD servo against the film,
//! 1 ms communication steps, both the chapter's and the prototype's film stiffness). At each
//! state, for every state direction (theta, omega, each film joint angle) and for the input,
//! the tangent of the state derivative and of every per-stage result is compared with
//! `R(h) = (4 D(h/2) - D(h)) / 3`, `D(h) = (F(x + h e) - F(x - h e)) / (2 h)` (error O(h^4)),
//! each evaluation from a cold start (the rates are then a pure function of the state),
//! with `h = 1e-5` (rad, rad/s or N m: every known is of order one or smaller in those units).
//! A (state, direction) pair whose four evaluations are not on one smooth piece of the model
//! is skipped: a contact set, a clipped penalty force, a drag row's sign, a joint's plate or
//! cap region or the torque saturation that differs from the base point's (a kink within h).
//! The error of a quantity is normwise over its group (e.g. all film rates), relative to the
//! group's size.

mod model_common;

use lamfin::model::contact::side_sign;
use lamfin::model::params::PROTOTYPE_EI_GFCM2;
use lamfin::model::vec2::{dot, unit};
use lamfin::model::{derivatives, tangent, Model, Params, Tangent, Workspace};
use model_common::servo_states;

/// States of the chapter's experiment every `every` seconds up to `t_end` (not t = 0), with
/// the torque.
fn experiment_states(params: Params, t_end: f64, every: f64) -> (Model, Vec<(Vec<f64>, f64)>) {
    let (m, mut states) = servo_states(params, 1, t_end, (every / 1e-3).round() as usize);
    states.remove(0);
    (m, states)
}

/// Evaluates from a cold start.
fn eval(m: &Model, y: &[f64], tau: f64) -> (Workspace, Vec<f64>) {
    let mut ws = Workspace::new(m);
    let mut dy = vec![0.0; y.len()];
    derivatives(m, y, tau, &mut ws, &mut dy).unwrap();
    (ws, dy)
}

/// Every result, grouped, in one fixed order (the tangent's fields have the same names).
macro_rules! groups {
    ($w:expr, $dy:expr) => {{
        let w = $w;
        let pos: Vec<f64> = w
            .kin
            .right
            .iter()
            .chain(&w.kin.left)
            .flatten()
            .copied()
            .collect();
        let l = &w.loads;
        let p = w.powers.terms();
        vec![
            ("omega, alpha", vec![$dy[0], $dy[1]]),
            ("film rates u", $dy[2..].to_vec()),
            ("positions", pos),
            ("closure g", w.closure.to_vec()),
            ("mu", w.solver_mu().to_vec()),
            (
                "joint velocities",
                w.vel.iter().flatten().copied().collect(),
            ),
            ("contact fn", w.contact_fn.clone()),
            ("contact |F|", w.contact_force.clone()),
            ("depth rates", w.depth_rate.clone()),
            ("link speeds", w.link_speed.clone()),
            ("drag forces", w.drag_force.clone()),
            ("tau_applied", vec![w.fin.tau_applied]),
            ("tau_p", vec![w.fin.tau_p]),
            ("F_contact", w.fin.contact_force.to_vec()),
            ("I_F", vec![w.fin.inertia_fluid]),
            ("dI_F/dt", vec![w.fin.inertia_fluid_rate]),
            ("F_hydro", l.hydro.to_vec()),
            ("F_pivot", l.pivot.to_vec()),
            ("F_base_right", l.base_right.to_vec()),
            ("F_base_left", l.base_left.to_vec()),
            ("P_actuator", vec![p[0]]),
            ("P_joint_damping", vec![p[1]]),
            ("P_contact_damping", vec![p[2]]),
            ("P_drag", vec![p[3]]),
            ("P_inertia_change", vec![p[4]]),
            ("P_closure", vec![p[5]]),
            ("P_stored_rate", vec![p[6]]),
            ("P_wake", vec![p[8]]),
            ("F_reactive", l.reactive.to_vec()),
            ("tau_R", vec![w.fin.tau_reactive]),
            ("E_A", vec![w.outer.energy]),
            ("tail_x", vec![w.fin.tail_x]),
        ]
    }};
}

trait Mu {
    fn solver_mu(&self) -> [f64; 3];
}
impl Mu for Workspace {
    fn solver_mu(&self) -> [f64; 3] {
        self.solver.mu
    }
}
impl Mu for Tangent {
    fn solver_mu(&self) -> [f64; 3] {
        self.mu
    }
}

/// Which smooth piece of the model a point is on: contact set, clipped forces, drag signs,
/// plate/cap regions, saturation.
fn piece(m: &Model, y: &[f64], tau: f64, ws: &Workspace) -> Vec<u8> {
    let f = &m.film;
    let p = &m.params;
    let e = unit(y[0]);
    let mut key = Vec::new();
    for j in 0..f.joints() {
        let c = &ws.contacts[j];
        let pj = ws.kin.joint(f, j);
        let s = dot(pj, e);
        let v = side_sign(f, j) * (pj[1] * e[0] - pj[0] * e[1]);
        let region = if s < 0.0 {
            1 + u8::from(v < 0.0)
        } else if s > p.fin_length {
            3 + u8::from(v < 0.0)
        } else {
            0
        };
        key.push(u8::from(c.depth > 0.0) + 2 * u8::from(ws.contact_fn[j] > 0.0) + 4 * region);
    }
    key.extend(ws.link_speed.iter().map(|v| u8::from(*v > 0.0)));
    key.push(u8::from(tau.abs() < p.tau_max));
    key
}

/// Worst normwise relative error of the tangent against Richardson differences over all
/// states and directions, with the group and direction where it occurs; and the counts of
/// checked and skipped (state, direction) pairs.
fn check(params: Params, t_end: f64, every: f64, h: f64) -> (f64, String, usize, usize) {
    let (m, states) = experiment_states(params, t_end, every);
    let mut t = Tangent::new(&m);
    let (mut worst, mut at, mut checked, mut skipped) = (0.0f64, String::new(), 0, 0);
    let nd = m.state_len() + 1;
    for (y, tau) in &states {
        let (mut ws, dy) = eval(&m, y, *tau);
        let base_piece = piece(&m, y, *tau, &ws);
        for d in 0..nd {
            // Direction d < state_len is e_d in the state; d = state_len is the input.
            let shifted = |s: f64| -> (Vec<f64>, f64) {
                let mut yy = y.clone();
                let mut tt = *tau;
                if d < y.len() {
                    yy[d] += s;
                } else {
                    tt += s;
                }
                (yy, tt)
            };
            let mut smooth = true;
            let mut diff = |hh: f64| -> Vec<(&'static str, Vec<f64>)> {
                let mut res: Vec<(&'static str, Vec<f64>)> = Vec::new();
                for sgn in [1.0, -1.0] {
                    let (yy, tt) = shifted(sgn * hh);
                    let (w, dyy) = eval(&m, &yy, tt);
                    smooth &= piece(&m, &yy, tt, &w) == base_piece;
                    let g = groups!(&w, dyy);
                    if res.is_empty() {
                        res = g;
                    } else {
                        for ((_, a), (_, b)) in res.iter_mut().zip(g) {
                            for (ai, bi) in a.iter_mut().zip(b) {
                                *ai = (*ai - bi) / (2.0 * hh);
                            }
                        }
                    }
                }
                res
            };
            let (d1, d2) = (diff(h), diff(0.5 * h));
            if !smooth {
                skipped += 1;
                continue;
            }
            checked += 1;
            let mut dir = vec![0.0; y.len()];
            let mut dtau = 0.0;
            if d < y.len() {
                dir[d] = 1.0;
            } else {
                dtau = 1.0;
            }
            tangent(&m, y, *tau, &mut ws, &dir, dtau, &mut t).unwrap();
            let exact = groups!(&t, t.dy);
            for (((name, a), (_, b)), (_, e)) in d1.iter().zip(&d2).zip(&exact) {
                let (mut num, mut den) = (0.0f64, 0.0f64);
                for ((ai, bi), ei) in a.iter().zip(b).zip(e) {
                    let rich = (4.0 * bi - ai) / 3.0;
                    num = num.max((ei - rich).abs());
                    den = den.max(rich.abs()).max(ei.abs());
                }
                // Groups that do not move along this direction: absolute (their values are
                // rounding-level differences).
                let err = if den > 1e-9 { num / den } else { num };
                if err > worst {
                    worst = err;
                    at = format!("{name} along direction {d} at theta = {:.4}", y[0]);
                }
            }
        }
        let _ = dy;
    }
    (worst, at, checked, skipped)
}

#[test]
fn tangent_matches_richardson_differences_along_the_chapter_experiment() {
    for ei in [PROTOTYPE_EI_GFCM2, 314.0] {
        let (worst, at, checked, skipped) = check(Params::with_ei_gfcm2(ei), 1.0, 0.1, 1e-5);
        println!(
            "EI {ei}: worst normwise relative error {worst:e} ({at}); {checked} (state, direction) pairs checked, {skipped} near a kink skipped"
        );
        assert!(
            checked > 5 * skipped && checked > 200,
            "{checked} / {skipped}"
        );
        assert!(worst < 1e-6, "EI {ei}: {worst:e} at {at}");
    }
}

/// With the outer water's reactive force (k_A = 1, the theory's value): the fin's
/// acceleration carries I_A, and the reactive force and the outer water's energy move with it.
#[test]
fn tangent_matches_richardson_differences_with_the_reactive_force() {
    let params = Params {
        added_mass_factor: 1.0,
        ..Params::default()
    };
    let (worst, at, checked, skipped) = check(params, 1.0, 0.1, 1e-5);
    println!(
        "k_A = 1: worst normwise relative error {worst:e} ({at}); {checked} pairs checked, {skipped} skipped"
    );
    assert!(
        checked > 5 * skipped && checked > 200,
        "{checked} / {skipped}"
    );
    assert!(worst < 1e-6, "k_A = 1: {worst:e} at {at}");
}

#[test]
fn tangent_with_the_dense_oracle_agrees_and_leaves_the_results_alone() {
    let (m, states) = experiment_states(Params::default(), 0.6, 0.2);
    let mut t = Tangent::new(&m);
    let mut t_dense = Tangent::new(&m);
    for (y, tau) in &states {
        let (mut ws, dy) = eval(&m, y, *tau);
        let mut ws_dense = ws.clone();
        ws_dense.solver.dense = true;
        let before = groups!(&ws, dy);
        // A mixed direction: every state entry and the input at once.
        let dir: Vec<f64> = (0..y.len())
            .map(|i| ((i * 7 % 11) as f64 - 5.0) * 0.1)
            .collect();
        tangent(&m, y, *tau, &mut ws, &dir, 0.3, &mut t).unwrap();
        tangent(&m, y, *tau, &mut ws_dense, &dir, 0.3, &mut t_dense).unwrap();
        for ((name, a), (_, b)) in groups!(&t, t.dy).iter().zip(&groups!(&t_dense, t_dense.dy)) {
            let size = a.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for (x, z) in a.iter().zip(b) {
                assert!(
                    (x - z).abs() <= 1e-10 * (1.0 + size),
                    "{name}: O(n) {x} vs dense {z}"
                );
            }
        }
        // The evaluation's results are untouched, and the tangent is linear in the direction.
        assert_eq!(groups!(&ws, dy), before);
        let first = groups!(&t, t.dy);
        let half: Vec<f64> = dir.iter().map(|d| 0.5 * d).collect();
        tangent(&m, y, *tau, &mut ws, &half, 0.15, &mut t).unwrap();
        for ((name, a), (_, b)) in first.iter().zip(&groups!(&t, t.dy)) {
            for (x, z) in a.iter().zip(b) {
                assert!(
                    (0.5 * x - z).abs() <= 1e-14 * (1.0 + x.abs()),
                    "{name}: {x} {z}"
                );
            }
        }
    }
}
