//! The articulated-body factorisation of the rate problem's Hessian and its solves, for the
//! film's two chains at once.
//!
//! The Hessian `b I + sum_r w_r a_r a_r^T` is, per chain, the mass matrix of a serial chain
//! whose joint k has features `phi_k = (1, P_kx, P_ky)` and carries the 3x3 "inertia" `Q_k`
//! of the rows ending there (see [`super::rates`]). Its factorisation is a backward pass of
//! 3x3 articulated matrices, and each solve one backward and one forward pass; every step
//! waits on the one before, along the chain. The two chains are independent, so they run
//! side by side, the right chain in lane 0 and the left in lane 1 of every quantity
//! (`[f64; 2]`): each operation is then one packed instruction for both chains, and the two
//! dependency chains overlap. The shorter chain is padded at its tip with joints of zero
//! features and zero inertia, which change nothing: their `U` is zero, and their `1/D` (one)
//! multiplies only zeros.

/// One quantity for both chains: lane 0 the right chain, lane 1 the left.
pub type L2 = [f64; 2];

/// A symmetric 3x3 matrix for both chains, by its upper triangle `[00, 01, 02, 11, 12, 22]`.
type Sym2 = [L2; 6];

#[inline(always)]
pub fn add(a: L2, b: L2) -> L2 {
    [a[0] + b[0], a[1] + b[1]]
}

#[inline(always)]
pub fn sub(a: L2, b: L2) -> L2 {
    [a[0] - b[0], a[1] - b[1]]
}

#[inline(always)]
pub fn mul(a: L2, b: L2) -> L2 {
    [a[0] * b[0], a[1] * b[1]]
}

/// The lane layout of the film's joints: film joint j is position k of lane l, the right
/// chain (`0..split`) in lane 0 and the left (`split..joints`) in lane 1, each from its base;
/// the shorter chain is padded at its tip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lanes {
    /// Film index where the left chain starts.
    pub split: usize,
    /// Joints of the film.
    pub joints: usize,
}

impl Lanes {
    /// Positions per lane: the longer chain's joints.
    pub fn len(&self) -> usize {
        self.split.max(self.joints - self.split)
    }

    /// Joints of lane `l`'s chain.
    pub fn chain_len(&self, l: usize) -> usize {
        if l == 0 {
            self.split
        } else {
            self.joints - self.split
        }
    }

    /// Position and lane of film joint `j`.
    #[inline]
    pub fn place(&self, j: usize) -> (usize, usize) {
        if j < self.split {
            (j, 0)
        } else {
            (j - self.split, 1)
        }
    }

    /// `film` (one entry a joint) into lanes, zero at padding.
    pub fn film_to_lanes(&self, film: &[f64], out: &mut [L2]) {
        let (right, left) = film.split_at(self.split);
        for (l, chain) in [right, left].into_iter().enumerate() {
            for (o, x) in out.iter_mut().zip(chain) {
                o[l] = *x;
            }
            for o in out[chain.len()..].iter_mut() {
                o[l] = 0.0;
            }
        }
    }

    /// Lanes back into film order, into `out`: all the joints, or the first `out.len()`.
    pub fn lanes_to_film(&self, lanes: &[L2], out: &mut [f64]) {
        let split = self.split.min(out.len());
        let (right, left) = out.split_at_mut(split);
        for (l, chain) in [right, left].into_iter().enumerate() {
            for (o, x) in chain.iter_mut().zip(lanes) {
                *o = x[l];
            }
        }
    }

    /// `sum_j a_j b_j` in film order (the right chain, then the left), as
    /// `Iterator::sum` over film-order slices adds it: the same bits.
    pub fn dot(&self, a: &[L2], b: &[L2]) -> f64 {
        let mut s = -0.0;
        for l in 0..2 {
            let n = self.chain_len(l);
            for (x, y) in a[..n].iter().zip(&b[..n]) {
                s += x[l] * y[l];
            }
        }
        s
    }
}

