//! Drag pinned from outside the model: its magnitude and direction on every link, against the
//! one-sided law applied to what the kinematics alone say.
//!
//! For each physical link, the outward normal is rebuilt from the joint positions (the unit
//! normal of the link that points out of the polygon the film and the base enclose, by a
//! crossing-number test), the midpoint's velocity is a central difference of the midpoint's
//! position along the film's own rates, and the drag factor `c = 1/2 C_d rho_w d l` comes from
//! the parameters. The model's link speeds, drag forces, water force and thrust must match the
//! law evaluated on these; a film held still by a huge joint damping in a stream gives the
//! closed form `c (U n_y)^2`; the mirrored run gives the mirrored drag, link by link.

mod model_common;

use lamfin::integrate::Simulator;
use lamfin::model::film::{film_kinematics, FilmLayout, Kinematics};
use lamfin::model::vec2::V2;
use lamfin::model::{derivatives, Inputs, Model, Params, State, Workspace};
use lamfin::servo::Servo;
use model_common::servo_states;

/// The drag factor from the parameters [kg/m].
fn drag_factor(p: &Params, refine: usize) -> f64 {
    0.5 * p.drag_coefficient * p.water_density * p.depth * p.link_length / refine as f64
}

/// The physical links' end points, in the model's order: right links 1..n+1, left 1..n-1.
fn link_ends(f: &FilmLayout, kin: &Kinematics) -> Vec<(V2, V2)> {
    let n = f.n;
    let right = (0..=n).map(|k| (kin.right[k], kin.right[k + 1]));
    let left = (0..n - 1).map(|k| (kin.left[k], kin.left[k + 1]));
    right.chain(left).collect()
}

/// Whether `p` is inside the polygon R1..R(n+1), Ln..L1 (closed by the base).
fn inside(f: &FilmLayout, kin: &Kinematics, p: V2) -> bool {
    let mut poly: Vec<V2> = kin.right[..=f.n].to_vec();
    poly.extend(kin.left[..f.n].iter().rev());
    let mut inside = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                inside = !inside;
            }
        }
    }
    inside
}

/// The outward unit normals and midpoints of the links, from the geometry alone.
fn outward_normals(f: &FilmLayout, kin: &Kinematics) -> Vec<(V2, V2)> {
    link_ends(f, kin)
        .into_iter()
        .map(|(a, b)| {
            let d = [b[0] - a[0], b[1] - a[1]];
            let len = d[0].hypot(d[1]);
            let n = [d[1] / len, -d[0] / len];
            let mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
            let probe = |s: f64| [mid[0] + s * 1e-6 * n[0], mid[1] + s * 1e-6 * n[1]];
            // Exactly one side of the link is inside.
            assert_ne!(inside(f, kin, probe(1.0)), inside(f, kin, probe(-1.0)));
            let n = if inside(f, kin, probe(1.0)) {
                [-n[0], -n[1]]
            } else {
                n
            };
            (mid, n)
        })
        .collect()
}

/// Midpoint velocities along the film rates `u` at angles `q`, by central differences of the
/// kinematics over a time step that turns the fastest joint by 1e-5 rad (truncation about
/// 1e-11 of the speeds, rounding about 1e-12).
fn midpoint_velocities(f: &FilmLayout, q: &[f64], u: &[f64]) -> Vec<V2> {
    let fastest = u.iter().fold(1e-300f64, |a, v| a.max(v.abs()));
    let h = 1e-5 / fastest;
    let mids = |s: f64| {
        let qs: Vec<f64> = q.iter().zip(u).map(|(a, b)| a + s * b).collect();
        let mut kin = Kinematics::new(f);
        film_kinematics(f, &qs, &mut kin);
        link_ends(f, &kin)
            .into_iter()
            .map(|(a, b)| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])])
            .collect::<Vec<V2>>()
    };
    let (plus, minus) = (mids(h), mids(-h));
    plus.iter()
        .zip(&minus)
        .map(|(a, b)| [(a[0] - b[0]) / (2.0 * h), (a[1] - b[1]) / (2.0 * h)])
        .collect()
}

/// The one-sided law on independent data: (normal speeds, drag magnitudes, water force).
fn independent_drag(m: &Model, y: &[f64], u: &[f64], swim_speed: f64) -> (Vec<f64>, Vec<f64>, V2) {
    let f = &m.film;
    let mut kin = Kinematics::new(f);
    film_kinematics(f, &y[2..], &mut kin);
    let c = drag_factor(&m.params, f.refine);
    let geo = outward_normals(f, &kin);
    let vel = midpoint_velocities(f, &y[2..], u);
    let (mut speeds, mut forces, mut hydro) = (Vec::new(), Vec::new(), [0.0; 2]);
    for ((_, n), v) in geo.iter().zip(&vel) {
        let rel = [v[0], v[1] - swim_speed];
        let vp = rel[0] * n[0] + rel[1] * n[1];
        let fd = if vp > 0.0 { c * vp * vp } else { 0.0 };
        speeds.push(vp);
        forces.push(fd);
        hydro = [hydro[0] - fd * n[0], hydro[1] - fd * n[1]];
    }
    (speeds, forces, hydro)
}

