//! The chapter's experiment (Section 4): the servo drives the plant at a fixed control period
//! (sample and hold, as an FMU co-simulation master does), and the figures of the run.

use crate::integrate::stiffness::stiffness_number;
pub use crate::integrate::stiffness::{
    TooStiff, DOPRI5_STIFFNESS_LIMIT, FIXED_STEP_STIFFNESS_LIMIT,
};
use crate::integrate::{Energy, SimError, Simulator, Stats};
use crate::model::{ParamError, Params, Powers, GF_CM2};
use crate::servo::Servo;
use std::fmt;

/// The chapter's three films, EI in gf cm^2.
#[allow(clippy::approx_constant)] // 3.14 gf cm^2 is the prototype's film, not pi
pub const CHAPTER_FILMS_GFCM2: [f64; 3] = [3.14, 31.4, 314.0];

/// Settings of one experiment run.
#[derive(Debug, Clone, PartialEq)]
pub struct Experiment {
    /// Plant parameters.
    pub params: Params,
    /// Film refinement factor m.
    pub refine: usize,
    /// The servo.
    pub servo: Servo,
    /// Duration [s] (3).
    pub t_end: f64,
    /// Servo period: the torque is computed at these instants and held [s] (0.001).
    pub control_period: f64,
    /// Start of the window the amplitude, tracking, saturation and thrust figures are taken
    /// over [s] (0.5: the motion is periodic from the second cycle at 2 Hz).
    pub window_start: f64,
    /// Swimming speed of the body toward -y, held over the run [m/s] (0: held in still
    /// water; negative: backing up).
    pub swim_speed: f64,
}

impl Default for Experiment {
    fn default() -> Self {
        Experiment {
            params: Params::default(),
            refine: 1,
            servo: Servo::default(),
            t_end: 3.0,
            control_period: 1e-3,
            window_start: 0.5,
            swim_speed: 0.0,
        }
    }
}

/// One sample of the run, at a control instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// Fin angle [rad].
    pub theta: f64,
    /// Fin rate [rad/s].
    pub omega: f64,
    /// Reference angle [rad].
    pub theta_d: f64,
    /// Servo command (saturated) [N m].
    pub tau_a: f64,
    /// Whether the PD torque was at the limit.
    pub saturated: bool,
    /// Contact torque on the fin [N m].
    pub tau_p: f64,
    /// Fluid inertia [kg m^2].
    pub inertia_fluid: f64,
    /// Largest joint contact force now [N].
    pub contact_force_max: f64,
    /// Thrust on the body, `-F_hydro_y - F_reactive_y` [N].
    pub thrust: f64,
    /// The reactive part of the thrust, `-F_reactive_y` (0 at k_A = 0) [N].
    pub thrust_reactive: f64,
    /// Closure residual [m].
    pub closure: f64,
    /// Power flows [W].
    pub powers: Powers,
}

/// The figures of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// EI [gf cm^2].
    pub ei_gfcm2: f64,
    /// Largest theta - pi/2 in the window [deg].
    pub amplitude_max_deg: f64,
    /// Smallest theta - pi/2 in the window [deg].
    pub amplitude_min_deg: f64,
    /// RMS of theta_d - theta in the window [deg].
    pub rms_tracking_error_deg: f64,
    /// Fraction of control instants in the window at which the torque saturates.
    pub saturation_fraction: f64,
    /// Time mean of the thrust over the window (trapezoidal rule on the control instants;
    /// over whole cycles, the cycle mean) [N].
    pub mean_thrust: f64,
    /// The same mean of the reactive part of the thrust (0 at k_A = 0) [N].
    pub mean_thrust_reactive: f64,
    /// Largest joint contact force over the run [N].
    pub peak_contact_force: f64,
    /// Smallest I_F over the run [kg m^2].
    pub inertia_fluid_min: f64,
    /// Largest I_F over the run [kg m^2].
    pub inertia_fluid_max: f64,
    /// Largest closure residual over the run (every internal step) [m].
    pub closure_max: f64,
    /// Start of the window the amplitude, tracking, saturation and thrust figures were taken
    /// over [s]: [`Experiment::window_start`], or 0 (the whole run) for a run that ends before
    /// it.
    pub window_start: f64,
    /// Energy account at the end [J].
    pub energy: Energy,
    /// Integration counters.
    pub stats: Stats,
}

