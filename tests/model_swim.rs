//! The swimming speed U (docs/model.md, "Swimming speed"): the body moves toward -y, the water
//! streams past at (0, U), and drag acts on the links' speeds relative to it.
//!
//! At U = 0 nothing changes, to the bit. Under the chapter's servo the cycle-mean thrust falls
//! as U rises, and rises for a body backing up. The energy account, with the useful power
//! U * thrust as its own term, closes at U != 0 as tightly as in still water
//! (tests/model_energy.rs). The tangent along U matches differences. A non-finite U is refused,
//! named.

mod model_common;

use lamfin::experiment::{summarise, Experiment, RunError, Sample};
use lamfin::integrate::{Energy, SimError, Simulator, Stats};
use lamfin::model::contact::side_sign;
use lamfin::model::params::PROTOTYPE_EI_GFCM2;
use lamfin::model::vec2::{dot, unit};
use lamfin::model::{
    derivatives, tangent, Inputs, Integrator, Model, ModelError, Params, Powers, Tangent, Workspace,
};
use lamfin::servo::Servo;
use model_common::{assert_powers_balance, servo_states};

fn fnv(h: &mut u64, x: f64) {
    for b in x.to_bits().to_le_bytes() {
        *h ^= u64::from(b);
        *h = h.wrapping_mul(0x100_0000_01b3);
    }
}

/// Every bit of an evaluation's results that existed before the swimming speed: the state
/// derivative, link speeds, drag and contact forces, loads and the seven still-water powers.
fn fingerprint_ws(h: &mut u64, ws: &Workspace, dy: &[f64]) {
    for &v in dy
        .iter()
        .chain(&ws.link_speed)
        .chain(&ws.drag_force)
        .chain(&ws.contact_fn)
    {
        fnv(h, v);
    }
    let l = &ws.loads;
    for v in [l.hydro, l.pivot, l.base_right, l.base_left]
        .iter()
        .flatten()
    {
        fnv(h, *v);
    }
    for v in &ws.powers.terms()[..7] {
        fnv(h, *v);
    }
}

/// 0.5 s of the chapter's servo (RK-Gill, 1 ms), hashed: every evaluation at the control
/// instants, the final state and the still-water energy terms. `swim` sets the swim speed
/// before the run (None: never set).
fn servo_fingerprint(swim: Option<f64>) -> u64 {
    let servo = Servo::default();
    let mut sim = Simulator::new(Params::default(), 1).unwrap();
    if let Some(u) = swim {
        sim.set_swim_speed(u);
    }
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut dy = vec![0.0; sim.model().state_len()];
    for k in 0..500 {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        let tau = servo.torque(t, sim.state()[0], sim.state()[1]);
        sim.set_input(tau);
        let ws = sim.evaluate_into(&mut dy).unwrap().clone();
        fingerprint_ws(&mut h, &ws, &dy);
        sim.advance(1e-3).unwrap();
    }
    for &v in sim.state() {
        fnv(&mut h, v);
    }
    let e = sim.energy();
    for v in [
        e.actuator,
        e.joint_damping,
        e.contact_damping,
        e.drag,
        e.inertia_change,
        e.closure,
    ] {
        fnv(&mut h, v);
    }
    h
}

/// The hash of [`servo_fingerprint`] in still water (x86_64 Linux): any bit that moves there
/// changes it. First recorded on the commit before the swim speed existed (84d9aed), which
/// the swimming speed left unchanged to the bit; recorded again after the faster rate solve
/// (the simplified-Newton check, the extrapolated warm start, both chains in packed lanes),
/// which moves results at rounding level, within every test's tolerance; and again when the
/// contact's end caps took `sqrt(u^2 + v^2)` instead of `hypot` and one reciprocal of r
/// instead of divisions by r, r^3 and r^5 (the arithmetic changed in the last bits); and
/// again when the fluid slices' sums became two triangles' (differences from a corner) instead
/// of the shoelace sums over their edges (the same sums, rounded differently); and again when
/// the closure's Schur complement and `G H^-1 r` came to be summed per chain in the solve's
/// lanes (`src/model/chain.rs`), then the two chains added, instead of along the film.
const STILL_WATER_FINGERPRINT: u64 = 0x31ad_c521_9f70_4d92;

