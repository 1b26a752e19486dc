//! The coupled run, step for step the Python master's (`simulate` in
//! `lamfin_sweep/swim.py`), so that its numbers equal that master's:
//!
//! 1. [`load`] reads the `.ssp`, unpacks its FMUs into a temporary directory, reads their
//!    model descriptions, refuses what the Python master refuses ([`crate::ssp::check`]),
//!    orders the connections ([`crate::plan::plan`]) and loads the FMUs' binaries, each FMU by
//!    the loader of its version ([`crate::fmi2`] or [`crate::fmi3`], as its modelDescription's
//!    `fmiVersion` says: a system may mix them).
//! 2. [`run`] instantiates the components in element order, sets their parameters (the
//!    parameter set's, then the command line's) and initialises them; reads back the servo's
//!    frequency and the hull's parameters; and at every communication point `t_k = k h`
//!    propagates every connection in plan order, reads the recorded outputs, tests the cycle
//!    that ends there for steadiness, and steps every FMU from `t_k` to `t_k + h`. An FMI 3.0
//!    FMU is called as its FMI 2.0 twin is (fmi3EnterInitializationMode takes the start time
//!    that fmi2SetupExperiment gives, and leads to Step Mode: no event mode); an element of an
//!    FMI 3.0 array (`x_joint[21]`) is read as its place among the array's values.
//! 3. The cycle means and the figures of the last cycle: the mean actuator and thrust powers
//!    from the fin's works `W_actuator` and `W_thrust`, so they do not depend on when a master
//!    reads the powers; the Strouhal number from the peak-to-peak excursion of the fin's
//!    `x_tail` over the cycle's samples.
//!
//! Python rounds half to even: so does every rounding here.

use crate::plan::plan;
use crate::ssp::{
    self, member, put, Connection, FmiVersion, Member, Parameter, Structure, VarType, Variable,
};
use crate::unpack::{binary_entry, file_uri, native_dir, unpack_fmu, TempDir};
use crate::{fmi2, fmi3};
use std::fs::File;
use std::path::Path;
use std::rc::Rc;

/// Standard gravity [m/s²] (the cost of transport).
pub const G: f64 = 9.80665;

/// The servo outputs read at every communication point.
const SERVO_RECORD: [&str; 1] = ["theta_ref"];
/// The fin outputs read at every communication point.
const FIN_RECORD: [&str; 10] = [
    "theta",
    "omega",
    "tau_applied",
    "thrust",
    "P_thrust",
    "P_actuator",
    "W_actuator",
    "W_thrust",
    "x_tail",
    // The bag's own apex (joint R21 of the parameter set's fin, refinement 1), which the film
    // lets lag behind the plate's tail x_tail.
    "x_joint[21]",
];
/// The hull outputs read after its speed, if it has them.
const HULL_RECORD: [&str; 2] = ["distance", "hull_drag"];
/// The hull parameters read back after initialisation, if it has them.
const HULL_READ_BACK: [&str; 5] = ["M", "C_hull", "A_hull", "rho_w", "U_start"];

/// Why the master did not give a result: the exit status tells them apart.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Failure {
    /// Bad usage, an unreadable or refused `.ssp`, a parameter that cannot be set: exit 2.
    Refused(String),
    /// A run that failed: an FMU refused a call, non-finite outputs: exit 1.
    Run(String),
}

impl Failure {
    /// The message.
    pub fn message(&self) -> &str {
        match self {
            Failure::Refused(m) | Failure::Run(m) => m,
        }
    }
}

/// An FMU's binary, loaded by the loader of the FMU's FMI version.
pub enum Binary {
    /// An FMI 2.0 FMU's.
    Fmi2(Rc<fmi2::Library>),
    /// An FMI 3.0 FMU's.
    Fmi3(Rc<fmi3::Library>),
}

impl Binary {
    fn load(version: FmiVersion, path: &Path) -> Result<Binary, String> {
        Ok(match version {
            FmiVersion::Fmi2 => Binary::Fmi2(Rc::new(fmi2::Library::load(path)?)),
            FmiVersion::Fmi3 => Binary::Fmi3(Rc::new(fmi3::Library::load(path)?)),
        })
    }
}

/// A component ready to be instantiated.
pub struct Component {
    /// Its name, model description and FMU file name.
    pub member: Member,
    /// Its FMU's binary, loaded.
    pub lib: Binary,
    /// Its unpacked `resources/`, as its FMI version passes it: a `file:` URI (FMI 2.0), a
    /// native path with a trailing separator (FMI 3.0).
    pub resources: String,
}

/// One instance of a component, called through the functions of its FMU's FMI version.
enum Slave {
    Fmi2(fmi2::Instance),
    Fmi3(fmi3::Instance),
}

impl Slave {
    /// A Co-Simulation instance of the component `c`, named `instance_name`.
    fn new(c: &Component, instance_name: &str) -> Result<Slave, String> {
        let (name, token) = (&c.member.name, &c.member.md.guid);
        Ok(match &c.lib {
            Binary::Fmi2(lib) => Slave::Fmi2(fmi2::Instance::new(
                Rc::clone(lib),
                name,
                instance_name,
                token,
                &c.resources,
            )?),
            Binary::Fmi3(lib) => Slave::Fmi3(fmi3::Instance::new(
                Rc::clone(lib),
                name,
                instance_name,
                token,
                &c.resources,
            )?),
        })
    }

