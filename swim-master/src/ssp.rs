//! What an `.ssp` says, read as `lamfin_sweep.swim` reads it: the components of its
//! `SystemStructure.ssd` (in element order) and their FMUs, the connections (in file order),
//! the parameter set it binds (`component.parameter` names; an `.ssv` file or inline values),
//! the horizon (`DefaultExperiment stopTime`) and the master's settings in the
//! `org.lamfin.swim.master` annotation; and of each FMU its `modelDescription.xml`: the
//! variables (value reference, causality, type), the Co-Simulation model identifier, the GUID
//! and the direct feedthrough that `ModelStructure/Outputs` declares. [`check`] refuses what
//! the Python master's `_check` refuses, with the same kind of message.

use roxmltree::{Document, Node};
use std::collections::HashMap;
use std::fmt;
use std::io::{Read, Seek};

/// The system structure file inside an `.ssp`.
pub const SSD: &str = "SystemStructure.ssd";
const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
const NS_MASTER: &str = "urn:lamfin:swim-master";

/// The components the figures need, by name in the `.ssd`, and the model each must be (the
/// hull may be of any model: a designer's own).
pub const ROLES: [(&str, Option<&str>); 3] = [
    ("servo", Some("Servo")),
    ("fin", Some("LaminatedFin")),
    ("hull", None),
];

/// A connection of the `.ssd`: `start.output -> end.input`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Connection {
    /// The component whose output is read.
    pub start: String,
    /// That output.
    pub output: String,
    /// The component whose input is set.
    pub end: String,
    /// That input.
    pub input: String,
}

impl fmt::Display for Connection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}.{} -> {}.{}",
            self.start, self.output, self.end, self.input
        )
    }
}

/// One value of the parameter set: `component.parameter = value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// The component.
    pub component: String,
    /// The parameter of its FMU.
    pub parameter: String,
    /// Its value.
    pub value: f64,
}

/// Sets `component.parameter` in `list`: in place if it is there (the place of its first
/// mention, as a Python dict keeps it), else at the end.
pub fn put(list: &mut Vec<Parameter>, component: &str, parameter: &str, value: f64) {
    match list
        .iter_mut()
        .find(|p| p.component == component && p.parameter == parameter)
    {
        Some(p) => p.value = value,
        None => list.push(Parameter {
            component: component.to_string(),
            parameter: parameter.to_string(),
            value,
        }),
    }
}

/// What the `.ssd` (and the parameter set it binds) says.
#[derive(Debug, Clone, PartialEq)]
pub struct Structure {
    /// (component name, source of its FMU inside the `.ssp`), in element order.
    pub components: Vec<(String, String)>,
    /// The connections, in the file's order.
    pub connections: Vec<Connection>,
    /// The parameter set, in the order of first mention.
    pub parameters: Vec<Parameter>,
    /// The horizon [s] (`DefaultExperiment stopTime`, default 60).
    pub stop_time: f64,
    /// The communication step [s] (annotation `stepSize`, default 1e-3).
    pub step: f64,
    /// The relative change of the cycle-mean speed below which the run is steady (annotation
    /// `steadyTolerance`, default 1e-3).
    pub steady_tolerance: f64,
    /// The hull parameter that is its mass, as the annotation's `hullMass` names it (None:
    /// not named; the master then takes the hull's `M`, if it has one).
    pub hull_mass: Option<String>,
}

fn parse_f64(text: &str, what: &str) -> Result<f64, String> {
    // Python's float(): surrounding whitespace allowed, "inf" and "nan" too.
    text.trim()
        .parse::<f64>()
        .map_err(|_| format!("{what}: {text:?} is not a number"))
}

fn child<'a, 'i>(node: Node<'a, 'i>, ns: &str, name: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| {
        c.is_element() && c.tag_name().namespace() == Some(ns) && c.tag_name().name() == name
    })
}

/// The first child element named `name`, in any namespace (a model description has none).
fn first<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

fn children<'a, 'i: 'a>(
    node: Node<'a, 'i>,
    ns: &'a str,
    name: &'a str,
) -> impl Iterator<Item = Node<'a, 'i>> + 'a {
    node.children()
        .filter(move |c| c.is_element() && c.tag_name().namespace() == Some(ns))
        .filter(move |c| c.tag_name().name() == name)
}

fn parse_xml<'i>(text: &'i str, where_: &str) -> Result<Document<'i>, String> {
    Document::parse(text).map_err(|e| format!("{where_}: not well-formed XML ({e})"))
}

fn parameter_set(
    root: Node,
    prefix: &str,
    where_: &str,
    values: &mut Vec<Parameter>,
) -> Result<(), String> {
    let Some(parameters) = child(root, NS_SSV, "Parameters") else {
        return Ok(());
    };
    for p in children(parameters, NS_SSV, "Parameter") {
        let name = format!("{prefix}{}", p.attribute("name").unwrap_or(""));
        let value = ["Real", "Integer"]
            .iter()
            .find_map(|kind| child(p, NS_SSV, kind).and_then(|e| e.attribute("value")));
        let refused = || {
            format!(
                "{where_}: parameter '{name}' is not a component.parameter with a Real or Integer value"
            )
        };
        let (Some((component, parameter)), Some(value)) = (name.split_once('.'), value) else {
            return Err(refused());
        };
        let value = parse_f64(value, &format!("{where_}: parameter '{name}'"))?;
        put(values, component, parameter, value);
    }
    Ok(())
}

