//! The safe FMU instance and the FMI 2.0 state machine: every function has a mask of the
//! states it may be called in ([`Func::mask`]); [`Instance::call`] checks it, runs the body,
//! logs a failure with the function's name and moves to the Error state on `fmi2Error`.
//!
//! Evaluations for outputs, derivatives and event indicators run on the instance's own
//! [`Workspace`] (never the simulator's), so reading outputs never perturbs a Co-Simulation
//! trajectory, and a restored FMU state reproduces the same numbers bit for bit.

use super::model_description::LOG_CATEGORIES;
use super::refinement::Resolved;
use super::variables::{
    integrator_from_value, integrator_value, param_fmi_name, Causality, Output, Role, Table, Type,
    Variability, POWERS,
};
use crate::integrate::simulator::{Snapshot, CLOSURE_LIMIT};
use crate::integrate::{SimError, Simulator, Stats};
use crate::model::film::{
    closure_norm, closure_residual, film_kinematics, project_closure, Kinematics,
};
use crate::model::state::PROJECTION_TOL;
use crate::model::{derivatives, tangent, Params, Tangent, Workspace, REAL_PARAMS};
use std::fmt;
use std::path::PathBuf;

/// fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
}

/// A failed call: the status to return and what to log.
#[derive(Debug, Clone, PartialEq)]
pub struct FmiError {
    /// `Discard`, `Error` or `Fatal`.
    pub status: Status,
    /// The message (the function's name is prefixed when logged).
    pub message: String,
}

impl FmiError {
    /// An `fmi2Error` with a message.
    pub fn error(message: impl Into<String>) -> Self {
        FmiError {
            status: Status::Error,
            message: message.into(),
        }
    }
}

impl fmt::Display for FmiError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}: {}", self.status, self.message)
    }
}

/// Result of an instance function.
pub type FmiResult<T = ()> = Result<T, FmiError>;

/// The interface an instance was created for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// fmi2ModelExchange.
    ModelExchange,
    /// fmi2CoSimulation.
    CoSimulation,
}

/// The states of the FMI 2.0 state machine (bit flags, for the masks).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1 << 0,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1 << 1,
    /// ME event mode.
    EventMode = 1 << 2,
    /// ME continuous-time mode.
    ContinuousTimeMode = 1 << 3,
    /// CS: ready for fmi2DoStep.
    StepComplete = 1 << 4,
    /// CS: a step failed.
    StepFailed = 1 << 5,
    /// CS: a step was cancelled (never: steps are synchronous).
    StepCanceled = 1 << 6,
    /// After fmi2Terminate.
    Terminated = 1 << 7,
    /// After a call returned fmi2Error.
    Error = 1 << 8,
}

const INST: u32 = Mode::Instantiated as u32;
const INIT: u32 = Mode::InitializationMode as u32;
const EVENT: u32 = Mode::EventMode as u32;
const CONT: u32 = Mode::ContinuousTimeMode as u32;
const STEP: u32 = Mode::StepComplete as u32;
const FAILED: u32 = Mode::StepFailed as u32;
const CANCELED: u32 = Mode::StepCanceled as u32;
const TERM: u32 = Mode::Terminated as u32;
const ERR: u32 = Mode::Error as u32;
const ANY: u32 = INST | INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;

/// Which interface a function belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    /// Both.
    Common,
    /// Model Exchange only.
    ModelExchange,
    /// Co-Simulation only.
    CoSimulation,
}

macro_rules! funcs {
    ($( $f:ident: $iface:ident, $mask:expr; )*) => {
        /// Every fmi2 function that takes an instance.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[allow(missing_docs)]
        pub enum Func { $( $f, )* }

        impl Func {
            /// The C name.
            pub fn name(self) -> &'static str {
                match self { $( Func::$f => concat!("fmi2", stringify!($f)), )* }
            }
            /// The states the function may be called in.
            pub fn mask(self) -> u32 {
                match self { $( Func::$f => $mask, )* }
            }
            /// The interface the function belongs to.
            pub fn interface(self) -> Interface {
                match self { $( Func::$f => Interface::$iface, )* }
            }
        }
    };
}

