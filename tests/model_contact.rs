//! Contact: a joint never tunnels through the plate, even when the fin is driven hard into a
//! stiff film; the penetration D of the side-aware stadium is C1 everywhere (values and
//! gradients continuous across the ends of the plate, on both sides of the mid-plane), its
//! normal is exactly -grad D, and the physics applies the one penalty law of `Penalty`.
//!
//! The chapter's penalty is soft (K_p = 300 N/m against contact forces of 0.3 N), so joints
//! routinely sink more than the half-thickness h into the 2h plate, past its mid-plane. There a
//! symmetric law (D = h - |t|) would flip the force and pull the joint through; the side-aware
//! law (D = h - sigma t) keeps pushing it back to its own side. Tunnelling means reaching the
//! far face (D >= 2h): that never happens, and the tests count the samples past the mid-plane
//! to show the side-aware law is what prevents it.

use lamfin::integrate::Simulator;
use lamfin::model::contact::{contact_geometry, fin_rate_factor, ContactGeom, Penalty};
use lamfin::model::params::PROTOTYPE_EI_GFCM2;
use lamfin::model::vec2::{dot, unit};
use lamfin::model::Params;
use lamfin::servo::Servo;

/// What the contact law did over a run.
#[derive(Debug, Default)]
struct Depths {
    /// Deepest penetration of a joint on the plate's span [m].
    deepest: f64,
    /// Joint-samples past the plate's mid-plane (D > h).
    past_mid_plane: usize,
}

/// Runs the servo against the film, then holds the fin at the centre for `settle` seconds.
/// At every millisecond, every joint on the plate's span that touches is pushed toward its
/// own side, however deep it is. After the settling, every joint is back on its own side.
fn run_against_film(params: Params, servo: Servo, t_drive: f64, settle: f64) -> Depths {
    let mut sim = Simulator::new(params.clone(), 1).unwrap();
    let f = sim.model().film.clone();
    let h = params.fin_half_thickness;
    let mut d = Depths::default();
    let center = Servo {
        amplitude: 0.0,
        ..servo
    };
    let steps = ((t_drive + settle) / 1e-3).round() as usize;
    for k in 0..steps {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        let s = if t < t_drive { &servo } else { &center };
        let tau = s.torque(t, sim.state()[0], sim.state()[1]);
        sim.set_input(tau);
        let theta = sim.state()[0];
        let ws = sim.evaluate().unwrap();
        let e = unit(theta);
        let nn = [-e[1], e[0]];
        for j in 0..f.joints() {
            let c = ws.contacts[j];
            let on_span = (0.0..=params.fin_length).contains(&dot(ws.kin.joint(&f, j), e));
            if !on_span || c.depth <= 0.0 {
                continue;
            }
            let sigma = if f.is_right(j) { -1.0 } else { 1.0 };
            assert!(
                dot(c.normal, nn) * sigma > 0.999,
                "t = {t}: joint {j} at D = {:e} m is pushed toward the other side",
                c.depth
            );
            if c.depth > h {
                d.past_mid_plane += 1;
            }
            d.deepest = d.deepest.max(c.depth);
        }
        sim.advance(1e-3).unwrap();
    }
    let ws = sim.evaluate().unwrap();
    for j in 0..f.joints() {
        assert!(
            ws.contacts[j].depth < h,
            "joint {j} stayed on the wrong side of the plate (D = {:e} m)",
            ws.contacts[j].depth
        );
    }
    d
}

#[test]
fn no_joint_tunnels_in_the_chapter_experiment() {
    for ei in [PROTOTYPE_EI_GFCM2, 314.0] {
        let d = run_against_film(Params::with_ei_gfcm2(ei), Servo::default(), 1.5, 0.5);
        eprintln!("EI {ei}: {d:?}");
        // The far face is never reached with the chapter's servo.
        assert!(
            d.deepest < 2e-3,
            "EI {ei}: a joint reached the far face: {d:?}"
        );
        // The stadium law measures 0.78 mm (3.14) and 0.48 mm (314): the fin presses.
        assert!(
            d.deepest > 2.5e-4,
            "EI {ei}: the fin should press the film: {d:?}"
        );
    }
}