    /// Before the parameters are set: fmi2SetupExperiment from `start_time` (FMI 3.0 has no
    /// such call: its fmi3EnterInitializationMode takes the start time).
    fn setup_experiment(&mut self, start_time: f64) -> Result<(), String> {
        match self {
            Slave::Fmi2(i) => i.setup_experiment(start_time),
            Slave::Fmi3(_) => Ok(()),
        }
    }

    /// fmi2EnterInitializationMode, or fmi3EnterInitializationMode from `start_time`.
    fn enter_initialization_mode(&mut self, start_time: f64) -> Result<(), String> {
        match self {
            Slave::Fmi2(i) => i.enter_initialization_mode(),
            Slave::Fmi3(i) => i.enter_initialization_mode(start_time),
        }
    }

    fn exit_initialization_mode(&mut self) -> Result<(), String> {
        match self {
            Slave::Fmi2(i) => i.exit_initialization_mode(),
            Slave::Fmi3(i) => i.exit_initialization_mode(),
        }
    }

    /// The scalar Real (Float64) variables `vrs` set to `values`.
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), String> {
        match self {
            Slave::Fmi2(i) => i.set_real(vrs, values),
            Slave::Fmi3(i) => i.set_float64(vrs, values),
        }
    }

    /// The scalar variables `vrs` of type `ty` (Integer or Enumeration) set to `values`: with
    /// fmi2SetInteger; in FMI 3.0 with fmi3SetInt32 (an Int32) or fmi3SetInt64 (an
    /// enumeration).
    fn set_integer(&mut self, vrs: &[u32], values: &[i32], ty: VarType) -> Result<(), String> {
        match self {
            Slave::Fmi2(i) => i.set_integer(vrs, values),
            Slave::Fmi3(i) if ty == VarType::Enumeration => {
                let wide: Vec<i64> = values.iter().map(|&v| i64::from(v)).collect();
                i.set_int64(vrs, &wide)
            }
            Slave::Fmi3(i) => i.set_int32(vrs, values),
        }
    }

    /// The values of the variables `vrs` into `out`: one each in FMI 2.0; in FMI 3.0 all those
    /// an array's vr holds.
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), String> {
        match self {
            Slave::Fmi2(i) => i.get_real(vrs, out),
            Slave::Fmi3(i) => i.get_float64(vrs, out),
        }
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        match self {
            Slave::Fmi2(i) => i.do_step(t, h),
            Slave::Fmi3(i) => i.do_step(t, h),
        }
    }

    fn terminate(&mut self) -> Result<(), String> {
        match self {
            Slave::Fmi2(i) => i.terminate(),
            Slave::Fmi3(i) => i.terminate(),
        }
    }
}

/// How a list of Real variables of one component is read: the value references to pass and,
/// if one is an element of an FMI 3.0 array, where each variable's value is among those read
/// (an array is read whole, once however many of its elements are asked for).
struct Reads {
    vrs: Vec<u32>,
    /// None: one value per value reference, in order (every FMI 2.0 read, and FMI 3.0 scalars).
    picks: Option<Vec<usize>>,
    /// The values read, when `picks` says where the variables' are.
    buffer: Vec<f64>,
}

impl Reads {
    fn new(variables: &[&Variable]) -> Reads {
        let vrs = variables.iter().map(|v| v.vr).collect();
        if variables.iter().all(|v| v.element.is_none()) {
            return Reads {
                vrs,
                picks: None,
                buffer: Vec::new(),
            };
        }
        let (mut vrs, mut picks, mut arrays, mut n) = (Vec::new(), Vec::new(), Vec::new(), 0);
        for v in variables {
            match v.element {
                None => {
                    vrs.push(v.vr);
                    picks.push(n);
                    n += 1;
                }
                Some(e) => {
                    let start = match arrays.iter().find(|(vr, _)| *vr == v.vr) {
                        Some(&(_, start)) => start,
                        None => {
                            vrs.push(v.vr);
                            arrays.push((v.vr, n));
                            n += e.len;
                            n - e.len
                        }
                    };
                    picks.push(start + e.index);
                }
            }
        }
        Reads {
            vrs,
            picks: Some(picks),
            buffer: vec![0.0; n],
        }
    }

    /// The variables' values into `out` (one each).
    fn read(&mut self, slave: &mut Slave, out: &mut [f64]) -> Result<(), String> {
        match &self.picks {
            None => slave.get_real(&self.vrs, out),
            Some(picks) => {
                slave.get_real(&self.vrs, &mut self.buffer)?;
                for (o, &p) in out.iter_mut().zip(picks) {
                    *o = self.buffer[p];
                }
                Ok(())
            }
        }
    }
}

