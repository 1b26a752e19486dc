//! The film's joint rates: the consistent solve of the massless film's rate equations.
//!
//! With the fin's state known, the film rates u minimise the strictly convex
//! `Phi(u) = 1/2 b |u|^2 + kappa . u + sum_drag (c/3) max(0, a.u + e)^3
//!          + sum_contact 1/(2 B_p) max(0, K_p D + B_p (a.u + e))^2`
//! under the closure constraint `G u = -beta g`. Its stationarity conditions are the rate
//! equations `B u + K tan(Dtheta/2) = tau(u) + G^T lambda`, so the minimiser is the unique
//! solution. Newton on the KKT system, started from a feasible warm start, with a backtracking
//! line search on Phi, converges from anywhere.
//!
//! Every term acts through a *row* `a`: the normal speed of a point p along a direction n,
//! carried by the joints `0..=k` of one chain, `a.u = sum_j u_j (p - P_j) x n`. Each entry is
//! `phi_j . psi` with the joint's features `phi_j = (1, P_jx, P_jy)` and the row's
//! `psi = (p x n, -n_y, n_x)`. So the Hessian `b I + sum w a a^T` is, per chain, the mass
//! matrix of a serial chain whose link k carries the 3x3 "inertia" `sum w psi psi^T` of the
//! rows ending there: the articulated-body recursion factors it in O(n) (backward pass of
//! 3x3 articulated matrices, forward pass for each right-hand side), and the closure's 3x3
//! system is solved once per Newton iteration. The dense Cholesky of the same Hessian is kept
//! as the oracle (`RateSolver::dense`).

use super::chain::{add, mul, sub, ChainPair, L2};
use super::contact::Penalty;
use super::drag::{drag_force, drag_potential, drag_slope};
use nalgebra::{DMatrix, DVector};
use std::fmt;

/// What a row stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// One-sided quadratic drag on a link: value = outward normal speed [m/s].
    Drag,
    /// Penalty contact at a joint: value = penetration rate dD/dt [m/s].
    Contact,
}

/// One term of the rate problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// Drag or contact.
    pub kind: RowKind,
    /// Last joint (film indexing) of the support, which runs from its chain's first joint;
    /// `None` for a row no joint rate moves (a base joint's contact).
    pub last: Option<usize>,
    /// Row features `psi`: entry j of the row is `phi_j . psi`.
    pub psi: [f64; 3],
    /// Constant part of the row's value (the fin's share of dD/dt; for drag, the water's
    /// stream seen along the link's normal, `-U n_out,y`, 0 in still water) [m/s].
    pub offset: f64,
    /// Penetration D of a contact row (0 for drag) [m].
    pub depth: f64,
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
            RateError::NotPositiveDefinite => {
                write!(f, "film rate Hessian is not positive definite")
            }
            RateError::SingularClosure => write!(f, "film closure Jacobian is singular"),
        }
    }
}

impl std::error::Error for RateError {}

/// Largest number of Newton iterations before the solve is declared failed.
pub const MAX_ITERATIONS: usize = 60;
/// Newton stops after a full step no larger than this, relative to (1 + max |u|).
pub const STEP_TOL: f64 = 1e-10;
/// Simplified-Newton steps (with the last factorisation) taken after a full Newton step, and
/// then one more that only checks convergence, before the Hessian is factored again.
pub const MAX_CHORD_STEPS: usize = 3;
/// A simplified-Newton step is followed by another only if it is at most this fraction of the
/// step before it (the iteration contracts fast: the Hessian has hardly moved).
pub const CHORD_CONTRACTION: f64 = 0.1;
/// Newton also stops when its decrement computed as `-grad . du` and as `du^T H du` differ by
/// more than this fraction of the latter: the two agree to rounding for any step that is not
/// itself rounding noise, so a disagreement is a round-off floor (the gradient's terms cancel
/// to rounding and so does the step), where no further step can improve the rates.
pub const DECREMENT_AGREEMENT: f64 = 0.5;

#[inline]
fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `max |v_i|` (0 for an empty slice), NaN if any entry is NaN.
#[inline]
fn amax(v: &[f64]) -> f64 {
    // Branch-free (a max instruction and an unordered compare an entry), NaN kept apart, in
    // two lanes (the max is exact in any order).
    let (mut m, mut nan) = ([0.0f64; 2], [false; 2]);
    let pairs = v.chunks_exact(2);
    let last = pairs.remainder().first().map_or(0.0, |x| x.abs());
    for pair in pairs {
        for l in 0..2 {
            let a = pair[l].abs();
            m[l] = if a > m[l] { a } else { m[l] };
            nan[l] |= a.is_nan();
        }
    }
    let m = if m[1] > m[0] { m[1] } else { m[0] };
    if nan[0] | nan[1] | last.is_nan() {
        f64::NAN
    } else if last > m {
        last
    } else {
        m
    }
}

/// Every entry finite, with one branch for the whole slice rather than one an entry: `0 x`
/// is 0 for a finite x and NaN for an infinity or a NaN, and a NaN survives every sum. Two
/// sums, of the even and the odd entries, so that they pair into packed adds.
#[inline]
pub(crate) fn all_finite(v: &[f64]) -> bool {
    let mut acc = [0.0f64; 2];
    let mut pairs = v.chunks_exact(2);
    for p in &mut pairs {
        acc[0] += 0.0 * p[0];
        acc[1] += 0.0 * p[1];
    }
    let tail: f64 = pairs.remainder().iter().map(|x| 0.0 * x).sum();
    acc[0] + acc[1] + tail == 0.0
}

/// A symmetric 3x3 matrix by its upper triangle `[m00, m01, m02, m11, m12, m22]`.
type Sym3 = [f64; 6];

/// The `L D L^T` factorisation of a symmetric positive definite 3x3 matrix, as
/// `[1/d0, l10, l20, 1/d1, l21, 1/d2]`; `None` where a pivot is not positive and finite (the
/// matrix is singular or indefinite to rounding).
fn ldl3(m: &Sym3) -> Option<Sym3> {
    let pivot = |d: f64| (d > 0.0 && d.is_finite()).then(|| 1.0 / d);
    let d0 = m[0];
    let i0 = pivot(d0)?;
    let (l10, l20) = (m[1] * i0, m[2] * i0);
    let d1 = m[3] - l10 * m[1];
    let i1 = pivot(d1)?;
    let l21 = (m[4] - l20 * m[1]) * i1;
    let d2 = m[5] - l20 * m[2] - l21 * l21 * d1;
    let i2 = pivot(d2)?;
    Some([i0, l10, l20, i1, l21, i2])
}

/// Solves `m x = b` with the factorisation of [`ldl3`].
fn ldl3_solve(f: &Sym3, b: [f64; 3]) -> [f64; 3] {
    let [i0, l10, l20, i1, l21, i2] = *f;
    // L z = b, then L^T x = D^-1 z.
    let z1 = b[1] - l10 * b[0];
    let z2 = b[2] - l20 * b[0] - l21 * z1;
    let x2 = z2 * i2;
    let x1 = z1 * i1 - l21 * x2;
    let x0 = b[0] * i0 - l10 * x1 - l20 * x2;
    [x0, x1, x2]
}