/// The [`Structure`] of an `.ssd`'s text; `read` gives the text of another entry of the
/// `.ssp` (a bound `.ssv`).
pub fn parse_structure(
    ssd: &str,
    mut read: impl FnMut(&str) -> Result<String, String>,
) -> Result<Structure, String> {
    let doc = parse_xml(ssd, SSD)?;
    let root = doc.root_element();
    let system =
        child(root, NS_SSD, "System").ok_or_else(|| format!("{SSD}: no ssd:System element"))?;
    let mut components = Vec::new();
    if let Some(elements) = child(system, NS_SSD, "Elements") {
        for c in children(elements, NS_SSD, "Component") {
            let name = c.attribute("name").unwrap_or("");
            let source = c
                .attribute("source")
                .ok_or_else(|| format!("{SSD}: component '{name}' has no source"))?;
            if components.iter().any(|(n, _)| n == name) {
                return Err(format!("{SSD}: two components are named '{name}'"));
            }
            components.push((name.to_string(), source.to_string()));
        }
    }
    let mut connections = Vec::new();
    if let Some(list) = child(system, NS_SSD, "Connections") {
        for c in children(list, NS_SSD, "Connection") {
            let attr = |a| c.attribute(a).unwrap_or("").to_string();
            let conn = Connection {
                start: attr("startElement"),
                output: attr("startConnector"),
                end: attr("endElement"),
                input: attr("endConnector"),
            };
            // A LinearTransformation, a BooleanMappingTransformation, ...
            if c.children()
                .any(|e| e.is_element() && e.tag_name().namespace() == Some(NS_SSC))
            {
                return Err(format!(
                    "{SSD}: connection {conn}: transformations are not supported"
                ));
            }
            let known = |n: &str| components.iter().any(|(c, _)| c == n);
            if c.attribute("startElement").is_none()
                || c.attribute("endElement").is_none()
                || !known(&conn.start)
                || !known(&conn.end)
            {
                return Err(format!(
                    "{SSD}: connection {conn} joins an element that is not a component of the system"
                ));
            }
            connections.push(conn);
        }
    }
    let mut parameters = Vec::new();
    if let Some(bindings) = child(system, NS_SSD, "ParameterBindings") {
        for b in children(bindings, NS_SSD, "ParameterBinding") {
            let prefix = b.attribute("prefix").unwrap_or("");
            if let Some(source) = b.attribute("source") {
                let text = read(source)?;
                let ssv = parse_xml(&text, source)?;
                parameter_set(ssv.root_element(), prefix, source, &mut parameters)?;
            }
            if let Some(inline) = child(b, NS_SSD, "ParameterValues") {
                for set in children(inline, NS_SSV, "ParameterSet") {
                    parameter_set(set, prefix, SSD, &mut parameters)?;
                }
            }
        }
    }
    let mut structure = Structure {
        components,
        connections,
        parameters,
        stop_time: 60.0,
        step: 1e-3,
        steady_tolerance: 1e-3,
        hull_mass: None,
    };
    if let Some(experiment) = child(root, NS_SSD, "DefaultExperiment") {
        if let Some(t) = experiment.attribute("stopTime") {
            structure.stop_time = parse_f64(t, &format!("{SSD}: DefaultExperiment stopTime"))?;
        }
        let master = child(experiment, NS_SSD, "Annotations").and_then(|list| {
            children(list, NS_SSC, "Annotation").find_map(|a| child(a, NS_MASTER, "master"))
        });
        if let Some(m) = master {
            let number = |name: &str| {
                m.attribute(name)
                    .map(|v| parse_f64(v, &format!("{SSD}: master annotation {name}")))
                    .transpose()
            };
            if let Some(h) = number("stepSize")? {
                structure.step = h;
            }
            if let Some(tol) = number("steadyTolerance")? {
                structure.steady_tolerance = tol;
            }
            if let Some(mass) = m.attribute("hullMass") {
                structure.hull_mass = Some(mass.to_string());
            }
        }
    }
    Ok(structure)
}

/// The text of the entry `name` of a zip archive.
pub fn read_text<R: Read + Seek>(
    zip: &mut zip::ZipArchive<R>,
    name: &str,
) -> Result<String, String> {
    let mut text = String::new();
    zip.by_name(name)
        .map_err(|e| format!("{name}: {e}"))?
        .read_to_string(&mut text)
        .map_err(|e| format!("{name}: {e}"))?;
    Ok(text)
}

/// The bytes of the entry `name` of a zip archive.
pub fn read_bytes<R: Read + Seek>(
    zip: &mut zip::ZipArchive<R>,
    name: &str,
) -> Result<Vec<u8>, String> {
    let mut entry = zip.by_name(name).map_err(|e| format!("{name}: {e}"))?;
    let mut data = Vec::with_capacity(usize::try_from(entry.size()).unwrap_or(0));
    entry
        .read_to_end(&mut data)
        .map_err(|e| format!("{name}: {e}"))?;
    Ok(data)
}

/// The base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real, or FMI 3.0's Float64 (set and read with fmi3SetFloat64 / fmi3GetFloat64).
    Real,
    /// fmi2Integer, or FMI 3.0's Int32 (set with fmi3SetInt32).
    Integer,
    /// fmi2Boolean or fmi3Boolean.
    Boolean,
    /// fmi2String or fmi3String.
    String,
    /// An enumeration (set as fmi2Integer; in FMI 3.0 as fmi3Int64).
    Enumeration,
    /// An FMI 3.0 type this master neither sets nor reads (Float32, Int8, UInt64, Binary,
    /// Clock, ...), by its element name.
    Other(&'static str),
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
            VarType::Other(name) => name,
        })
    }
}