funcs! {
    SetDebugLogging: Common, ANY;
    FreeInstance: Common, ANY;
    SetupExperiment: Common, INST;
    EnterInitializationMode: Common, INST;
    ExitInitializationMode: Common, INIT;
    Terminate: Common, EVENT | CONT | STEP | FAILED;
    Reset: Common, ANY;
    GetReal: Common, INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    GetInteger: Common, INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    GetBoolean: Common, INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    GetString: Common, INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    SetReal: Common, INST | INIT | EVENT | CONT | STEP;
    SetInteger: Common, INST | INIT | EVENT | STEP;
    SetBoolean: Common, INST | INIT | EVENT | STEP;
    SetString: Common, INST | INIT | EVENT | STEP;
    GetFMUstate: Common, INST | INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    SetFMUstate: Common, INST | INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    FreeFMUstate: Common, INST | INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    SerializedFMUstateSize: Common, INST | INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    SerializeFMUstate: Common, INST | INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    DeSerializeFMUstate: Common, INST | INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    GetDirectionalDerivative: Common, INIT | EVENT | CONT | STEP | FAILED | CANCELED | TERM | ERR;
    EnterEventMode: ModelExchange, EVENT | CONT;
    NewDiscreteStates: ModelExchange, EVENT;
    EnterContinuousTimeMode: ModelExchange, EVENT;
    CompletedIntegratorStep: ModelExchange, CONT;
    SetTime: ModelExchange, EVENT | CONT;
    SetContinuousStates: ModelExchange, CONT;
    GetDerivatives: ModelExchange, EVENT | CONT | TERM | ERR;
    GetEventIndicators: ModelExchange, INIT | EVENT | CONT | TERM | ERR;
    GetContinuousStates: ModelExchange, INIT | EVENT | CONT | TERM | ERR;
    GetNominalsOfContinuousStates: ModelExchange, INST | EVENT | CONT | TERM | ERR;
    SetRealInputDerivatives: CoSimulation, INST | INIT | STEP;
    GetRealOutputDerivatives: CoSimulation, STEP | FAILED | CANCELED | TERM | ERR;
    DoStep: CoSimulation, STEP;
    CancelStep: CoSimulation, 0;
    GetStatus: CoSimulation, STEP | FAILED | TERM;
    GetRealStatus: CoSimulation, STEP | FAILED | TERM;
    GetIntegerStatus: CoSimulation, STEP | FAILED | TERM;
    GetBooleanStatus: CoSimulation, STEP | FAILED | TERM;
    GetStringStatus: CoSimulation, STEP | FAILED | TERM;
}

/// The declared log categories.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// `logEvents`.
    Events = 0,
    /// `logStatusWarning`.
    StatusWarning = 1,
    /// `logStatusError`.
    StatusError = 2,
    /// `logAll`.
    All = 3,
}

impl Category {
    /// The declared name.
    pub fn name(self) -> &'static str {
        LOG_CATEGORIES[self as usize].0
    }
}

/// Where log messages go: (status, category, message). The ffi layer wraps the importer's
/// logger in one of these.
pub type Logger = Box<dyn Fn(Status, &str, &str)>;

/// fmi2EventInfo, safe.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    /// newDiscreteStatesNeeded.
    pub new_discrete_states_needed: bool,
    /// terminateSimulation.
    pub terminate_simulation: bool,
    /// nominalsOfContinuousStatesChanged.
    pub nominals_changed: bool,
    /// valuesOfContinuousStatesChanged.
    pub values_changed: bool,
    /// nextEventTimeDefined (never: the model has no time events).
    pub next_event_time: Option<f64>,
}

/// A saved FMU state: everything that determines the instance's future numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuState {
    /// The simulator (parameters, time, input, state, warm start of the rate solve).
    pub snapshot: Snapshot,
    /// The film rates the instance's own evaluations warm-start from [rad/s].
    pub eval_warm: Vec<f64>,
    /// Parameters as set (differ from the snapshot's while initialisation is pending).
    pub params: Params,
    /// Whether the parameters were changed since the simulator was built (initialisation).
    pub rebuild: bool,
    /// Whether the point was evaluated (restoring evaluates it again, from the same warm start).
    pub evaluated: bool,
    /// The state-machine state when the state was saved (restored by fmi2SetFMUstate from the
    /// Error state, the standard's way back after an fmi2Error).
    pub mode: Mode,
}

/// Relative tolerance on `currentCommunicationPoint` (importers accumulate it in floating point).
pub const TIME_DRIFT_TOL: f64 = 1e-9;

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

/// One FMU instance.
pub struct Instance {
    kind: Kind,
    name: String,
    logger: Logger,
    logging_on: bool,
    categories: [bool; 4],
    logging_at_start: (bool, [bool; 4]),
    mode: Mode,
    table: &'static Table,
    resources: Option<PathBuf>,
    params: Params,
    rebuild: bool,
    sim: Simulator,
    start_time: f64,
    stop_time: Option<f64>,
    ws: Workspace,
    dy: Vec<f64>,
    evaluated: bool,
    pre_warm: Vec<f64>,
    /// Scratch of the directional derivatives (sized on first use).
    tangent: Option<Tangent>,
    /// The message of the call that moved the instance to the Error state.
    last_error: Option<String>,
}

impl fmt::Debug for Instance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Instance")
            .field("kind", &self.kind)
            .field("name", &self.name)
            .field("mode", &self.mode)
            .finish_non_exhaustive()
    }
}

impl Instance {
    /// fmi2Instantiate, after the ffi layer checked the pointers and [`super::refinement`]
    /// found the table of the FMU's refinement (and what to log about how).
    pub fn new(
        kind: Kind,
        name: &str,
        resolved: Resolved,
        logging_on: bool,
        logger: Logger,
    ) -> FmiResult<Instance> {
        let Resolved {
            table,
            resources,
            notes,
        } = resolved;
        let params = Params::default();
        let sim = Simulator::new(params.clone(), table.refine)
            .map_err(|e| FmiError::error(format!("default parameters refused: {e}")))?;
        let ws = sim.workspace().clone();
        // logStatusError is on unless switched off; the others follow loggingOn.
        let categories = [logging_on, logging_on, true, logging_on];
        let inst = Instance {
            kind,
            name: name.to_string(),
            logger,
            logging_on,
            categories,
            logging_at_start: (logging_on, categories),
            mode: Mode::Instantiated,
            table,
            resources,
            params,
            rebuild: false,
            dy: vec![0.0; table.n_states()],
            sim,
            start_time: 0.0,
            stop_time: None,
            ws,
            evaluated: false,
            pre_warm: Vec::new(),
            tangent: None,
            last_error: None,
        };
        for (category, status, message) in &notes {
            inst.log(*category, *status, &format!("fmi2Instantiate: {message}"));
        }
        inst.log(
            Category::Events,
            Status::Ok,
            &format!(
                "fmi2Instantiate: {:?} instance {name:?}, {} states, refinement {}",
                kind,
                table.n_states(),
                table.refine
            ),
        );
        Ok(inst)
    }