/// The rate problem at one configuration and its solution. Reused between evaluations: the
/// previous solution is the next warm start, and no buffer is reallocated once sized.
///
/// The problem is set and the solution read in film indexing (one entry a joint, one a row).
/// Inside a solve every joint quantity lives in the two chains' lanes ([`super::chain::Lanes`]: the right
/// chain in lane 0, the left in lane 1, `[f64; 2]` a position), as the factorisation's do, so
/// that each pass over the joints is one pass over positions with packed arithmetic for both
/// chains, and the solves take and give their columns without a copy into film order. Each
/// lane's arithmetic is the film-order recursion's, and sums over all joints are taken in
/// film order: the bits are those of the film-order passes.
#[derive(Debug, Clone)]
pub struct RateSolver {
    /// Use the dense Cholesky (the test oracle) instead of the O(n) chain recursion.
    pub dense: bool,
    /// Joint damping b (every joint) [N m s/rad].
    pub b: f64,
    /// Drag factor c [kg/m].
    pub drag_c: f64,
    /// The contact rows' penalty law.
    pub penalty: Penalty,
    /// Elastic joint torques K tan(Dtheta/2) [N m].
    pub kappa: Vec<f64>,
    /// Joint features `phi_j = (1, P_jx, P_jy)` from the joint positions.
    pub phi: Vec<[f64; 3]>,
    /// Closure Jacobian G, 3 x nj row-major.
    pub g: Vec<f64>,
    /// Closure right-hand side -beta g [m/s, m/s, rad/s].
    pub rhs: [f64; 3],
    /// The rows.
    pub rows: Vec<Row>,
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
    /// Newton iterations of every solve since construction.
    pub total_iterations: u64,
    /// Simplified-Newton steps (solves with an earlier factorisation) of every solve since
    /// construction.
    pub total_chord_steps: u64,
    /// Factorisations of the Hessian since construction.
    pub total_factorisations: u64,
    /// Solves since construction.
    pub total_solves: u64,
    /// Rows of every solve since construction (links and touching joints).
    pub total_rows: u64,
    // scratch
    /// The rows `0..lead` are the joints' own drag rows: row r is a drag row ending at joint
    /// r (the film's links, as the evaluation pushes them first). They live in lanes, at
    /// their joints' positions (`own_*`), and the passes over the joints take them on the
    /// way, without a slot, a scatter or a branch. The rows after them go through `slot`.
    lead: usize,
    /// Per row from `lead` on, the lane position `(k, l)` of its last joint, or `(len, 0)`
    /// for a row no joint rate moves (the zero prefix past the joints, and a bucket nothing
    /// reads). Set with `lead` at the start of every solve (and by
    /// [`RateSolver::objective`]).
    slot: Vec<(usize, usize)>,
    /// The factorisation is the one of [`RateSolver::prepare_tangent`] at the solution.
    tangent_ready: bool,
    /// `H^-1 G^T` (in the chains' lanes, or the dense oracle's `rhs4`) and the Schur
    /// complement's factorisation (`schur`) are those of the current factorisation of H.
    kkt_ready: bool,
    /// The later rows' (from `lead`) Hessian weights of the factorisation, force slopes at
    /// the current rates (the next factorisation's weights) and rates along the step, by row.
    weight: Vec<f64>,
    slope: Vec<f64>,
    dz: Vec<f64>,
    /// In lanes: `kappa`, the rates, the gradient of Phi and the step.
    l_kappa: Vec<L2>,
    l_u: Vec<L2>,
    l_grad: Vec<L2>,
    l_du: Vec<L2>,
    /// Lanes for the columns of [`RateSolver::objective`] and [`RateSolver::solve_tangent`].
    l_v: Vec<L2>,
    /// The joints' own drag rows in lanes: features and offsets, then values, rates along
    /// the step, forces, force slopes and Hessian weights as above (all zero at a joint
    /// without one, and at padding).
    own_psi: Vec<[L2; 3]>,
    own_offset: Vec<L2>,
    own_value: Vec<L2>,
    own_dz: Vec<L2>,
    own_force: Vec<L2>,
    own_slope: Vec<L2>,
    own_weight: Vec<L2>,
    /// Prefix sums `sum_{i<=k} v_i phi_i` and the later rows' `sum f psi` by last joint, in
    /// lanes, one position past the joints (kept zero).
    prefix: Vec<[L2; 3]>,
    bucket: Vec<[L2; 3]>,
    /// The Hessian's factorisation, both chains side by side.
    chains: ChainPair,
    /// Film-order scratch: the dense oracle's and the tangent's columns.
    film: Vec<f64>,
    /// The dense oracle's solves: `[H^-1 r1, H^-1 G^T]` and one column.
    rhs4: Vec<[f64; 4]>,
    rhs1: Vec<[f64; 1]>,
    /// `L D L^T` of the Schur complement `G H^-1 G^T` (see [`ldl3`]).
    schur: Sym3,
    hess: DMatrix<f64>,
    dense_rows: Vec<f64>,
}

impl RateSolver {
    /// A solver for `nj` joints whose left chain starts at film index `split`, with room for
    /// `max_rows` rows; the warm start is zero.
    pub fn new(nj: usize, split: usize, max_rows: usize) -> Self {
        let chains = ChainPair::new(nj, split);
        let len = chains.lanes().len();
        let zero = vec![[0.0; 2]; len];
        let zero3 = vec![[[0.0; 2]; 3]; len];
        RateSolver {
            dense: false,
            b: 0.0,
            drag_c: 0.0,
            penalty: Penalty { kp: 0.0, bp: 1.0 },
            kappa: vec![0.0; nj],
            phi: vec![[0.0; 3]; nj],
            g: vec![0.0; 3 * nj],
            rhs: [0.0; 3],
            rows: Vec::with_capacity(max_rows),
            u: DVector::zeros(nj),
            mu: [0.0; 3],
            value: vec![0.0; max_rows],
            force: vec![0.0; max_rows],
            iterations: 0,
            total_iterations: 0,
            total_chord_steps: 0,
            total_factorisations: 0,
            total_solves: 0,
            total_rows: 0,
            lead: 0,
            slot: vec![(0, 0); max_rows],
            tangent_ready: false,
            kkt_ready: false,
            weight: vec![0.0; max_rows],
            slope: vec![0.0; max_rows],
            dz: vec![0.0; max_rows],
            l_kappa: zero.clone(),
            l_u: zero.clone(),
            l_grad: zero.clone(),
            l_du: zero.clone(),
            l_v: zero.clone(),
            own_psi: zero3.clone(),
            own_offset: zero.clone(),
            own_value: zero.clone(),
            own_dz: zero.clone(),
            own_force: zero.clone(),
            own_slope: zero.clone(),
            own_weight: zero,
            prefix: vec![[[0.0; 2]; 3]; len + 1],
            bucket: vec![[[0.0; 2]; 3]; len + 1],
            chains,
            film: vec![0.0; nj],
            rhs4: vec![[0.0; 4]; nj],
            rhs1: vec![[0.0; 1]; nj],
            schur: [0.0; 6],
            hess: DMatrix::zeros(0, 0),
            dense_rows: Vec::new(),
        }
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.chains.lanes().joints
    }

    /// Film index where the left chain starts (the right chain is `0..split`).
    fn split(&self) -> usize {
        self.chains.lanes().split
    }

    /// Removes all rows.
    pub fn clear_rows(&mut self) {
        self.rows.clear();
    }

    /// Appends a row (see [`Row`]); the capacity is fixed at construction.
    pub fn push_row(&mut self, row: Row) {
        assert!(
            self.rows.len() < self.value.len(),
            "rate solver row capacity exceeded"
        );
        self.rows.push(row);
    }

    /// Takes the problem into lanes: `lead`, the later rows' slots, the joint features and
    /// closure (into the chains), `kappa` and the joints' own rows.
    ///
    /// # Panics
    /// If a row's last joint is not a film joint.
    fn load(&mut self) {
        let lanes = self.chains.lanes();
        let (nj, split) = (lanes.joints, lanes.split);
        // The run of the joints' own drag rows from row 0 (row r ending at joint r).
        let lead = self
            .rows
            .iter()
            .enumerate()
            .take_while(|&(r, row)| row.kind == RowKind::Drag && row.last == Some(r) && r < nj)
            .count();
        self.lead = lead;
        let past = (lanes.len(), 0);
        for (s, row) in self.slot[lead..].iter_mut().zip(&self.rows[lead..]) {
            *s = row.last.map_or(past, |k| {
                assert!(k < nj, "row ends at joint {k} of {nj}");
                lanes.place(k)
            });
        }
        self.chains.set_features(&self.phi);
        self.chains.set_closure(&self.g);
        lanes.film_to_lanes(&self.kappa, &mut self.l_kappa);
        // The own rows chain by chain: the right chain's are rows 0..min(lead, split), the
        // left's split..lead; zero features and offsets at the positions past them.
        let own = [
            &self.rows[..lead.min(split)],
            &self.rows[split.min(lead)..lead],
        ];
        for (l, rows) in own.into_iter().enumerate() {
            let (psi, offset) = (&mut self.own_psi, &mut self.own_offset);
            for ((psi, off), row) in psi.iter_mut().zip(offset.iter_mut()).zip(rows) {
                for (p, v) in psi.iter_mut().zip(row.psi) {
                    p[l] = v;
                }
                off[l] = row.offset;
            }
            let n = rows.len();
            for (psi, off) in psi[n..].iter_mut().zip(&mut offset[n..]) {
                for p in psi.iter_mut() {
                    p[l] = 0.0;
                }
                off[l] = 0.0;
            }
        }
    }

    /// The chain (as a film-index range) that joint `j` belongs to.
    fn chain_of(&self, j: usize) -> std::ops::Range<usize> {
        let (split, nj) = (self.split(), self.joints());
        if j < split {
            0..split
        } else {
            split..nj
        }
    }

    /// Entry j of row r (zero outside its support).
    pub fn row_entry(&self, r: usize, j: usize) -> f64 {
        let row = &self.rows[r];
        match row.last {
            Some(last) if j <= last && self.chain_of(last).contains(&j) => {
                dot3(&self.phi[j], &row.psi)
            }
            _ => 0.0,
        }
    }