/// The FMI version of a model description, which says how the master loads and calls its FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FmiVersion {
    /// FMI 2.0: fmi2* functions, a `file:` URI for the resources, `binaries/linux64` ...
    #[default]
    Fmi2,
    /// FMI 3.0: fmi3* functions, a native resource path, `binaries/x86_64-linux` ...
    Fmi3,
}

impl fmt::Display for FmiVersion {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FmiVersion::Fmi2 => "FMI 2.0",
            FmiVersion::Fmi3 => "FMI 3.0",
        })
    }
}

/// Where an element of an FMI 3.0 array sits among the values of its array's value reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Element {
    /// Its place among the array's values, from 0 (row-major).
    pub index: usize,
    /// How many values the array holds.
    pub len: usize,
}

/// A scalar variable of a model description, or an element of an FMI 3.0 array, named as
/// FMI 2.0 names it (`x_joint[21]`, from 1; `a[2,3]` for more dimensions).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Variable {
    /// Its value reference (an array element's: the array's).
    pub vr: u32,
    /// Its causality (`parameter`, `input`, `output`, `local`, ...; `local` when undeclared).
    pub causality: String,
    /// Its base type.
    pub ty: VarType,
    /// For an element of an FMI 3.0 array: where among the array's values (None: a scalar).
    pub element: Option<Element>,
}

/// What the importer needs of a `modelDescription.xml` (FMI 2.0 or 3.0).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ModelDescription {
    /// Its FMI version (`fmiVersion`).
    pub fmi_version: FmiVersion,
    /// The GUID (FMI 2.0) or the instantiation token (FMI 3.0), passed to fmi2Instantiate or
    /// fmi3InstantiateCoSimulation.
    pub guid: String,
    /// The Co-Simulation model identifier: the name of the binary.
    pub model_identifier: String,
    /// The variables by name (an FMI 3.0 array by its elements' names).
    pub variables: HashMap<String, Variable>,
    /// For each output, the inputs it depends on directly: those its `ModelStructure/Outputs`
    /// entry (FMI 3.0: its `ModelStructure/Output`) lists, all inputs if it lists none (no
    /// `dependencies` attribute, or no entry). An element of an FMI 3.0 array has the array's.
    pub feedthrough: HashMap<String, Vec<String>>,
}

impl ModelDescription {
    /// The causality of the variable `name`, if the FMU has one of that name.
    pub fn causality(&self, name: &str) -> Option<&str> {
        self.variables.get(name).map(|v| v.causality.as_str())
    }

    /// Whether `name` is a variable of this causality.
    pub fn is(&self, name: &str, causality: &str) -> bool {
        self.causality(name) == Some(causality)
    }
}

/// The [`ModelDescription`] of a `modelDescription.xml` of FMI 2.0 or 3.0; `what` names the
/// FMU in messages (`Servo.fmu (component 'servo')`).
pub fn parse_model_description(xml: &str, what: &str) -> Result<ModelDescription, String> {
    let where_ = format!("{what}: modelDescription.xml");
    let doc = parse_xml(xml, &where_)?;
    let root = doc.root_element();
    if root.tag_name().name() != "fmiModelDescription" {
        return Err(format!("{where_}: no fmiModelDescription"));
    }
    let version = root.attribute("fmiVersion").unwrap_or("");
    // FMI 3.0's minor versions keep its interface (3.0.1, 3.0.2 still write "3.0").
    if version == "2.0" {
        fmi2(root, what, &where_)
    } else if version.split('.').next() == Some("3") {
        fmi3(root, what, &where_)
    } else {
        Err(format!(
            "{what}: an FMI {version} FMU; this master runs FMI 2.0 and FMI 3.0"
        ))
    }
}

/// The model identifier of the Co-Simulation interface.
fn co_simulation(root: Node, what: &str) -> Result<String, String> {
    Ok(first(root, "CoSimulation")
        .and_then(|cs| cs.attribute("modelIdentifier"))
        .ok_or_else(|| format!("{what} does not support Co-Simulation"))?
        .to_string())
}

