//! The laminated fin as an FMU model (modelIdentifier `LaminatedFin`): the physics library's
//! [`Simulator`] behind the generic FMI layer.
//!
//! - [`table`]: its variable table (one per film refinement).
//! - [`refinement`]: the film refinement of an instance, read from its resources at
//!   fmi2Instantiate and checked against the GUID (one build serves every refinement).
//!
//! Model Exchange evaluates outputs, derivatives and event indicators on the model's own
//! [`Workspace`]; Co-Simulation through the simulator's own first stage, whose workspace the
//! outputs are then read from (copied to the model's only for a directional derivative or an
//! FMU state). Reading outputs never perturbs a Co-Simulation trajectory, and a restored FMU
//! state reproduces the same numbers bit for bit.

pub mod refinement;
pub mod table;

pub use table::{FinTable, Output, MODEL_IDENTIFIER};

use crate::fmi::instance::{EventInfo, FmiError, FmiResult, Kind, Log};
use crate::fmi::model::{FmuModel, Reader, Writer};
use crate::fmi::variables::{Role, Variable};
use crate::integrate::simulator::{RateHistory, Snapshot, CLOSURE_LIMIT};
use crate::integrate::stiffness::TooStiff;
use crate::integrate::{Energy, SimError, Simulator, Stats};
use crate::model::film::{
    closure_norm, closure_residual, film_kinematics, project_closure, FilmLayout, Kinematics,
};
use crate::model::state::PROJECTION_TOL;
use crate::model::{derivatives, tangent, Inputs, Params, Tangent, Workspace, REAL_PARAMS};
use std::fmt;
use table::{integrator_from_value, integrator_value, param_fmi_name, INTEGRATOR_PARAM};

/// Largest film loop closure residual of a state a Model Exchange importer may accept [m]: a
/// fifth of a link. fmi2CompletedIntegratorStep and fmi2NewDiscreteStates refuse a state past
/// it (fmi2Error): the loop is torn there, not drifting, and projecting it would be a jump, not
/// a correction. It bounds accepted states only: fmi2GetDerivatives evaluates any finite state,
/// because an implicit integrator's Newton iterates are no states of the trajectory and stray
/// further (CVode's reached 6e-3 m through a contact onset before it cut its step; refusing
/// them with fmi2Error killed runs that CVode recovers when they evaluate).
pub const ME_CLOSURE_LIMIT: f64 = 1e-3;

/// Film loop closure residual past which fmi2CompletedIntegratorStep asks the importer for an
/// event, in which fmi2NewDiscreteStates projects the film back onto the closure manifold [m]:
/// a tenth of Co-Simulation's failure threshold
/// [`crate::integrate::simulator::CLOSURE_LIMIT`] (1e-5 m), so that every state a Model
/// Exchange importer accepts is as closed as Co-Simulation guarantees, with a margin of ten for
/// the drift within the step that crosses it. The Baumgarte term (closure_gain, 20/s) keeps the
/// drift of a well-tolerated integrator far below it, so events are rare: fmpy's CVode on the
/// cross-check input held to 3 s meets 3 at rtol 1e-5, 1 at 1e-6 and none at 1e-8 (its accepted
/// residuals otherwise stay under 9e-7 m), while explicit Euler at 1 ms through the contacts
/// meets one every 7 ms. 1e-6 m is 2e-4 of a link: the projection's jump is invisible.
pub const ME_EVENT_CLOSURE: f64 = 1e-6;

/// Largest closure residual a projection in event mode may leave [m] (the projection iterates to
/// [`crate::model::state::PROJECTION_TOL`]; this leaves it a decade of rounding).
pub const ME_PROJECTION_ACCEPT: f64 = 1e-12;

/// The fin behind one instance.
pub struct FinModel {
    kind: Kind,
    table: &'static FinTable,
    params: Params,
    rebuild: bool,
    sim: Simulator,
    ws: Workspace,
    dy: Vec<f64>,
    evaluated: bool,
    /// Co-Simulation: the simulator's workspace holds an evaluation the model's does not have
    /// yet (see [`FinModel::synced_ws`]).
    ws_stale: bool,
    pre_warm: Vec<f64>,
    /// The simulator before the step in progress, restored if it fails (reused: no allocation
    /// per step).
    before: Option<Snapshot>,
    /// Scratch of the directional derivatives (sized on first use).
    tangent: Option<Tangent>,
}

impl fmt::Debug for FinModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("FinModel")
            .field("kind", &self.kind)
            .field("refine", &self.table.refine)
            .field("t", &self.sim.time())
            .finish_non_exhaustive()
    }
}

impl FinModel {
    /// The model of an instance of `kind` for the table of one refinement.
    pub fn new(table: &'static FinTable, kind: Kind) -> FmiResult<FinModel> {
        let params = Params::default();
        let sim = Simulator::new(params.clone(), table.refine)
            .map_err(|e| FmiError::error(format!("default parameters refused: {e}")))?;
        let ws = sim.workspace().clone();
        Ok(FinModel {
            kind,
            table,
            params,
            rebuild: false,
            dy: vec![0.0; table.n_states()],
            sim,
            ws,
            evaluated: false,
            ws_stale: false,
            pre_warm: Vec::new(),
            before: None,
            tangent: None,
        })
    }

