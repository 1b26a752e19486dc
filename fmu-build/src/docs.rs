//! documentation/index.html, generated from the variable table (one page per refinement m).
//!
//! The page's fmpy example is run by tests/python/test_fmu_docs.py as the page shows it: the
//! code block `#fmpy-example` must print exactly the text of `#fmpy-example-output`, which is
//! computed here by the physics library the way the FMU runs it (Co-Simulation at the default
//! parameters: RK-Gill, steps of dt_internal = 1 ms, landing on each 1 ms communication point).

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

/// The .fmu name fmu-build gives refinement m by default (the example opens it by that name).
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
fn rank(v: &Variable) -> u8 {
    let array = v.name.contains('[');
    match (v.causality, array) {
        (Causality::Input, _) => 0,
        (Causality::Output, false) => 1,
        (Causality::Parameter, _) => 2,
        (Causality::Output, true) => 3,
        (Causality::Local, _) => 4,
    }
}

/// The name `base[k]rest` as (base, k, rest), if it has an index.
fn indexed(name: &str) -> Option<(&str, usize, &str)> {
    let open = name.find('[')?;
    let close = open + name[open..].find(']')?;
    let k = name[open + 1..close].parse().ok()?;
    Some((&name[..open], k, &name[close + 1..]))
}

/// The rows of the variable table of a page, in the order of [`rank`] (value references in
/// the first column): value reference, name, causality, variability, unit, start, range and
/// description. The elements of an array (`f_contact[1]` to `f_contact[41]`) share one row.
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
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        };
        let variability = match v.variability {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Continuous => "continuous",
        };
        let start = start_text(t, v);
        let unit = match (v.unit, v.display_unit) {
            ("", _) => String::new(),
            (u, Some(d)) => format!("{u} (display {d})"),
            (u, None) => u.to_string(),
        };
        let range = v.range.map(|r| r.interval()).unwrap_or_default();
        rows += &format!(
            "<tr><td>{vr}</td><td><code>{}</code></td><td>{causality}</td><td>{variability}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&name),
            esc(&unit),
            esc(&start),
            esc(&range),
            esc(&description)
        );
        k = end;
    }
    rows
}

/// A documentation page: `title`, then `body`, then the table of the variables of `t`.
fn page(title: &str, body: &str, t: &Table) -> String {
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{title}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}} table{{border-collapse:collapse}} td,th{{border:1px solid #ccc;padding:2px 6px;font-size:90%}}</style>
</head>
<body>
{body}
<h2>Variables</h2>
<p>Inputs and outputs first, then the parameters, then the per-joint arrays (one row each),
the states and their derivatives. vr: the value reference. range: the values a parameter
accepts (its <code>min</code> and <code>max</code>; a round bracket excludes the end, which the
FMU then refuses); a value outside is refused with the reason.</p>
<table>
<tr><th>vr</th><th>name</th><th>causality</th><th>variability</th><th>unit</th><th>start</th><th>range</th><th>description</th></tr>
{rows}</table>
</body>
</html>
"#,
        title = esc(title),
        rows = variable_rows(t),
    )
}

/// The binaries of an FMU as its page lists them: (path in the FMU, where it loads, how the
/// project's tests check it), and the platforms missing with the reason.
pub struct Platforms {
    pub binaries: Vec<(String, String, String)>,
    pub missing: Vec<(String, String)>,
}

