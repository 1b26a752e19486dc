//! Inertia of the enclosed fluid carried by the fin only (Eq. 4).
//!
//! Slice k (k = 1..n) is the quadrilateral (Rk, Rk+1, Lk+1, Lk) of joint positions; slice n is
//! the triangle (Rn, Rn+1, Ln) at the apex. `I_F = sum rho d A_k |c_k|^2` about the pivot.
//! The signed area is used, so a slice the fin folds over counts with its net area.

use super::film::{FilmLayout, Kinematics};
use super::vec2::{add, cross, dot, V2};

/// One directed edge's terms of a polygon's sums: `A` (`w / 2` with `w = p_i x p_j`), `dA/dt`,
/// `S = sum (p_i + p_j) w` and `dS/dt`. The reversed edge's terms are exactly the negatives
/// (IEEE products and sums are commutative), so a slice shares its rungs with its
/// neighbours.
#[derive(Clone, Copy)]
struct Edge {
    a: f64,
    ad: f64,
    s: V2,
    sd: V2,
}

impl Edge {
    /// The edge from `pi` (moving at `vi`) to `pj` (moving at `vj`).
    #[inline(always)]
    fn new(pi: V2, pj: V2, vi: V2, vj: V2) -> Self {
        let w = cross(pi, pj);
        let wd = cross(vi, pj) + cross(pi, vj);
        let ps = add(pi, pj);
        let vs = add(vi, vj);
        Edge {
            a: 0.5 * w,
            ad: 0.5 * wd,
            s: [ps[0] * w, ps[1] * w],
            sd: [vs[0] * w + ps[0] * wd, vs[1] * w + ps[1] * wd],
        }
    }
}

/// The running sums of a polygon's edges, from zero.
#[derive(Clone, Copy, Default)]
struct Sums {
    a: f64,
    ad: f64,
    s: V2,
    sd: V2,
}

impl Sums {
    /// The sums of the first edge alone (traversed forward): its terms, without the `0 + x`
    /// a start from zero would add (the same value except for the sign of a zero).
    #[inline(always)]
    fn first(e: &Edge) -> Self {
        Sums {
            a: e.a,
            ad: e.ad,
            s: e.s,
            sd: e.sd,
        }
    }

    /// Adds the edge traversed forward.
    #[inline(always)]
    fn add(&mut self, e: &Edge) {
        self.a += e.a;
        self.ad += e.ad;
        for c in 0..2 {
            self.s[c] += e.s[c];
            self.sd[c] += e.sd[c];
        }
    }

    /// Adds the edge traversed backward (its terms negated: `x - y` is `x + (-y)` exactly).
    #[inline(always)]
    fn sub(&mut self, e: &Edge) {
        self.a -= e.a;
        self.ad -= e.ad;
        for c in 0..2 {
            self.s[c] -= e.s[c];
            self.sd[c] -= e.sd[c];
        }
    }

    /// `A |c|^2` and its rate of change.
    #[inline(always)]
    fn moment(&self) -> (f64, f64) {
        let (a, ad, s, sd) = (self.a, self.ad, self.s, self.sd);
        if a.abs() < 1e-30 {
            return (0.0, 0.0);
        }
        // A |c|^2 = |S|^2 / (36 A), c = S / (6 A)
        let s2 = dot(s, s);
        (
            s2 / (36.0 * a),
            (2.0 * dot(s, sd) * a - s2 * ad) / (36.0 * a * a),
        )
    }
}

/// `A |c|^2` of a polygon of `M` vertices and its rate of change, given vertex velocities.
#[cfg(test)]
fn area_moment<const M: usize>(p: &[V2; M], v: &[V2; M]) -> (f64, f64) {
    let mut sums = Sums::default();
    for i in 0..M {
        // The next vertex, without a division: the last edge closes back to vertex 0.
        let j = if i + 1 == M { 0 } else { i + 1 };
        sums.add(&Edge::new(p[i], p[j], v[i], v[j]));
    }
    sums.moment()
}

/// Fluid inertia `I_F` [kg m^2] and its rate `dI_F/dt` [kg m^2/s] from joint positions and
/// velocities (film indexing, `vel[j]` the velocity of joint j).
///
/// Each slice's sums run over its edges in the order (Rk, Rk+1, Lk+1, Lk); the rung
/// Rk -> Lk is computed once and enters slice k-1 forward and slice k backward.
pub fn fluid_inertia(
    f: &FilmLayout,
    kin: &Kinematics,
    vel: &[V2],
    density: f64,
    depth: f64,
) -> (f64, f64) {
    let n = f.n;
    let (right, left) = (&kin.right[..=n], &kin.left[..n]);
    let (vr, vl) = (&vel[..=n], &vel[n + 1..2 * n + 1]);
    let (mut i, mut id) = (0.0, 0.0);
    // The rung Rk -> Lk.
    let mut rung = Edge::new(right[0], left[0], vr[0], vl[0]);
    for k in 0..n - 1 {
        let next = Edge::new(right[k + 1], left[k + 1], vr[k + 1], vl[k + 1]);
        let mut sums = Sums::first(&Edge::new(right[k], right[k + 1], vr[k], vr[k + 1]));
        sums.add(&next);
        sums.add(&Edge::new(left[k + 1], left[k], vl[k + 1], vl[k]));
        sums.sub(&rung);
        let (m, md) = sums.moment();
        i += m;
        id += md;
        rung = next;
    }
    // The apex triangle (Rn, Rn+1, Ln): its last edge is the rung Rn -> Ln backward.
    let mut sums = Sums::first(&Edge::new(right[n - 1], right[n], vr[n - 1], vr[n]));
    sums.add(&Edge::new(right[n], left[n - 1], vr[n], vl[n - 1]));
    sums.sub(&rung);
    let (m, md) = sums.moment();
    i += m;
    id += md;
    (density * depth * i, density * depth * id)
}