    /// Rebuilds the simulator if parameters changed during setup (the initial state depends on
    /// the fixed ones).
    fn ensure_sim(&mut self) -> FmiResult {
        if !self.rebuild {
            return Ok(());
        }
        let (t, inputs) = (self.sim.time(), self.sim.inputs());
        let sim = Simulator::new(self.params.clone(), self.table.refine)
            .map_err(|e| FmiError::error(e.to_string()))?;
        // Each shape parameter may be valid alone and the loop still not close (a rest angle
        // far from Eq. 18's): refuse here rather than step a torn film.
        let residual = sim.closure_max();
        if residual.is_nan() || residual > CLOSURE_LIMIT {
            return Err(FmiError::error(format!(
                "the parameters give an initial film shape that does not close: loop closure residual {residual:e} m exceeds {CLOSURE_LIMIT:e} m (rest_* angles, link_length, base_half_width)"
            )));
        }
        self.sim = sim;
        self.sim.set_time(t);
        self.sim.set_input(inputs.tau);
        self.sim.set_swim_speed(inputs.swim_speed);
        self.ws = self.sim.workspace().clone();
        self.ws_stale = false;
        self.rebuild = false;
        self.evaluated = false;
        Ok(())
    }

    /// Evaluates the model at the current point (once per point). Co-Simulation evaluates on
    /// the simulator's own workspace, exactly as the physics library's experiment does (so an
    /// importer's loop reproduces it), then copies the results to the model's workspace;
    /// Model Exchange evaluates on the model's workspace from a cold start. The warm start
    /// before the evaluation is kept, for exact FMU states.
    fn ensure_evaluated(&mut self) -> FmiResult {
        self.ensure_sim()?;
        if self.evaluated {
            return Ok(());
        }
        match self.evaluate_point() {
            // Model Exchange: the point may be an integrator's trial point (a Newton iterate
            // far from the trajectory): fmi2Discard, the standard's "retry with a smaller
            // step" (FMI 2.0, 2.1.3); the instance stays usable. Accepted states are checked
            // by fmi2CompletedIntegratorStep.
            Err(mut e)
                if self.kind == Kind::ModelExchange
                    && e.status == crate::fmi::instance::Status::Error =>
            {
                e.status = crate::fmi::instance::Status::Discard;
                e.message
                    .push_str(" (fmi2Discard: evaluate again after a smaller step)");
                Err(e)
            }
            r => r,
        }
    }

    /// The evaluation of [`Self::ensure_evaluated`], its failures as fmi2Error.
    fn evaluate_point(&mut self) -> FmiResult {
        let t = self.sim.time();
        let fail = |e: &dyn fmt::Display| {
            FmiError::error(format!("model evaluation failed at t = {t}: {e}"))
        };
        match self.kind {
            Kind::CoSimulation => {
                self.pre_warm.clear();
                self.pre_warm
                    .extend_from_slice(self.sim.workspace().film_rates());
                self.sim.evaluate_into(&mut self.dy).map_err(|e| fail(&e))?;
                self.ws_stale = true;
            }
            Kind::ModelExchange => {
                self.pre_warm.clear();
                self.pre_warm.extend_from_slice(self.ws.film_rates());
                // A cold start: the derivatives are then a function of (x, u, p) alone, to the
                // last bit. With a warm start carried from the previous call they would depend
                // on the call history at rounding level, which ruins an importer's
                // difference-quotient Jacobian near equilibrium (CVode from rest diverged).
                self.ws.solver.u.fill(0.0);
                let model = self.sim.model();
                let (dy, dw) = self.dy.split_at_mut(model.state_len());
                derivatives(model, self.sim.state(), self.sim.inputs(), &mut self.ws, dy)
                    .map_err(|e| fail(&e))?;
                // The works' derivatives: the powers of this evaluation.
                dw.copy_from_slice(&Energy::rates(&self.ws.powers));
                // Any finite closure evaluates (see ME_CLOSURE_LIMIT: accepted states are
                // checked in fmi2CompletedIntegratorStep, trial points are the importer's).
                if self.ws.closure_norm.is_nan() {
                    return Err(FmiError::error(format!(
                        "model evaluation failed at t = {t}: film loop closure residual is NaN"
                    )));
                }
            }
        }
        // Never hand out a non-finite number: name the first one instead.
        if let Some(i) = self.dy.iter().position(|d| !d.is_finite()) {
            return Err(FmiError::error(format!(
                "model evaluation failed at t = {t}: {} = {} is not finite",
                self.table.derivative_name(i),
                self.dy[i]
            )));
        }
        self.evaluated = true;
        Ok(())
    }

    /// The workspace of the current evaluation, which the outputs are read from: the
    /// simulator's in Co-Simulation (its first stage's), the model's in Model Exchange.
    fn outputs_ws(&self) -> &Workspace {
        match self.kind {
            Kind::CoSimulation => self.sim.workspace(),
            Kind::ModelExchange => &self.ws,
        }
    }

