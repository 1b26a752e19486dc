//! What the small models (servo, hull) share: their parameters, inputs, states and time
//! ([`Core`]), checked, saved and restored once, and the [`FmuModel`] of any set of
//! [`Equations`] ([`Small`]): a model file only says what its outputs, rates and directional
//! derivatives are. Co-Simulation integrates the rates with classical Runge-Kutta at steps of at
//! most [`MAX_STEP`], the inputs held.

use super::{Built, Param};
use crate::fmi::instance::{FmiError, FmiResult, Kind, Log, Resolved};
use crate::fmi::model::{FmuModel, Reader, Writer};
use crate::fmi::variables::{Role, Table, Variable};
use crate::fmi2::model_description::guid;
use std::marker::PhantomData;
use std::sync::OnceLock;

/// Largest internal step of Co-Simulation [s].
pub const MAX_STEP: f64 = 1e-3;

/// The variables of a small model besides its outputs: parameters, inputs (name and start)
/// and states (name).
#[derive(Debug)]
pub struct Spec {
    /// Parameters, in the order of `Role::Param`.
    pub params: &'static [Param],
    /// Inputs (name, start), in the order of `Role::Input`.
    pub inputs: &'static [(&'static str, f64)],
    /// States, in the order of `Role::State`.
    pub states: &'static [&'static str],
}

/// The numbers of one instance of a small model.
#[derive(Debug, Clone, PartialEq)]
pub struct Core {
    /// Parameter values.
    pub params: Vec<f64>,
    /// Input values.
    pub inputs: Vec<f64>,
    /// States.
    pub x: Vec<f64>,
    /// Time [s].
    pub t: f64,
}

impl Core {
    /// The start values of `spec`, states zero (see [`Equations::initial_states`]).
    pub fn start(spec: &Spec) -> Core {
        Core {
            params: spec.params.iter().map(|p| p.start).collect(),
            inputs: spec.inputs.iter().map(|i| i.1).collect(),
            x: vec![0.0; spec.states.len()],
            t: 0.0,
        }
    }

    /// The bytes of an FMU state.
    fn save(&self) -> Vec<u8> {
        let mut w = Writer::default();
        w.vec(&self.params);
        w.vec(&self.inputs);
        w.vec(&self.x);
        w.f64(self.t);
        w.0
    }

    /// Reads the bytes of [`Self::save`]: lengths, finite values (refused by name) and the
    /// parameters' bounds checked.
    fn read(spec: &Spec, bytes: &[u8]) -> FmiResult<Core> {
        let mut r = Reader(bytes);
        let params = r.vec(spec.params.len())?;
        let inputs = r.vec(spec.inputs.len())?;
        let x = r.vec(spec.states.len())?;
        let t = r.finite("t")?;
        r.end()?;
        let lengths = (params.len(), inputs.len(), x.len());
        if lengths != (spec.params.len(), spec.inputs.len(), spec.states.len()) {
            return Err(FmiError::error("serialized FMU state of another layout"));
        }
        let names = spec
            .params
            .iter()
            .map(|p| p.name)
            .chain(spec.inputs.iter().map(|i| i.0))
            .chain(spec.states.iter().copied());
        for (name, v) in names.zip(params.iter().chain(&inputs).chain(&x)) {
            if !v.is_finite() {
                return Err(FmiError::error(format!(
                    "serialized FMU state: {name} = {v} is not finite"
                )));
            }
        }
        for (p, v) in spec.params.iter().zip(&params) {
            p.check(*v)?;
        }
        Ok(Core {
            params,
            inputs,
            x,
            t,
        })
    }
}

/// The equations of a small model.
pub trait Equations: Send + 'static {
    /// Its variables besides the outputs.
    fn spec() -> &'static Spec;

    /// Its table (built once, see [`table`]): the parameters first
    /// ([`push_params`](super::push_params)), then the inputs, states, outputs and
    /// derivatives.
    fn make_table() -> Table;

    /// The states at initialisation (from the parameters).
    fn initial_states(c: &Core) -> Vec<f64> {
        c.x.clone()
    }

    /// Output k at the current point.
    fn output(c: &Core, k: usize) -> f64;

    /// The state derivatives at states `x` (the rest of the point from `c`).
    fn rates(c: &Core, x: &[f64], out: &mut [f64]);

    /// The directional derivative of each unknown for seeds `dx` of the states and `du` of the
    /// inputs.
    fn directional(c: &Core, unknowns: &[&Variable], dx: &[f64], du: &[f64], out: &mut [f64]);

    /// A line for the log at initialisation.
    fn describe(c: &Core) -> String;
}

/// The table and GUID of a model, built once per process into `cell`.
pub fn table<E: Equations>(cell: &'static OnceLock<Built>) -> &'static Built {
    cell.get_or_init(|| {
        let table = E::make_table();
        let guid = guid(&table);
        Built { table, guid }
    })
}

/// What fmi2Instantiate needs to serve the FMU of `E`.
pub fn resolved<E: Equations>(built: &'static Built) -> Resolved {
    Resolved {
        table: &built.table,
        guid: built.guid.clone(),
        make: Box::new(|_kind: Kind| Ok(Box::new(Small::<E>::new()) as Box<dyn FmuModel>)),
        resources: None,
        notes: Vec::new(),
    }
}

/// The [`FmuModel`] of the equations `E`.
#[derive(Debug, Clone, PartialEq)]
pub struct Small<E> {
    /// The instance's numbers.
    pub core: Core,
    equations: PhantomData<fn() -> E>,
}

impl<E: Equations> Small<E> {
    /// An instance at the start values.
    pub fn new() -> Self {
        let mut core = Core::start(E::spec());
        core.x = E::initial_states(&core);
        Small {
            core,
            equations: PhantomData,
        }
    }

    /// The state derivatives at the current point.
    pub fn rates(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.core.x.len()];
        E::rates(&self.core, &self.core.x, &mut d);
        d
    }
}