fn eval(m: &Model, y: &[f64], inputs: Inputs) -> (Workspace, Vec<f64>) {
    let mut ws = Workspace::new(m);
    let mut dy = vec![0.0; y.len()];
    derivatives(m, y, inputs, &mut ws, &mut dy).unwrap();
    (ws, dy)
}

#[test]
fn drag_is_the_one_sided_law_on_each_links_speed_relative_to_the_water() {
    let (m, states) = servo_states(Params::default(), 1, 1.0, 50);
    let (mut outward, mut inward) = (0, 0);
    for swim_speed in [0.0, 0.05, -0.05] {
        let mut worst = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (y, tau) in &states {
            let (ws, dy) = eval(&m, y, Inputs::new(*tau, swim_speed));
            let (speeds, forces, hydro) = independent_drag(&m, y, &dy[2..], swim_speed);
            // (At t = 0 in still water the film is at rest: nothing to divide by.)
            let vmax = speeds.iter().fold(1e-12f64, |a, v| a.max(v.abs()));
            let fmax = forces.iter().fold(1e-15f64, |a, v| a.max(*v));
            for k in 0..speeds.len() {
                worst.0 = worst.0.max((ws.link_speed[k] - speeds[k]).abs() / vmax);
                worst.1 = worst.1.max((ws.drag_force[k] - forces[k]).abs() / fmax);
                if speeds[k] > 1e-6 * vmax {
                    outward += 1;
                } else if speeds[k] < -1e-6 * vmax {
                    inward += 1;
                    assert_eq!(ws.drag_force[k], 0.0, "inward link {k} is dragged");
                }
            }
            let hmax = hydro[0].abs().max(hydro[1].abs()).max(1e-15);
            for (got, want) in ws.loads.hydro.iter().zip(hydro) {
                worst.2 = worst.2.max((got - want).abs() / hmax);
            }
            worst.3 = worst.3.max((ws.loads.thrust() + hydro[1]).abs() / hmax);
        }
        eprintln!(
            "U = {swim_speed}: worst relative error: speeds {:e}, forces {:e}, water force {:e}, thrust {:e}",
            worst.0, worst.1, worst.2, worst.3
        );
        // Measured: at most 2.2e-10, 4.6e-10, 4.6e-10 and 8.3e-11 (the differences' error).
        assert!(
            worst.0 < 1e-8,
            "U = {swim_speed}: link speeds {:e}",
            worst.0
        );
        assert!(
            worst.1 < 1e-8,
            "U = {swim_speed}: drag forces {:e}",
            worst.1
        );
        assert!(
            worst.2 < 1e-8,
            "U = {swim_speed}: water force {:e}",
            worst.2
        );
        assert!(worst.3 < 1e-8, "U = {swim_speed}: thrust {:e}", worst.3);
    }
    // Both branches of the law were met, many times.
    assert!(
        outward > 200 && inward > 200,
        "{outward} outward, {inward} inward"
    );
}

/// A film held still (joint damping 1e6 times the chapter's: rates of order 1e-9 rad/s) in a
/// stream: every link's speed relative to the water is `-U n_y` and its drag the closed form
/// `c (U n_y)^2` where the stream meets the link's outer face. At rest every outer face looks
/// toward +y or sideways (the base closes the loop below), so a body swimming forward with a
/// still fin feels no drag on the film, and one backing up (U < 0) is braked: the thrust is
/// against its motion (U T < 0).
#[test]
fn a_still_film_in_a_stream_takes_c_u_squared_on_the_faces_the_stream_meets() {
    let p = Params {
        joint_damping: 1e6 * Params::default().joint_damping,
        ..Params::default()
    };
    let m = Model::new(p.clone(), 1).unwrap();
    let y = State::initial(&m).y;
    assert_eq!(y[1], 0.0, "the fin starts at rest");
    let c = drag_factor(&p, 1);
    let mut kin = Kinematics::new(&m.film);
    film_kinematics(&m.film, &y[2..], &mut kin);
    let geo = outward_normals(&m.film, &kin);
    for swim_speed in [0.2, -0.2] {
        let (ws, dy) = eval(&m, &y, Inputs::new(0.0, swim_speed));
        let rates = dy[2..].iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(rates < 1e-7, "the film is not still: {rates:e} rad/s");
        let (mut met, mut thrust) = (0, 0.0);
        for (k, (_, n)) in geo.iter().enumerate() {
            let v = -swim_speed * n[1];
            let want = if v > 0.0 { c * v * v } else { 0.0 };
            assert!(
                (ws.drag_force[k] - want).abs() <= 1e-6 * c * swim_speed * swim_speed,
                "U = {swim_speed}, link {k}: {} N, want {want} N",
                ws.drag_force[k]
            );
            assert!((ws.link_speed[k] - v).abs() < 1e-6 * swim_speed.abs());
            met += usize::from(v > 1e-3 * swim_speed.abs());
            thrust += want * n[1];
        }
        eprintln!("U = {swim_speed}: {met} links face the stream, thrust {thrust:e} N");
        let t = ws.loads.thrust();
        if swim_speed > 0.0 {
            assert_eq!(met, 0, "U = {swim_speed}: {met} links meet the stream");
            assert!(t.abs() < 1e-9 * c * swim_speed * swim_speed, "{t}");
        } else {
            assert!(met >= 10, "U = {swim_speed}: {met} links meet the stream");
            assert!((t - thrust).abs() < 1e-6 * thrust.abs(), "{t} vs {thrust}");
            assert!(swim_speed * t < 0.0, "U = {swim_speed}: thrust {t}");
            assert!(ws.powers.thrust < 0.0 && ws.powers.drag > 0.0);
            // The film's power into the water is zero (it is still): the stream's work on it,
            // -U T, is all dissipated.
            assert!((ws.powers.drag + ws.powers.thrust).abs() < 1e-6 * ws.powers.drag);
        }
    }
    // In still water the still film feels nothing.
    let (ws, _) = eval(&m, &y, Inputs::new(0.0, 0.0));
    assert!(
        ws.drag_force.iter().all(|&d| d < 1e-12 * c),
        "{:?}",
        ws.drag_force
    );
}