    /// The model's workspace, brought up to the simulator's evaluation in Co-Simulation (a
    /// directional derivative linearises there; an FMU state saves its warm start).
    fn synced_ws(&mut self) -> &mut Workspace {
        if self.ws_stale {
            self.ws.clone_from(self.sim.workspace());
            self.ws_stale = false;
        }
        &mut self.ws
    }

    /// Applies changed parameters: at setup they are validated when the simulator is rebuilt;
    /// later (tunable only) at once, reverted if refused.
    fn apply_params(&mut self, new: Params, in_setup: bool) -> FmiResult {
        if in_setup {
            self.params = new;
            self.rebuild = true;
        } else {
            self.sim
                .set_params(new.clone())
                .map_err(|e| FmiError::error(e.to_string()))?;
            self.params = new;
        }
        self.evaluated = false;
        Ok(())
    }

    /// Parses the bytes of a saved state of this refinement.
    fn read_saved(&self, bytes: &[u8]) -> FmiResult<serial::FinState> {
        let s = serial::from_bytes(bytes)?;
        let (y, warm) = (
            self.sim.state_and_energy().len(),
            self.ws.film_rates().len(),
        );
        let history_fits = |u: &Vec<f64>| u.is_empty() || u.len() == warm;
        if (s.snapshot.y.len(), s.snapshot.warm.len(), s.eval_warm.len()) != (y, warm, warm)
            || !s.snapshot.history.rates.iter().all(history_fits)
        {
            return Err(FmiError::error("FMU state of another film refinement"));
        }
        Ok(s)
    }

    /// The film loop closure residual of the current state [m] (kinematics only, on a scratch
    /// [`Kinematics`]: the workspace and its warm start are not touched).
    fn state_closure(&self) -> f64 {
        let f = &self.sim.model().film;
        let mut kin = Kinematics::new(f);
        film_kinematics(f, &self.sim.state()[2..], &mut kin);
        closure_norm(f, &closure_residual(f, &kin))
    }

    /// The closure residual of the current state, refused (with the cause) if the loop is torn
    /// beyond recovery: not finite, or past [`ME_CLOSURE_LIMIT`].
    fn recoverable_closure(&self) -> FmiResult<f64> {
        let residual = self.state_closure();
        if residual.is_finite() && residual <= ME_CLOSURE_LIMIT {
            return Ok(residual);
        }
        Err(FmiError::error(format!(
            "at t = {}: film loop closure residual {residual:e} m exceeds {ME_CLOSURE_LIMIT:e} m: the loop is torn beyond projection (the importer's integrator left the closed loop; reduce its step or tolerance)",
            self.sim.time()
        )))
    }
}

impl FmuModel for FinModel {
    fn reset(&mut self) -> FmiResult {
        *self = FinModel::new(self.table, self.kind)?;
        Ok(())
    }

    fn time(&self) -> f64 {
        self.sim.time()
    }

    fn set_time(&mut self, t: f64) -> FmiResult {
        self.sim.set_time(t);
        // Model Exchange's evaluations start cold and do not depend on t: fmi2SetTime keeps
        // them. Co-Simulation sets its time only at fmi2SetupExperiment, a new start.
        if self.kind == Kind::CoSimulation {
            self.evaluated = false;
        }
        Ok(())
    }

    fn initialize(&mut self) -> FmiResult<String> {
        // Validates the parameters; evaluation stays lazy (an evaluation moves the warm start).
        self.ensure_sim()?;
        Ok(format!("theta = {}", self.sim.state()[0]))
    }

    fn get_real(&mut self, v: &Variable) -> FmiResult<f64> {
        Ok(match v.role {
            Role::Param(i) => (REAL_PARAMS[i].get)(&self.params),
            Role::Input(0) => self.sim.input(),
            Role::Input(_) => self.sim.swim_speed(),
            Role::State(i) => {
                self.ensure_sim()?;
                self.sim.state_and_energy()[i]
            }
            Role::Derivative(i) => {
                self.ensure_evaluated()?;
                self.dy[i]
            }
            Role::Output(k) => {
                self.ensure_evaluated()?;
                output_value(
                    self.outputs_ws(),
                    &self.sim.model().film,
                    self.table.outputs[k],
                )
            }
        })
    }

    fn get_integer(&mut self, _v: &Variable) -> FmiResult<i32> {
        Ok(integrator_value(self.params.integrator))
    }

    fn set_reals(&mut self, values: &[(&Variable, f64)], in_setup: bool) -> FmiResult {
        let mut new = self.params.clone();
        let mut changed = false;
        let mut inputs = [None; 2];
        for &(v, x) in values {
            match v.role {
                Role::Param(i) => {
                    let info = &REAL_PARAMS[i];
                    info.check_value(x).map_err(|e| {
                        FmiError::error(format!(
                            "{}: {} (got {x})",
                            param_fmi_name(info.name),
                            e.reason
                        ))
                    })?;
                    (info.set)(&mut new, x);
                    changed = true;
                }
                Role::Input(k) => inputs[k] = Some(x),
                _ => unreachable!("the layer sets parameters and inputs only"),
            }
        }
        if changed {
            self.apply_params(new, in_setup)?;
        }
        if let Some(x) = inputs[0] {
            self.sim.set_input(x);
            self.evaluated = false;
        }
        if let Some(u) = inputs[1] {
            self.sim.set_swim_speed(u);
            self.evaluated = false;
        }
        Ok(())
    }

