//! The outer water's reactive force: Lighthill's elongated-body theory on a rigid plate.
//!
//! The fin and the bag around it accelerate the water beside them (its added mass) and shed
//! that water's momentum at the tail. The outer water sees them as one rigid plate from the
//! pivot to the apex of the bag's rest shape, of length `r`, turning with the fin; its added
//! mass per unit length is `m = k_A pi rho_w d^2 / 4` (a flat plate of span d, times the
//! factor k_A). In the body's frame the water streams past at `(0, U)`. A point at distance a
//! along the plate (direction `e = (cos theta, sin theta)`, normal `n = (-sin theta, cos
//! theta)`) moves through the water with the tangential speed `u = -U sin theta` and the normal
//! speed `w(a) = a omega - U cos theta`.
//!
//! The force on the plate is, per unit length, `-d/dt(m w n) + d/da(m u w n)`, with a point
//! force `-1/2 m w_r^2 e` at the tail (the momentum the wake carries off) and `m u w(0) n` at
//! the pivot (where the body ahead, which does not move sideways, ends the plate). Integrated:
//! - the moment about the pivot `-I_A omega_dot + tau_R`, `I_A = m r^3 / 3`,
//!   `tau_R = -m U r^2 sin(theta) omega`: the fin carries `I_A` as an inertia and `tau_R` as a
//!   torque;
//! - the force `F_n n + F_e e` with `F_n = -m r^2 omega_dot / 2 - 2 m U r omega sin(theta) +
//!   m U^2 sin(theta) cos(theta)` and `F_e = m omega (omega r^2 / 2 - U r cos(theta)) - 1/2 m
//!   w_r^2`; the reactive thrust is its `-y` component.
//!
//! The power the fin gives the outer water, `-(moment) omega`, is at every instant
//! `dE_A/dt + U T_R + P_wake`: the rate of the water's kinetic energy
//! `E_A = 1/2 m integral of w^2 da`, the useful power of the reactive thrust and the wake's
//! energy flux `P_wake = 1/2 m U sin(theta) w_r^2`. A constant `r` is what makes this exact.
//! `dE_A/dt` is taken at the stream of the instant: a stream that changes also changes `E_A`,
//! by the work of the body's own acceleration on the water, which the plate does not see.

use super::bag::rest_polygon;
use super::film::CHAPTER_N;
use super::params::Params;
use super::vec2::{norm, V2};

/// The plate the outer water sees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plate {
    /// Added mass per unit length, `m = k_A pi rho_w d^2 / 4` [kg/m].
    pub mass: f64,
    /// Length from the pivot to the apex of the bag's rest shape, `r` [m].
    pub length: f64,
}

/// The outer water's state and its power terms at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OuterWater {
    /// Reactive force on the plate, `F_n n + F_e e` [N].
    pub force: V2,
    /// Kinetic energy of the outer water, `E_A` [J].
    pub energy: f64,
    /// `dE_A/dt` along the fin's motion at the stream of the instant [W].
    pub energy_rate: f64,
    /// Energy flux into the wake at the tail, `P_wake` (>= 0 while swimming forward) [W].
    pub wake: f64,
}

/// The fin's motion relative to the water: the fin angle, its rate and acceleration, the
/// swimming speed (or, in a tangent, their directional derivatives).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Motion {
    /// Fin angle theta [rad].
    pub theta: f64,
    /// Angular rate omega [rad/s].
    pub omega: f64,
    /// Angular acceleration omega_dot [rad/s^2].
    pub alpha: f64,
    /// Swimming speed U [m/s].
    pub swim_speed: f64,
}

/// The plate's length r: from the pivot to the apex of the bag's rest shape at refinement 1
/// (the same polygon at every refinement) [m]; 0 if the rest angles close no loop (the
/// simulator then refuses them).
pub fn plate_length(p: &Params) -> f64 {
    rest_polygon(p).map_or(0.0, |shape| norm(shape[CHAPTER_N]))
}

