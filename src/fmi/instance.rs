//! The safe FMU instance and the FMI 2.0 state machine, written once for every model: every
//! function has a mask of the states it may be called in ([`Func::mask`]); [`Instance::call`]
//! checks it, runs the body, logs a failure with the function's name and moves to the Error
//! state on `fmi2Error`. The instance checks what the variable table decides (value
//! references, types, causality and variability against the state, lengths, finite values,
//! communication points) before the model ([`FmuModel`]) sees a call, and keeps the FMU states.

use super::variables::{Causality, Role, Table, Type, Variability, Variable};
use crate::fmi2::model_description::LOG_CATEGORIES;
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

/// What the state machine needs of a function: its C name, the states it may be called in
/// and its interface ([`Func`] for FMI 2.0, [`Func3`] for FMI 3.0).
pub trait Function: Copy {
    /// The C name.
    fn name(self) -> &'static str;
    /// The states the function may be called in.
    fn mask(self) -> u32;
    /// The interface the function belongs to.
    fn interface(self) -> Interface;
}

macro_rules! funcs {
    ($enum:ident, $prefix:literal, $doc:literal, { $( $f:ident: $iface:ident, $mask:expr; )* }) => {
        #[doc = $doc]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        #[allow(missing_docs)]
        pub enum $enum { $( $f, )* }

        impl $enum {
            /// The C name.
            pub fn name(self) -> &'static str {
                match self { $( $enum::$f => concat!($prefix, stringify!($f)), )* }
            }
            /// The states the function may be called in.
            pub fn mask(self) -> u32 {
                match self { $( $enum::$f => $mask, )* }
            }
            /// The interface the function belongs to.
            pub fn interface(self) -> Interface {
                match self { $( $enum::$f => Interface::$iface, )* }
            }
        }

        impl Function for $enum {
            fn name(self) -> &'static str {
                $enum::name(self)
            }
            fn mask(self) -> u32 {
                $enum::mask(self)
            }
            fn interface(self) -> Interface {
                $enum::interface(self)
            }
        }
    };
}

funcs! { Func, "fmi2", "Every fmi2 function that takes an instance.", {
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
}}

// FMI 3.0's states map onto the same bits: its Step Mode is `StepComplete`; it has no
// StepFailed or StepCanceled, and the Error state is this library's, as in FMI 2.0 (after an
// fmi3Error only getters, FMU states, fmi3Reset and fmi3FreeInstance). Configuration,
// clock-activation and intermediate-update modes never occur: the FMUs have no structural
// parameters, no clocks and no intermediate updates. The functions of those modes pass the
// state machine (ANY) and are refused by their bodies, which say why.
// The getters work in Instantiated too (FMI 3.0 reads start values there), for the variables
// that have one ([`Instance::get_real`] refuses the others).
const GETTABLE: u32 = INST | INIT | EVENT | CONT | STEP | TERM | ERR;
const PARTIALS: u32 = INIT | EVENT | CONT | STEP | TERM | ERR;
funcs! { Func3, "fmi3", "Every fmi3 function that takes an instance.", {
    SetDebugLogging: Common, ANY;
    FreeInstance: Common, ANY;
    EnterInitializationMode: Common, INST;
    ExitInitializationMode: Common, INIT;
    Terminate: Common, EVENT | CONT | STEP;
    Reset: Common, ANY;
    GetFloat64: Common, GETTABLE;
    GetInt64: Common, GETTABLE;
    GetFloat32: Common, GETTABLE;
    GetInt8: Common, GETTABLE;
    GetUInt8: Common, GETTABLE;
    GetInt16: Common, GETTABLE;
    GetUInt16: Common, GETTABLE;
    GetInt32: Common, GETTABLE;
    GetUInt32: Common, GETTABLE;
    GetUInt64: Common, GETTABLE;
    GetBoolean: Common, GETTABLE;
    GetString: Common, GETTABLE;
    GetBinary: Common, GETTABLE;
    SetFloat64: Common, INST | INIT | EVENT | CONT | STEP;
    SetInt64: Common, INST | INIT | EVENT | STEP;
    SetFloat32: Common, INST | INIT | EVENT | STEP;
    SetInt8: Common, INST | INIT | EVENT | STEP;
    SetUInt8: Common, INST | INIT | EVENT | STEP;
    SetInt16: Common, INST | INIT | EVENT | STEP;
    SetUInt16: Common, INST | INIT | EVENT | STEP;
    SetInt32: Common, INST | INIT | EVENT | STEP;
    SetUInt32: Common, INST | INIT | EVENT | STEP;
    SetUInt64: Common, INST | INIT | EVENT | STEP;
    SetBoolean: Common, INST | INIT | EVENT | STEP;
    SetString: Common, INST | INIT | EVENT | STEP;
    SetBinary: Common, INST | INIT | EVENT | STEP;
    GetNumberOfVariableDependencies: Common, ANY;
    GetVariableDependencies: Common, ANY;
    GetFMUState: Common, ANY;
    SetFMUState: Common, ANY;
    FreeFMUState: Common, ANY;
    SerializedFMUStateSize: Common, ANY;
    SerializeFMUState: Common, ANY;
    DeserializeFMUState: Common, ANY;
    GetDirectionalDerivative: Common, PARTIALS;
    GetAdjointDerivative: Common, PARTIALS;
    EnterConfigurationMode: Common, ANY;
    ExitConfigurationMode: Common, ANY;
    GetClock: Common, ANY;
    SetClock: Common, ANY;
    GetIntervalDecimal: Common, ANY;
    GetIntervalFraction: Common, ANY;
    GetShiftDecimal: Common, ANY;
    GetShiftFraction: Common, ANY;
    SetIntervalDecimal: Common, ANY;
    SetIntervalFraction: Common, ANY;
    SetShiftDecimal: Common, ANY;
    SetShiftFraction: Common, ANY;
    EvaluateDiscreteStates: Common, ANY;
    GetNumberOfContinuousStates: Common, ANY;
    GetNumberOfEventIndicators: Common, ANY;
    EnterEventMode: ModelExchange, CONT;
    UpdateDiscreteStates: ModelExchange, EVENT;
    EnterContinuousTimeMode: ModelExchange, EVENT;
    CompletedIntegratorStep: ModelExchange, CONT;
    SetTime: ModelExchange, EVENT | CONT;
    SetContinuousStates: ModelExchange, CONT;
    GetContinuousStateDerivatives: ModelExchange, INIT | EVENT | CONT | TERM | ERR;
    GetEventIndicators: ModelExchange, INIT | EVENT | CONT | TERM | ERR;
    GetContinuousStates: ModelExchange, INIT | EVENT | CONT | TERM | ERR;
    GetNominalsOfContinuousStates: ModelExchange, INIT | EVENT | CONT | TERM | ERR;
    EnterStepMode: CoSimulation, ANY;
    GetOutputDerivatives: CoSimulation, ANY;
    DoStep: CoSimulation, STEP;
    ActivateModelPartition: CoSimulation, ANY;
}}

/// The FMI version an instance serves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// FMI 2.0.
    Fmi2,
    /// FMI 3.0.
    Fmi3,
}

impl Version {
    /// The standard's name of a state of the state machine.
    pub fn mode_name(self, mode: Mode) -> &'static str {
        match (self, mode) {
            (Version::Fmi3, Mode::StepComplete) => "StepMode",
            (_, Mode::Instantiated) => "Instantiated",
            (_, Mode::InitializationMode) => "InitializationMode",
            (_, Mode::EventMode) => "EventMode",
            (_, Mode::ContinuousTimeMode) => "ContinuousTimeMode",
            (_, Mode::StepComplete) => "StepComplete",
            (_, Mode::StepFailed) => "StepFailed",
            (_, Mode::StepCanceled) => "StepCanceled",
            (_, Mode::Terminated) => "Terminated",
            (_, Mode::Error) => "Error",
        }
    }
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

