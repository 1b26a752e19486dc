//! Hydrodynamic drag on the film links only (Eqs. 12-14): one-sided, outward motion only.
//!
//! Each physical link (right links 1..n+1, left links 1..n-1; left link n is right link n+1)
//! takes `f = -c v_perp |v_perp| n_out` at its midpoint when `v_perp = (v - w) . n_out > 0`,
//! and no force when it moves inward relative to the water (the enclosed fluid moves with
//! it), `c = 1/2 C_d rho_w d l`. `w = (0, U)` is the water streaming past a body that swims
//! toward -y at speed U (zero for a body held in still water).

use super::film::{FilmLayout, Kinematics};
use super::vec2::{add, scale, sub, V2};

/// One physical link as drag sees it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DragLink {
    /// Midpoint [m].
    pub mid: V2,
    /// Outward unit normal of the loop at this link.
    pub n_out: V2,
    /// First joint (film indexing) whose rate moves this link.
    pub first_joint: usize,
    /// Last joint (film indexing) whose rate moves this link (inclusive).
    pub last_joint: usize,
}

/// Midpoints, outward normals and joint ranges of the 2n physical links, into `out`.
///
/// The loop runs counter-clockwise (up the right chain, down the left), so the outward
/// normal is the traversal tangent turned clockwise.
pub fn drag_links(f: &FilmLayout, kin: &Kinematics, out: &mut [DragLink]) {
    let n = f.n;
    let inv_l = 1.0 / f.l;
    // Unit tangent of a link from its end points (the kinematics' own sin/cos).
    let tangent = |a: V2, b: V2| scale(inv_l, sub(b, a));
    let (right, left) = out[..2 * n].split_at_mut(n + 1);
    for (k, (link, ends)) in right
        .iter_mut()
        .zip(kin.right[..n + 2].windows(2))
        .enumerate()
    {
        let t = tangent(ends[0], ends[1]);
        *link = DragLink {
            mid: scale(0.5, add(ends[0], ends[1])),
            n_out: [t[1], -t[0]],
            first_joint: 0,
            last_joint: k,
        };
    }
    for (k, (link, ends)) in left.iter_mut().zip(kin.left[..n].windows(2)).enumerate() {
        // Traversed downward: the traversal tangent is -t, turned clockwise is (-t_y, t_x).
        let t = tangent(ends[0], ends[1]);
        *link = DragLink {
            mid: scale(0.5, add(ends[0], ends[1])),
            n_out: [-t[1], t[0]],
            first_joint: n + 1,
            last_joint: n + 1 + k,
        };
    }
}

/// The constant part of a link's normal speed relative to the water, `-w . n_out` with the
/// stream `w = (0, U)` past a body swimming toward -y at `swim_speed` U [m/s].
///
/// Written `0 - U n_y` so that it is +0 at U = 0 whatever the sign of n_y, the offset the
/// drag rows had before the stream was modelled: at U = 0 every row value keeps every bit
/// (`-U n_y` alone would be -0 for n_y > 0, and -0 + -0 keeps the sign that -0 + 0 drops).
pub fn stream_offset(swim_speed: f64, n_out: V2) -> f64 {
    0.0 - swim_speed * n_out[1]
}

/// Drag force magnitude along -n_out for an outward normal speed `v_perp` [N]: zero for
/// inward motion (and for a NaN speed, as `max` takes the number).
///
/// Without a branch: the rate solver takes it for every link in every pass.
#[inline]
pub fn drag_force(c: f64, v_perp: f64) -> f64 {
    let v = v_perp.max(0.0);
    c * v * v
}

/// `d drag_force / d v_perp` [N s/m]: continuous, zero for inward motion.
#[inline]
pub fn drag_slope(c: f64, v_perp: f64) -> f64 {
    2.0 * c * v_perp.max(0.0)
}

