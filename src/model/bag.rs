//! The bag's rest shape and the longest fin that fits inside it.
//!
//! Contact acts at the film's joints only ([`super::contact`]), so a fin reaching past the film
//! would pass between two joints and meet nothing: its outer part would be a fin in open water
//! that the model does not see (a fin of 0.2 m and one of 1 m gave the same figures). The fin
//! therefore has to start inside the bag. The bag is the film's rest shape (the rest angles
//! projected onto the closed loop, as the initial state is made): a polygon of the chapter's 40
//! links from R1 over the apex to L1. The refined films split the same links, so it is the same
//! polygon at every refinement. [`fin_reach`] is the largest `fin_length` whose tip, at
//! `fin_length + fin_half_thickness` from the pivot along the fin at its start angle, is still
//! inside it. A fin that touches the film there is in contact, which the model handles; at its
//! start angle the fin may also press the film's sides (the chapter's film hugs the fin's tip).

use super::film::{film_kinematics, project_closure, FilmLayout, Kinematics};
use super::params::{param_info, Params};
use super::state::PROJECTION_TOL;
use super::vec2::{cross, sub, unit, V2};
use crate::integrate::simulator::CLOSURE_LIMIT;

/// The parameters the rest shape and the fin's start are made of (besides `fin_length`).
const SHAPE: [&str; 9] = [
    "fin_half_thickness",
    "base_half_width",
    "link_length",
    "rest_r1",
    "rest_r17",
    "rest_r21",
    "rest_l1",
    "rest_l17",
    "theta_start",
];

/// The film's rest shape at refinement 1: R1, R2, ..., the apex R21, then L20, ..., L1 [m];
/// None if the rest angles give no closed loop (the simulator then refuses them, past its
/// [`CLOSURE_LIMIT`]).
pub fn rest_polygon(p: &Params) -> Option<Vec<V2>> {
    let film = FilmLayout::new(p, 1);
    let mut q = film.rest.clone();
    let residual = project_closure(&film, &mut q, PROJECTION_TOL);
    if residual.is_nan() || residual > CLOSURE_LIMIT {
        return None;
    }
    let mut kin = Kinematics::new(&film);
    film_kinematics(&film, &q, &mut kin);
    let n = film.n;
    let mut points: Vec<V2> = kin.right[..=n].to_vec();
    points.extend(kin.left[..n].iter().rev());
    Some(points)
}

/// The largest `fin_length` at which the fin's tip, at its start angle `theta_start`, is inside
/// the bag's rest shape: the distance from the pivot to the film along the fin, less the tip
/// cap's radius `fin_half_thickness` [m].
///
/// `+inf` when a parameter the shape is made of is itself out of its range or the rest angles
/// close no loop (that parameter's own check, or the simulator's closure check, then says so:
/// a bad `link_length` is not reported as a fin too long), or when the fin's line meets no
/// link (it cannot, from the base line between the base joints).
pub fn fin_reach(p: &Params) -> f64 {
    let shape_is_valid = SHAPE.iter().all(|name| {
        let info = param_info(name).expect("a parameter of the table");
        (info.range)(p).contains((info.get)(p))
    });
    if !shape_is_valid {
        return f64::INFINITY;
    }
    let Some(polygon) = rest_polygon(p) else {
        return f64::INFINITY;
    };
    let e = unit(p.theta_start);
    let film = polygon
        .windows(2)
        .filter_map(|link| ray_hit(e, link[0], link[1]))
        .fold(f64::INFINITY, f64::min);
    (film - p.fin_half_thickness).max(0.0)
}

