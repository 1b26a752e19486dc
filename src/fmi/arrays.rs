//! The variable table seen as FMI 3.0 declares it ([`View`]): a run of scalars named
//! `x[1]`, `x[2]`, ... `x[n]` in consecutive value references is one array `x` of n elements
//! (`der(q[1])` ... becomes `der(q)`), every other scalar stays a scalar. FMI 3.0 adds two
//! variables the FMI 2.0 table has no row for: the independent variable `time`, and the event
//! indicators as one array (FMI 2.0 only counts them).
//!
//! Value references carry over: a scalar keeps its FMI 2.0 value reference, an array takes its
//! first element's, so a script that knows one version's numbers knows the other's. `time`
//! and the event indicators take [`TIME_VR`] and [`INDICATORS_VR`], above every table's.

use super::instance::{FmiError, FmiResult};
use super::variables::{Causality, Role, Table, Variable};
use std::collections::HashMap;

/// The value reference of `time` (causality independent).
pub const TIME_VR: u32 = 1 << 30;
/// The value reference of the event indicators' array.
pub const INDICATORS_VR: u32 = TIME_VR + 1;

/// What an FMI 3.0 variable holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Holds {
    /// Table rows, by their value references (one for a scalar).
    Rows(Vec<u32>),
    /// The independent variable.
    Time,
    /// The event indicators (their number).
    Indicators(usize),
}

/// One FMI 3.0 variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Var3 {
    /// FMI 3.0 value reference.
    pub vr: u32,
    /// Name (`x_joint`, `der(q)`, `theta`).
    pub name: String,
    /// Meaning: a scalar's own; an array's from its elements' (what they share, and the first
    /// and last of what differs).
    pub description: String,
    /// What it holds.
    pub holds: Holds,
    /// Declared with a `<Dimension>` (an array), even of one element.
    pub array: bool,
}

impl Var3 {
    /// The number of scalar values.
    pub fn len(&self) -> usize {
        match &self.holds {
            Holds::Rows(r) => r.len(),
            Holds::Time => 1,
            Holds::Indicators(n) => *n,
        }
    }

    /// Whether it holds no value (an event-indicator array of a model without any).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The first table row, if it holds rows: the source of its causality, type and unit.
    pub fn first<'t>(&self, table: &'t Table) -> Option<&'t Variable> {
        match &self.holds {
            Holds::Rows(r) => table.get(r[0]),
            _ => None,
        }
    }
}

/// A table as FMI 3.0 variables.
#[derive(Debug, Clone, PartialEq)]
pub struct View {
    /// The variables: `time` first, then the table's in its order, then the event indicators
    /// (if any).
    pub vars: Vec<Var3>,
    index: HashMap<u32, usize>,
    /// For each table row, the position in `vars` of the variable that holds it.
    owner: Vec<usize>,
}

/// `base[k]suffix` split into (`base`, k, `suffix`): `der(q[3])` is (`der(q`, 3, `)`).
fn element(name: &str) -> Option<(&str, usize, &str)> {
    let open = name.find('[')?;
    let close = open + name[open..].find(']')?;
    let k = name[open + 1..close].parse().ok()?;
    Some((&name[..open], k, &name[close + 1..]))
}

/// The description of an array from its elements': the common prefix and suffix (cut at a
/// word), with the first and last of what differs between them.
fn array_description(first: &str, last: &str, n: usize) -> String {
    if first == last {
        return first.to_string();
    }
    let a: Vec<char> = first.chars().collect();
    let b: Vec<char> = last.chars().collect();
    let mut p = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    while p > 0 && a[p - 1] != ' ' {
        p -= 1;
    }
    let max_s = a.len().min(b.len()) - p;
    let mut s = (0..max_s)
        .take_while(|&i| a[a.len() - 1 - i] == b[b.len() - 1 - i])
        .count();
    while s > 0 && !matches!(a[a.len() - s], ' ' | '(' | ')' | ',' | ';') {
        s -= 1;
    }
    let text = |v: &[char]| v.iter().collect::<String>();
    format!(
        "{}{} ... {} ({n} entries){}",
        text(&a[..p]),
        text(&a[p..a.len() - s]),
        text(&b[p..b.len() - s]),
        text(&a[a.len() - s..])
    )
}

