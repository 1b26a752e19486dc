//! Penalty contact between the fin and the film joints only (Eqs. 2, 10, 11).
//!
//! The fin is the plate `0 <= s <= L_fin`, `|t| <= h`, with a round tip cap of radius h.
//! Each joint belongs to one side (right chain: sigma = -1, left chain: +1); on the plate the
//! penetration is side-aware, `D = h - sigma t`, so a joint can never tunnel through.

use super::film::{FilmLayout, Kinematics};
use super::vec2::{cross, dot, norm, scale, sub, unit, V2};

/// The contact geometry of one joint at one configuration.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactGeom {
    /// Penetration D [m]; positive in contact. Also the joint's event indicator (continuous
    /// except where a joint on the wrong side of the plate enters its band, i.e. tunnels).
    pub depth: f64,
    /// Unit contact normal: the direction the force pushes the joint (out of the fin).
    pub normal: V2,
    /// The point of the fin's axis the joint is measured from (s e on the plate, the tip on
    /// the cap) [m]; the fin's material velocity there enters dD/dt.
    pub fin_point: V2,
}

/// Penetration and normal of a joint at `p`, side sign `sigma`, fin at angle `theta`.
pub fn contact_geometry(p: V2, sigma: f64, theta: f64, fin_length: f64, h: f64) -> ContactGeom {
    contact_geometry_along(p, sigma, unit(theta), fin_length, h)
}

/// As [`contact_geometry`], with the fin's unit vector `e = (cos theta, sin theta)` given.
fn contact_geometry_along(p: V2, sigma: f64, e: V2, fin_length: f64, h: f64) -> ContactGeom {
    let nn = [-e[1], e[0]];
    let s = dot(p, e);
    let t = dot(p, nn);
    if s < 0.0 {
        // Behind the pivot: no contact. The indicator stays continuous at s = 0 for a joint
        // outside the plate's band, and changes sign where a joint in the band crosses s = 0.
        let plate = h - sigma * t;
        return ContactGeom {
            depth: plate.min(s),
            normal: scale(sigma, nn),
            fin_point: [0.0, 0.0],
        };
    }
    if s <= fin_length {
        ContactGeom {
            depth: h - sigma * t,
            normal: scale(sigma, nn),
            fin_point: scale(s, e),
        }
    } else {
        let tip = scale(fin_length, e);
        let r = sub(p, tip);
        let dist = norm(r);
        // At the exact tip centre the radial direction is undefined: push along the side normal.
        let normal = if dist > 0.0 {
            scale(1.0 / dist, r)
        } else {
            scale(sigma, nn)
        };
        ContactGeom {
            depth: h - dist,
            normal,
            fin_point: tip,
        }
    }
}

/// The geometry of every joint (film indexing) into `out`.
pub fn contact_geometries(
    f: &FilmLayout,
    kin: &Kinematics,
    theta: f64,
    fin_length: f64,
    h: f64,
    out: &mut [ContactGeom],
) {
    let e = unit(theta);
    for (j, g) in out.iter_mut().enumerate() {
        let sigma = if f.is_right(j) { -1.0 } else { 1.0 };
        *g = contact_geometry_along(kin.joint(f, j), sigma, e, fin_length, h);
    }
}

/// The penetration rate's part from the fin's motion, `n . (omega z x c)` [m/s per rad/s of
/// omega]: dD/dt = -n . v_joint + omega * fin_rate_factor.
pub fn fin_rate_factor(g: &ContactGeom) -> f64 {
    cross(g.fin_point, g.normal)
}

/// Normal force magnitude of the penalty law, `max(0, kp D + bp dD/dt)` where D > 0 [N].
pub fn normal_force(kp: f64, bp: f64, depth: f64, depth_rate: f64) -> f64 {
    if depth > 0.0 {
        (kp * depth + bp * depth_rate).max(0.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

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
    fn no_contact_behind_pivot_or_far_away() {
        let (l, h) = (0.08, 0.001);
        assert!(contact_geometry([0.0005, -0.001], -1.0, FRAC_PI_2, l, h).depth < 0.0);
        assert!(contact_geometry([0.006, 0.05], -1.0, FRAC_PI_2, l, h).depth < 0.0);
        assert!(contact_geometry([0.0, 0.0815], -1.0, FRAC_PI_2, l, h).depth < 0.0);
        assert!(contact_geometry([0.0, 0.0805], -1.0, FRAC_PI_2, l, h).depth > 0.0);
    }
}