    /// `acc` plus `term(k, l)` for each of the joints' own rows in row order (film order:
    /// the right chain's, then the left's), as a film-order `sum` adds them.
    #[inline]
    fn own_fold(&self, mut acc: f64, mut term: impl FnMut(usize, usize) -> f64) -> f64 {
        let split = self.split();
        for k in 0..self.lead.min(split) {
            acc += term(k, 0);
        }
        for k in 0..self.lead.saturating_sub(split) {
            acc += term(k, 1);
        }
        acc
    }

    /// The rows' values at the rates, offsets included, into `own_value` and `value`; or,
    /// `along_step`, their rates along the step, without offsets, into `own_dz` and `dz`.
    fn row_values(&mut self, along_step: bool) {
        let phi = self.chains.phi();
        let (own, offsets) = (&self.own_psi, &self.own_offset);
        let rows = (&self.rows[..], self.lead, &self.slot[..]);
        if along_step {
            let (v, own_out, out) = (&self.l_du, &mut self.own_dz, &mut self.dz);
            row_values_into::<false>(phi, own, offsets, v, &mut self.prefix, own_out, rows, out);
        } else {
            let (v, own_out, out) = (&self.l_u, &mut self.own_value, &mut self.value);
            row_values_into::<true>(phi, own, offsets, v, &mut self.prefix, own_out, rows, out);
        }
    }

    /// Phi at the rates `v` (the function the solution minimises; for tests: the solution
    /// must be the smallest value among the rates that satisfy the closure).
    pub fn objective(&mut self, v: &DVector<f64>) -> f64 {
        self.load();
        // The rows' rates along v, as along a step, with the step kept aside.
        let v_lanes = std::mem::take(&mut self.l_v);
        let du = std::mem::replace(&mut self.l_du, v_lanes);
        self.chains
            .lanes()
            .film_to_lanes(v.as_slice(), &mut self.l_du);
        self.row_values(true);
        self.l_v = std::mem::replace(&mut self.l_du, du);
        let mut phi = 0.5 * self.b * v.dot(v)
            + self
                .kappa
                .iter()
                .zip(v.iter())
                .map(|(a, b)| a * b)
                .sum::<f64>();
        let (own_dz, rows) = (&self.own_dz, &self.rows);
        let drag_c = self.drag_c;
        let mut j = 0;
        phi = self.own_fold(phi, |k, l| {
            let z = own_dz[k][l] + rows[j].offset;
            j += 1;
            drag_potential(drag_c, z)
        });
        for r in self.lead..self.rows.len() {
            let row = &self.rows[r];
            phi += self.row_energy(row, self.dz[r] + row.offset);
        }
        phi
    }

    /// Value of the non-quadratic part of Phi for a row value `z` (offset included).
    fn row_energy(&self, row: &Row, z: f64) -> f64 {
        match row.kind {
            RowKind::Drag => drag_potential(self.drag_c, z),
            RowKind::Contact => self.penalty.potential(row.depth, z),
        }
    }

    /// Force of a row at value `z`, and its Hessian weight (d force / d z).
    fn row_force(&self, row: &Row, z: f64) -> (f64, f64) {
        row_law(self.drag_c, self.penalty, row, z)
    }

    /// Makes the warm start satisfy the closure constraint exactly (minimal change).
    fn make_feasible(&mut self) -> Result<(), RateError> {
        let gcol = self.chains.closure();
        // G G^T (its upper triangle) and G u in one pass over the joints, in film order.
        let (mut m, mut gu) = ([0.0; 6], [0.0; 3]);
        for l in 0..2 {
            let n = self.chains.lanes().chain_len(l);
            for (g, uj) in gcol[..n].iter().zip(&self.l_u[..n]) {
                let (a, b, c, uj) = (g[0][l], g[1][l], g[2][l], uj[l]);
                m = [
                    m[0] + a * a,
                    m[1] + a * b,
                    m[2] + a * c,
                    m[3] + b * b,
                    m[4] + b * c,
                    m[5] + c * c,
                ];
                gu = [gu[0] + a * uj, gu[1] + b * uj, gu[2] + c * uj];
            }
        }
        let r = [
            gu[0] - self.rhs[0],
            gu[1] - self.rhs[1],
            gu[2] - self.rhs[2],
        ];
        let y = ldl3_solve(&ldl3(&m).ok_or(RateError::SingularClosure)?, r);
        let y = y.map(|v| [v, v]);
        for (uj, g) in self.l_u.iter_mut().zip(gcol) {
            let d = add(add(mul(g[0], y[0]), mul(g[1], y[1])), mul(g[2], y[2]));
            *uj = sub(*uj, d);
        }
        Ok(())
    }

    /// Factors the Hessian `b I + sum_r weight_r a_r a_r^T`.
    fn factor(&mut self) -> Result<(), RateError> {
        self.total_factorisations += 1;
        self.tangent_ready = false;
        self.kkt_ready = false;
        if self.dense {
            return self.factor_dense();
        }
        self.chains.clear_rows();
        self.chains.add_own_rows(&self.own_psi, &self.own_weight);
        let lead = self.lead;
        for (row, &w) in self.rows[lead..].iter().zip(&self.weight[lead..]) {
            if let (Some(k), true) = (row.last, w > 0.0) {
                self.chains.add_row(k, &row.psi, w);
            }
        }
        self.chains
            .factor(self.b)
            .map_err(|_| RateError::NotPositiveDefinite)
    }

    /// Solves `H x = v` for the N right-hand sides interleaved in `x` (one `[f64; N]` per
    /// joint), in place, with the dense factorisation `l` (the oracle).
    fn solve_dense<const N: usize>(l: &DMatrix<f64>, x: &mut [[f64; N]]) {
        for c in 0..N {
            let mut v = DVector::from_fn(x.len(), |j, _| x[j][c]);
            l.solve_lower_triangular_mut(&mut v);
            l.tr_solve_lower_triangular_mut(&mut v);
            for (r, y) in x.iter_mut().zip(v.iter()) {
                r[c] = *y;
            }
        }
    }

    fn factor_dense(&mut self) -> Result<(), RateError> {
        let nj = self.joints();
        let nr = self.rows.len();
        self.dense_rows.clear();
        self.dense_rows.resize(nr * nj, 0.0);
        for r in 0..nr {
            for j in 0..nj {
                self.dense_rows[r * nj + j] = self.row_entry(r, j);
            }
        }
        let mut h = DMatrix::zeros(nj, nj);
        for j in 0..nj {
            h[(j, j)] = self.b;
        }
        for r in 0..nr {
            let w = self.weight(r);
            if w > 0.0 {
                let a = &self.dense_rows[r * nj..(r + 1) * nj];
                for c in 0..nj {
                    for i in 0..nj {
                        h[(i, c)] += w * a[i] * a[c];
                    }
                }
            }
        }
        let chol = nalgebra::linalg::Cholesky::new(h).ok_or(RateError::NotPositiveDefinite)?;
        self.hess = chol.unpack();
        Ok(())
    }

    /// Solves `(b I + sum_r w_r a_r a_r^T) x = v` in place for given row weights (one per
    /// row): the linear solve inside each Newton iteration, exposed to test the O(n)
    /// recursion against the dense oracle.
    pub fn solve_linear(&mut self, weights: &[f64], v: &mut DVector<f64>) -> Result<(), RateError> {
        self.load();
        self.weight[..weights.len()].copy_from_slice(weights);
        self.own_weight.fill([0.0; 2]);
        for (j, &w) in weights.iter().enumerate().take(self.lead) {
            let (k, l) = self.chains.lanes().place(j);
            self.own_weight[k][l] = w;
        }
        self.factor()?;
        if self.dense {
            for (r, x) in self.rhs1.iter_mut().zip(v.iter()) {
                *r = [*x];
            }
            Self::solve_dense(&self.hess, &mut self.rhs1);
            for (x, r) in v.iter_mut().zip(&self.rhs1) {
                *x = r[0];
            }
        } else {
            self.chains.solve1(v.as_mut_slice());
        }
        Ok(())
    }

    /// Solves for the rates. On success `u`, `mu`, `value` and `force` hold the solution.
    ///
    /// Newton on the KKT system from a feasible start. Each iteration's direction is a
    /// descent direction of the strictly convex Phi on the closure's null space; the step
    /// along it is a line search on the directional derivative `Phi'(t)` (monotone, and free
    /// of the cancellation that makes differences of Phi useless near the solution), which
    /// stops at the line's minimiser or the full step; at a kink of max(0, .), where the
    /// active set would cycle under full steps, it stops at the kink's side of the minimum.
    /// The iteration stops when the Newton step is negligible, or when the Newton decrement
    /// computed as `-grad . du` disagrees with `du^T H du`: the step is then rounding noise (a
    /// round-off floor), and nothing measurable is left to gain. It fails only on a
    /// non-finite number, a singular closure, or [`MAX_ITERATIONS`] without either (never
    /// seen: the tests probe for it).
    pub fn solve(&mut self) -> Result<(), RateError> {
        self.total_solves += 1;
        self.total_rows += self.rows.len() as u64;
        self.tangent_ready = false;
        self.load();
        if all_finite(self.u.as_slice()) {
            self.chains
                .lanes()
                .film_to_lanes(self.u.as_slice(), &mut self.l_u);
        } else {
            self.l_u.fill([0.0; 2]);
        }
        let result = self.iterate();
        // The rates in film order, whether or not the solve converged.
        self.chains
            .lanes()
            .lanes_to_film(&self.l_u, self.u.as_mut_slice());
        result
    }