#[test]
fn at_swim_speed_zero_every_bit_is_as_before() {
    assert_eq!(servo_fingerprint(None), STILL_WATER_FINGERPRINT);
    assert_eq!(servo_fingerprint(Some(0.0)), STILL_WATER_FINGERPRINT);
    assert_eq!(servo_fingerprint(Some(-0.0)), STILL_WATER_FINGERPRINT);
    // And a stream, however slow, does move them (the fingerprint can tell).
    assert_ne!(servo_fingerprint(Some(1e-9)), STILL_WATER_FINGERPRINT);

    // Evaluations and tangents: a bare torque, and the inputs at U = +0 and -0, to the bit.
    let (m, states) = servo_states(Params::default(), 1, 0.5, 50);
    let mut dir = vec![0.0; m.state_len()];
    for (i, d) in dir.iter_mut().enumerate() {
        *d = ((i * 5 % 7) as f64 - 3.0) * 0.1;
    }
    for (y, tau) in &states {
        let mut hashes = Vec::new();
        for inputs in [
            None,
            Some(Inputs::new(*tau, 0.0)),
            Some(Inputs::new(*tau, -0.0)),
        ] {
            let mut ws = Workspace::new(&m);
            let mut dy = vec![0.0; y.len()];
            match inputs {
                None => derivatives(&m, y, *tau, &mut ws, &mut dy),
                Some(i) => derivatives(&m, y, i, &mut ws, &mut dy),
            }
            .unwrap();
            let mut h = 0u64;
            fingerprint_ws(&mut h, &ws, &dy);
            let mut t = Tangent::new(&m);
            match inputs {
                None => tangent(&m, y, *tau, &mut ws, &dir, 0.3, &mut t),
                Some(i) => tangent(&m, y, i, &mut ws, &dir, Inputs::new(0.3, 0.0), &mut t),
            }
            .unwrap();
            fingerprint_ws(&mut h, &tangent_as_ws(&m, &t), &t.dy);
            hashes.push(h);
        }
        assert!(hashes.iter().all(|&h| h == hashes[0]), "{hashes:x?}");
    }
}

/// A tangent's fields in a workspace, for [`fingerprint_ws`].
fn tangent_as_ws(m: &Model, t: &Tangent) -> Workspace {
    let mut ws = Workspace::new(m);
    ws.link_speed.clone_from(&t.link_speed);
    ws.drag_force.clone_from(&t.drag_force);
    ws.contact_fn.clone_from(&t.contact_fn);
    ws.loads = t.loads;
    ws.powers = t.powers;
    ws
}

fn chapter_run(swim_speed: f64, dt: f64) -> lamfin::experiment::Run {
    Experiment {
        params: Params {
            dt,
            integrator: Integrator::RkGill,
            ..Params::with_ei_gfcm2(PROTOTYPE_EI_GFCM2)
        },
        swim_speed,
        ..Experiment::default()
    }
    .run()
    .unwrap()
}

/// The cycle mean of the thrust over the five whole cycles from 0.5 s to 3 s, from the samples
/// (every 1 ms, [0.5, 3) s).
fn cycle_mean_thrust(run: &lamfin::experiment::Run) -> f64 {
    let win: Vec<f64> = run
        .samples
        .iter()
        .filter(|s| s.t >= 0.5 - 1e-12 && s.t < 3.0 - 1e-12)
        .map(|s| s.thrust)
        .collect();
    assert_eq!(win.len(), 2500);
    win.iter().sum::<f64>() / win.len() as f64
}

