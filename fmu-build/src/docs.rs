//! documentation/index.html, generated from the variable table (one page per refinement m),
//! for the FMI 2.0 FMUs ([`index_html`], [`small_index_html`]) and the FMI 3.0 ones
//! ([`index_html_fmi3`], [`small_index_html_fmi3`]). Both versions' pages are rendered from
//! one text, with the names of the version's functions and flags substituted ([`Fmi`]); the
//! FMI 3.0 pages add a section on what that version changes and list the variables as FMI 3.0
//! declares them (arrays, `time`, the event indicators: [`View`]).
//!
//! The page's fmpy example is run by tests/python/test_fmu_docs.py as the page shows it: the
//! code block `#fmpy-example` must print exactly the text of `#fmpy-example-output`, which is
//! computed here by the physics library the way the FMU runs it (Co-Simulation at the default
//! parameters: RK-Gill, steps of dt_internal = 1 ms, landing on each 1 ms communication point).
//! The example is the same in both versions (it opens the FMU by its file name, which is the
//! same), and so is what it prints.

use lamfin::fmi::arrays::{Holds, Var3, View, INDICATORS_VR, TIME_VR};
use lamfin::fmi2::model_description::DISPLAY_UNITS;
use lamfin::fmi2::models::fin::refinement::RESOURCE_FILE;
use lamfin::fmi2::models::fin::{FinTable, MODEL_IDENTIFIER};
use lamfin::fmi2::variables::{Causality, Initial, Table, Type, Variability, Variable};
use lamfin::integrate::Simulator;
use lamfin::model::Params;
use lamfin::text::significant;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The example's constant torque tau_A [N m] and its stop time [s].
const EXAMPLE_TORQUE: f64 = 0.02;
const EXAMPLE_STOP: f64 = 0.2;

/// The words of one FMI version that the pages use: the names its standard gives the functions,
/// statuses, flags and arguments they speak of. The pages' prose is written once, with these
/// substituted, so that the two versions' pages cannot drift apart.
#[derive(Debug, Clone, Copy)]
struct Fmi {
    /// `2.0` or `3.0`.
    version: &'static str,
    /// Whether the version declares arrays, `time` and the event indicators as variables (FMI
    /// 3.0): the page then lists the variables of the [`View`] and says what the version changes.
    arrays: bool,
    /// What the page's `<title>` adds to the model's name.
    title_suffix: &'static str,
    /// The error status.
    error: &'static str,
    /// The discard status.
    discard: &'static str,
    /// The setters' common prefix ("the `fmi2Set` call": the setter of the variable's type).
    set: &'static str,
    /// The function that leaves Initialization Mode.
    exit_init: &'static str,
    /// The Co-Simulation step.
    do_step: &'static str,
    /// The reset.
    reset: &'static str,
    /// The function that restores an FMU state.
    set_state: &'static str,
    /// The function that frees an instance.
    free_instance: &'static str,
    /// The function that returns the state derivatives.
    derivatives: &'static str,
    /// The function an importer calls after each accepted integrator step.
    completed_step: &'static str,
    /// The modelDescription.xml flag that says the importer must call it.
    completed_flag: &'static str,
    /// The function of the event iteration.
    discrete_states: &'static str,
    /// The instantiation function(s).
    instantiate: &'static str,
    /// What the importer passes to name the FMU at instantiation.
    token: &'static str,
    /// The arguments of the instantiation refused besides the token (and the resources).
    bad_location: &'static str,
    /// Instantiations refused besides those (starting with `; `), if any.
    instantiate_refused_too: &'static str,
    /// The importer passing no resource location.
    no_location: &'static str,
    /// Get and set calls refused besides FMI 2.0's (starting with `; `), if any.
    set_refused_too: &'static str,
}

/// FMI 2.0's words.
const FMI2: Fmi = Fmi {
    version: "2.0",
    arrays: false,
    title_suffix: "",
    error: "fmi2Error",
    discard: "fmi2Discard",
    set: "fmi2Set",
    exit_init: "fmi2ExitInitializationMode",
    do_step: "fmi2DoStep",
    reset: "fmi2Reset",
    set_state: "fmi2SetFMUstate",
    free_instance: "fmi2FreeInstance",
    derivatives: "fmi2GetDerivatives",
    completed_step: "fmi2CompletedIntegratorStep",
    completed_flag: "completedIntegratorStepNotNeeded = false",
    discrete_states: "fmi2NewDiscreteStates",
    instantiate: "fmi2Instantiate",
    token: "GUID",
    bad_location: "an unknown fmuType, no logger, a resource location\nthat is not a file URI",
    instantiate_refused_too: "",
    no_location: "no resource location",
    set_refused_too: "",
};

/// FMI 3.0's words.
const FMI3: Fmi = Fmi {
    version: "3.0",
    arrays: true,
    title_suffix: " (FMI 3.0)",
    error: "fmi3Error",
    discard: "fmi3Discard",
    set: "fmi3Set",
    exit_init: "fmi3ExitInitializationMode",
    do_step: "fmi3DoStep",
    reset: "fmi3Reset",
    set_state: "fmi3SetFMUState",
    free_instance: "fmi3FreeInstance",
    derivatives: "fmi3GetContinuousStateDerivatives",
    completed_step: "fmi3CompletedIntegratorStep",
    completed_flag: "needsCompletedIntegratorStep = true",
    discrete_states: "fmi3UpdateDiscreteStates",
    instantiate: "fmi3InstantiateModelExchange or fmi3InstantiateCoSimulation",
    token: "instantiation token",
    bad_location: "an empty resourcePath",
    instantiate_refused_too:
        "; fmi3InstantiateCoSimulation with eventModeUsed = true (the FMU has no \
        Event Mode in Co-Simulation) or with required intermediate variables; \
        fmi3InstantiateScheduledExecution",
    no_location: "no resourcePath (NULL)",
    set_refused_too: "; setting <code>time</code> or the event indicators; an nValues that is not \
        the number of values the value references hold",
};

/// The .fmu name fmu-build gives refinement m by default (the example opens it by that name;
/// the FMI 3.0 FMU has the same name, in `fmi3/`).
fn fmu_file_name(m: usize) -> String {
    if m == 1 {
        format!("{MODEL_IDENTIFIER}.fmu")
    } else {
        format!("{MODEL_IDENTIFIER}_m{m}.fmu")
    }
}

/// What the example prints: theta at the stop time, run by the physics library.
fn example_output(m: usize) -> Result<String, String> {
    let mut sim = Simulator::new(Params::default(), m).map_err(|e| e.to_string())?;
    sim.set_input(EXAMPLE_TORQUE);
    let steps = (EXAMPLE_STOP / 1e-3).round() as usize;
    for _ in 0..steps {
        sim.advance(1e-3)
            .map_err(|e| format!("documentation example: {e}"))?;
    }
    Ok(example_line(EXAMPLE_STOP, sim.state()[0]))
}

/// The example's print statement, in Rust (the Python is `f"theta({t:.1f} s) = {v:.4f} rad"`).
fn example_line(t: f64, theta: f64) -> String {
    format!("theta({t:.1} s) = {theta:.4} rad")
}