/// The instance's logger and its filter (fmi2SetDebugLogging); models log through it.
pub struct Log {
    logger: Logger,
    logging_on: bool,
    categories: [bool; 4],
}

impl Log {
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

    /// A logger that drops everything (for tests of models).
    pub fn quiet() -> Log {
        Log {
            logger: Box::new(|_, _, _| {}),
            logging_on: false,
            categories: [false; 4],
        }
    }

    /// Logs an event (logEvents, fmi2OK), building the message only if it is logged.
    pub fn event(&self, message: impl FnOnce() -> String) {
        if self.logs(Category::Events) {
            (self.logger)(Status::Ok, Category::Events.name(), &message());
        }
    }
}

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

/// A saved FMU state: the model's bytes ([`FmuModel::save`]), the FMU they belong to and the
/// state machine's state.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuState {
    /// The GUID of the FMU (model and variant) whose instance saved it.
    pub guid: String,
    /// The state-machine state when the state was saved (restored by fmi2SetFMUstate from the
    /// Error state, the standard's way back after an fmi2Error).
    pub mode: Mode,
    /// The model's state.
    pub data: Vec<u8>,
}

/// Relative tolerance on `currentCommunicationPoint` (importers accumulate it in floating point).
pub const TIME_DRIFT_TOL: f64 = 1e-9;

/// What fmi2Instantiate found for a GUID and a resource location: the FMU's table, the model
/// to serve it, the resources directory (if it exists) and what to log once the instance (hence
/// its logging filter) exists.
pub struct Resolved {
    /// The variable table.
    pub table: &'static Table,
    /// The GUID the instance was created with (checked against the table).
    pub guid: String,
    /// Makes the model for an interface.
    pub make: Box<dyn FnOnce(Kind) -> FmiResult<Box<dyn FmuModel>>>,
    /// The resources directory, if the location names an existing one.
    pub resources: Option<PathBuf>,
    /// Messages for the instance's log: (category, status, text).
    pub notes: Vec<(Category, Status, String)>,
}

impl fmt::Debug for Resolved {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Resolved")
            .field("model", &self.table.info.identifier)
            .field("guid", &self.guid)
            .field("resources", &self.resources)
            .field("notes", &self.notes)
            .finish()
    }
}

use super::model::FmuModel;

/// One FMU instance.
pub struct Instance {
    version: Version,
    kind: Kind,
    name: String,
    log: Log,
    logging_at_start: (bool, [bool; 4]),
    mode: Mode,
    table: &'static Table,
    guid: String,
    resources: Option<PathBuf>,
    stop_time: Option<f64>,
    model: Box<dyn FmuModel>,
    /// The message of the call that moved the instance to the Error state.
    last_error: Option<String>,
}

impl fmt::Debug for Instance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Instance")
            .field("model", &self.table.info.identifier)
            .field("kind", &self.kind)
            .field("name", &self.name)
            .field("mode", &self.mode)
            .finish_non_exhaustive()
    }
}

impl Instance {
    /// fmi2Instantiate, after the ffi layer checked the pointers and [`super::models`] found
    /// the FMU's model and table (and what to log about how).
    pub fn new(
        kind: Kind,
        name: &str,
        resolved: Resolved,
        logging_on: bool,
        logger: Logger,
    ) -> FmiResult<Instance> {
        Instance::with_version(Version::Fmi2, kind, name, resolved, logging_on, logger)
    }

    /// An instance of either version ([`Instance::new`] is FMI 2.0's).
    pub fn with_version(
        version: Version,
        kind: Kind,
        name: &str,
        resolved: Resolved,
        logging_on: bool,
        logger: Logger,
    ) -> FmiResult<Instance> {
        let Resolved {
            table,
            guid,
            make,
            resources,
            notes,
        } = resolved;
        let model = make(kind)?;
        // logStatusError is on unless switched off; the others follow loggingOn.
        let categories = [logging_on, logging_on, true, logging_on];
        let inst = Instance {
            version,
            kind,
            name: name.to_string(),
            log: Log {
                logger,
                logging_on,
                categories,
            },
            logging_at_start: (logging_on, categories),
            mode: Mode::Instantiated,
            table,
            guid,
            resources,
            stop_time: None,
            model,
            last_error: None,
        };
        let instantiate = inst.instantiate_name();
        for (category, status, message) in &notes {
            inst.log(*category, *status, &format!("{instantiate}: {message}"));
        }
        inst.log.event(|| {
            format!(
                "{instantiate}: {:?} instance {name:?} of {}, {} states",
                kind,
                table.info.identifier,
                table.n_states(),
            )
        });
        Ok(inst)
    }