    /// The interface of this instance.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// The current state of the state machine.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The variable table.
    pub fn table(&self) -> &'static Table {
        self.table
    }

    /// The resources directory given at instantiation, if it exists.
    pub fn resources(&self) -> Option<&PathBuf> {
        self.resources.as_ref()
    }

    /// The simulator (read-only; for tests and diagnostics).
    pub fn simulator(&self) -> &Simulator {
        &self.sim
    }

    /// Whether a message of `category` reaches the logger.
    pub fn logs(&self, category: Category) -> bool {
        match category {
            Category::StatusError => self.categories[2] || (self.logging_on && self.categories[3]),
            c => self.logging_on && (self.categories[c as usize] || self.categories[3]),
        }
    }

    /// Logs a message if its category is on.
    pub fn log(&self, category: Category, status: Status, message: &str) {
        if self.logs(category) {
            (self.logger)(status, category.name(), message);
        }
    }

    /// Logs a failure of `func` (category by status) and moves to Error on `fmi2Error`.
    pub fn fail(&mut self, func: Func, e: &FmiError) {
        let category = match e.status {
            Status::Warning => Category::StatusWarning,
            _ => Category::StatusError,
        };
        self.log(
            category,
            e.status,
            &format!("{}: {}", func.name(), e.message),
        );
        if e.status >= Status::Error {
            if self.mode != Mode::Error {
                self.last_error = Some(format!("{}: {}", func.name(), e.message));
            }
            self.mode = Mode::Error;
        }
    }

    /// Checks that `func` may be called now (interface and state machine).
    pub fn check(&self, func: Func) -> FmiResult {
        let wrong_kind = match func.interface() {
            Interface::Common => false,
            Interface::ModelExchange => self.kind != Kind::ModelExchange,
            Interface::CoSimulation => self.kind != Kind::CoSimulation,
        };
        if wrong_kind {
            return Err(FmiError::error(format!(
                "not available in a {:?} instance (state {:?})",
                self.kind, self.mode
            )));
        }
        if func.mask() & self.mode as u32 == 0 {
            let why = match (&self.last_error, self.mode) {
                (Some(m), Mode::Error) => format!(
                    " (the instance is in Error since \"{m}\"; fmi2Reset, fmi2SetFMUstate or fmi2FreeInstance)"
                ),
                _ => String::new(),
            };
            return Err(FmiError::error(format!(
                "not allowed in state {:?}{why}",
                self.mode
            )));
        }
        Ok(())
    }

    /// Runs `body` as the function `func`: checks the state machine, logs the call under
    /// logAll, and on failure logs the message with the function's name.
    pub fn call<T>(
        &mut self,
        func: Func,
        body: impl FnOnce(&mut Self) -> FmiResult<T>,
    ) -> Result<T, Status> {
        if self.logs(Category::All) {
            self.log(Category::All, Status::Ok, func.name());
        }
        let r = self.check(func).and_then(|()| body(self));
        r.map_err(|e| {
            self.fail(func, &e);
            e.status
        })
    }

    /// fmi2SetDebugLogging: `categories` empty sets all of them.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> FmiResult {
        if categories.is_empty() {
            self.logging_on = on;
            self.categories = [on; 4];
            return Ok(());
        }
        let mut idx = Vec::with_capacity(categories.len());
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => {
                    return Err(FmiError::error(format!(
                        "unknown log category {c:?} (declared: logEvents, logStatusWarning, logStatusError, logAll)"
                    )))
                }
            }
        }
        for i in idx {
            self.categories[i] = on;
        }
        if on {
            self.logging_on = true;
        }
        Ok(())
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> FmiResult {
        if !start.is_finite() {
            return Err(FmiError::error(format!("startTime {start} is not finite")));
        }
        if let Some(s) = stop {
            if s.is_nan() || s < start {
                return Err(FmiError::error(format!(
                    "stopTime {s} is before startTime {start}"
                )));
            }
        }
        self.start_time = start;
        self.stop_time = stop;
        self.sim.set_time(start);
        self.evaluated = false;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.mode = Mode::InitializationMode;
        self.log(Category::Events, Status::Ok, "entered initialization mode");
        Ok(())
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        // Validates the parameters; evaluation stays lazy (an evaluation moves the warm start).
        self.ensure_sim()?;
        self.mode = match self.kind {
            Kind::ModelExchange => Mode::EventMode,
            Kind::CoSimulation => Mode::StepComplete,
        };
        self.log(
            Category::Events,
            Status::Ok,
            &format!(
                "initialized at t = {}: theta = {}, {:?}",
                self.sim.time(),
                self.sim.state()[0],
                self.mode
            ),
        );
        Ok(())
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> FmiResult {
        self.mode = Mode::Terminated;
        let message = match self.kind {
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
        };
        self.log(Category::Events, Status::Ok, &message);
        Ok(())
    }

    /// fmi2Reset: back to the just-instantiated state (default parameters, t = 0).
    pub fn reset(&mut self) -> FmiResult {
        self.params = Params::default();
        self.sim = Simulator::new(self.params.clone(), self.table.refine)
            .map_err(|e| FmiError::error(format!("default parameters refused: {e}")))?;
        self.ws = self.sim.workspace().clone();
        self.rebuild = false;
        self.start_time = 0.0;
        self.stop_time = None;
        self.evaluated = false;
        (self.logging_on, self.categories) = self.logging_at_start;
        self.mode = Mode::Instantiated;
        self.last_error = None;
        self.log(Category::Events, Status::Ok, "reset");
        Ok(())
    }

    fn in_setup(&self) -> bool {
        matches!(self.mode, Mode::Instantiated | Mode::InitializationMode)
    }

    /// Rebuilds the simulator if parameters changed during setup (the initial state depends on
    /// the fixed ones).
    fn ensure_sim(&mut self) -> FmiResult {
        if !self.rebuild {
            return Ok(());
        }
        let input = self.sim.input();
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
        self.sim.set_time(self.start_time);
        self.sim.set_input(input);
        self.ws = self.sim.workspace().clone();
        self.rebuild = false;
        self.evaluated = false;
        Ok(())
    }

    /// Evaluates the model at the current point (once per point). Co-Simulation evaluates on
    /// the simulator's own workspace, exactly as the physics library's experiment does (so an
    /// importer's loop reproduces it), then copies the results to the instance's workspace;
    /// Model Exchange evaluates on the instance's workspace from a cold start. The warm start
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
            Err(mut e) if self.kind == Kind::ModelExchange && e.status == Status::Error => {
                e.status = Status::Discard;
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
                self.ws.clone_from(self.sim.workspace());
            }
            Kind::ModelExchange => {
                self.pre_warm.clear();
                self.pre_warm.extend_from_slice(self.ws.film_rates());
                // A cold start: the derivatives are then a function of (x, u, p) alone, to the
                // last bit. With a warm start carried from the previous call they would depend
                // on the call history at rounding level, which ruins an importer's
                // difference-quotient Jacobian near equilibrium (CVode from rest diverged).
                self.ws.solver.u.fill(0.0);
                derivatives(
                    self.sim.model(),
                    self.sim.state(),
                    self.sim.input(),
                    &mut self.ws,
                    &mut self.dy,
                )
                .map_err(|e| fail(&e))?;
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
            let name = &self.table.vars[self.table.derivative_vr[i] as usize].name;
            return Err(FmiError::error(format!(
                "model evaluation failed at t = {t}: {name} = {} is not finite",
                self.dy[i]
            )));
        }
        self.evaluated = true;
        Ok(())
    }

    fn var(&self, vr: u32, ty: Type) -> FmiResult<&'static super::variables::Variable> {
        match self.table.get(vr) {
            Some(v) if v.ty == ty => Ok(v),
            Some(v) => Err(FmiError::error(format!(
                "value reference {vr} ({}) is not of type {ty:?}",
                v.name
            ))),
            None => Err(FmiError::error(format!("unknown value reference {vr}"))),
        }
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.var(vr, Type::Real)?;
            out[k] = match v.role {
                Role::Param(i) => (REAL_PARAMS[i].get)(&self.params),
                Role::Input => self.sim.input(),
                Role::State(i) => {
                    self.ensure_sim()?;
                    self.sim.state()[i]
                }
                Role::Derivative(i) => {
                    self.ensure_evaluated()?;
                    self.dy[i]
                }
                Role::Output(o) => {
                    self.ensure_evaluated()?;
                    output_value(&self.ws, &self.sim.model().film, o)
                }
                Role::Integrator => unreachable!("the integrator is an enumeration"),
            };
        }
        Ok(())
    }

    /// fmi2GetInteger (the `integrator` enumeration).
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        for (k, &vr) in vrs.iter().enumerate() {
            self.var(vr, Type::Enumeration)?;
            out[k] = integrator_value(self.params.integrator);
        }
        Ok(())
    }

    /// fmi2GetBoolean / fmi2GetString / their setters: the FMU has no such variables.
    pub fn no_variables(&self, vrs: &[u32], ty: &str) -> FmiResult {
        match vrs.first() {
            None => Ok(()),
            Some(vr) => Err(FmiError::error(format!(
                "value reference {vr}: the FMU has no {ty} variables"
            ))),
        }
    }

    /// Checks that a parameter may be set now.
    fn check_param_settable(&self, v: &super::variables::Variable) -> FmiResult {
        let ok = match self.mode {
            Mode::Instantiated | Mode::InitializationMode => true,
            Mode::EventMode | Mode::StepComplete => v.variability == Variability::Tunable,
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            Err(FmiError::error(format!(
                "parameter {} ({:?}) cannot be set in state {:?}",
                v.name, v.variability, self.mode
            )))
        }
    }

    /// Applies changed parameters: at setup they are validated when the simulator is rebuilt;
    /// later (tunable only) at once, reverted if refused.
    fn apply_params(&mut self, new: Params) -> FmiResult {
        if self.in_setup() {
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

    /// fmi2SetReal: parameters (tunable ones after initialisation) and the input.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        let mut new = self.params.clone();
        let mut changed = false;
        let mut input = None;
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.var(vr, Type::Real)?;
            let x = values[k];
            match v.role {
                Role::Param(i) => {
                    self.check_param_settable(v)?;
                    let info = &REAL_PARAMS[i];
                    info.check_value(x).map_err(|e| {
                        FmiError::error(format!(
                            "{}: {}",
                            param_fmi_name(info.name),
                            e.reason.clone() + &format!(" (got {x})")
                        ))
                    })?;
                    (info.set)(&mut new, x);
                    changed = true;
                }
                Role::Input => {
                    if !x.is_finite() {
                        return Err(FmiError::error(format!("tau_A = {x} is not finite")));
                    }
                    input = Some(x);
                }
                _ => {
                    return Err(FmiError::error(format!(
                        "variable {} (value reference {vr}, causality {:?}) cannot be set",
                        v.name, v.causality
                    )))
                }
            }
            if self.mode == Mode::ContinuousTimeMode && v.causality != Causality::Input {
                return Err(FmiError::error(format!(
                    "only inputs can be set in continuous-time mode, not {}",
                    v.name
                )));
            }
        }
        if changed {
            self.apply_params(new)?;
        }
        if let Some(x) = input {
            self.sim.set_input(x);
            self.evaluated = false;
        }
        Ok(())
    }

    /// fmi2SetInteger (the `integrator` enumeration).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        let mut new = self.params.clone();
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.var(vr, Type::Enumeration)?;
            self.check_param_settable(v)?;
            new.integrator = integrator_from_value(values[k]).ok_or_else(|| {
                FmiError::error(format!(
                    "integrator = {}: must be 1 (rk_gill), 2 (rk4) or 3 (dopri5)",
                    values[k]
                ))
            })?;
        }
        if !vrs.is_empty() {
            self.apply_params(new)?;
        }
        Ok(())
    }

    /// fmi2GetFMUstate. If the current point was evaluated, the warm starts saved are those
    /// from before the evaluation, which restoring repeats: every number after a restore is
    /// then the same, bit for bit, whatever the importer calls next.
    pub fn get_state(&mut self) -> FmiResult<FmuState> {
        let mut snapshot = self.sim.snapshot();
        let mut eval_warm = self.ws.film_rates().to_vec();
        if self.evaluated {
            match self.kind {
                Kind::CoSimulation => snapshot.warm.clone_from(&self.pre_warm),
                Kind::ModelExchange => eval_warm.clone_from(&self.pre_warm),
            }
        }
        Ok(FmuState {
            snapshot,
            eval_warm,
            params: self.params.clone(),
            rebuild: self.rebuild,
            evaluated: self.evaluated,
            mode: self.mode,
        })
    }

    /// fmi2SetFMUstate.
    pub fn set_state(&mut self, s: &FmuState) -> FmiResult {
        if s.eval_warm.len() != self.ws.film_rates().len() {
            return Err(FmiError::error("FMU state of another film refinement"));
        }
        let foreign = match s.mode {
            Mode::EventMode | Mode::ContinuousTimeMode => self.kind != Kind::ModelExchange,
            Mode::StepComplete | Mode::StepFailed | Mode::StepCanceled => {
                self.kind != Kind::CoSimulation
            }
            _ => false,
        };
        if foreign {
            return Err(FmiError::error(format!(
                "FMU state saved in state {:?}, not one of a {:?} instance",
                s.mode, self.kind
            )));
        }
        s.params
            .validate()
            .map_err(|e| FmiError::error(format!("FMU state refused: {e}")))?;
        self.sim
            .restore(&s.snapshot)
            .map_err(|e| FmiError::error(e.to_string()))?;
        self.ws
            .solver
            .u
            .as_mut_slice()
            .copy_from_slice(&s.eval_warm);
        self.params = s.params.clone();
        self.rebuild = s.rebuild;
        self.evaluated = false;
        // After an fmi2Error, the state saved before it is the way back (FMI 2.0, 2.1.3).
        if self.mode == Mode::Error && s.mode != Mode::Error {
            self.mode = s.mode;
            self.last_error = None;
        }
        if s.evaluated {
            self.ensure_evaluated()?;
        }
        Ok(())
    }

    /// ME: fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self) -> FmiResult {
        self.mode = Mode::EventMode;
        self.log(
            Category::Events,
            Status::Ok,
            &format!("event at t = {}", self.sim.time()),
        );
        Ok(())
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

    /// ME: fmi2CompletedIntegratorStep: `Ok(true)` (enterEventMode) when the film loop closure
    /// residual exceeds [`ME_EVENT_CLOSURE`]; fmi2Error past [`ME_CLOSURE_LIMIT`]. Never asks
    /// for termination.
    pub fn completed_integrator_step(&mut self) -> FmiResult<bool> {
        self.ensure_sim()?;
        let residual = self.recoverable_closure()?;
        let event = residual > ME_EVENT_CLOSURE;
        if event {
            self.log(
                Category::Events,
                Status::Ok,
                &format!(
                    "at t = {}: film loop closure residual {residual:e} m exceeds {ME_EVENT_CLOSURE:e} m: event requested (projection)",
                    self.sim.time()
                ),
            );
        }
        Ok(event)
    }

    /// ME: fmi2NewDiscreteStates. The model has no discrete states (contact onset only changes
    /// the force law, nothing to iterate); but if the film loop closure residual exceeds
    /// [`ME_EVENT_CLOSURE`], the film angles are projected onto the closure manifold
    /// ([`project_closure`], minimal-norm) and valuesOfContinuousStatesChanged is set. A loop
    /// torn past [`ME_CLOSURE_LIMIT`] or a projection that does not reach
    /// [`ME_PROJECTION_ACCEPT`] is fmi2Error, the state left as it was.
    pub fn new_discrete_states(&mut self) -> FmiResult<EventInfo> {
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
        self.log(
            Category::Events,
            Status::Ok,
            &format!(
                "at t = {t}: film projected onto the closed loop: closure residual {before:e} m -> {after:e} m (largest angle change {moved:e} rad)"
            ),
        );
        Ok(EventInfo {
            values_changed: moved > 0.0,
            ..EventInfo::default()
        })
    }

    /// ME: fmi2EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&mut self) -> FmiResult {
        self.mode = Mode::ContinuousTimeMode;
        Ok(())
    }

    /// ME: fmi2SetTime.
    pub fn set_time(&mut self, t: f64) -> FmiResult {
        if !t.is_finite() {
            return Err(FmiError::error(format!("time {t} is not finite")));
        }
        self.sim.set_time(t);
        Ok(())
    }

    /// ME: fmi2SetContinuousStates.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> FmiResult {
        self.check_len(x.len(), self.table.n_states(), "nx")?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let name = &self.table.vars[self.table.state_vr[i] as usize].name;
            return Err(FmiError::error(format!(
                "x[{i}] ({name}) = {} is not finite",
                x[i]
            )));
        }
        self.sim.set_state(x);
        self.evaluated = false;
        Ok(())
    }

    fn check_len(&self, got: usize, want: usize, what: &str) -> FmiResult {
        if got == want {
            Ok(())
        } else {
            Err(FmiError::error(format!(
                "{what} = {got}, the FMU has {want}"
            )))
        }
    }

    /// ME: fmi2GetContinuousStates.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_len(out.len(), self.table.n_states(), "nx")?;
        self.ensure_sim()?;
        out.copy_from_slice(self.sim.state());
        Ok(())
    }

    /// ME: fmi2GetDerivatives (the film's rate solve happens here).
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_len(out.len(), self.table.n_states(), "nx")?;
        self.ensure_evaluated()?;
        out.copy_from_slice(&self.dy);
        Ok(())
    }

    /// ME: fmi2GetEventIndicators: the contact penetrations of the film joints [m].
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_len(out.len(), self.table.n_event_indicators(), "ni")?;
        self.ensure_evaluated()?;
        for (o, c) in out.iter_mut().zip(&self.ws.contacts) {
            *o = c.depth;
        }
        Ok(())
    }

    /// ME: fmi2GetNominalsOfContinuousStates (angles and rates of order 1).
    pub fn get_nominals(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_len(out.len(), self.table.n_states(), "nx")?;
        out.fill(1.0);
        Ok(())
    }

    /// CS: fmi2DoStep from `t` (within [`TIME_DRIFT_TOL`] of the FMU's time) by `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        self.ensure_sim()?;
        let now = self.sim.time();
        if !(h.is_finite() && h > 0.0) {
            return Err(FmiError::error(format!(
                "communicationStepSize {h} must be positive"
            )));
        }
        let tol = TIME_DRIFT_TOL * now.abs().max(h).max(1e-3);
        if !t.is_finite() || (t - now).abs() > tol {
            return Err(FmiError::error(format!(
                "currentCommunicationPoint {t} differs from the FMU's time {now}"
            )));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + TIME_DRIFT_TOL * stop.abs().max(h) {
                return Err(FmiError::error(format!(
                    "step to {} goes past stopTime {stop}",
                    t + h
                )));
            }
        }
        // The simulator stops at the failing internal step, whose state may be non-finite: keep
        // the last communication point instead, so that diagnostics never read NaN.
        let before = self.sim.snapshot();
        self.sim.set_time(t);
        self.evaluated = false;
        match self.sim.advance(h) {
            Ok(()) => {
                if self.logs(Category::Events) {
                    self.log(
                        Category::Events,
                        Status::Ok,
                        &format!("step {t} -> {} done", self.sim.time()),
                    );
                }
                Ok(())
            }
            Err(e @ SimError::BadStep { .. }) => Err(FmiError::error(e.to_string())),
            Err(e) => {
                let kept = self.sim.restore(&before).is_ok();
                Err(FmiError::error(format!(
                    "the simulation cannot go on in the step {t} -> {}: {e}{}",
                    t + h,
                    if kept {
                        format!("; the state stays at t = {}", before.t)
                    } else {
                        String::new()
                    }
                )))
            }
        }
    }

    /// CS: fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.sim.time()
    }

    /// The integration counters.
    pub fn stats(&self) -> Stats {
        self.sim.stats()
    }

    /// fmi2GetDirectionalDerivative: d unknowns / d knowns . dv, for unknowns among the
    /// outputs and state derivatives and knowns among the states and the input, exact: the
    /// forward-mode tangent of the evaluation at the current point ([`tangent()`]), whose film
    /// rates come from one more KKT solve with the rate solver's factorisation at the
    /// solution (implicit function theorem), O(n) per seed. Model Exchange linearises at its
    /// cold-start evaluation, Co-Simulation at the evaluation of the instance's workspace.
    /// The instance's results and warm start are never changed (only the rate solver's
    /// scratch is).
    pub fn directional_derivative(
        &mut self,
        unknown_vrs: &[u32],
        known_vrs: &[u32],
        dv: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        let mut unknowns = Vec::with_capacity(unknown_vrs.len());
        for &vr in unknown_vrs {
            let v = self.var(vr, Type::Real)?;
            match v.role {
                Role::Derivative(_) | Role::Output(_) => unknowns.push(v),
                Role::State(_) if v.causality == Causality::Output => unknowns.push(v),
                _ => {
                    return Err(FmiError::error(format!(
                        "unknown {} is neither an output nor a state derivative",
                        v.name
                    )))
                }
            }
        }
        let mut knowns = Vec::with_capacity(known_vrs.len());
        for &vr in known_vrs {
            let v = self.var(vr, Type::Real)?;
            match v.role {
                Role::State(_) | Role::Input => knowns.push(v),
                _ => {
                    return Err(FmiError::error(format!(
                        "known {} is neither a state nor the input",
                        v.name
                    )))
                }
            }
        }
        if let Some(d) = dv.iter().find(|d| !d.is_finite()) {
            return Err(FmiError::error(format!("seed {d} is not finite")));
        }
        self.ensure_evaluated()?;
        let scale = dv.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        if scale == 0.0 {
            out.fill(0.0);
            return Ok(());
        }
        let model = self.sim.model();
        let mut dir = vec![0.0; model.state_len()];
        let mut dtau = 0.0;
        for (v, d) in knowns.iter().zip(dv) {
            match v.role {
                Role::State(i) => dir[i] += d,
                Role::Input => dtau += d,
                _ => unreachable!("checked"),
            }
        }
        let t = match &mut self.tangent {
            Some(t) if t.fits(model) => t,
            slot => slot.insert(Tangent::new(model)),
        };
        tangent(
            model,
            self.sim.state(),
            self.sim.input(),
            &mut self.ws,
            &dir,
            dtau,
            t,
        )
        .map_err(|e| FmiError::error(format!("model evaluation failed: {e}")))?;
        let f = &model.film;
        for (o, v) in out.iter_mut().zip(&unknowns) {
            *o = match v.role {
                Role::Derivative(i) => t.dy[i],
                Role::State(i) => dir[i],
                Role::Output(which) => output_tangent(t, f, which),
                _ => unreachable!("checked"),
            };
        }
        Ok(())
    }
}