/// The start value as the variable's type shows it: a Real to 10 significant digits (the
/// modelDescription has it exactly), followed by its value in its display unit where it has
/// one, `3.0792881e-6 (3.14 gf.cm2)`; an Enumeration as its item's name with its value,
/// `rk_gill (1)`. (The table has no Integer, Boolean or String variables; a new type must say
/// here how it is printed.)
fn start_text(t: &Table, v: &Variable) -> String {
    match (v.start, v.ty) {
        (Some(s), Type::Real) => match v.display_unit.and_then(|d| display_value(d, s)) {
            Some(shown) => format!("{} ({shown})", significant(s, 10)),
            None => significant(s, 10),
        },
        (Some(s), Type::Enumeration(e)) => {
            let items = t.enumerations[e].items;
            let k = s as i64;
            match usize::try_from(k - 1).ok().and_then(|i| items.get(i)) {
                Some((name, _)) => format!("{name} ({k})"),
                None => k.to_string(),
            }
        }
        (None, _) if v.initial == Some(Initial::Calculated) => "calculated".into(),
        (None, _) => String::new(),
    }
}

/// `v` (in SI) in the display unit `name`, to 7 significant digits, with the unit.
fn display_value(name: &str, v: f64) -> Option<String> {
    let (_, _, factor) = DISPLAY_UNITS.iter().find(|(_, d, _)| *d == name)?;
    Some(format!("{} {name}", significant(factor * v, 7)))
}

/// Which rows come first: what a user connects and reads (inputs, then the scalar outputs),
/// then the parameters, then the per-joint arrays, then the states and derivatives.
fn rank_of(causality: Causality, array: bool) -> u8 {
    match (causality, array) {
        (Causality::Input, _) => 0,
        (Causality::Output, false) => 1,
        (Causality::Parameter, _) => 2,
        (Causality::Output, true) => 3,
        (Causality::Local, _) => 4,
    }
}

/// [`rank_of`] a row of the FMI 2.0 table (an element of an array is indexed).
fn rank(v: &Variable) -> u8 {
    rank_of(v.causality, v.name.contains('['))
}

/// [`rank_of`] an FMI 3.0 variable: the event indicators with the locals, `time` last.
fn rank_fmi3(t: &Table, v: &Var3) -> u8 {
    match (&v.holds, v.first(t)) {
        (Holds::Rows(_), Some(f)) => rank_of(f.causality, v.array),
        (Holds::Indicators(_), _) => 4,
        _ => 5,
    }
}

/// The name `base[k]rest` as (base, k, rest), if it has an index.
fn indexed(name: &str) -> Option<(&str, usize, &str)> {
    let open = name.find('[')?;
    let close = open + name[open..].find(']')?;
    let k = name[open + 1..close].parse().ok()?;
    Some((&name[..open], k, &name[close + 1..]))
}

/// The table's word for a causality.
fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

/// The table's word for a variability.
fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Continuous => "continuous",
    }
}

/// The unit cell of a row: the unit, and its display unit if any.
fn unit_text(v: &Variable) -> String {
    match (v.unit, v.display_unit) {
        ("", _) => String::new(),
        (u, Some(d)) => format!("{u} (display {d})"),
        (u, None) => u.to_string(),
    }
}

/// The rows of the variable table of an FMI 2.0 page, in the order of [`rank`] (value
/// references in the first column): value reference, name, causality, variability, unit,
/// start, range and description. The elements of an array (`f_contact[1]` to
/// `f_contact[41]`) share one row.
fn variable_rows(t: &Table) -> String {
    let mut order: Vec<&Variable> = t.vars.iter().collect();
    order.sort_by_key(|v| (rank(v), v.vr));
    let mut rows = String::new();
    let mut k = 0;
    while k < order.len() {
        let v = order[k];
        // The run of elements of the same array that follow (consecutive indices).
        let mut end = k + 1;
        if let Some((base, first, rest)) = indexed(&v.name) {
            while end < order.len()
                && indexed(&order[end].name) == Some((base, first + end - k, rest))
                && order[end].vr == v.vr + (end - k) as u32
            {
                end += 1;
            }
        }
        let last = order[end - 1];
        let (vr, name, description) = if end - k > 1 {
            let (base, first, rest) = indexed(&v.name).unwrap_or_default();
            (
                format!("{}..{}", v.vr, last.vr),
                format!("{base}[{first}..{}]{rest}", first + end - k - 1),
                format!("{} … {}", v.description, last.description),
            )
        } else {
            (v.vr.to_string(), v.name.clone(), v.description.clone())
        };
        let range = v.range.map(|r| r.interval()).unwrap_or_default();
        rows += &format!(
            "<tr><td>{vr}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&name),
            causality_name(v.causality),
            variability_name(v.variability),
            esc(&unit_text(v)),
            esc(&start_text(t, v)),
            esc(&range),
            esc(&description)
        );
        k = end;
    }
    rows
}

/// The start cell of an FMI 3.0 variable of table rows: that of its rows if they share it,
/// else the first's and the last's.
fn rows_start_text(t: &Table, rows: &[u32]) -> String {
    let texts: Vec<String> = rows
        .iter()
        .filter_map(|&r| t.get(r))
        .map(|v| start_text(t, v))
        .collect();
    match (texts.first(), texts.last()) {
        (Some(a), _) if texts.iter().all(|s| s == a) => a.clone(),
        (Some(a), Some(b)) => format!("{a} … {b}"),
        _ => String::new(),
    }
}

/// The rows of the variable table of an FMI 3.0 page: the variables of the [`View`] (one row
/// an array), in the order of [`rank_fmi3`], value references in the first column: value
/// reference, name, size (an array's number of entries, its `<Dimension>`; empty for a
/// scalar), causality, variability, unit, start, range and description.
fn variable_rows_fmi3(t: &Table, view: &View) -> String {
    let mut order: Vec<&Var3> = view.vars.iter().collect();
    order.sort_by_key(|v| (rank_fmi3(t, v), v.vr));
    let mut rows = String::new();
    for v in order {
        let (causality, variability, unit, start, range) = match (&v.holds, v.first(t)) {
            (Holds::Rows(r), Some(f)) => (
                causality_name(f.causality),
                variability_name(f.variability),
                unit_text(f),
                rows_start_text(t, r),
                f.range.map(|r| r.interval()).unwrap_or_default(),
            ),
            (Holds::Time, _) => (
                "independent",
                "continuous",
                "s".to_string(),
                String::new(),
                String::new(),
            ),
            (Holds::Indicators(_), _) => (
                "local",
                "continuous",
                t.indicators.unit.to_string(),
                "calculated".to_string(),
                String::new(),
            ),
            (Holds::Rows(_), None) => continue,
        };
        let size = if v.array {
            v.len().to_string()
        } else {
            String::new()
        };
        rows += &format!(
            "<tr><td>{}</td><td><code>{}</code></td><td>{size}</td><td>{causality}</td><td>{variability}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            v.vr,
            esc(&v.name),
            esc(&unit),
            esc(&start),
            esc(&range),
            esc(&v.description)
        );
    }
    rows
}

/// What a range cell means, the same in both versions' tables.
const RANGE_NOTE: &str = "range: the values a parameter
accepts (its <code>min</code> and <code>max</code>; a round bracket excludes the end, which the
FMU then refuses); a value outside is refused with the reason.";

