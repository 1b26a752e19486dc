//! The [`Simulator`]: the model, its state and an integrator, advanced from t to t + H in
//! internal steps of at most `dt`, landing exactly on t + H (the FMU's co-simulation step
//! calls it with arbitrary H). It also integrates the energy account with the same method.

use super::rk::ExplicitRk;
use super::tableau::{Tableau, DOPRI5, RK4, RK_GILL};
use crate::model::contact::{contact_geometries, ContactGeom};
use crate::model::film::{closure_norm, closure_residual, film_kinematics, Kinematics};
use crate::model::{
    derivatives, Inputs, Integrator, Model, ModelError, ParamError, Params, Powers, State,
    Workspace,
};
use std::fmt;

/// Largest closure residual a step may leave before the simulation is declared failed [m].
pub const CLOSURE_LIMIT: f64 = 1e-5;
/// Smallest step the adaptive integrator may take before it gives up [s].
pub const MIN_STEP: f64 = 1e-10;
/// Number of integrated energy terms appended to the state (see [`Energy`]): one per term of
/// [`Powers`].
pub const N_ENERGY: usize = Powers::NAMES.len();

/// Energy integrated over the run [J], term by term as in [`crate::model::Powers`] and in its
/// order: each is the integral of its power, with the step's own stages.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Energy {
    /// Actuator work.
    pub actuator: f64,
    /// Dissipated by joint damping.
    pub joint_damping: f64,
    /// Dissipated by contact damping.
    pub contact_damping: f64,
    /// Dissipated by drag.
    pub drag: f64,
    /// Integral of 1/2 dI_F/dt omega^2 (unbalanced by the chapter's fin equation).
    pub inertia_change: f64,
    /// Work of the Baumgarte closure correction.
    pub closure: f64,
    /// Stored energy gained (fin kinetic + film and contact elastic), the integral of its rate:
    /// the change of [`crate::model::stored_energy`] to the integrator's accuracy.
    pub stored: f64,
    /// Useful work delivered to the swimming body, the integral of U * thrust.
    pub thrust: f64,
    /// Energy carried off by the wake, the integral of P_wake (0 at k_A = 0).
    pub wake: f64,
}

impl Energy {
    /// The terms in the order the simulator stores them after the state, that of
    /// [`Powers::NAMES`] [J].
    pub fn terms(&self) -> [f64; N_ENERGY] {
        [
            self.actuator,
            self.joint_damping,
            self.contact_damping,
            self.drag,
            self.inertia_change,
            self.closure,
            self.stored,
            self.thrust,
            self.wake,
        ]
    }

    /// The energy of terms in the order of [`Energy::terms`].
    pub fn from_terms(e: &[f64]) -> Energy {
        Energy {
            actuator: e[0],
            joint_damping: e[1],
            contact_damping: e[2],
            drag: e[3],
            inertia_change: e[4],
            closure: e[5],
            stored: e[6],
            thrust: e[7],
            wake: e[8],
        }
    }

    /// The powers integrated into the energy account, in the order of [`Energy::terms`] [W].
    pub fn rates(p: &Powers) -> [f64; N_ENERGY] {
        p.terms()
    }
}

/// Counters of the integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (adaptive only).
    pub rejected: u64,
    /// Derivative evaluations (including output evaluations).
    pub evaluations: u64,
}

/// Why the simulation cannot go on.
#[derive(Debug, Clone, PartialEq)]
pub enum SimError {
    /// The model's evaluation failed at time `t`.
    Model {
        /// Time of the failing step's start [s].
        t: f64,
        /// The cause.
        cause: ModelError,
    },
    /// The loop closure drifted beyond [`CLOSURE_LIMIT`].
    ClosureDrift {
        /// Time [s].
        t: f64,
        /// Residual [m].
        residual: f64,
    },
    /// The adaptive integrator's step fell under [`MIN_STEP`].
    StepTooSmall {
        /// Time [s].
        t: f64,
        /// Step proposed [s].
        h: f64,
    },
    /// A communication step that is not finite and positive.
    BadStep {
        /// The step asked for [s].
        h: f64,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Model { t, cause } => write!(f, "at t = {t} s: {cause}"),
            SimError::ClosureDrift { t, residual } => write!(
                f,
                "at t = {t} s: film loop closure residual {residual:e} m exceeds {CLOSURE_LIMIT:e} m"
            ),
            SimError::StepTooSmall { t, h } => write!(
                f,
                "at t = {t} s: adaptive step {h:e} s fell under the minimum {MIN_STEP:e} s"
            ),
            SimError::BadStep { h } => write!(f, "step size {h} s must be finite and positive"),
        }
    }
}