/// Directional derivatives of [`area_moment`]'s `(A |c|^2, d/dt A |c|^2)` when the vertices
/// move by `dp` and their velocities by `dv` (forward mode, by hand).
#[inline]
fn area_moment_tangent<const M: usize>(
    p: &[V2; M],
    v: &[V2; M],
    dp: &[V2; M],
    dv: &[V2; M],
) -> (f64, f64) {
    let (mut a, mut ad, mut da, mut dad) = (0.0, 0.0, 0.0, 0.0);
    let (mut s, mut sd, mut ds, mut dsd) = ([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
    for i in 0..M {
        let j = if i + 1 == M { 0 } else { i + 1 };
        let w = cross(p[i], p[j]);
        let wd = cross(v[i], p[j]) + cross(p[i], v[j]);
        let dw = cross(dp[i], p[j]) + cross(p[i], dp[j]);
        let dwd = cross(dv[i], p[j]) + cross(v[i], dp[j]) + cross(dp[i], v[j]) + cross(p[i], dv[j]);
        a += 0.5 * w;
        ad += 0.5 * wd;
        da += 0.5 * dw;
        dad += 0.5 * dwd;
        let (ps, vs) = (add(p[i], p[j]), add(v[i], v[j]));
        let (dps, dvs) = (add(dp[i], dp[j]), add(dv[i], dv[j]));
        for c in 0..2 {
            s[c] += ps[c] * w;
            sd[c] += vs[c] * w + ps[c] * wd;
            ds[c] += dps[c] * w + ps[c] * dw;
            dsd[c] += dvs[c] * w + vs[c] * dw + dps[c] * wd + ps[c] * dwd;
        }
    }
    if a.abs() < 1e-30 {
        return (0.0, 0.0);
    }
    // m = |S|^2 / (36 A); md = N / (36 A^2) with N = 2 S.Sd A - |S|^2 Ad.
    let (s2, ssd) = (dot(s, s), dot(s, sd));
    let (ds2, dssd) = (2.0 * dot(s, ds), dot(ds, sd) + dot(s, dsd));
    let num = 2.0 * ssd * a - s2 * ad;
    let dnum = 2.0 * dssd * a + 2.0 * ssd * da - ds2 * ad - s2 * dad;
    (
        (ds2 * a - s2 * da) / (36.0 * a * a),
        dnum / (36.0 * a * a) - 2.0 * num * da / (36.0 * a * a * a),
    )
}

/// Directional derivatives of [`fluid_inertia`]'s `(I_F, dI_F/dt)` when the joints move by
/// `dpos` and their velocities by `dvel` (both film indexing) [kg m^2, kg m^2/s].
pub fn fluid_inertia_tangent(
    f: &FilmLayout,
    kin: &Kinematics,
    vel: &[V2],
    dpos: &[V2],
    dvel: &[V2],
    density: f64,
    depth: f64,
) -> (f64, f64) {
    let n = f.n;
    let (r, l) = (|k: usize| k, |k: usize| n + 1 + k);
    let (mut i, mut id) = (0.0, 0.0);
    fn slice<const M: usize>(
        idx: [usize; M],
        p: &[V2; M],
        vel: &[V2],
        dpos: &[V2],
        dvel: &[V2],
    ) -> (f64, f64) {
        let v = idx.map(|j| vel[j]);
        let dp = idx.map(|j| dpos[j]);
        let dv = idx.map(|j| dvel[j]);
        area_moment_tangent(p, &v, &dp, &dv)
    }
    for k in 0..n - 1 {
        let p = [kin.right[k], kin.right[k + 1], kin.left[k + 1], kin.left[k]];
        let (a, b) = slice([r(k), r(k + 1), l(k + 1), l(k)], &p, vel, dpos, dvel);
        i += a;
        id += b;
    }
    let p = [kin.right[n - 1], kin.right[n], kin.left[n - 1]];
    let (a, b) = slice([r(n - 1), r(n), l(n - 1)], &p, vel, dpos, dvel);
    i += a;
    id += b;
    (density * depth * i, density * depth * id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_square_moment_and_rate() {
        // Square [1,2]x[0,1]: A = 1, c = (1.5, 0.5), A|c|^2 = 2.5.
        let p = [[1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0]];
        let v = [[1.0, 0.0]; 4]; // translating in +x at unit speed: d/dt = 2 c_x = 3
        let (m, md) = area_moment(&p, &v);
        assert!(
            (m - 2.5).abs() < 1e-12 && (md - 3.0).abs() < 1e-12,
            "{m} {md}"
        );
    }
}
