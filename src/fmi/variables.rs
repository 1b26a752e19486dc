//! The variable table of an FMU, whichever model it serves: value reference, name,
//! causality, variability, initial, unit, start, description, what the value is ([`Role`]) and
//! what it depends on ([`Deps`]). The modelDescription.xml, the get/set checks and the
//! dependencies of `ModelStructure` are all read from a [`Table`]; each model builds its own
//! (see [`super::models`]). The value reference of a variable is its position in the table
//! (0-based); its FMI index is that + 1.

use crate::model::params::Range;
use std::ops;

/// FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A parameter, set before or between steps.
    Parameter,
    /// An input.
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

/// What a variable's value is, as an index into its model's own lists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// The model's parameter k (real or enumeration).
    Param(usize),
    /// The model's input k.
    Input(usize),
    /// Continuous state entry i.
    State(usize),
    /// Derivative of state entry i.
    Derivative(usize),
    /// The model's computed output k.
    Output(usize),
}

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// fmi2Real.
    Real,
    /// fmi2Integer, declared as the table's enumeration type k ([`Table::enumerations`]).
    Enumeration(usize),
}

/// An enumeration type of the table: its name and items (name, meaning), valued 1, 2, ...
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Enumeration {
    /// The `SimpleType` name.
    pub name: &'static str,
    /// The items, in the order of their values 1, 2, ...
    pub items: &'static [(&'static str, &'static str)],
}

/// What a continuous-time unknown (an output or a state derivative) depends on: a range of
/// state entries and some inputs (indices, not value references: the table maps them), and
/// whether time enters explicitly. FMI 2.0's knowns are the states and the inputs; FMI 3.0
/// counts the parameters and the independent variable too ([`super::arrays::View`] adds them).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Deps {
    /// State entries.
    pub states: ops::Range<usize>,
    /// Input indices.
    pub inputs: Vec<usize>,
    /// Whether the unknown depends on time explicitly (a signal the model generates).
    pub time: bool,
}

impl Deps {
    /// The dependencies on `states` and `inputs`.
    pub fn on(states: ops::Range<usize>, inputs: &[usize]) -> Deps {
        Deps {
            states,
            inputs: inputs.to_vec(),
            time: false,
        }
    }

    /// The same dependencies, and time.
    pub fn and_time(self) -> Deps {
        Deps { time: true, ..self }
    }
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
    /// `initial` (None for inputs, where FMI forbids it).
    pub initial: Option<Initial>,
    /// Unit, FMI notation (`""`: dimensionless, no unit attribute).
    pub unit: &'static str,
    /// Display unit, if any.
    pub display_unit: Option<&'static str>,
    /// Start value (parameters, inputs).
    pub start: Option<f64>,
    /// The values a parameter accepts (its `min` and `max`; None: no range stated).
    pub range: Option<Range>,
    /// Dependencies of an output or a state derivative (None for the others).
    pub deps: Option<Deps>,
}

/// The event indicators as one variable (FMI 3.0 declares them so; FMI 2.0 only counts them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Indicators {
    /// The variable's name.
    pub name: &'static str,
    /// Its unit (FMI notation; `""`: none).
    pub unit: &'static str,
    /// Its meaning.
    pub description: &'static str,
}

/// What modelDescription.xml says of the model besides its variables.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInfo {
    /// The model identifier (the shared library's name, `binaries/linux64/<id>.so`).
    pub identifier: &'static str,
    /// One-paragraph description.
    pub description: String,
    /// The variant of the model the GUID's third group names (the fin's film refinement m; 0
    /// for models without variants).
    pub variant: usize,
    /// DefaultExperiment: start, stop and step size [s].
    pub default_experiment: [f64; 3],
}

