//! A film too stiff for the integration step: the diagnosis of a failed simulation and its
//! remedy (the largest stable step at this film, the stiffest film at this step). One text for
//! the library's experiment, the CLI and the FMU's Co-Simulation.

use super::SimError;
use crate::model::{Integrator, Params, GF_CM2};
use crate::text::Sig3;
use std::fmt;

/// Largest stiffness number `2 EI h / (l b)` (h the internal step, l and b the chapter's link
/// length and joint damping) at which the fixed-step integrators stay stable on the film.
///
/// The film is massless: its joint angles follow a first-order relaxation whose fastest rate
/// grows as k / b = 2 EI / (l b), and an explicit Runge-Kutta method of order 4 is stable only
/// for h |lambda| <= 2.785 (its stability interval): the limit below puts the fastest rate at
/// about k / (2 b). Measured by bisection on EI over a 3 s
/// run: RK-Gill 5.54, RK4 5.51, the same at h = 1 ms and 0.1 ms (so EI h at the limit is a
/// constant), at refinement 1 and 2 (the per-joint k and b both scale as m), and with b
/// doubled (the limit doubles). Beyond it the film's angles oscillate with growing amplitude
/// from the first step: the run fails on the loop closure or a folded joint.
pub const FIXED_STEP_STIFFNESS_LIMIT: f64 = 5.5;

/// The same number for dopri5's first trial step (of `dt`): beyond it the trial step folds a
/// film joint, which fails the run (a model error in a trial stage is not a step rejection).
/// Measured: 3010 at dt = 1 ms (EI 3.07e7 gf cm^2), between 2940 and 5880 at 0.1 ms. Below
/// it dopri5 runs, but its steps are bounded by the same stability (it is explicit too): at
/// EI = 3e8 gf cm^2 it takes 17 s for 0.05 s of motion.
pub const DOPRI5_STIFFNESS_LIMIT: f64 = 3000.0;

/// Share of a limit above which a failure is put down to the film's stiffness: the limits are
/// measured, so a margin of 10 %.
const MARGIN: f64 = 0.9;

/// The stiffness number `2 EI h / (l b)` of the film at internal step `h` (l and b the
/// chapter's link length and joint damping; refinement scales k and b alike).
pub fn stiffness_number(p: &Params, h: f64) -> f64 {
    2.0 * p.ei * h / (p.link_length * p.joint_damping)
}

/// The stability limit of an integrator's stiffness number.
pub fn stiffness_limit(integrator: Integrator) -> f64 {
    match integrator {
        Integrator::Dopri5 => DOPRI5_STIFFNESS_LIMIT,
        _ => FIXED_STEP_STIFFNESS_LIMIT,
    }
}

/// A simulation that failed with a film too stiff for its step: the failure and what to change.
#[derive(Debug, Clone, PartialEq)]
pub struct TooStiff {
    /// The failure.
    pub cause: SimError,
    /// The integrator.
    pub integrator: Integrator,
    /// Flexural rigidity asked for [gf cm^2].
    pub ei_gfcm2: f64,
    /// Internal step used [s].
    pub step: f64,
    /// Largest stable EI at this step [gf cm^2].
    pub ei_limit_gfcm2: f64,
    /// Largest stable step at this EI [s].
    pub step_limit: f64,
}

impl TooStiff {
    /// The failure `cause` of a run of `params` in internal steps of `step` (the largest step,
    /// for dopri5), put down to the film's stiffness when its stiffness number is near the
    /// integrator's limit or past it; None when it is not (the failure is something else).
    pub fn diagnose(params: &Params, step: f64, cause: &SimError) -> Option<TooStiff> {
        if matches!(cause, SimError::BadStep { .. }) {
            return None;
        }
        let limit = stiffness_limit(params.integrator);
        let number = stiffness_number(params, step);
        if number.is_nan() || number <= MARGIN * limit {
            return None;
        }
        let ratio = limit / number;
        Some(TooStiff {
            cause: cause.clone(),
            integrator: params.integrator,
            ei_gfcm2: params.ei / GF_CM2,
            step,
            ei_limit_gfcm2: params.ei / GF_CM2 * ratio,
            step_limit: step * ratio,
        })
    }
}

impl fmt::Display for TooStiff {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let TooStiff {
            cause,
            integrator,
            ei_gfcm2,
            step,
            ei_limit_gfcm2,
            step_limit,
        } = self;
        match integrator {
            Integrator::Dopri5 => write!(
                f,
                "{cause}: the film (EI = {} gf cm^2) is too stiff for dopri5's first trial step \
                 of dt_internal = {step} s, and a trial step that folds the film fails the run: \
                 give dt_internal <= {step_limit:.2e} s \
                 (2 EI dt / (link_length joint_damping) <= {DOPRI5_STIFFNESS_LIMIT})",
                Sig3(*ei_gfcm2),
            ),
            _ => write!(
                f,
                "{cause}: the film is too stiff for {} steps of {step} s (EI = {} gf cm^2, \
                 stable up to about {ei_limit} gf cm^2 at this step: \
                 2 EI dt / (link_length joint_damping) <= {FIXED_STEP_STIFFNESS_LIMIT}); give \
                 dt_internal <= {step_limit:.2e} s, or EI <= {ei_limit} gf cm^2",
                integrator.name(),
                Sig3(*ei_gfcm2),
                ei_limit = Sig3(*ei_limit_gfcm2),
            ),
        }
    }
}
