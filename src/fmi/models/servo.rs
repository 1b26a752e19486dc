//! `Servo.fmu`: the chapter's PD servo with its reference ([`crate::servo::Servo`]), as an FMU
//! of its own, for a system that wires it to the fin: inputs `theta` and `omega`, output
//! `tau_A = clamp(K_P (theta_ref - theta) - K_D omega, +-tau_max)`. The reference is the
//! built-in periodic gait (the chapter's sine, or a squarer shape of the same amplitude and
//! period), or, with the parameter `reference` = `input`, the input `theta_ref_in`: a gait from
//! a table or from another FMU. No states: its outputs are functions of time and of the inputs
//! of the same instant (direct feedthrough), in Model Exchange and in Co-Simulation, where a
//! step only moves the time.

use super::small::{self, Core, Equations, Small, Spec};
use super::{push_params, Built, Param};
use crate::fmi::instance::Resolved;
use crate::fmi::variables::{
    Deps, Enumeration, ModelInfo, Role, Table, Type, Variable, INPUT, OUTPUT,
};
use crate::model::params::Range;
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
    range: Range,
) -> Param {
    Param {
        name,
        unit,
        display_unit,
        description,
        start,
        range,
        tunable: true,
        enumeration: None,
    }
}

/// The sources of the reference, the items of the parameter `reference` (values 1, 2).
pub const REFERENCE_ITEMS: [(&str, &str); 2] = [
    (
        "gait",
        "the built-in gait: theta_center - amplitude * shape(2 pi frequency t)",
    ),
    ("input", "the input theta_ref_in"),
];

/// The parameter index of `reference`.
pub const REFERENCE: usize = 7;

/// The parameters, in the order of `Role::Param` (the chapter's values).
pub const PARAMS: [Param; 8] = [
    param(
        "K_P",
        "N.m/rad",
        None,
        "Proportional gain",
        30.0,
        Range::non_negative(""),
    ),
    param(
        "K_D",
        "N.m.s/rad",
        None,
        "Derivative gain on the fin rate",
        0.1,
        Range::non_negative(""),
    ),
    param(
        "amplitude",
        "rad",
        Some("deg"),
        "Amplitude of the reference",
        PI / 18.0,
        Range::ANY,
    ),
    param(
        "frequency",
        "Hz",
        None,
        "Frequency of the reference",
        2.0,
        Range::non_negative(""),
    ),
    param(
        "theta_center",
        "rad",
        Some("deg"),
        "Centre of the reference",
        FRAC_PI_2,
        Range::ANY,
    ),
    param(
        "tau_max",
        "N.m",
        None,
        "Torque limit: the command is clamped to +-tau_max",
        0.0588,
        Range::non_negative(""),
    ),
    param(
        "squareness",
        "1",
        None,
        "Shape of the built-in gait: 0 is the chapter's sine, s > 0 is tanh(s sin(2 pi frequency t)) / tanh(s), of the same amplitude and period, flatter at the turns (a square wave as s grows)",
        0.0,
        Range::closed(
            0.0,
            50.0,
            "beyond 50 the shape is a square wave to 1e-21, and tanh(s) rounds to 1",
        ),
    ),
    Param {
        enumeration: Some(Enumeration {
            name: "ReferenceSource",
            items: &REFERENCE_ITEMS,
        }),
        ..param(
            "reference",
            "",
            None,
            "Source of the reference: the built-in gait (1) or the input theta_ref_in (2)",
            1.0,
            Range::closed(1.0, 2.0, "an item of ReferenceSource"),
        )
    },
];

/// The inputs (name, start), in the order of `Role::Input`: the fin at rest, and the reference
/// that `reference` = `input` follows.
pub const INPUTS: [(&str, f64); 3] = [
    ("theta", FRAC_PI_2),
    ("omega", 0.0),
    ("theta_ref_in", FRAC_PI_2),
];

