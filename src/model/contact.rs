//! Penalty contact between the fin and the film joints only (Eqs. 2, 10, 11).
//!
//! The fin is a side-aware stadium: the plate `0 <= s <= L_fin` with round ends of radius h
//! at the tip (centre `L_fin e`) and at the pivot (centre 0). Each joint belongs to one side
//! (right chain: sigma = -1, left chain: +1) and is measured in the fin's frame by `s = p.e`
//! along the fin and `v = sigma p.nn` across it, toward its own side. The penetration D is C1
//! in p everywhere:
//! - plate: `D = h - v`, for either sign of v, so a joint that sinks past the mid-plane is
//!   still pushed back to its own side and never tunnels through;
//! - end caps, with `u >= 0` the distance past the end along the axis and `r = |(u, v)|`:
//!   `D = h - r` on the own side (`v >= 0`, the round cap), `D = h - (u^2 - v^2) / r` on the
//!   far side (`v < 0`; in polar form `h - r cos 2a`), which meets the plate law with its
//!   gradient at `u = 0` and the round cap with its gradient at `v = 0`.
//!
//! The joint takes `F = fn n` with `n = -grad_p D` (unit except on the far-side caps) and
//! `fn = max(0, K_p D + B_p dD/dt)` where `D > 0`; the fin takes `-F` at the joint's position.
//! D depends on p only through the fin's frame, so `dD/dt = -n . v_joint + omega (p x n)_z`.

use super::film::{FilmLayout, Kinematics};
use super::vec2::{cross, dot, unit, V2};

/// The contact geometry of one joint at one configuration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactGeom {
    /// Penetration D [m]; positive in contact. C1 in the joint's position and the fin's
    /// angle, so it is also the joint's event indicator: every sign change is an onset or a
    /// release.
    pub depth: f64,
    /// `n = -grad_p D`: the direction the force pushes the joint, scaled by the force per
    /// unit of `fn` (unit on the plate and the own-side caps, of length 1 to 2 on the
    /// far-side caps) [1].
    pub normal: V2,
    /// `dn/dp`, the Jacobian of the normal in the joint's position (minus the Hessian of D;
    /// symmetric) [1/m]: what an exact linearisation of the contact force needs.
    pub normal_jacobian: [[f64; 2]; 2],
}

/// D and its first and second derivatives in the fin-frame coordinates (s, v).
struct Local {
    d: f64,
    d_s: f64,
    d_v: f64,
    d_ss: f64,
    d_sv: f64,
    d_vv: f64,
}

