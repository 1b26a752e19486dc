//! `Hull.fmu`: a body in surge, one degree of freedom, to couple with the fin's thrust:
//! `M dU/dt = thrust - 1/2 rho_w C_hull A_hull U |U|` and `d distance/dt = U`, with M the
//! body's mass plus its added mass. The drag keeps its sign for a body backing up (`U |U|`,
//! where the square alone would push a body moving backwards further back). Co-Simulation
//! integrates it with classical Runge-Kutta at internal steps of at most [`MAX_STEP`], the
//! thrust held over the communication step.

use super::{built, push_params, set_batch, starts, Built, Param};
use crate::fmi2::instance::{FmiError, FmiResult, Kind, Log, Resolved};
use crate::fmi2::model::{FmuModel, Reader, Writer};
use crate::fmi2::variables::{Deps, ModelInfo, Role, Table, Variable, INPUT, LOCAL, OUTPUT};
use std::sync::OnceLock;

/// The model identifier.
pub const IDENTIFIER: &str = "Hull";

/// Largest internal step of Co-Simulation [s]: the hull's time constant M / (rho C A U) is of
/// seconds, so RK4 at this step is exact to rounding for any thrust held over it.
pub const MAX_STEP: f64 = 1e-3;

const fn param(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    start: f64,
    min_allowed: bool,
    tunable: bool,
) -> Param {
    Param {
        name,
        unit,
        display_unit: None,
        description,
        start,
        min: Some(0.0),
        min_allowed,
        tunable,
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
        false,
        true,
    ),
    param(
        "C_hull",
        "",
        "Drag coefficient of the hull (on its frontal area)",
        0.3,
        true,
        true,
    ),
    param(
        "A_hull",
        "m2",
        "Frontal area of the hull",
        0.004,
        true,
        true,
    ),
    param(
        "rho_w",
        "kg/m3",
        "Density of the water",
        1000.0,
        false,
        true,
    ),
    Param {
        min: None,
        ..param(
            "U_start",
            "m/s",
            "Swimming speed at the start",
            0.0,
            true,
            false,
        )
    },
];

/// The outputs besides the states, in the order of `Role::Output`.
pub const OUTPUTS: [&str; 1] = ["hull_drag"];

fn make_table() -> Table {
    let mut t = Table::new(ModelInfo {
        identifier: IDENTIFIER,
        description:
            "A hull in surge: M dU/dt = thrust - 1/2 rho_w C_hull A_hull U |U|, d distance/dt = U"
                .into(),
        variant: 0,
        default_experiment: [0.0, 30.0, 0.001],
    });
    push_params(&mut t, &PARAMS);
    t.push_real(
        "thrust",
        "Thrust on the body along its direction of swimming",
        Role::Input(0),
        INPUT,
        "N",
        Some(0.0),
    );
    t.push_real(
        "swim_speed",
        "Swimming speed U; a state",
        Role::State(0),
        OUTPUT,
        "m/s",
        None,
    );
    t.push_real(
        "distance",
        "Distance swum; a state",
        Role::State(1),
        OUTPUT,
        "m",
        None,
    );
    let d = t.push_real(
        OUTPUTS[0],
        "Drag of the water on the hull, 1/2 rho_w C_hull A_hull U |U|",
        Role::Output(0),
        OUTPUT,
        "N",
        None,
    );
    t.depends(d, Deps::on(0..1, &[]));
    let du = t.push_real(
        "der(swim_speed)",
        "Time derivative of swim_speed",
        Role::Derivative(0),
        LOCAL,
        "m/s2",
        None,
    );
    t.depends(du, Deps::on(0..1, &[0]));
    let dx = t.push_real(
        "der(distance)",
        "Time derivative of distance",
        Role::Derivative(1),
        LOCAL,
        "m/s",
        None,
    );
    t.depends(dx, Deps::on(0..1, &[]));
    t
}

/// The hull's table and GUID (built once).
pub fn table() -> &'static Built {
    static CELL: OnceLock<Built> = OnceLock::new();
    built(&CELL, make_table)
}

/// What fmi2Instantiate needs to serve `Hull.fmu`.
pub fn resolved() -> Resolved {
    let b = table();
    Resolved {
        table: &b.table,
        guid: b.guid.clone(),
        make: Box::new(|_kind: Kind| Ok(Box::new(HullModel::default()) as Box<dyn FmuModel>)),
        resources: None,
        notes: Vec::new(),
    }
}