impl Plate {
    /// The plate of the parameters, of the `length` that [`plate_length`] gives them (taken,
    /// not computed again: it projects the rest shape), or None with `k_A = 0` (the chapter's
    /// model, no reactive force).
    pub fn new(p: &Params, length: f64) -> Option<Plate> {
        if p.added_mass_factor == 0.0 {
            return None;
        }
        let mass =
            p.added_mass_factor * std::f64::consts::PI * p.water_density * p.depth.powi(2) / 4.0;
        Some(Plate { mass, length })
    }

    /// The added moment of inertia about the pivot, `I_A = m r^3 / 3` [kg m^2].
    pub fn inertia(&self) -> f64 {
        self.mass * self.length.powi(3) / 3.0
    }

    /// The stream's moment on the fin, `tau_R = -m U r^2 sin(theta) omega` [N m].
    pub fn torque(&self, theta: f64, omega: f64, swim_speed: f64) -> f64 {
        -self.mass * swim_speed * self.length.powi(2) * theta.sin() * omega
    }

    /// The directional derivative of [`Plate::torque`] at `x` along `dx`.
    pub fn torque_tangent(&self, x: &Motion, dx: &Motion) -> f64 {
        let (s, c) = x.theta.sin_cos();
        let k = -self.mass * self.length.powi(2);
        k * (dx.swim_speed * s * x.omega
            + x.swim_speed * c * dx.theta * x.omega
            + x.swim_speed * s * dx.omega)
    }

    /// The force, energy and power terms at the motion `x` (its `alpha` that of the fin
    /// equation with this plate).
    pub fn outer_water(&self, x: &Motion) -> OuterWater {
        let (m, r) = (self.mass, self.length);
        let Motion {
            theta: _,
            omega: om,
            alpha: al,
            swim_speed: u,
        } = *x;
        let (s, c) = x.theta.sin_cos();
        let w_r = r * om - u * c;
        let f_n = -m * r * r * al / 2.0 - 2.0 * m * u * r * om * s + m * u * u * s * c;
        let f_e = m * om * (om * r * r / 2.0 - u * r * c) - 0.5 * m * w_r * w_r;
        OuterWater {
            force: [-f_n * s + f_e * c, f_n * c + f_e * s],
            energy: 0.5 * m * (om * om * r.powi(3) / 3.0 - u * c * om * r * r + u * u * c * c * r),
            energy_rate: m
                * (om * al * r.powi(3) / 3.0
                    - 0.5 * u * r * r * (c * al - s * om * om)
                    - u * u * r * c * s * om),
            wake: 0.5 * m * u * s * w_r * w_r,
        }
    }

