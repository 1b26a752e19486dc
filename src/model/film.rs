//! The film as a closed loop of massless links: layout, kinematics and loop closure only.
//!
//! Joint indexing (0-based, "right chain first"): joints `0..=n` are R1..R(n+1) (R1 fixed at
//! (+a, 0), R(n+1) the apex), joints `n+1..=2n` are L1..Ln (L1 fixed at (-a, 0)). Link k of a
//! chain starts at its joint k and points along the sum of the chain's joint angles up to k.
//! The loop is cut in left link n: right link n+1 is the same material link traversed back, so
//! the closure is `end of right link n+1 == Ln` and `phiR(n+1) == phiL(n) + pi`.

use super::params::Params;
use super::vec2::{cross, rot90, sub, V2};
use std::f64::consts::PI;

/// The film's discretisation and its per-joint constants, derived from [`Params`] and the
/// refinement factor. Rebuild it when a tunable parameter changes ([`FilmLayout::new`] is cheap).
#[derive(Debug, Clone, PartialEq)]
pub struct FilmLayout {
    /// Refinement factor m: every chapter link is split into m links.
    pub refine: usize,
    /// Links per half loop, n = 20 m.
    pub n: usize,
    /// Link length l = link_length / m [m].
    pub l: f64,
    /// Rest angle of every joint [rad] (Eq. 18 at the refined indices; zero elsewhere).
    pub rest: Vec<f64>,
    /// `(cos, sin)` of every joint's rest angle: the rest rotation the kinematics composes
    /// with each joint's bend from rest (`(1, 0)` where the rest angle is zero).
    pub rest_rot: Vec<V2>,
    /// Joint stiffness k = 2 EI / l [N m/rad] (scales as 1/l).
    pub k: f64,
    /// Joint damping b = b_chapter * (l_chapter / l) [N m s/rad] (scales as 1/l).
    pub b: f64,
    /// Penalty stiffness per joint, K_p * (l / l_chapter) [N/m] (scales as l).
    pub kp: f64,
    /// Penalty damping per joint, B_p * (l / l_chapter) [N s/m] (scales as l).
    pub bp: f64,
    /// Drag factor per link, c = 1/2 C_d rho_w d l [kg/m] (drag area scales as l).
    pub drag_c: f64,
    /// Base joint positions R1 = (a, 0) and L1 = (-a, 0) [m].
    pub base: [V2; 2],
}

/// Number of chapter links per half loop (n at m = 1).
pub const CHAPTER_N: usize = 20;

impl FilmLayout {
    /// Builds the layout for refinement `refine` (at least 1).
    pub fn new(p: &Params, refine: usize) -> Self {
        let m = refine.max(1);
        let n = CHAPTER_N * m;
        let l = p.link_length / m as f64;
        let scale = 1.0 / m as f64; // l / l_chapter
        let mut rest = vec![0.0; 2 * n + 1];
        // Bends at the chapter's heights: R1, R17, R21 and L1, L17 of the 5 mm film.
        rest[0] = p.rest_r1;
        rest[16 * m] = p.rest_r17;
        rest[n] = p.rest_r21;
        rest[n + 1] = p.rest_l1;
        rest[n + 1 + 16 * m] = p.rest_l17;
        let rest_rot = rest
            .iter()
            .map(|&r: &f64| {
                let (s, c) = r.sin_cos();
                [c, s]
            })
            .collect();
        FilmLayout {
            refine: m,
            n,
            l,
            rest,
            rest_rot,
            k: 2.0 * p.ei / l,
            b: p.joint_damping / scale,
            kp: p.contact_stiffness * scale,
            bp: p.contact_damping * scale,
            drag_c: 0.5 * p.drag_coefficient * p.water_density * p.depth * l,
            base: [[p.base_half_width, 0.0], [-p.base_half_width, 0.0]],
        }
    }

    /// Number of joints, 2n + 1.
    pub fn joints(&self) -> usize {
        2 * self.n + 1
    }