/// The outputs, in the order of `Role::Output`.
pub const OUTPUTS: [&str; 2] = ["tau_A", "theta_ref"];

static SPEC: Spec = Spec {
    params: &PARAMS,
    inputs: &INPUTS,
    states: &[],
};

/// The servo's equations.
#[derive(Debug)]
pub struct ServoEquations;

/// The servo behind one instance.
pub type ServoModel = Small<ServoEquations>;

/// The physics library's servo of an instance's parameters.
pub fn servo(c: &Core) -> Servo {
    let p = &c.params;
    Servo {
        kp: p[0],
        kd: p[1],
        amplitude: p[2],
        frequency: p[3],
        center: p[4],
        tau_max: p[5],
        squareness: p[6],
    }
}

/// Whether the reference is the input `theta_ref_in` (else the built-in gait).
fn follows_input(c: &Core) -> bool {
    c.params[REFERENCE] == 2.0
}

/// The reference at the instance's time [rad].
fn reference(c: &Core) -> f64 {
    if follows_input(c) {
        c.inputs[2]
    } else {
        servo(c).reference(c.t)
    }
}

impl Equations for ServoEquations {
    fn spec() -> &'static Spec {
        &SPEC
    }

    fn make_table() -> Table {
        let mut t = Table::new(ModelInfo {
            identifier: IDENTIFIER,
            description: "The chapter's PD servo: tau_A = clamp(K_P (theta_ref - theta) - K_D omega, +-tau_max), theta_ref = theta_center - amplitude sin(2 pi frequency t) (or a squarer gait, or the input theta_ref_in)".into(),
            variant: 0,
            default_experiment: [0.0, 3.0, 0.001],
        });
        push_params(&mut t, &PARAMS);
        t.push(
            INPUTS[0].0,
            "Fin angle, counter-clockwise from +x".into(),
            Role::Input(0),
            Type::Real,
            INPUT,
            ("rad", Some("deg")),
            Some(INPUTS[0].1),
        );
        let omega = "Fin angular rate";
        t.push_real(
            INPUTS[1].0,
            omega,
            Role::Input(1),
            INPUT,
            "rad/s",
            Some(0.0),
        );
        t.push(
            INPUTS[2].0,
            "Reference fin angle from outside, followed when reference = input (2)".into(),
            Role::Input(2),
            Type::Real,
            INPUT,
            ("rad", Some("deg")),
            Some(INPUTS[2].1),
        );
        let command = "Torque command for the fin's actuator";
        let tau = t.push_real(OUTPUTS[0], command, Role::Output(0), OUTPUT, "N.m", None);
        // The built-in reference is a function of time.
        t.depends(tau, Deps::on(0..0, &[0, 1, 2]).and_time());
        let r = t.push(
            OUTPUTS[1],
            "Reference fin angle".into(),
            Role::Output(1),
            Type::Real,
            OUTPUT,
            ("rad", Some("deg")),
            None,
        );
        t.depends(r, Deps::on(0..0, &[2]).and_time());
        t
    }

    fn output(c: &Core, k: usize) -> f64 {
        let r = reference(c);
        match k {
            0 => servo(c).command(r, c.inputs[0], c.inputs[1]),
            _ => r,
        }
    }

    fn rates(_c: &Core, _x: &[f64], _out: &mut [f64]) {}

    /// tau_A: K_P (d theta_ref - d theta) - K_D d omega inside the limits, 0 where the command
    /// saturates; theta_ref moves with theta_ref_in when it follows it, else with no input.
    fn directional(c: &Core, unknowns: &[&Variable], _dx: &[f64], du: &[f64], out: &mut [f64]) {
        let s = servo(c);
        let free = !s.saturates_toward(reference(c), c.inputs[0], c.inputs[1]);
        let d_ref = if follows_input(c) { du[2] } else { 0.0 };
        for (o, v) in out.iter_mut().zip(unknowns) {
            *o = match v.role {
                Role::Output(0) if free => s.kp * (d_ref - du[0]) - s.kd * du[1],
                Role::Output(0) => 0.0,
                _ => d_ref,
            };
        }
    }

    fn describe(c: &Core) -> String {
        format!("tau_A = {}", Self::output(c, 0))
    }
}