impl<E: Equations> Default for Small<E> {
    fn default() -> Self {
        Self::new()
    }
}

impl<E: Equations> FmuModel for Small<E> {
    fn reset(&mut self) -> FmiResult {
        *self = Small::new();
        Ok(())
    }

    fn time(&self) -> f64 {
        self.core.t
    }

    fn set_time(&mut self, t: f64) -> FmiResult {
        self.core.t = t;
        Ok(())
    }

    fn initialize(&mut self) -> FmiResult<String> {
        self.core.x = E::initial_states(&self.core);
        Ok(E::describe(&self.core))
    }

    fn get_real(&mut self, v: &Variable) -> FmiResult<f64> {
        let c = &self.core;
        Ok(match v.role {
            Role::Param(k) => c.params[k],
            Role::Input(k) => c.inputs[k],
            Role::State(i) => c.x[i],
            Role::Derivative(i) => self.rates()[i],
            Role::Output(k) => E::output(c, k),
        })
    }

    /// An enumeration parameter's value (the layer checked that it is one).
    fn get_integer(&mut self, v: &Variable) -> FmiResult<i32> {
        match v.role {
            Role::Param(k) => Ok(self.core.params[k] as i32),
            _ => Err(FmiError::error(format!("{} has no integer value", v.name))),
        }
    }

    /// Enumeration parameters (the layer checked their items), as [`Self::set_reals`] sets
    /// the reals.
    fn set_integers(&mut self, values: &[(&Variable, i32)], in_setup: bool) -> FmiResult {
        let mut new = self.core.clone();
        for &(v, x) in values {
            match v.role {
                Role::Param(k) => new.params[k] = f64::from(x),
                _ => return Err(FmiError::error(format!("{} is not an integer", v.name))),
            }
        }
        if in_setup {
            new.x = E::initial_states(&new);
        }
        self.core = new;
        Ok(())
    }

    /// All or none: a batch with a parameter out of its bounds changes nothing. Parameters set
    /// during setup set the states they start from.
    fn set_reals(&mut self, values: &[(&Variable, f64)], in_setup: bool) -> FmiResult {
        let mut new = self.core.clone();
        let spec = E::spec();
        for &(v, x) in values {
            match v.role {
                Role::Param(k) => {
                    spec.params[k].check(x)?;
                    new.params[k] = x;
                }
                Role::Input(k) => new.inputs[k] = x,
                _ => unreachable!("the layer sets parameters and inputs only"),
            }
        }
        if in_setup {
            new.x = E::initial_states(&new);
        }
        self.core = new;
        Ok(())
    }

    fn states(&mut self, out: &mut [f64]) -> FmiResult {
        out.copy_from_slice(&self.core.x);
        Ok(())
    }

    fn set_states(&mut self, x: &[f64]) -> FmiResult {
        self.core.x.copy_from_slice(x);
        Ok(())
    }

    fn derivatives(&mut self, out: &mut [f64]) -> FmiResult {
        out.copy_from_slice(&self.rates());
        Ok(())
    }

    /// Classical Runge-Kutta at steps of at most [`MAX_STEP`], the inputs held; a state that
    /// is no longer finite ends the step with the state of its start kept.
    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> FmiResult {
        let c = &self.core;
        let nx = c.x.len();
        let mut x = c.x.clone();
        if nx > 0 {
            let n = (h / MAX_STEP).ceil().max(1.0);
            let dt = h / n;
            let mut k = vec![vec![0.0; nx]; 4];
            let mut y = vec![0.0; nx];
            for _ in 0..n as u64 {
                for s in 0..4 {
                    let a = [0.0, 0.5, 0.5, 1.0][s] * dt;
                    for i in 0..nx {
                        y[i] = x[i] + if s == 0 { 0.0 } else { a * k[s - 1][i] };
                    }
                    E::rates(c, &y, &mut k[s]);
                }
                for i in 0..nx {
                    x[i] += dt / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
                }
            }
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(FmiError::error(format!(
                "the simulation cannot go on in the step {t} -> {}: {} = {} is not finite (inputs {:?}); the state stays at t = {t}",
                t + h,
                E::spec().states[i],
                x[i],
                c.inputs
            )));
        }
        self.core.x = x;
        self.core.t = t + h;
        log.event(|| format!("step {t} -> {} done", self.core.t));
        Ok(())
    }

    fn save(&mut self) -> FmiResult<Vec<u8>> {
        Ok(self.core.save())
    }

    fn check_saved(&self, bytes: &[u8]) -> FmiResult {
        Core::read(E::spec(), bytes).map(|_| ())
    }

    fn restore(&mut self, bytes: &[u8]) -> FmiResult {
        self.core = Core::read(E::spec(), bytes)?;
        Ok(())
    }

    fn directional_derivative(
        &mut self,
        unknowns: &[&Variable],
        dx: &[f64],
        du: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        E::directional(&self.core, unknowns, dx, du, out);
        Ok(())
    }
}
