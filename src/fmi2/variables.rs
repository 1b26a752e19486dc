//! THE table of the FMU's variables: value reference, name, causality, variability, initial,
//! unit, start, description and what the value is ([`Role`]). The modelDescription.xml, the
//! get/set functions and the dependencies of `ModelStructure` are all read from here.
//!
//! The parameters are generated from [`REAL_PARAMS`] (plus the `integrator` enumeration), so a
//! field added to the physics appears in the FMU without touching this file. The value
//! reference of a variable is its position in the table (0-based); its FMI index is that + 1.

use crate::model::params::{ParamInfo, Tuning};
use crate::model::{Integrator, Params, REAL_PARAMS};

/// The FMU's model identifier (the shared library is `binaries/linux64/LaminatedFin.so`).
pub const MODEL_IDENTIFIER: &str = "LaminatedFin";
/// The model's name in modelDescription.xml.
pub const MODEL_NAME: &str = "LaminatedFin";

/// FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A parameter, set before or between steps.
    Parameter,
    /// The actuator torque input.
    Input,
    /// An output.
    Output,
    /// A state or a derivative that is not an output.
    Local,
}

/// FMI variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Set before initialisation only.
    Fixed,
    /// May change at events (ME) or between steps (CS).
    Tunable,
    /// Changes continuously.
    Continuous,
}

/// FMI `initial`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    /// The start value is used as given.
    Exact,
    /// Computed by the FMU during initialisation.
    Calculated,
}

/// A computed output of the plant (read from the workspace of an evaluation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    /// Applied actuator torque [N m].
    TauApplied,
    /// Contact torque on the fin [N m].
    TauP,
    /// Fluid inertia I_F [kg m^2].
    InertiaFluid,
    /// Total contact force on the fin, x [N].
    ForceX,
    /// Total contact force on the fin, y [N].
    ForceY,
    /// Magnitude of the contact force on film joint j (0-based, right chain first), fn |n| [N].
    ContactForce(usize),
    /// x of film joint j [m].
    JointX(usize),
    /// y of film joint j [m].
    JointY(usize),
    /// Power term k of [`POWERS`] [W].
    Power(usize),
    /// Loop closure residual [m].
    ClosureResidual,
    /// Load term k of [`LOADS`]: a force on the body [N].
    Load(usize),
}

/// What a variable's value is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Field `REAL_PARAMS[i]` of the parameters.
    Param(usize),
    /// The integrator enumeration (`Params::integrator`).
    Integrator,
    /// The input torque `tau_A`.
    Input,
    /// State entry i (0 theta, 1 omega, 2.. film joint angles).
    State(usize),
    /// Derivative of state entry i.
    Derivative(usize),
    /// A computed output.
    Output(Output),
}

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// fmi2Real.
    Real,
    /// fmi2Integer, declared as the `IntegratorKind` enumeration.
    Enumeration,
}

/// One scalar variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Value reference (= position in the table).
    pub vr: u32,
    /// Name (structured naming: `f_contact[3]`, `der(theta)`).
    pub name: String,
    /// One-line meaning.
    pub description: String,
    /// What the value is.
    pub role: Role,
    /// Base type.
    pub ty: Type,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// `initial` (None for the input, where FMI forbids it).
    pub initial: Option<Initial>,
    /// Unit, FMI notation (`""`: dimensionless, no unit attribute).
    pub unit: &'static str,
    /// Display unit, if any.
    pub display_unit: Option<&'static str>,
    /// Start value (params, input).
    pub start: Option<f64>,
}

/// The power terms of the physics library, in the order of [`Output::Power`]: (name, meaning).
pub const POWERS: [(&str, &str); 7] = [
    ("P_actuator", "Actuator power tau_applied * omega"),
    ("P_joint_damping", "Power dissipated by film joint damping"),
    ("P_contact_damping", "Power dissipated by contact damping"),
    (
        "P_drag",
        "Power dissipated by hydrodynamic drag on the film",
    ),
    (
        "P_inertia_change",
        "1/2 dI_F/dt omega^2, left unbalanced by the chapter's fin equation",
    ),
    (
        "P_closure",
        "Work rate of the Baumgarte loop-closure correction",
    ),
    (
        "P_stored_rate",
        "Rate of change of stored energy (kinetic + elastic)",
    ),
];