    /// The C name of the function that made this instance.
    pub fn instantiate_name(&self) -> &'static str {
        match (self.version, self.kind) {
            (Version::Fmi2, _) => "fmi2Instantiate",
            (Version::Fmi3, Kind::ModelExchange) => "fmi3InstantiateModelExchange",
            (Version::Fmi3, Kind::CoSimulation) => "fmi3InstantiateCoSimulation",
        }
    }

    /// The FMI version this instance serves.
    pub fn version(&self) -> Version {
        self.version
    }

    /// The interface of this instance.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// The current state of the state machine.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The standard's name of the current state (FMI 3.0's Step Mode is `StepComplete`).
    pub fn mode_name(&self) -> &'static str {
        self.version.mode_name(self.mode)
    }

    /// The variable table.
    pub fn table(&self) -> &'static Table {
        self.table
    }

    /// The GUID the instance was created with.
    pub fn guid(&self) -> &str {
        &self.guid
    }

    /// The resources directory given at instantiation, if it exists.
    pub fn resources(&self) -> Option<&PathBuf> {
        self.resources.as_ref()
    }

    /// Whether a message of `category` reaches the logger.
    pub fn logs(&self, category: Category) -> bool {
        self.log.logs(category)
    }

    /// Logs a message if its category is on.
    pub fn log(&self, category: Category, status: Status, message: &str) {
        self.log.log(category, status, message);
    }

    /// Logs a failure of `func` (category by status) and moves to Error on `fmi2Error`.
    pub fn fail(&mut self, func: impl Function, e: &FmiError) {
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
    pub fn check(&self, func: impl Function) -> FmiResult {
        let wrong_kind = match func.interface() {
            Interface::Common => false,
            Interface::ModelExchange => self.kind != Kind::ModelExchange,
            Interface::CoSimulation => self.kind != Kind::CoSimulation,
        };
        if wrong_kind {
            return Err(FmiError::error(format!(
                "not available in a {:?} instance (state {})",
                self.kind,
                self.mode_name()
            )));
        }
        if func.mask() & self.mode as u32 == 0 {
            let why = match (&self.last_error, self.mode) {
                (Some(m), Mode::Error) => {
                    let ways = match self.version {
                        Version::Fmi2 => "fmi2Reset, fmi2SetFMUstate or fmi2FreeInstance",
                        Version::Fmi3 => "fmi3Reset, fmi3SetFMUState or fmi3FreeInstance",
                    };
                    format!(" (the instance is in Error since \"{m}\"; {ways})")
                }
                _ => String::new(),
            };
            return Err(FmiError::error(format!(
                "not allowed in state {}{why}",
                self.mode_name()
            )));
        }
        Ok(())
    }

    /// Runs `body` as the function `func`: checks the state machine, logs the call under
    /// logAll, and on failure logs the message with the function's name.
    pub fn call<T, F: Function>(
        &mut self,
        func: F,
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
            self.log.logging_on = on;
            self.log.categories = [on; 4];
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
            self.log.categories[i] = on;
        }
        if on {
            self.log.logging_on = true;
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
        self.model.set_time(start)?;
        self.stop_time = stop;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.mode = Mode::InitializationMode;
        self.log.event(|| "entered initialization mode".into());
        Ok(())
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        let what = self.model.initialize()?;
        self.mode = match self.kind {
            Kind::ModelExchange => Mode::EventMode,
            Kind::CoSimulation => Mode::StepComplete,
        };
        self.log.event(|| {
            format!(
                "initialized at t = {}: {what}, {}",
                self.model.time(),
                self.mode_name()
            )
        });
        Ok(())
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> FmiResult {
        self.mode = Mode::Terminated;
        let message = self.model.summary();
        self.log.event(|| message);
        Ok(())
    }

    /// fmi2Reset: back to the just-instantiated state (default parameters, t = 0).
    pub fn reset(&mut self) -> FmiResult {
        self.model.reset()?;
        self.stop_time = None;
        (self.log.logging_on, self.log.categories) = self.logging_at_start;
        self.mode = Mode::Instantiated;
        self.last_error = None;
        self.log.event(|| "reset".into());
        Ok(())
    }

    fn in_setup(&self) -> bool {
        matches!(self.mode, Mode::Instantiated | Mode::InitializationMode)
    }

    fn var(&self, vr: u32, ty: Type) -> FmiResult<&'static Variable> {
        let table: &'static Table = self.table;
        // The base type, whichever enumeration type an Enumeration is declared as.
        match table.get(vr) {
            Some(v) if std::mem::discriminant(&v.ty) == std::mem::discriminant(&ty) => Ok(v),
            Some(v) => Err(FmiError::error(format!(
                "value reference {vr} ({}) is not of type {}",
                v.name,
                type_name(ty, self.version)
            ))),
            None => Err(FmiError::error(format!("unknown value reference {vr}"))),
        }
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> FmiResult {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.var(vr, Type::Real)?;
            self.check_readable(&v.name, v.start.is_some())?;
            out[k] = self.model.get_real(v)?;
        }
        Ok(())
    }

    /// fmi2GetInteger (enumerations).
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> FmiResult {
        for (k, &vr) in vrs.iter().enumerate() {
            let v = self.var(vr, Type::Enumeration(0))?;
            self.check_readable(&v.name, v.start.is_some())?;
            out[k] = self.model.get_integer(v)?;
        }
        Ok(())
    }

    /// Before initialisation (FMI 3.0's Instantiated; FMI 2.0 reads nothing there) only the
    /// variables with a start value, the parameters and the inputs, have a value to read.
    pub fn check_readable(&self, name: &str, has_start: bool) -> FmiResult {
        if self.mode == Mode::Instantiated && !has_start {
            return Err(FmiError::error(format!(
                "{name} has no value before initialization (in Instantiated only the \
                 parameters and the inputs, which have start values, can be read)"
            )));
        }
        Ok(())
    }

    /// fmi2GetBoolean / fmi2GetString / their setters: the FMUs have no such variables.
    pub fn no_variables(&self, vrs: &[u32], ty: &str) -> FmiResult {
        match vrs.first() {
            None => Ok(()),
            Some(vr) => Err(FmiError::error(format!(
                "value reference {vr}: the FMU has no {ty} variables"
            ))),
        }
    }

    /// Checks that a variable may be set now: a parameter by its variability and the state
    /// (none in continuous-time mode), an input in any state that allows setting, nothing
    /// else.
    fn check_settable(&self, v: &Variable) -> FmiResult {
        match v.causality {
            Causality::Parameter => {
                let ok = match self.mode {
                    Mode::Instantiated | Mode::InitializationMode => true,
                    Mode::EventMode | Mode::StepComplete => v.variability == Variability::Tunable,
                    _ => false,
                };
                if !ok {
                    return Err(FmiError::error(format!(
                        "parameter {} ({:?}) cannot be set in state {}",
                        v.name,
                        v.variability,
                        self.mode_name()
                    )));
                }
                Ok(())
            }
            Causality::Input => Ok(()),
            _ => Err(FmiError::error(format!(
                "variable {} (value reference {}, causality {:?}) cannot be set",
                v.name, v.vr, v.causality
            ))),
        }
    }

    /// fmi2SetReal: parameters (tunable ones after initialisation) and inputs.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        let mut batch = Vec::with_capacity(vrs.len());
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.var(vr, Type::Real)?;
            self.check_settable(v)?;
            if !x.is_finite() {
                return Err(FmiError::error(match v.causality {
                    Causality::Input => format!("{} = {x} is not finite", v.name),
                    _ => format!("{}: must be finite (got {x})", v.name),
                }));
            }
            batch.push((v, x));
        }
        let in_setup = self.in_setup();
        self.model.set_reals(&batch, in_setup)
    }

    /// fmi2SetInteger (enumeration parameters).
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        let mut batch = Vec::with_capacity(vrs.len());
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = self.var(vr, Type::Enumeration(0))?;
            self.check_settable(v)?;
            let Type::Enumeration(e) = v.ty else {
                unreachable!("var() checked the type")
            };
            let items = self.table.enumerations[e].items;
            if !(1..=items.len() as i64).contains(&i64::from(x)) {
                let names: Vec<String> = items
                    .iter()
                    .enumerate()
                    .map(|(k, (n, _))| format!("{} ({n})", k + 1))
                    .collect();
                return Err(FmiError::error(format!(
                    "{} = {x}: must be {}",
                    v.name,
                    or_list(&names)
                )));
            }
            batch.push((v, x));
        }
        let in_setup = self.in_setup();
        self.model.set_integers(&batch, in_setup)
    }

    /// fmi2GetFMUstate.
    pub fn get_state(&mut self) -> FmiResult<FmuState> {
        Ok(FmuState {
            guid: self.guid.clone(),
            mode: self.mode,
            data: self.model.save()?,
        })
    }

    /// Checks that a state is one of this FMU's (its GUID) and that the model can read it:
    /// fmi2DeSerializeFMUstate refuses what fmi2SetFMUstate would.
    pub fn check_state(&self, s: &FmuState) -> FmiResult {
        if s.guid != self.guid {
            return Err(FmiError::error(format!(
                "serialized FMU state of another FMU (GUID {}; this instance's is {})",
                s.guid, self.guid
            )));
        }
        self.model.check_saved(&s.data)
    }

    /// fmi2SetFMUstate.
    pub fn set_state(&mut self, s: &FmuState) -> FmiResult {
        if s.guid != self.guid {
            return Err(FmiError::error(format!(
                "FMU state of another FMU (GUID {}; this instance's is {})",
                s.guid, self.guid
            )));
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
                "FMU state saved in state {}, not one of a {:?} instance",
                self.version.mode_name(s.mode),
                self.kind
            )));
        }
        self.model.restore(&s.data)?;
        // After an fmi2Error, the state saved before it is the way back (FMI 2.0, 2.1.3).
        if self.mode == Mode::Error && s.mode != Mode::Error {
            self.mode = s.mode;
            self.last_error = None;
        }
        Ok(())
    }

    /// ME: fmi2EnterEventMode.
    pub fn enter_event_mode(&mut self) -> FmiResult {
        self.mode = Mode::EventMode;
        self.log
            .event(|| format!("event at t = {}", self.model.time()));
        Ok(())
    }

    /// ME: fmi2CompletedIntegratorStep: `Ok(true)` asks for event mode (the model decides);
    /// never asks for termination.
    pub fn completed_integrator_step(&mut self) -> FmiResult<bool> {
        self.model.completed_integrator_step(&self.log)
    }

    /// ME: fmi2NewDiscreteStates.
    pub fn new_discrete_states(&mut self) -> FmiResult<EventInfo> {
        self.model.new_discrete_states(&self.log)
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
        self.model.set_time(t)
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

    /// ME: fmi2SetContinuousStates.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> FmiResult {
        self.check_len(x.len(), self.table.n_states(), "nx")?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(FmiError::error(format!(
                "x[{i}] ({}) = {} is not finite",
                self.table.state_name(i),
                x[i]
            )));
        }
        self.model.set_states(x)
    }

    /// ME: fmi2GetContinuousStates.
    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_len(out.len(), self.table.n_states(), "nx")?;
        self.model.states(out)
    }

    /// ME: fmi2GetDerivatives. Never hands out a non-finite number: names the first one.
    pub fn get_derivatives(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_len(out.len(), self.table.n_states(), "nx")?;
        self.model.derivatives(out)?;
        if let Some(i) = out.iter().position(|d| !d.is_finite()) {
            return Err(FmiError::error(format!(
                "model evaluation failed at t = {}: {} = {} is not finite",
                self.model.time(),
                self.table.derivative_name(i),
                out[i]
            )));
        }
        Ok(())
    }

    /// ME: fmi2GetEventIndicators.
    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_len(out.len(), self.table.n_event_indicators(), "ni")?;
        self.model.event_indicators(out)
    }

    /// ME: fmi2GetNominalsOfContinuousStates.
    pub fn get_nominals(&mut self, out: &mut [f64]) -> FmiResult {
        self.check_len(out.len(), self.table.n_states(), "nx")?;
        self.model.nominals(out)
    }

    /// CS: fmi2DoStep from `t` (within [`TIME_DRIFT_TOL`] of the FMU's time) by `h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> FmiResult {
        let now = self.model.time();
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
        self.model.do_step(t, h, &self.log)
    }

    /// CS: fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.model.time()
    }

    /// The model's time [s] (FMI 3.0's independent variable).
    pub fn time(&self) -> f64 {
        self.model.time()
    }

    /// fmi3GetAdjointDerivative: `out = J^T seed`, J the Jacobian of the unknowns (outputs and
    /// state derivatives) by the knowns (states and inputs): `out[j]` is the directional
    /// derivative along known j dotted with the seed, so it is exact where the directional
    /// derivatives are and equals their transpose to round-off. `seed` has an entry per
    /// unknown, `out` one per known (lengths checked by the caller).
    pub fn adjoint_derivative(
        &mut self,
        unknown_vrs: &[u32],
        known_vrs: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        if let Some(d) = seed.iter().find(|d| !d.is_finite()) {
            return Err(FmiError::error(format!("seed {d} is not finite")));
        }
        let mut column = vec![0.0; unknown_vrs.len()];
        for (o, &known) in out.iter_mut().zip(known_vrs) {
            self.directional_derivative(unknown_vrs, &[known], &[1.0], &mut column)?;
            *o = column.iter().zip(seed).map(|(j, s)| j * s).sum();
        }
        Ok(())
    }

    /// fmi2GetDirectionalDerivative: d unknowns / d knowns . dv, for unknowns among the
    /// outputs and state derivatives and knowns among the states and the inputs.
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
            if !(v.causality == Causality::Output || matches!(v.role, Role::Derivative(_))) {
                return Err(FmiError::error(format!(
                    "unknown {} is neither an output nor a state derivative",
                    v.name
                )));
            }
            unknowns.push(v);
        }
        let mut knowns = Vec::with_capacity(known_vrs.len());
        for &vr in known_vrs {
            let v = self.var(vr, Type::Real)?;
            if !matches!(v.role, Role::State(_) | Role::Input(_)) {
                let why = match (self.version, v.causality) {
                    (Version::Fmi3, Causality::Parameter) => {
                        " (FMI 3.0 lists the parameters among the knowns of the dependencies, \
                         but the FMU's derivatives are by the states and the inputs only)"
                    }
                    _ => "",
                };
                return Err(FmiError::error(format!(
                    "known {} is neither a state nor an input{why}",
                    v.name
                )));
            }
            knowns.push(v);
        }
        if let Some(d) = dv.iter().find(|d| !d.is_finite()) {
            return Err(FmiError::error(format!("seed {d} is not finite")));
        }
        let mut dx = vec![0.0; self.table.n_states()];
        let mut du = vec![0.0; self.table.input_vr.len()];
        for (v, d) in knowns.iter().zip(dv) {
            match v.role {
                Role::State(i) => dx[i] += d,
                Role::Input(k) => du[k] += d,
                _ => unreachable!("checked above"),
            }
        }
        self.model.directional_derivative(&unknowns, &dx, &du, out)
    }
}