#[test]
fn the_cycle_mean_thrust_falls_as_the_swim_speed_rises() {
    let speeds = [0.0, 0.02, 0.05, 0.1];
    let mut thrusts = Vec::new();
    for u in speeds {
        let run = chapter_run(u, 1e-3);
        let t = cycle_mean_thrust(&run);
        let s = &run.summary;
        eprintln!(
            "U = {u} m/s: cycle-mean thrust {t:.4e} N (summary's window mean {:.4e} N), \
             amplitude {:.3} / {:.3} deg",
            s.mean_thrust, s.amplitude_max_deg, s.amplitude_min_deg
        );
        // The summary's trapezoidal mean over [0.5, 3] s is the cycle mean but for the film's
        // slow creep between the window's ends.
        assert!(
            (s.mean_thrust - t).abs() < 1e-3 * t.abs(),
            "{} vs {t}",
            s.mean_thrust
        );
        thrusts.push(t);
    }
    // In still water: the pull on a body held in place (docs/sweeps.md: 3.08 mN).
    assert!(thrusts[0] > 2e-3, "{thrusts:?}");
    for w in thrusts.windows(2) {
        assert!(w[1] < w[0], "thrust does not fall with U: {thrusts:?}");
    }
}

/// `W_A + W_inertia + W_closure - (Delta E + D_joint + D_contact + D_drag + W_thrust)` over
/// the chapter's 3 s run at swim speed U and internal step dt, with the actuator work and the
/// thrust work.
fn energy_residual(swim_speed: f64, dt: f64) -> (f64, f64, f64) {
    let run = chapter_run(swim_speed, dt);
    let e = run.summary.energy;
    let supplied = e.actuator + e.inertia_change + e.closure;
    let accounted = run.stored_energy.1 - run.stored_energy.0
        + e.joint_damping
        + e.contact_damping
        + e.drag
        + e.thrust;
    (e.actuator, e.thrust, supplied - accounted)
}

/// The bounds of tests/model_energy.rs (1e-3 of the actuator work at 1 ms, 1e-4 at 0.5 ms, and
/// at least 16-fold smaller at 0.25 ms), swimming forward and backing up.
#[test]
fn the_energy_account_closes_while_swimming_as_tightly_as_in_still_water() {
    for u in [0.05, -0.05] {
        let (work, thrust_work, r1) = energy_residual(u, 1e-3);
        let (_, _, r2) = energy_residual(u, 5e-4);
        let (_, _, r4) = energy_residual(u, 2.5e-4);
        eprintln!(
            "U = {u}: W_A = {work:e} J, W_thrust = {thrust_work:e} J, residual {r1:e} J at 1 ms, \
             {r2:e} J at 0.5 ms, {r4:e} J at 0.25 ms"
        );
        assert!(work > 0.01, "the actuator must do work ({work})");
        // The thrust's work is a real share of the account, with the sign of U: the fin
        // pushes a body swimming forward, and the water brakes one backing up.
        assert!(
            thrust_work * u.signum() > 0.01 * work,
            "W_thrust {thrust_work:e} J of {work:e} J"
        );
        assert!(
            r1.abs() < 1e-3 * work,
            "residual {r1:e} J of {work:e} J at 1 ms"
        );
        assert!(
            r2.abs() < 1e-4 * work,
            "residual {r2:e} J of {work:e} J at 0.5 ms"
        );
        assert!(
            r4.abs() * 16.0 < r1.abs(),
            "residual does not converge: {r1:e} -> {r4:e}"
        );
    }
}