    fn set_integers(&mut self, values: &[(&Variable, i32)], in_setup: bool) -> FmiResult {
        let mut new = self.params.clone();
        for &(v, x) in values {
            debug_assert_eq!(v.role, Role::Param(INTEGRATOR_PARAM));
            new.integrator = integrator_from_value(x)
                .ok_or_else(|| FmiError::error(format!("integrator = {x} is no integrator")))?;
        }
        if values.is_empty() {
            return Ok(());
        }
        self.apply_params(new, in_setup)
    }

    fn states(&mut self, out: &mut [f64]) -> FmiResult {
        self.ensure_sim()?;
        out.copy_from_slice(self.sim.state_and_energy());
        Ok(())
    }

    fn set_states(&mut self, x: &[f64]) -> FmiResult {
        self.sim.set_state_and_energy(x);
        self.evaluated = false;
        Ok(())
    }

    /// The film's rate solve happens here.
    fn derivatives(&mut self, out: &mut [f64]) -> FmiResult {
        self.ensure_evaluated()?;
        out.copy_from_slice(&self.dy);
        Ok(())
    }

    /// The contact penetrations of the film joints [m].
    fn event_indicators(&mut self, out: &mut [f64]) -> FmiResult {
        self.ensure_evaluated()?;
        for (o, c) in out.iter_mut().zip(&self.outputs_ws().contacts) {
            *o = c.depth;
        }
        Ok(())
    }

    /// `Ok(true)` (enterEventMode) when the film loop closure residual exceeds
    /// [`ME_EVENT_CLOSURE`]; fmi2Error past [`ME_CLOSURE_LIMIT`].
    fn completed_integrator_step(&mut self, log: &Log) -> FmiResult<bool> {
        self.ensure_sim()?;
        let residual = self.recoverable_closure()?;
        let event = residual > ME_EVENT_CLOSURE;
        if event {
            log.event(|| format!(
                "at t = {}: film loop closure residual {residual:e} m exceeds {ME_EVENT_CLOSURE:e} m: event requested (projection)",
                self.sim.time()
            ));
        }
        Ok(event)
    }