/// The whole table of one FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// The model's identity and its description.
    pub info: ModelInfo,
    /// Variables, indexed by value reference.
    pub vars: Vec<Variable>,
    /// Value reference of state i.
    pub state_vr: Vec<u32>,
    /// Value reference of the derivative of state i.
    pub derivative_vr: Vec<u32>,
    /// Value reference of input k.
    pub input_vr: Vec<u32>,
    /// Number of event indicators.
    pub event_indicators: usize,
    /// What they are, for FMI 3.0, which declares them as a variable.
    pub indicators: Indicators,
    /// Enumeration types ([`Type::Enumeration`]).
    pub enumerations: Vec<Enumeration>,
}

/// How a variable is declared: causality, variability and initial.
pub type Declared = (Causality, Variability, Option<Initial>);

/// A calculated output.
pub const OUTPUT: Declared = (
    Causality::Output,
    Variability::Continuous,
    Some(Initial::Calculated),
);
/// A state or a derivative that is not an output.
pub const LOCAL: Declared = (
    Causality::Local,
    Variability::Continuous,
    Some(Initial::Calculated),
);
/// A continuous input.
pub const INPUT: Declared = (Causality::Input, Variability::Continuous, None);
/// A tunable parameter.
pub const TUNABLE: Declared = (
    Causality::Parameter,
    Variability::Tunable,
    Some(Initial::Exact),
);
/// A fixed parameter.
pub const FIXED: Declared = (
    Causality::Parameter,
    Variability::Fixed,
    Some(Initial::Exact),
);

impl Table {
    /// An empty table for a model.
    pub fn new(info: ModelInfo) -> Table {
        Table {
            info,
            vars: Vec::new(),
            state_vr: Vec::new(),
            derivative_vr: Vec::new(),
            input_vr: Vec::new(),
            event_indicators: 0,
            indicators: Indicators {
                name: "event_indicator",
                unit: "",
                description: "Event indicators",
            },
            enumerations: Vec::new(),
        }
    }

