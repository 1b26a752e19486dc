//! The film's joint rates: the consistent solve of the massless film's rate equations.
//!
//! With the fin's state known, the film rates u minimise the strictly convex
//! `Phi(u) = 1/2 b |u|^2 + kappa . u + sum_drag (c/3) max(0, a.u)^3
//!          + sum_contact 1/(2 B_p) max(0, K_p D + B_p (d.u + e))^2`
//! under the closure constraint `G u = -beta g`. Its stationarity conditions are the rate
//! equations `B u + K tan(Dtheta/2) = tau(u) + G^T lambda`, so the minimiser is the unique
//! solution. Newton on the KKT system, started from a feasible warm start, with a backtracking
//! line search on Phi, converges from anywhere.
//!
//! Every term acts through a *row*: a linear map from u to a point's normal speed (a link's
//! outward speed for drag, the penetration rate for a contact). Rows are supported on a
//! prefix of one chain's joints.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::fmt;

/// What a row stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// One-sided quadratic drag on a link: value = outward normal speed [m/s].
    Drag,
    /// Penalty contact at a joint: value = penetration rate dD/dt [m/s].
    Contact,
}

/// The rate solve failed.
#[derive(Debug, Clone, PartialEq)]
pub enum RateError {
    /// Newton did not reach the tolerance in the iteration budget.
    NotConverged {
        /// Iterations taken.
        iterations: usize,
        /// Last step size, max |du| [rad/s].
        step: f64,
    },
    /// A non-finite number appeared (the state or a parameter is out of range).
    NonFinite,
    /// The Hessian lost positive definiteness (only possible with non-positive damping).
    NotPositiveDefinite,
    /// The closure Jacobian is singular (the loop is folded flat).
    SingularClosure,
}

impl fmt::Display for RateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RateError::NotConverged { iterations, step } => write!(
                f,
                "film rate solve did not converge in {iterations} Newton iterations (last step {step:e} rad/s)"
            ),
            RateError::NonFinite => write!(f, "film rate solve met a non-finite value"),
            RateError::NotPositiveDefinite => write!(f, "film rate Hessian is not positive definite"),
            RateError::SingularClosure => write!(f, "film closure Jacobian is singular"),
        }
    }
}

impl std::error::Error for RateError {}

/// Largest number of Newton iterations before the solve is declared failed.
pub const MAX_ITERATIONS: usize = 60;
/// Newton stops after a full step no larger than this, relative to (1 + max |u|).
pub const STEP_TOL: f64 = 1e-10;

/// The rate problem at one configuration and its solution. Reused between evaluations: the
/// previous solution is the next warm start, and no buffer is reallocated once sized.
#[derive(Debug, Clone)]
pub struct RateSolver {
    nj: usize,
    /// Joint damping b (every joint) [N m s/rad].
    pub b: f64,
    /// Drag factor c [kg/m].
    pub drag_c: f64,
    /// Contact damping B_p [N s/m].
    pub bp: f64,
    /// Elastic joint torques K tan(Dtheta/2) [N m].
    pub kappa: Vec<f64>,
    /// Closure Jacobian G, 3 x nj row-major.
    pub g: Vec<f64>,
    /// Closure right-hand side -beta g [m/s, m/s, rad/s].
    pub rhs: [f64; 3],
    /// Row coefficients, `n_rows x nj` row-major, zero outside `[lo, hi)`.
    pub rows: Vec<f64>,
    /// Kind of each row.
    pub kind: Vec<RowKind>,
    /// Support start of each row.
    pub lo: Vec<usize>,
    /// Support end (exclusive) of each row.
    pub hi: Vec<usize>,
    /// Constant part of each row's value (the fin's share of dD/dt; 0 for drag) [m/s].
    pub offset: Vec<f64>,
    /// K_p D of each contact row (0 for drag) [N].
    pub kpd: Vec<f64>,
    n_rows: usize,
    /// Solution: joint rates u [rad/s]; on entry, the warm start.
    pub u: DVector<f64>,
    /// Multipliers mu of `grad Phi + G^T mu = 0`; the physical closure reaction is -mu.
    pub mu: [f64; 3],
    /// Row values at the solution (outward speed or dD/dt) [m/s].
    pub value: Vec<f64>,
    /// Row forces at the solution: drag force magnitude, or contact normal force [N].
    pub force: Vec<f64>,
    /// Newton iterations of the last solve.
    pub iterations: usize,
    // scratch
    hess: DMatrix<f64>,
    x: DMatrix<f64>,
    grad: DVector<f64>,
    y: DVector<f64>,
    du: DVector<f64>,
    dz: Vec<f64>,
}