/// An FMI 2.0 model description: `ScalarVariable`s, `ModelStructure/Outputs/Unknown` by index.
fn fmi2(root: Node, what: &str, where_: &str) -> Result<ModelDescription, String> {
    let plain = |n: Node, name: &str| n.is_element() && n.tag_name().name() == name;
    let guid = root
        .attribute("guid")
        .ok_or_else(|| format!("{where_}: no guid"))?
        .to_string();
    let model_identifier = co_simulation(root, what)?;
    let mut names = Vec::new();
    let mut variables = HashMap::new();
    if let Some(list) = first(root, "ModelVariables") {
        for v in list.children().filter(|c| plain(*c, "ScalarVariable")) {
            let name = v.attribute("name").unwrap_or("").to_string();
            let vr = v
                .attribute("valueReference")
                .and_then(|s| s.trim().parse::<u32>().ok())
                .ok_or_else(|| {
                    format!("{where_}: variable '{name}' has no valid valueReference")
                })?;
            let ty = v
                .children()
                .find(|c| c.is_element())
                .and_then(|t| match t.tag_name().name() {
                    "Real" => Some(VarType::Real),
                    "Integer" => Some(VarType::Integer),
                    "Boolean" => Some(VarType::Boolean),
                    "String" => Some(VarType::String),
                    "Enumeration" => Some(VarType::Enumeration),
                    _ => None,
                })
                .ok_or_else(|| format!("{where_}: variable '{name}' has no type"))?;
            let causality = v.attribute("causality").unwrap_or("local").to_string();
            names.push(name.clone());
            variables.insert(
                name,
                Variable {
                    vr,
                    causality,
                    ty,
                    element: None,
                },
            );
        }
    }
    let inputs: Vec<String> = names
        .iter()
        .filter(|n| variables[*n].causality == "input")
        .cloned()
        .collect();
    let mut feedthrough: HashMap<String, Vec<String>> = names
        .iter()
        .filter(|n| variables[*n].causality == "output")
        .map(|n| (n.clone(), inputs.clone()))
        .collect();
    let outputs = first(root, "ModelStructure").and_then(|s| first(s, "Outputs"));
    for u in outputs
        .into_iter()
        .flat_map(|o| o.children())
        .filter(|c| plain(*c, "Unknown"))
    {
        let variable = |index: &str| {
            index
                .parse::<usize>()
                .ok()
                .and_then(|i| i.checked_sub(1))
                .and_then(|i| names.get(i))
                .ok_or_else(|| format!("{where_}: ModelStructure names no variable {index}"))
        };
        let output = variable(u.attribute("index").unwrap_or(""))?;
        if let Some(deps) = u.attribute("dependencies") {
            let mut direct = Vec::new();
            for index in deps.split_whitespace() {
                let v = variable(index)?;
                if variables[v].causality == "input" {
                    direct.push(v.clone());
                }
            }
            feedthrough.insert(output.clone(), direct);
        }
    }
    Ok(ModelDescription {
        fmi_version: FmiVersion::Fmi2,
        guid,
        model_identifier,
        variables,
        feedthrough,
    })
}

/// The master's [`VarType`] of an FMI 3.0 variable element (`Float64`, `Enumeration`, ...).
fn fmi3_type(tag: &str) -> Option<VarType> {
    Some(match tag {
        "Float64" => VarType::Real,
        "Int32" => VarType::Integer,
        "Boolean" => VarType::Boolean,
        "String" => VarType::String,
        "Enumeration" => VarType::Enumeration,
        "Float32" => VarType::Other("Float32"),
        "Int8" => VarType::Other("Int8"),
        "UInt8" => VarType::Other("UInt8"),
        "Int16" => VarType::Other("Int16"),
        "UInt16" => VarType::Other("UInt16"),
        "UInt32" => VarType::Other("UInt32"),
        "Int64" => VarType::Other("Int64"),
        "UInt64" => VarType::Other("UInt64"),
        "Binary" => VarType::Other("Binary"),
        "Clock" => VarType::Other("Clock"),
        _ => return None,
    })
}

fn parse_vr(text: &str) -> Option<u32> {
    text.trim().parse::<u32>().ok()
}