#[test]
fn no_joint_tunnels_when_driven_hard_into_a_stiff_film() {
    // 25 deg at 3 Hz with 5x the torque into a film 100x the prototype's: the soft penalty
    // lets joints sink through the whole plate, and the side-aware law still brings every
    // one of them back to its own side.
    let servo = Servo {
        amplitude: 25f64.to_radians(),
        frequency: 3.0,
        tau_max: 0.3,
        ..Servo::default()
    };
    let params = Params {
        tau_max: 0.3,
        ..Params::with_ei_gfcm2(314.0)
    };
    let d = run_against_film(params, servo, 1.0, 1.0);
    eprintln!("driven hard: {d:?}");
    assert!(d.past_mid_plane > 10 && d.deepest > 2e-3, "{d:?}");
}

const L: f64 = 0.08;
const H: f64 = 0.001;

/// A point at fin-frame coordinates (s along the fin, v across it toward side sigma).
fn at(theta: f64, sigma: f64, s: f64, v: f64) -> [f64; 2] {
    let e = unit(theta);
    let w = [-sigma * e[1], sigma * e[0]];
    [s * e[0] + v * w[0], s * e[1] + v * w[1]]
}

fn geom(theta: f64, sigma: f64, p: [f64; 2]) -> ContactGeom {
    contact_geometry(p, sigma, theta, L, H)
}

/// Central-difference gradient of D in p (step 1e-7 m: D's curvature is at most ~3/r).
fn grad_fd(theta: f64, sigma: f64, p: [f64; 2]) -> [f64; 2] {
    let d = 1e-7;
    let f = |q: [f64; 2]| geom(theta, sigma, q).depth;
    [
        (f([p[0] + d, p[1]]) - f([p[0] - d, p[1]])) / (2.0 * d),
        (f([p[0], p[1] + d]) - f([p[0], p[1] - d])) / (2.0 * d),
    ]
}

/// Points in every region of the stadium: the plate, both end caps, on both sides and on the
/// mid-plane, near and far.
fn sample_points() -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    for s in [
        -2.5e-3,
        -7e-4,
        -1e-4,
        1e-4,
        0.02,
        0.079,
        L + 1e-4,
        L + 7e-4,
        L + 2.5e-3,
    ] {
        for v in [-2.5e-3, -1.3e-3, -4e-4, -3e-5, 3e-5, 4e-4, 1.3e-3, 2.5e-3] {
            pts.push((s, v));
        }
    }
    pts
}