/// An `.ssp`'s system, checked, its FMUs unpacked and loaded.
pub struct System {
    /// What the `.ssd` says.
    pub structure: Structure,
    /// The components, in element order.
    pub components: Vec<Component>,
    /// The connections in propagation order.
    pub plan: Vec<Connection>,
    // Last: removed once the libraries above are unloaded.
    _dir: TempDir,
}

impl System {
    /// The members (name, model description), in element order.
    pub fn members(&self) -> Vec<Member> {
        self.components.iter().map(|c| c.member.clone()).collect()
    }

    fn index(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c.member.name == name)
    }
}

/// Reads, checks and unpacks the `.ssp` at `path`, and loads its FMUs' binaries.
pub fn load(path: &Path) -> Result<System, String> {
    let unusable = |e: String| format!("{}: not a usable SSP ({e})", path.display());
    let file = File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| unusable(e.to_string()))?;
    let ssd = ssp::read_text(&mut zip, ssp::SSD).map_err(unusable)?;
    let mut missing = None;
    let structure = ssp::parse_structure(&ssd, |source| {
        ssp::read_text(&mut zip, source).inspect_err(|e| {
            missing = Some(e.clone());
        })
    });
    let structure = match (structure, missing) {
        (Err(_), Some(e)) => return Err(unusable(e)),
        (s, _) => s?,
    };
    let dir = TempDir::new()?;
    let mut unpacked = Vec::new();
    for (k, (name, source)) in structure.components.iter().enumerate() {
        let file_name = source.rsplit('/').next().unwrap_or(source).to_string();
        let what = format!("{file_name} (component '{name}')");
        let bytes = ssp::read_bytes(&mut zip, source)
            .map_err(|e| unusable(format!("component '{name}': {e}")))?;
        let folder = dir.path().join(format!("{k}"));
        unpack_fmu(bytes, &folder, &what)?;
        let xml = std::fs::read_to_string(folder.join("modelDescription.xml"))
            .map_err(|e| format!("{what}: modelDescription.xml: {e}"))?;
        let md = ssp::parse_model_description(&xml, &what)?;
        let member = Member {
            name: name.clone(),
            file: file_name,
            md,
        };
        unpacked.push((member, folder));
    }
    let members: Vec<Member> = unpacked.iter().map(|(m, _)| m.clone()).collect();
    ssp::check(&structure, &members)?;
    let plan = plan(&structure.connections, &members)?;
    let mut components = Vec::new();
    for (member, folder) in unpacked {
        let version = member.md.fmi_version;
        let entry = binary_entry(version, &member.md.model_identifier);
        let binary = folder.join(&entry);
        if !binary.is_file() {
            return Err(format!(
                "{} (component '{}') has no binary {entry} for this platform",
                member.file, member.name
            ));
        }
        let lib = Binary::load(version, &binary).map_err(|e| {
            format!(
                "{} (component '{}'): binary {entry}: {e}",
                member.file, member.name
            )
        })?;
        let resources = match version {
            FmiVersion::Fmi2 => file_uri(&folder.join("resources")),
            FmiVersion::Fmi3 => native_dir(&folder.join("resources")),
        };
        components.push(Component {
            member,
            lib,
            resources,
        });
    }
    Ok(System {
        structure,
        components,
        plan,
        _dir: dir,
    })
}

/// What a run is asked: the overrides of the `.ssd`'s settings and parameters.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The horizon [s] (default: the `.ssd`'s stopTime).
    pub t_end: Option<f64>,
    /// The communication step [s] (default: the `.ssd`'s).
    pub step: Option<f64>,
    /// The steadiness tolerance (default: the `.ssd`'s).
    pub tolerance: Option<f64>,
    /// `component.parameter = value`, over the parameter set's.
    pub set: Vec<Parameter>,
    /// Go on to the horizon once steady.
    pub run_to_end: bool,
}

/// The means of every whole stroke cycle.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cycles {
    /// When each cycle ends [s].
    pub t_end: Vec<f64>,
    /// Mean swimming speed [m/s].
    pub u: Vec<f64>,
    /// Mean thrust [N].
    pub thrust: Vec<f64>,
    /// Mean actuator power [W], from the actuator work.
    pub p_actuator: Vec<f64>,
    /// Mean useful power [W], from the useful work.
    pub p_thrust: Vec<f64>,
    /// Peak-to-peak excursion of the tail, max - min of `x_tail` over the cycle's samples [m].
    pub tail_excursion: Vec<f64>,
    /// Mean hull drag [N], if the hull has `hull_drag`.
    pub drag: Option<Vec<f64>>,
}

/// The figures of the last cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figures {
    /// Mean swimming speed U [m/s].
    pub steady_speed: f64,
    /// Mean thrust [N].
    pub mean_thrust: f64,
    /// Mean actuator power [W].
    pub mean_power: f64,
    /// Mean useful power over mean actuator power (NaN if that is not positive).
    pub efficiency: f64,
    /// Mean actuator power over M g U (NaN if the mass, U or the power is not positive, or
    /// the hull has no mass).
    pub cost_of_transport: f64,
    /// Strouhal number, tail excursion times frequency over U (NaN if U is not positive).
    pub strouhal: f64,
    /// When the run became steady [s] (NaN if it did not).
    pub t_steady: f64,
    /// 1 if steady, else 0.
    pub steady: f64,
}