impl View {
    /// The FMI 3.0 variables of a table.
    pub fn new(table: &Table) -> View {
        let mut vars = vec![Var3 {
            vr: TIME_VR,
            name: "time".into(),
            description: "Simulation time".into(),
            holds: Holds::Time,
            array: false,
        }];
        let mut owner = vec![0; table.vars.len()];
        let mut k = 0;
        while k < table.vars.len() {
            let v = &table.vars[k];
            let mut end = k + 1;
            if let Some((base, 1, suffix)) = element(&v.name) {
                while let Some(w) = table.vars.get(end) {
                    match element(&w.name) {
                        Some((b, i, s)) if b == base && s == suffix && i == end - k + 1 => end += 1,
                        _ => break,
                    }
                }
                let rows = &table.vars[k..end];
                let description = if matches!(v.role, Role::Derivative(_)) {
                    let inner = base.strip_prefix("der(").unwrap_or(base);
                    format!(
                        "Time derivative of {inner}{}",
                        suffix.strip_suffix(')').unwrap_or(suffix)
                    )
                } else {
                    array_description(
                        &v.description,
                        &rows[rows.len() - 1].description,
                        rows.len(),
                    )
                };
                vars.push(Var3 {
                    vr: v.vr,
                    name: format!("{base}{suffix}"),
                    description,
                    holds: Holds::Rows(rows.iter().map(|r| r.vr).collect()),
                    array: true,
                });
            } else {
                vars.push(Var3 {
                    vr: v.vr,
                    name: v.name.clone(),
                    description: v.description.clone(),
                    holds: Holds::Rows(vec![v.vr]),
                    array: false,
                });
            }
            owner[k..end].fill(vars.len() - 1);
            k = end;
        }
        if table.n_event_indicators() > 0 {
            vars.push(Var3 {
                vr: INDICATORS_VR,
                name: table.indicators.name.into(),
                description: table.indicators.description.into(),
                holds: Holds::Indicators(table.n_event_indicators()),
                array: true,
            });
        }
        let index = vars.iter().enumerate().map(|(i, v)| (v.vr, i)).collect();
        View { vars, index, owner }
    }

    /// The variable of an FMI 3.0 value reference.
    pub fn get(&self, vr: u32) -> FmiResult<&Var3> {
        self.index
            .get(&vr)
            .map(|&i| &self.vars[i])
            .ok_or_else(|| FmiError::error(format!("unknown value reference {vr}")))
    }

    /// The variable of a name.
    pub fn by_name(&self, name: &str) -> Option<&Var3> {
        self.vars.iter().find(|v| v.name == name)
    }

    /// The variable that holds table row `vr`.
    pub fn owner(&self, vr: u32) -> &Var3 {
        &self.vars[self.owner[vr as usize]]
    }

    /// The FMI 3.0 variables an unknown depends on (value references, ascending): its rows'
    /// dependencies, each replaced by the variable that holds it, and the knowns FMI 3.0 adds
    /// ([`View::fmi3_knowns`]). None: not a continuous-time unknown.
    pub fn dependencies(&self, table: &Table, v: &Var3) -> Option<Vec<u32>> {
        let Holds::Rows(rows) = &v.holds else {
            return None;
        };
        let mut out = Vec::new();
        for &r in rows {
            let row = &table.vars[r as usize];
            for d in table.dependencies(row)? {
                out.push(self.owner(d).vr);
            }
            out.extend(self.fmi3_knowns(table, row));
        }
        out.sort_unstable();
        out.dedup();
        Some(out)
    }

    /// The knowns FMI 3.0 counts besides FMI 2.0's states and inputs, that a row depends on:
    /// the parameters (all of them, conservatively: the table does not say which enter which
    /// unknown, and a listed known may have a zero partial derivative, an unlisted one may
    /// not), and `time` where the row says it enters explicitly. Nothing for an output that
    /// is a state (it depends on itself only).
    pub fn fmi3_knowns(&self, table: &Table, row: &Variable) -> Vec<u32> {
        let Some(deps) = &row.deps else {
            return Vec::new();
        };
        let mut out: Vec<u32> = table
            .vars
            .iter()
            .filter(|p| p.causality == Causality::Parameter)
            .map(|p| p.vr)
            .collect();
        if deps.time {
            out.push(TIME_VR);
        }
        out
    }

    /// The table rows of FMI 3.0 value references, in order, with the number of values each
    /// holds; refuses value references of no row (time, the event indicators).
    pub fn rows(&self, vrs: &[u32], what: &str) -> FmiResult<Vec<u32>> {
        let mut out = Vec::with_capacity(vrs.len());
        for &vr in vrs {
            match &self.get(vr)?.holds {
                Holds::Rows(r) => out.extend_from_slice(r),
                _ => {
                    return Err(FmiError::error(format!(
                        "{} (value reference {vr}) is not {what}",
                        self.get(vr)?.name
                    )))
                }
            }
        }
        Ok(out)
    }