    /// [`RateSolver::solve`]'s iteration, in lanes from the loaded problem and warm start.
    fn iterate(&mut self) -> Result<(), RateError> {
        self.make_feasible()?;
        self.gradient();
        let mut last_step = 0.0;
        for it in 1..=MAX_ITERATIONS {
            self.iterations = it;
            self.total_iterations += 1;
            if !all_finite(self.l_grad.as_flattened()) {
                return Err(RateError::NonFinite);
            }
            // Newton direction on the constraint's null space:
            // H du + G^T mu = -grad, G du = 0, with H at the current rates.
            std::mem::swap(&mut self.weight, &mut self.slope);
            std::mem::swap(&mut self.own_weight, &mut self.own_slope);
            self.factor()?;
            let step = self.newton_direction()?;
            last_step = step;
            let scale = 1.0 + amax(self.l_u.as_flattened());
            // The Newton decrement two ways: -grad . du, and du^T H du = b |du|^2 +
            // sum_r w_r (a_r . du)^2 (a sum of squares, free of cancellation). They are equal
            // in exact arithmetic (G du = 0); where they are not, du is rounding noise.
            self.row_values(true);
            let slope = self.chains.lanes().dot(&self.l_grad, &self.l_du);
            let (own_w, own_dz) = (&self.own_weight, &self.own_dz);
            let own = self.own_fold(-0.0, |k, l| own_w[k][l] * own_dz[k][l] * own_dz[k][l]);
            let dhd = self.b * self.chains.lanes().dot(&self.l_du, &self.l_du)
                + self.weight[self.lead..self.rows.len()]
                    .iter()
                    .zip(&self.dz[self.lead..])
                    .fold(own, |s, (w, z)| s + w * z * z);
            if step <= STEP_TOL * scale || (slope + dhd).abs() > DECREMENT_AGREEMENT * dhd {
                self.take_step(1.0);
                self.finish();
                return Ok(());
            }
            let t = self.line_search(slope);
            self.take_step(t);
            self.forces_and_gradient();
            if t > 0.5 {
                // A full step: go on with the factorisation just used (simplified Newton,
                // which needs no new factorisation and reuses the closure's columns), while
                // its steps shrink fast. Near the solution and away from kinks the Hessian
                // hardly moves, so each such step is the Newton step to first order in the
                // remaining error; where one is negligible, it ends the solve as a Newton step
                // would. Where they stall (a row's kink crossed, or still far), refactor.
                let mut previous = step;
                for chord in 0..=MAX_CHORD_STEPS {
                    if !all_finite(self.l_grad.as_flattened()) {
                        break;
                    }
                    let step = self.newton_direction()?;
                    last_step = step;
                    self.total_chord_steps += 1;
                    if step <= STEP_TOL * (1.0 + amax(self.l_u.as_flattened())) {
                        self.row_values(true);
                        self.take_step(1.0);
                        self.finish();
                        return Ok(());
                    }
                    // The last one only checks: past it, a new factorisation.
                    if chord == MAX_CHORD_STEPS || step > CHORD_CONTRACTION * previous {
                        break;
                    }
                    previous = step;
                    self.row_values(true);
                    self.take_step(1.0);
                    self.forces_and_gradient();
                }
            }
        }
        Err(RateError::NotConverged {
            iterations: MAX_ITERATIONS,
            step: last_step,
        })
    }

    /// The KKT step `du` (and the multipliers `mu`) for the current gradient with the current
    /// factorisation: `H du + G^T mu = -grad`, `G du = 0`. Returns `max |du|`.
    fn newton_direction(&mut self) -> Result<f64, RateError> {
        let mut du = std::mem::take(&mut self.l_du);
        du.copy_from_slice(&self.l_grad);
        let mu = self.solve_kkt(&mut du, [0.0; 3]);
        self.l_du = du;
        self.mu = mu?;
        let step = amax(self.l_du.as_flattened());
        if !step.is_finite() {
            return Err(RateError::NonFinite);
        }
        Ok(step)
    }

    /// Row values, forces and force slopes at `u`, and the gradient of Phi into `grad`.
    fn gradient(&mut self) {
        self.row_values(false);
        self.forces_and_gradient();
    }

    /// Forces and force slopes from the row values (offsets included), and the gradient of
    /// Phi at `u` into `grad`.
    fn forces_and_gradient(&mut self) {
        self.bucket.fill([[0.0; 2]; 3]);
        let (nr, lead) = (self.rows.len(), self.lead);
        for ((((row, &(k, l)), &z), f), w) in self.rows[lead..]
            .iter()
            .zip(&self.slot[lead..nr])
            .zip(&self.value[lead..nr])
            .zip(&mut self.force[lead..nr])
            .zip(&mut self.slope[lead..nr])
        {
            let (force, slope) = row_law(self.drag_c, self.penalty, row, z);
            *f = force;
            *w = slope;
            let c = &mut self.bucket[k];
            c[0][l] += force * row.psi[0];
            c[1][l] += force * row.psi[1];
            c[2][l] += force * row.psi[2];
        }
        // grad_j = b u_j + kappa_j + phi_j . (sum of f psi over rows reaching j), from each
        // chain's tip, taking each joint's own drag row's law on the way.
        let (b, c) = ([self.b; 2], [self.drag_c; 2]);
        let c2 = [2.0 * self.drag_c; 2];
        let own = self
            .own_psi
            .iter()
            .zip(&self.own_value)
            .zip(self.own_force.iter_mut().zip(self.own_slope.iter_mut()));
        let joints = self
            .l_grad
            .iter_mut()
            .zip(&self.bucket)
            .zip(self.l_u.iter().zip(&self.l_kappa))
            .zip(self.chains.phi());
        let mut t = [[0.0; 2]; 3];
        for ((((g, bj), (u, kappa)), phi), ((psi, z), (f, w))) in joints.zip(own).rev() {
            let zp = [z[0].max(0.0), z[1].max(0.0)];
            let force = mul(mul(c, zp), zp);
            (*f, *w) = (force, mul(c2, zp));
            for a in 0..3 {
                t[a] = add(t[a], add(mul(force, psi[a]), bj[a]));
            }
            let pt = add(add(mul(phi[0], t[0]), mul(phi[1], t[1])), mul(phi[2], t[2]));
            *g = add(add(mul(b, *u), *kappa), pt);
        }
    }

    /// `Phi'(t)` along `du` from `u`: `b u.du + t b du.du + kappa.du + sum_r f_r(z_r + t dz_r)
    /// dz_r`, with the row values at u and their rates along du.
    fn line_slope(&self, t: f64, base: f64, dudu: f64) -> f64 {
        let d = base + t * self.b * dudu;
        // The joints' drag rows without a branch (a row that does not move adds a zero).
        let (own_value, own_dz, drag_c) = (&self.own_value, &self.own_dz, self.drag_c);
        let mut d = self.own_fold(d, |k, l| {
            let dz = own_dz[k][l];
            drag_force(drag_c, own_value[k][l] + t * dz) * dz
        });
        let nr = self.rows.len();
        for ((row, &z), &dz) in self.rows[self.lead..]
            .iter()
            .zip(&self.value[self.lead..nr])
            .zip(&self.dz[self.lead..nr])
        {
            if dz != 0.0 {
                d += self.row_force(row, z + t * dz).0 * dz;
            }
        }
        d
    }

    /// The step along `du` (`slope = Phi'(0) < 0`; the row rates along du in `dz`): the full
    /// step where Phi still descends there, else the line's minimiser in (0, 1), bracketed by
    /// regula falsi (Illinois) on the monotone `Phi'` and taken from the descending side. (A
    /// plain bisection stops at the first point with half the descent left, often mid-way to
    /// a minimiser near the full step, and took up to 31 Newton iterations where this takes 6.)
    fn line_search(&mut self, slope: f64) -> f64 {
        let base = self.b * self.chains.lanes().dot(&self.l_u, &self.l_du)
            + self.chains.lanes().dot(&self.l_kappa, &self.l_du);
        let dudu = self.chains.lanes().dot(&self.l_du, &self.l_du);
        let d1 = self.line_slope(1.0, base, dudu);
        if d1 <= 0.0 {
            return 1.0;
        }
        let (mut lo, mut dlo, mut hi, mut dhi) = (0.0, slope, 1.0, d1);
        let mut side = 0i8;
        for _ in 0..60 {
            // The secant root of Phi' between the bracket's ends (inside it: dlo < 0 < dhi).
            let t = (lo * dhi - hi * dlo) / (dhi - dlo);
            let d = self.line_slope(t, base, dudu);
            if d <= 0.0 {
                (lo, dlo) = (t, d);
                if side == -1 {
                    dhi *= 0.5;
                }
                side = -1;
                // Close enough to the minimiser: at most half the initial descent rate left.
                if d >= 0.5 * slope {
                    break;
                }
            } else {
                (hi, dhi) = (t, d);
                if side == 1 {
                    dlo *= 0.5;
                }
                side = 1;
            }
            if hi - lo <= 1e-12 * hi {
                break;
            }
        }
        // Never a null step: lo > 0 unless Phi' rose from the start, then the bracket's floor.
        lo.max(1e-12)
    }

