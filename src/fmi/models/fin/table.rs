//! The fin's variable table (one per film refinement), generated from the physics parameters:
//! the parameters come from [`REAL_PARAMS`] (plus the `integrator` enumeration), so a field
//! added to the physics appears in the FMU without touching this file.

use crate::fmi::variables::{
    Declared, Deps, Enumeration, Indicators, ModelInfo, Role, Table, Type, Variability, FIXED,
    INPUT, LOCAL, OUTPUT, TUNABLE,
};
use crate::model::params::{ParamInfo, Tuning};
use crate::model::{Integrator, Params, REAL_PARAMS};

/// The fin FMU's model identifier (the shared library is `binaries/linux64/LaminatedFin.so`).
pub const MODEL_IDENTIFIER: &str = "LaminatedFin";

/// The parameter index of the `integrator` enumeration (after the real parameters).
pub const INTEGRATOR_PARAM: usize = REAL_PARAMS.len();

/// The inputs, in the order of [`Role::Input`].
pub const INPUTS: [&str; 2] = ["tau_A", "swim_speed"];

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
    /// Thrust on the body along its swimming direction, `-F_hydro_y` [N].
    Thrust,
    /// Loop closure residual [m].
    ClosureResidual,
    /// Load term k of [`LOADS`]: a force on the body [N].
    Load(usize),
    /// The drag's part of the thrust, `-F_hydro_y` [N].
    ThrustDrag,
    /// The reactive part of the thrust, `-F_reactive_y` [N].
    ThrustReactive,
    /// The outer water's reactive force on the plate, component 0 (x) or 1 (y) [N].
    ReactiveForce(usize),
    /// The outer water's added inertia I_A [kg m^2].
    InertiaOuter,
    /// The stream's reactive torque on the fin tau_R [N m].
    TauReactive,
    /// The outer water's kinetic energy E_A [J].
    EnergyOuter,
    /// x of the plate's tail, `r cos(theta)` [m].
    TailX,
}

/// The power terms of the physics library, in the order of [`Output::Power`]: (name, meaning).
pub const POWERS: [(&str, &str); 9] = [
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
        "Rate of change of stored energy (kinetic + elastic, + the outer water's kinetic energy E_A)",
    ),
    (
        "P_thrust",
        "Useful power delivered to the swimming body, swim_speed * thrust",
    ),
    (
        "P_wake",
        "Energy flux into the wake at the tail, 1/2 m swim_speed sin(theta) w_r^2 (0 at k_A = 0)",
    ),
];

/// The power terms (and works) of the first release, pushed before the later ones and before
/// the works: a term added since is pushed after everything else, so that the value references
/// of the variables that were there do not move.
const FIRST_POWERS: usize = 8;

/// The physics parameters added after the first release: pushed last, for the same reason.
const LATER_PARAMS: [&str; 1] = ["added_mass_factor"];

// One name for each term of the physics library's power account, in its order.
const _: () = assert!(POWERS.len() == crate::model::Powers::NAMES.len());

/// The works, the integrals of [`POWERS`] since the start, in their order: (name, meaning).
/// They are continuous states (the simulator's energy account in Co-Simulation, integrated
/// with each internal step's own stages; the importer's integrator in Model Exchange), so a
/// mean power over any window is the difference of two readings divided by its length,
/// whenever a master reads them.
pub const WORKS: [(&str, &str); 9] = [
    (
        "W_actuator",
        "Actuator work since the start, the integral of P_actuator; a state",
    ),
    (
        "W_joint_damping",
        "Energy dissipated by film joint damping since the start, the integral of P_joint_damping; a state",
    ),
    (
        "W_contact_damping",
        "Energy dissipated by contact damping since the start, the integral of P_contact_damping; a state",
    ),
    (
        "W_drag",
        "Energy dissipated by hydrodynamic drag on the film since the start, the integral of P_drag; a state",
    ),
    (
        "W_inertia_change",
        "Integral of P_inertia_change since the start (the energy the chapter's fin equation leaves unbalanced); a state",
    ),
    (
        "W_closure",
        "Work of the Baumgarte loop-closure correction since the start, the integral of P_closure; a state",
    ),
    (
        "W_stored",
        "Stored energy gained since the start (fin kinetic + film and contact elastic + the outer water's kinetic), the integral of P_stored_rate; a state",
    ),
    (
        "W_thrust",
        "Useful work delivered to the swimming body since the start, the integral of P_thrust = swim_speed * thrust; a state",
    ),
    (
        "W_wake",
        "Energy carried off by the wake since the start, the integral of P_wake; a state",
    ),
];

const _: () = assert!(WORKS.len() == POWERS.len());