/// The forces on the body, in the order of [`Output::Load`]: (name, meaning).
pub const LOADS: [(&str, &str); 8] = [
    (
        "F_hydro_x",
        "Force of the water on the film, summed over the links, x component",
    ),
    (
        "F_hydro_y",
        "Force of the water on the film, summed over the links, y component",
    ),
    (
        "F_pivot_x",
        "Force of the fin on the body at the pivot, x component",
    ),
    (
        "F_pivot_y",
        "Force of the fin on the body at the pivot, y component",
    ),
    (
        "F_base_R_x",
        "Force of the film on the body at base joint R1, x component",
    ),
    (
        "F_base_R_y",
        "Force of the film on the body at base joint R1, y component",
    ),
    (
        "F_base_L_x",
        "Force of the film on the body at base joint L1, x component",
    ),
    (
        "F_base_L_y",
        "Force of the film on the body at base joint L1, y component",
    ),
];

/// The enumeration items of `integrator`, in the order of [`Integrator::ALL`] (values 1, 2, 3).
pub const INTEGRATOR_ITEMS: [(&str, &str); 3] = [
    (
        "rk_gill",
        "Runge-Kutta-Gill, fixed step dt_internal (the chapter's method)",
    ),
    (
        "rk4",
        "Classical fourth-order Runge-Kutta, fixed step dt_internal",
    ),
    (
        "dopri5",
        "Dormand-Prince 5(4), adaptive (rtol, atol), steps of at most dt_internal",
    ),
];

/// The FMI name of a physics field: `ei` is `EI`, `dt` is `dt_internal`, the rest as is.
pub fn param_fmi_name(field: &str) -> &str {
    match field {
        "ei" => "EI",
        "dt" => "dt_internal",
        other => other,
    }
}

/// The display unit of a physics field, if it has one.
fn param_display_unit(field: &str) -> Option<&'static str> {
    match field {
        "ei" => Some("gf.cm2"),
        "rest_r1" | "rest_r17" | "rest_r21" | "rest_l1" | "rest_l17" | "theta_start" => Some("deg"),
        _ => None,
    }
}

/// The FMI integrator enumeration value (1-based) of an integrator: [`Integrator::value`], the
/// one a parameter file stores.
pub fn integrator_value(i: Integrator) -> i32 {
    i.value() as i32
}

/// The integrator of an FMI enumeration value, if valid ([`Integrator::from_value`]).
pub fn integrator_from_value(v: i32) -> Option<Integrator> {
    Integrator::from_value(i64::from(v))
}

/// The whole table for one film refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Film refinement m.
    pub refine: usize,
    /// Links per half loop n = 20 m.
    pub n: usize,
    /// Film joints 2n + 1.
    pub joints: usize,
    /// Variables, indexed by value reference.
    pub vars: Vec<Variable>,
    /// Value reference of state i.
    pub state_vr: Vec<u32>,
    /// Value reference of the derivative of state i.
    pub derivative_vr: Vec<u32>,
    /// Value reference of the input.
    pub input_vr: u32,
}