    /// Number of physical links, 2n (right links 1..n+1, left links 1..n-1).
    pub fn links(&self) -> usize {
        2 * self.n
    }

    /// True for a joint of the right chain (R1..R(n+1)).
    pub fn is_right(&self, j: usize) -> bool {
        j <= self.n
    }
}

/// Positions and link directions of the film at one configuration.
#[derive(Debug, Clone, Default)]
pub struct Kinematics {
    /// Right chain points: R1..R(n+1), then the end of right link n+1 (n+2 points) [m].
    pub right: Vec<V2>,
    /// Left chain points: L1..Ln, then the end of the cut left link n (n+1 points) [m].
    pub left: Vec<V2>,
    /// Absolute link angles of the right chain, phiR_1..phiR_(n+1) [rad].
    pub phi_right: Vec<f64>,
    /// Absolute link angles of the left chain, phiL_1..phiL_n [rad].
    pub phi_left: Vec<f64>,
    /// `tan(d_j / 2)` of every joint's bend from rest `d_j = q_j - rest_j` (film indexing,
    /// 2n+1 entries): the joint's rotation and its spring torque `k tan(d_j / 2)` both come
    /// from it. Meaningful for |d_j| < pi (a bend of pi is a folded joint).
    pub half_tan: Vec<f64>,
}

impl Kinematics {
    /// Preallocated for a layout.
    pub fn new(f: &FilmLayout) -> Self {
        Kinematics {
            right: vec![[0.0; 2]; f.n + 2],
            left: vec![[0.0; 2]; f.n + 1],
            phi_right: vec![0.0; f.n + 1],
            phi_left: vec![0.0; f.n],
            half_tan: vec![0.0; f.joints()],
        }
    }

    /// Position of joint `j` (film indexing).
    pub fn joint(&self, f: &FilmLayout, j: usize) -> V2 {
        if f.is_right(j) {
            self.right[j]
        } else {
            self.left[j - f.n - 1]
        }
    }
}