/// A coupled run.
#[derive(Debug, Clone)]
pub struct Run {
    /// The figures of the last cycle.
    pub figures: Figures,
    /// Whether a cycle met the steadiness test.
    pub steady: bool,
    /// The time of the last sample [s] (where the run stopped).
    pub t_steady: f64,
    /// The servo's frequency [Hz].
    pub frequency: f64,
    /// The communication step [s].
    pub step: f64,
    /// The sample where each cycle starts and ends, from 0.
    pub bounds: Vec<usize>,
    /// The cycle means.
    pub cycles: Cycles,
    /// The hull's parameters as the FMU holds them after initialisation.
    pub hull: Vec<(String, f64)>,
    /// The connections in propagation order.
    pub plan: Vec<String>,
    /// The recorded outputs, `component.output`.
    pub columns: Vec<String>,
    /// The records, one row of `columns.len()` values per sample.
    pub data: Vec<f64>,
    /// How many samples.
    pub samples: usize,
}

impl Run {
    /// The value of column `c` at sample `k`.
    pub fn at(&self, k: usize, c: usize) -> f64 {
        self.data[k * self.columns.len() + c]
    }
}

/// The most communication steps a run may take (a bound on the records' memory).
pub const MAX_STEPS: usize = 100_000_000;

/// Python's `round` of a float to an integer index, refused when it is none.
fn index(x: f64, what: &str) -> Result<usize, Failure> {
    let r = x.round_ties_even();
    if r.is_finite() && r >= 0.0 && r <= MAX_STEPS as f64 {
        Ok(r as usize)
    } else {
        Err(Failure::Refused(format!(
            "{what} = {x:?} is not a number of steps this master can take (0 to {MAX_STEPS})"
        )))
    }
}

/// `window()` of cosim.py: the last sample of the whole cycles in `t_end`, refused below 2
/// cycles.
pub fn window(t_end: f64, frequency: f64, step: f64) -> Result<usize, Failure> {
    let cycles = (t_end * frequency + 1e-9).floor();
    if cycles.is_nan() || cycles < 2.0 {
        return Err(Failure::Refused(format!(
            "t_end = {t_end:?} s holds {cycles} cycle(s) at {frequency:?} Hz; the figures need 2 or more"
        )));
    }
    index(cycles / (frequency * step), "t_end / step")
}