/// A run: every sample and the summary.
#[derive(Debug, Clone)]
pub struct Run {
    /// Samples at every control instant, t = 0 .. t_end.
    pub samples: Vec<Sample>,
    /// The figures.
    pub summary: Summary,
    /// Stored energy at the start and at the end [J].
    pub stored_energy: (f64, f64),
}

/// Why a run could not be done.
#[derive(Debug, Clone, PartialEq)]
pub enum RunError {
    /// Parameters refused.
    Params(ParamError),
    /// The simulation failed.
    Sim(SimError),
    /// Experiment settings out of range.
    Settings(String),
    /// The simulation failed with a film too stiff for the step: the cause, and what to change.
    TooStiff(TooStiff),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunError::Params(e) => write!(f, "{e}"),
            RunError::Sim(e) => write!(f, "simulation failed {e}"),
            RunError::Settings(s) => write!(f, "{s}"),
            RunError::TooStiff(e) => write!(
                f,
                "simulation failed {e} (on the command line: --dt, --ei-gfcm2)"
            ),
        }
    }
}

impl std::error::Error for RunError {}

impl Experiment {
    /// The chapter's experiment for a film of flexural rigidity `ei_gfcm2`.
    pub fn chapter(ei_gfcm2: f64) -> Self {
        Experiment {
            params: Params::with_ei_gfcm2(ei_gfcm2),
            ..Experiment::default()
        }
    }

    /// The internal step of the fixed-step integrators: the control period divided into the
    /// fewest equal steps of at most `dt` ([`Simulator::uniform_steps`], as
    /// [`Simulator::advance`] divides it), so never more than the control period. For dopri5,
    /// the largest step it may take.
    pub fn internal_step(&self) -> f64 {
        Simulator::uniform_step(self.control_period, self.params.dt)
    }

    /// The number of servo periods run: `t_end` rounded to whole periods, at least one.
    pub fn control_steps(&self) -> usize {
        (self.t_end / self.control_period).round().max(1.0) as usize
    }

    /// The stiffness number `2 EI h / (l b)` of the film at the internal step h (see
    /// [`FIXED_STEP_STIFFNESS_LIMIT`]).
    pub fn stiffness_number(&self) -> f64 {
        stiffness_number(&self.params, self.internal_step())
    }

    /// Runs the experiment.
    pub fn run(&self) -> Result<Run, RunError> {
        self.run_inner().map_err(|e| match e {
            RunError::Sim(cause) => {
                match TooStiff::diagnose(&self.params, self.internal_step(), &cause) {
                    Some(stiff) => RunError::TooStiff(stiff),
                    None => RunError::Sim(cause),
                }
            }
            e => e,
        })
    }