impl RateSolver {
    /// A solver for `nj` joints with room for `max_rows` rows; the warm start is zero.
    pub fn new(nj: usize, max_rows: usize) -> Self {
        RateSolver {
            nj,
            b: 0.0,
            drag_c: 0.0,
            bp: 0.0,
            kappa: vec![0.0; nj],
            g: vec![0.0; 3 * nj],
            rhs: [0.0; 3],
            rows: vec![0.0; max_rows * nj],
            kind: vec![RowKind::Drag; max_rows],
            lo: vec![0; max_rows],
            hi: vec![0; max_rows],
            offset: vec![0.0; max_rows],
            kpd: vec![0.0; max_rows],
            n_rows: 0,
            u: DVector::zeros(nj),
            mu: [0.0; 3],
            value: vec![0.0; max_rows],
            force: vec![0.0; max_rows],
            iterations: 0,
            hess: DMatrix::zeros(nj, nj),
            x: DMatrix::zeros(nj, 3),
            grad: DVector::zeros(nj),
            y: DVector::zeros(nj),
            du: DVector::zeros(nj),
            dz: vec![0.0; max_rows],
        }
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.nj
    }

    /// Removes all rows.
    pub fn clear_rows(&mut self) {
        self.n_rows = 0;
    }

    /// Number of rows.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// Appends a row supported on `[lo, hi)` and returns its coefficients to fill (zeroed).
    pub fn push_row(
        &mut self,
        kind: RowKind,
        lo: usize,
        hi: usize,
        offset: f64,
        kpd: f64,
    ) -> &mut [f64] {
        let r = self.n_rows;
        assert!(r < self.kind.len(), "rate solver row capacity exceeded");
        self.n_rows += 1;
        self.kind[r] = kind;
        self.lo[r] = lo;
        self.hi[r] = hi;
        self.offset[r] = offset;
        self.kpd[r] = kpd;
        let row = &mut self.rows[r * self.nj..(r + 1) * self.nj];
        row.fill(0.0);
        row
    }

    fn row(&self, r: usize) -> &[f64] {
        &self.rows[r * self.nj + self.lo[r]..r * self.nj + self.hi[r]]
    }

    fn row_dot(&self, r: usize, v: &DVector<f64>) -> f64 {
        let lo = self.lo[r];
        self.row(r)
            .iter()
            .zip(&v.as_slice()[lo..self.hi[r]])
            .map(|(a, b)| a * b)
            .sum()
    }

    /// Value of the non-quadratic part of Phi for row values `z` (with offsets included).
    fn row_energy(&self, r: usize, z: f64) -> f64 {
        match self.kind[r] {
            RowKind::Drag => {
                let zp = z.max(0.0);
                self.drag_c / 3.0 * zp * zp * zp
            }
            RowKind::Contact => {
                let f = (self.kpd[r] + self.bp * z).max(0.0);
                f * f / (2.0 * self.bp)
            }
        }
    }

    /// Force of a row at value `z`, and its Hessian weight (d force / d z).
    fn row_force(&self, r: usize, z: f64) -> (f64, f64) {
        match self.kind[r] {
            RowKind::Drag => {
                let zp = z.max(0.0);
                (self.drag_c * zp * zp, 2.0 * self.drag_c * zp)
            }
            RowKind::Contact => {
                let f = (self.kpd[r] + self.bp * z).max(0.0);
                (f, if f > 0.0 { self.bp } else { 0.0 })
            }
        }
    }

    fn g_dot(&self, i: usize, v: &[f64]) -> f64 {
        self.g[i * self.nj..(i + 1) * self.nj]
            .iter()
            .zip(v)
            .map(|(a, b)| a * b)
            .sum()
    }

    /// Makes the warm start satisfy the closure constraint exactly (minimal change).
    fn make_feasible(&mut self) -> Result<(), RateError> {
        let nj = self.nj;
        let mut m = Matrix3::zeros();
        for i in 0..3 {
            for j in 0..3 {
                m[(i, j)] = self.g_dot(i, &self.g[j * nj..(j + 1) * nj]);
            }
        }
        let r = Vector3::from_fn(|i, _| self.g_dot(i, self.u.as_slice()) - self.rhs[i]);
        let y = m.lu().solve(&r).ok_or(RateError::SingularClosure)?;
        for j in 0..nj {
            self.u[j] -= (0..3).map(|i| self.g[i * nj + j] * y[i]).sum::<f64>();
        }
        Ok(())
    }