/// An FMI 3.0 model description: typed variable elements (`Float64`, `Enumeration`, ...), each
/// with its `Alias`es, an array (`Dimension` children: a `start`, or the `valueReference` of a
/// structural parameter whose start gives it) as its elements, named `name[i]` from 1 (row-major,
/// `name[i,j]` with two dimensions); `ModelStructure/Output` by value reference.
fn fmi3(root: Node, what: &str, where_: &str) -> Result<ModelDescription, String> {
    let plain = |n: Node, name: &str| n.is_element() && n.tag_name().name() == name;
    let guid = root
        .attribute("instantiationToken")
        .ok_or_else(|| format!("{where_}: no instantiationToken"))?
        .to_string();
    let model_identifier = co_simulation(root, what)?;
    let list: Vec<Node> = first(root, "ModelVariables")
        .map(|l| l.children().filter(|c| c.is_element()).collect())
        .unwrap_or_default();
    // The start values by value reference: the sizes of dimensions given by a structural
    // parameter.
    let starts: HashMap<u32, &str> = list
        .iter()
        .filter_map(|v| {
            Some((
                parse_vr(v.attribute("valueReference")?)?,
                v.attribute("start")?,
            ))
        })
        .collect();
    let mut names = Vec::new();
    let mut variables = HashMap::new();
    let mut by_vr: HashMap<u32, Vec<usize>> = HashMap::new();
    for v in &list {
        let name = v.attribute("name").unwrap_or("").to_string();
        let tag = v.tag_name().name();
        let ty = fmi3_type(tag)
            .ok_or_else(|| format!("{where_}: variable '{name}' is of no FMI 3.0 type ({tag})"))?;
        let vr = v
            .attribute("valueReference")
            .and_then(parse_vr)
            .ok_or_else(|| format!("{where_}: variable '{name}' has no valid valueReference"))?;
        let causality = v.attribute("causality").unwrap_or("local").to_string();
        let mut dims = Vec::new();
        for d in v.children().filter(|c| plain(*c, "Dimension")) {
            let size = match (d.attribute("start"), d.attribute("valueReference")) {
                (Some(start), _) => Some(start),
                (None, Some(r)) => parse_vr(r).and_then(|r| starts.get(&r).copied()),
                (None, None) => None,
            }
            .and_then(|s| s.trim().parse::<usize>().ok())
            .ok_or_else(|| {
                format!("{where_}: variable '{name}' has a Dimension of no known size")
            })?;
            dims.push(size);
        }
        let len = dims
            .iter()
            .try_fold(1usize, |n, &d| n.checked_mul(d))
            .filter(|_| !dims.is_empty());
        let aliases = v
            .children()
            .filter(|c| plain(*c, "Alias"))
            .filter_map(|a| a.attribute("name"));
        for base in std::iter::once(name.as_str()).chain(aliases) {
            let entries: Vec<(String, Option<Element>)> = match len {
                None if !dims.is_empty() => {
                    return Err(format!("{where_}: variable '{name}' is too large an array"))
                }
                None => vec![(base.to_string(), None)],
                Some(len) => (0..len)
                    .map(|index| {
                        // The indices of element `index`, row-major, from 1.
                        let mut rest = index;
                        let mut at = vec![0; dims.len()];
                        for (k, d) in dims.iter().enumerate().rev() {
                            at[k] = rest % d + 1;
                            rest /= d;
                        }
                        let at: Vec<String> = at.iter().map(|i| i.to_string()).collect();
                        let element = Some(Element { index, len });
                        (format!("{base}[{}]", at.join(",")), element)
                    })
                    .collect(),
            };
            for (n, element) in entries {
                by_vr.entry(vr).or_default().push(names.len());
                names.push(n.clone());
                let causality = causality.clone();
                variables.insert(
                    n,
                    Variable {
                        vr,
                        causality,
                        ty,
                        element,
                    },
                );
            }
        }
    }
    let inputs: Vec<String> = names
        .iter()
        .filter(|n| variables[*n].causality == "input")
        .cloned()
        .collect();
    let mut feedthrough: HashMap<String, Vec<String>> = names
        .iter()
        .filter(|n| variables[*n].causality == "output")
        .map(|n| (n.clone(), inputs.clone()))
        .collect();
    let named = |vr: &str| {
        parse_vr(vr)
            .and_then(|r| by_vr.get(&r))
            .ok_or_else(|| format!("{where_}: ModelStructure names no variable {vr}"))
    };
    let structure = first(root, "ModelStructure");
    for u in structure
        .into_iter()
        .flat_map(|s| s.children())
        .filter(|c| plain(*c, "Output"))
    {
        let outputs = named(u.attribute("valueReference").unwrap_or(""))?;
        if let Some(deps) = u.attribute("dependencies") {
            let mut direct = Vec::new();
            for vr in deps.split_whitespace() {
                for &k in named(vr)? {
                    if variables[&names[k]].causality == "input" {
                        direct.push(names[k].clone());
                    }
                }
            }
            for &k in outputs {
                feedthrough.insert(names[k].clone(), direct.clone());
            }
        }
    }
    Ok(ModelDescription {
        fmi_version: FmiVersion::Fmi3,
        guid,
        model_identifier,
        variables,
        feedthrough,
    })
}

/// A component of the system: its name, the file name of its FMU and its model description.
#[derive(Debug, Clone)]
pub struct Member {
    /// The component's name in the `.ssd`.
    pub name: String,
    /// The FMU's file name (`Servo.fmu`).
    pub file: String,
    /// Its model description.
    pub md: ModelDescription,
}

/// The member named `name`.
pub fn member<'m>(members: &'m [Member], name: &str) -> Option<&'m Member> {
    members.iter().find(|m| m.name == name)
}