/// The factorisation of both chains, joint by joint from the base.
#[derive(Debug, Clone)]
pub struct ChainPair {
    /// The film's joints in lanes.
    lanes: Lanes,
    /// Joint features.
    phi: Vec<[L2; 3]>,
    /// The rows' 3x3 inertias at each joint.
    q: Vec<Sym2>,
    /// `U_k = A_k phi_k` with the articulated matrix `A_k` (zero at padding).
    u: Vec<[L2; 3]>,
    /// `1 / D_k`, `D_k = b + phi_k . U_k` (one at padding).
    inv_d: Vec<L2>,
    /// `U_k / D_k`, which every solve's backward pass takes (zero at padding).
    u_over_d: Vec<[L2; 3]>,
    /// Whether a lane's joint k is a film joint (false at padding).
    real: Vec<[bool; 2]>,
    /// The closure Jacobian's three rows `G` in lanes (zero at padding), from
    /// [`ChainPair::set_closure`].
    gcol: Vec<[L2; 3]>,
    /// The solves in lanes: after [`ChainPair::solve_closure`], `[H^-1 v, H^-1 G^T]`; after
    /// [`ChainPair::solve_again`] (one column), `H^-1 v`. With the backward pass's values.
    scratch4: (Vec<[L2; 4]>, Vec<[L2; 4]>),
    scratch1: (Vec<[L2; 1]>, Vec<[L2; 1]>),
}

/// Why a factorisation failed: a pivot `D_k` was not positive and finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotPositiveDefinite;

impl ChainPair {
    /// For `joints` film joints whose left chain starts at film index `split`.
    pub fn new(joints: usize, split: usize) -> Self {
        let lanes = Lanes { split, joints };
        let len = lanes.len();
        ChainPair {
            lanes,
            phi: vec![[[0.0; 2]; 3]; len],
            q: vec![[[0.0; 2]; 6]; len],
            u: vec![[[0.0; 2]; 3]; len],
            inv_d: vec![[0.0; 2]; len],
            u_over_d: vec![[[0.0; 2]; 3]; len],
            real: (0..len)
                .map(|k| [k < lanes.chain_len(0), k < lanes.chain_len(1)])
                .collect(),
            gcol: vec![[[0.0; 2]; 3]; len],
            scratch4: (vec![[[0.0; 2]; 4]; len], vec![[[0.0; 2]; 4]; len]),
            scratch1: (vec![[[0.0; 2]; 1]; len], vec![[[0.0; 2]; 1]; len]),
        }
    }

    /// The lane layout of the film's joints.
    pub fn lanes(&self) -> Lanes {
        self.lanes
    }

    /// The joint features in lanes (zero at padding), of the last
    /// [`ChainPair::set_features`].
    pub fn phi(&self) -> &[[L2; 3]] {
        &self.phi
    }

    /// The closure Jacobian's rows in lanes (zero at padding), of the last
    /// [`ChainPair::set_closure`].
    pub fn closure(&self) -> &[[L2; 3]] {
        &self.gcol
    }

    /// Removes every row: the next factorisation starts from the joint damping alone.
    pub fn clear_rows(&mut self) {
        self.q.fill([[0.0; 2]; 6]);
    }

    /// Adds one row at each position of both lanes, ending at that joint: features `psi`,
    /// weight `w` (as [`ChainPair::add_row`] for each, both lanes at once; a zero weight or
    /// zero features add zeros).
    pub fn add_own_rows(&mut self, psi: &[[L2; 3]], w: &[L2]) {
        for ((q, p), &w) in self.q.iter_mut().zip(psi).zip(w) {
            let wp = [mul(w, p[0]), mul(w, p[1]), mul(w, p[2])];
            q[0] = add(q[0], mul(wp[0], p[0]));
            q[1] = add(q[1], mul(wp[0], p[1]));
            q[2] = add(q[2], mul(wp[0], p[2]));
            q[3] = add(q[3], mul(wp[1], p[1]));
            q[4] = add(q[4], mul(wp[1], p[2]));
            q[5] = add(q[5], mul(wp[2], p[2]));
        }
    }

