//! `derivatives(model, y, inputs, ws, dy)`: the stages in order, and the energy account.
//!
//! 1. film kinematics and closure (film.rs)   2. contact geometry (contact.rs)
//! 3. drag links (drag.rs)                    4. the consistent rate solve (rates.rs)
//! 5. joint velocities and per-stage results  6. fluid inertia (fluid.rs)
//! 7. the fin equation (fin.rs), with the outer water's reactive force (reactive.rs, k_A > 0)
//! 8. power flows
//!
//! Each stage's results stay in the [`Workspace`] so that they can be read as outputs.

use super::contact::{contact_geometries, fin_rate_factor, ContactGeom, Penalty};
use super::drag::{drag_force, drag_links, stream_offset, DragLink};
use super::film::{
    closure_jacobian, closure_norm, closure_residual, film_kinematics, FilmLayout, Kinematics,
};
use super::fin::{applied_torque, fin_acceleration, OuterTerms};
use super::fluid::fluid_inertia;
use super::params::Params;
use super::rates::{all_finite, RateError, RateSolver, Row, RowKind};
use super::reactive::{plate_length, Motion, OuterWater, Plate};
use super::state::State;
use super::vec2::{add, cross, norm, rot90, scale, sub, V2};
use std::fmt;

/// Parameters and the film layout derived from them: everything fixed during an evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The constants.
    pub params: Params,
    /// The film's discretisation and per-joint constants.
    pub film: FilmLayout,
    /// The plate the outer water's reactive force acts on; None at `k_A = 0`.
    pub plate: Option<Plate>,
    /// The plate's length r, whether or not the reactive force is on: its end is the tail
    /// whose excursion sets a swimming run's Strouhal number [m].
    pub plate_length: f64,
}

impl Model {
    /// Builds the model for refinement `refine` after validating the parameters.
    pub fn new(params: Params, refine: usize) -> Result<Self, super::params::ParamError> {
        params.validate()?;
        let film = FilmLayout::new(&params, refine);
        let plate_length = plate_length(&params);
        let plate = Plate::new(&params, plate_length);
        Ok(Model {
            params,
            film,
            plate,
            plate_length,
        })
    }

    /// Replaces the parameters, keeping the refinement (call after changing a tunable one).
    pub fn set_params(&mut self, params: Params) -> Result<(), super::params::ParamError> {
        params.validate()?;
        self.film = FilmLayout::new(&params, self.film.refine);
        self.plate_length = plate_length(&params);
        self.plate = Plate::new(&params, self.plate_length);
        self.params = params;
        Ok(())
    }

    /// Length of the state vector: theta, omega and the 2n+1 film joint angles.
    pub fn state_len(&self) -> usize {
        2 + self.film.joints()
    }
}

/// The inputs of an evaluation: the actuator torque and the body's swimming speed.
///
/// A bare torque converts into inputs at swim speed 0 (`Inputs::from(tau)`), so the model in
/// still water is called as before with the torque alone.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Inputs {
    /// Actuator torque tau_A asked for (clamped to +-tau_max in the plant) [N m].
    pub tau: f64,
    /// Swimming speed U of the body toward -y [m/s]: in the body's frame the water streams
    /// past at (0, U). Negative for a body backing up.
    pub swim_speed: f64,
}

impl Inputs {
    /// The torque `tau` at swimming speed `swim_speed`.
    pub fn new(tau: f64, swim_speed: f64) -> Self {
        Inputs { tau, swim_speed }
    }
}

impl From<f64> for Inputs {
    /// The torque alone: the body held in still water (swim speed 0).
    fn from(tau: f64) -> Self {
        Inputs {
            tau,
            swim_speed: 0.0,
        }
    }
}