/// The FMI name of a base type in a version.
fn type_name(ty: Type, version: Version) -> &'static str {
    match (ty, version) {
        (Type::Real, Version::Fmi2) => "Real",
        (Type::Real, Version::Fmi3) => "Float64",
        (Type::Enumeration(_), _) => "Enumeration",
    }
}

/// "a, b or c".
fn or_list(items: &[String]) -> String {
    match items.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// Byte serialisation of an [`FmuState`]: a magic, the GUID, the state-machine state and the
/// model's bytes (little endian, length-checked).
pub mod serial {
    use super::super::model::{Reader, Writer};
    use super::*;

    const MAGIC: &[u8; 8] = b"LAMFMU04";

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
        let mut w = Writer(Vec::with_capacity(64 + s.data.len()));
        w.0.extend_from_slice(MAGIC);
        w.string(&s.guid);
        w.u8(MODES.iter().position(|&m| m == s.mode).unwrap_or(0) as u8);
        w.u64(s.data.len() as u64);
        w.0.extend_from_slice(&s.data);
        w.0
    }

    /// Parses bytes written by [`to_bytes`] (the model's part is checked when restored).
    pub fn from_bytes(bytes: &[u8]) -> FmiResult<FmuState> {
        if bytes.get(..8) != Some(&MAGIC[..]) {
            return Err(FmiError::error(
                "not a serialized FMU state of this library (bad magic)",
            ));
        }
        let mut r = Reader(&bytes[8..]);
        let guid = r.string(64)?;
        let mode = *MODES
            .get(r.u8()? as usize)
            .ok_or_else(|| FmiError::error("serialized FMU state: bad state-machine state"))?;
        let n = r.u64()? as usize;
        if n != r.0.len() {
            return Err(FmiError::error(if n > r.0.len() {
                "serialized FMU state is truncated"
            } else {
                "serialized FMU state has trailing bytes"
            }));
        }
        Ok(FmuState {
            guid,
            mode,
            data: r.0.to_vec(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::models::{fin, hull, servo};
    use std::sync::{Arc, Mutex};

    /// An instance of `resolved` whose error messages are collected.
    fn with_log(kind: Kind, resolved: Resolved) -> (Instance, Arc<Mutex<Vec<String>>>) {
        let logs = Arc::new(Mutex::new(Vec::new()));
        let sink = logs.clone();
        let logger: Logger = Box::new(move |status, _, message| {
            if status >= Status::Discard {
                sink.lock().unwrap().push(message.to_string());
            }
        });
        (
            Instance::new(kind, "t", resolved, false, logger).unwrap(),
            logs,
        )
    }

    fn hull(kind: Kind) -> (Instance, Arc<Mutex<Vec<String>>>) {
        with_log(kind, hull::resolved())
    }

    /// Initialises with a stop time of 1 s.
    fn init(i: &mut Instance) {
        init_until(i, Some(1.0));
    }

    /// Initialises from t = 0 with stop time `stop`.
    fn init_until(i: &mut Instance, stop: Option<f64>) {
        i.call(Func::SetupExperiment, |i| i.setup_experiment(0.0, stop))
            .unwrap();
        i.call(Func::EnterInitializationMode, |i| {
            i.enter_initialization_mode()
        })
        .unwrap();
        i.call(Func::ExitInitializationMode, |i| {
            i.exit_initialization_mode()
        })
        .unwrap();
    }

    fn vr(i: &Instance, name: &str) -> u32 {
        i.table().by_name(name).unwrap().vr
    }

    /// Calls `func` and expects fmi2Error with a logged message holding every piece.
    fn refused<T: fmt::Debug>(
        i: &mut Instance,
        logs: &Mutex<Vec<String>>,
        func: Func,
        body: impl FnOnce(&mut Instance) -> FmiResult<T>,
        pieces: &[&str],
    ) {
        assert_eq!(i.call(func, body).unwrap_err(), Status::Error, "{pieces:?}");
        let last = logs.lock().unwrap().pop().unwrap_or_default();
        assert!(
            last.starts_with(func.name()) && pieces.iter().all(|p| last.contains(p)),
            "{last:?} lacks {pieces:?}"
        );
        assert_eq!(i.mode(), Mode::Error);
        i.call(Func::Reset, |i| i.reset()).unwrap();
        assert_eq!(i.mode(), Mode::Instantiated);
        init(i);
    }

    #[test]
    fn the_state_machine_refuses_and_resets() {
        let (mut i, logs) = hull(Kind::CoSimulation);
        assert_eq!(
            i.call(Func::DoStep, |i| i.do_step(0.0, 1e-3)),
            Err(Status::Error)
        );
        let m = logs.lock().unwrap().pop().unwrap();
        assert_eq!(m, "fmi2DoStep: not allowed in state Instantiated");
        assert_eq!(i.mode(), Mode::Error);
        // In Error, the refusal names the call that led there.
        assert!(i.call(Func::EnterInitializationMode, |_| Ok(())).is_err());
        let m = logs.lock().unwrap().pop().unwrap();
        assert!(m.contains("since \"fmi2DoStep: not allowed"), "{m}");
        i.call(Func::Reset, |i| i.reset()).unwrap();
        assert_eq!(i.mode(), Mode::Instantiated);
        // A Model Exchange function in a Co-Simulation instance.
        assert!(i.call(Func::GetDerivatives, |_| Ok(())).is_err());
        let m = logs.lock().unwrap().pop().unwrap();
        assert!(
            m.contains("not available in a CoSimulation instance"),
            "{m}"
        );
        i.call(Func::Reset, |i| i.reset()).unwrap();
        init(&mut i);
        assert_eq!(i.mode(), Mode::StepComplete);
        let (mut me, _) = hull(Kind::ModelExchange);
        init(&mut me);
        assert_eq!(me.mode(), Mode::EventMode);
        me.call(Func::Terminate, |i| i.terminate()).unwrap();
        assert_eq!(me.mode(), Mode::Terminated);
    }

    #[test]
    fn values_are_checked_against_the_table_and_the_state() {
        let (mut i, logs) = hull(Kind::CoSimulation);
        init(&mut i);
        let (thrust, speed, m, u0) = (
            vr(&i, "thrust"),
            vr(&i, "swim_speed"),
            vr(&i, "M"),
            vr(&i, "U_start"),
        );
        let l = &logs;
        refused(
            &mut i,
            l,
            Func::SetReal,
            |i| i.set_real(&[thrust], &[f64::NAN]),
            &["thrust = NaN is not finite"],
        );
        refused(
            &mut i,
            l,
            Func::SetReal,
            |i| i.set_real(&[m], &[f64::INFINITY]),
            &["M: must be finite (got inf)"],
        );
        refused(
            &mut i,
            l,
            Func::SetReal,
            |i| i.set_real(&[speed], &[1.0]),
            &["swim_speed", "causality Output", "cannot be set"],
        );
        refused(
            &mut i,
            l,
            Func::SetReal,
            |i| i.set_real(&[u0], &[1.0]),
            &["parameter U_start (Fixed) cannot be set in state StepComplete"],
        );
        refused(
            &mut i,
            l,
            Func::SetReal,
            |i| i.set_real(&[99], &[1.0]),
            &["unknown value reference 99"],
        );
        refused(
            &mut i,
            l,
            Func::GetInteger,
            |i| i.get_integer(&[m], &mut [0]),
            &["value reference", "(M) is not of type Enumeration"],
        );
        refused(
            &mut i,
            l,
            Func::GetBoolean,
            |i| i.no_variables(&[m], "Boolean"),
            &["no Boolean variables"],
        );
        assert!(i.no_variables(&[], "Boolean").is_ok());
        refused(
            &mut i,
            l,
            Func::SetDebugLogging,
            |i| i.set_debug_logging(true, &["logNothing"]),
            &["unknown log category \"logNothing\""],
        );
        // Tunable parameters and inputs may be set while stepping.
        i.call(Func::SetReal, |i| i.set_real(&[m, thrust], &[0.5, 0.002]))
            .unwrap();
        let mut out = [0.0; 2];
        i.call(Func::GetReal, |i| i.get_real(&[m, thrust], &mut out))
            .unwrap();
        assert_eq!(out, [0.5, 0.002]);
        // Before initialisation, a fixed parameter may be set.
        i.call(Func::Reset, |i| i.reset()).unwrap();
        i.call(Func::SetReal, |i| i.set_real(&[u0], &[0.25]))
            .unwrap();
        init(&mut i);
        i.call(Func::GetReal, |i| i.get_real(&[speed], &mut out[..1]))
            .unwrap();
        assert_eq!(out[0], 0.25);
        // Model Exchange: in continuous-time mode only inputs.
        let (mut me, logs) = hull(Kind::ModelExchange);
        init(&mut me);
        me.call(Func::EnterContinuousTimeMode, |i| {
            i.enter_continuous_time_mode()
        })
        .unwrap();
        me.call(Func::SetReal, |i| i.set_real(&[thrust], &[0.001]))
            .unwrap();
        assert!(me
            .call(Func::SetReal, |i| i.set_real(&[m], &[1.0]))
            .is_err());
        let msg = logs.lock().unwrap().pop().unwrap();
        assert!(
            msg.contains("cannot be set in state ContinuousTimeMode"),
            "{msg}"
        );
    }

    #[test]
    fn continuous_states_and_steps_are_checked() {
        let (mut me, logs) = hull(Kind::ModelExchange);
        init(&mut me);
        me.call(Func::EnterContinuousTimeMode, |i| {
            i.enter_continuous_time_mode()
        })
        .unwrap();
        let l = &logs;
        refused(
            &mut me,
            l,
            Func::SetContinuousStates,
            |i| i.set_continuous_states(&[0.0]),
            &["nx = 1, the FMU has 2"],
        );
        me.call(Func::EnterContinuousTimeMode, |i| {
            i.enter_continuous_time_mode()
        })
        .unwrap();
        refused(
            &mut me,
            l,
            Func::SetContinuousStates,
            |i| i.set_continuous_states(&[0.0, f64::NAN]),
            &["x[1] (distance) = NaN is not finite"],
        );
        refused(
            &mut me,
            l,
            Func::SetTime,
            |i| i.set_time(f64::INFINITY),
            &["time inf is not finite"],
        );
        refused(
            &mut me,
            l,
            Func::GetDerivatives,
            |i| i.get_derivatives(&mut [0.0; 3]),
            &["nx = 3"],
        );
        refused(
            &mut me,
            l,
            Func::GetEventIndicators,
            |i| i.get_event_indicators(&mut [0.0]),
            &["ni = 1, the FMU has 0"],
        );
        let mut d = [0.0; 2];
        me.call(Func::GetNominalsOfContinuousStates, |i| {
            i.get_nominals(&mut d)
        })
        .unwrap();
        assert_eq!(d, [1.0, 1.0]);
        // A derivative that is not finite is named, never handed out.
        let m = vr(&me, "M");
        me.call(Func::SetReal, |i| i.set_real(&[m], &[1e-320]))
            .unwrap();
        let th = vr(&me, "thrust");
        me.call(Func::SetReal, |i| i.set_real(&[th], &[1.0]))
            .unwrap();
        refused(
            &mut me,
            l,
            Func::GetDerivatives,
            |i| i.get_derivatives(&mut d),
            &["der(swim_speed) = inf is not finite"],
        );

        let (mut cs, logs) = hull(Kind::CoSimulation);
        init(&mut cs);
        let l = &logs;
        refused(
            &mut cs,
            l,
            Func::DoStep,
            |i| i.do_step(0.0, 0.0),
            &["communicationStepSize 0 must be positive"],
        );
        refused(
            &mut cs,
            l,
            Func::DoStep,
            |i| i.do_step(0.0, f64::NAN),
            &["must be positive"],
        );
        refused(
            &mut cs,
            l,
            Func::DoStep,
            |i| i.do_step(0.5, 0.1),
            &["currentCommunicationPoint 0.5 differs from the FMU's time 0"],
        );
        refused(
            &mut cs,
            l,
            Func::DoStep,
            |i| i.do_step(0.0, 1.5),
            &["goes past stopTime 1"],
        );
        // Within the drift tolerance, the step goes.
        cs.call(Func::DoStep, |i| i.do_step(1e-13, 0.5)).unwrap();
        assert_eq!(cs.last_successful_time(), 0.5 + 1e-13);
        refused(
            &mut cs,
            l,
            Func::SetupExperiment,
            |i| i.setup_experiment(0.0, Some(1.0)),
            &["not allowed in state StepComplete"],
        );
        cs.call(Func::Reset, |i| i.reset()).unwrap();
        refused(
            &mut cs,
            l,
            Func::SetupExperiment,
            |i| i.setup_experiment(f64::NAN, None),
            &["startTime NaN is not finite"],
        );
        cs.call(Func::Reset, |i| i.reset()).unwrap();
        refused(
            &mut cs,
            l,
            Func::SetupExperiment,
            |i| i.setup_experiment(1.0, Some(0.5)),
            &["stopTime 0.5 is before startTime 1"],
        );
    }

    #[test]
    fn fmu_states_belong_to_their_fmu_and_interface() {
        let (mut cs, logs) = hull(Kind::CoSimulation);
        init(&mut cs);
        let th = vr(&cs, "thrust");
        cs.call(Func::SetReal, |i| i.set_real(&[th], &[0.004]))
            .unwrap();
        cs.call(Func::DoStep, |i| i.do_step(0.0, 0.1)).unwrap();
        let s = cs.call(Func::GetFMUstate, |i| i.get_state()).unwrap();
        assert_eq!((s.mode, s.guid.as_str()), (Mode::StepComplete, cs.guid()));
        let bytes = serial::to_bytes(&s);
        assert_eq!(serial::from_bytes(&bytes).unwrap(), s);
        let short = serial::from_bytes(&bytes[..bytes.len() - 1]).unwrap_err();
        assert_eq!(short.message, "serialized FMU state is truncated");
        let long = serial::from_bytes(&[bytes.as_slice(), &[0]].concat()).unwrap_err();
        assert_eq!(long.message, "serialized FMU state has trailing bytes");
        assert!(serial::from_bytes(b"LAMFMU03 and more").is_err());
        cs.call(Func::DoStep, |i| i.do_step(0.1, 0.1)).unwrap();
        cs.call(Func::SetFMUstate, |i| i.set_state(&s)).unwrap();
        assert_eq!(cs.last_successful_time(), 0.1);
        // From the Error state, a saved state is the way back.
        assert!(cs.call(Func::DoStep, |i| i.do_step(5.0, 0.1)).is_err());
        assert_eq!(cs.mode(), Mode::Error);
        cs.call(Func::SetFMUstate, |i| i.set_state(&s)).unwrap();
        assert_eq!(cs.mode(), Mode::StepComplete);
        // Another FMU's state, or a Co-Simulation state in Model Exchange, is refused.
        let (mut servo, slogs) = with_log(Kind::CoSimulation, servo::resolved());
        init(&mut servo);
        refused(
            &mut servo,
            &slogs,
            Func::SetFMUstate,
            |i| i.set_state(&s),
            &["FMU state of another FMU"],
        );
        assert!(servo
            .check_state(&s)
            .unwrap_err()
            .message
            .contains("of another FMU"));
        let (mut me, mlogs) = hull(Kind::ModelExchange);
        init(&mut me);
        refused(
            &mut me,
            &mlogs,
            Func::SetFMUstate,
            |i| i.set_state(&s),
            &["saved in state StepComplete, not one of a ModelExchange instance"],
        );
        assert!(me.check_state(&s).is_ok(), "the bytes themselves are fine");
        let mut bad = s.clone();
        bad.data.truncate(3);
        assert!(cs.check_state(&bad).is_err());
        let _ = logs;
    }

    #[test]
    fn directional_derivative_seeds_go_to_their_states_and_inputs() {
        let (mut me, logs) = hull(Kind::ModelExchange);
        init(&mut me);
        let [du, dx, u, th, drag, m] = [
            "der(swim_speed)",
            "der(distance)",
            "swim_speed",
            "thrust",
            "hull_drag",
            "M",
        ]
        .map(|n| vr(&me, n));
        let mut out = [0.0; 2];
        // Seeds on the same known add up; all-zero seeds give zeros.
        me.call(Func::GetDirectionalDerivative, |i| {
            i.directional_derivative(&[du, dx], &[th, th], &[1.0, 1.0], &mut out)
        })
        .unwrap();
        assert_eq!(out, [2.0 / 0.4, 0.0]);
        me.call(Func::GetDirectionalDerivative, |i| {
            i.directional_derivative(&[du, dx], &[u], &[0.0], &mut out)
        })
        .unwrap();
        assert_eq!(out, [0.0, 0.0]);
        me.call(Func::GetDirectionalDerivative, |i| {
            i.directional_derivative(&[dx, drag], &[u], &[3.0], &mut out)
        })
        .unwrap();
        assert_eq!(out, [3.0, 0.0], "at rest the drag is flat");
        let l = &logs;
        refused(
            &mut me,
            l,
            Func::GetDirectionalDerivative,
            |i| i.directional_derivative(&[m], &[u], &[1.0], &mut out[..1]),
            &["unknown M is neither an output nor a state derivative"],
        );
        refused(
            &mut me,
            l,
            Func::GetDirectionalDerivative,
            |i| i.directional_derivative(&[du], &[m], &[1.0], &mut out[..1]),
            &["known M is neither a state nor an input"],
        );
        refused(
            &mut me,
            l,
            Func::GetDirectionalDerivative,
            |i| i.directional_derivative(&[du], &[u], &[f64::NAN], &mut out[..1]),
            &["seed NaN is not finite"],
        );
    }

    #[test]
    fn enumerations_are_range_checked_by_their_items() {
        let (mut i, logs) = with_log(
            Kind::CoSimulation,
            fin::refinement::resolved_bare(1).unwrap(),
        );
        let e = vr(&i, "integrator");
        init(&mut i);
        refused(
            &mut i,
            &logs,
            Func::SetInteger,
            |i| i.set_integer(&[e], &[9]),
            &["integrator = 9: must be 1 (rk_gill), 2 (rk4) or 3 (dopri5)"],
        );
        refused(
            &mut i,
            &logs,
            Func::SetInteger,
            |i| i.set_integer(&[e], &[0]),
            &["integrator = 0"],
        );
        i.call(Func::SetInteger, |i| i.set_integer(&[e], &[3]))
            .unwrap();
        let mut out = [0];
        i.call(Func::GetInteger, |i| i.get_integer(&[e], &mut out))
            .unwrap();
        assert_eq!(out, [3]);
        let theta = vr(&i, "theta");
        refused(
            &mut i,
            &logs,
            Func::GetReal,
            |i| i.get_real(&[e], &mut [0.0]),
            &["(integrator) is not of type Real"],
        );
        assert!(i.get_real(&[theta], &mut [0.0]).is_ok());
        assert_eq!(or_list(&[]), "");
        assert_eq!(or_list(&["a".into()]), "a");
        assert_eq!(or_list(&["a".into(), "b".into(), "c".into()]), "a, b or c");
    }

    #[test]
    fn common_functions_are_allowed_in_every_state_they_are_in_the_standard() {
        for kind in [Kind::CoSimulation, Kind::ModelExchange] {
            for state in 0..6 {
                let (mut i, logs) = hull(kind);
                match state {
                    0 => {}
                    1 => {
                        i.call(Func::EnterInitializationMode, |i| {
                            i.enter_initialization_mode()
                        })
                        .unwrap();
                    }
                    2 => init(&mut i),
                    3 => {
                        init(&mut i);
                        i.call(Func::Terminate, |i| i.terminate()).unwrap();
                        assert_eq!(i.mode(), Mode::Terminated);
                    }
                    4 => {
                        let _ = i.call(Func::ExitInitializationMode, |i| {
                            i.exit_initialization_mode()
                        });
                        assert_eq!(i.mode(), Mode::Error);
                    }
                    _ if kind == Kind::ModelExchange => {
                        init(&mut i);
                        i.call(Func::EnterContinuousTimeMode, |i| {
                            i.enter_continuous_time_mode()
                        })
                        .unwrap();
                    }
                    _ => continue,
                }
                let mode = i.mode();
                logs.lock().unwrap().clear();
                i.call(Func::SetDebugLogging, |i| i.set_debug_logging(false, &[]))
                    .unwrap();
                if mode != Mode::Instantiated {
                    let mut out = [0.0];
                    i.call(Func::GetReal, |i| i.get_real(&[0], &mut out))
                        .unwrap_or_else(|_| panic!("GetReal in {mode:?}"));
                }
                i.call(Func::GetFMUstate, |i| i.get_state())
                    .unwrap_or_else(|_| panic!("GetFMUstate in {mode:?}"));
                i.call(Func::Reset, |i| i.reset())
                    .unwrap_or_else(|_| panic!("Reset in {mode:?}"));
                assert_eq!(i.mode(), Mode::Instantiated, "{kind:?} from {mode:?}");
            }
        }
    }

    #[test]
    fn log_categories_filter_the_messages() {
        let logs = Arc::new(Mutex::new(Vec::new()));
        let sink = logs.clone();
        let logger: Logger = Box::new(move |status, category, message| {
            sink.lock()
                .unwrap()
                .push((status, category.to_string(), message.to_string()));
        });
        let mut i =
            Instance::new(Kind::CoSimulation, "t", hull::resolved(), false, logger).unwrap();
        let take = |logs: &Mutex<Vec<(Status, String, String)>>| {
            std::mem::take(&mut *logs.lock().unwrap())
        };
        // loggingOn false: only errors (logStatusError is on unless switched off).
        init(&mut i);
        assert!(take(&logs).is_empty());
        assert!(!i.logs(Category::Events) && i.logs(Category::StatusError));
        let _ = i.call(Func::DoStep, |i| i.do_step(0.0, -1.0));
        let got = take(&logs);
        assert_eq!(got.len(), 1, "{got:?}");
        assert_eq!(
            (got[0].0, got[0].1.as_str()),
            (Status::Error, "logStatusError")
        );
        i.call(Func::Reset, |i| i.reset()).unwrap();
        // logEvents only.
        i.call(Func::SetDebugLogging, |i| {
            i.set_debug_logging(true, &["logEvents"])
        })
        .unwrap();
        assert!(i.logs(Category::Events) && !i.logs(Category::All));
        init(&mut i);
        let got = take(&logs);
        assert!(
            got.iter().all(|l| l.1 == "logEvents" && l.0 == Status::Ok),
            "{got:?}"
        );
        assert!(
            got.iter()
                .any(|l| l.2.starts_with("initialized at t = 0: swim_speed = 0")),
            "{got:?}"
        );
        i.call(Func::DoStep, |i| i.do_step(0.0, 0.5)).unwrap();
        assert_eq!(take(&logs).last().unwrap().2, "step 0 -> 0.5 done");
        // logAll: every call by its name.
        i.call(Func::SetDebugLogging, |i| {
            i.set_debug_logging(true, &["logAll"])
        })
        .unwrap();
        let mut out = [0.0];
        i.call(Func::GetReal, |i| i.get_real(&[0], &mut out))
            .unwrap();
        assert!(take(&logs)
            .iter()
            .any(|l| l.2 == "fmi2GetReal" && l.1 == "logAll"));
        // Everything off: not even errors.
        i.call(Func::SetDebugLogging, |i| i.set_debug_logging(false, &[]))
            .unwrap();
        assert!(!i.logs(Category::StatusError));
        // (the call itself was logged under logAll, which was still on when it came)
        assert_eq!(take(&logs).last().unwrap().2, "fmi2SetDebugLogging");
        let _ = i.call(Func::DoStep, |i| i.do_step(0.0, -1.0));
        assert!(take(&logs).is_empty());
        // Reset restores the filter of instantiation.
        i.call(Func::Reset, |i| i.reset()).unwrap();
        assert!(i.logs(Category::StatusError) && !i.logs(Category::Events));
        assert!(
            take(&logs).is_empty(),
            "reset logs an event only, filtered out"
        );
        assert_eq!(
            [
                Category::Events,
                Category::StatusWarning,
                Category::StatusError,
                Category::All
            ]
            .map(Category::name),
            ["logEvents", "logStatusWarning", "logStatusError", "logAll"]
        );
        // The instance and the error say what they are.
        assert!(format!("{i:?}").contains("Hull") && format!("{i:?}").contains("CoSimulation"));
        let e = FmiError::error("no");
        assert_eq!(e.to_string(), "Error: no");
        let r = hull::resolved();
        assert!(format!("{r:?}").contains(&r.guid));
    }

    #[test]
    fn the_resources_directory_is_kept() {
        let dir = std::env::temp_dir();
        let r = Resolved {
            resources: Some(dir.clone()),
            ..hull::resolved()
        };
        let (i, _) = with_log(Kind::CoSimulation, r);
        assert_eq!(i.resources(), Some(&dir));
        let (i, _) = hull(Kind::CoSimulation);
        assert_eq!(i.resources(), None);
        assert_eq!(i.kind(), Kind::CoSimulation);
    }

    #[test]
    fn boundaries_of_the_checks() {
        // A stop time equal to the start is an experiment of no length, allowed.
        let (mut i, _) = hull(Kind::CoSimulation);
        i.call(Func::SetupExperiment, |i| {
            i.setup_experiment(1.0, Some(1.0))
        })
        .unwrap();
        // The communication point's tolerance scales with the step: 1e-9 of h = 2 s.
        let (mut i, _) = hull(Kind::CoSimulation);
        init_until(&mut i, None);
        i.call(Func::DoStep, |i| i.do_step(1e-9, 2.0)).unwrap();
        assert!(i
            .call(Func::DoStep, |i| i.do_step(2.0 + 1e-6, 0.1))
            .is_err());
        // A step may land on the stop time, within a drift of 1e-9 of it (of the stop time).
        let (mut i, _) = hull(Kind::CoSimulation);
        init_until(&mut i, Some(4.0));
        i.call(Func::DoStep, |i| i.do_step(0.0, 4.0 + 2e-9))
            .unwrap();
        let (mut i, _) = hull(Kind::CoSimulation);
        init(&mut i);
        i.call(Func::DoStep, |i| i.do_step(0.0, 1.0)).unwrap();
        // A warning is logged under logStatusWarning and leaves the state as it was.
        let (mut w, _) = hull(Kind::CoSimulation);
        w.set_debug_logging(true, &[]).unwrap();
        let seen = Arc::new(Mutex::new(Vec::new()));
        let sink = seen.clone();
        w.log.logger = Box::new(move |status, category, _| {
            sink.lock().unwrap().push((status, category.to_string()));
        });
        let warning = FmiError {
            status: Status::Warning,
            message: "careful".into(),
        };
        w.fail(Func::SetReal, &warning);
        assert_eq!(w.mode(), Mode::Instantiated);
        assert_eq!(
            seen.lock().unwrap().pop(),
            Some((Status::Warning, "logStatusWarning".to_string()))
        );
        // logStatusError switched off while logging stays on: errors are not logged.
        w.set_debug_logging(false, &["logStatusError", "logAll"])
            .unwrap();
        assert!(w.logs(Category::Events) && !w.logs(Category::StatusError));
    }

    #[test]
    fn setting_parameters_while_stepping_keeps_the_states_and_setup_sets_them() {
        let (mut i, _) = hull(Kind::CoSimulation);
        let [u0, m, th, u] = ["U_start", "M", "thrust", "swim_speed"].map(|n| vr(&i, n));
        i.call(Func::SetReal, |i| i.set_real(&[u0], &[0.02]))
            .unwrap();
        i.call(Func::EnterInitializationMode, |i| {
            i.enter_initialization_mode()
        })
        .unwrap();
        let mut out = [0.0];
        i.call(Func::GetReal, |i| i.get_real(&[u], &mut out))
            .unwrap();
        assert_eq!(out[0], 0.02, "the start speed, before initialisation ends");
        i.call(Func::ExitInitializationMode, |i| {
            i.exit_initialization_mode()
        })
        .unwrap();
        i.call(Func::SetReal, |i| i.set_real(&[th], &[0.004]))
            .unwrap();
        i.call(Func::DoStep, |i| i.do_step(0.0, 1.0)).unwrap();
        i.call(Func::GetReal, |i| i.get_real(&[u], &mut out))
            .unwrap();
        let moving = out[0];
        assert!(moving > 0.02);
        i.call(Func::SetReal, |i| i.set_real(&[m], &[0.8])).unwrap();
        i.call(Func::GetReal, |i| i.get_real(&[u], &mut out))
            .unwrap();
        assert_eq!(
            out[0], moving,
            "a tunable parameter does not restart the hull"
        );
    }

    #[test]
    fn a_restored_state_keeps_the_state_machine_where_it_is() {
        let (mut cs, _) = hull(Kind::CoSimulation);
        let early = cs.call(Func::GetFMUstate, |i| i.get_state()).unwrap();
        assert_eq!(early.mode, Mode::Instantiated);
        init(&mut cs);
        cs.call(Func::SetFMUstate, |i| i.set_state(&early)).unwrap();
        assert_eq!(cs.mode(), Mode::StepComplete);
        // A Model Exchange state in a Co-Simulation instance is refused.
        let (mut me, _) = hull(Kind::ModelExchange);
        init(&mut me);
        let s = me.call(Func::GetFMUstate, |i| i.get_state()).unwrap();
        assert_eq!(s.mode, Mode::EventMode);
        let e = cs.set_state(&s).unwrap_err();
        assert!(
            e.message
                .contains("saved in state EventMode, not one of a CoSimulation instance"),
            "{}",
            e.message
        );
    }

    /// An FMI 3.0 instance of `resolved` whose error messages are collected.
    fn fmi3(kind: Kind, resolved: Resolved) -> (Instance, Arc<Mutex<Vec<String>>>) {
        let logs = Arc::new(Mutex::new(Vec::new()));
        let sink = logs.clone();
        let logger: Logger = Box::new(move |status, _, message| {
            if status >= Status::Discard {
                sink.lock().unwrap().push(message.to_string());
            }
        });
        let i = Instance::with_version(Version::Fmi3, kind, "t", resolved, false, logger).unwrap();
        (i, logs)
    }

    #[test]
    fn fmi3_speaks_its_own_names() {
        let (mut cs, logs) = fmi3(Kind::CoSimulation, hull::resolved());
        assert_eq!(cs.version(), Version::Fmi3);
        assert_eq!(cs.instantiate_name(), "fmi3InstantiateCoSimulation");
        assert_eq!(i_name(Kind::ModelExchange), "fmi3InstantiateModelExchange");
        assert_eq!(
            cs.call(Func3::DoStep, |i| i.do_step(0.0, 1e-3)),
            Err(Status::Error)
        );
        let m = logs.lock().unwrap().pop().unwrap();
        assert_eq!(m, "fmi3DoStep: not allowed in state Instantiated");
        assert!(cs.call(Func3::EnterInitializationMode, |_| Ok(())).is_err());
        let m = logs.lock().unwrap().pop().unwrap();
        assert!(
            m.contains("fmi3Reset, fmi3SetFMUState or fmi3FreeInstance")
                && m.contains("since \"fmi3DoStep"),
            "{m}"
        );
        cs.call(Func3::Reset, |i| i.reset()).unwrap();
        cs.call(Func3::EnterInitializationMode, |i| {
            i.setup_experiment(0.0, None)?;
            i.enter_initialization_mode()
        })
        .unwrap();
        cs.call(Func3::ExitInitializationMode, |i| {
            i.exit_initialization_mode()
        })
        .unwrap();
        assert_eq!(
            (cs.mode(), cs.mode_name()),
            (Mode::StepComplete, "StepMode")
        );
        // A fixed parameter in Step Mode, a Float64 getter on an enumeration: FMI 3.0's words.
        let u0 = vr(&cs, "U_start");
        let e = cs.set_real(&[u0], &[0.1]).unwrap_err();
        assert_eq!(
            e.message,
            "parameter U_start (Fixed) cannot be set in state StepMode"
        );
        let (mut fin, _) = fmi3(
            Kind::CoSimulation,
            fin::refinement::resolved_bare(1).unwrap(),
        );
        let integrator = vr(&fin, "integrator");
        let e = fin.get_real(&[integrator], &mut [0.0]).unwrap_err();
        assert_eq!(
            e.message,
            format!("value reference {integrator} (integrator) is not of type Float64")
        );
        assert_eq!(Version::Fmi2.mode_name(Mode::StepComplete), "StepComplete");
        assert_eq!(Version::Fmi3.mode_name(Mode::EventMode), "EventMode");
        // An FMI 2.0 state of the same FMU is the same model's: FMI 3.0 takes it.
        let (mut two, _) = hull(Kind::CoSimulation);
        init(&mut two);
        let s = two.get_state().unwrap();
        cs.set_state(&s).unwrap();
        assert_eq!(cs.time(), two.time());
    }

    fn i_name(kind: Kind) -> &'static str {
        fmi3(kind, hull::resolved()).0.instantiate_name()
    }

    #[test]
    fn adjoint_derivatives_are_the_transposed_directional_ones() {
        let (mut me, _) = fmi3(Kind::ModelExchange, hull::resolved());
        me.call(Func3::EnterInitializationMode, |i| {
            i.setup_experiment(0.0, None)?;
            i.enter_initialization_mode()
        })
        .unwrap();
        me.call(Func3::ExitInitializationMode, |i| {
            i.exit_initialization_mode()
        })
        .unwrap();
        me.call(Func3::EnterContinuousTimeMode, |i| {
            i.enter_continuous_time_mode()
        })
        .unwrap();
        // A moving hull, so that the drag's derivative is not zero.
        me.set_continuous_states(&[0.3, 0.1]).unwrap();
        let unknowns = ["der(swim_speed)", "der(distance)", "hull_drag"].map(|n| vr(&me, n));
        let knowns = ["swim_speed", "distance", "thrust"].map(|n| vr(&me, n));
        let mut jac = [[0.0; 3]; 3];
        for (j, &k) in knowns.iter().enumerate() {
            let mut col = [0.0; 3];
            me.directional_derivative(&unknowns, &[k], &[1.0], &mut col)
                .unwrap();
            for i in 0..3 {
                jac[i][j] = col[i];
            }
        }
        assert!(jac[2][0] != 0.0 && jac[0][2] != 0.0, "{jac:?}");
        let seed = [0.7, -1.3, 2.0];
        let mut adj = [0.0; 3];
        me.adjoint_derivative(&unknowns, &knowns, &seed, &mut adj)
            .unwrap();
        for j in 0..3 {
            let want: f64 = (0..3).map(|i| jac[i][j] * seed[i]).sum();
            assert_eq!(adj[j], want, "column {j}");
        }
        let e = me
            .adjoint_derivative(&unknowns, &knowns, &[f64::NAN, 0.0, 0.0], &mut adj)
            .unwrap_err();
        assert_eq!(e.message, "seed NaN is not finite");
    }
}