impl Table {
    /// The table for film refinement `refine` (at least 1).
    pub fn new(refine: usize) -> Table {
        let refine = refine.max(1);
        let n = crate::model::film::CHAPTER_N * refine;
        let joints = 2 * n + 1;
        let mut t = TableBuilder { vars: Vec::new() };
        let defaults = Params::default();
        for (i, info) in REAL_PARAMS.iter().enumerate() {
            t.param(i, info, (info.get)(&defaults));
        }
        t.push(
            "integrator",
            "Integrator of the Co-Simulation interface (unused in Model Exchange)".into(),
            Role::Integrator,
            Type::Enumeration,
            (
                Causality::Parameter,
                Variability::Tunable,
                Some(Initial::Exact),
            ),
            ("", None),
            Some(integrator_value(defaults.integrator) as f64),
        );
        let input_vr = t.push(
            "tau_A",
            "Actuator torque asked for; the plant applies it clamped to +-tau_max".into(),
            Role::Input,
            Type::Real,
            (Causality::Input, Variability::Continuous, None),
            ("N.m", None),
            Some(0.0),
        );
        let out = (
            Causality::Output,
            Variability::Continuous,
            Some(Initial::Calculated),
        );
        let local = (
            Causality::Local,
            Variability::Continuous,
            Some(Initial::Calculated),
        );
        let mut state_vr = vec![0; 2 + joints];
        state_vr[0] = t.push(
            "theta",
            "Fin angle, counter-clockwise from +x (pi/2 at rest); a state".into(),
            Role::State(0),
            Type::Real,
            out,
            ("rad", Some("deg")),
            None,
        );
        state_vr[1] = t.push(
            "omega",
            "Fin angular rate; a state".into(),
            Role::State(1),
            Type::Real,
            out,
            ("rad/s", None),
            None,
        );
        let mut o = |name: String, desc: String, which: Output, unit: &'static str| {
            t.push(
                &name,
                desc,
                Role::Output(which),
                Type::Real,
                out,
                (unit, None),
                None,
            );
        };
        o(
            "tau_applied".into(),
            "Actuator torque applied (tau_A clamped to +-tau_max)".into(),
            Output::TauApplied,
            "N.m",
        );
        o(
            "tau_p".into(),
            "Torque of the film's contact forces on the fin about the pivot".into(),
            Output::TauP,
            "N.m",
        );
        o(
            "I_F".into(),
            "Inertia of the fluid enclosed by the film, carried by the fin".into(),
            Output::InertiaFluid,
            "kg.m2",
        );
        o(
            "F_contact_x".into(),
            "Total contact force on the fin, x component".into(),
            Output::ForceX,
            "N",
        );
        o(
            "F_contact_y".into(),
            "Total contact force on the fin, y component".into(),
            Output::ForceY,
            "N",
        );
        for j in 0..joints {
            o(
                format!("f_contact[{}]", j + 1),
                format!(
                    "Magnitude of the contact force on film joint {}",
                    joint_label(n, j)
                ),
                Output::ContactForce(j),
                "N",
            );
        }
        for j in 0..joints {
            o(
                format!("x_joint[{}]", j + 1),
                format!("x of film joint {}", joint_label(n, j)),
                Output::JointX(j),
                "m",
            );
        }
        for j in 0..joints {
            o(
                format!("y_joint[{}]", j + 1),
                format!("y of film joint {}", joint_label(n, j)),
                Output::JointY(j),
                "m",
            );
        }
        for (k, (name, desc)) in POWERS.iter().enumerate() {
            o(name.to_string(), desc.to_string(), Output::Power(k), "W");
        }
        o(
            "closure_residual".into(),
            "Film loop closure residual (as a length)".into(),
            Output::ClosureResidual,
            "m",
        );
        for (k, (name, desc)) in LOADS.iter().enumerate() {
            o(name.to_string(), desc.to_string(), Output::Load(k), "N");
        }
        for j in 0..joints {
            state_vr[2 + j] = t.push(
                &format!("q[{}]", j + 1),
                format!(
                    "Relative angle of film joint {} (a state)",
                    joint_label(n, j)
                ),
                Role::State(2 + j),
                Type::Real,
                local,
                ("rad", Some("deg")),
                None,
            );
        }
        let mut derivative_vr = vec![0; 2 + joints];
        for i in 0..2 + joints {
            let state = &t.vars[state_vr[i] as usize];
            let unit = match i {
                0 => "rad/s",
                1 => "rad/s2",
                _ => "rad/s",
            };
            derivative_vr[i] = t.push(
                &format!("der({})", state.name),
                format!("Time derivative of {}", state.name),
                Role::Derivative(i),
                Type::Real,
                local,
                (unit, None),
                None,
            );
        }
        Table {
            refine,
            n,
            joints,
            vars: t.vars,
            state_vr,
            derivative_vr,
            input_vr,
        }
    }

    /// Number of continuous states (theta, omega and the film angles).
    pub fn n_states(&self) -> usize {
        self.state_vr.len()
    }

    /// Number of event indicators (one contact penetration per film joint).
    pub fn n_event_indicators(&self) -> usize {
        self.joints
    }

    /// The variable of a value reference.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.vars.get(vr as usize)
    }

    /// The variable of a name.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.vars.iter().find(|v| v.name == name)
    }

    /// The state entries (0 theta, 1 omega, 2.. film) a film joint's position depends on:
    /// the joint angles of its chain before it.
    fn joint_position_deps(&self, j: usize) -> Vec<usize> {
        let first = if j <= self.n { 0 } else { self.n + 1 };
        (first..j).map(|k| 2 + k).collect()
    }

    /// The states and input a continuous-time unknown (output or derivative) depends on, as
    /// value references; None for variables that are neither.
    pub fn dependencies(&self, v: &Variable) -> Option<Vec<u32>> {
        let ns = self.n_states();
        let all_states: Vec<usize> = (0..ns).collect();
        let film: Vec<usize> = (2..ns).collect();
        // (state entries, depends on tau_A)
        let (states, input): (Vec<usize>, bool) = match v.role {
            Role::State(i) if v.causality == Causality::Output => (vec![i], false),
            Role::Derivative(0) => (vec![1], false),
            Role::Derivative(1) => (all_states, true),
            Role::Derivative(_) => (all_states, false),
            Role::Output(o) => match o {
                Output::TauApplied => (vec![], true),
                Output::InertiaFluid | Output::ClosureResidual => (film, false),
                Output::JointX(j) | Output::JointY(j) => (self.joint_position_deps(j), false),
                Output::Power(0) => (vec![1], true),
                Output::Power(6) => (all_states, true),
                _ => (all_states, false),
            },
            _ => return None,
        };
        let mut deps: Vec<u32> = states.into_iter().map(|i| self.state_vr[i]).collect();
        if input {
            deps.push(self.input_vr);
        }
        deps.sort_unstable();
        Some(deps)
    }
}