/// Pointwise, as in tests/model_energy.rs, and the thrust term is what the split of the
/// film's power into the water says: `-sum f_D . v_mid - P_drag`.
#[test]
fn power_flows_balance_pointwise_while_swimming() {
    let servo = Servo::default();
    for u in [0.05, -0.05] {
        let mut sim = Simulator::new(Params::default(), 1).unwrap();
        sim.set_swim_speed(u);
        let n = sim.model().film.n;
        let mut thrust_seen = 0.0f64;
        for k in 0..700 {
            let t = k as f64 * 1e-3;
            sim.set_time(t);
            let tau = servo.torque(t, sim.state()[0], sim.state()[1]);
            sim.set_input(tau);
            let ws = sim.evaluate().unwrap();
            let p = ws.powers;
            assert_powers_balance(&p, &format!("U = {u}, t = {t}"));
            assert!(p.drag >= 0.0);
            assert_eq!(p.thrust, u * ws.loads.thrust());
            // The film's power into the water from the joints' velocities: a link's midpoint
            // moves at the mean of its ends' velocities (the right chain's end is joint Ln).
            let end_vel = |k: usize| {
                if k <= n {
                    let b = if k < n { ws.vel[k + 1] } else { ws.vel[2 * n] };
                    (ws.vel[k], b)
                } else {
                    (ws.vel[k], ws.vel[k + 1])
                }
            };
            let mut into_water = 0.0;
            for (k, link) in ws.links.iter().enumerate() {
                let (a, b) = end_vel(k);
                let v = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
                into_water += ws.drag_force[k] * (v[0] * link.n_out[0] + v[1] * link.n_out[1]);
            }
            // The closure holds the right chain's end on Ln to its residual (1e-9 m here),
            // and its rate to beta times that.
            assert!(
                (into_water - p.drag - p.thrust).abs() < 1e-6 * (p.drag + p.thrust.abs() + 1e-9),
                "U = {u}, t = {t}: {into_water:e} vs {:e} + {:e}",
                p.drag,
                p.thrust
            );
            thrust_seen = thrust_seen.max(p.thrust.abs());
            sim.advance(1e-3).unwrap();
        }
        assert!(
            thrust_seen > 1e-5,
            "U = {u}: P_thrust at most {thrust_seen:e} W"
        );
    }
}

/// A body backing up (U < 0) is legitimate: the run goes through, and the stream from the
/// tail meets the film's outer faces, so the thrust rises above the still-water pull (the
/// water's force on the film points further along -y) while the useful power U T is negative.
#[test]
fn a_body_backing_up_runs_and_feels_more_thrust() {
    let still = cycle_mean_thrust(&chapter_run(0.0, 1e-3));
    let run = chapter_run(-0.05, 1e-3);
    let back = cycle_mean_thrust(&run);
    eprintln!("cycle-mean thrust: {still:.4e} N still, {back:.4e} N backing up at 0.05 m/s");
    assert!(back > still * 1.1, "{back} vs {still}");
    assert!(run.summary.energy.thrust < 0.0);
    assert!(run
        .samples
        .iter()
        .all(|s| s.powers.thrust == -0.05 * s.thrust));
}

#[test]
fn a_non_finite_swim_speed_is_refused_by_name() {
    let m = Model::new(Params::default(), 1).unwrap();
    let y = lamfin::model::State::initial(&m).y;
    for u in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut ws = Workspace::new(&m);
        let mut dy = vec![0.0; y.len()];
        let e = derivatives(&m, &y, Inputs::new(0.01, u), &mut ws, &mut dy).unwrap_err();
        assert_eq!(e, ModelError::NonFiniteSwimSpeed);
        assert!(e.to_string().contains("swim speed"), "{e}");

        let mut sim = Simulator::new(Params::default(), 1).unwrap();
        sim.set_swim_speed(u);
        assert!(sim.swim_speed().is_nan() || sim.swim_speed() == u);
        let before = sim.state().to_vec();
        match sim.advance(1e-3) {
            Err(SimError::Model { cause, .. }) => {
                assert_eq!(cause, ModelError::NonFiniteSwimSpeed)
            }
            other => panic!("U = {u}: {other:?}"),
        }
        let msg = sim.evaluate().map(|_| ()).unwrap_err().to_string();
        assert!(msg.contains("swim speed U is not finite"), "{msg}");
        assert_eq!(sim.state(), &before[..], "a refused step moves nothing");

        let exp = Experiment {
            swim_speed: u,
            t_end: 0.01,
            ..Experiment::default()
        };
        match exp.run() {
            Err(RunError::Settings(s)) => assert!(s.contains("swim speed"), "{s}"),
            other => panic!("U = {u}: {:?}", other.map(|r| r.samples.len())),
        }
    }
    // A torque that is not finite is still the torque's error.
    let mut ws = Workspace::new(&m);
    let mut dy = vec![0.0; y.len()];
    let e = derivatives(&m, &y, Inputs::new(f64::NAN, 0.1), &mut ws, &mut dy).unwrap_err();
    assert_eq!(e, ModelError::NonFiniteInput);
}