    /// Prepares [`RateSolver::solve_tangent`] after a successful [`RateSolver::solve`]: sets
    /// every row's Hessian weight to its force's slope at the solution (where a contact force
    /// is exactly zero the slope is zero, the one-sided choice Newton's own weights make) and
    /// factors the Hessian `H = b I + sum_r w_r a_r a_r^T` at the solution. O(n + rows), and
    /// free when called again before the next factorisation (any solve): every direction of a
    /// Jacobian shares it.
    pub fn prepare_tangent(&mut self) -> Result<(), RateError> {
        if self.tangent_ready {
            return Ok(());
        }
        for (w, z) in self.own_weight.iter_mut().zip(&self.own_value) {
            *w = [drag_slope(self.drag_c, z[0]), drag_slope(self.drag_c, z[1])];
        }
        for r in self.lead..self.rows.len() {
            let row = self.rows[r];
            self.weight[r] = self.row_force(&row, self.value[r]).1;
        }
        self.factor()?;
        self.tangent_ready = true;
        Ok(())
    }

    /// Hessian weight `d force / d value` of row `r` at the solution, as set by
    /// [`RateSolver::prepare_tangent`] [N s/m].
    pub fn weight(&self, r: usize) -> f64 {
        if r < self.lead {
            let (k, l) = self.chains.lanes().place(r);
            self.own_weight[k][l]
        } else {
            self.weight[r]
        }
    }

    /// Solves the KKT system at the solution, `H du + G^T dmu = -r1`, `G du = -r2`, with the
    /// factorisation of [`RateSolver::prepare_tangent`]: `r1` (one entry per joint) is
    /// replaced by `du`, and `dmu` is returned. This is the linearisation of the rate
    /// equations: with `r1`, `r2` the derivatives of `grad Phi + G^T mu` and `G u - rhs` in the
    /// problem's data at fixed `(u, mu)`, `(du, dmu)` are the derivatives of the solution
    /// (implicit function theorem). O(n).
    pub fn solve_tangent(&mut self, r1: &mut [f64], r2: [f64; 3]) -> Result<[f64; 3], RateError> {
        assert_eq!(r1.len(), self.joints(), "one tangent residual per joint");
        let mut x = std::mem::take(&mut self.l_v);
        self.chains.lanes().film_to_lanes(r1, &mut x);
        let dmu = self.solve_kkt(&mut x, r2);
        self.chains.lanes().lanes_to_film(&x, r1);
        self.l_v = x;
        let dmu = dmu?;
        if !r1.iter().all(|v| v.is_finite()) {
            return Err(RateError::NonFinite);
        }
        Ok(dmu)
    }

    /// Solves `H x + G^T y = -r1`, `G x = -r2` with the current factorisation of H: `r1` (in
    /// lanes) is replaced by x, and y is returned. One solve of four right-hand sides (r1 and
    /// the three closure columns), then the 3x3 Schur complement `S y = r2 - G H^-1 r1` with
    /// `S = G H^-1 G^T`.
    fn solve_kkt(&mut self, r1: &mut [L2], r2: [f64; 3]) -> Result<[f64; 3], RateError> {
        if self.kkt_ready {
            return Ok(self.solve_kkt_again(r1, r2));
        }
        // G H^-1 [r1 | G^T]: the chains keep H^-1 r1 and H^-1 G^T in their lanes and sum it
        // per lane; the dense oracle keeps them in `rhs4`.
        let s = if self.dense {
            self.dense_closure_solve(r1)
        } else {
            self.chains.solve_closure_lanes(r1)
        };
        // S is symmetric: its upper triangle.
        let schur = [s[0][1], s[0][2], s[0][3], s[1][2], s[1][3], s[2][3]];
        self.schur = ldl3(&schur).ok_or(RateError::SingularClosure)?;
        self.kkt_ready = true;
        let y = ldl3_solve(
            &self.schur,
            [r2[0] - s[0][0], r2[1] - s[1][0], r2[2] - s[2][0]],
        );
        if self.dense {
            for (d, x) in self.film.iter_mut().zip(&self.rhs4) {
                *d = -x[0] - x[1] * y[0] - x[2] * y[1] - x[3] * y[2];
            }
            self.chains.lanes().film_to_lanes(&self.film, r1);
        } else {
            self.chains.combine_lanes(false, y, r1);
        }
        Ok(y)
    }

    /// The dense oracle's `H^-1 [r1 | G^T]` into `rhs4` (`rhs4[j] = [(H^-1 r1)_j,
    /// (H^-1 G^T)_j0, _j1, _j2]`), and `G` times it.
    fn dense_closure_solve(&mut self, r1: &[L2]) -> [[f64; 4]; 3] {
        let nj = self.joints();
        self.chains.lanes().lanes_to_film(r1, &mut self.film);
        for (j, (x, &v)) in self.rhs4.iter_mut().zip(self.film.iter()).enumerate() {
            *x = [v, self.g[j], self.g[nj + j], self.g[2 * nj + j]];
        }
        Self::solve_dense(&self.hess, &mut self.rhs4);
        let mut s = [[0.0; 4]; 3];
        for (i, si) in s.iter_mut().enumerate() {
            for (gij, x) in self.g[i * nj..(i + 1) * nj].iter().zip(&self.rhs4) {
                for c in 0..4 {
                    si[c] += gij * x[c];
                }
            }
        }
        s
    }

    /// [`RateSolver::solve_kkt`] once `H^-1 G^T` and the Schur complement are known for the
    /// current factorisation: one right-hand side instead of four.
    fn solve_kkt_again(&mut self, r1: &mut [L2], r2: [f64; 3]) -> [f64; 3] {
        let gx = if self.dense {
            self.dense_solve_again(r1)
        } else {
            self.chains.solve_again_lanes(r1)
        };
        let y = ldl3_solve(&self.schur, [r2[0] - gx[0], r2[1] - gx[1], r2[2] - gx[2]]);
        if self.dense {
            for ((d, x1), x) in self.film.iter_mut().zip(&self.rhs1).zip(&self.rhs4) {
                *d = -x1[0] - x[1] * y[0] - x[2] * y[1] - x[3] * y[2];
            }
            self.chains.lanes().film_to_lanes(&self.film, r1);
        } else {
            self.chains.combine_lanes(true, y, r1);
        }
        y
    }

    /// The dense oracle's `H^-1 r1` into `rhs1`, and `G` times it.
    fn dense_solve_again(&mut self, r1: &[L2]) -> [f64; 3] {
        let nj = self.joints();
        self.chains.lanes().lanes_to_film(r1, &mut self.film);
        for (x, &v) in self.rhs1.iter_mut().zip(self.film.iter()) {
            *x = [v];
        }
        Self::solve_dense(&self.hess, &mut self.rhs1);
        let mut gx = [0.0; 3];
        for (i, gi) in gx.iter_mut().enumerate() {
            *gi = self.g[i * nj..(i + 1) * nj]
                .iter()
                .zip(&self.rhs1)
                .map(|(a, x)| a * x[0])
                .sum();
        }
        gx
    }

    /// `u += t du`, and the row values with it (the rows are linear in u: they move by
    /// `t dz`, with the step's row values in `dz`).
    fn take_step(&mut self, t: f64) {
        let t2 = [t; 2];
        for (u, du) in self.l_u.iter_mut().zip(&self.l_du) {
            *u = add(*u, mul(t2, *du));
        }
        for (z, dz) in self.own_value.iter_mut().zip(&self.own_dz) {
            *z = add(*z, mul(t2, *dz));
        }
        let nr = self.rows.len();
        for (z, dz) in self.value[self.lead..nr]
            .iter_mut()
            .zip(&self.dz[self.lead..])
        {
            *z += t * dz;
        }
    }

