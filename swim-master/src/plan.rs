//! The order in which the master propagates the connections at every communication point,
//! by the rule of `plan()` in `lamfin_sweep/swim.py`: repeatedly the first connection, in the
//! file's order, whose output depends directly on no connected input that is still to be set
//! at this point. A cycle of such dependencies (an algebraic loop) is refused by name: this
//! master does not iterate.

use crate::ssp::{member, Connection, Member};
use std::collections::HashSet;

/// The connections in propagation order. The members must have passed
/// [`crate::ssp::check`] (every connection's output is an output of its FMU).
pub fn plan(connections: &[Connection], members: &[Member]) -> Result<Vec<Connection>, String> {
    let connected: HashSet<(&str, &str)> = connections
        .iter()
        .map(|c| (c.end.as_str(), c.input.as_str()))
        .collect();
    let mut needs = Vec::with_capacity(connections.len());
    for c in connections {
        let feedthrough = member(members, &c.start)
            .and_then(|m| m.md.feedthrough.get(&c.output))
            .ok_or_else(|| format!("connection {c}: {} has no output '{}'", c.start, c.output))?;
        let set: HashSet<(&str, &str)> = feedthrough
            .iter()
            .map(|i| (c.start.as_str(), i.as_str()))
            .filter(|key| connected.contains(key))
            .collect();
        needs.push(set);
    }
    let mut pending: Vec<usize> = (0..connections.len()).collect();
    let mut done: HashSet<(&str, &str)> = HashSet::new();
    let mut ordered = Vec::with_capacity(connections.len());
    while !pending.is_empty() {
        let Some(at) = pending
            .iter()
            .position(|&i| needs[i].iter().all(|key| done.contains(key)))
        else {
            let names: Vec<String> = pending
                .iter()
                .map(|&i| connections[i].to_string())
                .collect();
            return Err(format!(
                "algebraic loop: each of {} reads an output that depends on an input still to be set; this master does not iterate",
                names.join("; ")
            ));
        };
        let c = &connections[pending.remove(at)];
        done.insert((c.end.as_str(), c.input.as_str()));
        ordered.push(c.clone());
    }
    Ok(ordered)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ssp::{
        parse_model_description, parse_structure, ModelDescription, VarType, Variable,
    };
    use std::collections::HashMap;
    use std::io::Read;
    use std::path::PathBuf;

    /// The model description inside target/fmu/<model>.fmu, built by fmu-build.
    fn built(model: &str) -> ModelDescription {
        built_in("target/fmu", model)
    }

    /// The model description inside <folder>/<model>.fmu (target/fmu/fmi3: the FMI 3.0 FMU).
    fn built_in(folder: &str, model: &str) -> ModelDescription {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("..")
            .join(folder)
            .join(format!("{model}.fmu"));
        let file = std::fs::File::open(&path).unwrap_or_else(|e| {
            panic!(
                "{}: {e}; build the FMUs first (cargo run --release -p fmu-build)",
                path.display()
            )
        });
        let mut zip = zip::ZipArchive::new(file).expect("an FMU is a zip");
        let mut xml = String::new();
        zip.by_name("modelDescription.xml")
            .expect("modelDescription.xml")
            .read_to_string(&mut xml)
            .unwrap();
        parse_model_description(&xml, &format!("{model}.fmu")).unwrap()
    }

    #[test]
    fn the_swimming_robots_order() {
        let ssd = include_str!("../../examples/swim/SystemStructure.ssd");
        let ssv = include_str!("../../examples/swim/resources/swim.ssv");
        let structure = parse_structure(ssd, |_| Ok(ssv.to_string())).unwrap();
        let members: Vec<Member> = [
            ("servo", "Servo"),
            ("fin", "LaminatedFin"),
            ("hull", "Hull"),
        ]
        .iter()
        .map(|(name, model)| Member {
            name: name.to_string(),
            file: format!("{model}.fmu"),
            md: built(model),
        })
        .collect();
        crate::ssp::check(&structure, &members).unwrap();
        let order: Vec<String> = plan(&structure.connections, &members)
            .unwrap()
            .iter()
            .map(|c| c.to_string())
            .collect();
        assert_eq!(
            order,
            [
                "fin.theta -> servo.theta",
                "fin.omega -> servo.omega",
                "servo.tau_A -> fin.tau_A",
                "hull.swim_speed -> fin.swim_speed",
                "fin.thrust -> hull.thrust"
            ]
        );
        // The file's order reversed gives the same dependencies, so an order that respects them.
        let mut reversed = structure.connections.clone();
        reversed.reverse();
        let order: Vec<String> = plan(&reversed, &members)
            .unwrap()
            .iter()
            .map(|c| c.to_string())
            .collect();
        let at = |s: &str| order.iter().position(|o| o == s).unwrap();
        assert!(at("fin.theta -> servo.theta") < at("servo.tau_A -> fin.tau_A"));
        assert!(at("fin.omega -> servo.omega") < at("servo.tau_A -> fin.tau_A"));
        assert!(at("hull.swim_speed -> fin.swim_speed") < at("fin.thrust -> hull.thrust"));
        // The reactive part of the thrust depends on the fin's acceleration, so on its torque.
        assert!(at("servo.tau_A -> fin.tau_A") < at("fin.thrust -> hull.thrust"));
    }

    #[test]
    fn the_fmi3_fmus_declare_what_the_fmi2_ones_do() {
        // To the master, each FMI 3.0 FMU is its FMI 2.0 twin: the same inputs, outputs and
        // parameters (an array by its elements, x_joint[21] ...) with the same value references
        // (an element: its array's, and its place), types and direct feedthrough. Only `time`
        // and the locals (der(q)[i] for der(q[i]), the event indicators) differ.
        for model in ["Servo", "LaminatedFin", "Hull"] {
            let (two, three) = (built(model), built_in("target/fmu/fmi3", model));
            assert_eq!(three.fmi_version, crate::ssp::FmiVersion::Fmi3);
            assert_eq!(
                (&three.guid, &three.model_identifier),
                (&two.guid, &two.model_identifier)
            );
            let interface = |md: &ModelDescription| {
                let mut v: Vec<(String, Variable)> = md
                    .variables
                    .iter()
                    .filter(|(_, v)| {
                        ["input", "output", "parameter"].contains(&v.causality.as_str())
                    })
                    .map(|(n, v)| (n.clone(), v.clone()))
                    .collect();
                v.sort_by(|a, b| a.0.cmp(&b.0));
                v
            };
            let (a, b) = (interface(&two), interface(&three));
            assert_eq!(a.len(), b.len(), "{model}");
            for ((n2, v2), (n3, v3)) in a.iter().zip(&b) {
                assert_eq!(n2, n3, "{model}");
                let place = v3.element.map_or(0, |e| e.index as u32);
                assert_eq!(
                    (v2.vr, &v2.causality, v2.ty),
                    (v3.vr + place, &v3.causality, v3.ty),
                    "{model}.{n2}"
                );
            }
            assert_eq!(two.feedthrough, three.feedthrough, "{model}");
        }
        let x = &built_in("target/fmu/fmi3", "LaminatedFin").variables["x_joint[21]"];
        assert_eq!(x.element, Some(crate::ssp::Element { index: 20, len: 41 }));
    }

    /// A member whose outputs depend directly on the inputs listed.
    fn fake(name: &str, feedthrough: &[(&str, &[&str])]) -> Member {
        let mut variables = HashMap::new();
        for (i, (output, inputs)) in feedthrough.iter().enumerate() {
            variables.insert(
                output.to_string(),
                Variable {
                    vr: i as u32,
                    causality: "output".into(),
                    ty: VarType::Real,
                    element: None,
                },
            );
            for input in *inputs {
                variables.insert(
                    input.to_string(),
                    Variable {
                        vr: 100,
                        causality: "input".into(),
                        ty: VarType::Real,
                        element: None,
                    },
                );
            }
        }
        Member {
            name: name.into(),
            file: String::new(),
            md: ModelDescription {
                fmi_version: Default::default(),
                guid: String::new(),
                model_identifier: name.into(),
                variables,
                feedthrough: feedthrough
                    .iter()
                    .map(|(o, i)| (o.to_string(), i.iter().map(|s| s.to_string()).collect()))
                    .collect(),
            },
        }
    }

    fn conn(text: &str) -> Connection {
        let (from, to) = text.split_once(" -> ").unwrap();
        let (start, output) = from.split_once('.').unwrap();
        let (end, input) = to.split_once('.').unwrap();
        Connection {
            start: start.into(),
            output: output.into(),
            end: end.into(),
            input: input.into(),
        }
    }

    #[test]
    fn refuses_an_algebraic_loop_by_name() {
        // a.y depends on a.u, b.z on b.v: a.y -> b.v and b.z -> a.u is a loop; c.w is free.
        let members = vec![
            fake("a", &[("y", &["u"])]),
            fake("b", &[("z", &["v"])]),
            fake("c", &[("w", &[])]),
        ];
        let connections = vec![conn("a.y -> b.v"), conn("c.w -> a.x"), conn("b.z -> a.u")];
        let e = plan(&connections, &members).unwrap_err();
        assert_eq!(
            e,
            "algebraic loop: each of a.y -> b.v; b.z -> a.u reads an output that depends on an input still to be set; this master does not iterate"
        );
        // Without the loop's second half, the dependent connection waits for none.
        let order = plan(&connections[..2], &members).unwrap();
        assert_eq!(order, connections[..2]);
        // A feedthrough on an unconnected input does not hold a connection back.
        let members = vec![fake("a", &[("y", &["u"])]), fake("b", &[("z", &["q"])])];
        let connections = vec![conn("b.z -> a.u"), conn("a.y -> b.v")];
        assert_eq!(plan(&connections, &members).unwrap(), connections);
        // The first ready one in file order, repeatedly.
        let connections = vec![conn("a.y -> b.v"), conn("b.z -> a.u")];
        let members = vec![fake("a", &[("y", &["u"])]), fake("b", &[("z", &[])])];
        let order = plan(&connections, &members).unwrap();
        assert_eq!(order, [conn("b.z -> a.u"), conn("a.y -> b.v")]);
    }
}