/// The swim speed is held like the torque: a snapshot carries it, and a restored simulator
/// goes on exactly as the original.
#[test]
fn a_snapshot_carries_the_swim_speed() {
    let mut a = Simulator::new(Params::default(), 1).unwrap();
    a.set_input(0.02);
    a.set_swim_speed(0.07);
    a.advance(0.05).unwrap();
    let snap = a.snapshot();
    assert_eq!(snap.swim_speed, 0.07);
    a.advance(0.05).unwrap();
    let mut b = Simulator::new(Params::default(), 1).unwrap();
    b.restore(&snap).unwrap();
    assert_eq!(b.swim_speed(), 0.07);
    b.advance(0.05).unwrap();
    assert_eq!(a.state(), b.state());
    assert_eq!(a.energy(), b.energy());
    assert!(a.energy().thrust != 0.0);
}

/// The groups of results whose tangent along U is checked.
fn groups(
    dy: &[f64],
    speeds: &[f64],
    drag: &[f64],
    hydro: [f64; 2],
    powers: [f64; 9],
    outer: Vec<f64>,
) -> Vec<Vec<f64>> {
    vec![
        outer,
        dy[..2].to_vec(),
        dy[2..].to_vec(),
        speeds.to_vec(),
        drag.to_vec(),
        hydro.to_vec(),
        powers.to_vec(),
    ]
}

/// Which smooth piece of the model a point is on (as tests/model_tangent.rs tells them): the
/// contact set, clipped contact forces, the plate and cap regions, the drag rows' signs and
/// the torque's saturation.
fn piece(m: &Model, y: &[f64], tau: f64, ws: &Workspace) -> Vec<u8> {
    let (f, p) = (&m.film, &m.params);
    let e = unit(y[0]);
    let mut key = Vec::new();
    for j in 0..f.joints() {
        let pj = ws.kin.joint(f, j);
        let (s, v) = (dot(pj, e), side_sign(f, j) * (pj[1] * e[0] - pj[0] * e[1]));
        let region = if s < 0.0 {
            1 + u8::from(v < 0.0)
        } else if s > p.fin_length {
            3 + u8::from(v < 0.0)
        } else {
            0
        };
        let c = &ws.contacts[j];
        key.push(u8::from(c.depth > 0.0) + 2 * u8::from(ws.contact_fn[j] > 0.0) + 4 * region);
    }
    key.extend(ws.link_speed.iter().map(|v| u8::from(*v > 0.0)));
    key.push(u8::from(tau.abs() < p.tau_max));
    key
}

/// The tangent along the swim speed against Richardson differences (as tests/model_tangent.rs
/// does along the state and the torque), and along a mixed direction of the state, the torque
/// and U, at U = 0 and U = 0.05 (the stream's offset moves with the links' normals too); and
/// the mixed direction's tangent is the sum of its parts.
#[test]
fn the_tangent_along_the_swim_speed_matches_differences() {
    tangent_along_the_swim_speed(Params::default());
}

