//! `Hull.fmu`: a body in surge, one degree of freedom, to couple with the fin's thrust:
//! `M dU/dt = thrust - 1/2 rho_w C_hull A_hull U |U|` and `d distance/dt = U`, with M the
//! body's mass plus its added mass. The drag keeps its sign for a body backing up (`U |U|`,
//! where the square alone would push a body moving backwards further back).

use super::small::{self, Core, Equations, Small, Spec};
use super::{push_params, Built, Param};
use crate::fmi::instance::Resolved;
use crate::fmi::variables::{Deps, ModelInfo, Role, Table, Variable, INPUT, LOCAL, OUTPUT};
use crate::model::params::Range;
use std::sync::OnceLock;

/// The model identifier.
pub const IDENTIFIER: &str = "Hull";

const fn param(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    start: f64,
    range: Range,
) -> Param {
    Param {
        name,
        unit,
        display_unit: None,
        description,
        start,
        range,
        tunable: true,
        enumeration: None,
    }
}

/// The parameters, in the order of `Role::Param`: a small fish-like body, 0.4 kg with its
/// added mass, a frontal area of 40 cm^2 and a streamlined drag coefficient.
pub const PARAMS: [Param; 5] = [
    param(
        "M",
        "kg",
        "Mass of the body plus its added mass in surge",
        0.4,
        Range::positive("the body's equation divides by it"),
    ),
    param(
        "C_hull",
        "1",
        "Drag coefficient of the hull (on its frontal area)",
        0.3,
        Range::non_negative(""),
    ),
    param(
        "A_hull",
        "m2",
        "Frontal area of the hull",
        0.004,
        Range::non_negative(""),
    ),
    param(
        "rho_w",
        "kg/m3",
        "Density of the water",
        1000.0,
        Range::positive(""),
    ),
    Param {
        tunable: false,
        enumeration: None,
        ..param(
            "U_start",
            "m/s",
            "Swimming speed at the start",
            0.0,
            Range::ANY,
        )
    },
];

/// The outputs besides the states, in the order of `Role::Output`.
pub const OUTPUTS: [&str; 1] = ["hull_drag"];

static SPEC: Spec = Spec {
    params: &PARAMS,
    inputs: &[("thrust", 0.0)],
    states: &["swim_speed", "distance"],
};

/// The hull's equations.
#[derive(Debug)]
pub struct HullEquations;

/// The hull behind one instance.
pub type HullModel = Small<HullEquations>;

/// The drag coefficient k of `drag = k U |U|` [kg/m].
fn k(c: &Core) -> f64 {
    0.5 * c.params[3] * c.params[1] * c.params[2]
}

/// The hull's drag at speed `u` [N].
pub fn drag(c: &Core, u: f64) -> f64 {
    k(c) * u * u.abs()
}

impl Equations for HullEquations {
    fn spec() -> &'static Spec {
        &SPEC
    }

    fn make_table() -> Table {
        let mut t = Table::new(ModelInfo {
            identifier: IDENTIFIER,
            description: "A hull in surge: M dU/dt = thrust - 1/2 rho_w C_hull A_hull U |U|, d distance/dt = U".into(),
            variant: 0,
            default_experiment: [0.0, 30.0, 0.001],
        });
        push_params(&mut t, &PARAMS);
        let thrust = "Thrust on the body along its direction of swimming";
        t.push_real("thrust", thrust, Role::Input(0), INPUT, "N", Some(0.0));
        let speed = "Swimming speed U; a state";
        t.push_real("swim_speed", speed, Role::State(0), OUTPUT, "m/s", None);
        let distance = "Distance swum; a state";
        t.push_real("distance", distance, Role::State(1), OUTPUT, "m", None);
        let d = t.push_real(
            OUTPUTS[0],
            "Drag of the water on the hull, 1/2 rho_w C_hull A_hull U |U|",
            Role::Output(0),
            OUTPUT,
            "N",
            None,
        );
        t.depends(d, Deps::on(0..1, &[]));
        for (i, (name, unit, inputs)) in
            [("swim_speed", "m/s2", &[0][..]), ("distance", "m/s", &[])]
                .into_iter()
                .enumerate()
        {
            let vr = t.push_real(
                &format!("der({name})"),
                &format!("Time derivative of {name}"),
                Role::Derivative(i),
                LOCAL,
                unit,
                None,
            );
            t.depends(vr, Deps::on(0..1, inputs));
        }
        t
    }

    fn initial_states(c: &Core) -> Vec<f64> {
        vec![c.params[4], 0.0]
    }

    fn output(c: &Core, _k: usize) -> f64 {
        drag(c, c.x[0])
    }

    fn rates(c: &Core, x: &[f64], out: &mut [f64]) {
        out[0] = (c.inputs[0] - drag(c, x[0])) / c.params[0];
        out[1] = x[0];
    }

    /// Exact: d der(U) = (d thrust - 2 k |U| dU) / M, d der(distance) = dU, d hull_drag =
    /// 2 k |U| dU, d state = its seed.
    fn directional(c: &Core, unknowns: &[&Variable], dx: &[f64], du: &[f64], out: &mut [f64]) {
        let ddrag = 2.0 * k(c) * c.x[0].abs() * dx[0];
        for (o, v) in out.iter_mut().zip(unknowns) {
            *o = match v.role {
                Role::Derivative(0) => (du[0] - ddrag) / c.params[0],
                Role::Derivative(_) => dx[0],
                Role::State(i) => dx[i],
                _ => ddrag,
            };
        }
    }

    fn describe(c: &Core) -> String {
        format!("swim_speed = {}", c.x[0])
    }
}