/// An end cap's penetration in fin-frame coordinates: `s` along the fin from the pivot, `v`
/// across it toward the joint's own side, for a joint past either end (`s > L` or `s < 0`;
/// the plate law, between the ends, is [`contact_geometry_along`]'s). The second derivatives
/// are computed only where `SECOND` holds or the joint touches (D > 0); they are zero
/// otherwise.
#[inline(always)]
fn end_cap<const SECOND: bool>(s: f64, v: f64, fin_length: f64, h: f64) -> Local {
    // Past the tip, u = s - L grows with s (du/ds = +1); behind the pivot u = -s (du/ds = -1).
    let (u, du_ds) = if s > fin_length {
        (s - fin_length, 1.0)
    } else {
        (-s, -1.0)
    };
    // u > 0 strictly here (s > L implies s - L > 0 in floating point), so r > 0. |u| and |v|
    // are lengths of the order of the fin, whose squares neither overflow nor underflow (that
    // would take a joint within 1e-154 m of a cap's centre, h deep), so r is the plain square
    // root rather than `hypot`, and both laws take one reciprocal of r (r^3, r^5 from it).
    let (u2, v2) = (u * u, v * v);
    let r = (u2 + v2).sqrt();
    let inv_r = 1.0 / r;
    // g(u, v) with D = h - g, and g's derivatives in (u, v).
    let (g, g_u, g_v, second) = if v >= 0.0 {
        // Own side: the round cap, g = r; its Hessian is (v^2, -u v, u^2) / r^3.
        let g = r;
        let (g_uu, g_uv, g_vv) = if SECOND || h - g > 0.0 {
            let inv_r3 = inv_r * inv_r * inv_r;
            (v2 * inv_r3, -u * v * inv_r3, u2 * inv_r3)
        } else {
            (0.0, 0.0, 0.0)
        };
        (g, u * inv_r, v * inv_r, (g_uu, g_uv, g_vv))
    } else {
        // Far side (v < 0, so r > 0): g = (u^2 - v^2) / r = r cos 2a, with gradient
        // (u (u^2 + 3 v^2), -v (3 u^2 + v^2)) / r^3 and Hessian 3 (v^2 (v^2 - u^2),
        // u v (u^2 - v^2), u^2 (v^2 - u^2)) / r^5.
        let inv_r3 = inv_r * inv_r * inv_r;
        let g = (u2 - v2) * inv_r;
        let (g_uu, g_uv, g_vv) = if SECOND || h - g > 0.0 {
            let inv_r5 = inv_r3 * inv_r * inv_r;
            (
                3.0 * v2 * (v2 - u2) * inv_r5,
                3.0 * u * v * (u2 - v2) * inv_r5,
                3.0 * u2 * (v2 - u2) * inv_r5,
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        (
            g,
            u * (u2 + 3.0 * v2) * inv_r3,
            -v * (3.0 * u2 + v2) * inv_r3,
            (g_uu, g_uv, g_vv),
        )
    };
    let (g_uu, g_uv, g_vv) = second;
    Local {
        d: h - g,
        d_s: -du_ds * g_u,
        d_v: -g_v,
        d_ss: -g_uu,
        d_sv: -du_ds * g_uv,
        d_vv: -g_vv,
    }
}

/// Penetration, normal and normal Jacobian of a joint at `p`, side sign `sigma`, fin at
/// angle `theta`.
pub fn contact_geometry(p: V2, sigma: f64, theta: f64, fin_length: f64, h: f64) -> ContactGeom {
    contact_geometry_along::<true>(p, sigma, unit(theta), fin_length, h)
}

/// As [`contact_geometry`], with the fin's unit vector `e = (cos theta, sin theta)` given.
/// Without `SECOND`, the normal Jacobian is computed only where the joint touches (D > 0)
/// and is zero elsewhere.
#[inline(always)]
fn contact_geometry_along<const SECOND: bool>(
    p: V2,
    sigma: f64,
    e: V2,
    fin_length: f64,
    h: f64,
) -> ContactGeom {
    // Unit vectors of s and v in the plane: grad s = e, grad v = w = sigma nn.
    let w = [-sigma * e[1], sigma * e[0]];
    let (s, v) = (dot(p, e), dot(p, w));
    if (0.0..=fin_length).contains(&s) {
        // The plate: D = h - v, so n = -grad_p D = w and the Hessian is zero.
        return ContactGeom {
            depth: h - v,
            normal: w,
            normal_jacobian: [[0.0; 2]; 2],
        };
    }
    let loc = end_cap::<SECOND>(s, v, fin_length, h);
    let normal = [
        -(loc.d_s * e[0] + loc.d_v * w[0]),
        -(loc.d_s * e[1] + loc.d_v * w[1]),
    ];
    if !SECOND && loc.d <= 0.0 {
        return ContactGeom {
            depth: loc.d,
            normal,
            normal_jacobian: [[0.0; 2]; 2],
        };
    }
    // -Hess_p D = -(D_ss e e^T + D_sv (e w^T + w e^T) + D_vv w w^T).
    let jac = |a: usize, b: usize| {
        -(loc.d_ss * e[a] * e[b] + loc.d_sv * (e[a] * w[b] + w[a] * e[b]) + loc.d_vv * w[a] * w[b])
    };
    let off = jac(0, 1);
    ContactGeom {
        depth: loc.d,
        normal,
        normal_jacobian: [[jac(0, 0), off], [off, jac(1, 1)]],
    }
}

/// Side sign of film joint `j`: -1 for the right chain, +1 for the left.
pub fn side_sign(f: &FilmLayout, j: usize) -> f64 {
    if f.is_right(j) {
        -1.0
    } else {
        1.0
    }
}

/// The geometry of every joint (film indexing) into `out`: depth and normal everywhere, the
/// normal Jacobian where the joint touches (D > 0; zero elsewhere, where nothing reads it).
pub fn contact_geometries(
    f: &FilmLayout,
    kin: &Kinematics,
    theta: f64,
    fin_length: f64,
    h: f64,
    out: &mut [ContactGeom],
) {
    let e = unit(theta);
    let n = f.n;
    let (right, left) = out.split_at_mut(n + 1);
    for (g, &p) in right.iter_mut().zip(&kin.right[..=n]) {
        *g = contact_geometry_along::<false>(p, -1.0, e, fin_length, h);
    }
    for (g, &p) in left.iter_mut().zip(&kin.left[..n]) {
        *g = contact_geometry_along::<false>(p, 1.0, e, fin_length, h);
    }
}

/// `dD/dtheta = (p x n)_z` for a joint at `p` [m/rad]: the penetration rate's part from the
/// fin's motion (dD/dt = -n . v_joint + omega (p x n)_z), and minus the fin's torque about
/// the pivot per unit of normal force.
pub fn fin_rate_factor(p: V2, g: &ContactGeom) -> f64 {
    cross(p, g.normal)
}

/// The penalty law of one fin-joint contact: `fn = max(0, K_p D + B_p dD/dt)` where D > 0.
/// The physics (the rate solve) and the tests call these, and nothing else defines the law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Penalty {
    /// Penalty stiffness K_p [N/m].
    pub kp: f64,
    /// Penalty damping B_p [N s/m] (positive).
    pub bp: f64,
}

impl Penalty {
    /// Normal force `fn` at penetration `depth` and penetration rate `rate` [N]; zero out of
    /// contact (D <= 0) and where the damper would pull (the law clips at zero).
    pub fn force(&self, depth: f64, rate: f64) -> f64 {
        if depth > 0.0 {
            (self.kp * depth + self.bp * rate).max(0.0)
        } else {
            0.0
        }
    }

    /// `d fn / d(dD/dt)`: B_p where the force is positive, else 0 [N s/m].
    pub fn slope(&self, depth: f64, rate: f64) -> f64 {
        if self.force(depth, rate) > 0.0 {
            self.bp
        } else {
            0.0
        }
    }

    /// The rate potential `fn^2 / (2 B_p)`, whose derivative in the rate is `fn` [W]: the
    /// contact's term of the convex function the film rates minimise.
    pub fn potential(&self, depth: f64, rate: f64) -> f64 {
        let f = self.force(depth, rate);
        f * f / (2.0 * self.bp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// The evaluation's geometry, which skips the second derivatives where a joint does not
    /// touch, has the full geometry's depth, normal and normal Jacobian at every touching
    /// joint on either end cap, side and face, and a zero normal Jacobian at every joint that
    /// does not touch.
    #[test]
    fn the_evaluations_geometry_has_the_hessian_exactly_where_the_joint_touches() {
        let (l, h) = (0.08, 0.001);
        let e = unit(0.3);
        let (mut touching, mut apart) = (0, 0);
        for sigma in [-1.0, 1.0] {
            let w = [-sigma * e[1], sigma * e[0]];
            for s in [-1.5, -0.9, -0.3]
                .map(|k| k * h)
                .into_iter()
                .chain([0.3, 0.9, 1.5].map(|k| l + k * h))
            {
                for v in [-0.9, -0.4, -0.05, 0.05, 0.4, 0.9, 1.5].map(|k| k * h) {
                    let p = [s * e[0] + v * w[0], s * e[1] + v * w[1]];
                    let fast = contact_geometry_along::<false>(p, sigma, e, l, h);
                    let full = contact_geometry_along::<true>(p, sigma, e, l, h);
                    assert_eq!((fast.depth, fast.normal), (full.depth, full.normal));
                    if full.depth > 0.0 {
                        touching += usize::from(full.normal_jacobian != [[0.0; 2]; 2]);
                        assert_eq!(fast.normal_jacobian, full.normal_jacobian, "s {s}, v {v}");
                    } else {
                        apart += 1;
                        assert_eq!(fast.normal_jacobian, [[0.0; 2]; 2], "s {s}, v {v}");
                    }
                }
            }
        }
        assert!(
            touching >= 10 && apart >= 10,
            "{touching} touching, {apart} apart"
        );
    }

    #[test]
    fn force_is_continuous_across_the_tip_corner_on_own_side() {
        let (l, h) = (0.08, 0.001);
        // A right joint (sigma = -1) just right of the fin's tip (fin along +y), inside by 0.2h.
        let x = 0.8 * h;
        let before = contact_geometry([x, l - 1e-12], -1.0, FRAC_PI_2, l, h);
        let after = contact_geometry([x, l + 1e-12], -1.0, FRAC_PI_2, l, h);
        assert!((before.depth - after.depth).abs() < 1e-9);
        assert!((before.normal[0] - after.normal[0]).abs() < 1e-6);
        assert!(before.depth > 0.0 && before.normal[0] > 0.99);
    }

    #[test]
    fn wrong_side_joint_is_pushed_back_not_through() {
        let (l, h) = (0.08, 0.001);
        // A right joint that has crossed to the left of the plate is still pushed right.
        let g = contact_geometry([-0.5 * h, 0.04], -1.0, FRAC_PI_2, l, h);
        assert!(g.depth > h && g.normal[0] > 0.99, "{g:?}");
    }

    #[test]
    fn far_away_joints_do_not_touch() {
        let (l, h) = (0.08, 0.001);
        // Behind the pivot, beside the plate, beyond the tip on the own side.
        assert!(contact_geometry([0.0005, -0.0015], -1.0, FRAC_PI_2, l, h).depth < 0.0);
        assert!(contact_geometry([0.006, 0.05], -1.0, FRAC_PI_2, l, h).depth < 0.0);
        assert!(contact_geometry([0.0, 0.0815], -1.0, FRAC_PI_2, l, h).depth < 0.0);
        assert!(contact_geometry([0.0, 0.0805], -1.0, FRAC_PI_2, l, h).depth > 0.0);
        // The pivot's round end touches like the tip's.
        assert!(contact_geometry([0.0, -0.0005], -1.0, FRAC_PI_2, l, h).depth > 0.0);
    }

    #[test]
    fn penalty_law() {
        let p = Penalty { kp: 300.0, bp: 0.1 };
        assert_eq!(p.force(1e-3, 0.0), 0.3);
        assert_eq!(p.force(1e-3, 1.0), 0.3 + 0.1);
        assert_eq!(p.force(1e-3, -4.0), 0.0);
        assert_eq!(p.force(-1e-3, 5.0), 0.0);
        assert_eq!(p.force(0.0, 5.0), 0.0);
        assert_eq!(p.slope(1e-3, 0.0), 0.1);
        assert_eq!(p.slope(1e-3, -4.0), 0.0);
        assert_eq!(p.slope(-1e-3, 1.0), 0.0);
        assert!((p.potential(1e-3, 1.0) - 0.4 * 0.4 / 0.2).abs() < 1e-15);
        assert_eq!(p.potential(1e-3, -4.0), 0.0);
    }
}
