//! `State`: what the integrator advances: `[theta, omega, film joint angles (2n+1)]`.

use super::dynamics::Model;
use super::film::project_closure;

/// The state vector, owned.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// `[theta (rad), omega (rad/s), q_1 .. q_(2n+1) (rad)]`, film joints right chain first.
    pub y: Vec<f64>,
}

/// Named access to a state slice.
#[derive(Debug, Clone, Copy)]
pub struct StateRef<'a>(&'a [f64]);

impl<'a> StateRef<'a> {
    /// Fin angle [rad].
    pub fn theta(&self) -> f64 {
        self.0[0]
    }
    /// Fin rate [rad/s].
    pub fn omega(&self) -> f64 {
        self.0[1]
    }
    /// Film joint angles (relative) [rad].
    pub fn film(&self) -> &'a [f64] {
        &self.0[2..]
    }
}

/// Tolerance of the initial projection onto the closure manifold [m].
pub const PROJECTION_TOL: f64 = 1e-13;

impl State {
    /// Named access to a state slice.
    pub fn view(y: &[f64]) -> StateRef<'_> {
        StateRef(y)
    }

    /// The initial state: the fin at `theta_start`/`omega_start`, the film at its rest angles
    /// projected onto the closure manifold (minimal-norm correction).
    pub fn initial(model: &Model) -> Self {
        let p = &model.params;
        let mut q = model.film.rest.clone();
        project_closure(&model.film, &mut q, PROJECTION_TOL);
        let mut y = Vec::with_capacity(2 + q.len());
        y.push(p.theta_start);
        y.push(p.omega_start);
        y.extend_from_slice(&q);
        State { y }
    }
}