/// Forward kinematics of both chains from the joint angles `q` (2n+1 of them).
///
/// No sine or cosine of an absolute angle: each joint's bend from rest `d = q - rest` gives
/// `t = tan(d / 2)` (kept in [`Kinematics::half_tan`]) and the bend's rotation
/// `(cos d, sin d) = ((1 - t^2), 2 t) / (1 + t^2)`, composed with the rest angle's rotation;
/// the link directions are the products of these along the chain (complex multiplication).
/// The absolute angles `phi` are still the prefix sums of `q` (the closure residual reads them).
pub fn film_kinematics(f: &FilmLayout, q: &[f64], kin: &mut Kinematics) {
    let n = f.n;
    let l = f.l;
    // The half-angle tangents first, in a loop of their own: the walk below then makes no
    // calls, so its running direction and point stay in registers.
    let nj = f.joints();
    for ((t, &a), &r) in kin.half_tan[..nj]
        .iter_mut()
        .zip(&q[..nj])
        .zip(&f.rest[..nj])
    {
        *t = (0.5 * (a - r)).tan();
    }
    let walk = |base: V2,
                angles: &[f64],
                rest: &[f64],
                rest_rot: &[V2],
                half_tan: &[f64],
                pts: &mut [V2],
                phis: &mut [f64]| {
        let m = angles.len();
        let (rest, rest_rot, half_tan) = (&rest[..m], &rest_rot[..m], &half_tan[..m]);
        let (pts, phis) = (&mut pts[..=m], &mut phis[..m]);
        let mut phi = 0.0;
        let mut dir = [1.0, 0.0];
        let [mut x, mut y] = base;
        pts[0] = base;
        let joints = angles.iter().zip(half_tan).zip(rest.iter().zip(rest_rot));
        for ((pt, out), ((&a, &t), (&r, &rr))) in pts[1..].iter_mut().zip(phis).zip(joints) {
            phi += a;
            *out = phi;
            let t2 = t * t;
            let inv = 1.0 / (1.0 + t2);
            let mut rel = [(1.0 - t2) * inv, 2.0 * t * inv];
            if r != 0.0 {
                rel = [
                    rr[0] * rel[0] - rr[1] * rel[1],
                    rr[0] * rel[1] + rr[1] * rel[0],
                ];
            }
            dir = [
                dir[0] * rel[0] - dir[1] * rel[1],
                dir[0] * rel[1] + dir[1] * rel[0],
            ];
            x += l * dir[0];
            y += l * dir[1];
            *pt = [x, y];
        }
    };
    let (ht_right, ht_left) = kin.half_tan.split_at(n + 1);
    walk(
        f.base[0],
        &q[..=n],
        &f.rest[..=n],
        &f.rest_rot[..=n],
        ht_right,
        &mut kin.right,
        &mut kin.phi_right,
    );
    walk(
        f.base[1],
        &q[n + 1..],
        &f.rest[n + 1..],
        &f.rest_rot[n + 1..],
        ht_left,
        &mut kin.left,
        &mut kin.phi_left,
    );
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

/// The 3 closure residuals: end of right link n+1 minus Ln (x, y) [m], and
/// phiR(n+1) - phiL(n) - pi wrapped [rad].
pub fn closure_residual(f: &FilmLayout, kin: &Kinematics) -> [f64; 3] {
    let n = f.n;
    let end = kin.right[n + 1];
    let ln = kin.left[n - 1];
    [
        end[0] - ln[0],
        end[1] - ln[1],
        wrap_angle(kin.phi_right[n] - kin.phi_left[n - 1] - PI),
    ]
}

/// Size of the closure residual as a length [m]: the position error plus the angle error
/// times the link length (the gap the angle error opens at the far end of the cut link).
pub fn closure_norm(f: &FilmLayout, g: &[f64; 3]) -> f64 {
    (g[0] * g[0] + g[1] * g[1]).sqrt() + g[2].abs() * f.l
}

/// The closure Jacobian G = dg/dq (3 rows, 2n+1 columns, row-major into `jac`).
pub fn closure_jacobian(f: &FilmLayout, kin: &Kinematics, jac: &mut [f64]) {
    let nj = f.joints();
    let n = f.n;
    debug_assert_eq!(jac.len(), 3 * nj);
    // Every entry is written once (no fill): the rows split at the chains.
    let (gx, rest) = jac.split_at_mut(nj);
    let (gy, ga) = rest.split_at_mut(nj);
    let (gx_r, gx_l) = gx.split_at_mut(n + 1);
    let (gy_r, gy_l) = gy.split_at_mut(n + 1);
    let (ga_r, ga_l) = ga[..nj].split_at_mut(n + 1);
    let end = kin.right[n + 1];
    for (((x, y), a), &pj) in gx_r
        .iter_mut()
        .zip(gy_r.iter_mut())
        .zip(ga_r.iter_mut())
        .zip(&kin.right[..=n])
    {
        // d(end)/d(thetaR_j) = z x (end - R_j)
        let d = rot90(sub(end, pj));
        *x = d[0];
        *y = d[1];
        *a = 1.0;
    }
    let ln = kin.left[n - 1];
    // Ln depends on thetaL_1..thetaL_(n-1) only.
    for ((x, y), &pk) in gx_l[..n - 1]
        .iter_mut()
        .zip(gy_l[..n - 1].iter_mut())
        .zip(&kin.left[..n - 1])
    {
        let d = rot90(sub(ln, pk));
        *x = -d[0];
        *y = -d[1];
    }
    gx_l[n - 1] = 0.0;
    gy_l[n - 1] = 0.0;
    ga_l.fill(-1.0);
}

/// Projects `q` onto the closure manifold: the nearest closed configuration in the joint
/// angles (the minimal-norm correction). Each iteration linearises the closure at the current
/// iterate and takes the point of that plane nearest the *original* angles
/// (`q = q0 + G^T y`, `G G^T y = -(g + G (q0 - q))`); at the fixed point `g = 0` and the
/// correction is normal to the manifold. Plain Gauss-Newton would stop at a closed point that
/// depends on how the closure is parametrised (the cut link is in the right chain), which
/// breaks the model's mirror symmetry by ~1e-8 rad. Returns the final residual norm [m].
pub fn project_closure(f: &FilmLayout, q: &mut [f64], tol: f64) -> f64 {
    let nj = f.joints();
    let q0 = q.to_vec();
    let mut kin = Kinematics::new(f);
    let mut jac = vec![0.0; 3 * nj];
    let mut res = f64::INFINITY;
    for _ in 0..100 {
        film_kinematics(f, q, &mut kin);
        let g = closure_residual(f, &kin);
        res = closure_norm(f, &g);
        closure_jacobian(f, &kin, &mut jac);
        let gm = nalgebra::DMatrix::from_row_slice(3, nj, &jac);
        let offset =
            nalgebra::DVector::from_iterator(nj, q0.iter().zip(q.iter()).map(|(a, b)| a - b));
        let rhs = -(nalgebra::Vector3::from(g) + &gm * offset);
        let Some(y) = (&gm * gm.transpose()).lu().solve(&rhs) else {
            break;
        };
        let next = gm.transpose() * y;
        let mut change = 0.0f64;
        for ((qi, q0i), d) in q.iter_mut().zip(&q0).zip(next.iter()) {
            change = change.max((q0i + d - *qi).abs());
            *qi = q0i + d;
        }
        if res <= tol && change <= 1e-15 {
            break;
        }
    }
    film_kinematics(f, q, &mut kin);
    closure_norm(f, &closure_residual(f, &kin))
        .min(res.max(0.0))
        .max(0.0)
}

/// Signed enclosed area of the loop, by the shoelace formula over R1..R(n+1), Ln..L1 [m^2].
pub fn enclosed_area(f: &FilmLayout, kin: &Kinematics) -> f64 {
    let n = f.n;
    let mut pts: Vec<V2> = kin.right[..=n].to_vec();
    pts.extend(kin.left[..n].iter().rev());
    let mut a = 0.0;
    for i in 0..pts.len() {
        a += cross(pts[i], pts[(i + 1) % pts.len()]);
    }
    0.5 * a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chapter_rest_shape_nearly_closes_and_apex_is_on_axis() {
        let p = Params::default();
        let f = FilmLayout::new(&p, 1);
        let mut kin = Kinematics::new(&f);
        film_kinematics(&f, &f.rest, &mut kin);
        let g = closure_residual(&f, &kin);
        // docs/model.md: with a = 0.01 the design closes to about 10 micrometres.
        assert!(closure_norm(&f, &g) < 5e-5, "g = {g:?}");
        let apex = kin.right[f.n];
        assert!(
            apex[0].abs() < 1e-4 && (apex[1] - 0.0990).abs() < 5e-4,
            "{apex:?}"
        );
    }

    #[test]
    fn refined_rest_shape_is_the_same_polygon() {
        let p = Params::default();
        let f1 = FilmLayout::new(&p, 1);
        let f4 = FilmLayout::new(&p, 4);
        let (mut k1, mut k4) = (Kinematics::new(&f1), Kinematics::new(&f4));
        film_kinematics(&f1, &f1.rest, &mut k1);
        film_kinematics(&f4, &f4.rest, &mut k4);
        for i in 0..=f1.n {
            let (a, b) = (k1.right[i], k4.right[4 * i]);
            assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
        }
        for i in 0..f1.n {
            let (a, b) = (k1.left[i], k4.left[4 * i]);
            assert!((a[0] - b[0]).abs() < 1e-12 && (a[1] - b[1]).abs() < 1e-12);
        }
        assert!((enclosed_area(&f1, &k1) - enclosed_area(&f4, &k4)).abs() < 1e-6);
    }
}