    /// The row forces at the final `u` (its row values in `value`), and the joints' own rows'
    /// values and forces in film order.
    fn finish(&mut self) {
        let (nr, lead) = (self.rows.len(), self.lead);
        for ((row, z), f) in self.rows[lead..]
            .iter()
            .zip(&self.value[lead..nr])
            .zip(&mut self.force[lead..nr])
        {
            *f = row_law(self.drag_c, self.penalty, row, *z).0;
        }
        let lanes = self.chains.lanes();
        lanes.lanes_to_film(&self.own_value, &mut self.value[..lead]);
        for (f, v) in self.force[..lead].iter_mut().zip(&self.value[..lead]) {
            *f = drag_force(self.drag_c, *v);
        }
    }
}

/// Force of `row` at value `z` and its slope d force / d z, with the drag factor `drag_c` and
/// the contact law `penalty`.
#[inline]
fn row_law(drag_c: f64, penalty: Penalty, row: &Row, z: f64) -> (f64, f64) {
    match row.kind {
        RowKind::Drag => (drag_force(drag_c, z), drag_slope(drag_c, z)),
        RowKind::Contact => (penalty.force(row.depth, z), penalty.slope(row.depth, z)),
    }
}

/// Values `a_r . v` of every row (`v` in lanes), plus the row's offset with `OFFSET`: prefix
/// sums of `v_j phi_j` per chain, both chains at once (into `prefix`, whose position past the
/// joints stays zero), each joint's own row valued on the way (into `own_out`), then one dot
/// product per later row (`rows`, from `lead`) with the prefix at its slot (into `out`).
#[allow(clippy::too_many_arguments)]
fn row_values_into<const OFFSET: bool>(
    phi: &[[L2; 3]],
    own_psi: &[[L2; 3]],
    own_offset: &[L2],
    v: &[L2],
    prefix: &mut [[L2; 3]],
    own_out: &mut [L2],
    (rows, lead, slot): (&[Row], usize, &[(usize, usize)]),
    out: &mut [f64],
) {
    let mut s = [[0.0; 2]; 3];
    let own = own_psi.iter().zip(own_offset).zip(own_out.iter_mut());
    for (((pre, p), w), ((psi, off), o)) in prefix.iter_mut().zip(phi).zip(v).zip(own) {
        s = [
            add(s[0], mul(*w, p[0])),
            add(s[1], mul(*w, p[1])),
            add(s[2], mul(*w, p[2])),
        ];
        *pre = s;
        let z = add(add(mul(s[0], psi[0]), mul(s[1], psi[1])), mul(s[2], psi[2]));
        *o = if OFFSET { add(z, *off) } else { z };
    }
    for ((o, row), &(k, l)) in out[lead..].iter_mut().zip(&rows[lead..]).zip(&slot[lead..]) {
        let p = &prefix[k];
        let z = p[0][l] * row.psi[0] + p[1][l] * row.psi[1] + p[2][l] * row.psi[2];
        *o = if OFFSET { z + row.offset } else { z };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 3x3 L D L^T solves symmetric positive definite systems (checked by the residual),
    /// and refuses a zero, negative or non-finite pivot at each of the three steps.
    #[test]
    fn ldl3_solves_spd_systems_and_refuses_bad_pivots() {
        let m: Sym3 = [4.0, 1.0, -0.5, 3.0, 0.25, 2.0];
        let full = [[m[0], m[1], m[2]], [m[1], m[3], m[4]], [m[2], m[4], m[5]]];
        let b = [1.0, -2.0, 0.5];
        let x = ldl3_solve(&ldl3(&m).expect("SPD"), b);
        for i in 0..3 {
            let r: f64 = (0..3).map(|k| full[i][k] * x[k]).sum::<f64>() - b[i];
            assert!(r.abs() < 1e-15, "row {i}: residual {r}");
        }
        // Singular at the first, second and third pivot; indefinite; not finite.
        for bad in [
            [0.0, 0.0, 0.0, 1.0, 0.0, 1.0],
            [1.0, 1.0, 0.0, 1.0, 0.0, 1.0],
            [1.0, 0.0, 1.0, 1.0, 0.0, 1.0],
            [1.0, 2.0, 0.0, 1.0, 0.0, 1.0],
            [f64::INFINITY, 0.0, 0.0, 1.0, 0.0, 1.0],
            [1.0, 0.0, 0.0, f64::NAN, 0.0, 1.0],
            [1.0, 0.0, 0.0, 1.0, 0.0, f64::INFINITY],
        ] {
            assert_eq!(ldl3(&bad), None, "{bad:?}");
        }
    }

    /// The counters: solves, their rows, factorisations (at least one a solve from a cold
    /// start) and simplified-Newton steps.
    #[test]
    fn the_counters_count_solves_rows_and_factorisations() {
        let mut s = closed_problem();
        s.rhs = [1e-3, -2e-3, 5e-4];
        let rows = s.rows.len() as u64;
        for k in 1..=3u64 {
            s.u.fill(0.0);
            s.solve().unwrap();
            assert_eq!((s.total_solves, s.total_rows), (k, k * rows));
            assert!(s.total_factorisations >= k, "{}", s.total_factorisations);
            assert_eq!(s.total_iterations, s.total_factorisations);
        }
        assert!(
            (1..100).contains(&s.total_chord_steps),
            "{} simplified-Newton steps in three cold solves",
            s.total_chord_steps
        );
    }

    /// The largest magnitude, NaN where any entry is NaN (wherever it sits).
    #[test]
    fn amax_is_the_largest_magnitude_and_propagates_nan() {
        assert_eq!(amax(&[]), 0.0);
        assert_eq!(amax(&[0.5, -3.0, 2.0]), 3.0);
        assert!(amax(&[f64::NAN, 1.0]).is_nan());
        assert!(amax(&[1.0, f64::NAN, 0.5]).is_nan());
        assert!(amax(&[5.0, 1.0, f64::NAN]).is_nan());
        assert!(amax(&[5.0, 1.0, 2.0, f64::NAN]).is_nan());
        // NaN in both lanes, and in a lane and the odd end at once.
        assert!(amax(&[f64::NAN, f64::NAN]).is_nan());
        assert!(amax(&[f64::NAN, 1.0, f64::NAN]).is_nan());
        assert!(amax(&[1.0, f64::NAN, f64::NAN]).is_nan());
        // The largest in either lane of the pairs, or alone at the end of an odd length.
        assert_eq!(amax(&[-4.0]), 4.0);
        assert_eq!(amax(&[9.0, 1.0, 2.0, 3.0]), 9.0);
        assert_eq!(amax(&[1.0, -9.0, 2.0, 3.0]), 9.0);
        assert_eq!(amax(&[1.0, 2.0, -7.0]), 7.0);
        assert_eq!(amax(&[1.0, 8.0, -7.0]), 8.0);
        assert!(!all_finite(&[1.0, f64::INFINITY]) && all_finite(&[1.0, -2.0]));
        assert!(!all_finite(&[f64::NAN, 1.0]) && !all_finite(&[1.0, 2.0, f64::NEG_INFINITY]));
    }

    /// Either lane, the odd end, every length up to 6, huge finite entries beside it.
    #[test]
    fn all_finite_finds_a_non_finite_entry_at_every_place() {
        for len in 0..7 {
            assert!(all_finite(&vec![-2.5; len]), "len {len}");
            for bad in 0..len {
                for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    let mut y = vec![1e300; len];
                    y[bad] = x;
                    assert!(!all_finite(&y), "len {len}, {x} at {bad}");
                }
            }
        }
    }

    /// A pre-stressed film: elastic torques of 1e12 N m that the closure reaction balances
    /// exactly (kappa = G^T c), so the rates are zero. Each gradient entry is then the sum of
    /// terms of 1e12 that cancel, its rounding is about 1e-4, and the Newton step, rounding
    /// noise of about 1e-3 rad/s, never gets under the step tolerance (1e-10 rad/s at u = 0):
    /// only the disagreement of the two decrements ends the iteration. With some stresses the
    /// noise step even points uphill (`grad . du > 0`); with the others it points downhill, but
    /// by far more than `du^T H du`.
    #[test]
    fn a_round_off_floor_is_convergence_not_failure() {
        let (nj, split) = (7, 4);
        for c in [
            [1e12, -3e12, 2e12],
            [1.3e12, -2.9e12, 2e12],
            [2e12, 1e12, -1e12],
            [0.9e12, 0.4e12, 1.7e12],
        ] {
            let mut s = RateSolver::new(nj, split, 0);
            s.b = 1.0;
            for j in 0..nj {
                let x = j as f64;
                s.phi[j] = [1.0, 0.01 * x, 0.02 * (x * 0.7).sin()];
                s.g[j] = 1.0 + 0.3 * x;
                s.g[nj + j] = (0.9 * x).cos();
                s.g[2 * nj + j] = 0.1 * x * x - 0.5;
            }
            for j in 0..nj {
                s.kappa[j] = (0..3).map(|i| s.g[i * nj + j] * c[i]).sum();
            }
            s.solve().expect("a round-off floor is convergence");
            assert_eq!(s.iterations, 1, "c = {c:?}");
            // Rates zero to the rounding of the gradient over b.
            let kmax = s.kappa.iter().fold(0.0f64, |m, k| m.max(k.abs()));
            let floor = 1e3 * f64::EPSILON * kmax / s.b;
            assert!(s.u.amax() < floor, "u = {} (floor {floor:e})", s.u);
            assert!(s.u.amax() > STEP_TOL, "not at a floor: u = {}", s.u);
            // The multipliers balance the torques: mu = -c to rounding.
            for (m, c) in s.mu.iter().zip(&c) {
                assert!((m + c).abs() < 1e-9 * c.abs(), "mu = {:?}", s.mu);
            }
        }
    }

    /// The same floor from a contact force of 1e12 N that the closure reaction balances (the
    /// closure's first row is the contact row itself): the elastic torques are zero, and the
    /// size of the terms the gradient cancels shows only in the reaction `G^T mu`.
    #[test]
    fn a_round_off_floor_from_a_balanced_contact_force_is_convergence() {
        let (nj, split) = (7, 4);
        let mut s = RateSolver::new(nj, split, 1);
        s.b = 1.0;
        s.penalty = Penalty { kp: 1e15, bp: 1.0 };
        for j in 0..nj {
            let x = j as f64;
            s.phi[j] = [1.0, 0.01 * x, 0.02 * (x * 0.7).sin()];
        }
        let row = Row {
            kind: RowKind::Contact,
            last: Some(2),
            psi: [0.05, 0.6, -0.8],
            offset: 0.0,
            depth: 1e-3,
        };
        s.push_row(row);
        for j in 0..nj {
            let x = j as f64;
            s.g[j] = s.row_entry(0, j);
            s.g[nj + j] = (0.9 * x).cos();
            s.g[2 * nj + j] = 0.1 * x * x - 0.5;
        }
        s.solve().expect("a round-off floor is convergence");
        assert_eq!(s.iterations, 1);
        let f = s.penalty.force(row.depth, 0.0);
        assert!((s.mu[0] + f).abs() < 1e-9 * f, "mu = {:?}", s.mu);
        assert!(s.u.amax() < 1e3 * f64::EPSILON * f, "u = {}", s.u);
    }

    /// A solver of `nj` joints split at `split`, with room for `rows` rows, the tests' damping,
    /// drag and penalty law, joint features along a gentle curve and elastic torques of
    /// amplitude `kappa`; no rows, closure or warm start.
    fn base_problem(nj: usize, split: usize, rows: usize, kappa: f64) -> RateSolver {
        let mut s = RateSolver::new(nj, split, rows);
        s.b = 0.004;
        s.drag_c = 0.3;
        s.penalty = Penalty { kp: 300.0, bp: 0.1 };
        for j in 0..nj {
            let x = j as f64;
            s.phi[j] = [1.0, 0.01 * x, 0.02 * (x * 0.7).sin()];
            s.kappa[j] = kappa * (1.3 * x).cos();
        }
        s
    }

    /// A small rate problem with drag and contact rows on both chains.
    fn problem() -> RateSolver {
        let mut s = base_problem(7, 4, 6, 1e-3);
        let rows = [
            (RowKind::Drag, 2, [0.03, -0.4, 0.9], 0.0, 0.0),
            (RowKind::Drag, 5, [-0.02, 0.8, 0.5], 0.0, 0.0),
            (RowKind::Contact, 3, [0.05, 0.6, -0.8], 0.02, 4e-4),
            (RowKind::Contact, 6, [-0.04, -0.9, 0.3], -0.01, 2e-4),
        ];
        for (kind, last, psi, offset, depth) in rows {
            s.push_row(Row {
                kind,
                last: Some(last),
                psi,
                offset,
                depth,
            });
        }
        s
    }

    /// A problem whose drag rows are the joints' own (row r ends at joint r, all but the last
    /// joint, across both chains), with two contact rows after them; with `contact_first`,
    /// one contact row is pushed first, so that no row is taken as a joint's own.
    fn joint_rows_problem(contact_first: bool) -> RateSolver {
        let nj = 9;
        let mut s = base_problem(nj, 5, nj + 2, 2e-3);
        for j in 0..nj {
            let x = j as f64;
            s.g[j] = 1.0;
            s.g[nj + j] = 0.01 * x;
            s.g[2 * nj + j] = 0.02 * (x * 0.7).sin();
        }
        s.rhs = [0.01, -0.002, 0.001];
        let contacts = [
            Row {
                kind: RowKind::Contact,
                last: Some(3),
                psi: [0.05, 0.6, -0.8],
                offset: 0.02,
                depth: 4e-4,
            },
            Row {
                kind: RowKind::Contact,
                last: Some(7),
                psi: [-0.04, -0.9, 0.3],
                offset: -0.01,
                depth: 2e-4,
            },
        ];
        if contact_first {
            s.push_row(contacts[0]);
        }
        for r in 0..nj - 1 {
            let x = r as f64;
            s.push_row(Row {
                kind: RowKind::Drag,
                last: Some(r),
                psi: [0.03 * (2.1 * x).sin(), (0.9 * x).cos(), (0.9 * x).sin()],
                offset: 0.004 * (1.7 * x).cos(),
                depth: 0.0,
            });
        }
        if !contact_first {
            s.push_row(contacts[0]);
        }
        s.push_row(contacts[1]);
        s
    }

    /// The joints' own drag rows, taken inside the prefix and suffix sums, give the rates,
    /// multipliers, row values and forces that the same rows give through their slots.
    #[test]
    fn the_joints_drag_rows_solve_as_the_slotted_rows_do() {
        let mut fast = joint_rows_problem(false);
        let mut slotted = joint_rows_problem(true);
        fast.solve().unwrap();
        slotted.solve().unwrap();
        assert_eq!((fast.lead, slotted.lead), (8, 0));
        // Some drag rows move outward and some inward, and both contacts push.
        let outward = fast.value[..8].iter().filter(|&&z| z > 0.0).count();
        assert!((1..8).contains(&outward), "{:?}", &fast.value[..8]);
        assert!(
            fast.force[8] > 0.0 && fast.force[9] > 0.0,
            "{:?}",
            fast.force
        );
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                "{what}: {a} vs {b}"
            )
        };
        for j in 0..9 {
            close(fast.u[j], slotted.u[j], "u");
        }
        for i in 0..3 {
            close(fast.mu[i], slotted.mu[i], "mu");
        }
        // Row r of `fast` is row r + 1 of `slotted` for the drag rows; the first contact is
        // row 8 of one and row 0 of the other.
        let order = |r: usize| {
            if r < 8 {
                r + 1
            } else if r == 8 {
                0
            } else {
                r
            }
        };
        for r in 0..10 {
            close(fast.value[r], slotted.value[order(r)], "value");
            close(fast.force[r], slotted.force[order(r)], "force");
        }
        let u = fast.u.clone();
        close(
            fast.objective(&u),
            slotted.objective(&slotted.u.clone()),
            "Phi",
        );
    }

    /// `problem()` with a closure Jacobian of full rank whose rows are not all ones.
    fn closed_problem() -> RateSolver {
        let mut s = problem();
        let nj = s.joints();
        for j in 0..nj {
            let x = j as f64;
            s.g[j] = 1.0 + 0.3 * x;
            s.g[nj + j] = (0.9 * x).cos();
            s.g[2 * nj + j] = 0.1 * x * x - 0.5;
        }
        s.rhs = [0.02, -0.01, 0.03];
        s
    }

    /// The feasible start is the nearest feasible point: `G u = rhs` after it, and the change
    /// is in the range of `G^T` (orthogonal to the null space of G).
    #[test]
    fn the_feasible_start_is_the_projection_onto_the_closure() {
        let mut s = closed_problem();
        let nj = s.joints();
        let u0 = DVector::from_fn(nj, |j, _| (1.3 * j as f64).sin());
        s.load();
        s.chains.lanes().film_to_lanes(u0.as_slice(), &mut s.l_u);
        s.make_feasible().expect("full rank");
        s.chains.lanes().lanes_to_film(&s.l_u, s.u.as_mut_slice());
        let g = DMatrix::from_row_slice(3, nj, &s.g);
        let gu = &g * &s.u;
        for i in 0..3 {
            assert!(
                (gu[i] - s.rhs[i]).abs() < 1e-12,
                "G u - rhs = {}",
                gu[i] - s.rhs[i]
            );
        }
        // u - u0 = G^T y for some y: its part off the range of G^T is zero.
        let d = &s.u - &u0;
        let y = (&g * g.transpose()).cholesky().unwrap().solve(&(&g * &d));
        let off = &d - g.transpose() * y;
        assert!(off.amax() < 1e-12 * d.amax(), "off the range: {off}");
    }

    /// The dense oracle and the chains solve the same rate problem, Newton iterations and
    /// simplified-Newton steps alike, to 1e-10.
    #[test]
    fn the_dense_oracle_and_the_chains_solve_alike() {
        let solved = |dense: bool| {
            let mut s = closed_problem();
            s.dense = dense;
            s.u = DVector::from_fn(s.joints(), |j, _| 0.5 * (0.7 * j as f64).cos());
            s.solve().expect("solves");
            s
        };
        let (chains, dense) = (solved(false), solved(true));
        assert!(chains.total_chord_steps > 0);
        // The same iterations: each simplified-Newton step's size (what decides the next
        // move) is the same either way.
        assert_eq!(
            (chains.total_factorisations, chains.total_chord_steps),
            (dense.total_factorisations, dense.total_chord_steps)
        );
        // Every step kept the closure: G u = rhs at the end, each way.
        for s in [&chains, &dense] {
            let gu = DMatrix::from_row_slice(3, s.joints(), &s.g) * &s.u;
            for i in 0..3 {
                assert!(
                    (gu[i] - s.rhs[i]).abs() < 1e-12,
                    "dense {}: G u - rhs = {:e}",
                    s.dense,
                    gu[i] - s.rhs[i]
                );
            }
        }
        let scale = chains.u.amax();
        assert!(
            (&chains.u - &dense.u).amax() < 1e-10 * scale,
            "{} vs {}",
            chains.u,
            dense.u
        );
        for (a, b) in chains.mu.iter().zip(&dense.mu) {
            assert!(
                (a - b).abs() < 1e-10 * (1.0 + a.abs()),
                "mu {:?} vs {:?}",
                chains.mu,
                dense.mu
            );
        }
    }

    /// A row no joint rate moves (a chain's base joint in contact: `last` None) has the value
    /// of its offset and its law's force, and changes nothing else: the rates are those
    /// without it, to the bit.
    #[test]
    fn a_row_no_joint_moves_is_its_offset_and_moves_nothing() {
        let solved = |with_base_row: bool| {
            let mut s = closed_problem();
            if with_base_row {
                s.push_row(Row {
                    kind: RowKind::Contact,
                    last: None,
                    psi: [0.3, -0.2, 0.9],
                    offset: 0.004,
                    depth: 3e-4,
                });
            }
            s.solve().expect("solves");
            s
        };
        let (plain, with) = (solved(false), solved(true));
        assert_eq!(plain.u, with.u);
        assert_eq!(plain.mu, with.mu);
        let r = with.rows.len() - 1;
        assert_eq!(with.value[r], 0.004);
        assert_eq!(with.force[r], with.penalty.force(3e-4, 0.004));
        assert!(with.force[r] > 0.0);
    }

    /// A row whose last joint is past the film's joints is refused, not read as a row no
    /// joint moves.
    #[test]
    #[should_panic(expected = "row ends at joint 7 of 7")]
    fn a_row_past_the_joints_is_refused() {
        let mut s = problem();
        s.push_row(Row {
            kind: RowKind::Drag,
            last: Some(7),
            psi: [1.0, 0.0, 0.0],
            offset: 0.0,
            depth: 0.0,
        });
        let u = s.u.clone();
        s.objective(&u);
    }

    /// The same in the run of the joints' own rows: row r ending at "joint" r = the joint
    /// count, after rows 0..r that are the joints' own, is refused too.
    #[test]
    #[should_panic(expected = "row ends at joint 7 of 7")]
    fn a_row_past_the_joints_after_the_own_rows_is_refused() {
        let mut s = base_problem(7, 4, 8, 1e-3);
        for r in 0..8 {
            s.push_row(Row {
                kind: RowKind::Drag,
                last: Some(r),
                psi: [0.01, 0.2, -0.1],
                offset: 0.0,
                depth: 0.0,
            });
        }
        let u = s.u.clone();
        s.objective(&u);
    }

    impl RateSolver {
        /// The problem loaded with the rates `u` and the step `du` (film indexing): the
        /// gradient at u and the rows' rates along du, as a line search starts from them.
        /// Returns `Phi'(0) = grad . du`.
        fn set_line(&mut self, u: &DVector<f64>, du: &DVector<f64>) -> f64 {
            self.load();
            self.chains
                .lanes()
                .film_to_lanes(u.as_slice(), &mut self.l_u);
            self.chains
                .lanes()
                .film_to_lanes(du.as_slice(), &mut self.l_du);
            self.gradient();
            self.row_values(true);
            self.chains.lanes().dot(&self.l_grad, &self.l_du)
        }
    }

    /// `Phi'(t)` along a direction is the derivative of `Phi(u + t du)`, and the line search
    /// stops at the line's minimiser (or at the full step while Phi still descends there).
    #[test]
    fn line_search_finds_the_minimum_of_phi_along_the_direction() {
        let mut s = problem();
        let nj = s.joints();
        let mut steps = Vec::new();
        for (case, scale) in [0.1, 1.0, 30.0].into_iter().enumerate() {
            let u = DVector::from_fn(nj, |j, _| 0.3 * ((j + case) as f64).sin());
            let du = DVector::from_fn(nj, |j, _| scale * (0.5 - 0.2 * j as f64));
            let dir = if s.set_line(&u, &du) > 0.0 { -1.0 } else { 1.0 };
            let du = du * dir;
            let slope = s.set_line(&u, &du);
            let phi_at = |s: &mut RateSolver, t: f64| s.objective(&(&u + &du * t));
            let t = s.line_search(slope);
            // line_search left the row rates along du in dz; Phi' at t from them.
            let base = s.b * u.dot(&du)
                + s.kappa
                    .iter()
                    .zip(du.iter())
                    .map(|(a, b)| a * b)
                    .sum::<f64>();
            let dudu = du.dot(&du);
            // (objective() reuses the scratch that line_slope reads: slopes first.)
            let ts = [0.0, 0.3 * t, t, 0.5 + 0.5 * t];
            let exact: Vec<f64> = ts.iter().map(|&tt| s.line_slope(tt, base, dudu)).collect();
            let d = exact[2];
            for (tt, exact) in ts.into_iter().zip(exact) {
                let h = 1e-6;
                let fd = (phi_at(&mut s, tt + h) - phi_at(&mut s, tt - h)) / (2.0 * h);
                assert!(
                    (fd - exact).abs() <= 1e-6 * (1e-3 + exact.abs()),
                    "case {case}, t = {tt}: Phi' = {exact:e}, differences {fd:e}"
                );
            }
            assert!(t > 0.0 && t <= 1.0, "case {case}: t = {t}");
            if t < 1.0 {
                // At the line's minimiser: at most half the initial descent rate left, and
                // not past it.
                assert!(
                    d <= 0.0 && d >= 0.5 * slope,
                    "case {case}: Phi'({t}) = {d:e} of {slope:e}"
                );
            } else {
                assert!(
                    d <= 0.0,
                    "case {case}: full step past the minimum, Phi'(1) = {d:e}"
                );
            }
            assert!(
                phi_at(&mut s, t) < phi_at(&mut s, 0.0),
                "case {case}: no decrease"
            );
            steps.push(t);
        }
        // Both ends of the search: a full step and a minimiser inside the step.
        assert!(
            steps.contains(&1.0) && steps.iter().any(|&t| t < 1.0),
            "{steps:?}"
        );
    }

    /// A contact that switches on early along the step and is stiff after it: Phi' rises
    /// from -2 to about +950 over t = 0.05..1, so the first secant point (t ~ 0.002) is still
    /// steep and the bracket must close on the minimiser near t = 0.052.
    #[test]
    fn line_search_closes_the_bracket_on_a_stiff_kink() {
        let mut s = RateSolver::new(2, 1, 1);
        s.b = 1.0;
        s.penalty = Penalty {
            kp: 1.0,
            bp: 1000.0,
        };
        s.phi = vec![[1.0, 0.0, 0.0]; 2];
        s.kappa = vec![-2.0, 0.0];
        let depth = 1e-3;
        s.push_row(Row {
            kind: RowKind::Contact,
            last: Some(0),
            psi: [1.0, 0.0, 0.0],
            // The force kp D + bp z turns on at z = offset + t = -kp D / bp, i.e. t = 0.05.
            offset: -depth / 1000.0 - 0.05,
            depth,
        });
        let slope = s.set_line(&DVector::zeros(2), &DVector::from_vec(vec![1.0, 0.0]));
        assert_eq!(slope, -2.0);
        let t = s.line_search(slope);
        // Phi'(t) = -2 + t + 1000 (t - 0.05) + ...: zero at t = 52/1001.
        let d = -2.0 + t + s.penalty.force(depth, t + s.rows[0].offset);
        assert!(d <= 0.0 && d >= 0.5 * slope, "t = {t}: Phi' = {d}");
        assert!((t - 52.0 / 1001.0).abs() < 1e-3, "t = {t}");
    }
}
