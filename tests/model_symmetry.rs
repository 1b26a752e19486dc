//! Mirror symmetry about the fin's rest axis (x -> -x): the mirrored reference gives the
//! mirrored trajectory. The right chain carries the extra cut link, so the comparison is of
//! the physical shape: joint Rk mirrors Lk (k = 1..n) and the apex mirrors itself.
//!
//! Eq. 18's base angles are not exact mirror images (92.86241 + 87.13760 = 180.00001 deg, the
//! chapter's rounding), which alone makes the runs differ by ~1e-7 rad once contacts start;
//! these tests use mirror-exact rest angles (`rest_l1 = pi - rest_r1`) to test the dynamics.

use lamfin::experiment::Experiment;
use lamfin::integrate::Simulator;
use lamfin::model::Params;
use lamfin::servo::Servo;

fn symmetric() -> Params {
    let p = Params::default();
    Params {
        rest_l1: std::f64::consts::PI - p.rest_r1,
        ..p
    }
}

#[test]
fn mirrored_reference_gives_mirrored_fin_and_film() {
    let servo = Servo::default();
    let mirrored = Servo {
        amplitude: -servo.amplitude,
        ..servo
    };
    let mut a = Simulator::new(symmetric(), 1).unwrap();
    let mut b = Simulator::new(symmetric(), 1).unwrap();
    let n = a.model().film.n;
    let (mut worst_fin, mut worst_film, mut worst_if, mut worst_tp) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut worst_load, mut base_seen) = (0.0f64, 0.0f64);
    for k in 0..1000 {
        let t = k as f64 * 1e-3;
        for (sim, s) in [(&mut a, &servo), (&mut b, &mirrored)] {
            sim.set_time(t);
            let tau = s.torque(t, sim.state()[0], sim.state()[1]);
            sim.set_input(tau);
            sim.evaluate().unwrap();
        }
        let c = std::f64::consts::FRAC_PI_2;
        worst_fin = worst_fin.max(((a.state()[0] - c) + (b.state()[0] - c)).abs());
        let (ka, kb) = (&a.workspace().kin, &b.workspace().kin);
        for i in 0..n {
            let (r, l) = (ka.right[i], kb.left[i]);
            worst_film = worst_film.max((r[0] + l[0]).abs()).max((r[1] - l[1]).abs());
            let (l, r) = (ka.left[i], kb.right[i]);
            worst_film = worst_film.max((r[0] + l[0]).abs()).max((r[1] - l[1]).abs());
        }
        let (pa, pb) = (ka.right[n], kb.right[n]);
        worst_film = worst_film
            .max((pa[0] + pb[0]).abs())
            .max((pa[1] - pb[1]).abs());
        let (ia, ib) = (
            a.workspace().fin.inertia_fluid,
            b.workspace().fin.inertia_fluid,
        );
        worst_if = worst_if.max((ia - ib).abs() / ia);
        let dtp = (a.workspace().fin.tau_p + b.workspace().fin.tau_p).abs();
        worst_tp = worst_tp.max(dtp);
        // Loads on the body: the right base's reaction mirrors the left base's (the cut, and
        // so the closure reaction, sits in the right chain: a wrong sign shows here), and all
        // loads sum to the water's force on the film.
        let (la, lb) = (a.workspace().loads, b.workspace().loads);
        for (x, y) in [
            (la.base_right, lb.base_left),
            (la.base_left, lb.base_right),
            (la.pivot, lb.pivot),
            (la.hydro, lb.hydro),
        ] {
            worst_load = worst_load.max((x[0] + y[0]).abs()).max((x[1] - y[1]).abs());
        }
        for c in 0..2 {
            let sum = la.pivot[c] + la.base_right[c] + la.base_left[c];
            assert!(
                (sum - la.hydro[c]).abs() < 1e-12,
                "loads do not sum to the water's force"
            );
        }
        base_seen = base_seen.max(la.base_right[0].abs());
        a.advance(1e-3).unwrap();
        b.advance(1e-3).unwrap();
    }
    eprintln!("mirror: fin {worst_fin:e} rad, film {worst_film:e} m, I_F {worst_if:e} relative, tau_p {worst_tp:e} N m");
    // What is not mirrored is the closure drift: the Baumgarte correction acts on the
    // residual as the cut-link parametrisation measures it, so the shapes may differ by the
    // size of the residual, and I_F by that over the film's narrowest half-width (5 mm).
    let drift = a.closure_max() + b.closure_max();
    eprintln!(
        "closure residuals: {:e} {:e} m",
        a.closure_max(),
        b.closure_max()
    );
    // Measured: 2.8e-9 m (the two runs together), set by the start-up stroke.
    assert!(drift < 1e-8, "closure drift {drift:e} m");
    assert!(
        worst_film < 2.0 * drift + 1e-15,
        "film shapes not mirrored: {worst_film:e} m"
    );
    assert!(
        worst_if < 4.0 * drift / 0.005,
        "fluid inertia differs: {worst_if:e}"
    );
    assert!(
        worst_fin < 1e-9,
        "fin angles not mirrored: {worst_fin:e} rad"
    );
    assert!(
        worst_tp < 1e-9,
        "contact torques not opposite: {worst_tp:e} N m"
    );
    eprintln!("loads: mirror {worst_load:e} N, largest base reaction {base_seen:e} N");
    assert!(
        base_seen > 0.05,
        "the film's bases should carry load ({base_seen:e} N)"
    );
    assert!(
        worst_load < 1e-6 * base_seen,
        "loads on the body not mirrored: {worst_load:e} N"
    );
}

#[test]
fn mirrored_experiment_has_mirrored_figures() {
    let exp = Experiment {
        params: symmetric(),
        t_end: 1.0,
        ..Experiment::default()
    };
    let mirrored = Experiment {
        servo: Servo {
            amplitude: -exp.servo.amplitude,
            ..exp.servo
        },
        ..exp.clone()
    };
    let (a, b) = (exp.run().unwrap().summary, mirrored.run().unwrap().summary);
    assert!((a.amplitude_max_deg + b.amplitude_min_deg).abs() < 1e-6);
    assert!((a.amplitude_min_deg + b.amplitude_max_deg).abs() < 1e-6);
    assert!((a.peak_contact_force - b.peak_contact_force).abs() < 1e-8);
}