/// The hull behind one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct HullModel {
    params: [f64; 5],
    thrust: f64,
    /// Swimming speed [m/s] and distance [m].
    x: [f64; 2],
    t: f64,
}

impl Default for HullModel {
    fn default() -> Self {
        let params = starts(&PARAMS);
        HullModel {
            x: [params[4], 0.0],
            params,
            thrust: 0.0,
            t: 0.0,
        }
    }
}

impl HullModel {
    /// The drag coefficient k of `drag = k U |U|` [kg/m].
    fn k(&self) -> f64 {
        let [_, c, a, rho, _] = self.params;
        0.5 * rho * c * a
    }

    /// The hull's drag at speed `u` [N].
    pub fn drag(&self, u: f64) -> f64 {
        self.k() * u * u.abs()
    }

    /// The state derivative at `x`.
    fn rate(&self, x: [f64; 2]) -> [f64; 2] {
        [(self.thrust - self.drag(x[0])) / self.params[0], x[0]]
    }
}

impl FmuModel for HullModel {
    fn reset(&mut self) -> FmiResult {
        *self = HullModel::default();
        Ok(())
    }

    fn time(&self) -> f64 {
        self.t
    }

    fn set_time(&mut self, t: f64) -> FmiResult {
        self.t = t;
        Ok(())
    }

    fn initialize(&mut self) -> FmiResult<String> {
        self.x = [self.params[4], 0.0];
        Ok(format!("swim_speed = {}", self.x[0]))
    }

    fn get_real(&mut self, v: &Variable) -> FmiResult<f64> {
        Ok(match v.role {
            Role::Param(k) => self.params[k],
            Role::Input(_) => self.thrust,
            Role::State(i) => self.x[i],
            Role::Derivative(i) => self.rate(self.x)[i],
            Role::Output(_) => self.drag(self.x[0]),
        })
    }

    fn set_reals(&mut self, values: &[(&Variable, f64)], in_setup: bool) -> FmiResult {
        let mut thrust = [self.thrust];
        self.params = set_batch(&PARAMS, &self.params, values, &mut thrust)?;
        self.thrust = thrust[0];
        if in_setup {
            self.x[0] = self.params[4];
        }
        Ok(())
    }

    fn states(&mut self, out: &mut [f64]) -> FmiResult {
        out.copy_from_slice(&self.x);
        Ok(())
    }

    fn set_states(&mut self, x: &[f64]) -> FmiResult {
        self.x.copy_from_slice(x);
        Ok(())
    }