/// Power flows at one instant [W]. With `stored_rate` the rate of change of fin kinetic +
/// film elastic + contact elastic energy (+ the outer water's kinetic energy E_A), they
/// balance exactly (up to the rate solve's tolerance): `actuator + inertia_change + closure =
/// stored_rate + joint_damping + contact_damping + drag + thrust + wake`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Powers {
    /// Actuator power tau_applied * omega.
    pub actuator: f64,
    /// Dissipated by joint damping, b |u|^2 (>= 0).
    pub joint_damping: f64,
    /// Dissipated by contact damping, sum (F - K_p D) dD/dt over touching joints (>= 0): the
    /// damper's B_p (dD/dt)^2, or the spring energy lost where the force law clips at zero.
    pub contact_damping: f64,
    /// Dissipated by drag, sum c max(0, v_perp)^3 (>= 0), with v_perp the outward normal
    /// speed of a link relative to the water.
    pub drag: f64,
    /// 1/2 dI_F/dt omega^2: the kinetic energy change the chapter's fin equation leaves
    /// unbalanced by neglecting dI_F/dt (the fin equation is the chapter's; this term is
    /// carried so that the account closes).
    pub inertia_change: f64,
    /// Work rate of the Baumgarte closure correction, lambda . (-beta g) (vanishes with g).
    pub closure: f64,
    /// d/dt of stored energy (fin kinetic + film elastic + contact elastic, + the outer
    /// water's kinetic energy E_A with the reactive force, its rate at the stream of the
    /// instant).
    pub stored_rate: f64,
    /// Useful power delivered to the swimming body, U * thrust (zero at U = 0): the rest of
    /// the film's power into the water once the drag's dissipation is taken out, and the
    /// reactive thrust's share of the fin's power into the outer water.
    pub thrust: f64,
    /// Energy flux into the wake, P_wake = 1/2 m U sin(theta) w_r^2 (0 without the reactive
    /// force, k_A = 0).
    pub wake: f64,
}

impl Powers {
    /// Names of the terms, in the order of [`Powers::terms`].
    pub const NAMES: [&'static str; 9] = [
        "actuator",
        "joint_damping",
        "contact_damping",
        "drag",
        "inertia_change",
        "closure",
        "stored_rate",
        "thrust",
        "wake",
    ];

    /// The terms in a fixed order (see [`Powers::NAMES`]) [W].
    pub fn terms(&self) -> [f64; 9] {
        [
            self.actuator,
            self.joint_damping,
            self.contact_damping,
            self.drag,
            self.inertia_change,
            self.closure,
            self.stored_rate,
            self.thrust,
            self.wake,
        ]
    }
}

/// Results of the fin stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FinResult {
    /// Actuator torque applied (input clamped to +-tau_max) [N m].
    pub tau_applied: f64,
    /// Contact torque on the fin about the pivot [N m].
    pub tau_p: f64,
    /// Total contact force on the fin [N].
    pub contact_force: V2,
    /// Fluid inertia I_F [kg m^2].
    pub inertia_fluid: f64,
    /// dI_F/dt [kg m^2/s].
    pub inertia_fluid_rate: f64,
    /// The outer water's added inertia I_A (0 at k_A = 0) [kg m^2].
    pub inertia_outer: f64,
    /// The stream's reactive torque tau_R (0 at k_A = 0) [N m].
    pub tau_reactive: f64,
    /// x of the plate's tail, `r cos(theta)` (at any k_A) [m].
    pub tail_x: f64,
    /// Angular acceleration [rad/s^2].
    pub alpha: f64,
}

/// Forces on the robot's body (the float the fin and the film are mounted on) [N].
///
/// The film is massless, so each chain's base carries everything applied to the chain: its
/// contact and drag forces and the closure reaction at the cut. The fin has no translational
/// inertia in the model, so its pivot carries the contact force on the fin. Together they sum
/// to `hydro`, the water's force on the film: everything else is internal. The outer water's
/// reactive force `reactive` (k_A > 0) acts on the plate of fin and bag together; where on the
/// body it is carried is not modelled, so it is a load of its own.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Loads {
    /// Hydrodynamic force of the water on the film, summed over the links.
    pub hydro: V2,
    /// Force of the fin on the body at the pivot.
    pub pivot: V2,
    /// Force of the film on the body at the right base joint R1.
    pub base_right: V2,
    /// Force of the film on the body at the left base joint L1.
    pub base_left: V2,
    /// Reactive force of the outer water on the plate (zero at k_A = 0).
    pub reactive: V2,
}