/// The same with the outer water's reactive force (k_A = 1), whose torque, force and energy
/// move with U and with the fin's acceleration.
#[test]
fn the_tangent_along_the_swim_speed_matches_differences_with_the_reactive_force() {
    tangent_along_the_swim_speed(Params {
        added_mass_factor: 1.0,
        ..Params::default()
    });
}

fn tangent_along_the_swim_speed(params: Params) {
    let (m, mut states) = servo_states(params, 1, 1.0, 100);
    states.remove(0);
    let eval = |y: &[f64], inputs: Inputs| {
        let mut ws = Workspace::new(&m);
        let mut dy = vec![0.0; y.len()];
        derivatives(&m, y, inputs, &mut ws, &mut dy).unwrap();
        (ws, dy)
    };
    let of_ws = |ws: &Workspace, dy: &[f64]| {
        groups(
            dy,
            &ws.link_speed,
            &ws.drag_force,
            ws.loads.hydro,
            ws.powers.terms(),
            vec![
                ws.loads.reactive[0],
                ws.loads.reactive[1],
                ws.fin.tau_reactive,
                ws.outer.energy,
            ],
        )
    };
    let of_t = |t: &Tangent| {
        groups(
            &t.dy,
            &t.link_speed,
            &t.drag_force,
            t.loads.hydro,
            t.powers.terms(),
            vec![
                t.loads.reactive[0],
                t.loads.reactive[1],
                t.fin.tau_reactive,
                t.outer.energy,
            ],
        )
    };
    let mut t = Tangent::new(&m);
    let (mut worst, mut checked) = (0.0f64, [0, 0]);
    for u0 in [0.0, 0.05, 0.2] {
        for (y, tau) in &states {
            let (mut ws, _) = eval(y, Inputs::new(*tau, u0));
            let base = piece(&m, y, *tau, &ws);
            let mixed: Vec<f64> = (0..y.len())
                .map(|i| ((i * 3 % 5) as f64 - 2.0) * 0.1)
                .collect();
            let zero = vec![0.0; y.len()];
            // The torque moves too where it is not at its limit (at k_A = 1 the servo's torque is
            // mostly there: a difference across the clamp is no derivative).
            let dtau = if tau.abs() < m.params.tau_max {
                0.2
            } else {
                0.0
            };
            let directions = [
                (&zero, Inputs::new(0.0, 1.0)),
                (&mixed, Inputs::new(dtau, 0.5)),
            ];
            let mut exact_of = Vec::new();
            for (d, (dir, din)) in directions.iter().enumerate() {
                let mut smooth = true;
                let mut diff = |h: f64| {
                    let mut res: Vec<Vec<f64>> = Vec::new();
                    for sgn in [1.0, -1.0] {
                        let s = sgn * h;
                        let ys: Vec<f64> =
                            y.iter().zip(dir.iter()).map(|(a, b)| a + s * b).collect();
                        let inputs = Inputs::new(tau + s * din.tau, u0 + s * din.swim_speed);
                        let (w, dy) = eval(&ys, inputs);
                        smooth &= piece(&m, &ys, inputs.tau, &w) == base;
                        let g = of_ws(&w, &dy);
                        if res.is_empty() {
                            res = g;
                        } else {
                            for (a, b) in res.iter_mut().zip(g) {
                                for (ai, bi) in a.iter_mut().zip(b) {
                                    *ai = (*ai - bi) / (2.0 * h);
                                }
                            }
                        }
                    }
                    res
                };
                let h = 1e-5;
                let (d1, d2) = (diff(h), diff(0.5 * h));
                tangent(&m, y, Inputs::new(*tau, u0), &mut ws, dir, *din, &mut t).unwrap();
                let exact = of_t(&t);
                exact_of.push(exact.clone());
                if d == 0 {
                    // The thrust's own tangent along U: d(U T) = T dU + U dT.
                    assert_eq!(t.powers.thrust, ws.loads.thrust() + u0 * t.loads.thrust());
                }
                if !smooth {
                    continue;
                }
                checked[d] += 1;
                for (g, ((a, b), e)) in d1.iter().zip(&d2).zip(&exact).enumerate() {
                    let (mut num, mut den) = (0.0f64, 0.0f64);
                    for ((ai, bi), ei) in a.iter().zip(b).zip(e) {
                        let rich = (4.0 * bi - ai) / 3.0;
                        num = num.max((ei - rich).abs());
                        den = den.max(rich.abs()).max(ei.abs());
                    }
                    let err = if den > 1e-9 { num / den } else { num };
                    assert!(err < 1e-6, "U = {u0}, direction {d}, group {g}: {err:e}");
                    worst = worst.max(err);
                }
            }
            // Linearity in the direction: (dir, dtau, dU) is (dir, dtau, 0) plus (0, 0, dU).
            tangent(
                &m,
                y,
                Inputs::new(*tau, u0),
                &mut ws,
                &mixed,
                Inputs::new(dtau, 0.0),
                &mut t,
            )
            .unwrap();
            for ((p, a), mx) in of_t(&t).iter().zip(&exact_of[0]).zip(&exact_of[1]) {
                for ((pi, ai), mi) in p.iter().zip(a).zip(mx) {
                    let want = pi + 0.5 * ai;
                    assert!(
                        (mi - want).abs() <= 1e-12 * (1.0 + want.abs()),
                        "{mi} vs {want}"
                    );
                }
            }
        }
    }
    eprintln!(
        "tangent: worst normwise relative error {worst:e}; {} states along U, {} along a mixed direction",
        checked[0], checked[1]
    );
    assert!(
        checked[0] >= 18 && checked[1] >= 18,
        "{checked:?} states checked"
    );
}