    /// Starts a factorisation: the joint features (film indexing) and no rows.
    #[cfg(test)]
    pub fn begin(&mut self, phi: &[[f64; 3]]) {
        self.set_features(phi);
        self.clear_rows();
    }

    /// Sets the joint features (film indexing), keeping the rows.
    pub fn set_features(&mut self, phi: &[[f64; 3]]) {
        let (right, left) = phi.split_at(self.lanes.split);
        for (l, chain) in [right, left].into_iter().enumerate() {
            for (lane, p) in self.phi.iter_mut().zip(chain) {
                for (a, pa) in p.iter().enumerate() {
                    lane[a][l] = *pa;
                }
            }
        }
    }

    /// Adds the row of features `psi` and weight `w` ending at film joint `last`.
    #[inline]
    pub fn add_row(&mut self, last: usize, psi: &[f64; 3], w: f64) {
        let (k, l) = self.lanes.place(last);
        let q = &mut self.q[k];
        let wp = [w * psi[0], w * psi[1], w * psi[2]];
        q[0][l] += wp[0] * psi[0];
        q[1][l] += wp[0] * psi[1];
        q[2][l] += wp[0] * psi[2];
        q[3][l] += wp[1] * psi[1];
        q[4][l] += wp[1] * psi[2];
        q[5][l] += wp[2] * psi[2];
    }

    /// The backward pass, with joint damping `b`: per joint from the tip, `A += Q_k`,
    /// `U_k = A phi_k`, `D_k = b + phi_k . U_k`, `A -= U_k U_k^T / D_k`.
    pub fn factor(&mut self, b: f64) -> Result<(), NotPositiveDefinite> {
        let mut art: Sym2 = [[0.0; 2]; 6];
        let mut bad = false;
        let bb = [b, b];
        for (((((p, q), uo), io), wo), real) in self
            .phi
            .iter()
            .zip(&self.q)
            .zip(self.u.iter_mut())
            .zip(self.inv_d.iter_mut())
            .zip(self.u_over_d.iter_mut())
            .zip(&self.real)
            .rev()
        {
            for (a, qa) in art.iter_mut().zip(q) {
                *a = add(*a, *qa);
            }
            let uk = [
                add(add(mul(art[0], p[0]), mul(art[1], p[1])), mul(art[2], p[2])),
                add(add(mul(art[1], p[0]), mul(art[3], p[1])), mul(art[4], p[2])),
                add(add(mul(art[2], p[0]), mul(art[4], p[1])), mul(art[5], p[2])),
            ];
            // Summed as a tree: the recursion waits on A through two additions, not three.
            let d = add(
                add(bb, mul(p[0], uk[0])),
                add(mul(p[1], uk[1]), mul(p[2], uk[2])),
            );
            // Both lanes in one packed division, without a branch: a padding joint divides
            // by one (its U is zero, so its 1/D multiplies only zeros), and only the film
            // joints' pivots are checked.
            let mut dd = [1.0; 2];
            for l in 0..2 {
                bad |= real[l] & !(d[l] > 0.0 && d[l].is_finite());
                if real[l] {
                    dd[l] = d[l];
                }
            }
            let id = [1.0 / dd[0], 1.0 / dd[1]];
            let w = [mul(uk[0], id), mul(uk[1], id), mul(uk[2], id)];
            art[0] = sub(art[0], mul(w[0], uk[0]));
            art[1] = sub(art[1], mul(w[0], uk[1]));
            art[2] = sub(art[2], mul(w[0], uk[2]));
            art[3] = sub(art[3], mul(w[1], uk[1]));
            art[4] = sub(art[4], mul(w[1], uk[2]));
            art[5] = sub(art[5], mul(w[2], uk[2]));
            // At padding U_k is zero already (zero features).
            *uo = uk;
            *io = id;
            *wo = w;
        }
        if bad {
            Err(NotPositiveDefinite)
        } else {
            Ok(())
        }
    }