/// The directional derivative of an output (see [`output_value`]) in a tangent.
fn output_tangent(t: &Tangent, f: &crate::model::film::FilmLayout, o: Output) -> f64 {
    match o {
        Output::TauApplied => t.fin.tau_applied,
        Output::TauP => t.fin.tau_p,
        Output::InertiaFluid => t.fin.inertia_fluid,
        Output::ForceX => t.fin.contact_force[0],
        Output::ForceY => t.fin.contact_force[1],
        Output::ContactForce(j) => t.contact_force[j],
        Output::JointX(j) => t.kin.joint(f, j)[0],
        Output::JointY(j) => t.kin.joint(f, j)[1],
        Output::Power(k) => t.powers.terms()[k.min(POWERS.len() - 1)],
        Output::ClosureResidual => t.closure_norm,
        Output::Load(k) => {
            let l = &t.loads;
            [l.hydro, l.pivot, l.base_right, l.base_left][k / 2][k % 2]
        }
    }
}

/// The value of an output in a workspace.
fn output_value(ws: &Workspace, f: &crate::model::film::FilmLayout, o: Output) -> f64 {
    match o {
        Output::TauApplied => ws.fin.tau_applied,
        Output::TauP => ws.fin.tau_p,
        Output::InertiaFluid => ws.fin.inertia_fluid,
        Output::ForceX => ws.fin.contact_force[0],
        Output::ForceY => ws.fin.contact_force[1],
        Output::ContactForce(j) => ws.contact_force[j],
        Output::JointX(j) => ws.kin.joint(f, j)[0],
        Output::JointY(j) => ws.kin.joint(f, j)[1],
        Output::Power(k) => ws.powers.terms()[k.min(POWERS.len() - 1)],
        Output::ClosureResidual => ws.closure_norm,
        Output::Load(k) => {
            let l = &ws.loads;
            [l.hydro, l.pivot, l.base_right, l.base_left][k / 2][k % 2]
        }
    }
}