    /// The model has no discrete states (contact onset only changes the force law, nothing to
    /// iterate); but if the film loop closure residual exceeds [`ME_EVENT_CLOSURE`], the film
    /// angles are projected onto the closure manifold ([`project_closure`], minimal-norm) and
    /// valuesOfContinuousStatesChanged is set. A loop torn past [`ME_CLOSURE_LIMIT`] or a
    /// projection that does not reach [`ME_PROJECTION_ACCEPT`] is fmi2Error, the state left as
    /// it was.
    fn new_discrete_states(&mut self, log: &Log) -> FmiResult<EventInfo> {
        self.ensure_sim()?;
        let before = self.recoverable_closure()?;
        if before <= ME_EVENT_CLOSURE {
            return Ok(EventInfo::default());
        }
        let t = self.sim.time();
        let mut y = self.sim.state().to_vec();
        let after = project_closure(&self.sim.model().film, &mut y[2..], PROJECTION_TOL);
        let finite = y.iter().all(|v| v.is_finite());
        if !finite || after.is_nan() || after > ME_PROJECTION_ACCEPT {
            return Err(FmiError::error(format!(
                "at t = {t}: the projection of the film onto the closed loop failed (closure residual {before:e} m -> {after:e} m, accepted at most {ME_PROJECTION_ACCEPT:e} m{}); the state is left as it was",
                if finite { "" } else { ", non-finite angles" }
            )));
        }
        let moved = y
            .iter()
            .zip(self.sim.state())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        self.sim.set_state(&y);
        self.evaluated = false;
        log.event(|| format!(
            "at t = {t}: film projected onto the closed loop: closure residual {before:e} m -> {after:e} m (largest angle change {moved:e} rad)"
        ));
        Ok(EventInfo {
            values_changed: moved > 0.0,
            ..EventInfo::default()
        })
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> FmiResult {
        self.ensure_sim()?;
        // The simulator stops at the failing internal step, whose state may be non-finite: keep
        // the last communication point instead, so that diagnostics never read NaN.
        let mut before = self.before.take().unwrap_or_default();
        self.sim.snapshot_into(&mut before);
        self.sim.set_time(t);
        self.evaluated = false;
        let result = match self.sim.advance(h) {
            Ok(()) => {
                log.event(|| format!("step {t} -> {} done", self.sim.time()));
                Ok(())
            }
            Err(e @ SimError::BadStep { .. }) => Err(FmiError::error(e.to_string())),
            Err(e) => {
                let kept = self.sim.restore(&before).is_ok();
                // The same diagnosis as the library's experiment: a film too stiff for the
                // internal step is named, with the step and the EI that would do.
                let step = Simulator::uniform_step(h, self.params.dt);
                let why = match TooStiff::diagnose(&self.params, step, &e) {
                    Some(stiff) => stiff.to_string(),
                    None => e.to_string(),
                };
                Err(FmiError::error(format!(
                    "the simulation cannot go on in the step {t} -> {}: {why}{}",
                    t + h,
                    if kept {
                        format!("; the state stays at t = {}", before.t)
                    } else {
                        String::new()
                    }
                )))
            }
        };
        self.before = Some(before);
        result
    }

    /// If the current point was evaluated, the warm starts saved are those from before the
    /// evaluation, which restoring repeats: every number after a restore is then the same, bit
    /// for bit, whatever the importer calls next.
    fn save(&mut self) -> FmiResult<Vec<u8>> {
        let mut snapshot = self.sim.snapshot();
        let mut eval_warm = self.synced_ws().film_rates().to_vec();
        if self.evaluated {
            match self.kind {
                Kind::CoSimulation => snapshot.warm.clone_from(&self.pre_warm),
                Kind::ModelExchange => eval_warm.clone_from(&self.pre_warm),
            }
        }
        Ok(serial::to_bytes(&serial::FinState {
            snapshot,
            eval_warm,
            params: self.params.clone(),
            rebuild: self.rebuild,
            evaluated: self.evaluated,
        }))
    }

    fn check_saved(&self, bytes: &[u8]) -> FmiResult {
        self.read_saved(bytes).map(|_| ())
    }

    fn restore(&mut self, bytes: &[u8]) -> FmiResult {
        let s = self.read_saved(bytes)?;
        self.sim
            .restore(&s.snapshot)
            .map_err(|e| FmiError::error(e.to_string()))?;
        self.ws
            .solver
            .u
            .as_mut_slice()
            .copy_from_slice(&s.eval_warm);
        self.params = s.params;
        self.rebuild = s.rebuild;
        self.evaluated = false;
        self.ws_stale = false;
        if s.evaluated {
            self.ensure_evaluated()?;
        }
        Ok(())
    }

    /// Exact: the forward-mode tangent of the evaluation at the current point ([`tangent()`]),
    /// whose film rates come from one more KKT solve with the rate solver's factorisation at
    /// the solution (implicit function theorem), O(n) per seed. Model Exchange linearises at
    /// its cold-start evaluation, Co-Simulation at the evaluation of the model's workspace. The
    /// results and warm start are never changed (only the rate solver's scratch is).
    fn directional_derivative(
        &mut self,
        unknowns: &[&Variable],
        dx: &[f64],
        du: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        self.ensure_evaluated()?;
        self.synced_ws();
        let model = self.sim.model();
        // The works are no input of anything: only the plant's entries of the seed count.
        let ns = model.state_len();
        let (dir, dinputs) = (&dx[..ns], Inputs::new(du[0], du[1]));
        let t = match &mut self.tangent {
            Some(t) if t.fits(model) => t,
            slot => slot.insert(Tangent::new(model)),
        };
        tangent(
            model,
            self.sim.state(),
            self.sim.inputs(),
            &mut self.ws,
            dir,
            dinputs,
            t,
        )
        .map_err(|e| FmiError::error(format!("model evaluation failed: {e}")))?;
        let f = &model.film;
        for (o, v) in out.iter_mut().zip(unknowns) {
            *o = match v.role {
                Role::Derivative(i) if i < ns => t.dy[i],
                // A work's derivative is its power.
                Role::Derivative(i) => t.powers.terms()[i - ns],
                Role::State(i) => dx[i],
                Role::Output(k) => output_tangent(t, f, self.table.outputs[k]),
                _ => unreachable!("the layer checked the unknowns"),
            };
        }
        Ok(())
    }

    fn summary(&self) -> String {
        match self.kind {
            Kind::CoSimulation => {
                let st = self.sim.stats();
                format!(
                    "terminated at t = {}; internal integration: {} steps, {} rejected, {} evaluations, {} contact onsets located",
                    self.sim.time(),
                    st.steps,
                    st.rejected,
                    st.evaluations,
                    self.sim.located_onsets()
                )
            }
            Kind::ModelExchange => format!("terminated at t = {}", self.sim.time()),
        }
    }
}

/// The directional derivative of an output (see [`output_value`]) in a tangent.
fn output_tangent(t: &Tangent, f: &FilmLayout, o: Output) -> f64 {
    match o {
        Output::TauApplied => t.fin.tau_applied,
        Output::TauP => t.fin.tau_p,
        Output::InertiaFluid => t.fin.inertia_fluid,
        Output::ForceX => t.fin.contact_force[0],
        Output::ForceY => t.fin.contact_force[1],
        Output::ContactForce(j) => t.contact_force[j],
        Output::JointX(j) => t.kin.joint(f, j)[0],
        Output::JointY(j) => t.kin.joint(f, j)[1],
        Output::Power(k) => t.powers.terms()[k],
        Output::Thrust => t.loads.thrust(),
        Output::ClosureResidual => t.closure_norm,
        Output::Load(k) => {
            let l = &t.loads;
            [l.hydro, l.pivot, l.base_right, l.base_left][k / 2][k % 2]
        }
        Output::ThrustDrag => t.loads.thrust_drag(),
        Output::ThrustReactive => t.loads.thrust_reactive(),
        Output::ReactiveForce(i) => t.loads.reactive[i],
        Output::InertiaOuter => t.fin.inertia_outer,
        Output::TauReactive => t.fin.tau_reactive,
        Output::EnergyOuter => t.outer.energy,
        Output::TailX => t.fin.tail_x,
    }
}

/// The value of an output in a workspace.
fn output_value(ws: &Workspace, f: &FilmLayout, o: Output) -> f64 {
    match o {
        Output::TauApplied => ws.fin.tau_applied,
        Output::TauP => ws.fin.tau_p,
        Output::InertiaFluid => ws.fin.inertia_fluid,
        Output::ForceX => ws.fin.contact_force[0],
        Output::ForceY => ws.fin.contact_force[1],
        Output::ContactForce(j) => ws.contact_force[j],
        Output::JointX(j) => ws.kin.joint(f, j)[0],
        Output::JointY(j) => ws.kin.joint(f, j)[1],
        Output::Power(k) => ws.powers.terms()[k],
        Output::Thrust => ws.loads.thrust(),
        Output::ClosureResidual => ws.closure_norm,
        Output::Load(k) => {
            let l = &ws.loads;
            [l.hydro, l.pivot, l.base_right, l.base_left][k / 2][k % 2]
        }
        Output::ThrustDrag => ws.loads.thrust_drag(),
        Output::ThrustReactive => ws.loads.thrust_reactive(),
        Output::ReactiveForce(i) => ws.loads.reactive[i],
        Output::InertiaOuter => ws.fin.inertia_outer,
        Output::TauReactive => ws.fin.tau_reactive,
        Output::EnergyOuter => ws.outer.energy,
        Output::TailX => ws.fin.tail_x,
    }
}

/// The fin's part of an FMU state, and its bytes (little endian, length-checked).
pub mod serial {
    use super::*;