    /// Sets the closure Jacobian G (3 x joints, row-major, film indexing) for
    /// [`ChainPair::solve_closure`] and [`ChainPair::solve_again`].
    pub fn set_closure(&mut self, g: &[f64]) {
        let joints = self.lanes.joints;
        debug_assert_eq!(g.len(), 3 * joints);
        for (i, gi) in g.chunks_exact(joints).enumerate() {
            let (right, left) = gi.split_at(self.lanes.split);
            for (l, chain) in [right, left].into_iter().enumerate() {
                for (lane, v) in self.gcol.iter_mut().zip(chain) {
                    lane[i][l] = *v;
                }
            }
        }
    }

    /// [`ChainPair::solve_closure_lanes`] with `v` in film indexing (for the tests).
    #[cfg(test)]
    pub fn solve_closure(&mut self, v: &[f64]) -> [[f64; 4]; 3] {
        let mut lanes = vec![[0.0; 2]; self.phi.len()];
        self.lanes.film_to_lanes(v, &mut lanes);
        self.solve_closure_lanes(&lanes)
    }

    /// [`ChainPair::solve_again_lanes`] with `v` in film indexing (for the tests).
    #[cfg(test)]
    pub fn solve_again(&mut self, v: &[f64]) -> [f64; 3] {
        let mut lanes = vec![[0.0; 2]; self.phi.len()];
        self.lanes.film_to_lanes(v, &mut lanes);
        self.solve_again_lanes(&lanes)
    }

    /// [`ChainPair::combine_lanes`] into film indexing (for the tests).
    #[cfg(test)]
    pub fn combine(&self, again: bool, y: [f64; 3], out: &mut [f64]) {
        let mut lanes = vec![[0.0; 2]; self.phi.len()];
        self.combine_lanes(again, y, &mut lanes);
        self.lanes.lanes_to_film(&lanes, out);
    }

    /// Solves `H [x | X] = [v | G^T]` (v in lanes, zero at padding) with the factorisation
    /// of [`ChainPair::factor`] and the closure of [`ChainPair::set_closure`], keeping `x` and
    /// `X = H^-1 G^T` in lanes for [`ChainPair::combine_lanes`], and returns `G [x | X]`: row
    /// i is `[G_i x, G_i X]`, the closure's right-hand side and the Schur complement
    /// `G H^-1 G^T`.
    pub fn solve_closure_lanes(&mut self, v: &[L2]) -> [[f64; 4]; 3] {
        let (mut lanes, mut back) = std::mem::take(&mut self.scratch4);
        for ((lane, g), x) in lanes.iter_mut().zip(&self.gcol).zip(v) {
            *lane = [*x, g[0], g[1], g[2]];
        }
        let gx = self.sweep(&mut lanes, &mut back);
        self.scratch4 = (lanes, back);
        gx.map(|row| row.map(|c| c[0] + c[1]))
    }

    /// Solves `H x = v` (v in lanes, zero at padding) for one right-hand side, keeping x in
    /// lanes for [`ChainPair::combine_lanes`], and returns `G x`.
    pub fn solve_again_lanes(&mut self, v: &[L2]) -> [f64; 3] {
        let (mut lanes, mut back) = std::mem::take(&mut self.scratch1);
        for (lane, x) in lanes.iter_mut().zip(v) {
            *lane = [*x];
        }
        let gx = self.sweep(&mut lanes, &mut back);
        self.scratch1 = (lanes, back);
        gx.map(|row| row[0][0] + row[0][1])
    }

    /// `out_k = -(x_k + X_k . y)` at every position, both lanes at once (zero at padding,
    /// where x and X are), with `X = H^-1 G^T` of the last [`ChainPair::solve_closure_lanes`]
    /// and x of that solve (`again` false) or of the last [`ChainPair::solve_again_lanes`]
    /// (`again` true).
    pub fn combine_lanes(&self, again: bool, y: [f64; 3], out: &mut [L2]) {
        let y = y.map(|v| [v, v]);
        for ((o, c), x1) in out.iter_mut().zip(&self.scratch4.0).zip(&self.scratch1.0) {
            let x = if again { x1[0] } else { c[0] };
            let o1 = sub(sub([-x[0], -x[1]], mul(c[1], y[0])), mul(c[2], y[1]));
            *o = sub(o1, mul(c[3], y[2]));
        }
    }