    /// The dependencies of each element of the variable `vr` (fmi3GetVariableDependencies):
    /// (element index of the dependent, value reference of the independent, its element index),
    /// element indices 1-based in arrays and 0 for scalars, per row of the table (exact, not the
    /// union over the array of [`View::dependencies`]).
    pub fn element_dependencies(
        &self,
        table: &Table,
        vr: u32,
    ) -> FmiResult<Vec<(usize, u32, usize)>> {
        let v = self.get(vr)?;
        let Holds::Rows(rows) = &v.holds else {
            return Err(FmiError::error(format!(
                "{} (value reference {vr}) is neither an output nor a state derivative: it has no dependencies",
                v.name
            )));
        };
        let mut out = Vec::new();
        for (k, &r) in rows.iter().enumerate() {
            let Some(deps) = table.dependencies(&table.vars[r as usize]) else {
                return Err(FmiError::error(format!(
                    "{} (value reference {vr}) is neither an output nor a state derivative: it has no dependencies",
                    v.name
                )));
            };
            let dependent = if v.array { k + 1 } else { 0 };
            for d in deps {
                let o = self.owner(d);
                let element = match &o.holds {
                    Holds::Rows(r) if o.array => 1 + r.iter().position(|&x| x == d).unwrap_or(0),
                    _ => 0,
                };
                out.push((dependent, o.vr, element));
            }
            // Parameters and time are scalars.
            for known in self.fmi3_knowns(table, &table.vars[r as usize]) {
                out.push((dependent, known, 0));
            }
        }
        Ok(out)
    }