    /// Everything that determines a fin instance's future numbers.
    #[derive(Debug, Clone, PartialEq)]
    pub struct FinState {
        /// The simulator (parameters, time, input, state, warm start of the rate solve).
        pub snapshot: Snapshot,
        /// The film rates the model's own evaluations warm-start from [rad/s].
        pub eval_warm: Vec<f64>,
        /// Parameters as set (differ from the snapshot's while initialisation is pending).
        pub params: Params,
        /// Whether the parameters were changed since the simulator was built (initialisation).
        pub rebuild: bool,
        /// Whether the point was evaluated (restoring evaluates it again, from the same warm
        /// start).
        pub evaluated: bool,
    }

    fn params(w: &mut Writer, p: &Params) {
        for info in REAL_PARAMS {
            w.f64((info.get)(p));
        }
        w.u8(integrator_value(p.integrator) as u8);
    }

    fn read_params(r: &mut Reader) -> FmiResult<Params> {
        let mut p = Params::default();
        for info in REAL_PARAMS {
            (info.set)(&mut p, r.f64()?);
        }
        p.integrator = integrator_from_value(r.u8()? as i32)
            .ok_or_else(|| FmiError::error("serialized FMU state: bad integrator"))?;
        Ok(p)
    }

    /// The state as bytes.
    pub fn to_bytes(s: &FinState) -> Vec<u8> {
        let sn = &s.snapshot;
        let mut w = Writer(Vec::with_capacity(
            256 + 8
                * (sn.y.len()
                    + sn.warm.len()
                    + s.eval_warm.len()
                    + sn.history.rates.iter().map(Vec::len).sum::<usize>()),
        ));
        w.u64(REAL_PARAMS.len() as u64);
        params(&mut w, &sn.params);
        params(&mut w, &s.params);
        w.u8(s.rebuild as u8);
        w.u8(s.evaluated as u8);
        for x in [sn.t, sn.input, sn.swim_speed, sn.h_next, sn.closure_max] {
            w.f64(x);
        }
        for x in [sn.stats.steps, sn.stats.rejected, sn.stats.evaluations] {
            w.u64(x);
        }
        w.vec(&sn.y);
        w.vec(&sn.warm);
        w.vec(&s.eval_warm);
        for (t, u) in sn.history.times.iter().zip(&sn.history.rates) {
            w.f64(*t);
            w.vec(u);
        }
        w.0
    }