    /// Solves for the rates. On success `u`, `mu`, `value` and `force` hold the solution.
    pub fn solve(&mut self) -> Result<(), RateError> {
        let nj = self.nj;
        if !self.u.iter().all(|v| v.is_finite()) {
            self.u.fill(0.0);
        }
        self.make_feasible()?;
        for it in 1..=MAX_ITERATIONS {
            self.iterations = it;
            // Gradient, Phi and Hessian at u.
            let u = &self.u;
            let uu = u.dot(u);
            let ku: f64 = self.kappa.iter().zip(u.iter()).map(|(a, b)| a * b).sum();
            let mut phi = 0.5 * self.b * uu + ku;
            for j in 0..nj {
                self.grad[j] = self.b * u[j] + self.kappa[j];
            }
            self.hess.fill(0.0);
            for j in 0..nj {
                self.hess[(j, j)] = self.b;
            }
            for r in 0..self.n_rows {
                let z = self.row_dot(r, &self.u) + self.offset[r];
                self.value[r] = z;
                phi += self.row_energy(r, z);
                let (f, w) = self.row_force(r, z);
                self.force[r] = f;
                let (lo, hi) = (self.lo[r], self.hi[r]);
                let row = &self.rows[r * nj..(r + 1) * nj];
                for (g, a) in self.grad.as_mut_slice()[lo..hi]
                    .iter_mut()
                    .zip(&row[lo..hi])
                {
                    *g += f * a;
                }
                if w > 0.0 {
                    // Lower triangle only: Cholesky reads no more.
                    for c in lo..hi {
                        let wc = w * row[c];
                        let col = &mut self.hess.as_mut_slice()[c * nj..(c + 1) * nj];
                        for (h, a) in col[c..hi].iter_mut().zip(&row[c..hi]) {
                            *h += wc * a;
                        }
                    }
                }
            }
            if !phi.is_finite() || !self.grad.iter().all(|g| g.is_finite()) {
                return Err(RateError::NonFinite);
            }
            // Newton direction on the constraint's null space:
            // H du + G^T mu = -grad, G du = 0.
            let hess = std::mem::replace(&mut self.hess, DMatrix::zeros(0, 0));
            let Some(chol) = nalgebra::linalg::Cholesky::new(hess) else {
                self.hess = DMatrix::zeros(nj, nj);
                return Err(RateError::NotPositiveDefinite);
            };
            self.y.copy_from(&self.grad);
            chol.solve_mut(&mut self.y);
            for i in 0..3 {
                for j in 0..nj {
                    self.x[(j, i)] = self.g[i * nj + j];
                }
            }
            chol.solve_mut(&mut self.x);
            self.hess = chol.unpack();
            let mut s = Matrix3::zeros();
            let mut gy = Vector3::zeros();
            for i in 0..3 {
                gy[i] = self.g_dot(i, self.y.as_slice());
                for k in 0..3 {
                    s[(i, k)] = self.g_dot(i, self.x.column(k).as_slice());
                }
            }
            let mu = s.lu().solve(&(-gy)).ok_or(RateError::SingularClosure)?;
            for j in 0..nj {
                self.du[j] = -self.y[j] - (0..3).map(|k| self.x[(j, k)] * mu[k]).sum::<f64>();
            }
            self.mu = [mu[0], mu[1], mu[2]];
            let step = self.du.amax();
            if !step.is_finite() {
                return Err(RateError::NonFinite);
            }
            let scale = 1.0 + self.u.amax();
            if step <= STEP_TOL * scale {
                self.u += &self.du;
                self.finish();
                return Ok(());
            }
            // Backtracking line search on Phi along du.
            let slope = self.grad.dot(&self.du);
            let udu = self.u.dot(&self.du);
            let dudu = self.du.dot(&self.du);
            let kdu: f64 = self
                .kappa
                .iter()
                .zip(self.du.iter())
                .map(|(a, b)| a * b)
                .sum();
            for r in 0..self.n_rows {
                self.dz[r] = self.row_dot(r, &self.du);
            }
            let mut t = 1.0;
            loop {
                let mut phi_t = 0.5 * self.b * (uu + 2.0 * t * udu + t * t * dudu) + ku + t * kdu;
                for r in 0..self.n_rows {
                    phi_t += self.row_energy(r, self.value[r] + t * self.dz[r]);
                }
                // The slack absorbs rounding in Phi once the decrease is at machine precision.
                if phi_t <= phi + 1e-4 * t * slope + 1e-15 * phi.abs() {
                    break;
                }
                t *= 0.5;
                if t < 1e-12 {
                    return Err(RateError::NotConverged {
                        iterations: it,
                        step,
                    });
                }
            }
            self.u.axpy(t, &self.du, 1.0);
            if t == 1.0 && step <= 1e3 * STEP_TOL * scale && !self.activity_changed() {
                // Quadratic convergence: the next step would be far below the tolerance.
                self.finish();
                return Ok(());
            }
        }
        Err(RateError::NotConverged {
            iterations: MAX_ITERATIONS,
            step: self.du.amax(),
        })
    }

    /// True if a full step along du switches a row between its smooth pieces (drag on/off,
    /// contact force clipped or not), where Newton's local model was not the function's.
    fn activity_changed(&self) -> bool {
        (0..self.n_rows).any(|r| {
            let (z0, z1) = (self.value[r], self.value[r] + self.dz[r]);
            match self.kind[r] {
                RowKind::Drag => (z0 > 0.0) != (z1 > 0.0),
                RowKind::Contact => {
                    (self.kpd[r] + self.bp * z0 > 0.0) != (self.kpd[r] + self.bp * z1 > 0.0)
                }
            }
        })
    }

    /// Row values and forces at the final u.
    fn finish(&mut self) {
        for r in 0..self.n_rows {
            let z = self.row_dot(r, &self.u) + self.offset[r];
            self.value[r] = z;
            self.force[r] = self.row_force(r, z).0;
        }
    }
}