/// The variables section of a page: its introduction and its table, in the version's terms.
fn variables_html(t: &Table, fmi: &Fmi) -> String {
    if fmi.arrays {
        format!(
            r#"<p>Inputs and scalar outputs first, then the parameters, then the arrays (one row each), the
states, their derivatives and the event indicators, and last the independent variable
<code>time</code>. vr: the value reference (an array's is that of its first entry, as in the
FMI 2.0 FMU). size: the number of entries of an array (its <code>&lt;Dimension&gt;</code>),
empty for a scalar. {RANGE_NOTE}</p>
<table>
<tr><th>vr</th><th>name</th><th>size</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>
{rows}</table>
"#,
            rows = variable_rows_fmi3(t, &View::new(t)),
        )
    } else {
        format!(
            r#"<p>Inputs and outputs first, then the parameters, then the per-joint arrays (one row each),
the states and their derivatives. vr: the value reference. {RANGE_NOTE}</p>
<table>
<tr><th>vr</th><th>name</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>
{rows}</table>
"#,
            rows = variable_rows(t),
        )
    }
}

/// A documentation page: `title`, then `body`, then the variables of `t` in the terms of `fmi`.
fn page(title: &str, body: &str, t: &Table, fmi: &Fmi) -> String {
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{title}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}} table{{border-collapse:collapse}} td,th{{border:1px solid #ccc;padding:2px 6px;font-size:90%}}</style>
</head>
<body>
{body}
<h2>Variables</h2>
{variables}</body>
</html>
"#,
        title = esc(&format!("{title}{}", fmi.title_suffix)),
        variables = variables_html(t, fmi),
    )
}

/// The binaries of an FMU as its page lists them: (path in the FMU, where it loads, how the
/// project's tests check it), and the platforms missing with the reason.
pub struct Platforms {
    /// Each binary (or, for one library in several platform folders, its paths joined by
    /// `, `): its path in the FMU, where it loads and how the project's tests check it.
    pub binaries: Vec<(String, String, String)>,
    /// The platforms left out (FMI 2.0 folder names: `win64`) and why.
    pub missing: Vec<(String, String)>,
}

/// The FMI 3.0 platform folders of an FMI 2.0 one (`darwin64`: both macOS architectures); a
/// name that is not an FMI 2.0 folder is kept.
fn fmi3_platform(fmi2: &str) -> &str {
    match fmi2 {
        "linux64" => "x86_64-linux",
        "win64" => "x86_64-windows",
        "darwin64" => "x86_64-darwin and aarch64-darwin",
        other => other,
    }
}

impl Platforms {
    /// The list of binaries, then a sentence on the missing platforms (named by the platform
    /// folders of the version of `fmi`).
    fn html(&self, fmi: &Fmi) -> String {
        let mut s = String::from("<ul>\n");
        for (name, loads_on, tested) in &self.binaries {
            s.push_str(&format!(
                "<li><code>{}</code>: loads on {}; {}.</li>\n",
                esc(name),
                esc(loads_on),
                esc(tested)
            ));
        }
        s.push_str("</ul>\n");
        if !self.missing.is_empty() {
            let names: Vec<String> = self
                .missing
                .iter()
                .map(|(p, why)| {
                    let p = if fmi.arrays { fmi3_platform(p) } else { p };
                    format!("{} ({})", esc(p), esc(why))
                })
                .collect();
            s.push_str(&format!(
                "<p><b>Not in this FMU</b>: {}. It was built without their tools, which the \
                 commands named bring (run in the source tree).</p>\n",
                names.join(", ")
            ));
        }
        s
    }
}

/// The arrays of table rows of the FMI 3.0 view of `t` (not the event indicators).
fn row_arrays(view: &View) -> Vec<&Var3> {
    view.vars
        .iter()
        .filter(|v| v.array && matches!(v.holds, Holds::Rows(_)))
        .collect()
}