impl Platforms {
    /// The list of binaries, then a sentence on the missing platforms.
    fn html(&self) -> String {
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
                .map(|(p, why)| format!("{} ({})", esc(p), esc(why)))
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

/// The page of a small FMU (Servo, Hull): what it is, its equations and its variables.
pub fn small_index_html(t: &Table, platforms: &Platforms) -> String {
    let id = t.info.identifier;
    let body = format!(
        r#"<h1>{id} (FMI 2.0, Model Exchange and Co-Simulation)</h1>
<p>{description}.</p>
<p>Part of the laminated fin robot's swimming system: LaminatedFin.fmu (the fin and its film),
Servo.fmu (the chapter's PD servo) and Hull.fmu (the body in surge), wired in the project's
swimming example (examples/swim). Its binaries are the same library as the fin's
(<code>documentation/build-info.txt</code> says how each was built). All units SI.</p>
<h2>Platforms</h2>
{platforms}"#,
        description = esc(&t.info.description),
        platforms = platforms.html(),
    );
    page(id, &body, t)
}

/// The page; `platforms` the FMU's binaries.
pub fn index_html(t: &FinTable, platforms: &Platforms) -> Result<String, String> {
    let example_out = example_output(t.refine)?;
    let fmu_name = fmu_file_name(t.refine);
    let body = format!(
        r#"<h1>{id}: the laminated fin robot (FMI 2.0, Model Exchange and Co-Simulation)</h1>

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

<h2>Platforms</h2>
<p>One shared library serves both interfaces; the FMU carries one for each platform below
(<code>documentation/build-info.txt</code> says how each was built):</p>
{platforms}
<h2>Using it from Python (fmpy)</h2>
<p>Co-Simulation for {stop} s under a constant motor torque tau_A = {torque} N m (a start value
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

<h2>Equations in brief</h2>
<ul>
<li>Fin: (I_R + I_F) d&sup2;theta/dt&sup2; = tau_applied + tau_p, with tau_applied = clamp(tau_A, -tau_max, tau_max)
and tau_p the torque of the contact forces on the fin.</li>
<li>Film (massless, first order): B dq/dt + K tan(Dq/2) = tau + G<sup>T</sup> lambda, G dq/dt = -beta g,
with k = 2 EI / l, b the joint damping, tau the generalised torques of contact and drag,
G the 3 x {joints} loop-closure Jacobian and g its residual (Baumgarte gain beta = closure_gain).</li>
<li>The rates solve a convex problem (Newton on its KKT system), so drag and contact damping,
which depend on the rates they shape, are consistent: the solve happens inside
fmi2GetDerivatives, the importer sees no algebraic loop.</li>
<li>Contact at each joint: penetration D into the fin, a side-aware stadium (the plate with round
ends of radius h at the tip and the pivot; a joint past the mid-plane is still pushed back to its
own side, and D is C1 across the plate's ends); force fn n with n = -grad D and
fn = max(0, K_p D + B_p dD/dt); f_contact reports fn |n|. The penetrations are the {joints}
event indicators (D is continuous; the force jumps by B_p dD/dt at onset).</li>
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
call fmi2CompletedIntegratorStep (completedIntegratorStepNotNeeded = false): when the film's loop
closure residual of the accepted state exceeds 1e-6 m (a tenth of Co-Simulation's failure
threshold, 1e-5 m) it asks for an event, and fmi2NewDiscreteStates projects the film angles onto
the closure manifold (the minimal-norm correction, to 1e-12 m) and reports
valuesOfContinuousStatesChanged. A state torn past 1e-3 m is refused (fmi2Error, the cause in
the log); fmi2GetDerivatives evaluates any finite state (an implicit integrator's trial points).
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
<tr><td>a call the FMI 2.0 state machine does not allow now</td><td>fmi2Error, naming the
function and the state</td><td>call it where the standard allows it</td></tr>
<tr><td>a NULL array with a count, an unknown value reference or one of another type, setting
an output, a fixed parameter after initialisation or a parameter in continuous-time
mode</td><td>fmi2Error, naming the variable; nothing is changed</td><td>fix the call</td></tr>
<tr><td>a value that is NaN or infinite, or outside the variable's range (the table
below)</td><td>fmi2Error from the fmi2Set call, with the range and its reason; nothing is
changed</td><td>give a value in range</td></tr>
<tr><td>values each in range but not together (a fin past the bag at its start angle, a fin
thicker than the base)</td><td>fmi2Error at fmi2ExitInitializationMode (at the fmi2Set call
for a tunable change after it), with the range at the values set</td><td>change either
value</td></tr>
<tr><td>a Co-Simulation step that is not positive, goes past stopTime, or starts more than
1e-9 (relative) away from the FMU's time</td><td>fmi2Error</td><td>fix the step</td></tr>
<tr><td>an FMU state that is not one of this instance's live ones, or serialized bytes that
do not parse (another FMU's, another refinement's, cut short)</td><td>fmi2Error, saying
which</td><td>use a state this instance saved, or its own serialized bytes</td></tr>
<tr><td>fmi2DoStep that cannot go on: the film loop torn, the rate solve failing, the adaptive
step under its minimum, a film too stiff for the internal step</td><td>fmi2Error with the time
and the cause; for a film too stiff, the largest stable <code>dt_internal</code> and the
stiffest <code>EI</code> at this step. The state stays at the last communication point
(outputs stay finite).</td><td>fmi2Reset, or fmi2SetFMUstate to a state saved before; then
what the message says</td></tr>
<tr><td>Model Exchange: a point that does not evaluate (the rate solve failing, a film joint
folded)</td><td>fmi2Discard from fmi2GetDerivatives (and the getters that evaluate), with the
cause; the instance stays usable</td><td>evaluate again after a smaller step (CVode and DASSL
do)</td></tr>
<tr><td>Model Exchange: an accepted state off the closed loop by more than 1 mm, or a projection
that does not converge</td><td>fmi2Error from fmi2CompletedIntegratorStep or
fmi2NewDiscreteStates</td><td>tighten the integrator's tolerance</td></tr>
<tr><td>fmi2Instantiate with a wrong GUID, an unknown fmuType, no logger, a resource location
that is not a file URI, or a <code>resources/{refinement_file}</code> that does not parse or
names another refinement than the GUID's</td><td>NULL, with the message (on standard error
without a logger)</td><td>use the FMU's own modelDescription.xml and resources</td></tr>
<tr><td>any call after an fmi2Error</td><td>only fmi2Reset, fmi2SetFMUstate (a state saved
before the error), the getters (for diagnostics) and fmi2FreeInstance are accepted; the others
repeat the message of the error</td><td>fmi2Reset, or fmi2SetFMUstate</td></tr>
</table>

<h2>Resources</h2>
<ul>
<li><code>resources/{refinement_file}</code>: <code>{{"refine": {m}}}</code>, this FMU's film
refinement m. The binary is the same for every m: it reads m from this file at fmi2Instantiate
and checks it against the GUID (whose third group is m in hexadecimal). If the importer passes
no resource location, m is taken from the GUID, with a warning. Do not edit it: build the FMU of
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
        platforms = platforms.html(),
    );
    Ok(page(
        &format!("{MODEL_IDENTIFIER}: the laminated fin robot"),
        &body,
        t,
    ))
}