    fn derivatives(&mut self, out: &mut [f64]) -> FmiResult {
        out.copy_from_slice(&self.rate(self.x));
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> FmiResult {
        let n = (h / MAX_STEP).ceil().max(1.0);
        let dt = h / n;
        let mut x = self.x;
        let axpy = |x: [f64; 2], a: f64, d: [f64; 2]| [x[0] + a * d[0], x[1] + a * d[1]];
        for _ in 0..n as u64 {
            let k1 = self.rate(x);
            let k2 = self.rate(axpy(x, dt / 2.0, k1));
            let k3 = self.rate(axpy(x, dt / 2.0, k2));
            let k4 = self.rate(axpy(x, dt, k3));
            for i in 0..2 {
                x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(FmiError::error(format!(
                "the simulation cannot go on in the step {t} -> {}: {} = {} is not finite (thrust {}); the state stays at t = {t}",
                t + h,
                ["swim_speed", "distance"][i],
                x[i],
                self.thrust
            )));
        }
        self.x = x;
        self.t = t + h;
        log.event(|| format!("step {t} -> {} done", self.t));
        Ok(())
    }

    fn save(&mut self) -> FmiResult<Vec<u8>> {
        let mut w = Writer::default();
        w.vec(&self.params);
        w.f64(self.thrust);
        w.vec(&self.x);
        w.f64(self.t);
        Ok(w.0)
    }

    fn check_saved(&self, bytes: &[u8]) -> FmiResult {
        self.clone().restore(bytes)
    }

    fn restore(&mut self, bytes: &[u8]) -> FmiResult {
        let mut r = Reader(bytes);
        let params = r.vec(PARAMS.len())?;
        let thrust = r.finite("thrust")?;
        let x = r.vec(2)?;
        let t = r.finite("t")?;
        r.end()?;
        if params.len() != PARAMS.len() || x.len() != 2 {
            return Err(FmiError::error(
                "serialized FMU state of another hull layout",
            ));
        }
        for (p, v) in PARAMS.iter().zip(&params) {
            if !v.is_finite() {
                return Err(FmiError::error(format!(
                    "serialized FMU state: {} = {v} is not finite",
                    p.name
                )));
            }
            p.check(*v)?;
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(FmiError::error(
                "serialized FMU state: a state is not finite",
            ));
        }
        self.params.copy_from_slice(&params);
        self.thrust = thrust;
        self.x.copy_from_slice(&x);
        self.t = t;
        Ok(())
    }

    /// Exact: d der(U) = (d thrust - 2 k |U| dU) / M, d der(distance) = dU, d hull_drag =
    /// 2 k |U| dU, d state = its seed.
    fn directional_derivative(
        &mut self,
        unknowns: &[&Variable],
        knowns: &[&Variable],
        dv: &[f64],
        out: &mut [f64],
    ) -> FmiResult {
        let (mut dx, mut dthrust) = ([0.0; 2], 0.0);
        for (v, d) in knowns.iter().zip(dv) {
            match v.role {
                Role::State(i) => dx[i] += d,
                _ => dthrust += d,
            }
        }
        let ddrag = 2.0 * self.k() * self.x[0].abs() * dx[0];
        for (o, v) in out.iter_mut().zip(unknowns) {
            *o = match v.role {
                Role::Derivative(0) => (dthrust - ddrag) / self.params[0],
                Role::Derivative(_) => dx[0],
                Role::State(i) => dx[i],
                _ => ddrag,
            };
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    }

    /// Constant thrust T from rest: U(t) = sqrt(T/k) tanh(t sqrt(T k) / M), distance =
    /// (M/k) ln cosh(t sqrt(T k) / M).
    #[test]
    fn a_step_matches_the_closed_form_under_constant_thrust() {
        let mut m = HullModel::default();
        let thrust = 0.004;
        m.set_reals(&[(v("thrust"), thrust)], false).unwrap();
        let log = crate::fmi2::instance::Log::quiet();
        let mut t = 0.0;
        for _ in 0..400 {
            m.do_step(t, 0.025, &log).unwrap();
            t = m.time();
        }
        let k = 0.5 * 1000.0 * 0.3 * 0.004;
        let s = (thrust * k).sqrt() / 0.4;
        let u = (thrust / k).sqrt() * (s * t).tanh();
        let x = 0.4 / k * (s * t).cosh().ln();
        assert!((t - 10.0).abs() < 1e-12);
        assert!((m.x[0] / u - 1.0).abs() < 1e-10, "{} vs {u}", m.x[0]);
        assert!((m.x[1] / x - 1.0).abs() < 1e-10, "{} vs {x}", m.x[1]);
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
    fn directional_derivatives_match_differences() {
        let mut m = HullModel::default();
        m.set_states(&[0.07, 1.0]).unwrap();
        m.set_reals(&[(v("thrust"), 0.003)], false).unwrap();
        let unknowns = [v("der(swim_speed)"), v("der(distance)"), v("hull_drag")];
        let mut exact = [0.0; 3];
        m.directional_derivative(&unknowns, &[v("swim_speed")], &[1.0], &mut exact)
            .unwrap();
        let h = 1e-6;
        let f = |u: f64, m: &HullModel| {
            let r = m.rate([u, 1.0]);
            [r[0], r[1], m.drag(u)]
        };
        let (a, b) = (f(0.07 + h, &m), f(0.07 - h, &m));
        for i in 0..3 {
            let fd = (a[i] - b[i]) / (2.0 * h);
            assert!((exact[i] - fd).abs() < 1e-8, "{i}: {} vs {fd}", exact[i]);
        }
        let mut dthrust = [0.0; 1];
        m.directional_derivative(&unknowns[..1], &[v("thrust")], &[1.0], &mut dthrust)
            .unwrap();
        assert_eq!(dthrust[0], 1.0 / 0.4);
    }
}