impl Loads {
    /// Thrust on the body along its swimming direction -y, `-hydro_y - reactive_y` [N].
    pub fn thrust(&self) -> f64 {
        // `- reactive_y` rather than `-(hydro_y + reactive_y)`: a zero reactive part keeps
        // every bit of the drag's thrust, -0.0 included.
        self.thrust_drag() - self.reactive[1]
    }

    /// The drag's part of the thrust, `-hydro_y` [N].
    pub fn thrust_drag(&self) -> f64 {
        -self.hydro[1]
    }

    /// The reactive part of the thrust, `-reactive_y` [N].
    pub fn thrust_reactive(&self) -> f64 {
        -self.reactive[1]
    }
}

/// Scratch and per-stage results; reusable, sized once for a layout.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Stage 1: joint positions and link angles.
    pub kin: Kinematics,
    /// Stage 1: closure residual g.
    pub closure: [f64; 3],
    /// Stage 1: |g| as a length [m].
    pub closure_norm: f64,
    /// Stage 2: contact geometry of every joint.
    pub contacts: Vec<ContactGeom>,
    /// Stage 4: the joints that touch, in its first `touching_len` entries (see
    /// [`Workspace::touching`]); a slot for every joint, so that neither an evaluation nor a
    /// clone of the workspace ever has to grow it.
    touching: Vec<usize>,
    /// Stage 4: how many joints touch.
    touching_len: usize,
    /// Stage 3: the physical links.
    pub links: Vec<DragLink>,
    /// Stage 4: the rate solver (holds the warm start).
    pub solver: RateSolver,
    /// Stage 5: velocity of every joint [m/s].
    pub vel: Vec<V2>,
    /// Stage 5: the penalty law's normal force `fn` at every joint (the joint takes
    /// `fn n`, with the contact normal n of [`ContactGeom`]) [N].
    pub contact_fn: Vec<f64>,
    /// Stage 5: magnitude of the contact force on every joint, `fn |n|` [N].
    pub contact_force: Vec<f64>,
    /// Stage 5: penetration rate at every joint (0 where D <= 0) [m/s].
    pub depth_rate: Vec<f64>,
    /// Stage 5: outward normal speed of every link relative to the water, `(v_mid - w) .
    /// n_out` with the stream `w = (0, U)` [m/s].
    pub link_speed: Vec<f64>,
    /// Stage 5: drag force magnitude on every link [N].
    pub drag_force: Vec<f64>,
    /// Stage 6-7: fin results.
    pub fin: FinResult,
    /// Stage 7: the outer water (zero at k_A = 0).
    pub outer: OuterWater,
    /// Stage 7: forces on the body.
    pub loads: Loads,
    /// Stage 8: power flows.
    pub powers: Powers,
}

impl Workspace {
    /// Sized for a model.
    pub fn new(model: &Model) -> Self {
        let f = &model.film;
        let nj = f.joints();
        Workspace {
            kin: Kinematics::new(f),
            closure: [0.0; 3],
            closure_norm: 0.0,
            contacts: vec![ContactGeom::default(); nj],
            touching: vec![0; nj],
            touching_len: 0,
            links: vec![DragLink::default(); f.links()],
            solver: RateSolver::new(nj, f.n + 1, f.links() + nj),
            vel: vec![[0.0; 2]; nj],
            contact_fn: vec![0.0; nj],
            contact_force: vec![0.0; nj],
            depth_rate: vec![0.0; nj],
            link_speed: vec![0.0; f.links()],
            drag_force: vec![0.0; f.links()],
            fin: FinResult::default(),
            outer: OuterWater::default(),
            loads: Loads::default(),
            powers: Powers::default(),
        }
    }

    /// The film joint rates of the last evaluation [rad/s].
    pub fn film_rates(&self) -> &[f64] {
        self.solver.u.as_slice()
    }

