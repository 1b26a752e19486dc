//! Inertia of the enclosed fluid carried by the fin only (Eq. 4).
//!
//! Slice k (k = 1..n) is the quadrilateral (Rk, Rk+1, Lk+1, Lk) of joint positions; slice n is
//! the triangle (Rn, Rn+1, Ln) at the apex. `I_F = sum rho d A_k |c_k|^2` about the pivot.
//! The signed area is used, so a slice the fin folds over counts with its net area.

use super::film::{FilmLayout, Kinematics};
use super::vec2::{add, cross, dot, scale, sub, V2};

/// A polygon's moment terms: `W = 2 A` (twice the signed area), `dW/dt`, `S = 6 A c` (c the
/// centroid) and `dS/dt`. They add over the triangles a polygon splits into.
#[derive(Clone, Copy)]
struct Moments {
    w: f64,
    wd: f64,
    s: V2,
    sd: V2,
}

impl Moments {
    /// The triangle (p1, p2, p3) with vertex velocities v1, v2, v3, from its edges out of p1:
    /// `W = (p2 - p1) x (p3 - p1)` and `S = W (p1 + p2 + p3)` (`6 A c = 2 A (p1 + p2 + p3)`).
    /// Differences first: the terms are of the triangle's size, not its distance from the
    /// pivot.
    #[inline(always)]
    fn triangle(p: [V2; 3], v: [V2; 3]) -> Self {
        let (d2, d3) = (sub(p[1], p[0]), sub(p[2], p[0]));
        let (e2, e3) = (sub(v[1], v[0]), sub(v[2], v[0]));
        let q = add(add(p[0], p[2]), p[1]);
        let u = add(add(v[0], v[2]), v[1]);
        Self::with_sum(cross(d2, d3), cross(e2, d3) + cross(d2, e3), q, u)
    }

    /// A triangle's terms from `W`, `dW/dt`, its vertex sum q and the sum's rate u.
    #[inline(always)]
    fn with_sum(w: f64, wd: f64, q: V2, u: V2) -> Self {
        Moments {
            w,
            wd,
            s: scale(w, q),
            sd: add(scale(wd, q), scale(w, u)),
        }
    }

    /// The quadrilateral (p1, p2, p3, p4), split along its diagonal p1 p3 into the triangles
    /// (p1, p2, p3) and (p1, p3, p4), whose terms add (a fold counts with its net area). The
    /// triangles share the diagonal `p3 - p1` and the sum `p1 + p3`.
    #[inline(always)]
    fn quadrilateral(p: [V2; 4], v: [V2; 4]) -> Self {
        let (d2, d3, d4) = (sub(p[1], p[0]), sub(p[2], p[0]), sub(p[3], p[0]));
        let (e2, e3, e4) = (sub(v[1], v[0]), sub(v[2], v[0]), sub(v[3], v[0]));
        let (q13, u13) = (add(p[0], p[2]), add(v[0], v[2]));
        let a = Self::with_sum(
            cross(d2, d3),
            cross(e2, d3) + cross(d2, e3),
            add(q13, p[1]),
            add(u13, v[1]),
        );
        let b = Self::with_sum(
            cross(d3, d4),
            cross(e3, d4) + cross(d3, e4),
            add(q13, p[3]),
            add(u13, v[3]),
        );
        Moments {
            w: a.w + b.w,
            wd: a.wd + b.wd,
            s: add(a.s, b.s),
            sd: add(a.sd, b.sd),
        }
    }

    /// `A |c|^2` and its rate of change.
    #[inline(always)]
    fn moment(&self) -> (f64, f64) {
        let (w, wd, s, sd) = (self.w, self.wd, self.s, self.sd);
        if w.abs() < 2e-30 {
            // A degenerate slice (|A| < 1e-30 m^2) carries no fluid.
            return (0.0, 0.0);
        }
        // A |c|^2 = |S|^2 / (36 A) = |S|^2 / (18 W); its rate (2 S.Sd W - |S|^2 Wd) / (18 W^2).
        let s2 = dot(s, s);
        (
            s2 / (18.0 * w),
            (2.0 * dot(s, sd) * w - s2 * wd) / (18.0 * w * w),
        )
    }
}

/// `A |c|^2` of a polygon of `M` vertices and its rate of change, given vertex velocities: the
/// shoelace sums over its edges (`A = sum w / 2` and `S = sum (p_i + p_j) w` with
/// `w = p_i x p_j`), the reference the slices' triangle sums are tested against.
#[cfg(test)]
fn area_moment<const M: usize>(p: &[V2; M], v: &[V2; M]) -> (f64, f64) {
    let (mut w, mut wd, mut s, mut sd) = (0.0, 0.0, [0.0; 2], [0.0; 2]);
    for i in 0..M {
        // The next vertex, without a division: the last edge closes back to vertex 0.
        let j = if i + 1 == M { 0 } else { i + 1 };
        let we = cross(p[i], p[j]);
        let wde = cross(v[i], p[j]) + cross(p[i], v[j]);
        let (ps, vs) = (add(p[i], p[j]), add(v[i], v[j]));
        w += we;
        wd += wde;
        s = add(s, scale(we, ps));
        sd = add(sd, add(scale(wde, ps), scale(we, vs)));
    }
    Moments { w, wd, s, sd }.moment()
}