    /// The directional derivative of [`Plate::outer_water`] at `x` along `dx`, term by term.
    pub fn outer_water_tangent(&self, x: &Motion, dx: &Motion) -> OuterWater {
        let (m, r) = (self.mass, self.length);
        let (om, al, u) = (x.omega, x.alpha, x.swim_speed);
        let (dth, dom, dal, du) = (dx.theta, dx.omega, dx.alpha, dx.swim_speed);
        let (s, c) = x.theta.sin_cos();
        let (ds, dc) = (c * dth, -s * dth);
        let w_r = r * om - u * c;
        let dw_r = r * dom - du * c - u * dc;
        let f_n = -m * r * r * al / 2.0 - 2.0 * m * u * r * om * s + m * u * u * s * c;
        let f_e = m * om * (om * r * r / 2.0 - u * r * c) - 0.5 * m * w_r * w_r;
        let df_n = -m * r * r * dal / 2.0 - 2.0 * m * r * (du * om * s + u * dom * s + u * om * ds)
            + m * (2.0 * u * du * s * c + u * u * (ds * c + s * dc));
        let df_e = m * dom * (om * r * r / 2.0 - u * r * c)
            + m * om * (dom * r * r / 2.0 - du * r * c - u * r * dc)
            - m * w_r * dw_r;
        let r3 = r.powi(3);
        OuterWater {
            force: [
                -df_n * s - f_n * ds + df_e * c + f_e * dc,
                df_n * c + f_n * dc + df_e * s + f_e * ds,
            ],
            energy: 0.5
                * m
                * (2.0 * om * dom * r3 / 3.0 - r * r * (du * c * om + u * dc * om + u * c * dom)
                    + r * (2.0 * u * du * c * c + 2.0 * u * u * c * dc)),
            energy_rate: m
                * ((dom * al + om * dal) * r3 / 3.0
                    - 0.5
                        * r
                        * r
                        * (du * (c * al - s * om * om)
                            + u * (dc * al + c * dal - ds * om * om - 2.0 * s * om * dom))
                    - r * (2.0 * u * du * c * s * om
                        + u * u * (dc * s * om + c * ds * om + c * s * dom))),
            wake: 0.5 * m * (du * s * w_r * w_r + u * ds * w_r * w_r + 2.0 * u * s * w_r * dw_r),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn plate() -> Plate {
        let p = Params {
            added_mass_factor: 1.0,
            ..Params::default()
        };
        Plate::new(&p, plate_length(&p)).unwrap()
    }

    #[test]
    fn the_plate_is_off_at_zero_and_scales_with_k_a() {
        assert_eq!(Plate::new(&Params::default(), 0.1), None);
        let one = plate();
        // m = pi rho_w d^2 / 4 at d = 0.1 m; r the apex of the chapter's bag, 98.98 mm up.
        assert!(
            (one.mass - PI * 1000.0 * 0.01 / 4.0).abs() < 1e-12,
            "{one:?}"
        );
        assert!((one.length - 0.09898).abs() < 5e-6, "{one:?}");
        let half = Plate::new(
            &Params {
                added_mass_factor: 0.5,
                ..Params::default()
            },
            one.length,
        )
        .unwrap();
        assert_eq!(half.length, one.length);
        assert_eq!(plate_length(&Params::default()), one.length);
        assert!((half.mass - 0.5 * one.mass).abs() < 1e-15);
        assert!((one.inertia() - one.mass * one.length.powi(3) / 3.0).abs() < 1e-18);
    }

    /// A prescribed motion `theta = pi/2 + phi0 sin(Om t)` at time t.
    fn pitching(phi0: f64, om: f64, t: f64, u: f64) -> Motion {
        let (s, c) = (om * t).sin_cos();
        Motion {
            theta: FRAC_PI_2 + phi0 * s,
            omega: phi0 * om * c,
            alpha: -phi0 * om * om * s,
            swim_speed: u,
        }
    }

    /// The power the fin gives the outer water, `-(-I_A omega_dot + tau_R) omega`.
    fn power_in(pl: &Plate, x: &Motion) -> f64 {
        -(-pl.inertia() * x.alpha + pl.torque(x.theta, x.omega, x.swim_speed)) * x.omega
    }

    #[test]
    fn the_power_identity_holds_pointwise_at_large_amplitude() {
        let pl = plate();
        for u in [-0.2, 0.0, 0.1, 0.3] {
            let mut worst: f64 = 0.0;
            for k in 0..400 {
                // 40 degrees at 2 Hz, over one period.
                let x = pitching(40f64.to_radians(), 4.0 * PI, k as f64 / 800.0, u);
                let o = pl.outer_water(&x);
                let thrust = -o.force[1];
                let residual = power_in(&pl, &x) - (o.energy_rate + u * thrust + o.wake);
                let scale = power_in(&pl, &x).abs() + o.energy_rate.abs() + (u * thrust).abs();
                worst = worst.max(residual.abs() / scale.max(1e-30));
            }
            assert!(worst < 1e-13, "U = {u}: relative residual {worst:e}");
        }
    }

    #[test]
    fn the_energy_rate_is_the_derivative_of_the_energy() {
        let pl = plate();
        let (phi0, om, u) = (30f64.to_radians(), 4.0 * PI, 0.2);
        let h = 1e-6;
        for k in 0..20 {
            let t = k as f64 / 40.0 + 0.003;
            let e = |t: f64| pl.outer_water(&pitching(phi0, om, t, u)).energy;
            let fd = (e(t + h) - e(t - h)) / (2.0 * h);
            let rate = pl.outer_water(&pitching(phi0, om, t, u)).energy_rate;
            assert!(
                (fd - rate).abs() < 1e-7 * (1.0 + rate.abs()),
                "t {t}: {fd} vs {rate}"
            );
            // The energy is the strip integral 1/2 m int w^2 da, >= 0.
            assert!(e(t) >= 0.0);
        }
    }

    #[test]
    fn the_wake_takes_energy_while_the_body_swims_forward() {
        let pl = plate();
        for k in 0..50 {
            let x = pitching(0.3, 4.0 * PI, k as f64 / 100.0, 0.2);
            assert!(pl.outer_water(&x).wake >= 0.0);
            let back = Motion {
                swim_speed: -0.2,
                ..x
            };
            assert!(pl.outer_water(&back).wake <= 0.0);
        }
    }

    /// Cycle mean of the reactive thrust over one period of small-amplitude pitching.
    fn mean_thrust(pl: &Plate, phi0: f64, om: f64, u: f64) -> f64 {
        let steps = 4000;
        let period = 2.0 * PI / om;
        (0..steps)
            .map(|k| {
                -pl.outer_water(&pitching(phi0, om, period * k as f64 / steps as f64, u))
                    .force[1]
            })
            .sum::<f64>()
            / steps as f64
    }

    #[test]
    fn small_amplitude_thrust_tends_to_lighthills_mean() {
        let pl = plate();
        let (m, r) = (pl.mass, pl.length);
        for u in [-0.1, 0.0, 0.1, 0.25] {
            for om in [2.0 * PI, 4.0 * PI] {
                let mut last = f64::INFINITY;
                for phi0 in [4f64, 2.0, 1.0] {
                    let phi0 = phi0.to_radians();
                    let lighthill = 0.25 * m * phi0 * phi0 * (r * r * om * om - u * u);
                    let got = mean_thrust(&pl, phi0, om, u);
                    let rel = (got - lighthill).abs() / lighthill.abs();
                    // The error is of order phi0^2: a quarter at each halving (measured 6e-4,
                    // 1.5e-4 and 3.8e-5 at 2 Hz).
                    assert!(
                        rel < 1e-3 && rel * 3.5 < last,
                        "U {u} Om {om} phi0 {phi0}: {rel:e}"
                    );
                    last = rel;
                }
                assert!(last < 5e-5, "U {u} Om {om}: {last:e}");
            }
        }
    }

    #[test]
    fn tangents_are_the_derivatives() {
        let pl = plate();
        let x = Motion {
            theta: 1.9,
            omega: -1.3,
            alpha: 40.0,
            swim_speed: 0.17,
        };
        let dirs = [
            Motion {
                theta: 1.0,
                ..Motion::default()
            },
            Motion {
                omega: 1.0,
                ..Motion::default()
            },
            Motion {
                alpha: 1.0,
                ..Motion::default()
            },
            Motion {
                swim_speed: 1.0,
                ..Motion::default()
            },
            Motion {
                theta: 0.3,
                omega: -0.7,
                alpha: 2.0,
                swim_speed: 0.4,
            },
        ];
        let at = |h: f64, d: &Motion| Motion {
            theta: x.theta + h * d.theta,
            omega: x.omega + h * d.omega,
            alpha: x.alpha + h * d.alpha,
            swim_speed: x.swim_speed + h * d.swim_speed,
        };
        let h = 1e-6;
        let close = |fd: f64, exact: f64, what: &str| {
            assert!(
                (fd - exact).abs() < 1e-7 * (1.0 + exact.abs()),
                "{what}: {fd} vs {exact}"
            );
        };
        for d in &dirs {
            let (p, q) = (pl.outer_water(&at(h, d)), pl.outer_water(&at(-h, d)));
            let t = pl.outer_water_tangent(&x, d);
            let fd = |a: f64, b: f64| (a - b) / (2.0 * h);
            close(fd(p.force[0], q.force[0]), t.force[0], "F_x");
            close(fd(p.force[1], q.force[1]), t.force[1], "F_y");
            close(fd(p.energy, q.energy), t.energy, "E_A");
            close(fd(p.energy_rate, q.energy_rate), t.energy_rate, "dE_A/dt");
            close(fd(p.wake, q.wake), t.wake, "P_wake");
            let (a, b) = (at(h, d), at(-h, d));
            close(
                fd(
                    pl.torque(a.theta, a.omega, a.swim_speed),
                    pl.torque(b.theta, b.omega, b.swim_speed),
                ),
                pl.torque_tangent(&x, d),
                "tau_R",
            );
        }
    }
}