    /// Solves `H x = v` in place (film indexing) for one right-hand side, with the
    /// factorisation of [`ChainPair::factor`].
    pub fn solve1(&mut self, x: &mut [f64]) {
        let (mut lanes, mut back) = std::mem::take(&mut self.scratch1);
        self.lanes.film_to_lanes(x, lanes.as_flattened_mut());
        self.sweep(&mut lanes, &mut back);
        self.lanes.lanes_to_film(lanes.as_flattened(), x);
        self.scratch1 = (lanes, back);
    }

    /// Solves `H x = v` in place in lanes for N columns, and returns `G x` per lane (row i,
    /// column c).
    fn sweep<const N: usize>(&self, lanes: &mut [[L2; N]], back: &mut [[L2; N]]) -> [[L2; N]; 3] {
        // Backward: g_k = v_k + phi_k . beta_(k+1), beta_k = beta_(k+1) - U_k g_k / D_k
        // (the cost-to-go from joint k on is 1/2 V^T A_k V - beta_k . V).
        let mut beta = [[[0.0; 2]; N]; 3];
        for (((p, wk), v), g) in self
            .phi
            .iter()
            .zip(&self.u_over_d)
            .zip(lanes.iter())
            .zip(back.iter_mut())
            .rev()
        {
            let mut gk = [[0.0; 2]; N];
            for c in 0..N {
                gk[c] = add(
                    add(v[c], mul(p[0], beta[0][c])),
                    add(mul(p[1], beta[1][c]), mul(p[2], beta[2][c])),
                );
            }
            *g = gk;
            for (ba, wa) in beta.iter_mut().zip(wk) {
                for c in 0..N {
                    ba[c] = sub(ba[c], mul(*wa, gk[c]));
                }
            }
        }
        // Forward: x_k = (g_k - U_k . V) / D_k, V += phi_k x_k (V: twist before joint k).
        let mut tw = [[[0.0; 2]; N]; 3];
        for ((((p, uk), id), xk), g) in self
            .phi
            .iter()
            .zip(&self.u)
            .zip(&self.inv_d)
            .zip(lanes.iter_mut())
            .zip(back.iter())
        {
            for c in 0..N {
                xk[c] = mul(
                    sub(
                        sub(g[c], mul(uk[0], tw[0][c])),
                        add(mul(uk[1], tw[1][c]), mul(uk[2], tw[2][c])),
                    ),
                    *id,
                );
            }
            for (ta, pa) in tw.iter_mut().zip(p) {
                for c in 0..N {
                    ta[c] = add(ta[c], mul(*pa, xk[c]));
                }
            }
        }
        // G x, in a pass of its own (in the forward pass it would spill the twist).
        let mut gx = [[[0.0; 2]; N]; 3];
        for (xk, gk) in lanes.iter().zip(&self.gcol) {
            for (ga, gka) in gx.iter_mut().zip(gk) {
                for c in 0..N {
                    ga[c] = add(ga[c], mul(*gka, xk[c]));
                }
            }
        }
        gx
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// Features of joint j and a row of each chain ending at every other joint, as a dense
    /// Hessian `b I + sum w a a^T` (entry j of a row is `phi_j . psi` for the joints of its
    /// chain up to its last).
    struct Problem {
        split: usize,
        phi: Vec<[f64; 3]>,
        rows: Vec<(usize, [f64; 3], f64)>,
        b: f64,
    }

    impl Problem {
        fn new(joints: usize, split: usize) -> Self {
            let phi = (0..joints)
                .map(|j| {
                    let x = j as f64;
                    [
                        1.0,
                        0.01 * x + 0.003 * (1.7 * x).sin(),
                        0.02 * (0.7 * x).cos(),
                    ]
                })
                .collect();
            let rows = (0..joints)
                .filter(|j| j % 2 == 1 || *j == joints - 1)
                .map(|j| {
                    let x = j as f64;
                    (
                        j,
                        [0.03 * x.sin(), 0.8 * x.cos(), -0.5 + 0.1 * x],
                        0.2 + 0.1 * x,
                    )
                })
                .collect();
            Problem {
                split,
                phi,
                rows,
                b: 0.004,
            }
        }

        fn dense(&self) -> DMatrix<f64> {
            let n = self.phi.len();
            let mut h = DMatrix::identity(n, n) * self.b;
            for &(last, psi, w) in &self.rows {
                let chain = if last < self.split {
                    0..self.split
                } else {
                    self.split..n
                };
                let a = DVector::from_fn(n, |j, _| {
                    if chain.contains(&j) && j <= last {
                        self.phi[j].iter().zip(&psi).map(|(p, q)| p * q).sum()
                    } else {
                        0.0
                    }
                });
                h += &a * a.transpose() * w;
            }
            h
        }

        fn chains(&self) -> ChainPair {
            let mut c = ChainPair::new(self.phi.len(), self.split);
            c.begin(&self.phi);
            for (last, psi, w) in &self.rows {
                c.add_row(*last, psi, *w);
            }
            c.factor(self.b).unwrap();
            c
        }
    }

    /// The lane layout, with either chain the longer one: each joint's place, film order into
    /// lanes (padding set to zero, whatever was there) and back, and a dot product over them.
    #[test]
    fn the_lanes_hold_each_joint_once_and_pad_with_zeros() {
        for (joints, split) in [(9, 5), (9, 4), (8, 4), (3, 1)] {
            let lanes = Lanes { split, joints };
            let len = split.max(joints - split);
            assert_eq!(lanes.len(), len, "({joints}, {split})");
            for j in 0..joints {
                let want = if j < split { (j, 0) } else { (j - split, 1) };
                assert_eq!(lanes.place(j), want, "({joints}, {split}) joint {j}");
            }
            let film: Vec<f64> = (0..joints).map(|j| (j + 1) as f64).collect();
            let mut l = vec![[f64::NAN; 2]; len];
            lanes.film_to_lanes(&film, &mut l);
            for (j, &x) in film.iter().enumerate() {
                let (k, lane) = lanes.place(j);
                assert_eq!(l[k][lane], x);
            }
            let padding = l.iter().flatten().filter(|&&x| x == 0.0).count();
            assert_eq!(padding, 2 * len - joints, "({joints}, {split})");
            let mut back = vec![0.0; joints];
            lanes.lanes_to_film(&l, &mut back);
            assert_eq!(back, film);
            // Integers: the sum is exact in any order.
            let squares: f64 = film.iter().map(|x| x * x).sum();
            assert_eq!(lanes.dot(&l, &l), squares, "({joints}, {split})");
        }
    }

    /// The solves against the dense Cholesky, with either chain the longer one (the padding
    /// on either lane) and chains of equal length: the closure solve's `G [x | X]` and its
    /// combination `-(x + X y)`, the one-column solve with the kept X, and the in-place one.
    #[test]
    fn the_solves_match_the_dense_hessian_whichever_chain_is_longer() {
        for (joints, split) in [(9, 5), (9, 4), (8, 4), (3, 1)] {
            let p = Problem::new(joints, split);
            let h = p.dense();
            let chol = h.clone().cholesky().unwrap();
            let mut c = p.chains();
            let g = DMatrix::from_fn(3, joints, |i, j| {
                let x = (j + 3 * i) as f64;
                (0.7 * x).sin() + 0.1 * i as f64
            });
            c.set_closure(g.transpose().as_slice());
            let v = DVector::from_fn(joints, |j, _| (j as f64).sin() - 0.2);
            let w = DVector::from_fn(joints, |j, _| (0.3 * j as f64).cos());
            let hv = chol.solve(&v);
            let hw = chol.solve(&w);
            let hg = chol.solve(&g.transpose());
            let y = [0.5, -1.5, 2.0];
            let yv = DVector::from_row_slice(&y);
            let close = |a: f64, b: f64, scale: f64, what: &str| {
                assert!(
                    (a - b).abs() <= 1e-10 * scale,
                    "({joints}, {split}) {what}: {a} vs {b}"
                );
            };
            let s = c.solve_closure(v.as_slice());
            let (gv, ghg) = (&g * &hv, &g * &hg);
            for i in 0..3 {
                close(s[i][0], gv[i], gv.amax(), "G H^-1 v");
                for k in 0..3 {
                    close(s[i][1 + k], ghg[(i, k)], ghg.amax(), "G H^-1 G^T");
                }
            }
            let mut out = vec![0.0; joints];
            c.combine(false, y, &mut out);
            let want = -(&hv + &hg * &yv);
            for j in 0..joints {
                close(out[j], want[j], want.amax(), "-(x + X y)");
            }
            let gx = c.solve_again(w.as_slice());
            let gw = &g * &hw;
            for i in 0..3 {
                close(gx[i], gw[i], gw.amax(), "G H^-1 w");
            }
            c.combine(true, y, &mut out);
            let want = -(&hw + &hg * &yv);
            for j in 0..joints {
                close(out[j], want[j], want.amax(), "-(x + X y), one column");
            }
            let mut x = v.as_slice().to_vec();
            c.solve1(&mut x);
            for j in 0..joints {
                close(x[j], hv[j], hv.amax(), "H^-1 v in place");
            }
        }
    }

    /// A right-hand side with a NaN spoils only its own solve: the padding's lanes, which the
    /// NaN reaches through the twist, are loaded as zeros again, so the next solves in the same
    /// scratch are to the bit those of a fresh factorisation.
    #[test]
    fn a_nan_right_hand_side_does_not_poison_the_next_solve() {
        for (joints, split) in [(9, 5), (9, 4)] {
            let p = Problem::new(joints, split);
            let g: Vec<f64> = (0..3 * joints).map(|i| (0.4 * i as f64).sin()).collect();
            let v: Vec<f64> = (0..joints).map(|j| (j as f64).cos()).collect();
            let solves = |c: &mut ChainPair| {
                let s = c.solve_closure(&v);
                let gx = c.solve_again(&v);
                let mut x = v.clone();
                c.solve1(&mut x);
                (s, gx, x)
            };
            let mut fresh = p.chains();
            fresh.set_closure(&g);
            let want = solves(&mut fresh);
            let mut c = p.chains();
            c.set_closure(&g);
            let mut bad = v.clone();
            (bad[0], bad[joints - 1]) = (f64::NAN, f64::NAN);
            assert!(c.solve_closure(&bad)[0][0].is_nan());
            assert!(c.solve_again(&bad)[0].is_nan());
            c.solve1(&mut bad);
            assert_eq!(solves(&mut c), want, "({joints}, {split})");
        }
    }

    /// A pivot that is not positive is refused, and padding never is one: with no damping
    /// and a row at every joint of the longer chain only, the shorter chain's pivots are zero.
    #[test]
    fn a_pivot_that_is_not_positive_is_refused() {
        let mut p = Problem::new(7, 4);
        p.b = -1.0;
        p.rows.clear();
        let mut c = ChainPair::new(7, 4);
        c.begin(&p.phi);
        assert_eq!(c.factor(p.b), Err(NotPositiveDefinite));
        assert_eq!(c.factor(0.0), Err(NotPositiveDefinite));
        // A zero pivot on a chain's only joint, with nothing after it to turn into NaN.
        let mut single = ChainPair::new(2, 1);
        single.begin(&[[1.0, 0.0, 0.0]; 2]);
        assert_eq!(single.factor(0.0), Err(NotPositiveDefinite));
        assert_eq!(single.factor(1e-300), Ok(()));
        // Undamped, every joint of both chains carried by a row ending at it: positive pivots
        // on the film's joints, and the left lane's padding (7 = 4 + 3) is not one of them.
        for last in 0..7 {
            c.add_row(last, &[1.0, 0.0, 0.0], 1.0);
        }
        assert_eq!(c.factor(0.0), Ok(()));
    }
}