/// Fluid inertia `I_F` [kg m^2] and its rate `dI_F/dt` [kg m^2/s] from joint positions and
/// velocities (film indexing, `vel[j]` the velocity of joint j).
///
/// Each quadrilateral slice (Rk, Rk+1, Lk+1, Lk) is the two triangles either side of its
/// diagonal Rk Lk+1 ([`Moments::quadrilateral`]); the apex slice is one triangle.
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
    // Consecutive pairs of each chain: slice k's bottom and top joints on either side.
    let pairs = right
        .windows(2)
        .zip(left.windows(2))
        .zip(vr.windows(2).zip(vl.windows(2)));
    for ((r, l), (vr, vl)) in pairs {
        let slice = Moments::quadrilateral([r[0], r[1], l[1], l[0]], [vr[0], vr[1], vl[1], vl[0]]);
        let (m, md) = slice.moment();
        i += m;
        id += md;
    }
    // The apex triangle (Rn, Rn+1, Ln).
    let apex = Moments::triangle(
        [right[n - 1], right[n], left[n - 1]],
        [vr[n - 1], vr[n], vl[n - 1]],
    );
    let (m, md) = apex.moment();
    i += m;
    id += md;
    (density * depth * i, density * depth * id)
}

/// Directional derivatives of [`area_moment`]'s `(A |c|^2, d/dt A |c|^2)` when the vertices
/// move by `dp` and their velocities by `dv` (forward mode, by hand): the shoelace form of the
/// moments, which [`fluid_inertia`]'s triangle sums equal up to rounding.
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

    /// A slice of no area (a folded-flat or collapsed quadrilateral, or a triangle whose
    /// corners are in a line) has no moment and no rate: zero, not the 0/0 of its centroid.
    #[test]
    fn a_slice_of_no_area_has_no_moment() {
        let v = [[0.3, -0.1], [0.2, 0.4], [-0.5, 0.1], [0.0, 0.2]];
        let line = [[0.0, 0.0], [0.01, 0.02], [0.02, 0.04], [0.03, 0.06]];
        let point = [[0.01, 0.02]; 4];
        for p in [line, point] {
            assert_eq!(Moments::quadrilateral(p, v).moment(), (0.0, 0.0));
            assert_eq!(
                Moments::triangle([p[0], p[1], p[2]], [v[0], v[1], v[2]]).moment(),
                (0.0, 0.0)
            );
        }
    }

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
        let (m, md) = Moments::quadrilateral(p, v).moment();
        assert!(
            (m - 2.5).abs() < 1e-12 && (md - 3.0).abs() < 1e-12,
            "{m} {md}"
        );
    }

    /// The slices' triangle sums are the shoelace sums over the edges: slice-sized
    /// quadrilaterals and triangles a film's length from the pivot, convex, folded over
    /// (net area) and moving, to rounding.
    #[test]
    fn triangle_sums_are_the_shoelace_sums() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let close = |a: (f64, f64), b: (f64, f64)| {
            let scale = a.0.abs().max(b.0.abs());
            let rate_scale = a.1.abs().max(b.1.abs()).max(scale);
            (a.0 - b.0).abs() <= 1e-10 * scale && (a.1 - b.1).abs() <= 1e-10 * rate_scale
        };
        for case in 0..200 {
            // A 5 mm slice 0.01-0.1 m from the pivot; every fourth one folded (a vertex moved
            // across the opposite side).
            let c = [0.05 * next(), 0.1 * next().abs() + 0.01];
            let mut p = [[0.005, 0.0], [0.005, 0.005], [-0.005, 0.005], [-0.005, 0.0]];
            if case % 4 == 3 {
                p[1][0] = -0.009;
            }
            let mut v = [[0.0; 2]; 4];
            for (pi, vi) in p.iter_mut().zip(&mut v) {
                *pi = [c[0] + pi[0] + 0.002 * next(), c[1] + pi[1] + 0.002 * next()];
                *vi = [next(), next()];
            }
            let quad = Moments::quadrilateral(p, v).moment();
            assert!(close(quad, area_moment(&p, &v)), "{case}: {quad:?}");
            let (pt, vt) = ([p[0], p[1], p[2]], [v[0], v[1], v[2]]);
            let tri = Moments::triangle(pt, vt).moment();
            assert!(close(tri, area_moment(&pt, &vt)), "{case}: {tri:?}");
        }
    }
}