    /// Appends a variable and returns its value reference; a state, derivative or input is
    /// also entered in its list (a state's index must be the next one, and so on).
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        name: &str,
        description: String,
        role: Role,
        ty: Type,
        (causality, variability, initial): Declared,
        (unit, display_unit): (&'static str, Option<&'static str>),
        start: Option<f64>,
    ) -> u32 {
        let vr = self.vars.len() as u32;
        let list = match role {
            Role::State(i) => Some((&mut self.state_vr, i)),
            Role::Derivative(i) => Some((&mut self.derivative_vr, i)),
            Role::Input(k) => Some((&mut self.input_vr, k)),
            _ => None,
        };
        if let Some((list, i)) = list {
            if list.len() <= i {
                list.resize(i + 1, u32::MAX);
            }
            list[i] = vr;
        }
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
            range: None,
            deps: None,
        });
        vr
    }

    /// Appends a real variable with no display unit, start value or dependencies.
    pub fn push_real(
        &mut self,
        name: &str,
        description: &str,
        role: Role,
        declared: Declared,
        unit: &'static str,
        start: Option<f64>,
    ) -> u32 {
        self.push(
            name,
            description.to_string(),
            role,
            Type::Real,
            declared,
            (unit, None),
            start,
        )
    }

    /// Sets the range of variable `vr` (a parameter's: the FMU refuses values outside it).
    pub fn bound(&mut self, vr: u32, range: Range) {
        self.vars[vr as usize].range = Some(range);
    }

    /// Sets the dependencies of variable `vr`.
    pub fn depends(&mut self, vr: u32, deps: Deps) {
        self.vars[vr as usize].deps = Some(deps);
    }

    /// Number of continuous states.
    pub fn n_states(&self) -> usize {
        self.state_vr.len()
    }

    /// Number of event indicators.
    pub fn n_event_indicators(&self) -> usize {
        self.event_indicators
    }

    /// The variable of a value reference.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.vars.get(vr as usize)
    }

    /// The variable of a name.
    pub fn by_name(&self, name: &str) -> Option<&Variable> {
        self.vars.iter().find(|v| v.name == name)
    }

    /// The name of state entry i.
    pub fn state_name(&self, i: usize) -> &str {
        &self.vars[self.state_vr[i] as usize].name
    }

    /// The name of the derivative of state entry i.
    pub fn derivative_name(&self, i: usize) -> &str {
        &self.vars[self.derivative_vr[i] as usize].name
    }

    /// The dependencies of a variable as sorted value references (None for variables that
    /// are no continuous-time unknowns). An output that is a state depends on itself.
    pub fn dependencies(&self, v: &Variable) -> Option<Vec<u32>> {
        let deps = match (&v.deps, v.role) {
            (Some(d), _) => d.clone(),
            (None, Role::State(i)) if v.causality == Causality::Output => Deps::on(i..i + 1, &[]),
            _ => return None,
        };
        let mut vrs: Vec<u32> = deps
            .states
            .map(|i| self.state_vr[i])
            .chain(deps.inputs.iter().map(|&k| self.input_vr[k]))
            .collect();
        vrs.sort_unstable();
        vrs.dedup();
        Some(vrs)
    }

    /// Checks the table's consistency: value references are positions, names are unique,
    /// every state has a derivative, every listed state, derivative and input exists, every
    /// output and derivative declares its dependencies. Err names the first fault.
    pub fn check(&self) -> Result<(), String> {
        let mut names = std::collections::HashSet::new();
        for (k, v) in self.vars.iter().enumerate() {
            if v.vr as usize != k {
                return Err(format!("{}: value reference {} at {k}", v.name, v.vr));
            }
            if !names.insert(v.name.as_str()) {
                return Err(format!("{}: name used twice", v.name));
            }
            let unknown = v.causality == Causality::Output && !matches!(v.role, Role::State(_))
                || matches!(v.role, Role::Derivative(_));
            if unknown && v.deps.is_none() {
                return Err(format!("{}: no dependencies declared", v.name));
            }
        }
        if self.derivative_vr.len() != self.state_vr.len() {
            return Err("states and derivatives differ in number".into());
        }
        let lists = [&self.state_vr, &self.derivative_vr, &self.input_vr];
        if lists.iter().any(|l| l.contains(&u32::MAX)) {
            return Err("a state, derivative or input index is missing".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> ModelInfo {
        ModelInfo {
            identifier: "T",
            description: String::new(),
            variant: 0,
            default_experiment: [0.0, 1.0, 0.1],
        }
    }

    #[test]
    fn lists_and_dependencies_follow_the_roles() {
        let mut t = Table::new(info());
        let u = t.push_real("u", "", Role::Input(0), INPUT, "N", Some(0.0));
        let x = t.push_real("x", "", Role::State(0), OUTPUT, "m", None);
        let y = t.push_real("y", "", Role::State(1), LOCAL, "m", None);
        let dx = t.push_real("der(x)", "", Role::Derivative(0), LOCAL, "m/s", None);
        let dy = t.push_real("der(y)", "", Role::Derivative(1), LOCAL, "m/s", None);
        assert_eq!(t.check(), Err("der(x): no dependencies declared".into()));
        t.depends(dx, Deps::on(1..2, &[0]));
        t.depends(dy, Deps::on(0..2, &[]));
        assert_eq!(t.check(), Ok(()));
        assert_eq!(
            (t.state_vr.clone(), t.input_vr.clone()),
            (vec![x, y], vec![u])
        );
        assert_eq!(t.derivative_vr, vec![dx, dy]);
        assert_eq!(t.dependencies(&t.vars[dx as usize]), Some(vec![u, y]));
        assert_eq!(t.dependencies(&t.vars[dy as usize]), Some(vec![x, y]));
        assert_eq!(t.dependencies(&t.vars[x as usize]), Some(vec![x]));
        assert_eq!(t.dependencies(&t.vars[y as usize]), None);
        assert_eq!((t.state_name(1), t.derivative_name(0)), ("y", "der(x)"));
        t.push_real("x", "", Role::Output(0), OUTPUT, "m", None);
        assert_eq!(t.check(), Err("x: name used twice".into()));
    }
}