/// `<code>a</code>, <code>b</code>, ...` of the names.
fn code_list<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    names
        .into_iter()
        .map(|n| format!("<code>{}</code>", esc(n)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The paragraph that points to the same model's FMU of the other version (`file`, the
/// .fmu's name: the same in both versions; the FMI 3.0 one is in `fmi3/` beside the FMI 2.0
/// one), and says how the two differ.
fn twin_html(t: &Table, fmi: &Fmi, file: &str) -> String {
    let view = View::new(t);
    let arrays = row_arrays(&view);
    if fmi.arrays {
        let mut differs = Vec::new();
        if let Some(first) = arrays.first().and_then(|a| a.first(t)) {
            differs.push(format!(
                "indexed scalars (<code>{}</code>, ...) instead of arrays",
                esc(&first.name)
            ));
        }
        differs.push("no adjoint derivatives".to_string());
        differs
            .push("one universal <code>darwin64</code> binary for both macOS architectures".into());
        format!(
            "<p>This is the FMI 3.0 FMU of the model (<code>target/fmu/fmi3/</code> in the source \
             tree). The same model is also an FMI 2.0 FMU of the same name, <code>../{file}</code> \
             (<code>target/fmu/</code>): the same library, parameters, value references and \
             results, with {}. What FMI 3.0 changes is under <a href=\"#fmi3\">FMI 3.0 \
             specifics</a>.</p>\n",
            join_and(&differs),
            file = esc(file),
        )
    } else {
        let mut differs = Vec::new();
        if !arrays.is_empty() {
            let sizes: Vec<usize> = arrays.iter().map(|a| a.len()).collect();
            let each = if sizes.iter().all(|&n| n == sizes[0]) {
                format!(" of {} entries each", sizes[0])
            } else {
                String::new()
            };
            differs.push(format!(
                "arrays ({}{each}) instead of indexed scalars",
                code_list(arrays.iter().map(|a| a.name.as_str()))
            ));
        }
        differs.push("adjoint derivatives".to_string());
        differs.push(
            "a platform folder of its own for arm64 macOS (<code>binaries/aarch64-darwin</code>; \
             this FMU's <code>darwin64</code> binary is universal)"
                .into(),
        );
        format!(
            "<p>The same model is also an FMI 3.0 FMU of the same name, <code>fmi3/{file}</code> \
             beside this one (<code>target/fmu/fmi3/</code> in the source tree): the same library, \
             parameters, value references and results, with {}. Its page says what FMI 3.0 \
             changes.</p>\n",
            join_and(&differs),
            file = esc(file),
        )
    }
}

/// `a, b and c`.
fn join_and(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// The section "FMI 3.0 specifics" of an FMI 3.0 page: arrays, value references, `time` and
/// the event indicators, instantiation, derivatives, what Co-Simulation leaves out, the
/// enumerations. `fin`: the fin's table, whose arrays are per film joint and whose refinement
/// is one FMU each.
fn fmi3_specifics(t: &Table, fin: Option<&FinTable>) -> String {
    let view = View::new(t);
    let arrays = row_arrays(&view);
    let mut items = Vec::new();
    if let Some(a) = arrays.first() {
        let names = code_list(arrays.iter().map(|a| a.name.as_str()));
        let element = a.first(t).map(|f| f.name.clone()).unwrap_or_default();
        let sizes = match fin {
            Some(f) => format!(
                "of {joints} entries each (2*20*m+1 at film refinement m; here m = {m}), one per film \
                 joint in the order R1..R{nr}, then L1..L{n}",
                joints = f.joints,
                m = f.refine,
                nr = f.n + 1,
                n = f.n,
            ),
            None => {
                let sizes: Vec<String> = arrays.iter().map(|a| a.len().to_string()).collect();
                format!("of {} entries", sizes.join(", "))
            }
        };
        let fixed = match fin {
            Some(_) => format!(
                " Their size is fixed per FMU: there is one FMU per refinement m \
                 (<code>{MODEL_IDENTIFIER}_m&lt;m&gt;.fmu</code> for m &gt; 1, built with \
                 <code>cargo run --release -p fmu-build -- --refine m</code>), because the refinement \
                 also changes the number of states and the instantiation token; the FMU has no \
                 structural parameters."
            ),
            None => " Their sizes are fixed; the FMU has no structural parameters.".into(),
        };
        items.push(format!(
            "<li>Arrays: {names} are declared with a <code>&lt;Dimension&gt;</code>, {sizes}, where \
             the FMI 2.0 FMU has the scalars <code>{element}</code>, ... One value reference reads or \
             sets an array whole (nValues counts its entries).{fixed}</li>",
            element = esc(&element),
        ));
    }
    let mut extra = vec![format!(
        "the independent variable <code>time</code> (value reference {TIME_VR})"
    )];
    if let Some(ind) = view
        .vars
        .iter()
        .find(|v| matches!(v.holds, Holds::Indicators(_)))
    {
        let unit = match t.indicators.unit {
            "" => String::new(),
            u => format!(", in {}", esc(u)),
        };
        extra.push(format!(
            "the event indicators as the array <code>{}</code> (value reference {INDICATORS_VR}, {} \
             entries{unit})",
            esc(&ind.name),
            ind.len(),
        ));
    }
    let example = match arrays.first() {
        Some(a) => format!(
            " (an array has its first entry's: <code>{}</code> is {})",
            esc(&a.name),
            a.vr
        ),
        None => String::new(),
    };
    items.push(format!(
        "<li>Value references: those of the FMI 2.0 FMU{example}; every real variable is a Float64 \
         (fmi3GetFloat64, fmi3SetFloat64). Variables the FMI 2.0 FMU has no row for: {}.</li>",
        join_and(&extra)
    ));
    let token = match fin {
        Some(_) => " (the same string; its third group is the refinement m in hexadecimal)",
        None => " (the same string)",
    };
    items.push(format!(
        "<li>Instantiation: fmi3InstantiateModelExchange or fmi3InstantiateCoSimulation. The \
         instantiationToken is the FMI 2.0 FMU's GUID{token}; resourcePath is the native path of the \
         unpacked <code>resources/</code> directory, not a file URI.</li>"
    ));
    items.push(
        "<li>Derivatives: fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative \
         (providesAdjointDerivatives = true), both exact: the adjoint derivatives are the transpose \
         of the exact directional derivatives, no finite differences.</li>"
            .into(),
    );
    items.push(
        "<li>Co-Simulation without Event Mode (hasEventMode = false): fmi3InstantiateCoSimulation \
         with eventModeUsed = true is refused (NULL, with a logged message), as are required \
         intermediate variables and fmi3InstantiateScheduledExecution. No clocks, no intermediate update \
         (providesIntermediateUpdate = false) and no early return (mightReturnEarlyFromDoStep = \
         false: fmi3DoStep never returns early): the functions of clocks \
         (fmi3GetClock, fmi3SetClock, the interval and shift functions, \
         fmi3EvaluateDiscreteStates), of Configuration Mode (fmi3EnterConfigurationMode, \
         fmi3ExitConfigurationMode), of Event Mode in Co-Simulation (fmi3EnterStepMode), of \
         Scheduled Execution (fmi3ActivateModelPartition) and fmi3GetOutputDerivatives \
         (maxOutputDerivativeOrder = 0) return fmi3Error with a message.</li>"
            .into(),
    );
    let enums: Vec<&str> = t
        .vars
        .iter()
        .filter(|v| matches!(v.ty, Type::Enumeration(_)))
        .map(|v| v.name.as_str())
        .collect();
    if !enums.is_empty() {
        items.push(format!(
            "<li>Enumerations ({}) are read and set with fmi3GetInt64 and fmi3SetInt64, by their \
             items' values (the start column below gives each item's name with its value).</li>",
            code_list(enums)
        ));
    }
    format!(
        "<h2 id=\"fmi3\">FMI 3.0 specifics</h2>\n<ul>\n{}\n</ul>\n",
        items.join("\n")
    )
}

/// The page of a small FMU (Servo, Hull) in the terms of `fmi`.
fn small_page(t: &Table, platforms: &Platforms, fmi: &Fmi) -> String {
    let id = t.info.identifier;
    let twin = twin_html(t, fmi, &format!("{id}.fmu"));
    let specifics = if fmi.arrays {
        fmi3_specifics(t, None)
    } else {
        String::new()
    };
    let version = fmi.version;
    let body = format!(
        r#"<h1>{id} (FMI {version}, Model Exchange and Co-Simulation)</h1>
<p>{description}.</p>
<p>Part of the laminated fin robot's swimming system: LaminatedFin.fmu (the fin and its film),
Servo.fmu (the chapter's PD servo) and Hull.fmu (the body in surge), wired in the project's
swimming example (examples/swim). Its binaries are the same library as the fin's
(<code>documentation/build-info.txt</code> says how each was built). All units SI.</p>
{twin}<h2>Platforms</h2>
{platforms}{specifics}"#,
        description = esc(&t.info.description),
        platforms = platforms.html(fmi),
    );
    page(id, &body, t, fmi)
}

/// The FMI 2.0 page of a small FMU (Servo, Hull): what it is, its equations and its variables.
pub fn small_index_html(t: &Table, platforms: &Platforms) -> String {
    small_page(t, platforms, &FMI2)
}

/// The FMI 3.0 page of a small FMU (Servo, Hull): [`small_index_html`] in FMI 3.0's terms,
/// with its FMI 3.0 specifics and its variables as FMI 3.0 declares them.
pub fn small_index_html_fmi3(t: &Table, platforms: &Platforms) -> String {
    small_page(t, platforms, &FMI3)
}

/// The FMI 2.0 page of the fin; `platforms` the FMU's binaries.
pub fn index_html(t: &FinTable, platforms: &Platforms) -> Result<String, String> {
    fin_page(t, platforms, &FMI2)
}

/// The FMI 3.0 page of the fin: [`index_html`] in FMI 3.0's terms (the same example, printing
/// the same), with its FMI 3.0 specifics and its variables as FMI 3.0 declares them;
/// `platforms` the FMI 3.0 FMU's binaries.
pub fn index_html_fmi3(t: &FinTable, platforms: &Platforms) -> Result<String, String> {
    fin_page(t, platforms, &FMI3)
}

/// The fin's page in the terms of `fmi`.
fn fin_page(t: &FinTable, platforms: &Platforms, fmi: &Fmi) -> Result<String, String> {
    let example_out = example_output(t.refine)?;
    let fmu_name = fmu_file_name(t.refine);
    let Fmi {
        version,
        error,
        discard,
        set,
        exit_init,
        do_step,
        reset,
        set_state,
        free_instance,
        derivatives,
        completed_step,
        completed_flag,
        discrete_states,
        instantiate,
        token,
        bad_location,
        instantiate_refused_too,
        no_location,
        set_refused_too,
        ..
    } = *fmi;
    let twin = twin_html(t, fmi, &fmu_name);
    let (example_note, specifics, indicators_as) = if fmi.arrays {
        (
            format!(
                "<p>The file the example opens is this FMI 3.0 FMU, <code>{}</code> from \
                 <code>target/fmu/fmi3/</code> (the FMI 2.0 FMU of <code>target/fmu/</code> has the \
                 same name, and the same example prints the same with it).</p>\n",
                esc(&fmu_name)
            ),
            fmi3_specifics(t, Some(t)) + "\n",
            format!(", the array <code>{}</code>", esc(t.indicators.name)),
        )
    } else {
        (String::new(), String::new(), String::new())
    };
    let body = format!(
        r#"<h1>{id}: the laminated fin robot (FMI {version}, Model Exchange and Co-Simulation)</h1>

<h2>What the model is</h2>
<figure style="float:right;margin:0 0 1em 1em;text-align:center">
<img src="model.png" width="256" height="256"
alt="The fin (orange) on its pivot inside the film loop (blue) at rest, top view">
<figcaption>The fin and the film at rest (top view)</figcaption>
</figure>
<p>A rigid fin (an 80 mm plate, 2 mm thick) pivots on a motor joint at the origin inside a
closed loop of plastic film: {links} massless links of {l_mm} mm joined by {joints} passive
elastic revolute joints (right chain R1..R{nr} first, then L1..L{n}; film refinement m = {m}).
The film touches the fin through penalty contacts at its joints, is pushed back by one-sided
hydrodynamic drag when it moves outward, and the fluid it encloses (Fluorinert FC-3283) adds
inertia to the fin. After "Dynamic Modeling of a Serial Link Robot Laminated with Plastic Film"
(IntechOpen, 2018). All units SI.</p>
{twin}
<h2>Platforms</h2>
<p>One shared library serves both interfaces; the FMU carries one for each platform below
(<code>documentation/build-info.txt</code> says how each was built):</p>
{platforms}
<h2>Using it from Python (fmpy)</h2>
{example_note}<p>Co-Simulation for {stop} s under a constant motor torque tau_A = {torque} N m (a start value
of the input), recording two outputs, then reading the fin's last angle:</p>
<pre><code class="language-python" id="fmpy-example">from fmpy import simulate_fmu

result = simulate_fmu(
    "{fmu_name}",
    fmi_type="CoSimulation",
    stop_time={stop},
    output_interval=1e-3,
    start_values={{"tau_A": {torque}}},
    output=["theta", "tau_p"],
)
print(f"theta({{result['time'][-1]:.1f}} s) = {{result['theta'][-1]:.4f}} rad")
</code></pre>
<p>It prints:</p>
<pre id="fmpy-example-output">{example_out}</pre>
<p>Model Exchange works the same way with <code>fmi_type="ModelExchange"</code> (fmpy's CVode
integrates the states). Any parameter of the table below can be a start value, by name.</p>

{specifics}<h2>Equations in brief</h2>
<ul>
<li>Fin: (I_R + I_F) d&sup2;theta/dt&sup2; = tau_applied + tau_p, with tau_applied = clamp(tau_A, -tau_max, tau_max)
and tau_p the torque of the contact forces on the fin.</li>
<li>Film (massless, first order): B dq/dt + K tan(Dq/2) = tau + G<sup>T</sup> lambda, G dq/dt = -beta g,
with k = 2 EI / l, b the joint damping, tau the generalised torques of contact and drag,
G the 3 x {joints} loop-closure Jacobian and g its residual (Baumgarte gain beta = closure_gain).</li>
<li>The rates solve a convex problem (Newton on its KKT system), so drag and contact damping,
which depend on the rates they shape, are consistent: the solve happens inside
{derivatives}, the importer sees no algebraic loop.</li>
<li>Contact at each joint: penetration D into the fin, a side-aware stadium (the plate with round
ends of radius h at the tip and the pivot; a joint past the mid-plane is still pushed back to its
own side, and D is C1 across the plate's ends); force fn n with n = -grad D and
fn = max(0, K_p D + B_p dD/dt); f_contact reports fn |n|. The penetrations are the {joints}
event indicators{indicators_as} (D is continuous; the force jumps by B_p dD/dt at onset).</li>
<li>Drag on each link moving outward: f = 1/2 C_d rho_w S v|v|, zero when moving toward the fin.</li>
<li>Fluid inertia I_F = sum rho d A_k |c_k|&sup2; over the film's slices (dI_F/dt neglected in the fin
equation, as in the chapter; its power is the output P_inertia_change).</li>
<li>The outer water's reactive force (k_A &gt; 0; k_A = 0 by default, the chapter's model):
Lighthill's elongated-body theory on a rigid plate from the pivot to the bag's apex, of length r
and added mass m = k_A pi rho_w d&sup2;/4 per unit length. The fin equation gains the inertia
I_A = m r&sup3;/3 and the torque tau_R = -m U r&sup2; sin(theta) omega; the plate's force
F_reactive adds thrust_reactive = -F_reactive_y to the drag's thrust_drag. Its energy terms:
the outer water's kinetic energy E_A (in P_stored_rate) and the wake's flux P_wake.</li>
</ul>
<p>Model Exchange states: theta, omega, the {joints} film joint angles q[i] and the works W_*. The importer must
call {completed_step} ({completed_flag}): when the film's loop
closure residual of the accepted state exceeds 1e-6 m (a tenth of Co-Simulation's failure
threshold, 1e-5 m) it asks for an event, and {discrete_states} projects the film angles onto
the closure manifold (the minimal-norm correction, to 1e-12 m) and reports
valuesOfContinuousStatesChanged. A state torn past 1e-3 m is refused ({error}, the cause in
the log); {derivatives} evaluates any finite state (an implicit integrator's trial points).
Co-Simulation
integrates them internally with <code>integrator</code> (RK-Gill, the chapter's method, RK4, or
adaptive Dormand-Prince with rtol/atol) in steps of at most dt_internal, landing exactly on each
communication point.</p>

<h2>Errata of the chapter applied</h2>
<ul>
<li>Table 1 puts the film's base joints at (&plusmn;0.001, 0) m: with those the loop of Eq. 18 does not
close (the chains miss by about 18 mm). The design closes for a = 0.01 m, the default of
<code>base_half_width</code>; the initial angles are projected onto the closure manifold
(a minimal-norm correction under 1e-3 deg); the springs' rest angles stay those of Eq. 18.</li>
<li>The sign of the contact damping term is lost in the chapter's text; the dissipative + is used.</li>
<li>Flexural rigidity is given in gf cm&sup2;: EI = 3.14 gf cm&sup2; = 3.0793e-6 N m&sup2; gives the chapter's
k = 0.001231. The parameter <code>EI</code> is in N.m2 with the display unit gf.cm2.</li>
<li>The chapter reports the fin swinging about &plusmn;8 deg and the 314 gf cm&sup2; film hindering it; this
model (an independent reading of the chapter) tracks the servo's &plusmn;10 deg for all three films.</li>
<li>Known limit of the chapter's joint-only contact: the film corner joint at the fin tip (R17/L17)
rolls over the tip cap for about 0.1 s of each stroke and the link behind it crosses the plate.</li>
</ul>

<h2>Errors and how to recover</h2>
<p>Every refusal is logged (category <code>logStatusError</code>) with the function, and the
variable, value and reason where there is one; no call ever returns a NaN. Instances are
independent: several may run on several threads at once.</p>
<table>
<tr><th>what</th><th>the FMU</th><th>what to do</th></tr>
<tr><td>a call the FMI {version} state machine does not allow now</td><td>{error}, naming the
function and the state</td><td>call it where the standard allows it</td></tr>
<tr><td>a NULL array with a count, an unknown value reference or one of another type, setting
an output, a fixed parameter after initialisation or a parameter in continuous-time
mode{set_refused_too}</td><td>{error}, naming the variable; nothing is changed</td><td>fix the call</td></tr>
<tr><td>a value that is NaN or infinite, or outside the variable's range (the table
below)</td><td>{error} from the {set} call, with the range and its reason; nothing is
changed</td><td>give a value in range</td></tr>
<tr><td>values each in range but not together (a fin past the bag at its start angle, a fin
thicker than the base)</td><td>{error} at {exit_init} (at the {set} call
for a tunable change after it), with the range at the values set</td><td>change either
value</td></tr>
<tr><td>a Co-Simulation step that is not positive, goes past stopTime, or starts more than
1e-9 (relative) away from the FMU's time</td><td>{error}</td><td>fix the step</td></tr>
<tr><td>an FMU state that is not one of this instance's live ones, or serialized bytes that
do not parse (another FMU's, another refinement's, cut short)</td><td>{error}, saying
which</td><td>use a state this instance saved, or its own serialized bytes</td></tr>
<tr><td>{do_step} that cannot go on: the film loop torn, the rate solve failing, the adaptive
step under its minimum, a film too stiff for the internal step</td><td>{error} with the time
and the cause; for a film too stiff, the largest stable <code>dt_internal</code> and the
stiffest <code>EI</code> at this step. The state stays at the last communication point
(outputs stay finite).</td><td>{reset}, or {set_state} to a state saved before; then
what the message says</td></tr>
<tr><td>Model Exchange: a point that does not evaluate (the rate solve failing, a film joint
folded)</td><td>{discard} from {derivatives} (and the getters that evaluate), with the
cause; the instance stays usable</td><td>evaluate again after a smaller step (CVode and DASSL
do)</td></tr>
<tr><td>Model Exchange: an accepted state off the closed loop by more than 1 mm, or a projection
that does not converge</td><td>{error} from {completed_step} or
{discrete_states}</td><td>tighten the integrator's tolerance</td></tr>
<tr><td>{instantiate} with a wrong {token}, {bad_location}, or a <code>resources/{refinement_file}</code> that does not parse or
names another refinement than the {token}'s{instantiate_refused_too}</td><td>NULL, with the message (on standard error
without a logger)</td><td>use the FMU's own modelDescription.xml and resources</td></tr>
<tr><td>any call after an {error}</td><td>only {reset}, {set_state} (a state saved
before the error), the getters (for diagnostics) and {free_instance} are accepted; the others
repeat the message of the error</td><td>{reset}, or {set_state}</td></tr>
</table>

<h2>Resources</h2>
<ul>
<li><code>resources/{refinement_file}</code>: <code>{{"refine": {m}}}</code>, this FMU's film
refinement m. The binary is the same for every m: it reads m from this file at {instantiate}
and checks it against the {token} (whose third group is m in hexadecimal). If the importer passes
{no_location}, m is taken from the {token}, with a warning. Do not edit it: build the FMU of
another m with <code>cargo run --release -p fmu-build -- --refine m</code>.</li>
<li><code>resources/film_EI_&lt;EI&gt;_gfcm2.json</code>: the chapter's three films (EI = 3.14,
31.4 and 314 gf cm&sup2;), one JSON object of parameter values keyed by the FMU's variable names
(<code>EI</code>, <code>dt_internal</code>, ...). Load one as fmpy start values from the
unpacked FMU:
<code>simulate_fmu("{fmu_name}", start_values=json.load(open("resources/film_EI_314_gfcm2.json")), ...)</code>.</li>
</ul>
"#,
        id = MODEL_IDENTIFIER,
        links = 2 * t.n,
        l_mm = 5.0 / t.refine as f64,
        joints = t.joints,
        nr = t.n + 1,
        n = t.n,
        m = t.refine,
        example_out = esc(&example_out),
        refinement_file = RESOURCE_FILE,
        fmu_name = esc(&fmu_name),
        stop = EXAMPLE_STOP,
        torque = EXAMPLE_TORQUE,
        platforms = platforms.html(fmi),
    );
    Ok(page(
        &format!("{MODEL_IDENTIFIER}: the laminated fin robot"),
        &body,
        t,
        fmi,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use lamfin::fmi2::models::{hull, servo};

    /// The FMI 2.0 FMU's binaries, one platform missing.
    fn platforms_fmi2(id: &str) -> Platforms {
        Platforms {
            binaries: vec![
                (
                    format!("binaries/linux64/{id}.so"),
                    "Linux x86_64 with glibc 2.17 or newer".into(),
                    "run by the project's tests".into(),
                ),
                (
                    format!("binaries/darwin64/{id}.dylib"),
                    "macOS".into(),
                    "not run: the tests have no macOS machine".into(),
                ),
            ],
            missing: vec![("win64".into(), "no MinGW-w64; install with: apt".into())],
        }
    }

    /// The FMI 3.0 FMU's binaries as fmu-build lists them (the macOS slices on one line), one
    /// platform missing (named by its FMI 2.0 folder, as fmu-build names it).
    fn platforms_fmi3(id: &str) -> Platforms {
        Platforms {
            binaries: vec![
                (
                    format!("binaries/x86_64-linux/{id}.so"),
                    "Linux x86_64 with glibc 2.17 or newer".into(),
                    "run by the project's tests".into(),
                ),
                (
                    format!(
                        "binaries/x86_64-darwin/{id}.dylib, binaries/aarch64-darwin/{id}.dylib"
                    ),
                    "macOS".into(),
                    "not run: the tests have no macOS machine".into(),
                ),
            ],
            missing: vec![("win64".into(), "no MinGW-w64; install with: apt".into())],
        }
    }

    /// The rows of the page's variable table.
    fn rows(page: &str) -> Vec<&str> {
        let vars = &page[page
            .find("<h2>Variables</h2>")
            .expect("a variables section")..];
        vars.lines().filter(|l| l.starts_with("<tr><td>")).collect()
    }

    /// The name cell of a row.
    fn name_of(row: &str) -> &str {
        let start = row.find("<code>").unwrap() + "<code>".len();
        &row[start..start + row[start..].find("</code>").unwrap()]
    }

    /// The text between `open` and the next `close`.
    fn between<'a>(page: &'a str, open: &str, close: &str) -> &'a str {
        let start = page.find(open).unwrap_or_else(|| panic!("no {open}")) + open.len();
        &page[start..start + page[start..].find(close).unwrap()]
    }

    /// Whether the text names an FMI 3.0 function (`fmi3` then a capital: not the folder
    /// `fmi3/`).
    fn names_fmi3_function(text: &str) -> bool {
        text.match_indices("fmi3").any(|(i, _)| {
            text[i + 4..]
                .chars()
                .next()
                .is_some_and(|c| c.is_ascii_uppercase())
        })
    }

    #[test]
    fn the_fmi3_fin_page_names_no_fmi2_function_and_lists_each_array_once_with_its_size() {
        for m in [1, 2] {
            let t = FinTable::new(m);
            let page = index_html_fmi3(&t, &platforms_fmi3(MODEL_IDENTIFIER)).unwrap();
            assert!(
                !page.contains("fmi2"),
                "m = {m}: an fmi2 name on the FMI 3.0 page"
            );
            for fmi2_word in [
                "completedIntegratorStepNotNeeded",
                "fmuResourceLocation",
                "fmuType",
                "SetFMUstate",
                "NewDiscreteStates",
                "GUID's",
                "the GUID",
                "FMI 2.0, Model Exchange",
            ] {
                assert!(!page.contains(fmi2_word), "m = {m}: {fmi2_word}");
            }
            for fmi3_word in [
                "<h1>LaminatedFin: the laminated fin robot (FMI 3.0, Model Exchange and Co-Simulation)</h1>",
                "<title>LaminatedFin: the laminated fin robot (FMI 3.0)</title>",
                "the solve happens inside\nfmi3GetContinuousStateDerivatives",
                "call fmi3CompletedIntegratorStep (needsCompletedIntegratorStep = true)",
                "fmi3UpdateDiscreteStates projects the film angles",
                "valuesOfContinuousStatesChanged",
                "fmi3Reset, or fmi3SetFMUState",
                "fmi3InstantiateModelExchange or fmi3InstantiateCoSimulation with a wrong instantiation token",
                "checks it against the instantiation token",
                "no resourcePath (NULL), m is taken from the instantiation token",
                "the FMI 3.0 state machine",
                "fmi3Discard from fmi3GetContinuousStateDerivatives",
                "event indicators, the array <code>contact_depth</code>",
                "<h2 id=\"fmi3\">FMI 3.0 specifics</h2>",
                "<code>&lt;Dimension&gt;</code>",
                "fmi3GetAdjointDerivative",
                "the transpose of the exact directional derivatives",
                "hasEventMode = false",
                "eventModeUsed = true is refused",
                "fmi3InstantiateScheduledExecution",
                "fmi3GetInt64 and fmi3SetInt64",
                "no structural parameters",
                "value reference 1073741824",
                "value reference 1073741825",
                "<code>../",
            ] {
                assert!(page.contains(fmi3_word), "m = {m}: no {fmi3_word:?}");
            }
            let rows = rows(&page);
            let view = View::new(&t);
            assert_eq!(rows.len(), view.vars.len(), "one row a variable");
            assert!(
                rows.iter().all(|r| !name_of(r).contains('[')),
                "an indexed name"
            );
            for name in [
                "x_joint",
                "y_joint",
                "f_contact",
                "q",
                "der(q)",
                "contact_depth",
            ] {
                let found: Vec<&&str> = rows.iter().filter(|r| name_of(r) == name).collect();
                assert_eq!(found.len(), 1, "m = {m}: {name}");
                let vr = view.by_name(name).unwrap().vr;
                assert!(
                    found[0].starts_with(&format!(
                        "<tr><td>{vr}</td><td><code>{}</code></td><td>{}</td>",
                        esc(name),
                        t.joints
                    )),
                    "{}",
                    found[0]
                );
            }
            let x1 = t.by_name("x_joint[1]").unwrap().vr;
            assert_eq!(view.by_name("x_joint").unwrap().vr, x1);
            assert_eq!(page.matches("<code>x_joint</code></td>").count(), 1);
            // Inputs, scalar outputs, parameters, array outputs, locals, time.
            let names: Vec<&str> = rows.iter().map(|r| name_of(r)).collect();
            assert_eq!(names[..2], ["tau_A", "swim_speed"]);
            let at = |n: &str| names.iter().position(|x| *x == n).unwrap();
            assert!(at("thrust") < at("inertia_fin"));
            assert!(at("integrator") < at("f_contact") && at("f_contact") < at("q"));
            assert!(at("q") < at("der(q)") && at("der(q)") < at("contact_depth"));
            assert_eq!(names.last(), Some(&"time"));
            assert!(rows.last().unwrap().starts_with(
                "<tr><td>1073741824</td><td><code>time</code></td><td></td><td>independent</td><td>continuous</td><td>s</td>"
            ));
            assert!(rows.contains(
                &"<tr><td>25</td><td><code>integrator</code></td><td></td><td>parameter</td><td>tunable</td><td></td><td>rk_gill (1)</td><td></td><td>Integrator of the Co-Simulation interface (unused in Model Exchange)</td></tr>"
            ));
            assert!(page.contains("<th>vr</th><th>name</th><th>size</th><th>causality</th>"));
        }
    }

    #[test]
    fn the_fmi3_pages_name_the_fmi3_platform_folders() {
        let t = FinTable::new(1);
        let page = index_html_fmi3(&t, &platforms_fmi3(MODEL_IDENTIFIER)).unwrap();
        for folder in [
            "<code>binaries/x86_64-linux/LaminatedFin.so</code>: loads on Linux",
            "binaries/x86_64-darwin/LaminatedFin.dylib, binaries/aarch64-darwin/LaminatedFin.dylib</code>: loads on macOS",
            "<b>Not in this FMU</b>: x86_64-windows (no MinGW-w64; install with: apt).",
        ] {
            assert!(page.contains(folder), "no {folder:?}");
        }
        // (`darwin64` is named once, in the paragraph on the FMI 2.0 FMU.)
        assert!(!page.contains(": win64") && !page.contains("linux64"));
        for b in [servo::table(), hull::table()] {
            let id = b.table.info.identifier;
            let page = small_index_html_fmi3(&b.table, &platforms_fmi3(id));
            assert!(page.contains(&format!("<code>binaries/x86_64-linux/{id}.so</code>")));
            assert!(page.contains("Not in this FMU</b>: x86_64-windows ("));
        }
        assert_eq!(
            fmi3_platform("darwin64"),
            "x86_64-darwin and aarch64-darwin"
        );
        assert_eq!(fmi3_platform("x86_64-windows"), "x86_64-windows");
    }

    #[test]
    fn the_fmi2_fin_page_keeps_its_rows_and_text_and_gains_the_paragraph_on_fmi3() {
        let t = FinTable::new(1);
        let page = index_html(&t, &platforms_fmi2(MODEL_IDENTIFIER)).unwrap();
        let rows = rows(&page);
        for row in [
            "<tr><td>26</td><td><code>tau_A</code></td><td>input</td><td>continuous</td><td>N.m</td><td>0</td><td></td><td>Actuator torque asked for; the plant applies it clamped to +-tau_max</td></tr>",
            "<tr><td>6</td><td><code>EI</code></td><td>parameter</td><td>tunable</td><td>N.m2 (display gf.cm2)</td><td>3.0792881e-6 (3.14 gf.cm2)</td><td>(0, inf)</td><td>Flexural rigidity of the film, EI; joint stiffness k = 2 EI / l (3.14 gf cm^2)</td></tr>",
            "<tr><td>25</td><td><code>integrator</code></td><td>parameter</td><td>tunable</td><td></td><td>rk_gill (1)</td><td></td><td>Integrator of the Co-Simulation interface (unused in Model Exchange)</td></tr>",
        ] {
            assert!(rows.contains(&row), "no {row}");
        }
        let names: Vec<&str> = rows.iter().map(|r| name_of(r)).collect();
        for array in [
            "f_contact[1..41]",
            "x_joint[1..41]",
            "q[1..41]",
            "der(q[1..41])",
        ] {
            assert_eq!(names.iter().filter(|n| **n == array).count(), 1, "{array}");
        }
        assert_eq!(names[..2], ["tau_A", "swim_speed"]);
        assert!(!names.contains(&"time") && !names.contains(&"contact_depth"));
        assert!(rows
            .iter()
            .any(|r| r.starts_with("<tr><td>35..75</td><td><code>f_contact[1..41]</code>")));
        assert!(page.contains("<tr><th>vr</th><th>name</th><th>causality</th><th>variability</th>"));
        for fmi2_word in [
            "<title>LaminatedFin: the laminated fin robot</title>",
            "(FMI 2.0, Model Exchange and Co-Simulation)",
            "the solve happens inside\nfmi2GetDerivatives",
            "call fmi2CompletedIntegratorStep (completedIntegratorStepNotNeeded = false)",
            "fmi2NewDiscreteStates projects",
            "fmi2Instantiate with a wrong GUID, an unknown fmuType, no logger, a resource location\nthat is not a file URI, or a",
            "names another refinement than the GUID's</td>",
            "If the importer passes\nno resource location, m is taken from the GUID, with a warning.",
            "fmi2Reset, or fmi2SetFMUstate</td>",
            "The penetrations are the 41\nevent indicators (D is continuous",
            "mode</td><td>fmi2Error, naming the variable",
        ] {
            assert!(page.contains(fmi2_word), "no {fmi2_word:?}");
        }
        // The one addition: a paragraph pointing to the FMI 3.0 FMU.
        let twin = "<p>The same model is also an FMI 3.0 FMU of the same name, \
                    <code>fmi3/LaminatedFin.fmu</code> beside this one";
        let at = page.find(twin).expect("the paragraph on the FMI 3.0 FMU");
        let paragraph = &page[at..at + page[at..].find("</p>\n").unwrap()];
        for said in [
            "arrays (<code>f_contact</code>, <code>x_joint</code>, <code>y_joint</code>, <code>q</code>, <code>der(q)</code> of 41 entries each) instead of indexed scalars",
            "adjoint derivatives",
            "<code>binaries/aarch64-darwin</code>",
        ] {
            assert!(paragraph.contains(said), "no {said:?}");
        }
        // Nothing else on the page speaks of FMI 3.0.
        let rest = page.replace(paragraph, "");
        assert!(!rest.contains("FMI 3.0") && !rest.contains("fmi3"));
        assert!(!names_fmi3_function(&page));
        assert!(!page.contains("FMI 3.0 specifics"));
    }

    #[test]
    fn both_fin_pages_show_the_same_example_printing_the_same() {
        for m in [1, 2] {
            let t = FinTable::new(m);
            let two = index_html(&t, &platforms_fmi2(MODEL_IDENTIFIER)).unwrap();
            let three = index_html_fmi3(&t, &platforms_fmi3(MODEL_IDENTIFIER)).unwrap();
            let code = |p| {
                between(
                    p,
                    "<pre><code class=\"language-python\" id=\"fmpy-example\">",
                    "</code></pre>",
                )
                .to_string()
            };
            let output = |p| between(p, "<pre id=\"fmpy-example-output\">", "</pre>").to_string();
            assert_eq!(code(&two), code(&three));
            assert_eq!(output(&two), output(&three));
            assert_eq!(output(&three), example_output(m).unwrap());
            let name = fmu_file_name(m);
            assert!(code(&three).contains(&format!("    \"{name}\",\n")));
            assert!(three.contains(&format!(
                "this FMI 3.0 FMU, <code>{name}</code> from <code>target/fmu/fmi3/</code>"
            )));
            assert!(three.contains(&format!("<code>../{name}</code>")));
            assert!(two.contains(&format!("<code>fmi3/{name}</code>")));
        }
    }

    #[test]
    fn the_small_pages_in_both_versions() {
        for b in [servo::table(), hull::table()] {
            let t = &b.table;
            let id = t.info.identifier;
            let two = small_index_html(t, &platforms_fmi2(id));
            let three = small_index_html_fmi3(t, &platforms_fmi3(id));
            assert!(two.contains(&format!(
                "<h1>{id} (FMI 2.0, Model Exchange and Co-Simulation)</h1>"
            )));
            assert!(two.contains(&format!(
                "<p>The same model is also an FMI 3.0 FMU of the same name, <code>fmi3/{id}.fmu</code>"
            )));
            assert!(!two.contains("FMI 3.0 specifics") && !names_fmi3_function(&two));
            assert_eq!(rows(&two).len(), t.vars.len());
            assert!(
                !three.contains("fmi2"),
                "{id}: an fmi2 name on the FMI 3.0 page"
            );
            assert!(three.contains(&format!(
                "<h1>{id} (FMI 3.0, Model Exchange and Co-Simulation)</h1>"
            )));
            assert!(three.contains(&format!("<title>{id} (FMI 3.0)</title>")));
            assert!(three.contains(&format!("<code>../{id}.fmu</code>")));
            assert!(three.contains("<h2 id=\"fmi3\">FMI 3.0 specifics</h2>"));
            assert!(three.contains("fmi3GetAdjointDerivative"));
            let rows = rows(&three);
            assert_eq!(rows.len(), View::new(t).vars.len());
            assert_eq!(rows.last().map(|r| name_of(r)), Some("time"));
            // The rows of the table's variables are those of FMI 2.0, with an empty size.
            for v in &t.vars {
                assert!(
                    rows.iter().any(|r| r.starts_with(&format!(
                        "<tr><td>{}</td><td><code>{}</code></td><td></td><td>",
                        v.vr,
                        esc(&v.name)
                    ))),
                    "{id}: {}",
                    v.name
                );
            }
        }
        let servo = small_index_html_fmi3(&servo::table().table, &platforms_fmi3("Servo"));
        assert!(servo.contains(
            "<li>Enumerations (<code>reference</code>) are read and set with fmi3GetInt64 and fmi3SetInt64"
        ));
    }

    #[test]
    fn lists_read_as_text() {
        assert_eq!(join_and(&[]), "");
        assert_eq!(join_and(&["a".into()]), "a");
        assert_eq!(
            join_and(&["a".into(), "b".into(), "c".into()]),
            "a, b and c"
        );
        assert_eq!(
            code_list(["x", "der(q)"]),
            "<code>x</code>, <code>der(q)</code>"
        );
    }
}