/// The servo's table and GUID (built once).
pub fn table() -> &'static Built {
    static CELL: OnceLock<Built> = OnceLock::new();
    small::table::<ServoEquations>(&CELL)
}

/// What fmi2Instantiate needs to serve `Servo.fmu`.
pub fn resolved() -> Resolved {
    small::resolved::<ServoEquations>(table())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::model::FmuModel;

    #[test]
    fn the_table_is_consistent_and_names_the_interface() {
        let t = &table().table;
        assert_eq!(t.check(), Ok(()));
        assert_eq!(t.n_states(), 0);
        for p in PARAMS {
            assert!(t.by_name(p.name).is_some(), "{}", p.name);
        }
        let tau = t.by_name("tau_A").unwrap();
        assert_eq!(t.dependencies(tau), Some(t.input_vr.clone()));
        let reference = t.by_name("theta_ref").unwrap();
        let outside = t.by_name("theta_ref_in").unwrap().vr;
        assert_eq!(t.dependencies(reference), Some(vec![outside]));
        let source = t.by_name("reference").unwrap();
        assert_eq!(source.ty, Type::Enumeration(0));
        assert_eq!(t.enumerations[0].items, &REFERENCE_ITEMS);
    }

    #[test]
    fn the_reference_follows_the_input_when_asked_and_its_shape_otherwise() {
        let t = &table().table;
        let v = |n: &str| t.by_name(n).unwrap();
        let mut m = ServoModel::new();
        m.set_reals(&[(v("theta_ref_in"), 1.2), (v("theta"), 1.201)], true)
            .unwrap();
        m.set_time(0.1).unwrap();
        // The built-in gait by default: the input is ignored.
        assert_eq!(m.get_integer(v("reference")).unwrap(), 1);
        let s = Servo::default();
        assert_eq!(m.get_real(v("theta_ref")).unwrap(), s.reference(0.1));
        // Following the input: the reference is the input, the command is the PD law toward it,
        // and both move with it.
        m.set_integers(&[(v("reference"), 2)], false).unwrap();
        assert_eq!(m.get_real(v("theta_ref")).unwrap(), 1.2);
        assert_eq!(m.get_real(v("tau_A")).unwrap(), s.command(1.2, 1.201, 0.0));
        assert!(!s.saturates_toward(1.2, 1.201, 0.0));
        let unknowns = [v("tau_A"), v("theta_ref")];
        let mut d = [9.0; 2];
        m.directional_derivative(&unknowns, &[], &[0.0, 0.0, 1.0], &mut d)
            .unwrap();
        assert_eq!(d, [s.kp, 1.0]);
        // Back to the gait, now squarer: the same extremes, another shape between them.
        m.set_integers(&[(v("reference"), 1)], false).unwrap();
        m.set_reals(&[(v("squareness"), 4.0)], false).unwrap();
        let square = Servo {
            squareness: 4.0,
            ..s
        };
        assert_eq!(m.get_real(v("theta_ref")).unwrap(), square.reference(0.1));
        assert_ne!(square.reference(0.1), s.reference(0.1));
        m.directional_derivative(&unknowns, &[], &[0.0, 0.0, 1.0], &mut d)
            .unwrap();
        assert_eq!(d, [0.0, 0.0]);
        // At the limit exactly (K_P 1, no K_D: the command toward 0.0588 rad from 0 is tau_max),
        // the command counts as saturated, as the library's servo says: it does not move with
        // the reference, which still follows its input.
        let mut edge = ServoModel::new();
        edge.set_reals(
            &[
                (v("K_P"), 1.0),
                (v("K_D"), 0.0),
                (v("theta"), 0.0),
                (v("theta_ref_in"), 0.0588),
            ],
            true,
        )
        .unwrap();
        edge.set_integers(&[(v("reference"), 2)], true).unwrap();
        assert_eq!(edge.get_real(v("tau_A")).unwrap(), 0.0588);
        edge.directional_derivative(&unknowns, &[], &[0.0, 0.0, 1.0], &mut d)
            .unwrap();
        assert_eq!(d, [0.0, 1.0]);
        // Refused: an item that is not one, a squareness out of its range.
        assert!(ServoModel::new()
            .core
            .params
            .iter()
            .zip(&PARAMS)
            .all(|(x, p)| p.check(*x).is_ok()));
        let e = PARAMS[REFERENCE].check(3.0).unwrap_err();
        assert!(
            e.message.contains("no item of ReferenceSource"),
            "{}",
            e.message
        );
        assert!(PARAMS[REFERENCE].check(1.5).is_err());
        let e = m.set_reals(&[(v("squareness"), -1.0)], false).unwrap_err();
        assert!(e.message.contains("squareness"), "{}", e.message);
    }

    #[test]
    fn the_command_is_the_libraries_servo() {
        let mut m = ServoModel::new();
        let t = &table().table;
        let v = |n: &str| t.by_name(n).unwrap();
        m.set_reals(&[(v("theta"), 1.5), (v("omega"), 0.3)], true)
            .unwrap();
        m.set_time(0.1).unwrap();
        let s = Servo::default();
        assert_eq!(m.get_real(v("tau_A")).unwrap(), s.torque(0.1, 1.5, 0.3));
        assert_eq!(m.get_real(v("theta_ref")).unwrap(), s.reference(0.1));
        let e = m.set_reals(&[(v("tau_max"), -1.0)], false).unwrap_err();
        assert!(
            e.message.contains("tau_max: must not be negative"),
            "{}",
            e.message
        );
        assert_eq!(
            m.get_real(v("tau_max")).unwrap(),
            0.0588,
            "refused, not applied"
        );
        // No states, before and after initialisation.
        assert!(m.core.x.is_empty());
        m.initialize().unwrap();
        m.states(&mut []).unwrap();
        m.derivatives(&mut []).unwrap();
        assert!(m.core.x.is_empty());
    }

    #[test]
    fn the_command_follows_its_parameters_and_its_exact_derivatives() {
        let mut m = ServoModel::new();
        let t = &table().table;
        let v = |n: &str| t.by_name(n).unwrap();
        let s = Servo {
            kp: 5.0,
            kd: 0.2,
            ..Servo::default()
        };
        // Near the reference: inside the torque limit.
        let theta = s.reference(0.05) + 0.001;
        m.set_reals(
            &[(v("K_P"), 5.0), (v("K_D"), 0.2), (v("theta"), theta)],
            true,
        )
        .unwrap();
        assert!(m.initialize().unwrap().starts_with("tau_A = "));
        m.set_time(0.05).unwrap();
        assert!(!s.saturates(0.05, theta, 0.0));
        assert_eq!(m.get_real(v("tau_A")).unwrap(), s.torque(0.05, theta, 0.0));
        let unknowns = [v("tau_A"), v("theta_ref")];
        let mut d = [9.0; 2];
        m.directional_derivative(&unknowns, &[], &[2.0, 3.0], &mut d)
            .unwrap();
        assert_eq!(d, [-5.0 * 2.0 - 0.2 * 3.0, 0.0]);
        // Saturated: the command does not move.
        m.set_reals(&[(v("theta"), 0.0)], false).unwrap();
        assert!(s.saturates(0.05, 0.0, 0.0));
        m.directional_derivative(&unknowns, &[], &[1.0, 3.0], &mut d)
            .unwrap();
        assert_eq!(d, [0.0, 0.0]);
    }
}