/// numpy's sum of doubles (pairwise, in blocks of 8 up to 128), so that a mean here is the
/// Python master's to the last bit.
fn pairwise_sum(x: &dyn Fn(usize) -> f64, start: usize, n: usize) -> f64 {
    if n < 8 {
        let mut res = 0.0;
        for i in 0..n {
            res += x(start + i);
        }
        res
    } else if n <= 128 {
        let mut r = [0.0; 8];
        for (j, rj) in r.iter_mut().enumerate() {
            *rj = x(start + j);
        }
        let mut i = 8;
        while i < n - n % 8 {
            for (j, rj) in r.iter_mut().enumerate() {
                *rj += x(start + i + j);
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        while i < n {
            res += x(start + i);
            i += 1;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        pairwise_sum(x, start, n2) + pairwise_sum(x, start + n2, n - n2)
    }
}

/// `np.max(column[a:b]) - np.min(column[a:b])` of column `c` of rows of `width` values, for
/// `a < b` and finite values (max and min are exact, in any order).
pub fn column_range(data: &[f64], width: usize, c: usize, a: usize, b: usize) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in a..b {
        let x = data[k * width + c];
        lo = lo.min(x);
        hi = hi.max(x);
    }
    hi - lo
}

/// `np.mean(column[a:b])` of column `c` of rows of `width` values (NaN when empty).
pub fn column_mean(data: &[f64], width: usize, c: usize, a: usize, b: usize) -> f64 {
    let n = b.saturating_sub(a);
    let at = |k: usize| data[k * width + c];
    (0.0 + pairwise_sum(&at, a, n)) / n as f64
}

/// The components' parameters to set: the parameter set's, then `set`'s (which must name
/// parameters of the system), each checked against its type.
fn parameters(system: &System, set: &[Parameter]) -> Result<Vec<(Parameter, VarType)>, Failure> {
    let members = system.members();
    let mut values = system.structure.parameters.clone();
    for p in set {
        let known =
            member(&members, &p.component).is_some_and(|m| m.md.is(&p.parameter, "parameter"));
        if !known {
            let mut names: Vec<String> = members
                .iter()
                .flat_map(|m| {
                    m.md.variables
                        .iter()
                        .filter(|(_, v)| v.causality == "parameter")
                        .map(|(n, _)| format!("{}.{n}", m.name))
                        .collect::<Vec<_>>()
                })
                .collect();
            names.sort();
            return Err(Failure::Refused(format!(
                "unknown parameter {}.{}; known: {}",
                p.component,
                p.parameter,
                names.join(", ")
            )));
        }
        put(&mut values, &p.component, &p.parameter, p.value);
    }
    let mut typed = Vec::new();
    for p in values {
        let variable = member(&members, &p.component)
            .and_then(|m| m.md.variables.get(&p.parameter))
            .ok_or_else(|| {
                Failure::Refused(format!(
                    "parameter set: {}.{} is not a parameter of the system",
                    p.component, p.parameter
                ))
            })?;
        if variable.element.is_some() {
            return Err(Failure::Refused(format!(
                "{}.{} is an element of an FMI 3.0 array, which this master cannot set alone",
                p.component, p.parameter
            )));
        }
        let ty = variable.ty;
        let whole = p.value.fract() == 0.0 && p.value.abs() <= i32::MAX as f64;
        let ok = match ty {
            VarType::Real => true,
            VarType::Integer | VarType::Enumeration => whole,
            VarType::Boolean | VarType::String | VarType::Other(_) => false,
        };
        if !ok {
            return Err(Failure::Refused(format!(
                "{}.{} ({ty}) cannot take {:?}",
                p.component, p.parameter, p.value
            )));
        }
        typed.push((p, ty));
    }
    Ok(typed)
}

/// How the named Real variables of component `k` are read.
fn reads<S: AsRef<str>>(system: &System, k: usize, names: &[S]) -> Reads {
    let md = &system.components[k].member.md;
    let variables: Vec<&Variable> = names.iter().map(|n| &md.variables[n.as_ref()]).collect();
    Reads::new(&variables)
}

/// The recorded outputs: (component index, output names), servo, fin, hull. The hull's
/// speed is the output that a connection feeds to `fin.swim_speed` (its `swim_speed` if none
/// does); its `distance` and `hull_drag` are recorded if it has them.
fn records(
    members: &[Member],
    connections: &[Connection],
) -> Result<Vec<(usize, Vec<String>)>, Failure> {
    let refused = Failure::Refused;
    let role = |name: &str| {
        members
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| refused(format!("{} has no component '{name}'", ssp::SSD)))
    };
    let (servo, fin, hull) = (role("servo")?, role("fin")?, role("hull")?);
    let real_output = |k: usize, n: &str| {
        members[k]
            .md
            .variables
            .get(n)
            .is_some_and(|v| v.causality == "output" && v.ty == VarType::Real)
    };
    let require = |k: usize, names: &[&str]| -> Result<Vec<String>, Failure> {
        let m = &members[k];
        match names.iter().find(|n| !real_output(k, n)) {
            Some(n) => Err(refused(format!(
                "component '{}' ({}) has no output '{n}'",
                m.name, m.md.model_identifier
            ))),
            None => Ok(names.iter().map(|n| n.to_string()).collect()),
        }
    };
    let servo_names = require(servo, &SERVO_RECORD)?;
    let fin_names = require(fin, &FIN_RECORD)?;
    let feeding = connections
        .iter()
        .find(|c| c.end == "fin" && c.input == "swim_speed");
    let speed = match feeding {
        Some(c) if c.start == "hull" => c.output.clone(),
        Some(c) => {
            return Err(refused(format!(
                "connection {c}: the fin's swim_speed must come from the hull"
            )))
        }
        None if real_output(hull, "swim_speed") => "swim_speed".to_string(),
        None => {
            return Err(refused(
                "no connection into fin.swim_speed, and the hull has no output 'swim_speed': \
                 which of the hull's outputs is the swimming speed?"
                    .into(),
            ))
        }
    };
    let mut hull_names = require(hull, &[speed.as_str()])?;
    hull_names.extend(
        HULL_RECORD
            .iter()
            .filter(|n| **n != speed && real_output(hull, n))
            .map(|n| n.to_string()),
    );
    Ok(vec![
        (servo, servo_names),
        (fin, fin_names),
        (hull, hull_names),
    ])
}

/// Whether component `k` has a Real parameter `name`.
fn real_parameter(system: &System, k: usize, name: &str) -> bool {
    system.components[k]
        .member
        .md
        .variables
        .get(name)
        .is_some_and(|v| v.causality == "parameter" && v.ty == VarType::Real)
}

/// The coupled run of `system` as `options` ask.
pub fn run(system: &System, options: &Options) -> Result<Run, Failure> {
    let st = &system.structure;
    let t_end = options.t_end.unwrap_or(st.stop_time);
    let h = options.step.unwrap_or(st.step);
    let tolerance = options.tolerance.unwrap_or(st.steady_tolerance);
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(Failure::Refused(format!(
            "t_end = {t_end:?} s: give a positive horizon"
        )));
    }
    if !(h.is_finite() && h > 0.0) {
        return Err(Failure::Refused(format!(
            "step = {h:?} s: give a positive step"
        )));
    }
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(Failure::Refused(format!(
            "steady tolerance = {tolerance:?}: give a number of 0 or more"
        )));
    }
    let values = parameters(system, &options.set)?;
    let records = records(&system.members(), &st.connections)?;
    let (servo, hull) = (records[0].0, records[2].0);
    if !real_parameter(system, servo, "frequency") {
        let m = &system.components[servo].member.md.model_identifier;
        return Err(Failure::Refused(format!(
            "component 'servo' ({m}) has no parameter 'frequency'"
        )));
    }
    let mut read_back: Vec<&str> = HULL_READ_BACK
        .iter()
        .copied()
        .filter(|n| real_parameter(system, hull, n))
        .collect();
    // The hull's mass: the parameter the annotation names (refused if the hull has no such
    // parameter), else its M if it has one.
    let mass = st.hull_mass.as_deref().unwrap_or("M");
    let has_mass = real_parameter(system, hull, mass);
    if st.hull_mass.is_some() && !has_mass {
        let m = &system.components[hull].member.md.model_identifier;
        return Err(Failure::Refused(format!(
            "the master annotation's hullMass '{mass}' is not a parameter of the hull ({m})"
        )));
    }
    if has_mass && !read_back.contains(&mass) {
        read_back.push(mass);
    }
    let mut links: Vec<(usize, Reads, usize, u32)> = system
        .plan
        .iter()
        .map(|c| {
            let (a, b) = (system.index(&c.start), system.index(&c.end));
            match (a, b) {
                (Some(a), Some(b)) => {
                    let input = &system.components[b].member.md.variables[&c.input];
                    if input.element.is_some() {
                        return Err(Failure::Refused(format!(
                            "connection {c}: {}.{} is an element of an FMI 3.0 array, which this \
                             master cannot set alone",
                            c.end, c.input
                        )));
                    }
                    Ok((a, reads(system, a, &[&c.output]), b, input.vr))
                }
                _ => Err(Failure::Refused(format!(
                    "connection {c}: no such component"
                ))),
            }
        })
        .collect::<Result<_, _>>()?;
    // (component, how many outputs, how they are read)
    let mut recorders: Vec<(usize, usize, Reads)> = records
        .iter()
        .map(|(k, names)| (*k, names.len(), reads(system, *k, names)))
        .collect();
    let columns: Vec<String> = records
        .iter()
        .flat_map(|(k, names)| {
            let c = &system.components[*k].member.name;
            names.iter().map(move |n| format!("{c}.{n}"))
        })
        .collect();
    let width = columns.len();
    let col = |name: &str| columns.iter().position(|c| c == name);
    let ui = recorders[0].1 + recorders[1].1;
    let fin_col = |n: &str| col(&format!("fin.{n}")).unwrap_or(0);
    let (thrust_c, wa_c, wt_c, tail_c) = (
        fin_col("thrust"),
        fin_col("W_actuator"),
        fin_col("W_thrust"),
        fin_col("x_tail"),
    );
    let drag_c = col("hull.hull_drag");

    // Instantiate, set the parameters, initialise.
    let run_err = Failure::Run;
    let mut instances: Vec<Slave> = Vec::with_capacity(system.components.len());
    for c in &system.components {
        let m = &c.member;
        let mut inst = Slave::new(c, &format!("swim.{}", m.name)).map_err(run_err)?;
        inst.setup_experiment(0.0).map_err(run_err)?;
        for (p, ty) in values.iter().filter(|(p, _)| p.component == m.name) {
            let vr = [m.md.variables[&p.parameter].vr];
            match ty {
                VarType::Real => inst.set_real(&vr, &[p.value]),
                _ => inst.set_integer(&vr, &[p.value as i32], *ty),
            }
            .map_err(run_err)?;
        }
        inst.enter_initialization_mode(0.0).map_err(run_err)?;
        instances.push(inst);
    }
    for inst in &mut instances {
        inst.exit_initialization_mode().map_err(run_err)?;
    }
    let mut frequency = [0.0];
    reads(system, servo, &["frequency"])
        .read(&mut instances[servo], &mut frequency)
        .map_err(run_err)?;
    let frequency = frequency[0];
    let mut hull_values = vec![0.0; read_back.len()];
    reads(system, hull, &read_back)
        .read(&mut instances[hull], &mut hull_values)
        .map_err(run_err)?;
    let hull_read: Vec<(String, f64)> = read_back
        .iter()
        .map(|n| n.to_string())
        .zip(hull_values)
        .collect();
    let mass_value = if has_mass {
        hull_read
            .iter()
            .find(|(n, _)| n == mass)
            .map_or(f64::NAN, |(_, v)| *v)
    } else {
        f64::NAN
    };

    // The horizon: whole cycles; cycle j ends at sample round(j / (f h)).
    let last = window(t_end, frequency, h)?;
    let n_ends = index(last as f64 * frequency * h, "cycles")?;
    let mut ends = Vec::with_capacity(n_ends);
    for j in 1..=n_ends {
        ends.push(index(j as f64 / (frequency * h), "cycle end")?);
    }

    let mut data: Vec<f64> = Vec::with_capacity((last + 1).min(1 << 20) * width);
    let mut row = vec![0.0; width];
    let mut value = [0.0];
    let (mut stop, mut steady, mut previous, mut cycle, mut start) = (last, false, f64::NAN, 0, 0);
    for k in 0..=last {
        for (a, out, b, inp) in &mut links {
            out.read(&mut instances[*a], &mut value).map_err(run_err)?;
            instances[*b].set_real(&[*inp], &value).map_err(run_err)?;
        }
        let mut at = 0;
        for (c, n, read) in &mut recorders {
            read.read(&mut instances[*c], &mut row[at..at + *n])
                .map_err(run_err)?;
            at += *n;
        }
        data.extend_from_slice(&row);
        if ends.get(cycle) == Some(&k) {
            cycle += 1;
            let mean_u = column_mean(&data, width, ui, start, k);
            start = k;
            if cycle >= 3 && (mean_u - previous).abs() < tolerance * mean_u.abs() {
                steady = true;
                if !options.run_to_end {
                    stop = k;
                    break;
                }
            }
            previous = mean_u;
        }
        if k < last {
            let t = k as f64 * h;
            for inst in &mut instances {
                inst.do_step(t, h).map_err(run_err)?;
            }
        }
    }
    for inst in &mut instances {
        inst.terminate().map_err(run_err)?;
    }
    drop(instances);
    let samples = stop + 1;
    data.truncate(samples * width);
    if !data.iter().all(|x| x.is_finite()) {
        return Err(Failure::Run("non-finite outputs".into()));
    }

    // The cycle means, and the figures of the last.
    let mut bounds = vec![0];
    bounds.extend(ends.iter().copied().filter(|&e| e <= stop));
    let at = |k: usize, c: usize| data[k * width + c];
    let mut cycles = Cycles {
        drag: drag_c.map(|_| Vec::new()),
        ..Cycles::default()
    };
    for w in bounds.windows(2) {
        let (a, b) = (w[0], w[1]);
        let span = (b - a) as f64 * h;
        cycles.t_end.push(b as f64 * h);
        cycles.u.push(column_mean(&data, width, ui, a, b));
        cycles
            .thrust
            .push(column_mean(&data, width, thrust_c, a, b));
        cycles.p_actuator.push((at(b, wa_c) - at(a, wa_c)) / span);
        cycles.p_thrust.push((at(b, wt_c) - at(a, wt_c)) / span);
        cycles
            .tail_excursion
            .push(column_range(&data, width, tail_c, a, b));
        if let (Some(d), Some(c)) = (cycles.drag.as_mut(), drag_c) {
            d.push(column_mean(&data, width, c, a, b));
        }
    }
    let last_of = |v: &Vec<f64>| v.last().copied().unwrap_or(f64::NAN);
    let (u, p) = (last_of(&cycles.u), last_of(&cycles.p_actuator));
    let t_steady = stop as f64 * h;
    let figures = Figures {
        steady_speed: u,
        mean_thrust: last_of(&cycles.thrust),
        mean_power: p,
        efficiency: if p > 0.0 {
            last_of(&cycles.p_thrust) / p
        } else {
            f64::NAN
        },
        cost_of_transport: if u > 0.0 && p > 0.0 && mass_value > 0.0 {
            p / (mass_value * G * u)
        } else {
            f64::NAN
        },
        strouhal: if u > 0.0 {
            last_of(&cycles.tail_excursion) * frequency / u
        } else {
            f64::NAN
        },
        t_steady: if steady { t_steady } else { f64::NAN },
        steady: if steady { 1.0 } else { 0.0 },
    };
    Ok(Run {
        figures,
        steady,
        t_steady,
        frequency,
        step: h,
        bounds,
        cycles,
        hull: hull_read,
        plan: system.plan.iter().map(|c| c.to_string()).collect(),
        columns,
        data,
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairwise_means_as_numpy() {
        // Exactly representable sums: any order gives them; the shape of the recursion is what
        // numpy's is, and an empty mean is NaN.
        let data: Vec<f64> = (0..1000).map(|i| (i % 17) as f64 * 0.25).collect();
        for (a, b) in [(0, 5), (3, 11), (0, 128), (7, 300), (0, 1000)] {
            let naive: f64 = data[a..b].iter().sum::<f64>() / (b - a) as f64;
            assert_eq!(column_mean(&data, 1, 0, a, b), naive);
        }
        assert!(column_mean(&data, 1, 0, 4, 4).is_nan());
        // A strided column: rows of 2, column 1.
        let rows: Vec<f64> = (0..20).flat_map(|i| [1e9, i as f64]).collect();
        assert_eq!(column_mean(&rows, 2, 1, 0, 10), 4.5);
        // The summation order of numpy's blocks: 1e16 + 1 + ... loses what a naive sum loses
        // differently. Eight accumulators: r0 = 1e16 + 1 (rounds away), the others keep theirs.
        let mut x = vec![1.0; 16];
        x[0] = 1e16;
        let pairwise = column_mean(&x, 1, 0, 0, 16) * 16.0;
        let naive: f64 = x.iter().sum();
        assert_eq!(pairwise, 1e16 + 14.0);
        assert_eq!(naive, 1e16);
    }

    #[test]
    fn the_range_of_a_column() {
        // Rows of 2: column 1 holds -2, 5, 3, -7, 1; samples a .. b - 1 only.
        let rows: Vec<f64> = [-2.0, 5.0, 3.0, -7.0, 1.0]
            .iter()
            .flat_map(|&x| [1e9, x])
            .collect();
        assert_eq!(column_range(&rows, 2, 1, 0, 5), 12.0);
        assert_eq!(column_range(&rows, 2, 1, 0, 3), 7.0);
        assert_eq!(column_range(&rows, 2, 1, 2, 3), 0.0);
        assert_eq!(column_range(&rows, 2, 0, 0, 5), 0.0);
    }

    fn fake(name: &str, model: &str, outputs: &[&str]) -> Member {
        let variables = outputs
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let v = ssp::Variable {
                    vr: i as u32,
                    causality: "output".into(),
                    ty: VarType::Real,
                    element: None,
                };
                (n.to_string(), v)
            })
            .collect();
        Member {
            name: name.into(),
            file: format!("{model}.fmu"),
            md: ssp::ModelDescription {
                fmi_version: Default::default(),
                guid: String::new(),
                model_identifier: model.into(),
                variables,
                feedthrough: Default::default(),
            },
        }
    }

    #[test]
    fn what_is_recorded() {
        let speed = Connection {
            start: "hull".into(),
            output: "hull_speed".into(),
            end: "fin".into(),
            input: "swim_speed".into(),
        };
        let members = vec![
            fake("hull", "Boat", &["hull_speed", "hull_drag", "heave"]),
            fake("servo", "Servo", &["theta_ref", "tau_A"]),
            fake("fin", "LaminatedFin", &FIN_RECORD),
        ];
        let r = records(&members, std::slice::from_ref(&speed)).unwrap();
        let names = |k: usize| r[k].1.iter().map(String::as_str).collect::<Vec<_>>();
        assert_eq!((r[0].0, r[1].0, r[2].0), (1, 2, 0));
        assert_eq!(names(0), ["theta_ref"]);
        assert_eq!(names(1), FIN_RECORD);
        // A designer's hull: its speed, then what it has of distance and hull_drag.
        assert_eq!(names(2), ["hull_speed", "hull_drag"]);
        // No connection to the fin's speed: the hull's swim_speed, which this one lacks.
        let e = records(&members, &[]).unwrap_err();
        assert!(
            e.message().starts_with(
                "no connection into fin.swim_speed, and the hull has no output 'swim_speed'"
            ),
            "{e:?}"
        );
        let ours = vec![
            fake("hull", "Hull", &["swim_speed", "distance"]),
            members[1].clone(),
            members[2].clone(),
        ];
        assert_eq!(
            records(&ours, &[]).unwrap()[2].1,
            ["swim_speed", "distance"]
        );
        // A fin without its works, or without its tail (the fin before the reactive force), is
        // refused by name.
        for (kept, missing) in [(6, "W_actuator"), (8, "x_tail")] {
            let old = fake("fin", "LaminatedFin", &FIN_RECORD[..kept]);
            let members = vec![members[0].clone(), members[1].clone(), old];
            assert_eq!(
                records(&members, std::slice::from_ref(&speed)).unwrap_err(),
                Failure::Refused(format!(
                    "component 'fin' (LaminatedFin) has no output '{missing}'"
                ))
            );
        }
    }

    #[test]
    fn an_fmi3_array_is_read_once_and_its_elements_picked() {
        let var = |vr, element| Variable {
            vr,
            causality: "output".into(),
            ty: VarType::Real,
            element,
        };
        let element = |index, len| Some(ssp::Element { index, len });
        // Scalars only (every FMI 2.0 read): the value references as they are, no picking.
        let (a, b) = (var(7, None), var(3, None));
        let r = Reads::new(&[&a, &b]);
        assert_eq!(
            (r.vrs.as_slice(), r.picks.is_none()),
            ([7, 3].as_slice(), true)
        );
        // x[3] of a 5-array at vr 10, a scalar, x[1]: the array once, the scalar after it.
        let (x3, x1) = (var(10, element(2, 5)), var(10, element(0, 5)));
        let r = Reads::new(&[&x3, &a, &x1]);
        assert_eq!(r.vrs, [10, 7]);
        assert_eq!(r.picks.as_deref(), Some([2, 5, 0].as_slice()));
        assert_eq!(r.buffer.len(), 6);
    }

    #[test]
    fn the_window_of_cosim() {
        assert_eq!(window(2.0, 2.0, 1e-3), Ok(2000));
        assert_eq!(window(3.0, 2.0, 1e-3), Ok(3000));
        // 1.2 s at 2 Hz: 2 whole cycles, 1 s.
        assert_eq!(window(1.2, 2.0, 1e-3), Ok(1000));
        assert_eq!(
            window(0.9, 2.0, 1e-3),
            Err(Failure::Refused(
                "t_end = 0.9 s holds 1 cycle(s) at 2.0 Hz; the figures need 2 or more".into()
            ))
        );
        assert!(matches!(
            window(2.0, f64::NAN, 1e-3),
            Err(Failure::Refused(_))
        ));
        // Round half to even, as Python: 2.5 -> 2.
        assert_eq!(index(2.5, "x"), Ok(2));
        assert_eq!(index(3.5, "x"), Ok(4));
        assert!(index(-1.0, "x").is_err());
    }
}