impl std::error::Error for SimError {}

/// Everything needed to restore a simulator exactly (bit for bit): see
/// [`Simulator::snapshot`] and [`Simulator::restore`]. (The default is no simulator's: a
/// buffer for [`Simulator::snapshot_into`].)
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Snapshot {
    /// Parameters in force.
    pub params: Params,
    /// Time [s].
    pub t: f64,
    /// Input torque held [N m].
    pub input: f64,
    /// Swimming speed held [m/s].
    pub swim_speed: f64,
    /// Next adaptive step [s].
    pub h_next: f64,
    /// State and energy accumulators.
    pub y: Vec<f64>,
    /// Warm start of the rate solve (film rates) [rad/s].
    pub warm: Vec<f64>,
    /// The rates the next stages' warm starts are extrapolated from.
    pub history: RateHistory,
    /// Counters.
    pub stats: Stats,
    /// Largest closure residual seen at a step end [m].
    pub closure_max: f64,
}

fn tableau(i: Integrator) -> &'static Tableau {
    match i {
        Integrator::RkGill => &RK_GILL,
        Integrator::Rk4 => &RK4,
        Integrator::Dopri5 => &DOPRI5,
    }
}

/// The model, its state, an integrator and the energy account.
#[derive(Debug, Clone)]
pub struct Simulator {
    model: Model,
    ws: Workspace,
    y: Vec<f64>,
    t: f64,
    input: f64,
    swim_speed: f64,
    rk: ExplicitRk,
    y_new: Vec<f64>,
    err: Vec<f64>,
    h_next: f64,
    stats: Stats,
    kin: Kinematics,
    closure_max: f64,
    // Contact-onset location (Dormand-Prince): depths at the step's ends, an interpolated
    // state, contact geometry scratch, and the count of located onsets.
    depth_start: Vec<f64>,
    depth_end: Vec<f64>,
    y_interp: Vec<f64>,
    geo: Vec<ContactGeom>,
    onsets: u64,
    /// The derivative (state and energy terms) of the last [`Simulator::evaluate_into`] when
    /// it is still that of the current state and inputs (`first_stage_valid`): the next
    /// step's first stage, which would solve the same problem from the same warm start.
    first_stage: Vec<f64>,
    first_stage_valid: bool,
    history: RateHistory,
}

/// The derivative `k` of one integration stage at time and vector `(t, y)` (state and
/// energy terms): the rate solve warm-started from `history`, its rates recorded there, and
/// the integrated energy terms (every power but the stored energy's rate). Every stage, and
/// [`Simulator::evaluate_into`], evaluates through this.
fn stage(
    model: &Model,
    history: &mut RateHistory,
    inputs: Inputs,
    ws: &mut Workspace,
    (t, y): (f64, &[f64]),
    k: &mut [f64],
) -> Result<(), ModelError> {
    let ns = model.state_len();
    let same = same_time(&model.params);
    history.predict(t, same, ws.solver.u.as_mut_slice());
    derivatives(model, &y[..ns], inputs, ws, &mut k[..ns])?;
    history.record(t, same, ws.film_rates());
    k[ns..].copy_from_slice(&Energy::rates(&ws.powers));
    Ok(())
}

/// Stage times closer than this are one time for the warm-start history: a millionth of the
/// internal step (stage times differ by tenths of a step).
fn same_time(p: &Params) -> f64 {
    1e-6 * p.dt
}

