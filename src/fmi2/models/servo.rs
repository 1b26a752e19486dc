//! `Servo.fmu`: the chapter's PD servo with its sinusoidal reference ([`crate::servo::Servo`]),
//! as an FMU of its own, for a system that wires it to the fin: inputs `theta` and `omega`,
//! output `tau_A = clamp(K_P (theta_ref - theta) - K_D omega, +-tau_max)`. No states: its
//! outputs are functions of time and of the inputs of the same instant (direct feedthrough),
//! in Model Exchange and in Co-Simulation, where a step only moves the time.

use super::{built, push_params, set_batch, starts, Built, Param};
use crate::fmi2::instance::{FmiError, FmiResult, Kind, Log, Resolved};
use crate::fmi2::model::{FmuModel, Reader, Writer};
use crate::fmi2::variables::Variable;
use crate::fmi2::variables::{Deps, ModelInfo, Role, Table, INPUT, OUTPUT};
use crate::servo::Servo;
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::OnceLock;

/// The model identifier.
pub const IDENTIFIER: &str = "Servo";

const fn param(
    name: &'static str,
    unit: &'static str,
    display_unit: Option<&'static str>,
    description: &'static str,
    start: f64,
    min: Option<f64>,
) -> Param {
    Param {
        name,
        unit,
        display_unit,
        description,
        start,
        min,
        min_allowed: true,
        tunable: true,
    }
}

/// The parameters, in the order of `Role::Param` (the chapter's values).
pub const PARAMS: [Param; 6] = [
    param("K_P", "N.m/rad", None, "Proportional gain", 30.0, Some(0.0)),
    param(
        "K_D",
        "N.m.s/rad",
        None,
        "Derivative gain on the fin rate",
        0.1,
        Some(0.0),
    ),
    param(
        "amplitude",
        "rad",
        Some("deg"),
        "Amplitude of the reference",
        PI / 18.0,
        None,
    ),
    param(
        "frequency",
        "Hz",
        None,
        "Frequency of the reference",
        2.0,
        Some(0.0),
    ),
    param(
        "theta_center",
        "rad",
        Some("deg"),
        "Centre of the reference",
        FRAC_PI_2,
        None,
    ),
    param(
        "tau_max",
        "N.m",
        None,
        "Torque limit: the command is clamped to +-tau_max",
        0.0588,
        Some(0.0),
    ),
];

/// The inputs, in the order of `Role::Input`.
pub const INPUTS: [&str; 2] = ["theta", "omega"];

/// The outputs, in the order of `Role::Output`.
pub const OUTPUTS: [&str; 2] = ["tau_A", "theta_ref"];

fn make_table() -> Table {
    let mut t = Table::new(ModelInfo {
        identifier: IDENTIFIER,
        description: "The chapter's PD servo: tau_A = clamp(K_P (theta_ref - theta) - K_D omega, +-tau_max), theta_ref = theta_center - amplitude sin(2 pi frequency t)".into(),
        variant: 0,
        default_experiment: [0.0, 3.0, 0.001],
    });
    push_params(&mut t, &PARAMS);
    t.push(
        INPUTS[0],
        "Fin angle, counter-clockwise from +x".into(),
        Role::Input(0),
        crate::fmi2::variables::Type::Real,
        INPUT,
        ("rad", Some("deg")),
        Some(FRAC_PI_2),
    );
    t.push_real(
        INPUTS[1],
        "Fin angular rate",
        Role::Input(1),
        INPUT,
        "rad/s",
        Some(0.0),
    );
    let tau = t.push_real(
        OUTPUTS[0],
        "Torque command for the fin's actuator",
        Role::Output(0),
        OUTPUT,
        "N.m",
        None,
    );
    t.depends(tau, Deps::on(0..0, &[0, 1]));
    let r = t.push(
        OUTPUTS[1],
        "Reference fin angle".into(),
        Role::Output(1),
        crate::fmi2::variables::Type::Real,
        OUTPUT,
        ("rad", Some("deg")),
        None,
    );
    t.depends(r, Deps::default());
    t
}

/// The servo's table and GUID (built once).
pub fn table() -> &'static Built {
    static CELL: OnceLock<Built> = OnceLock::new();
    built(&CELL, make_table)
}

/// What fmi2Instantiate needs to serve `Servo.fmu`.
pub fn resolved() -> Resolved {
    let b = table();
    Resolved {
        table: &b.table,
        guid: b.guid.clone(),
        make: Box::new(|_kind: Kind| Ok(Box::new(ServoModel::default()) as Box<dyn FmuModel>)),
        resources: None,
        notes: Vec::new(),
    }
}

/// The servo behind one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct ServoModel {
    params: [f64; 6],
    inputs: [f64; 2],
    t: f64,
}

impl Default for ServoModel {
    fn default() -> Self {
        ServoModel {
            params: starts(&PARAMS),
            inputs: [FRAC_PI_2, 0.0],
            t: 0.0,
        }
    }
}

impl ServoModel {
    /// The physics library's servo of the current parameters.
    pub fn servo(&self) -> Servo {
        let [kp, kd, amplitude, frequency, center, tau_max] = self.params;
        Servo {
            kp,
            kd,
            amplitude,
            frequency,
            center,
            tau_max,
        }
    }
}