    /// The joints that touched at the last evaluation (`D > 0`), in joint order: the joints
    /// of the contact rows, row `links + i` being joint `touching()[i]`. Collected in the one
    /// scan of `contacts` before the rows are pushed, so that the later stages visit only
    /// these (a few of the joints at most) rather than test every joint's depth again.
    pub fn touching(&self) -> &[usize] {
        &self.touching[..self.touching_len]
    }
}

/// Why an evaluation failed.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The state has a non-finite entry.
    NonFiniteState {
        /// Index into the state vector (0 theta, 1 omega, 2.. film joints).
        index: usize,
    },
    /// The input torque is not finite.
    NonFiniteInput,
    /// The input swimming speed is not finite.
    NonFiniteSwimSpeed,
    /// The film rate solve failed.
    Rates(RateError),
    /// A film joint is bent to +-180 degrees from rest (its spring torque is infinite).
    Folded {
        /// Film joint index.
        joint: usize,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::NonFiniteState { index } => write!(f, "state entry {index} is not finite"),
            ModelError::NonFiniteInput => write!(f, "input torque tau_A is not finite"),
            ModelError::NonFiniteSwimSpeed => write!(f, "input swim speed U is not finite"),
            ModelError::Rates(e) => write!(f, "{e}"),
            ModelError::Folded { joint } => {
                write!(f, "film joint {joint} is folded to 180 degrees from rest")
            }
        }
    }
}

impl std::error::Error for ModelError {}

/// Features `psi` of the row `sign * n . v(p)` for a point p moved by a chain's joints:
/// entry j is `phi_j . psi = sign * (p - P_j) x n` with `phi_j = (1, P_jx, P_jy)`.
fn row_features(p: V2, normal: V2, sign: f64) -> [f64; 3] {
    [sign * cross(p, normal), -sign * normal[1], sign * normal[0]]
}

/// `max_j |q_j - rest_j|` (0 for empty slices), branch-free and in two lanes; for finite entries (the state is checked first), the largest bend from rest.
fn max_bend(q: &[f64], rest: &[f64]) -> f64 {
    // `if a > m` rather than `f64::max`: one max instruction (a NaN would be skipped, but
    // finite entries have none).
    let max = |m: f64, a: f64| if a > m { a } else { m };
    let len = q.len().min(rest.len());
    let (q, rest) = (&q[..len], &rest[..len]);
    let mut m = [0.0f64; 2];
    let (qs, rs) = (q.chunks_exact(2), rest.chunks_exact(2));
    let (q_tail, r_tail) = (qs.remainder(), rs.remainder());
    for (qp, rp) in qs.zip(rs) {
        m[0] = max(m[0], (qp[0] - rp[0]).abs());
        m[1] = max(m[1], (qp[1] - rp[1]).abs());
    }
    let tail = q_tail
        .iter()
        .zip(r_tail)
        .fold(0.0, |m, (qj, rj)| max(m, (qj - rj).abs()));
    max(max(m[0], m[1]), tail)
}

/// The joints whose contact row is pushed, in joint order, into the start of `touching`
/// (room for every joint); returns how many. Those not out of contact, `D <= 0`: a NaN
/// depth, too, reaches the solver, which reports it.
///
/// A search for the next one at a time: the search's loop carries only its pointer, where a
/// loop over every joint with its index would carry both.
fn collect_touching(contacts: &[ContactGeom], touching: &mut [usize]) -> usize {
    let (mut len, mut start) = (0, 0);
    while let Some(k) = contacts[start..]
        .iter()
        .position(|c| c.depth > 0.0 || c.depth.is_nan())
    {
        touching[len] = start + k;
        len += 1;
        start += k + 1;
    }
    len
}

/// Velocities of the points of one chain from its joint rates, by prefix sums:
/// `v_k = z x (U_k p_k - W_k)`, `U_k = sum_{j<k} u_j`, `W_k = sum_{j<k} u_j p_j`.
fn chain_velocities(pts: &[V2], u: &[f64], out: &mut [V2]) {
    let (mut su, mut sw) = (0.0, [0.0, 0.0]);
    for ((v, &p), &uk) in out.iter_mut().zip(pts).zip(u) {
        *v = rot90(sub(scale(su, p), sw));
        su += uk;
        sw = [sw[0] + uk * p[0], sw[1] + uk * p[1]];
    }
}