    /// Parses bytes written by [`to_bytes`]; nothing non-finite or invalid may enter.
    pub fn from_bytes(bytes: &[u8]) -> FmiResult<FinState> {
        let mut r = Reader(bytes);
        if r.u64()? != REAL_PARAMS.len() as u64 {
            return Err(FmiError::error(
                "serialized FMU state of another parameter layout",
            ));
        }
        let sp = read_params(&mut r)?;
        let params = read_params(&mut r)?;
        let rebuild = r.u8()? != 0;
        let evaluated = r.u8()? != 0;
        let (t, input) = (r.finite("t")?, r.finite("input")?);
        let (swim_speed, h_next) = (r.finite("swim_speed")?, r.finite("h_next")?);
        let closure_max = r.f64()?;
        let stats = Stats {
            steps: r.u64()?,
            rejected: r.u64()?,
            evaluations: r.u64()?,
        };
        let max = bytes.len() / 8;
        let y = r.vec(max)?;
        let warm = r.vec(max)?;
        let eval_warm = r.vec(max)?;
        let mut history = RateHistory::empty();
        for (t, u) in history.times.iter_mut().zip(&mut history.rates) {
            *t = r.f64()?;
            if t.is_infinite() {
                return Err(FmiError::error(
                    "serialized FMU state: a warm-start history time is infinite",
                ));
            }
            *u = r.vec(max)?;
        }
        r.end()?;
        for (what, v) in [
            ("state", &y),
            ("warm start", &warm),
            ("warm start", &eval_warm),
            ("warm-start history", &history.rates[0]),
            ("warm-start history", &history.rates[1]),
        ] {
            if let Some(x) = v.iter().find(|x| !x.is_finite()) {
                return Err(FmiError::error(format!(
                    "serialized FMU state: a {what} entry {x} is not finite"
                )));
            }
        }
        sp.validate()
            .and_then(|()| params.validate())
            .map_err(|e| FmiError::error(format!("serialized FMU state: {e}")))?;
        Ok(FinState {
            snapshot: Snapshot {
                params: sp,
                t,
                input,
                swim_speed,
                h_next,
                y,
                warm,
                history,
                stats,
                closure_max,
            },
            eval_warm,
            params,
            rebuild,
            evaluated,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serialisation_round_trips() {
        let table = refinement::table(1).unwrap();
        let mut m = FinModel::new(table, Kind::CoSimulation).unwrap();
        m.sim.set_input(0.01);
        m.sim.advance(0.01).unwrap();
        let b = m.save().unwrap();
        let s = serial::from_bytes(&b).unwrap();
        assert_eq!(serial::to_bytes(&s), b);
        assert_eq!(s.snapshot.t, m.sim.time());
        assert!(serial::from_bytes(&b[..b.len() - 1]).is_err());
        let mut longer = b.clone();
        longer.push(0);
        assert!(serial::from_bytes(&longer).is_err());
        // And back: the numbers after a restore are those after the save.
        let mut other = FinModel::new(table, Kind::CoSimulation).unwrap();
        other.restore(&b).unwrap();
        m.sim.advance(0.01).unwrap();
        other.sim.advance(0.01).unwrap();
        assert_eq!(m.sim.state(), other.sim.state());
    }

    /// The works through the model: in Co-Simulation the simulator's account, read from the
    /// simulator's first stage without copying it, and each work's derivative its power; in
    /// Model Exchange states set and read back, their derivatives the powers of the point.
    #[test]
    fn the_works_are_states_whose_derivatives_are_the_powers() {
        use table::{POWERS, WORKS};
        let table = refinement::table(1).unwrap();
        let v = |n: &str| table.by_name(n).unwrap();
        let log = Log::quiet();
        let mut cs = FinModel::new(table, Kind::CoSimulation).unwrap();
        cs.initialize().unwrap();
        cs.set_reals(&[(v("tau_A"), 0.02), (v("swim_speed"), 0.05)], false)
            .unwrap();
        let mut sim = Simulator::new(Params::default(), 1).unwrap();
        sim.set_input(0.02);
        sim.set_swim_speed(0.05);
        for k in 0..200 {
            cs.do_step(k as f64 * 1e-3, 1e-3, &log).unwrap();
            sim.advance(1e-3).unwrap();
        }
        let ns = sim.state().len();
        let works: Vec<f64> = WORKS
            .iter()
            .map(|(n, _)| cs.get_real(v(n)).unwrap())
            .collect();
        assert_eq!(works, sim.energy().terms());
        assert!(works[0] > 0.0 && works[7] > 0.0, "{works:?}");
        // Outputs of the point after the steps: the library's evaluation there.
        let ws = sim.evaluate().unwrap().clone();
        for (k, (work, power)) in WORKS.iter().zip(POWERS).enumerate() {
            let p = cs.get_real(v(power.0)).unwrap();
            assert_eq!(p, ws.powers.terms()[k], "{}", power.0);
            assert_eq!(cs.get_real(v(&format!("der({})", work.0))).unwrap(), p);
        }
        assert_eq!(cs.get_real(v("thrust")).unwrap(), ws.loads.thrust());
        let mut contacts = vec![0.0; table.joints];
        cs.event_indicators(&mut contacts).unwrap();
        let depths: Vec<f64> = ws.contacts.iter().map(|c| c.depth).collect();
        assert_eq!(contacts, depths);
        // The directional derivative of a work's derivative is its power's, and of a work along
        // its own seed the seed; the works move nothing else.
        let n = table.n_states();
        let mut dx = vec![0.0; n];
        dx[1] = 1.0;
        dx[ns] = 7.0;
        let unknowns = [
            v("der(W_actuator)"),
            v("P_actuator"),
            v("W_actuator"),
            v("der(omega)"),
        ];
        let mut out = [0.0; 4];
        cs.directional_derivative(&unknowns, &dx, &[0.0, 0.0], &mut out)
            .unwrap();
        assert_eq!(out[0], out[1]);
        assert_eq!(out[0], ws.fin.tau_applied, "d(tau omega)/d omega = tau");
        assert_eq!(out[2], 7.0);
        let mut alone = [0.0; 4];
        dx[1] = 0.0;
        cs.directional_derivative(&unknowns, &dx, &[0.0, 0.0], &mut alone)
            .unwrap();
        assert_eq!([alone[0], alone[1], alone[3]], [0.0; 3]);
        // Model Exchange: the whole state vector, the works after the plant's.
        let mut me = FinModel::new(table, Kind::ModelExchange).unwrap();
        me.initialize().unwrap();
        me.set_reals(&[(v("tau_A"), 0.02)], false).unwrap();
        let mut x = vec![0.0; n];
        me.states(&mut x).unwrap();
        assert_eq!(x[ns..], [0.0; WORKS.len()]);
        x[ns..].copy_from_slice(&works);
        me.set_states(&x).unwrap();
        assert_eq!(me.get_real(v("W_thrust")).unwrap(), works[7]);
        let mut back = vec![0.0; n];
        me.states(&mut back).unwrap();
        assert_eq!(back, x);
        let mut dy = vec![0.0; n];
        me.derivatives(&mut dy).unwrap();
        let powers: Vec<f64> = POWERS
            .iter()
            .map(|p| me.get_real(v(p.0)).unwrap())
            .collect();
        assert_eq!(dy[ns..], powers[..]);
        assert_eq!(dy[ns], 0.02 * x[1], "P_actuator = tau omega");
    }

    /// A co-simulation fin after ten steps (a full warm-start history) and its saved state.
    fn stepped() -> (FinModel, serial::FinState) {
        let table = refinement::table(1).unwrap();
        let mut m = FinModel::new(table, Kind::CoSimulation).unwrap();
        m.sim.set_input(0.01);
        m.sim.advance(0.01).unwrap();
        let s = serial::from_bytes(&m.save().unwrap()).unwrap();
        (m, s)
    }

    #[test]
    fn the_warm_start_history_travels_in_the_saved_state() {
        let (mut m, s) = stepped();
        let h = &s.snapshot.history;
        assert!(h.times.iter().all(|t| t.is_finite()), "{:?}", h.times);
        assert!(h.rates.iter().all(|u| u.len() == s.snapshot.warm.len()));
        assert_eq!(*h, m.sim.snapshot().history);
        // Restored into a fresh instance: the same continuation; without the history, not.
        let table = refinement::table(1).unwrap();
        let mut other = FinModel::new(table, Kind::CoSimulation).unwrap();
        other.restore(&serial::to_bytes(&s)).unwrap();
        let mut forgetful = FinModel::new(table, Kind::CoSimulation).unwrap();
        let mut cleared = s.clone();
        cleared.snapshot.history = RateHistory::empty();
        forgetful.restore(&serial::to_bytes(&cleared)).unwrap();
        for sim in [&mut m.sim, &mut other.sim, &mut forgetful.sim] {
            sim.advance(0.05).unwrap();
        }
        assert_eq!(m.sim.state(), other.sim.state());
        assert_ne!(m.sim.state(), forgetful.sim.state());
    }

    #[test]
    fn a_saved_history_of_another_length_or_not_finite_is_refused() {
        let (m, s) = stepped();
        assert!(m.check_saved(&serial::to_bytes(&s)).is_ok());
        // An empty history (as saved before any step) fits.
        let mut empty = s.clone();
        empty.snapshot.history = RateHistory::empty();
        assert!(m.check_saved(&serial::to_bytes(&empty)).is_ok());
        for i in 0..2 {
            for delta in [-1isize, 1] {
                let mut bad = s.clone();
                let u = &mut bad.snapshot.history.rates[i];
                if delta < 0 {
                    u.pop();
                } else {
                    u.push(0.0);
                }
                let bytes = serial::to_bytes(&bad);
                // The bytes parse (the length is the model's to check) ...
                assert!(serial::from_bytes(&bytes).is_ok());
                // ... but are of another refinement.
                let e = m.check_saved(&bytes).unwrap_err();
                assert!(format!("{e:?}").contains("refinement"), "{e:?}");
            }
            for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut bad = s.clone();
                bad.snapshot.history.rates[i][3] = x;
                let e = serial::from_bytes(&serial::to_bytes(&bad)).unwrap_err();
                assert!(format!("{e:?}").contains("history"), "{e:?}");
                assert!(m.check_saved(&serial::to_bytes(&bad)).is_err());
            }
            for t in [f64::INFINITY, f64::NEG_INFINITY] {
                let mut bad = s.clone();
                bad.snapshot.history.times[i] = t;
                let e = serial::from_bytes(&serial::to_bytes(&bad)).unwrap_err();
                assert!(format!("{e:?}").contains("history"), "{e:?}");
            }
        }
    }
}
