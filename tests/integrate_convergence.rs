//! Step convergence of the chapter's experiment: RK-Gill at 1 ms against 0.125 ms, RK4 and
//! the adaptive Dormand-Prince against each other, and all of them toward one solution.
//!
//! Tolerances: the penalty force jumps by B_p dD/dt when a joint comes into contact, and the
//! fixed-step methods do not locate those instants, so a step that straddles an onset takes
//! an O(h) error in the fin rate (and O(h^2) in its angle) whose size depends on where in
//! the step the onset falls. The largest differences are in the first stroke (t = 0.05 to
//! 0.15 s: saturated torque, fast contacts). Measured at 1 ms: |dtheta| 6.6e-6 rad
//! (3.8e-4 deg), |domega| 5.7e-4 rad/s. The bounds below are 3x those: far below what any
//! figure shows (amplitudes are quoted to 1e-3 deg), and the third test shows that the
//! methods converge to one solution when the steps shrink or the adaptive method resolves
//! the onsets.

use lamfin::experiment::{Experiment, Run};
use lamfin::model::{Integrator, Params};

fn run(integrator: Integrator, dt: f64, rtol: f64, t_end: f64) -> Run {
    Experiment {
        params: Params {
            integrator,
            dt,
            rtol,
            atol: 1e-3 * rtol,
            ..Params::default()
        },
        t_end,
        ..Experiment::default()
    }
    .run()
    .unwrap()
}

/// Largest difference of theta [rad] and of the fin rate [rad/s] over matching samples.
fn max_diff(a: &Run, b: &Run) -> (f64, f64) {
    assert_eq!(a.samples.len(), b.samples.len());
    a.samples
        .iter()
        .zip(&b.samples)
        .fold((0.0, 0.0), |(dt, dw), (x, y)| {
            assert_eq!(x.t, y.t);
            (
                dt.max((x.theta - y.theta).abs()),
                dw.max((x.omega - y.omega).abs()),
            )
        })
}

const THETA_TOL: f64 = 2e-5;
const OMEGA_TOL: f64 = 2e-3;

#[test]
fn rk_gill_at_1ms_agrees_with_0_125ms() {
    let coarse = run(Integrator::RkGill, 1e-3, 1e-6, 3.0);
    let fine = run(Integrator::RkGill, 1.25e-4, 1e-6, 3.0);
    let (dth, dom) = max_diff(&coarse, &fine);
    eprintln!("RK-Gill 1 ms vs 0.125 ms: max |dtheta| = {dth:e} rad, max |domega| = {dom:e} rad/s");
    assert!(dth < THETA_TOL, "theta differs by {dth:e} rad");
    assert!(dom < OMEGA_TOL, "omega differs by {dom:e} rad/s");
}

#[test]
fn rk4_and_adaptive_agree() {
    let rk4 = run(Integrator::Rk4, 1e-3, 1e-6, 3.0);
    let dp = run(Integrator::Dopri5, 1e-3, 1e-6, 3.0);
    let (dth, dom) = max_diff(&rk4, &dp);
    eprintln!(
        "RK4 1 ms vs DOPRI5 (rtol 1e-6): max |dtheta| = {dth:e} rad, max |domega| = {dom:e} rad/s; DOPRI5 {} steps, {} rejected",
        dp.summary.stats.steps, dp.summary.stats.rejected
    );
    assert!(dth < THETA_TOL, "theta differs by {dth:e} rad");
    assert!(dom < OMEGA_TOL, "omega differs by {dom:e} rad/s");
}

#[test]
fn methods_converge_to_one_solution_through_the_first_stroke() {
    // 0.3 s holds the first stroke's contact onsets, where the differences above peak.
    let t = 0.3;
    let reference = run(Integrator::RkGill, 1e-3 / 64.0, 1e-6, t);
    let adaptive = run(Integrator::Dopri5, 1e-3, 1e-9, t);
    let (d_ad, _) = max_diff(&adaptive, &reference);
    let (d_1, _) = max_diff(&run(Integrator::RkGill, 1e-3, 1e-6, t), &reference);
    let (d_8, _) = max_diff(&run(Integrator::RkGill, 1.25e-4, 1e-6, t), &reference);
    eprintln!(
        "vs RK-Gill at 1/64 ms: DOPRI5 rtol 1e-9 {d_ad:e} rad, RK-Gill 1 ms {d_1:e} rad, 0.125 ms {d_8:e} rad"
    );
    // Measured: 8.7e-8, 6.1e-6 and 5.7e-7 rad.
    assert!(
        d_ad < 5e-7,
        "adaptive and fine fixed-step solutions differ by {d_ad:e} rad"
    );
    assert!(
        d_8 * 4.0 < d_1,
        "RK-Gill does not converge: {d_1:e} -> {d_8:e} rad"
    );
}

#[test]
fn adaptive_method_locates_contact_onsets() {
    // Dormand-Prince steps to each contact onset instead of straddling the force's jump, so
    // a loose tolerance already matches a tight one. Measured: 2.8e-7 rad between rtol 1e-5
    // and 1e-9 with onsets located (6.1e-8 with the plate-and-round-cap law, whose corner
    // joints did not reach the stiffer far-side caps).
    let t = 0.3;
    let loose = Experiment {
        params: Params {
            integrator: Integrator::Dopri5,
            rtol: 1e-5,
            atol: 1e-8,
            ..Params::default()
        },
        t_end: t,
        ..Experiment::default()
    };
    let mut sim = lamfin::integrate::Simulator::new(loose.params.clone(), 1).unwrap();
    sim.set_input(0.0588);
    sim.advance(0.1).unwrap();
    assert!(sim.located_onsets() > 0, "no contact onset was located");
    let tight = run(Integrator::Dopri5, 1e-3, 1e-9, t);
    let (d, _) = max_diff(&loose.run().unwrap(), &tight);
    eprintln!("DOPRI5 rtol 1e-5 vs 1e-9 with onsets located: {d:e} rad; {} onsets in 0.1 s of full torque", sim.located_onsets());
    assert!(
        d < 6e-7,
        "loose and tight adaptive solutions differ by {d:e} rad"
    );
}