    /// Whether a variable is an output of the model.
    pub fn is_output(&self, table: &Table, v: &Var3) -> bool {
        v.first(table)
            .is_some_and(|f| f.causality == Causality::Output)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::models::{fin, hull};

    #[test]
    fn arrays_group_the_indexed_scalars_and_keep_their_value_references() {
        let table = &fin::refinement::table(1).unwrap().table;
        let view = View::new(table);
        let x = view.by_name("x_joint").unwrap();
        assert!(x.array);
        assert_eq!(x.len(), 41);
        assert!(!x.is_empty());
        let none = Var3 {
            holds: Holds::Indicators(0),
            ..x.clone()
        };
        assert!(none.is_empty());
        assert_eq!(none.len(), 0);
        assert_eq!(x.vr, table.by_name("x_joint[1]").unwrap().vr);
        let Holds::Rows(rows) = &x.holds else {
            panic!()
        };
        assert_eq!(rows[40], table.by_name("x_joint[41]").unwrap().vr);
        let dq = view.by_name("der(q)").unwrap();
        assert_eq!(dq.len(), 41);
        assert_eq!(dq.description, "Time derivative of q");
        let theta = view.by_name("theta").unwrap();
        assert!(!theta.array && theta.vr == table.by_name("theta").unwrap().vr);
        assert_eq!(view.by_name("contact_depth").unwrap().len(), 41);
        assert_eq!(view.vars[0].holds, Holds::Time);
        // Every row is held by exactly one variable, in the table's order.
        let held: Vec<u32> = view
            .vars
            .iter()
            .filter_map(|v| match &v.holds {
                Holds::Rows(r) => Some(r.clone()),
                _ => None,
            })
            .flatten()
            .collect();
        assert_eq!(held, (0..table.vars.len() as u32).collect::<Vec<_>>());
        // 288 scalars: 4 arrays of 41 and two of 41 derivatives' worth fold into 6 variables.
        assert_eq!(view.vars.len(), table.vars.len() - 5 * 40 + 2);
        let f = view.by_name("f_contact").unwrap();
        assert_eq!(
            f.description,
            "Magnitude of the contact force on film joint R1 ... L20 (41 entries)"
        );
        let q = view.by_name("q").unwrap();
        assert_eq!(
            q.description,
            "Relative angle of film joint R1 ... L20 (41 entries) (a state)"
        );
    }

    #[test]
    fn dependencies_are_those_of_the_rows_by_variable() {
        let table = &fin::refinement::table(1).unwrap().table;
        let view = View::new(table);
        let q = view.by_name("q").unwrap().vr;
        let tau = table.by_name("tau_A").unwrap().vr;
        let dq = view.by_name("der(q)").unwrap();
        let d = view.dependencies(table, dq).unwrap();
        assert!(d.contains(&q) && d.windows(2).all(|w| w[0] < w[1]));
        let theta = view.by_name("theta").unwrap();
        assert_eq!(view.dependencies(table, theta).unwrap(), vec![theta.vr]);
        let omega_dot = view.by_name("der(omega)").unwrap();
        let d = view.dependencies(table, omega_dot).unwrap();
        assert!(d.contains(&tau));
        // FMI 3.0's knowns: the parameters too (the fin's inertia), time only where it enters.
        let inertia = table.by_name("inertia_fin").unwrap().vr;
        assert!(d.contains(&inertia) && !d.contains(&TIME_VR));
        let servo = super::super::models::servo::resolved().table;
        let sv = View::new(servo);
        let tau_out = sv.by_name("tau_A").unwrap();
        let ds = sv.dependencies(servo, tau_out).unwrap();
        assert!(ds.contains(&TIME_VR) && ds.contains(&servo.by_name("K_P").unwrap().vr));
        assert_eq!(view.dependencies(table, &view.vars[0]), None);
        let hull = hull::resolved().table;
        let hv = View::new(hull);
        assert!(hv.by_name("event_indicator").is_none());
        assert_eq!(hv.vars.len(), hull.vars.len() + 1);
    }

    #[test]
    fn rows_expand_value_references_and_refuse_the_others() {
        let table = &fin::refinement::table(1).unwrap().table;
        let view = View::new(table);
        let x = view.by_name("y_joint").unwrap().vr;
        let theta = table.by_name("theta").unwrap().vr;
        let rows = view.rows(&[theta, x], "a table variable").unwrap();
        assert_eq!(rows.len(), 42);
        assert_eq!(rows[0], theta);
        assert_eq!(rows[1], x);
        let e = view.rows(&[TIME_VR], "settable").unwrap_err();
        assert_eq!(
            e.message,
            "time (value reference 1073741824) is not settable"
        );
        let e = view.rows(&[x + 1], "x").unwrap_err();
        assert_eq!(e.message, format!("unknown value reference {}", x + 1));
    }

    #[test]
    fn element_dependencies_are_the_rows_own() {
        let table = &fin::refinement::table(1).unwrap().table;
        let view = View::new(table);
        let theta = table.by_name("theta").unwrap().vr;
        assert_eq!(
            view.element_dependencies(table, theta).unwrap(),
            vec![(0, theta, 0)]
        );
        let dq = view.by_name("der(q)").unwrap();
        let q = view.by_name("q").unwrap().vr;
        let d = view.element_dependencies(table, dq.vr).unwrap();
        // Element 3 of der(q) depends on what der(q[3]) does, with q's elements by index.
        let row = table.by_name("der(q[3])").unwrap();
        let mut want: Vec<(usize, u32, usize)> = table
            .dependencies(row)
            .unwrap()
            .into_iter()
            .map(|r| {
                let o = view.owner(r);
                let e = if o.vr == q { (r - q) as usize + 1 } else { 0 };
                (3, o.vr, e)
            })
            .collect();
        let params = table
            .vars
            .iter()
            .filter(|v| v.causality == Causality::Parameter);
        want.extend(params.map(|p| (3, p.vr, 0)));
        let got: Vec<_> = d.iter().copied().filter(|x| x.0 == 3).collect();
        assert_eq!(got, want);
        assert!(got.iter().any(|&(_, v, e)| v == q && e == 41));
        let e = view.element_dependencies(table, q).unwrap_err();
        assert!(e.message.contains("no dependencies"), "{}", e.message);
        assert!(view.element_dependencies(table, TIME_VR).is_err());
    }

    #[test]
    fn descriptions_of_arrays() {
        assert_eq!(
            array_description("x of joint R1", "x of joint L20", 41),
            "x of joint R1 ... L20 (41 entries)"
        );
        assert_eq!(array_description("same", "same", 2), "same");
        // The shared prefix is cut back to a word: "Angle of R", not split inside "R1".
        assert_eq!(
            array_description("Angle of R1", "Angle of R2", 2),
            "Angle of R1 ... R2 (2 entries)"
        );
        // A suffix never reaches into the prefix.
        assert_eq!(
            array_description("a a", "a a a", 2),
            "a a ... a a (2 entries)"
        );
        assert_eq!(
            array_description("Angle of R1 (a state)", "Angle of L2 (a state)", 3),
            "Angle of R1 ... L2 (3 entries) (a state)"
        );
    }
}
