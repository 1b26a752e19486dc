//! Contact: a joint never tunnels through the plate, even when the fin is driven hard into a
//! stiff film; the penetration (and so the elastic force) is continuous, in fact 1-Lipschitz,
//! as a joint passes the fin tip's corner on its own side (MODEL.md's round cap).
//!
//! The chapter's penalty is soft (K_p = 300 N/m against contact forces of 0.3 N), so joints
//! routinely sink more than the half-thickness h into the 2h plate, past its mid-plane. There a
//! symmetric law (D = h - |t|) would flip the force and pull the joint through; the side-aware
//! law (D = h - sigma t) keeps pushing it back to its own side. Tunnelling means reaching the
//! far face (D >= 2h): that never happens, and the tests count the samples past the mid-plane
//! to show the side-aware law is what prevents it.

use lamfin::integrate::Simulator;
use lamfin::model::contact::{contact_geometry, normal_force};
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
        assert!(
            d.deepest > 5e-4,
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

#[test]
fn penetration_is_lipschitz_across_the_tip_corner() {
    let (l, h, kp) = (0.08, 0.001, 300.0);
    for theta in [std::f64::consts::FRAC_PI_2, 1.3, 1.9] {
        let e = unit(theta);
        let nn = [-e[1], e[0]];
        for (sigma, offset) in [(-1.0, -0.6 * h), (1.0, 0.6 * h), (-1.0, -0.2 * h)] {
            // A joint on its own side (sigma t < 0) moving along the fin past its tip.
            let path = |lam: f64| {
                let s = l - 0.5 * h + lam * h;
                [s * e[0] + offset * nn[0], s * e[1] + offset * nn[1]]
            };
            let steps = 20_000;
            let ds = h / steps as f64;
            let mut prev = contact_geometry(path(0.0), sigma, theta, l, h);
            for i in 1..=steps {
                let g = contact_geometry(path(i as f64 / steps as f64), sigma, theta, l, h);
                assert!(
                    (g.depth - prev.depth).abs() <= ds * (1.0 + 1e-9),
                    "jump in D at step {i}"
                );
                let df =
                    normal_force(kp, 0.1, g.depth, 0.0) - normal_force(kp, 0.1, prev.depth, 0.0);
                assert!(
                    df.abs() <= kp * ds * (1.0 + 1e-9),
                    "jump in force at step {i}"
                );
                let dn = (g.normal[0] - prev.normal[0]).hypot(g.normal[1] - prev.normal[1]);
                assert!(dn < 1e-3, "normal turns abruptly at step {i}: {dn}");
                prev = g;
            }
            assert!(prev.depth < contact_geometry(path(0.0), sigma, theta, l, h).depth);
        }
    }
}