/// Refuses what the Python master refuses: a missing servo, fin or hull, a servo or fin of
/// another model, a connection between connectors that are not an output and an input of
/// their FMUs, and a parameter-set entry that is no parameter.
pub fn check(structure: &Structure, members: &[Member]) -> Result<(), String> {
    for (role, model) in ROLES {
        let Some(m) = member(members, role) else {
            let the = model.map_or_else(String::new, |model| format!(" (the {model} FMU)"));
            return Err(format!("{SSD} has no component '{role}'{the}"));
        };
        if let Some(model) = model {
            if m.md.model_identifier != model {
                return Err(format!(
                    "component '{role}' is {}, not {model}",
                    m.md.model_identifier
                ));
            }
        }
    }
    let is = |component: &str, name: &str, causality: &str| {
        member(members, component).is_some_and(|m| m.md.is(name, causality))
    };
    for c in &structure.connections {
        if !is(&c.start, &c.output, "output") {
            return Err(format!(
                "connection {c}: {} has no output '{}'",
                c.start, c.output
            ));
        }
        if !is(&c.end, &c.input, "input") {
            return Err(format!(
                "connection {c}: {} has no input '{}'",
                c.end, c.input
            ));
        }
    }
    for p in &structure.parameters {
        if !is(&p.component, &p.parameter, "parameter") {
            return Err(format!(
                "parameter set: {}.{} is not a parameter of the system",
                p.component, p.parameter
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE_SSD: &str = include_str!("../../examples/swim/SystemStructure.ssd");
    const EXAMPLE_SSV: &str = include_str!("../../examples/swim/resources/swim.ssv");

    fn example() -> Structure {
        parse_structure(EXAMPLE_SSD, |source| {
            assert_eq!(source, "resources/swim.ssv");
            Ok(EXAMPLE_SSV.to_string())
        })
        .unwrap()
    }

    #[test]
    fn reads_the_example_structure() {
        let s = example();
        let names: Vec<_> = s
            .components
            .iter()
            .map(|(n, s)| (n.as_str(), s.as_str()))
            .collect();
        assert_eq!(
            names,
            [
                ("servo", "resources/Servo.fmu"),
                ("fin", "resources/LaminatedFin.fmu"),
                ("hull", "resources/Hull.fmu")
            ]
        );
        let connections: Vec<_> = s.connections.iter().map(|c| c.to_string()).collect();
        assert_eq!(
            connections,
            [
                "fin.theta -> servo.theta",
                "fin.omega -> servo.omega",
                "servo.tau_A -> fin.tau_A",
                "hull.swim_speed -> fin.swim_speed",
                "fin.thrust -> hull.thrust"
            ]
        );
        assert_eq!(s.stop_time, 60.0);
        assert_eq!(s.step, 0.001);
        assert_eq!(s.steady_tolerance, 0.001);
        assert_eq!(s.hull_mass.as_deref(), Some("M"));
        assert_eq!(s.parameters.len(), 13);
        assert_eq!(
            s.parameters[0],
            Parameter {
                component: "fin".into(),
                parameter: "EI".into(),
                value: 3.0792881e-5
            }
        );
        let amplitude = s
            .parameters
            .iter()
            .find(|p| p.parameter == "amplitude")
            .unwrap();
        assert_eq!(amplitude.component, "servo");
        assert_eq!(amplitude.value, std::f64::consts::PI / 18.0);
        // The outer water's reactive force at the elongated-body theory's own added mass.
        let k_a = s.parameters.iter().find(|p| p.parameter == "k_A").unwrap();
        assert_eq!((k_a.component.as_str(), k_a.value), ("fin", 1.0));
    }

    fn ssd(body: &str, experiment: &str) -> String {
        format!(
            r#"<ssd:SystemStructureDescription xmlns:ssc="{NS_SSC}" xmlns:ssd="{NS_SSD}" xmlns:ssv="{NS_SSV}" version="1.0" name="x">
  <ssd:System name="x">{body}</ssd:System>{experiment}</ssd:SystemStructureDescription>"#
        )
    }

    const TWO: &str = r#"<ssd:Elements>
      <ssd:Component name="a" source="resources/A.fmu"/>
      <ssd:Component name="b" source="resources/B.fmu"/>
    </ssd:Elements>"#;

    #[test]
    fn defaults_inline_values_prefix_and_hull_mass() {
        let text = ssd(
            &format!(
                r#"{TWO}<ssd:ParameterBindings>
        <ssd:ParameterBinding prefix="a.">
          <ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
            <ssv:Parameter name="k"><ssv:Integer value="3"/></ssv:Parameter>
            <ssv:Parameter name="x"><ssv:Real value=" 2.5e-1 "/></ssv:Parameter>
            <ssv:Parameter name="k"><ssv:Real value="4"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues>
        </ssd:ParameterBinding></ssd:ParameterBindings>"#
            ),
            r#"<ssd:DefaultExperiment stopTime="12.5"><ssd:Annotations>
        <ssc:Annotation type="org.lamfin.swim.master">
        <master xmlns="urn:lamfin:swim-master" stepSize="0.002" hullMass="mass"/></ssc:Annotation>
        </ssd:Annotations></ssd:DefaultExperiment>"#,
        );
        let s = parse_structure(&text, |_| Err("no file".into())).unwrap();
        assert_eq!(s.stop_time, 12.5);
        assert_eq!(s.step, 0.002);
        assert_eq!(s.steady_tolerance, 1e-3);
        assert_eq!(s.hull_mass.as_deref(), Some("mass"));
        let p: Vec<_> = s
            .parameters
            .iter()
            .map(|p| (p.component.as_str(), p.parameter.as_str(), p.value))
            .collect();
        assert_eq!(p, [("a", "k", 4.0), ("a", "x", 0.25)]);
        let bare = parse_structure(&ssd(TWO, ""), |_| Err("no file".into())).unwrap();
        assert_eq!(
            (bare.stop_time, bare.step, bare.steady_tolerance),
            (60.0, 1e-3, 1e-3)
        );
        assert_eq!(bare.hull_mass, None);
        assert!(bare.connections.is_empty() && bare.parameters.is_empty());
    }

    #[test]
    fn refuses_transformations_strangers_and_bad_values() {
        let transformed = ssd(
            &format!(
                r#"{TWO}<ssd:Connections><ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u">
            <ssc:LinearTransformation factor="2"/></ssd:Connection></ssd:Connections>"#
            ),
            "",
        );
        let e = parse_structure(&transformed, |_| Err(String::new())).unwrap_err();
        assert_eq!(
            e,
            "SystemStructure.ssd: connection a.y -> b.u: transformations are not supported"
        );
        let stranger = ssd(
            &format!(
                r#"{TWO}<ssd:Connections><ssd:Connection startElement="a" startConnector="y" endElement="c" endConnector="u"/></ssd:Connections>"#
            ),
            "",
        );
        let e = parse_structure(&stranger, |_| Err(String::new())).unwrap_err();
        assert!(
            e.contains("a.y -> c.u joins an element that is not a component"),
            "{e}"
        );
        let undotted = ssd(
            &format!(
                r#"{TWO}<ssd:ParameterBindings><ssd:ParameterBinding source="p.ssv"/></ssd:ParameterBindings>"#
            ),
            "",
        );
        let ssv = format!(
            r#"<ssv:ParameterSet xmlns:ssv="{NS_SSV}" version="1.0" name="p"><ssv:Parameters>
            <ssv:Parameter name="k"><ssv:Real value="1"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"#
        );
        let e = parse_structure(&undotted, |_| Ok(ssv.clone())).unwrap_err();
        assert_eq!(
            e,
            "p.ssv: parameter 'k' is not a component.parameter with a Real or Integer value"
        );
        let e = parse_structure(&undotted, |name| Err(format!("{name}: not in the archive")))
            .unwrap_err();
        assert_eq!(e, "p.ssv: not in the archive");
        let e = parse_structure("<ssd:x", |_| Err(String::new())).unwrap_err();
        assert!(
            e.starts_with("SystemStructure.ssd: not well-formed XML"),
            "{e}"
        );
    }

    const MD: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">
  <CoSimulation modelIdentifier="Mid"/>
  <ModelVariables>
    <ScalarVariable name="p" valueReference="0" causality="parameter"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="1" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="v" valueReference="2" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="3" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="z" valueReference="4" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="w" valueReference="5" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="q" valueReference="6" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="n" valueReference="7" causality="parameter"><Enumeration declaredType="E" start="1"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="8"><Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs>
    <Unknown index="4" dependencies="2 9"/>
    <Unknown index="5" dependencies=""/>
    <Unknown index="6"/>
  </Outputs></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn reads_a_model_description() {
        let md = parse_model_description(MD, "M.fmu").unwrap();
        assert_eq!(md.guid, "{g}");
        assert_eq!(md.model_identifier, "Mid");
        assert_eq!(
            md.variables["n"],
            Variable {
                vr: 7,
                causality: "parameter".into(),
                ty: VarType::Enumeration,
                element: None
            }
        );
        assert_eq!(md.causality("s"), Some("local"));
        assert_eq!(md.variables["y"].vr, 3);
        // y: the listed inputs only (a local is no input); z: none; w and q: all inputs.
        assert_eq!(md.feedthrough["y"], ["u"]);
        assert!(md.feedthrough["z"].is_empty());
        assert_eq!(md.feedthrough["w"], ["u", "v"]);
        assert_eq!(md.feedthrough["q"], ["u", "v"]);
        assert_eq!(md.feedthrough.len(), 4);
    }

    /// MD in FMI 3.0: an alias, an input array, a two-dimensional output array sized by a
    /// structural parameter, an Int32 and a Float32.
    const MD3: &str = r#"<?xml version="1.0"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{t}">
  <CoSimulation modelIdentifier="Mid" hasEventMode="false"/>
  <ModelVariables>
    <Float64 name="time" valueReference="1000" causality="independent" variability="continuous"/>
    <Float64 name="p" valueReference="0" causality="parameter" start="1"/>
    <Float64 name="u" valueReference="1" causality="input" start="0"><Alias name="u_alias"/></Float64>
    <Float64 name="v" valueReference="2" causality="input" start="0 0"><Dimension start="2"/></Float64>
    <Float64 name="y" valueReference="3" causality="output"/>
    <Float64 name="z" valueReference="4" causality="output"><Dimension valueReference="9"/><Dimension start="2"/></Float64>
    <Float64 name="w" valueReference="5" causality="output"/>
    <Float64 name="q" valueReference="6" causality="output"/>
    <Enumeration name="n" valueReference="7" declaredType="E" causality="parameter" start="1"/>
    <Int32 name="i" valueReference="8" causality="parameter" start="2"/>
    <UInt64 name="N" valueReference="9" causality="structuralParameter" variability="fixed" start="3"/>
    <Float32 name="s" valueReference="10"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="1 10"/>
    <Output valueReference="4" dependencies="2 3"/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6"/>
    <InitialUnknown valueReference="3"/>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn reads_an_fmi3_model_description() {
        let md = parse_model_description(MD3, "M.fmu").unwrap();
        assert_eq!(md.fmi_version, FmiVersion::Fmi3);
        assert_eq!(md.guid, "{t}");
        assert_eq!(md.model_identifier, "Mid");
        let var = |vr, causality: &str, ty, element| Variable {
            vr,
            causality: causality.into(),
            ty,
            element,
        };
        assert_eq!(md.variables["p"], var(0, "parameter", VarType::Real, None));
        assert_eq!(
            md.variables["u_alias"],
            var(1, "input", VarType::Real, None)
        );
        assert_eq!(
            md.variables["n"],
            var(7, "parameter", VarType::Enumeration, None)
        );
        assert_eq!(
            md.variables["i"],
            var(8, "parameter", VarType::Integer, None)
        );
        assert_eq!(
            md.variables["s"],
            var(10, "local", VarType::Other("Float32"), None)
        );
        assert_eq!(md.variables["s"].ty.to_string(), "Float32");
        // Arrays by their elements, from 1, row-major: z is 3 x 2 (N = 3).
        let element = |index, len| Some(Element { index, len });
        assert!(!md.variables.contains_key("v") && !md.variables.contains_key("z"));
        assert_eq!(
            md.variables["v[2]"],
            var(2, "input", VarType::Real, element(1, 2))
        );
        assert_eq!(
            md.variables["z[1,1]"],
            var(4, "output", VarType::Real, element(0, 6))
        );
        assert_eq!(
            md.variables["z[2,1]"],
            var(4, "output", VarType::Real, element(2, 6))
        );
        assert_eq!(
            md.variables["z[3,2]"],
            var(4, "output", VarType::Real, element(5, 6))
        );
        assert_eq!(md.variables.len(), 1 + 1 + 2 + 2 + 1 + 6 + 2 + 4);
        // y: the inputs among its dependencies (u and its alias; the local s is none); each
        // element of z the array's: both elements of v (y, an output, is no input); w none;
        // q all inputs.
        assert_eq!(md.feedthrough["y"], ["u", "u_alias"]);
        assert_eq!(md.feedthrough["z[2,2]"], ["v[1]", "v[2]"]);
        assert!(md.feedthrough["w"].is_empty());
        assert_eq!(md.feedthrough["q"], ["u", "u_alias", "v[1]", "v[2]"]);
        assert_eq!(md.feedthrough.len(), 3 + 6);
    }

    #[test]
    fn refuses_model_descriptions_it_cannot_run() {
        let me_only = MD.replace(
            "<CoSimulation modelIdentifier=\"Mid\"/>",
            "<ModelExchange modelIdentifier=\"Mid\"/>",
        );
        assert_eq!(
            parse_model_description(&me_only, "M.fmu (component 'm')").unwrap_err(),
            "M.fmu (component 'm') does not support Co-Simulation"
        );
        let v1 = MD.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"");
        assert_eq!(
            parse_model_description(&v1, "M.fmu").unwrap_err(),
            "M.fmu: an FMI 1.0 FMU; this master runs FMI 2.0 and FMI 3.0"
        );
        // FMI 3.0 by its version, read as FMI 3.0: an FMI 2.0 text under it has no token.
        let v3 = MD.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"");
        assert_eq!(
            parse_model_description(&v3, "M.fmu").unwrap_err(),
            "M.fmu: modelDescription.xml: no instantiationToken"
        );
        let me_only3 = MD3.replace(
            "<CoSimulation modelIdentifier=\"Mid\" hasEventMode=\"false\"/>",
            "<ModelExchange modelIdentifier=\"Mid\"/>",
        );
        assert_eq!(
            parse_model_description(&me_only3, "M.fmu").unwrap_err(),
            "M.fmu does not support Co-Simulation"
        );
        let bad_vr = MD3.replace("dependencies=\"1 10\"", "dependencies=\"1 99\"");
        assert_eq!(
            parse_model_description(&bad_vr, "M.fmu").unwrap_err(),
            "M.fmu: modelDescription.xml: ModelStructure names no variable 99"
        );
        let no_size = MD3.replace("<Dimension valueReference=\"9\"/>", "<Dimension/>");
        assert_eq!(
            parse_model_description(&no_size, "M.fmu").unwrap_err(),
            "M.fmu: modelDescription.xml: variable 'z' has a Dimension of no known size"
        );
        let bad_index = MD.replace("dependencies=\"2 9\"", "dependencies=\"2 99\"");
        assert!(parse_model_description(&bad_index, "M.fmu")
            .unwrap_err()
            .contains("names no variable 99"));
    }

    fn fake(name: &str, model: &str, vars: &[(&str, &str)]) -> Member {
        Member {
            name: name.into(),
            file: format!("{model}.fmu"),
            md: ModelDescription {
                fmi_version: Default::default(),
                guid: String::new(),
                model_identifier: model.into(),
                variables: vars
                    .iter()
                    .enumerate()
                    .map(|(i, (n, c))| {
                        (
                            n.to_string(),
                            Variable {
                                vr: i as u32,
                                causality: c.to_string(),
                                ty: VarType::Real,
                                element: None,
                            },
                        )
                    })
                    .collect(),
                feedthrough: HashMap::new(),
            },
        }
    }

    #[test]
    fn check_refuses_by_name() {
        let members = vec![
            fake(
                "servo",
                "Servo",
                &[
                    ("theta", "input"),
                    ("tau_A", "output"),
                    ("K_P", "parameter"),
                ],
            ),
            fake(
                "fin",
                "LaminatedFin",
                &[("tau_A", "input"), ("theta", "output")],
            ),
            fake("hull", "MyBoat", &[("speed", "output")]),
        ];
        let mut s = parse_structure(&ssd(TWO, ""), |_| Err(String::new())).unwrap();
        assert_eq!(check(&s, &members), Ok(()));
        let conn = |a: &str, y: &str, b: &str, u: &str| Connection {
            start: a.into(),
            output: y.into(),
            end: b.into(),
            input: u.into(),
        };
        s.connections = vec![
            conn("fin", "theta", "servo", "theta"),
            conn("hull", "swim_speed", "fin", "swim_speed"),
        ];
        assert_eq!(
            check(&s, &members).unwrap_err(),
            "connection hull.swim_speed -> fin.swim_speed: hull has no output 'swim_speed'"
        );
        s.connections = vec![conn("servo", "tau_A", "fin", "theta")];
        assert_eq!(
            check(&s, &members).unwrap_err(),
            "connection servo.tau_A -> fin.theta: fin has no input 'theta'"
        );
        s.connections.clear();
        put(&mut s.parameters, "servo", "theta", 1.0);
        assert_eq!(
            check(&s, &members).unwrap_err(),
            "parameter set: servo.theta is not a parameter of the system"
        );
        s.parameters.clear();
        assert_eq!(
            check(&s, &members[..2]).unwrap_err(),
            "SystemStructure.ssd has no component 'hull'"
        );
        assert_eq!(
            check(&s, &members[1..]).unwrap_err(),
            "SystemStructure.ssd has no component 'servo' (the Servo FMU)"
        );
        let wrong = vec![
            members[0].clone(),
            fake("fin", "Hull", &[]),
            members[2].clone(),
        ];
        assert_eq!(
            check(&s, &wrong).unwrap_err(),
            "component 'fin' is Hull, not LaminatedFin"
        );
    }
}