/// The film rates solved at the two latest distinct stage times, newest first: the warm start
/// of the next stage's rate solve is their linear extrapolation to its time. The rates follow
/// the state smoothly between kinks, so the extrapolation starts Newton closer than the last
/// solution does (a tenth fewer instructions in the chapter's run).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RateHistory {
    /// Stage times [s]; NaN where no solve is recorded.
    pub times: [f64; 2],
    /// The film rates solved at `times` [rad/s] (empty where none).
    pub rates: [Vec<f64>; 2],
}

impl RateHistory {
    /// No solve recorded.
    pub fn empty() -> Self {
        RateHistory {
            times: [f64::NAN; 2],
            rates: [Vec::new(), Vec::new()],
        }
    }

    /// No solve recorded, with room for `n` rates each (recording then allocates nothing).
    fn with_capacity(n: usize) -> Self {
        RateHistory {
            times: [f64::NAN; 2],
            rates: [Vec::with_capacity(n), Vec::with_capacity(n)],
        }
    }

    /// Forgets the solves recorded (keeping the room).
    fn clear(&mut self) {
        self.times = [f64::NAN; 2];
        self.rates.iter_mut().for_each(Vec::clear);
    }

    /// Sets `warm` to the extrapolation to time `t`, if two solves at distinct times other
    /// than `t` are recorded (else leaves it, the last solution). Times within `same` of each
    /// other are one time.
    fn predict(&self, t: f64, same: f64, warm: &mut [f64]) {
        let ([ta, tb], [ua, ub]) = (self.times, &self.rates);
        if !(ta.is_finite() && tb.is_finite() && (t - ta).abs() > same)
            || ua.len() != warm.len()
            || ub.len() != warm.len()
        {
            return;
        }
        // Rounded to 1/64: uniform steps give exact ratios (1 in RK-Gill's), and the warm start,
        // hence the last bits of the results, does not depend on how the times were summed (a
        // master's communication points k h against the simulator's sums of steps).
        let r = ((t - ta) / (ta - tb) * 64.0).round() / 64.0;
        for ((w, a), b) in warm.iter_mut().zip(ua).zip(ub) {
            *w = a + r * (a - b);
        }
    }

    /// Records the rates `u` solved at time `t` (replacing those of the same time, within
    /// `same`).
    fn record(&mut self, t: f64, same: f64, u: &[f64]) {
        // (NaN, no time recorded yet, is no time.)
        let same_time = (t - self.times[0]).abs() <= same;
        if !same_time {
            self.times.swap(0, 1);
            self.rates.swap(0, 1);
            self.times[0] = t;
        }
        self.rates[0].clear();
        self.rates[0].extend_from_slice(u);
    }
}

impl Simulator {
    /// A simulator at t = 0 in the initial state (film projected onto the closure manifold).
    pub fn new(params: Params, refine: usize) -> Result<Self, ParamError> {
        let model = Model::new(params, refine)?;
        let ws = Workspace::new(&model);
        let mut y = State::initial(&model).y;
        y.extend([0.0; N_ENERGY]);
        let n = y.len();
        let mut sim = Simulator {
            rk: ExplicitRk::new(tableau(model.params.integrator), n),
            kin: Kinematics::new(&model.film),
            model,
            ws,
            y,
            t: 0.0,
            input: 0.0,
            swim_speed: 0.0,
            y_new: vec![0.0; n],
            err: vec![0.0; n],
            h_next: 0.0,
            stats: Stats::default(),
            closure_max: 0.0,
            depth_start: Vec::new(),
            depth_end: Vec::new(),
            y_interp: Vec::new(),
            geo: Vec::new(),
            onsets: 0,
            first_stage: vec![0.0; n],
            first_stage_valid: false,
            history: RateHistory::with_capacity(n),
        };
        let nj = sim.model.film.joints();
        sim.depth_start = vec![0.0; nj];
        sim.depth_end = vec![0.0; nj];
        sim.y_interp = vec![0.0; sim.model.state_len()];
        sim.geo = vec![ContactGeom::default(); nj];
        sim.h_next = sim.model.params.dt;
        sim.closure_max = sim.closure_now();
        Ok(sim)
    }