/// Evaluates the state derivative `dy` at state `y` with the `inputs`: an [`Inputs`], or a
/// bare torque tau_A (swim speed 0).
///
/// Stage results are left in `ws`; the previous film rates in `ws` are the warm start.
pub fn derivatives(
    model: &Model,
    y: &[f64],
    inputs: impl Into<Inputs>,
    ws: &mut Workspace,
    dy: &mut [f64],
) -> Result<(), ModelError> {
    evaluate(model, y, inputs.into(), ws, dy)
}

fn evaluate(
    model: &Model,
    y: &[f64],
    inputs: Inputs,
    ws: &mut Workspace,
    dy: &mut [f64],
) -> Result<(), ModelError> {
    let p = &model.params;
    let f = &model.film;
    let n = f.n;
    let Inputs {
        tau: tau_in,
        swim_speed,
    } = inputs;
    if !all_finite(y) {
        let index = y.iter().position(|v| !v.is_finite()).unwrap_or_default();
        return Err(ModelError::NonFiniteState { index });
    }
    if !tau_in.is_finite() {
        return Err(ModelError::NonFiniteInput);
    }
    if !swim_speed.is_finite() {
        return Err(ModelError::NonFiniteSwimSpeed);
    }
    let st = State::view(y);
    let (theta, omega, q) = (st.theta(), st.omega(), st.film());

    // 1. Kinematics and closure.
    film_kinematics(f, q, &mut ws.kin);
    ws.closure = closure_residual(f, &ws.kin);
    ws.closure_norm = closure_norm(f, &ws.closure);
    let solver = &mut ws.solver;
    closure_jacobian(f, &ws.kin, &mut solver.g);
    let beta = p.closure_gain;
    solver.rhs = [
        -beta * ws.closure[0],
        -beta * ws.closure[1],
        -beta * ws.closure[2],
    ];

    // 2-3. Contact geometry and drag links.
    contact_geometries(
        f,
        &ws.kin,
        theta,
        p.fin_length,
        p.fin_half_thickness,
        &mut ws.contacts,
    );
    drag_links(f, &ws.kin, &mut ws.links);

    // 4. The rate problem: elastic torques, drag rows, contact rows.
    solver.b = f.b;
    solver.drag_c = f.drag_c;
    solver.penalty = Penalty { kp: f.kp, bp: f.bp };
    // The folded check comes first: the kinematics' half-angle tangents are only the spring's
    // for |q - rest| < pi.
    // One test for all the joints; the folded one is looked for only when there is one.
    if max_bend(q, &f.rest) >= std::f64::consts::PI {
        let joint = q
            .iter()
            .zip(&f.rest)
            .position(|(qj, rest)| (qj - rest).abs() >= std::f64::consts::PI)
            .unwrap_or_default();
        return Err(ModelError::Folded { joint });
    }
    for (kappa, t) in solver.kappa.iter_mut().zip(&ws.kin.half_tan) {
        *kappa = f.k * t;
    }
    // Chain by chain (a loop each rather than one over the chained chains: the chain
    // iterator's per-item branch costs more than the copy).
    let (phi_r, phi_l) = solver.phi.split_at_mut(n + 1);
    for (phi, p) in phi_r.iter_mut().zip(&ws.kin.right[..=n]) {
        *phi = [1.0, p[0], p[1]];
    }
    for (phi, p) in phi_l.iter_mut().zip(&ws.kin.left[..n]) {
        *phi = [1.0, p[0], p[1]];
    }
    solver.clear_rows();
    // The drag rows, a link each in link order, appended at once: `extend` from the links'
    // exact count writes them without `push_row`'s two capacity tests a row. The solver's
    // room is the same bound `push_row` asserts, tested once here for all of them.
    assert!(
        ws.links.len() <= solver.value.len(),
        "rate solver row capacity exceeded"
    );
    solver.rows.extend(ws.links.iter().map(|link| Row {
        kind: RowKind::Drag,
        last: Some(link.last_joint),
        psi: row_features(link.mid, link.n_out, 1.0),
        // The row's value is the speed relative to the water: the stream enters as a constant.
        offset: stream_offset(swim_speed, link.n_out),
        depth: 0.0,
    }));
    ws.touching_len = collect_touching(&ws.contacts, &mut ws.touching);
    let touching = &ws.touching[..ws.touching_len];
    for &j in touching {
        let c = &ws.contacts[j];
        // dD/dt = -n . v_joint + omega (p x n); the joint moves with the joints before it.
        let first = if f.is_right(j) { 0 } else { n + 1 };
        let pj = ws.kin.joint(f, j);
        solver.push_row(Row {
            kind: RowKind::Contact,
            last: (j > first).then(|| j - 1),
            psi: row_features(pj, c.normal, -1.0),
            offset: omega * fin_rate_factor(pj, c),
            depth: c.depth,
        });
    }
    solver.solve().map_err(ModelError::Rates)?;
    let u = solver.u.as_slice();

    // 5. Joint velocities and per-stage results.
    chain_velocities(&ws.kin.right[..=n], &u[..=n], &mut ws.vel[..=n]);
    chain_velocities(&ws.kin.left[..n], &u[n + 1..], &mut ws.vel[n + 1..]);
    let n_links = ws.links.len();
    // The speeds copied in the pass that takes the drag forces from them.
    let link_values = &solver.value[..n_links];
    let speeds_drags = ws.link_speed.iter_mut().zip(&mut ws.drag_force);
    for ((s, d), &v) in speeds_drags.zip(link_values) {
        *s = v;
        *d = drag_force(f.drag_c, v);
    }
    ws.contact_fn.fill(0.0);
    ws.contact_force.fill(0.0);
    ws.depth_rate.fill(0.0);
    let mut tau_p = 0.0;
    let mut f_fin = [0.0, 0.0];
    let mut contact_diss = 0.0;
    let mut contact_stored_rate = 0.0;
    // Each chain's contact forces, in joint order (the first terms of its base's load).
    let (mut on_right, mut on_left) = ([0.0; 2], [0.0; 2]);
    for (r, &j) in (n_links..).zip(touching) {
        let c = &ws.contacts[j];
        let (force, rate) = (solver.force[r], solver.value[r]);
        ws.contact_fn[j] = force;
        ws.contact_force[j] = force * norm(c.normal);
        ws.depth_rate[j] = rate;
        // The fin takes the reaction -fn n at the joint's position (same line of action).
        let pj = ws.kin.joint(f, j);
        let fj = scale(force, c.normal);
        f_fin = sub(f_fin, fj);
        if f.is_right(j) {
            on_right = add(on_right, fj);
        } else {
            on_left = add(on_left, fj);
        }
        tau_p -= force * fin_rate_factor(pj, c);
        contact_diss += (force - f.kp * c.depth) * rate;
        contact_stored_rate += f.kp * c.depth * rate;
    }

    // 6. Fluid inertia.
    let (i_f, i_f_rate) = fluid_inertia(f, &ws.kin, &ws.vel, p.fluid_density, p.depth);

    // 7. The fin, and the outer water's reactive force once its acceleration is known.
    let tau_applied = applied_torque(tau_in, p.tau_max);
    let outer = model.plate.map(|plate| OuterTerms {
        inertia: plate.inertia(),
        torque: plate.torque(theta, omega, swim_speed),
    });
    let alpha = fin_acceleration(p.inertia_fin, i_f, tau_applied, tau_p, outer);
    let terms = outer.unwrap_or_default();
    ws.fin = FinResult {
        tau_applied,
        tau_p,
        contact_force: f_fin,
        inertia_fluid: i_f,
        inertia_fluid_rate: i_f_rate,
        inertia_outer: terms.inertia,
        tau_reactive: terms.torque,
        tail_x: model.plate_length * theta.cos(),
        alpha,
    };
    ws.outer = model.plate.map_or_else(OuterWater::default, |plate| {
        plate.outer_water(&Motion {
            theta,
            omega,
            alpha,
            swim_speed,
        })
    });

    // Forces on the body: each chain's base carries the chain's external forces and the
    // closure reaction at the cut (lambda = -mu: on the right chain's end, its opposite on Ln).
    // Chain by chain: each chain's contact forces (summed in stage 5; a joint out of contact,
    // fn = 0, adds nothing, so only the touching ones are), then its links' drag forces.
    let mut on_chain = [on_right, on_left];
    let mut hydro = [0.0; 2];
    let (links_r, links_l) = ws.links.split_at(n + 1);
    let (drag_r, drag_l) = ws.drag_force.split_at(n + 1);
    let (speed_r, speed_l) = ws.link_speed.split_at(n + 1);
    // The drag's dissipation (stage 8) on the way: the right links then the left are all the
    // links in order, so it adds the terms in the order of a sum over the links (from -0.0,
    // as `Sum`).
    let mut drag_power = -0.0;
    for (side, (links, drags, speeds)) in [(links_r, drag_r, speed_r), (links_l, drag_l, speed_l)]
        .into_iter()
        .enumerate()
    {
        let mut sum = on_chain[side];
        for ((link, &drag), &speed) in links.iter().zip(drags).zip(speeds) {
            let fk = scale(-drag, link.n_out);
            sum = [sum[0] + fk[0], sum[1] + fk[1]];
            hydro = [hydro[0] + fk[0], hydro[1] + fk[1]];
            drag_power += drag * speed;
        }
        on_chain[side] = sum;
    }
    let lambda = [-solver.mu[0], -solver.mu[1]];
    ws.loads = Loads {
        hydro,
        pivot: f_fin,
        base_right: [on_chain[0][0] + lambda[0], on_chain[0][1] + lambda[1]],
        base_left: [on_chain[1][0] - lambda[0], on_chain[1][1] - lambda[1]],
        reactive: ws.outer.force,
    };
    let thrust = ws.loads.thrust();

    // 8. Power flows.
    // kappa . u and |u|^2 in one pass: each still adds its terms in joint order from -0.0,
    // as `Sum` does, so the bits are those of two separate sums.
    let (mut elastic_rate, mut u_sq) = (-0.0, -0.0);
    for (k, v) in solver.kappa.iter().zip(u) {
        elastic_rate += k * v;
        u_sq += v * v;
    }
    let mu = solver.mu;
    let mut stored_rate = (p.inertia_fin + i_f) * omega * alpha
        + 0.5 * i_f_rate * omega * omega
        + elastic_rate
        + contact_stored_rate;
    if model.plate.is_some() {
        // The fin's kinetic energy above is without I_A: the outer water's is E_A.
        stored_rate += ws.outer.energy_rate;
    }
    ws.powers = Powers {
        actuator: tau_applied * omega,
        joint_damping: f.b * u_sq,
        contact_damping: contact_diss,
        drag: drag_power,
        inertia_change: 0.5 * i_f_rate * omega * omega,
        // Physical reaction lambda = -mu; its power is lambda . G u = -mu . rhs.
        closure: -(mu[0] * solver.rhs[0] + mu[1] * solver.rhs[1] + mu[2] * solver.rhs[2]),
        stored_rate,
        // The film's power into the water, -sum f_D . v_mid, less the drag's dissipation
        // sum f_D v_perp: the stream's share, U sum c v_perp^2 n_out,y = U thrust_drag; and
        // of the fin's power into the outer water, U thrust_reactive.
        thrust: swim_speed * thrust,
        wake: ws.outer.wake,
    };

    dy[0] = omega;
    dy[1] = alpha;
    dy[2..].copy_from_slice(u);
    Ok(())
}