/// Byte serialisation of an [`FmuState`] (little endian, versioned, length-checked).
pub mod serial {
    use super::*;

    const MAGIC: &[u8; 8] = b"LAMFIN02";

    const MODES: [Mode; 9] = [
        Mode::Instantiated,
        Mode::InitializationMode,
        Mode::EventMode,
        Mode::ContinuousTimeMode,
        Mode::StepComplete,
        Mode::StepFailed,
        Mode::StepCanceled,
        Mode::Terminated,
        Mode::Error,
    ];

    /// The state as bytes.
    pub fn to_bytes(s: &FmuState) -> Vec<u8> {
        let mut b = Vec::with_capacity(64 + 8 * (s.snapshot.y.len() + 2 * s.eval_warm.len()));
        b.extend_from_slice(MAGIC);
        let params = |b: &mut Vec<u8>, p: &Params| {
            for info in REAL_PARAMS {
                b.extend_from_slice(&(info.get)(p).to_le_bytes());
            }
            b.push(integrator_value(p.integrator) as u8);
        };
        let vec = |b: &mut Vec<u8>, v: &[f64]| {
            b.extend_from_slice(&(v.len() as u64).to_le_bytes());
            for x in v {
                b.extend_from_slice(&x.to_le_bytes());
            }
        };
        let sn = &s.snapshot;
        b.extend_from_slice(&(REAL_PARAMS.len() as u64).to_le_bytes());
        params(&mut b, &sn.params);
        params(&mut b, &s.params);
        b.push(s.rebuild as u8);
        b.push(s.evaluated as u8);
        b.push(MODES.iter().position(|&m| m == s.mode).unwrap_or(0) as u8);
        for x in [sn.t, sn.input, sn.h_next, sn.closure_max] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        for x in [sn.stats.steps, sn.stats.rejected, sn.stats.evaluations] {
            b.extend_from_slice(&x.to_le_bytes());
        }
        vec(&mut b, &sn.y);
        vec(&mut b, &sn.warm);
        vec(&mut b, &s.eval_warm);
        b
    }