    /// The model (parameters and film layout).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Replaces the parameters (validated) from the next step on; the state is kept.
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        let integrator_changed = params.integrator != self.model.params.integrator;
        self.model.set_params(params)?;
        self.first_stage_valid = false;
        if integrator_changed {
            self.rk = ExplicitRk::new(tableau(self.model.params.integrator), self.y.len());
        }
        self.h_next = self.h_next.min(self.model.params.dt);
        Ok(())
    }

    /// Current time [s].
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Sets the time (for importers that start at t0 != 0) [s].
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
    }

    /// Input torque tau_A held over the next steps [N m] (clamped to +-tau_max in the plant).
    pub fn set_input(&mut self, tau_a: f64) {
        self.input = tau_a;
        self.first_stage_valid = false;
    }

    /// The input torque held [N m].
    pub fn input(&self) -> f64 {
        self.input
    }

    /// Swimming speed U of the body (toward -y) held over the next steps [m/s]; 0, the body
    /// held in still water, until set. Negative for a body backing up. A non-finite speed is
    /// held too, and refused by the next evaluation ([`ModelError::NonFiniteSwimSpeed`]).
    pub fn set_swim_speed(&mut self, u: f64) {
        self.swim_speed = u;
        self.first_stage_valid = false;
    }

    /// The swimming speed held [m/s].
    pub fn swim_speed(&self) -> f64 {
        self.swim_speed
    }

    /// The inputs held: the torque and the swimming speed.
    pub fn inputs(&self) -> Inputs {
        Inputs::new(self.input, self.swim_speed)
    }

    /// The state `[theta, omega, film angles]`.
    pub fn state(&self) -> &[f64] {
        &self.y[..self.model.state_len()]
    }

    /// Overwrites the state (same length as [`Simulator::state`]).
    pub fn set_state(&mut self, state: &[f64]) {
        let ns = self.model.state_len();
        self.y[..ns].copy_from_slice(state);
        self.first_stage_valid = false;
        self.history.clear();
    }

    /// Energy integrated since the start [J].
    pub fn energy(&self) -> Energy {
        Energy::from_terms(self.energy_terms())
    }

    /// The energy integrated since the start [J], in the order of [`Energy::terms`]: the
    /// entries after the state in the integrated vector.
    pub fn energy_terms(&self) -> &[f64] {
        &self.y[self.model.state_len()..]
    }

    /// The whole integrated vector: the state, then the energy terms (the continuous states of
    /// the FMU).
    pub fn state_and_energy(&self) -> &[f64] {
        &self.y
    }

    /// Overwrites the state and the integrated energy (the length of
    /// [`Simulator::state_and_energy`]), as a Model Exchange importer sets its states.
    pub fn set_state_and_energy(&mut self, y: &[f64]) {
        let ns = self.model.state_len();
        self.set_state(&y[..ns]);
        self.y[ns..].copy_from_slice(&y[ns..]);
    }

    /// Counters.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Contact onsets the adaptive integrator has located and stepped to.
    pub fn located_onsets(&self) -> u64 {
        self.onsets
    }

    /// Largest closure residual seen at a step end so far [m].
    pub fn closure_max(&self) -> f64 {
        self.closure_max
    }

    /// Evaluates the model at the current state and input; the workspace then holds every
    /// output (positions, forces, I_F, powers). `dy` receives the state derivative, or, as long
    /// as [`Simulator::state_and_energy`], the derivative of the whole integrated vector (the
    /// powers of the energy account after the state's).
    ///
    /// The next step reuses this evaluation as its first stage while the state and the inputs
    /// stay as they are: an output read at a communication point costs no extra evaluation.
    pub fn evaluate_into(&mut self, dy: &mut [f64]) -> Result<&Workspace, SimError> {
        let ns = self.model.state_len();
        self.stats.evaluations += 1;
        let inputs = self.inputs();
        self.first_stage_valid = false;
        // Through the step's own stage evaluation: the step then goes on the same, bit for
        // bit, whether this ran or not.
        stage(
            &self.model,
            &mut self.history,
            inputs,
            &mut self.ws,
            (self.t, &self.y),
            &mut self.first_stage,
        )
        .map_err(|cause| SimError::Model { t: self.t, cause })?;
        debug_assert!(dy.len() == ns || dy.len() == self.y.len());
        dy.copy_from_slice(&self.first_stage[..dy.len()]);
        self.first_stage_valid = true;
        Ok(&self.ws)
    }

    /// Evaluates the model at the current state (see [`Simulator::evaluate_into`]).
    pub fn evaluate(&mut self) -> Result<&Workspace, SimError> {
        let ns = self.model.state_len();
        let mut dy = std::mem::take(&mut self.y_new);
        let r = self.evaluate_into(&mut dy[..ns]).map(|_| ());
        self.y_new = dy;
        r.map(|_| &self.ws)
    }

    /// Solves the film rates with the dense Cholesky (the O(n^3) test oracle) instead of the
    /// O(n) chain recursion.
    pub fn use_dense_rate_solver(&mut self, dense: bool) {
        self.ws.solver.dense = dense;
        self.first_stage_valid = false;
    }

    /// The workspace of the last evaluation.
    pub fn workspace(&self) -> &Workspace {
        &self.ws
    }

    fn closure_now(&mut self) -> f64 {
        let ns = self.model.state_len();
        let f = &self.model.film;
        film_kinematics(f, &self.y[2..ns], &mut self.kin);
        closure_norm(f, &closure_residual(f, &self.kin))
    }

    /// Penetration of every joint at state `y` into `out`.
    fn joint_depths(
        model: &Model,
        kin: &mut Kinematics,
        geo: &mut [ContactGeom],
        y: &[f64],
        out: &mut [f64],
    ) {
        let (f, p) = (&model.film, &model.params);
        film_kinematics(f, &y[2..model.state_len()], kin);
        contact_geometries(f, kin, y[0], p.fin_length, p.fin_half_thickness, geo);
        for (d, g) in out.iter_mut().zip(geo.iter()) {
            *d = g.depth;
        }
    }

    /// If a joint comes into contact during the step just attempted (penetration <= 0 at its
    /// start, > 0 at its end), the fraction of the step at which the first one does: the
    /// contact force jumps by B_p dD/dt there. Found by bisection on the cubic Hermite
    /// interpolant of the step, from the states and derivatives at both ends (the last
    /// Dormand-Prince stage is f at the end), and returned on the far side of the onset.
    fn onset_fraction(&mut self, h: f64) -> Option<f64> {
        let ns = self.model.state_len();
        let Simulator {
            model,
            kin,
            geo,
            y,
            y_new,
            y_interp,
            depth_start,
            depth_end,
            rk,
            ..
        } = self;
        Self::joint_depths(model, kin, geo, y, depth_start);
        Self::joint_depths(model, kin, geo, y_new, depth_end);
        let onset = |d0: f64, d1: f64| d0 <= 0.0 && d1 > 0.0;
        if !depth_start
            .iter()
            .zip(depth_end.iter())
            .any(|(a, b)| onset(*a, *b))
        {
            return None;
        }
        let (f0, f1) = (rk.stage(0), rk.stage(rk.tableau().b.len() - 1));
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..48 {
            let s = 0.5 * (lo + hi);
            let (s2, s3) = (s * s, s * s * s);
            let (h00, h10, h01, h11) = (
                2.0 * s3 - 3.0 * s2 + 1.0,
                s3 - 2.0 * s2 + s,
                3.0 * s2 - 2.0 * s3,
                s3 - s2,
            );
            for i in 0..ns {
                y_interp[i] = h00 * y[i] + h10 * h * f0[i] + h01 * y_new[i] + h11 * h * f1[i];
            }
            Self::joint_depths(model, kin, geo, y_interp, depth_end);
            let crossed = depth_start
                .iter()
                .zip(depth_end.iter())
                .any(|(a, b)| onset(*a, *b));
            if crossed {
                hi = s;
            } else {
                lo = s;
            }
        }
        Some(hi)
    }

    /// One internal step attempt of size h from the current state into `y_new`/`err`.
    fn attempt(&mut self, h: f64) -> Result<(), SimError> {
        let Simulator {
            model,
            ws,
            rk,
            y,
            y_new,
            err,
            input,
            swim_speed,
            stats,
            t,
            first_stage,
            first_stage_valid,
            history,
            ..
        } = self;
        let inputs = Inputs::new(*input, *swim_speed);
        let mut f = |ts: f64, yy: &[f64], dy: &mut [f64]| -> Result<(), ModelError> {
            stats.evaluations += 1;
            stage(model, history, inputs, ws, (ts, yy), dy)
        };
        let first = first_stage_valid.then_some(&first_stage[..]);
        rk.step(&mut f, *t, y, h, first, y_new, err)
            .map_err(|cause| SimError::Model { t: *t, cause })
    }

    /// Accepts `y_new` as the state at `t_new`, checking it.
    fn accept(&mut self, t_new: f64) -> Result<(), SimError> {
        // Check the new state before it replaces the current one: on failure the simulator
        // stays at the last good step.
        if let Some(index) = self.y_new.iter().position(|v| !v.is_finite()) {
            return Err(SimError::Model {
                t: t_new,
                cause: ModelError::NonFiniteState { index },
            });
        }
        let ns = self.model.state_len();
        let f = &self.model.film;
        film_kinematics(f, &self.y_new[2..ns], &mut self.kin);
        let residual = closure_norm(f, &closure_residual(f, &self.kin));
        if residual > CLOSURE_LIMIT {
            return Err(SimError::ClosureDrift { t: t_new, residual });
        }
        std::mem::swap(&mut self.y, &mut self.y_new);
        self.first_stage_valid = false;
        self.t = t_new;
        self.stats.steps += 1;
        self.closure_max = self.closure_max.max(residual);
        Ok(())
    }

    /// The number of uniform internal steps the fixed-step integrators take over `h_comm`:
    /// the fewest of at most `dt` (a step within rounding of dt counts as dt).
    pub fn uniform_steps(h_comm: f64, dt: f64) -> u64 {
        (h_comm / dt * (1.0 - 1e-12)).ceil().max(1.0) as u64
    }

    /// The internal step the fixed-step integrators take over `h_comm`: `h_comm` divided into
    /// [`Simulator::uniform_steps`] equal steps (for dopri5, the largest step it may take).
    pub fn uniform_step(h_comm: f64, dt: f64) -> f64 {
        h_comm / Self::uniform_steps(h_comm, dt) as f64
    }

    /// Advances from t to t + `h_comm` exactly, in internal steps of at most `dt`.
    ///
    /// On failure the state is that of the last good internal step.
    pub fn advance(&mut self, h_comm: f64) -> Result<(), SimError> {
        if !(h_comm.is_finite() && h_comm > 0.0) {
            return Err(SimError::BadStep { h: h_comm });
        }
        let t0 = self.t;
        let t_end = t0 + h_comm;
        let dt = self.model.params.dt;
        if self.model.params.integrator != Integrator::Dopri5 {
            let n = Self::uniform_steps(h_comm, dt);
            let h = h_comm / n as f64;
            for i in 0..n {
                self.attempt(h)?;
                let t_new = if i + 1 == n {
                    t_end
                } else {
                    t0 + (i + 1) as f64 * h
                };
                self.accept(t_new)?;
            }
            return Ok(());
        }
        let ns = self.model.state_len();
        let (rtol, atol) = (self.model.params.rtol, self.model.params.atol);
        let order = DOPRI5.order as f64;
        while self.t < t_end {
            let remaining = t_end - self.t;
            let mut h = self.h_next.min(dt);
            let mut last = h >= remaining * (1.0 - 1e-12);
            if last {
                h = remaining;
            }
            if h < MIN_STEP && !last {
                return Err(SimError::StepTooSmall { t: self.t, h });
            }
            self.attempt(h)?;
            // A contact onset inside the step: step to it instead, so that no step straddles
            // the force's jump (an onset at the very start is already behind the step).
            if let Some(sigma) = self.onset_fraction(h) {
                if sigma < 1.0 && sigma * h > MIN_STEP.max(1e-9 * h) {
                    h *= sigma;
                    last = false;
                    self.onsets += 1;
                    self.attempt(h)?;
                }
            }
            let mut sum = 0.0;
            for i in 0..ns {
                let sc = atol + rtol * self.y[i].abs().max(self.y_new[i].abs());
                let r = self.err[i] / sc;
                sum += r * r;
            }
            let e = (sum / ns as f64).sqrt();
            let factor = if e > 0.0 {
                0.9 * e.powf(-1.0 / order)
            } else {
                5.0
            };
            if e <= 1.0 && e.is_finite() {
                let t_new = if last { t_end } else { self.t + h };
                self.accept(t_new)?;
                // Keep the controller's proposal, not the clipped last step.
                let proposal = h * factor.clamp(0.2, 5.0);
                self.h_next = if last {
                    self.h_next.max(proposal)
                } else {
                    proposal
                };
            } else {
                self.stats.rejected += 1;
                self.h_next = h * factor.clamp(0.1, 0.9);
                if self.h_next < MIN_STEP {
                    return Err(SimError::StepTooSmall {
                        t: self.t,
                        h: self.h_next,
                    });
                }
            }
        }
        Ok(())
    }

    /// Everything needed to restore this simulator exactly.
    pub fn snapshot(&self) -> Snapshot {
        let mut s = Snapshot::default();
        self.snapshot_into(&mut s);
        s
    }

    /// [`Simulator::snapshot`] into `s`, reusing its vectors (no allocation once they are of
    /// this simulator's sizes).
    pub fn snapshot_into(&self, s: &mut Snapshot) {
        // Every field by name, so that a field added to the snapshot must be taken here.
        let Snapshot {
            params,
            t,
            input,
            swim_speed,
            h_next,
            y,
            warm,
            history,
            stats,
            closure_max,
        } = s;
        params.clone_from(&self.model.params);
        (*t, *input, *swim_speed, *h_next) = (self.t, self.input, self.swim_speed, self.h_next);
        y.clone_from(&self.y);
        warm.clear();
        warm.extend_from_slice(self.ws.film_rates());
        history.times = self.history.times;
        for (to, from) in history.rates.iter_mut().zip(&self.history.rates) {
            to.clone_from(from);
        }
        *stats = self.stats;
        *closure_max = self.closure_max;
    }

    /// Restores a snapshot taken from a simulator of the same refinement.
    pub fn restore(&mut self, s: &Snapshot) -> Result<(), ParamError> {
        let nj = self.ws.film_rates().len();
        let history_fits = s
            .history
            .rates
            .iter()
            .all(|u| u.is_empty() || u.len() == nj);
        if s.y.len() != self.y.len() || s.warm.len() != nj || !history_fits {
            return Err(ParamError {
                field: "snapshot".into(),
                value: format!("{} states", s.y.len()),
                reason: format!("this simulator has {} states", self.y.len()),
            });
        }
        self.set_params(s.params.clone())?;
        self.t = s.t;
        self.input = s.input;
        self.swim_speed = s.swim_speed;
        self.h_next = s.h_next;
        self.y.copy_from_slice(&s.y);
        self.ws.solver.u.as_mut_slice().copy_from_slice(&s.warm);
        self.history.clone_from(&s.history);
        self.first_stage_valid = false;
        self.stats = s.stats;
        self.closure_max = s.closure_max;
        Ok(())
    }
}