    fn run_inner(&self) -> Result<Run, RunError> {
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return Err(RunError::Settings(format!(
                "t_end = {} must be positive",
                self.t_end
            )));
        }
        if !(self.control_period.is_finite() && self.control_period > 0.0) {
            return Err(RunError::Settings(format!(
                "control period = {} must be positive",
                self.control_period
            )));
        }
        if !self.swim_speed.is_finite() {
            return Err(RunError::Settings(format!(
                "swim speed = {} must be finite",
                self.swim_speed
            )));
        }
        let mut sim = Simulator::new(self.params.clone(), self.refine).map_err(RunError::Params)?;
        sim.set_swim_speed(self.swim_speed);
        let steps = self.control_steps();
        let mut samples = Vec::with_capacity(steps + 1);
        let mut stored = (0.0, 0.0);
        for k in 0..=steps {
            let t = k as f64 * self.control_period;
            sim.set_time(t);
            let (theta, omega) = (sim.state()[0], sim.state()[1]);
            let tau = self.servo.torque(t, theta, omega);
            sim.set_input(tau);
            let ws = sim.evaluate().map_err(RunError::Sim)?;
            let sample = Sample {
                t,
                theta,
                omega,
                theta_d: self.servo.reference(t),
                tau_a: tau,
                saturated: self.servo.saturates(t, theta, omega),
                tau_p: ws.fin.tau_p,
                inertia_fluid: ws.fin.inertia_fluid,
                contact_force_max: ws.contact_force.iter().cloned().fold(0.0, f64::max),
                thrust: ws.loads.thrust(),
                thrust_reactive: ws.loads.thrust_reactive(),
                closure: ws.closure_norm,
                powers: ws.powers,
            };
            // The energy account needs the stored energy at the ends only.
            if k == 0 || k == steps {
                let e = crate::model::stored_energy(sim.model(), sim.state(), sim.workspace());
                if k == 0 {
                    stored.0 = e;
                }
                stored.1 = e;
            }
            samples.push(sample);
            if k < steps {
                sim.advance(self.control_period).map_err(RunError::Sim)?;
            }
        }
        let summary = summarise(
            &samples,
            self.window_start,
            self.params.ei / GF_CM2,
            sim.closure_max(),
            sim.energy(),
            sim.stats(),
        );
        Ok(Run {
            samples,
            summary,
            stored_energy: stored,
        })
    }
}

/// The figures of a run from its samples.
pub fn summarise(
    samples: &[Sample],
    window_start: f64,
    ei_gfcm2: f64,
    closure_max: f64,
    energy: Energy,
    stats: Stats,
) -> Summary {
    let max = |it: &mut dyn Iterator<Item = f64>| it.fold(f64::NEG_INFINITY, f64::max);
    let min = |it: &mut dyn Iterator<Item = f64>| it.fold(f64::INFINITY, f64::min);
    let c = std::f64::consts::FRAC_PI_2;
    let mut win: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.t >= window_start - 1e-12)
        .collect();
    // A run that ends before the window: its figures are those of the whole run (the start-up
    // transient included), and `window_start` says so, rather than -inf and inf from no sample.
    let window_start = if win.is_empty() {
        win = samples.iter().collect();
        samples.first().map_or(0.0, |s| s.t)
    } else {
        window_start
    };
    let nw = win.len().max(1) as f64;
    // Trapezoidal time mean (the samples are the control instants, equally spaced).
    let trapezoidal = |of: fn(&Sample) -> f64| match win.as_slice() {
        [] => 0.0,
        [only] => of(only),
        [first, inner @ .., last] => {
            (0.5 * (of(first) + of(last)) + inner.iter().map(|s| of(s)).sum::<f64>())
                / (inner.len() + 1) as f64
        }
    };
    let mean_thrust = trapezoidal(|s| s.thrust);
    let mean_thrust_reactive = trapezoidal(|s| s.thrust_reactive);
    let mean_sq_err = win
        .iter()
        .map(|s| (s.theta_d - s.theta).powi(2))
        .sum::<f64>()
        / nw;
    Summary {
        ei_gfcm2,
        amplitude_max_deg: (max(&mut win.iter().map(|s| s.theta)) - c).to_degrees(),
        amplitude_min_deg: (min(&mut win.iter().map(|s| s.theta)) - c).to_degrees(),
        rms_tracking_error_deg: mean_sq_err.sqrt().to_degrees(),
        saturation_fraction: win.iter().filter(|s| s.saturated).count() as f64 / nw,
        mean_thrust,
        mean_thrust_reactive,
        peak_contact_force: max(&mut samples.iter().map(|s| s.contact_force_max)).max(0.0),
        inertia_fluid_min: min(&mut samples.iter().map(|s| s.inertia_fluid)),
        inertia_fluid_max: max(&mut samples.iter().map(|s| s.inertia_fluid)),
        closure_max: closure_max.max(max(&mut samples.iter().map(|s| s.closure))),
        window_start,
        energy,
        stats,
    }
}