impl FmuModel for ServoModel {
    fn reset(&mut self) -> FmiResult {
        *self = ServoModel::default();
        Ok(())
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn set_time(&mut self, t: f64) -> FmiResult {
        self.t = t;
        Ok(())
    }

    fn initialize(&mut self) -> FmiResult<String> {
        Ok(format!(
            "tau_A = {}",
            self.servo().torque(self.t, self.inputs[0], self.inputs[1])
        ))
    }

    fn get_real(&mut self, v: &Variable) -> FmiResult<f64> {
        let s = self.servo();
        let [theta, omega] = self.inputs;
        Ok(match v.role {
            Role::Param(k) => self.params[k],
            Role::Input(k) => self.inputs[k],
            Role::Output(0) => s.torque(self.t, theta, omega),
            Role::Output(_) => s.reference(self.t),
            Role::State(_) | Role::Derivative(_) => unreachable!("the servo has no states"),
        })
    }

    fn set_reals(&mut self, values: &[(&Variable, f64)], _in_setup: bool) -> FmiResult {
        let mut inputs = self.inputs;
        self.params = set_batch(&PARAMS, &self.params, values, &mut inputs)?;
        self.inputs = inputs;
        Ok(())
    }

    fn states(&mut self, _out: &mut [f64]) -> FmiResult {
        Ok(())
    }

    fn set_states(&mut self, _x: &[f64]) -> FmiResult {
        Ok(())
    }

    fn derivatives(&mut self, _out: &mut [f64]) -> FmiResult {
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> FmiResult {
        self.t = t + h;
        log.event(|| format!("step {t} -> {} done", self.t));
        Ok(())
    }

    fn save(&mut self) -> FmiResult<Vec<u8>> {
        let mut w = Writer::default();
        w.vec(&self.params);
        w.vec(&self.inputs);
        w.f64(self.t);
        Ok(w.0)
    }

    fn check_saved(&self, bytes: &[u8]) -> FmiResult {
        self.clone().restore(bytes)
    }

    fn restore(&mut self, bytes: &[u8]) -> FmiResult {
        let mut r = Reader(bytes);
        let params = r.vec(PARAMS.len())?;
        let inputs = r.vec(INPUTS.len())?;
        let t = r.finite("t")?;
        r.end()?;
        if params.len() != PARAMS.len() || inputs.len() != INPUTS.len() {
            return Err(FmiError::error(
                "serialized FMU state of another servo layout",
            ));
        }
        for (p, x) in PARAMS.iter().zip(&params) {
            if !x.is_finite() {
                return Err(FmiError::error(format!(
                    "serialized FMU state: {} = {x} is not finite",
                    p.name
                )));
            }
            p.check(*x)?;
        }
        if let Some((k, x)) = inputs.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(FmiError::error(format!(
                "serialized FMU state: {} = {x} is not finite",
                INPUTS[k]
            )));
        }
        self.params.copy_from_slice(&params);
        self.inputs.copy_from_slice(&inputs);
        self.t = t;
        Ok(())
    }

    /// tau_A: -K_P d theta - K_D d omega inside the limits, 0 where the command saturates;
    /// theta_ref depends on neither input.
    fn directional_derivative(
        &mut self,
        unknowns: &[&Variable],
        knowns: &[&Variable],
        dv: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        let s = self.servo();
        let [theta, omega] = self.inputs;
        let mut d = [0.0; 2];
        for (v, x) in knowns.iter().zip(dv) {
            if let Role::Input(k) = v.role {
                d[k] += x;
            }
        }
        let slope = if s.saturates(self.t, theta, omega) {
            0.0
        } else {
            1.0
        };
        for (o, v) in out.iter_mut().zip(unknowns) {
            *o = match v.role {
                Role::Output(0) => slope * (-s.kp * d[0] - s.kd * d[1]),
                _ => 0.0,
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_is_consistent_and_names_the_interface() {
        let t = &table().table;
        assert_eq!(t.check(), Ok(()));
        assert_eq!(t.n_states(), 0);
        for name in [
            "K_P",
            "K_D",
            "amplitude",
            "frequency",
            "theta_center",
            "tau_max",
        ] {
            assert!(t.by_name(name).is_some(), "{name}");
        }
        let tau = t.by_name("tau_A").unwrap();
        assert_eq!(t.dependencies(tau), Some(t.input_vr.clone()));
        assert_eq!(
            t.dependencies(t.by_name("theta_ref").unwrap()),
            Some(vec![])
        );
    }

    #[test]
    fn the_command_is_the_libraries_servo() {
        let mut m = ServoModel::default();
        let t = &table().table;
        let v = |n: &str| t.by_name(n).unwrap();
        m.set_reals(&[(v("theta"), 1.5), (v("omega"), 0.3)], true)
            .unwrap();
        m.set_time(0.1).unwrap();
        let s = Servo::default();
        assert_eq!(m.get_real(v("tau_A")).unwrap(), s.torque(0.1, 1.5, 0.3));
        assert_eq!(m.get_real(v("theta_ref")).unwrap(), s.reference(0.1));
        let e = m.set_reals(&[(v("tau_max"), -1.0)], false).unwrap_err();
        assert!(e.message.contains("tau_max: must be >= 0"), "{}", e.message);
        assert_eq!(
            m.get_real(v("tau_max")).unwrap(),
            0.0588,
            "refused, not applied"
        );
    }
}