    struct Reader<'a>(&'a [u8]);

    impl Reader<'_> {
        fn take(&mut self, n: usize) -> FmiResult<&[u8]> {
            if self.0.len() < n {
                return Err(FmiError::error("serialized FMU state is truncated"));
            }
            let (a, rest) = self.0.split_at(n);
            self.0 = rest;
            Ok(a)
        }
        fn u64(&mut self) -> FmiResult<u64> {
            Ok(u64::from_le_bytes(
                self.take(8)?.try_into().unwrap_or([0; 8]),
            ))
        }
        fn f64(&mut self) -> FmiResult<f64> {
            Ok(f64::from_bits(self.u64()?))
        }
        fn u8(&mut self) -> FmiResult<u8> {
            Ok(self.take(1)?[0])
        }
        fn params(&mut self) -> FmiResult<Params> {
            let mut p = Params::default();
            for info in REAL_PARAMS {
                (info.set)(&mut p, self.f64()?);
            }
            p.integrator = integrator_from_value(self.u8()? as i32)
                .ok_or_else(|| FmiError::error("serialized FMU state: bad integrator"))?;
            Ok(p)
        }
        fn vec(&mut self, max: usize) -> FmiResult<Vec<f64>> {
            let n = self.u64()? as usize;
            if n > max {
                return Err(FmiError::error("serialized FMU state: bad vector length"));
            }
            (0..n).map(|_| self.f64()).collect()
        }
    }

    /// Parses bytes written by [`to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> FmiResult<FmuState> {
        let mut r = Reader(bytes);
        if r.take(8)? != MAGIC {
            return Err(FmiError::error(
                "not a serialized LaminatedFin FMU state (bad magic)",
            ));
        }
        if r.u64()? != REAL_PARAMS.len() as u64 {
            return Err(FmiError::error(
                "serialized FMU state of another parameter layout",
            ));
        }
        let sp = r.params()?;
        let params = r.params()?;
        let rebuild = r.u8()? != 0;
        let evaluated = r.u8()? != 0;
        let mode = *MODES
            .get(r.u8()? as usize)
            .ok_or_else(|| FmiError::error("serialized FMU state: bad state-machine state"))?;
        let (t, input, h_next, closure_max) = (r.f64()?, r.f64()?, r.f64()?, r.f64()?);
        let stats = Stats {
            steps: r.u64()?,
            rejected: r.u64()?,
            evaluations: r.u64()?,
        };
        let max = bytes.len() / 8;
        let y = r.vec(max)?;
        let warm = r.vec(max)?;
        let eval_warm = r.vec(max)?;
        if !r.0.is_empty() {
            return Err(FmiError::error("serialized FMU state has trailing bytes"));
        }
        // Bytes from outside: nothing non-finite may enter the instance.
        let scalars = [("t", t), ("input", input), ("h_next", h_next)];
        if let Some((what, v)) = scalars.iter().find(|(_, v)| !v.is_finite()) {
            return Err(FmiError::error(format!(
                "serialized FMU state: {what} = {v} is not finite"
            )));
        }
        for (what, v) in [
            ("state", &y),
            ("warm start", &warm),
            ("warm start", &eval_warm),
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
        Ok(FmuState {
            snapshot: Snapshot {
                params: sp,
                t,
                input,
                // Not serialized: the FMU has no swim-speed input yet (still water).
                swim_speed: 0.0,
                h_next,
                y,
                warm,
                stats,
                closure_max,
            },
            eval_warm,
            params,
            rebuild,
            evaluated,
            mode,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quiet(kind: Kind) -> Instance {
        let r = Resolved::bare(1).unwrap();
        Instance::new(kind, "t", r, false, Box::new(|_, _, _| {})).unwrap()
    }

    #[test]
    fn state_machine_refuses_a_step_before_initialisation() {
        let mut i = quiet(Kind::CoSimulation);
        assert_eq!(
            i.call(Func::DoStep, |i| i.do_step(0.0, 1e-3)),
            Err(Status::Error)
        );
        assert_eq!(i.mode(), Mode::Error);
        assert!(i.call(Func::Reset, |i| i.reset()).is_ok());
        assert_eq!(i.mode(), Mode::Instantiated);
        assert!(i.call(Func::GetDerivatives, |_| Ok(())).is_err());
    }

    #[test]
    fn serialisation_round_trips() {
        let mut i = quiet(Kind::CoSimulation);
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        i.set_real(&[i.table().input_vr], &[0.01]).unwrap();
        i.do_step(0.0, 0.01).unwrap();
        let s = i.get_state().unwrap();
        let b = serial::to_bytes(&s);
        assert_eq!(serial::from_bytes(&b).unwrap(), s);
        assert!(serial::from_bytes(&b[..b.len() - 1]).is_err());
    }
}