/// Where the ray from the origin along the unit vector `e` meets the segment from `a` to `b`:
/// its distance from the origin, if it does (a segment along the ray: None).
fn ray_hit(e: V2, a: V2, b: V2) -> Option<f64> {
    let d = sub(b, a);
    let det = cross(e, d);
    if det == 0.0 {
        return None;
    }
    // t e = a + s d: cross with d, then with e.
    let t = cross(a, d) / det;
    let s = cross(a, e) / det;
    (t >= 0.0 && (0.0..=1.0).contains(&s)).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::vec2::norm;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn ray_hits() {
        let up = [0.0, 1.0];
        assert_eq!(ray_hit(up, [-1.0, 2.0], [1.0, 2.0]), Some(2.0));
        assert_eq!(ray_hit(up, [0.0, 3.0], [1.0, 3.0]), Some(3.0), "at an end");
        assert_eq!(ray_hit(up, [0.5, 3.0], [1.0, 3.0]), None, "beside");
        assert_eq!(ray_hit(up, [-1.0, -2.0], [1.0, -2.0]), None, "behind");
        assert_eq!(ray_hit(up, [0.0, 1.0], [0.0, 2.0]), None, "along");
        let t = ray_hit([0.6, 0.8], [0.0, 5.0], [5.0, 0.0]).unwrap();
        assert!((t - 5.0 / 1.4).abs() < 1e-15, "{t}");
    }

    #[test]
    fn the_rest_polygon_is_the_closed_chapter_film() {
        let p = Params::default();
        let poly = rest_polygon(&p).unwrap();
        assert_eq!(poly.len(), 41);
        assert_eq!(poly[0], [p.base_half_width, 0.0]);
        assert_eq!(poly[40], [-p.base_half_width, 0.0]);
        for link in poly.windows(2) {
            let l = norm(sub(link[1], link[0]));
            assert!((l - p.link_length).abs() < 1e-9, "link of {l} m");
        }
        // The apex R21 on the axis, 99 mm up (the chapter's bag).
        assert!(poly[20][0].abs() < 1e-6 && (poly[20][1] - 0.099).abs() < 5e-4);
    }

    #[test]
    fn the_chapter_fin_fits_and_reaches_to_the_apex() {
        let p = Params::default();
        let reach = fin_reach(&p);
        let apex = rest_polygon(&p).unwrap()[20];
        // The apex sits 2e-9 m off the axis (the projection's correction), beside links as
        // steep as 72 degrees: the fin's line meets one of them some 6e-9 m under the apex.
        assert!(apex[0].abs() < 1e-8, "{apex:?}");
        assert!(
            (reach - (apex[1] - p.fin_half_thickness)).abs() < 1e-8,
            "{reach} {apex:?}"
        );
        assert!(p.fin_length < reach);
        // A thicker fin reaches less far. One along the base line reaches R1.
        let thick = Params {
            fin_half_thickness: 0.002,
            ..p.clone()
        };
        assert_eq!(fin_reach(&thick), reach - 0.001);
        let flat = Params {
            theta_start: 0.0,
            ..p.clone()
        };
        let to_r1 = p.base_half_width - p.fin_half_thickness;
        assert!(
            (fin_reach(&flat) - to_r1).abs() < 1e-15,
            "{}",
            fin_reach(&flat)
        );
        // Tilted, the fin meets the bag's side before its apex height; mirrored, as far.
        let tilted = |theta| {
            fin_reach(&Params {
                theta_start: theta,
                ..p.clone()
            })
        };
        let (left, right) = (tilted(FRAC_PI_2 + 0.3), tilted(FRAC_PI_2 - 0.3));
        assert!(left < reach && right < reach, "{left} {right}");
        assert!((left - right).abs() < 1e-3 * reach, "{left} {right}");
    }

    #[test]
    fn a_shape_out_of_range_sets_no_reach() {
        let p = Params::default();
        for bad in [
            Params {
                link_length: -1.0,
                ..p.clone()
            },
            Params {
                rest_r21: 4.0,
                ..p.clone()
            },
            Params {
                theta_start: -0.1,
                ..p.clone()
            },
            Params {
                fin_half_thickness: 0.02,
                ..p.clone()
            },
            Params {
                rest_r1: 1.85 * p.rest_r1,
                ..p.clone()
            },
        ] {
            assert_eq!(fin_reach(&bad), f64::INFINITY);
        }
    }
}