#[test]
fn the_normal_is_minus_the_gradient_of_the_penetration_everywhere() {
    for theta in [std::f64::consts::FRAC_PI_2, 1.3, 1.9, -2.6] {
        for sigma in [-1.0, 1.0] {
            for (s, v) in sample_points() {
                let p = at(theta, sigma, s, v);
                let g = geom(theta, sigma, p);
                let fd = grad_fd(theta, sigma, p);
                for a in 0..2 {
                    assert!(
                        (g.normal[a] + fd[a]).abs() < 1e-6,
                        "theta {theta} sigma {sigma} (s, v) = ({s}, {v}): n = {:?}, -grad D = {:?}",
                        g.normal,
                        [-fd[0], -fd[1]]
                    );
                }
                // The normal's Jacobian, against central differences of the normal.
                let d = 1e-8;
                for b in 0..2 {
                    let (mut pp, mut pm) = (p, p);
                    pp[b] += d;
                    pm[b] -= d;
                    let (np, nm) = (geom(theta, sigma, pp).normal, geom(theta, sigma, pm).normal);
                    for a in 0..2 {
                        let fd = (np[a] - nm[a]) / (2.0 * d);
                        let exact = g.normal_jacobian[a][b];
                        assert!(
                            (exact - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                            "theta {theta} sigma {sigma} (s, v) = ({s}, {v}): dn{a}/dp{b} = {exact}, FD {fd}"
                        );
                    }
                }
                // Symmetric (it is minus a Hessian), and the mirror image on the other side.
                assert_eq!(g.normal_jacobian[0][1], g.normal_jacobian[1][0]);
                let m = geom(theta, -sigma, at(theta, -sigma, s, v));
                assert!((m.depth - g.depth).abs() < 1e-15, "{m:?} vs {g:?}");
            }
        }
    }
}

/// The closed forms on each piece, at a few points: the plate h - v, the round cap h - r,
/// the far-side cap h - (u^2 - v^2)/r.
#[test]
fn the_three_laws_on_their_pieces() {
    let theta = 1.2;
    for sigma in [-1.0, 1.0] {
        let d = |s: f64, v: f64| geom(theta, sigma, at(theta, sigma, s, v)).depth;
        let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        close(d(0.03, 4e-4), H - 4e-4);
        close(d(0.03, -4e-4), H + 4e-4);
        close(d(0.0, -2e-3), H + 2e-3);
        close(d(L, -2e-3), H + 2e-3);
        let (u, v) = (3e-4, 4e-4);
        close(d(L + u, v), H - 5e-4);
        close(d(-u, v), H - 5e-4);
        close(d(L + u, -v), H - (u * u - v * v) / 5e-4);
        close(d(-u, -v), H - (u * u - v * v) / 5e-4);
        // On the far-side caps the normal is longer than 1: |n|^2 = cos^2 2a + 4 sin^2 2a.
        let g = geom(theta, sigma, at(theta, sigma, L + u, -v));
        let (c2, s2) = ((u * u - v * v) / 25e-8, 2.0 * u * -v / 25e-8);
        assert!((g.normal[0].hypot(g.normal[1]) - (c2 * c2 + 4.0 * s2 * s2).sqrt()).abs() < 1e-12);
        // At the tip's centre on the mid-plane (wherever rounding puts it), D = h and the
        // normal points to the own side or along the fin: it never pulls the joint across.
        let c = geom(theta, sigma, at(theta, sigma, L, 0.0));
        close(c.depth, H);
        let w = at(theta, sigma, 0.0, 1.0);
        assert!(c.normal[0] * w[0] + c.normal[1] * w[1] >= -1e-12, "{c:?}");
    }
}

/// D and its gradient are continuous across s = L and s = 0, on both sides of the
/// mid-plane, and across v = 0 on the caps: the law's first version lacked (docs/model.md).
#[test]
fn penetration_is_c1_across_the_ends_of_the_plate_and_the_mid_plane() {
    let eps = 1e-12;
    for theta in [std::f64::consts::FRAC_PI_2, 1.3, 1.9] {
        for sigma in [-1.0, 1.0] {
            let crossings: Vec<((f64, f64), (f64, f64))> = [-9e-4, -3e-4, 3e-4, 9e-4]
                .iter()
                .flat_map(|&v| [((L - eps, v), (L + eps, v)), ((eps, v), (-eps, v))])
                .chain(
                    [1e-4, 6e-4, 1.5e-3]
                        .iter()
                        .flat_map(|&u| [((L + u, eps), (L + u, -eps)), ((-u, eps), (-u, -eps))]),
                )
                .collect();
            for ((s0, v0), (s1, v1)) in crossings {
                let (p0, p1) = (at(theta, sigma, s0, v0), at(theta, sigma, s1, v1));
                let (g0, g1) = (geom(theta, sigma, p0), geom(theta, sigma, p1));
                assert!(
                    (g0.depth - g1.depth).abs() < 1e-11,
                    "D jumps at ({s0}, {v0}): {} vs {}",
                    g0.depth,
                    g1.depth
                );
                let dn = (g0.normal[0] - g1.normal[0]).hypot(g0.normal[1] - g1.normal[1]);
                assert!(
                    dn < 1e-7,
                    "n jumps at ({s0}, {v0}): {:?} vs {:?}",
                    g0.normal,
                    g1.normal
                );
                // The one-sided finite-difference gradients agree too.
                let (f0, f1) = (grad_fd(theta, sigma, p0), grad_fd(theta, sigma, p1));
                assert!(
                    (f0[0] - f1[0]).hypot(f0[1] - f1[1]) < 1e-3,
                    "{f0:?} vs {f1:?}"
                );
            }
        }
    }
}

/// Along any path the penetration moves at most |grad D| <= 2 per unit length (1 on the plate
/// and the own-side caps), and the normal turns smoothly: a joint sliding past the tip or the
/// pivot, on either side of the mid-plane, feels no jump.
#[test]
fn penetration_is_lipschitz_along_paths_past_both_ends() {
    let pen = Penalty { kp: 300.0, bp: 0.1 };
    for theta in [std::f64::consts::FRAC_PI_2, 1.3, 1.9] {
        for sigma in [-1.0, 1.0] {
            for v in [-6e-4, -2e-4, 2e-4, 6e-4] {
                for (s_start, lip) in [(L - 0.5 * H, 2.0), (0.5 * H, 2.0)] {
                    let dir = if s_start > 0.01 { 1.0 } else { -1.0 };
                    let path = |lam: f64| at(theta, sigma, s_start + dir * lam * H, v);
                    let steps = 20_000;
                    let ds = H / steps as f64;
                    let mut prev = geom(theta, sigma, path(0.0));
                    for i in 1..=steps {
                        let g = geom(theta, sigma, path(i as f64 / steps as f64));
                        assert!(
                            (g.depth - prev.depth).abs() <= lip * ds * (1.0 + 1e-9),
                            "jump in D at step {i}"
                        );
                        let df = pen.force(g.depth, 0.0) - pen.force(prev.depth, 0.0);
                        assert!(df.abs() <= lip * pen.kp * ds * (1.0 + 1e-9));
                        let dn = (g.normal[0] - prev.normal[0]).hypot(g.normal[1] - prev.normal[1]);
                        assert!(dn < 1e-2, "normal turns abruptly at step {i}: {dn}");
                        prev = g;
                    }
                    // Moving off the plate's end goes out of (or less deep into) contact.
                    assert!(prev.depth < geom(theta, sigma, path(0.0)).depth);
                }
            }
        }
    }
}

/// dD/dtheta at a fixed joint is (p x n)_z, the fin-rate factor the rate solve uses.
#[test]
fn fin_rate_factor_is_the_angle_derivative_of_the_penetration() {
    for sigma in [-1.0, 1.0] {
        for (s, v) in sample_points() {
            let theta = 1.4;
            let p = at(theta, sigma, s, v);
            let d = 1e-7;
            let fd = (contact_geometry(p, sigma, theta + d, L, H).depth
                - contact_geometry(p, sigma, theta - d, L, H).depth)
                / (2.0 * d);
            let exact = fin_rate_factor(p, &geom(theta, sigma, p));
            assert!((fd - exact).abs() < 1e-8, "({s}, {v}): {exact} vs FD {fd}");
        }
    }
}

/// The physics applies exactly `Penalty`: every touching joint's force is
/// `Penalty::force(D, dD/dt)`, the fin's torque and force are the reactions at the joints, and
/// the reported magnitude is `fn |n|`.
#[test]
fn the_physics_applies_the_penalty_law() {
    let params = Params::with_ei_gfcm2(31.4);
    let mut sim = Simulator::new(params.clone(), 1).unwrap();
    let servo = Servo::default();
    let pen = Penalty {
        kp: params.contact_stiffness,
        bp: params.contact_damping,
    };
    let mut touching = 0;
    let f = sim.model().film.clone();
    for k in 0..400 {
        let t = k as f64 * 1e-3;
        sim.set_time(t);
        sim.set_input(servo.torque(t, sim.state()[0], sim.state()[1]));
        let ws = sim.evaluate().unwrap();
        let (mut tau, mut force) = (0.0, [0.0, 0.0]);
        for j in 0..f.joints() {
            let c = ws.contacts[j];
            let expect = pen.force(c.depth, ws.depth_rate[j]);
            assert_eq!(ws.contact_fn[j], expect, "joint {j} at t = {t}");
            let len = c.normal[0].hypot(c.normal[1]);
            assert!((ws.contact_force[j] - expect * len).abs() <= 1e-15 * (1.0 + expect));
            if expect > 0.0 {
                touching += 1;
            }
            let p = ws.kin.joint(&f, j);
            tau -= expect * fin_rate_factor(p, &c);
            force = [
                force[0] - expect * c.normal[0],
                force[1] - expect * c.normal[1],
            ];
        }
        assert!(
            (ws.fin.tau_p - tau).abs() < 1e-15,
            "{} vs {tau}",
            ws.fin.tau_p
        );
        assert!((ws.fin.contact_force[0] - force[0]).abs() < 1e-14);
        assert!((ws.fin.contact_force[1] - force[1]).abs() < 1e-14);
        sim.advance(1e-3).unwrap();
    }
    assert!(touching > 100, "the fin should press the film: {touching}");
}