/// What power term k of [`POWERS`] (and so the derivative of work k) depends on, among the
/// `ns` plant states and the inputs (0 the torque, 1 the swimming speed): the actuator's power
/// on the rate and the torque; the stored energy's rate and the useful power (whose reactive
/// thrust has the fin's acceleration) on everything; the wake's flux on the fin's angle, rate
/// and the stream; the rest, which move with the film's rates, on every state and the stream.
fn power_deps(k: usize, ns: usize) -> (std::ops::Range<usize>, &'static [usize]) {
    match k {
        0 => (1..2, &[0]),
        6 | 7 => (0..ns, &[0, 1]),
        8 => (0..2, &[1]),
        _ => (0..ns, &[1]),
    }
}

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

/// The FMI name of a physics field: its key in the parameter table (`ei` is `EI`, `dt` is
/// `dt_internal`, `added_mass_factor` is `k_A`, the rest as is).
pub fn param_fmi_name(field: &str) -> &str {
    crate::model::params::param_info(field).map_or(field, |info| info.key)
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

/// The fin's table for one film refinement, with what the generic table does not know.
#[derive(Debug, Clone, PartialEq)]
pub struct FinTable {
    /// The generic table.
    pub table: Table,
    /// Film refinement m.
    pub refine: usize,
    /// Links per half loop n = 20 m.
    pub n: usize,
    /// Film joints 2n + 1.
    pub joints: usize,
    /// The computed outputs, in the order of [`Role::Output`].
    pub outputs: Vec<Output>,
}

impl std::ops::Deref for FinTable {
    type Target = Table;
    fn deref(&self) -> &Table {
        &self.table
    }
}

impl FinTable {
    /// The table for film refinement `refine` (at least 1).
    pub fn new(refine: usize) -> FinTable {
        let refine = refine.max(1);
        let n = crate::model::film::CHAPTER_N * refine;
        let joints = 2 * n + 1;
        let mut t = Table::new(ModelInfo {
            identifier: MODEL_IDENTIFIER,
            description: format!(
                "Laminated fin robot: a rigid fin on a motor joint inside a closed loop of {} massless film links (refinement m = {refine}), penalty contact, one-sided drag, enclosed-fluid inertia and (k_A > 0) the outer water's reactive force",
                2 * n
            ),
            variant: refine,
            default_experiment: [0.0, 3.0, 0.001],
        });
        t.enumerations.push(Enumeration {
            name: "IntegratorKind",
            items: &INTEGRATOR_ITEMS,
        });
        t.event_indicators = joints;
        t.indicators = Indicators {
            name: "contact_depth",
            unit: "m",
            description: "Contact penetration of each film joint (in the order of f_contact), positive in contact: the event indicators",
        };
        let defaults = Params::default();
        let later = |info: &ParamInfo| LATER_PARAMS.contains(&info.name);
        for (i, info) in REAL_PARAMS.iter().enumerate() {
            if !later(info) {
                push_param(&mut t, i, info, (info.get)(&defaults));
            }
        }
        t.push(
            "integrator",
            "Integrator of the Co-Simulation interface (unused in Model Exchange)".into(),
            Role::Param(INTEGRATOR_PARAM),
            Type::Enumeration(0),
            TUNABLE,
            ("", None),
            Some(integrator_value(defaults.integrator) as f64),
        );
        t.push_real(
            INPUTS[0],
            "Actuator torque asked for; the plant applies it clamped to +-tau_max",
            Role::Input(0),
            INPUT,
            "N.m",
            Some(0.0),
        );
        t.push_real(
            INPUTS[1],
            "Swimming speed U of the body toward -y: the water streams past the film at (0, U) (0: still water; negative: backing up)",
            Role::Input(1),
            INPUT,
            "m/s",
            Some(0.0),
        );
        let ns = 2 + joints;
        let all = 0..ns;
        let film = 2..ns;
        t.push(
            "theta",
            "Fin angle, counter-clockwise from +x (pi/2 at rest); a state".into(),
            Role::State(0),
            Type::Real,
            OUTPUT,
            ("rad", Some("deg")),
            None,
        );
        t.push_real(
            "omega",
            "Fin angular rate; a state",
            Role::State(1),
            OUTPUT,
            "rad/s",
            None,
        );
        let mut outputs = Vec::new();
        let mut o = |t: &mut Table, name: &str, desc: &str, which: Output, unit: &'static str| {
            let vr = t.push_real(name, desc, Role::Output(outputs.len()), OUTPUT, unit, None);
            outputs.push(which);
            // (state entries, inputs: 0 the torque, 1 the swimming speed). What moves with
            // the film's rates (contact damping, drag, powers, forces) feels the stream.
            let (states, inputs): (_, &[usize]) = match which {
                Output::TauApplied => (0..0, &[0]),
                Output::InertiaFluid | Output::ClosureResidual => (film.clone(), &[]),
                Output::JointX(j) | Output::JointY(j) => {
                    let first = if j <= n { 0 } else { n + 1 };
                    (2 + first..2 + j, &[])
                }
                Output::Power(k) => power_deps(k, ns),
                Output::InertiaOuter => (0..0, &[]),
                Output::TauReactive | Output::EnergyOuter => (0..2, &[1]),
                Output::TailX => (0..1, &[]),
                // With the fin's acceleration.
                Output::Thrust | Output::ThrustReactive | Output::ReactiveForce(_) => {
                    (all.clone(), &[0, 1])
                }
                _ => (all.clone(), &[1]),
            };
            t.depends(vr, Deps::on(states, inputs));
        };
        o(
            &mut t,
            "tau_applied",
            "Actuator torque applied (tau_A clamped to +-tau_max)",
            Output::TauApplied,
            "N.m",
        );
        o(
            &mut t,
            "tau_p",
            "Torque of the film's contact forces on the fin about the pivot",
            Output::TauP,
            "N.m",
        );
        o(
            &mut t,
            "I_F",
            "Inertia of the fluid enclosed by the film, carried by the fin",
            Output::InertiaFluid,
            "kg.m2",
        );
        o(
            &mut t,
            "F_contact_x",
            "Total contact force on the fin, x component",
            Output::ForceX,
            "N",
        );
        o(
            &mut t,
            "F_contact_y",
            "Total contact force on the fin, y component",
            Output::ForceY,
            "N",
        );
        for j in 0..joints {
            let desc = format!(
                "Magnitude of the contact force on film joint {}",
                joint_label(n, j)
            );
            let name = format!("f_contact[{}]", j + 1);
            o(&mut t, &name, &desc, Output::ContactForce(j), "N");
        }
        for j in 0..joints {
            let desc = format!("x of film joint {}", joint_label(n, j));
            o(
                &mut t,
                &format!("x_joint[{}]", j + 1),
                &desc,
                Output::JointX(j),
                "m",
            );
        }
        for j in 0..joints {
            let desc = format!("y of film joint {}", joint_label(n, j));
            o(
                &mut t,
                &format!("y_joint[{}]", j + 1),
                &desc,
                Output::JointY(j),
                "m",
            );
        }
        for (k, (name, desc)) in POWERS[..FIRST_POWERS].iter().enumerate() {
            o(&mut t, name, desc, Output::Power(k), "W");
        }
        o(
            &mut t,
            "closure_residual",
            "Film loop closure residual (as a length)",
            Output::ClosureResidual,
            "m",
        );
        for (k, (name, desc)) in LOADS.iter().enumerate() {
            o(&mut t, name, desc, Output::Load(k), "N");
        }
        o(
            &mut t,
            "thrust",
            "Thrust on the body along its swimming direction (-y): thrust_drag + thrust_reactive",
            Output::Thrust,
            "N",
        );
        for j in 0..joints {
            t.push(
                &format!("q[{}]", j + 1),
                format!(
                    "Relative angle of film joint {} (a state)",
                    joint_label(n, j)
                ),
                Role::State(2 + j),
                Type::Real,
                LOCAL,
                ("rad", Some("deg")),
                None,
            );
        }
        for i in 0..ns {
            let unit = if i == 1 { "rad/s2" } else { "rad/s" };
            let state = t.state_name(i).to_string();
            let vr = t.push_real(
                &format!("der({state})"),
                &format!("Time derivative of {state}"),
                Role::Derivative(i),
                LOCAL,
                unit,
                None,
            );
            let deps = match i {
                0 => Deps::on(1..2, &[]),
                1 => Deps::on(all.clone(), &[0, 1]),
                _ => Deps::on(all.clone(), &[1]),
            };
            t.depends(vr, deps);
        }
        // The works: one state per power term, its derivative that power. They come last, so
        // that the value references of everything before them are those of the tables without.
        let work = |t: &mut Table, k: usize| {
            let (name, desc) = WORKS[k];
            t.push(
                name,
                desc.to_string(),
                Role::State(ns + k),
                Type::Real,
                OUTPUT,
                ("J", None),
                None,
            );
        };
        for k in 0..FIRST_POWERS {
            work(&mut t, k);
        }
        let der_work = |t: &mut Table, k: usize| {
            let (work, power) = (WORKS[k].0, POWERS[k].0);
            let vr = t.push_real(
                &format!("der({work})"),
                &format!("Time derivative of {work}: {power}"),
                Role::Derivative(ns + k),
                LOCAL,
                "W",
                None,
            );
            let (states, inputs) = power_deps(k, ns);
            t.depends(vr, Deps::on(states, inputs));
        };
        for k in 0..FIRST_POWERS {
            der_work(&mut t, k);
        }
        // Added since the first release: the outer water's reactive force (k_A), its parts
        // of the thrust and of the energy account, and the tail's position.
        for (i, info) in REAL_PARAMS.iter().enumerate() {
            if later(info) {
                push_param(&mut t, i, info, (info.get)(&defaults));
            }
        }
        o(
            &mut t,
            "thrust_drag",
            "The drag's part of the thrust: -F_hydro_y",
            Output::ThrustDrag,
            "N",
        );
        o(
            &mut t,
            "thrust_reactive",
            "The outer water's reactive part of the thrust: -F_reactive_y (0 at k_A = 0)",
            Output::ThrustReactive,
            "N",
        );
        for (i, axis) in ["x", "y"].into_iter().enumerate() {
            o(
                &mut t,
                &format!("F_reactive_{axis}"),
                &format!("Reactive force of the outer water on the fin and bag (the plate from the pivot to the apex), {axis} component (0 at k_A = 0)"),
                Output::ReactiveForce(i),
                "N",
            );
        }
        o(
            &mut t,
            "I_A",
            "Added inertia of the outer water about the pivot, k_A pi rho_w d^2 r^3 / 12, carried by the fin (0 at k_A = 0)",
            Output::InertiaOuter,
            "kg.m2",
        );
        o(
            &mut t,
            "tau_R",
            "The stream's reactive torque on the fin, -m swim_speed r^2 sin(theta) omega (0 at k_A = 0)",
            Output::TauReactive,
            "N.m",
        );
        o(
            &mut t,
            "E_A",
            "Kinetic energy of the outer water moved by the plate (0 at k_A = 0)",
            Output::EnergyOuter,
            "J",
        );
        for (k, (name, desc)) in POWERS.iter().enumerate().skip(FIRST_POWERS) {
            o(&mut t, name, desc, Output::Power(k), "W");
        }
        o(
            &mut t,
            "x_tail",
            &format!("x of the tail of the plate the outer water sees, r cos(theta): the fin's line extended to the bag's rest apex (its excursion peak to peak sets the Strouhal number; the bag's own apex {} is x_joint[{}])", joint_label(n, n), n + 1),
            Output::TailX,
            "m",
        );
        for k in FIRST_POWERS..WORKS.len() {
            work(&mut t, k);
        }
        for k in FIRST_POWERS..POWERS.len() {
            der_work(&mut t, k);
        }
        FinTable {
            table: t,
            refine,
            n,
            joints,
            outputs,
        }
    }

    /// The computed output a variable is, if it is one.
    pub fn output(&self, role: Role) -> Option<Output> {
        match role {
            Role::Output(k) => self.outputs.get(k).copied(),
            _ => None,
        }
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

/// Appends physics parameter `REAL_PARAMS[i]`, its description without the unit (which has
/// its own attribute).
fn push_param(t: &mut Table, i: usize, info: &ParamInfo, start: f64) {
    let declared: Declared = match info.tuning {
        Tuning::Tunable => TUNABLE,
        Tuning::Fixed => FIXED,
    };
    debug_assert!(declared.1 != Variability::Continuous);
    let desc = info.meaning().to_string();
    let desc = match info.name {
        "dt" | "rtol" | "atol" => format!("{desc} (Co-Simulation only)"),
        _ => desc,
    };
    let vr = t.push(
        param_fmi_name(info.name),
        desc,
        Role::Param(i),
        Type::Real,
        declared,
        (info.unit, param_display_unit(info.name)),
        Some(start),
    );
    t.bound(vr, info.declared());
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn value_references_and_names_are_unique() {
        let t = FinTable::new(1);
        let vrs: HashSet<u32> = t.vars.iter().map(|v| v.vr).collect();
        let names: HashSet<&str> = t.vars.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(vrs.len(), t.vars.len());
        assert_eq!(names.len(), t.vars.len());
        assert_eq!(t.n_states(), 43 + WORKS.len());
        assert_eq!(t.n_event_indicators(), 41);
        assert_eq!(t.check(), Ok(()));
        for (k, v) in t.vars.iter().enumerate() {
            assert_eq!(v.vr as usize, k);
        }
    }

    #[test]
    fn names_of_the_interface() {
        let t = FinTable::new(1);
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
        assert_eq!(FinTable::new(2).joints, 81);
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