/// Stored energy at the state of the last evaluation [J]: fin kinetic (with I_F),
/// film elastic `sum -2 k ln cos(Dtheta/2)`, contact elastic `sum 1/2 K_p D^2`, and with the
/// reactive force the outer water's kinetic energy E_A (at the evaluation's stream).
pub fn stored_energy(model: &Model, y: &[f64], ws: &Workspace) -> f64 {
    let f = &model.film;
    let st = State::view(y);
    let kinetic = 0.5 * (model.params.inertia_fin + ws.fin.inertia_fluid) * st.omega().powi(2);
    let elastic: f64 = st
        .film()
        .iter()
        .zip(&f.rest)
        // -2k ln cos(d/2), written as ln_1p(-2 sin^2(d/4)) so that small angles keep their
        // digits (ln(cos) rounds to multiples of 2k * 2^-53 near rest).
        .map(|(q, r)| -2.0 * f.k * (-2.0 * (0.25 * (q - r)).sin().powi(2)).ln_1p())
        .sum();
    let contact: f64 = ws
        .contacts
        .iter()
        .filter(|c| c.depth > 0.0)
        .map(|c| 0.5 * f.kp * c.depth * c.depth)
        .sum();
    let stored = kinetic + elastic + contact;
    match model.plate {
        Some(_) => stored + ws.outer.energy,
        None => stored,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::state::State;

    #[test]
    fn max_bend_is_the_largest_distance_from_rest() {
        assert_eq!(max_bend(&[], &[]), 0.0);
        for len in 1..7 {
            let rest: Vec<f64> = (0..len).map(|j| 0.1 * j as f64).collect();
            for big in 0..len {
                let mut q = rest.clone();
                q[big] -= 2.0;
                assert_eq!(max_bend(&q, &rest), (q[big] - rest[big]).abs(), "len {len}");
            }
        }
    }

    #[test]
    fn the_touching_joints_are_those_in_contact_in_joint_order() {
        use crate::integrate::Simulator;
        use crate::servo::Servo;
        let servo = Servo::default();
        let mut sim = Simulator::new(Params::default(), 1).unwrap();
        let mut touched = 0;
        // The experiment's first 0.3 s: start-up, saturation, the first stroke's contacts.
        for k in 0..300 {
            let t = k as f64 * 1e-3;
            sim.set_time(t);
            let tau = servo.torque(t, sim.state()[0], sim.state()[1]);
            sim.set_input(tau);
            let ws = sim.evaluate().unwrap();
            let expected: Vec<usize> = (0..ws.contacts.len())
                .filter(|&j| ws.contacts[j].depth > 0.0)
                .collect();
            assert_eq!(ws.touching(), expected, "t = {t}");
            let n_links = ws.links.len();
            assert_eq!(ws.solver.rows.len(), n_links + expected.len());
            touched += expected.len();
            sim.advance(1e-3).unwrap();
        }
        assert!(touched > 0, "the run must reach the contacts");
    }

    #[test]
    fn errors_name_the_first_bad_entry_and_the_first_folded_joint() {
        let model = Model::new(Params::default(), 1).unwrap();
        let mut ws = Workspace::new(&model);
        let y0 = State::initial(&model).y;
        let mut dy = vec![0.0; y0.len()];
        assert!(derivatives(&model, &y0, 0.0, &mut ws, &mut dy).is_ok());
        for index in [0, 1, 2, y0.len() - 1] {
            let mut y = y0.clone();
            // A later non-finite entry too: the first is named.
            y[y0.len() - 1] = f64::INFINITY;
            y[index] = f64::NAN;
            let e = derivatives(&model, &y, 0.0, &mut ws, &mut dy).unwrap_err();
            assert_eq!(e, ModelError::NonFiniteState { index });
        }
        let nj = model.film.joints();
        for joint in [0, nj / 2, nj - 1] {
            let mut y = y0.clone();
            // A later folded joint too: the first is named.
            let rest = &model.film.rest;
            y[1 + nj] = rest[nj - 1] - 3.3;
            y[2 + joint] = rest[joint] + 3.2;
            let e = derivatives(&model, &y, 0.0, &mut ws, &mut dy).unwrap_err();
            assert_eq!(e, ModelError::Folded { joint });
        }
    }
}