/// The hull's table and GUID (built once).
pub fn table() -> &'static Built {
    static CELL: OnceLock<Built> = OnceLock::new();
    small::table::<HullEquations>(&CELL)
}

/// What fmi2Instantiate needs to serve `Hull.fmu`.
pub fn resolved() -> Resolved {
    small::resolved::<HullEquations>(table())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::instance::Log;
    use crate::fmi::model::FmuModel;

    fn v(name: &str) -> &'static Variable {
        table().table.by_name(name).unwrap()
    }

    #[test]
    fn the_table_is_consistent() {
        let t = &table().table;
        assert_eq!(t.check(), Ok(()));
        assert_eq!(t.n_states(), 2);
        let du = t.dependencies(v("der(swim_speed)")).unwrap();
        assert_eq!(du, vec![v("thrust").vr, v("swim_speed").vr]);
        let dx = t.dependencies(v("der(distance)")).unwrap();
        assert_eq!(dx, vec![v("swim_speed").vr]);
    }

    /// Constant thrust T from rest: U(t) = sqrt(T/k) tanh(t sqrt(T k) / M), distance =
    /// (M/k) ln cosh(t sqrt(T k) / M).
    #[test]
    fn a_step_matches_the_closed_form_under_constant_thrust() {
        let mut m = HullModel::new();
        let thrust = 0.004;
        m.set_reals(&[(v("thrust"), thrust)], false).unwrap();
        let log = Log::quiet();
        // Communication steps of 0.5 s: the internal steps of at most 1 ms keep RK4 exact to
        // rounding (one RK4 step of 0.5 s would be off by some 1e-7).
        let mut t = 0.0;
        for _ in 0..20 {
            m.do_step(t, 0.5, &log).unwrap();
            t = m.time();
        }
        let k = 0.5 * 1000.0 * 0.3 * 0.004;
        let s = (thrust * k).sqrt() / 0.4;
        let u = (thrust / k).sqrt() * (s * t).tanh();
        let x = 0.4 / k * (s * t).cosh().ln();
        assert!((t - 10.0).abs() < 1e-12);
        let got = &m.core.x;
        assert!((got[0] / u - 1.0).abs() < 1e-12, "{} vs {u}", got[0]);
        assert!((got[1] / x - 1.0).abs() < 1e-12, "{} vs {x}", got[1]);
        // Backing up: the drag opposes the motion, whatever its sign.
        m.set_states(&[-0.1, 0.0]).unwrap();
        m.set_reals(&[(v("thrust"), 0.0)], false).unwrap();
        let mut d = [0.0; 2];
        m.derivatives(&mut d).unwrap();
        assert!(
            (d[0] - k * 0.01 / 0.4).abs() < 1e-15 && d[1] == -0.1,
            "{d:?}"
        );
    }

    #[test]
    fn u_start_sets_the_initial_speed() {
        let mut m = HullModel::new();
        m.set_reals(&[(v("U_start"), 0.05)], true).unwrap();
        assert_eq!(m.core.x, [0.05, 0.0]);
        m.set_states(&[0.2, 1.0]).unwrap();
        m.initialize().unwrap();
        assert_eq!(m.core.x, [0.05, 0.0]);
    }

    #[test]
    fn directional_derivatives_match_differences() {
        let mut m = HullModel::new();
        m.set_states(&[0.07, 1.0]).unwrap();
        m.set_reals(&[(v("thrust"), 0.003)], false).unwrap();
        let unknowns = [v("der(swim_speed)"), v("der(distance)"), v("hull_drag")];
        let mut exact = [0.0; 3];
        m.directional_derivative(&unknowns, &[1.0, 0.0], &[0.0], &mut exact)
            .unwrap();
        let h = 1e-6;
        let f = |u: f64, m: &HullModel| {
            let mut r = [0.0; 2];
            HullEquations::rates(&m.core, &[u, 1.0], &mut r);
            [r[0], r[1], drag(&m.core, u)]
        };
        let (a, b) = (f(0.07 + h, &m), f(0.07 - h, &m));
        for i in 0..3 {
            let fd = (a[i] - b[i]) / (2.0 * h);
            assert!((exact[i] - fd).abs() < 1e-8, "{i}: {} vs {fd}", exact[i]);
        }
        let mut dthrust = [0.0; 1];
        m.directional_derivative(&unknowns[..1], &[0.0, 0.0], &[1.0], &mut dthrust)
            .unwrap();
        assert_eq!(dthrust[0], 1.0 / 0.4);
    }

    #[test]
    fn the_drag_output_the_state_seeds_and_a_backward_start() {
        let mut m = HullModel::new();
        // A body that starts backing up is allowed.
        m.set_reals(&[(v("U_start"), -0.05)], true).unwrap();
        m.initialize().unwrap();
        let k = 0.5 * 1000.0 * 0.3 * 0.004;
        assert_eq!(m.get_real(v("hull_drag")).unwrap(), -k * 0.05 * 0.05);
        let unknowns = [v("swim_speed"), v("distance")];
        let mut d = [0.0; 2];
        m.directional_derivative(&unknowns, &[2.0, 3.0], &[0.0], &mut d)
            .unwrap();
        assert_eq!(d, [2.0, 3.0]);
    }
}