/// The rate potential `c/3 max(0, v_perp)^3`, whose derivative is [`drag_force`] [W]: the
/// drag's term of the convex function the film rates minimise.
pub fn drag_potential(c: f64, v_perp: f64) -> f64 {
    drag_force(c, v_perp) * v_perp / 3.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::film::film_kinematics;
    use crate::model::{Model, Params, State};

    #[test]
    fn each_link_is_moved_by_its_chain_from_the_base() {
        let m = Model::new(Params::default(), 1).unwrap();
        let f = &m.film;
        let y = State::initial(&m).y;
        let mut kin = Kinematics::new(f);
        film_kinematics(f, &y[2..], &mut kin);
        let mut links = vec![DragLink::default(); f.links()];
        drag_links(f, &kin, &mut links);
        for (k, link) in links.iter().enumerate() {
            let first = if k <= f.n { 0 } else { f.n + 1 };
            assert_eq!((link.first_joint, link.last_joint), (first, k), "link {k}");
            // The outward normal is a unit vector across the link.
            let len = link.n_out[0].hypot(link.n_out[1]);
            assert!((len - 1.0).abs() < 1e-12, "link {k}: |n_out| = {len}");
        }
        // Low on the loop the right chain's links face +x, the left chain's -x.
        assert!(links[1].n_out[0] > 0.9 && links[f.n + 2].n_out[0] < -0.9);
    }

    /// Shoelace area and centroid of the polygon R1..R(n+1), Ln..L1 (closed by the base from
    /// L1 to R1).
    fn polygon(kin: &Kinematics, n: usize) -> (f64, V2) {
        let mut p: Vec<V2> = kin.right[..=n].to_vec();
        p.extend(kin.left[..n].iter().rev());
        let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for i in 0..p.len() {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            let cross = a[0] * b[1] - b[0] * a[1];
            a2 += cross;
            cx += (a[0] + b[0]) * cross;
            cy += (a[1] + b[1]) * cross;
        }
        (a2 / 2.0, [cx / (3.0 * a2), cy / (3.0 * a2)])
    }

    /// The film's links and the base bound the enclosed fluid, so the divergence theorem pins
    /// the links' outward normals, lengths and midpoints: with the sums over the film's links
    /// (the base adds (0, -2a) to the first and nothing to the others, since x.n = 0 on it),
    /// sum l n_out = (0, 2a), sum l (mid.n_out) = 2 A and sum l (mid.n_out) mid = 3 A c,
    /// A the enclosed area and c its centroid (x.n is constant along a straight link, so its
    /// midpoint carries the link's first moment exactly).
    #[test]
    fn outward_normals_and_midpoints_bound_the_enclosed_fluid() {
        let m = Model::new(Params::default(), 1).unwrap();
        let f = &m.film;
        let mut sim = crate::integrate::Simulator::new(Params::default(), 1).unwrap();
        let mut shapes = vec![State::initial(&m).y];
        // And a swung fin's film (0.25 s under a held torque).
        sim.set_input(0.03);
        sim.advance(0.25).unwrap();
        shapes.push(sim.state().to_vec());
        for y in shapes {
            let mut kin = Kinematics::new(f);
            film_kinematics(f, &y[2..], &mut kin);
            let mut links = vec![DragLink::default(); f.links()];
            drag_links(f, &kin, &mut links);
            let (area, centroid) = polygon(&kin, f.n);
            assert!(area > 1e-3, "{area}");
            let (mut normal, mut flux, mut moment) = ([0.0; 2], 0.0, [0.0; 2]);
            for link in &links {
                let xn = link.mid[0] * link.n_out[0] + link.mid[1] * link.n_out[1];
                for i in 0..2 {
                    normal[i] += f.l * link.n_out[i];
                    moment[i] += f.l * xn * link.mid[i];
                }
                flux += f.l * xn;
            }
            let a = m.params.base_half_width;
            assert!(
                normal[0].abs() < 1e-9 && (normal[1] - 2.0 * a).abs() < 1e-9,
                "{normal:?}"
            );
            assert!((flux / (2.0 * area) - 1.0).abs() < 1e-7, "{flux} vs {area}");
            for i in 0..2 {
                let want = 3.0 * area * centroid[i];
                assert!(
                    (moment[i] - want).abs() < 1e-7 * area * 0.1,
                    "{i}: {moment:?}"
                );
            }
        }
    }

    #[test]
    fn drag_resists_outward_motion_only() {
        let c = 0.325;
        assert_eq!(drag_force(c, 2.0), c * 4.0);
        assert_eq!(drag_force(c, -2.0), 0.0);
        assert_eq!(drag_slope(c, 2.0), 4.0 * c);
        assert_eq!(drag_slope(c, -2.0), 0.0);
        assert!((drag_potential(c, 2.0) - c * 8.0 / 3.0).abs() < 1e-15);
        assert_eq!(drag_potential(c, -2.0), 0.0);
    }
}