/// The summary's thrust is the trapezoidal time mean over the window: exact for a thrust linear
/// in time (the mean of its ends), whatever the number of samples.
#[test]
fn the_summarys_thrust_is_the_trapezoidal_mean_over_the_window() {
    let sample = |t: f64, thrust: f64| Sample {
        t,
        theta: std::f64::consts::FRAC_PI_2,
        omega: 0.0,
        theta_d: std::f64::consts::FRAC_PI_2,
        tau_a: 0.0,
        saturated: false,
        tau_p: 0.0,
        inertia_fluid: 1e-4,
        contact_force_max: 0.0,
        thrust,
        // A reactive part of its own shape (a quarter of the thrust, less a constant), to tell
        // its mean from the thrust's.
        thrust_reactive: 0.25 * thrust - 0.1,
        closure: 0.0,
        powers: Powers::default(),
    };
    let summary = |samples: &[Sample], window: f64| {
        summarise(
            samples,
            window,
            PROTOTYPE_EI_GFCM2,
            0.0,
            Energy::default(),
            Stats::default(),
        )
    };
    for (count, window) in [(11, 0.5), (1001, 0.5), (8, 0.0)] {
        let dt = 1.0 / (count - 1) as f64;
        let samples: Vec<Sample> = (0..count)
            .map(|k| {
                let t = k as f64 * dt;
                sample(t, 2.0 + 3.0 * t)
            })
            .collect();
        let want = 2.0 + 3.0 * 0.5 * (window + 1.0);
        let got = summary(&samples, window);
        assert!(
            (got.mean_thrust - want).abs() < 1e-13,
            "{count} samples from {window}: {} vs {want}",
            got.mean_thrust
        );
        assert!(
            (got.mean_thrust_reactive - (0.25 * want - 0.1)).abs() < 1e-13,
            "{count} samples from {window}: {got:?}"
        );
    }
    let one = summary(&[sample(0.0, 0.7)], 0.0);
    assert_eq!(
        (one.mean_thrust, one.mean_thrust_reactive),
        (0.7, 0.25 * 0.7 - 0.1)
    );
}