/// R1..R(n+1) then L1..Ln.
fn joint_label(n: usize, j: usize) -> String {
    if j <= n {
        format!("R{}", j + 1)
    } else {
        format!("L{}", j - n)
    }
}

struct TableBuilder {
    vars: Vec<Variable>,
}

impl TableBuilder {
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        name: &str,
        description: String,
        role: Role,
        ty: Type,
        (causality, variability, initial): (Causality, Variability, Option<Initial>),
        (unit, display_unit): (&'static str, Option<&'static str>),
        start: Option<f64>,
    ) -> u32 {
        let vr = self.vars.len() as u32;
        self.vars.push(Variable {
            vr,
            name: name.to_string(),
            description,
            role,
            ty,
            causality,
            variability,
            initial,
            unit,
            display_unit,
            start,
        });
        vr
    }

    fn param(&mut self, i: usize, info: &ParamInfo, start: f64) {
        let variability = match info.tuning {
            Tuning::Tunable => Variability::Tunable,
            Tuning::Fixed => Variability::Fixed,
        };
        // The physics docs end with " [unit].": the unit has its own attribute.
        let desc = info.description.trim().trim_end_matches('.');
        let desc = match desc.rfind(" [") {
            Some(k) if desc.ends_with(']') => &desc[..k],
            _ => desc,
        };
        let desc = desc.trim_end_matches('.').to_string();
        let desc = match info.name {
            "dt" | "rtol" | "atol" => format!("{desc} (Co-Simulation only)"),
            _ => desc,
        };
        self.push(
            param_fmi_name(info.name),
            desc,
            Role::Param(i),
            Type::Real,
            (Causality::Parameter, variability, Some(Initial::Exact)),
            (info.unit, param_display_unit(info.name)),
            Some(start),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn value_references_and_names_are_unique() {
        let t = Table::new(1);
        let vrs: HashSet<u32> = t.vars.iter().map(|v| v.vr).collect();
        let names: HashSet<&str> = t.vars.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(vrs.len(), t.vars.len());
        assert_eq!(names.len(), t.vars.len());
        assert_eq!(t.n_states(), 43);
        assert_eq!(t.n_event_indicators(), 41);
        for (k, v) in t.vars.iter().enumerate() {
            assert_eq!(v.vr as usize, k);
        }
    }

    #[test]
    fn names_of_the_interface() {
        let t = Table::new(1);
        for name in [
            "tau_A",
            "tau_max",
            "theta",
            "omega",
            "tau_applied",
            "tau_p",
            "I_F",
            "F_contact_x",
            "F_contact_y",
            "f_contact[1]",
            "f_contact[41]",
            "x_joint[41]",
            "y_joint[1]",
            "closure_residual",
            "EI",
            "theta_start",
            "integrator",
            "dt_internal",
            "rtol",
        ] {
            assert!(t.by_name(name).is_some(), "{name} missing");
        }
        assert!(t.by_name("f_contact[42]").is_none());
        assert_eq!(Table::new(2).joints, 81);
    }

    #[test]
    fn integrator_values_round_trip() {
        for i in Integrator::ALL {
            assert_eq!(integrator_from_value(integrator_value(i)), Some(i));
        }
        assert_eq!(integrator_from_value(0), None);
        assert_eq!(integrator_from_value(4), None);
    }
}