/// Mirror-exact rest angles and the mirrored servo reference, in a stream that is its own
/// mirror image: the drag on right link k is the drag on left link k of the mirrored run, and
/// the two links at the apex swap. (The right chain holds the cut link, so the apex's links
/// are right links n and n+1 in both runs.)
#[test]
fn mirrored_runs_give_mirrored_drag_link_by_link() {
    let p = Params::default();
    let p = Params {
        rest_l1: std::f64::consts::PI - p.rest_r1,
        ..p
    };
    let servo = Servo::default();
    let mirrored = Servo {
        amplitude: -servo.amplitude,
        ..servo
    };
    let mut a = Simulator::new(p.clone(), 1).unwrap();
    let mut b = Simulator::new(p, 1).unwrap();
    let n = a.model().film.n;
    // Link index in the mirrored run of each link of the first run.
    let image = |k: usize| match k {
        k if k < n - 1 => n + 1 + k,
        k if k == n - 1 => n,
        k if k == n => n - 1,
        k => k - (n + 1),
    };
    let (mut worst, mut fmax, mut worst_thrust) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..800 {
        let t = k as f64 * 1e-3;
        for (sim, s) in [(&mut a, &servo), (&mut b, &mirrored)] {
            sim.set_time(t);
            sim.set_swim_speed(0.05);
            let tau = s.torque(t, sim.state()[0], sim.state()[1]);
            sim.set_input(tau);
            sim.evaluate().unwrap();
        }
        let (wa, wb) = (a.workspace(), b.workspace());
        for (k, d) in wa.drag_force.iter().enumerate() {
            worst = worst.max((d - wb.drag_force[image(k)]).abs());
            fmax = fmax.max(*d);
        }
        let (ha, hb) = (wa.loads.hydro, wb.loads.hydro);
        worst_thrust = worst_thrust
            .max((ha[0] + hb[0]).abs())
            .max((wa.loads.thrust() - wb.loads.thrust()).abs());
        a.advance(1e-3).unwrap();
        b.advance(1e-3).unwrap();
    }
    eprintln!("mirror: drag {worst:e} N of {fmax:e} N, water force {worst_thrust:e} N");
    // Measured: 5.7e-10 N of 2.0e-2 N (the closure drift is not mirrored: model_symmetry.rs).
    assert!(fmax > 1e-3, "no drag to compare: {fmax:e} N");
    assert!(worst < 1e-6 * fmax, "drag not mirrored: {worst:e} N");
    assert!(
        worst_thrust < 1e-6 * fmax,
        "water force not mirrored: {worst_thrust:e} N"
    );
}

/// Each link's joint range is the set of joints whose angle moves its midpoint (a chain's link
/// k is carried by the chain's joints up to its own first joint): perturbing one joint at a
/// time in the kinematics alone says which.
#[test]
fn each_links_joint_range_is_the_joints_that_move_it() {
    let (m, states) = servo_states(Params::default(), 1, 0.3, 100);
    let f = &m.film;
    for (y, tau) in &states {
        let (ws, _) = eval(&m, y, Inputs::new(*tau, 0.05));
        let mids = |q: &[f64]| {
            let mut kin = Kinematics::new(f);
            film_kinematics(f, q, &mut kin);
            link_ends(f, &kin)
                .into_iter()
                .map(|(a, b)| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])])
                .collect::<Vec<V2>>()
        };
        let base = mids(&y[2..]);
        for j in 0..f.joints() {
            let mut q = y[2..].to_vec();
            q[j] += 1e-6;
            for (k, (a, b)) in mids(&q).iter().zip(&base).enumerate() {
                let moved = (a[0] - b[0]).hypot(a[1] - b[1]) > 1e-10;
                let link = &ws.links[k];
                let in_range = link.first_joint <= j && j <= link.last_joint;
                assert_eq!(
                    moved, in_range,
                    "link {k} ({}..={}), joint {j}",
                    link.first_joint, link.last_joint
                );
            }
        }
    }
}
