//! The exact tangent of [`derivatives`](super::dynamics::derivatives): forward-mode
//! directional derivatives of the state derivative and of every per-stage result, in O(n).
//!
//! Every stage but the rate solve is an explicit formula, differentiated here stage by stage
//! (kinematics, closure, contact geometry, drag links, fluid inertia, the fin, loads and
//! powers). The film rates u are an implicit function of the state: they solve the KKT
//! system `grad Phi(u) + G^T mu = 0`, `G u = -beta g` of the rate problem. At the solution
//! `(u, mu)`, the derivatives of both residuals in the problem's data (elastic torques,
//! joint features, the rows' features, offsets and depths, the closure Jacobian and residual)
//! at fixed `(u, mu)` are assembled in O(n + rows) by the same prefix and suffix sums the
//! solver uses, and one more KKT solve with the Hessian at the solution (the articulated-body
//! factorisation, [`RateSolver::prepare_tangent`](super::rates::RateSolver::prepare_tangent))
//! gives `(du, dmu)` (implicit function theorem).
//!
//! Everything is exact where the model is differentiable: away from contact onsets and
//! releases (D = 0), the penalty's clip (`K_p D + B_p dD/dt = 0`), a drag row's switch
//! (outward speed 0), the torque saturation (|tau_A| = tau_max) and the plate's ends (where D
//! is only C1, so its normal's derivative jumps). At those kinks it is the derivative of the
//! piece the state is on (a force exactly zero counts as off, a torque exactly at the limit
//! as saturated). The closure residual's size |g_xy| + l |g_theta| is not differentiable at
//! g = 0: its tangent is that of the formula where g is nonzero, and a component exactly zero
//! contributes nothing.

use super::contact::fin_rate_factor;
use super::dynamics::{FinResult, Inputs, Loads, Model, ModelError, Powers, Workspace};
use super::film::{FilmLayout, Kinematics};
use super::fin::applied_torque;
use super::fluid::fluid_inertia_tangent;
use super::rates::RowKind;
use super::reactive::{Motion, OuterWater};
use super::state::State;
use super::vec2::{add, cross, dot, norm, rot90, scale, sub, V2};

/// The directional derivatives of one evaluation along a direction of the state and the inputs,
/// field by field as in [`Workspace`]: each field is the derivative of the field of the same
/// name there. Reusable, sized once for a layout.
#[derive(Debug, Clone)]
pub struct Tangent {
    /// Joint positions and link angles.
    pub kin: Kinematics,
    /// Position of every joint (film indexing) [m].
    pub pos: Vec<V2>,
    /// Closure residual g.
    pub closure: [f64; 3],
    /// Size of the closure residual (see the module's note at g = 0) [m].
    pub closure_norm: f64,
    /// Film joint rates u [rad/s].
    pub u: Vec<f64>,
    /// Closure multipliers mu.
    pub mu: [f64; 3],
    /// Velocity of every joint [m/s].
    pub vel: Vec<V2>,
    /// Normal contact force `fn` at every joint [N].
    pub contact_fn: Vec<f64>,
    /// Contact force magnitude `fn |n|` at every joint [N].
    pub contact_force: Vec<f64>,
    /// Penetration rate at every joint [m/s].
    pub depth_rate: Vec<f64>,
    /// Outward normal speed of every link [m/s].
    pub link_speed: Vec<f64>,
    /// Drag force magnitude on every link [N].
    pub drag_force: Vec<f64>,
    /// The fin's results.
    pub fin: FinResult,
    /// The outer water (zero at k_A = 0).
    pub outer: OuterWater,
    /// Forces on the body.
    pub loads: Loads,
    /// Power flows.
    pub powers: Powers,
    /// The state derivative `[omega, alpha, u]`.
    pub dy: Vec<f64>,
    // scratch
    g: Vec<f64>,
    normal: Vec<V2>,
    depth: Vec<f64>,
    link_mid: Vec<V2>,
    link_normal: Vec<V2>,
    row_data: Vec<f64>,
    row_depth: Vec<f64>,
    row_dpsi: Vec<[f64; 3]>,
    row_force: Vec<f64>,
    prefix_a: Vec<[f64; 3]>,
    prefix_b: Vec<[f64; 3]>,
    bucket_a: Vec<[f64; 3]>,
    bucket_b: Vec<[f64; 3]>,
    r1: Vec<f64>,
}

impl Tangent {
    /// Sized for a model.
    pub fn new(model: &Model) -> Self {
        let f = &model.film;
        let (nj, nl) = (f.joints(), f.links());
        let rows = nl + nj;
        Tangent {
            kin: Kinematics::new(f),
            pos: vec![[0.0; 2]; nj],
            closure: [0.0; 3],
            closure_norm: 0.0,
            u: vec![0.0; nj],
            mu: [0.0; 3],
            vel: vec![[0.0; 2]; nj],
            contact_fn: vec![0.0; nj],
            contact_force: vec![0.0; nj],
            depth_rate: vec![0.0; nj],
            link_speed: vec![0.0; nl],
            drag_force: vec![0.0; nl],
            fin: FinResult::default(),
            outer: OuterWater::default(),
            loads: Loads::default(),
            powers: Powers::default(),
            dy: vec![0.0; model.state_len()],
            g: vec![0.0; 3 * nj],
            normal: vec![[0.0; 2]; nj],
            depth: vec![0.0; nj],
            link_mid: vec![[0.0; 2]; nl],
            link_normal: vec![[0.0; 2]; nl],
            row_data: vec![0.0; rows],
            row_depth: vec![0.0; rows],
            row_dpsi: vec![[0.0; 3]; rows],
            row_force: vec![0.0; rows],
            prefix_a: vec![[0.0; 3]; nj],
            prefix_b: vec![[0.0; 3]; nj],
            bucket_a: vec![[0.0; 3]; nj],
            bucket_b: vec![[0.0; 3]; nj],
            r1: vec![0.0; nj],
        }
    }

    /// Whether this was sized for `model`'s layout.
    pub fn fits(&self, model: &Model) -> bool {
        self.dy.len() == model.state_len() && self.link_speed.len() == model.film.links()
    }
}

#[inline]
fn dot3(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Tangent of one chain's forward kinematics: `dP_(k+1) = dP_k + dphi_k z x (P_(k+1) - P_k)`.
fn chain_kinematics(pts: &[V2], dq: &[f64], dpts: &mut [V2], dphis: &mut [f64]) {
    let mut dphi = 0.0;
    dpts[0] = [0.0, 0.0];
    for (k, &a) in dq.iter().enumerate() {
        dphi += a;
        dphis[k] = dphi;
        dpts[k + 1] = add(dpts[k], scale(dphi, rot90(sub(pts[k + 1], pts[k]))));
    }
}

/// Tangent of the closure Jacobian (`closure_jacobian`), row-major into `jac`.
fn closure_jacobian_tangent(f: &FilmLayout, dkin: &Kinematics, jac: &mut [f64]) {
    let nj = f.joints();
    let n = f.n;
    jac.fill(0.0);
    let end = dkin.right[n + 1];
    for j in 0..=n {
        let d = rot90(sub(end, dkin.right[j]));
        jac[j] = d[0];
        jac[nj + j] = d[1];
    }
    let ln = dkin.left[n - 1];
    for k in 0..n - 1 {
        let d = rot90(sub(ln, dkin.left[k]));
        jac[n + 1 + k] = -d[0];
        jac[nj + n + 1 + k] = -d[1];
    }
}

/// Tangent of one chain's joint velocities (`v_k = z x (U_k p_k - W_k)`).
fn chain_velocities(pts: &[V2], dpts: &[V2], u: &[f64], du: &[f64], out: &mut [V2]) {
    let (mut su, mut sw, mut dsu, mut dsw) = (0.0, [0.0; 2], 0.0, [0.0; 2]);
    for (k, v) in out.iter_mut().enumerate() {
        *v = rot90(sub(add(scale(dsu, pts[k]), scale(su, dpts[k])), dsw));
        su += u[k];
        sw = add(sw, scale(u[k], pts[k]));
        dsu += du[k];
        dsw = add(dsw, add(scale(du[k], pts[k]), scale(u[k], dpts[k])));
    }
}

/// Prefix sums per chain of `w_j feature(j)` into `out`.
fn prefix_sums(split: usize, w: &[f64], feature: impl Fn(usize) -> [f64; 3], out: &mut [[f64; 3]]) {
    let nj = w.len();
    for range in [0..split, split..nj] {
        let mut s = [0.0; 3];
        for j in range {
            let x = feature(j);
            s = [s[0] + w[j] * x[0], s[1] + w[j] * x[1], s[2] + w[j] * x[2]];
            out[j] = s;
        }
    }
}

/// The directional derivative of [`derivatives`](super::dynamics::derivatives) at state `y`
/// and `inputs` along the state direction `dir` and the input direction `dinputs` (each an
/// [`Inputs`], or a bare torque for swim speed 0 and no change of it), into `t` (`t.dy` is
/// the derivative of the state derivative; every other field the derivative of the
/// [`Workspace`] field of the same name).
///
/// `ws` must hold a successful evaluation at exactly `(y, inputs)` (the rate solver's
/// solution is the linearisation point); only its rate solver's scratch is changed, never the
/// solution or any result. O(n) per direction: one KKT solve with the solver's articulated-
/// body factorisation at the solution.
pub fn tangent(
    model: &Model,
    y: &[f64],
    inputs: impl Into<Inputs>,
    ws: &mut Workspace,
    dir: &[f64],
    dinputs: impl Into<Inputs>,
    t: &mut Tangent,
) -> Result<(), ModelError> {
    tangent_at(model, y, inputs.into(), ws, dir, dinputs.into(), t)
}

fn tangent_at(
    model: &Model,
    y: &[f64],
    inputs: Inputs,
    ws: &mut Workspace,
    dir: &[f64],
    dinputs: Inputs,
    t: &mut Tangent,
) -> Result<(), ModelError> {
    let Inputs {
        tau: tau_in,
        swim_speed,
    } = inputs;
    let Inputs {
        tau: dtau,
        swim_speed: dswim,
    } = dinputs;
    let p = &model.params;
    let f = &model.film;
    let n = f.n;
    let nj = f.joints();
    let n_links = ws.links.len();
    assert_eq!(dir.len(), y.len(), "one direction entry per state entry");
    let st = State::view(y);
    let (theta_dir, omega, omega_dir) = (dir[0], st.omega(), dir[1]);
    let dq = &dir[2..];

    // 1. Kinematics and closure.
    chain_kinematics(
        &ws.kin.right,
        &dq[..=n],
        &mut t.kin.right,
        &mut t.kin.phi_right,
    );
    chain_kinematics(
        &ws.kin.left,
        &dq[n + 1..],
        &mut t.kin.left,
        &mut t.kin.phi_left,
    );
    for j in 0..nj {
        t.pos[j] = t.kin.joint(f, j);
    }
    let solver = &mut ws.solver;
    for i in 0..3 {
        t.closure[i] = solver.g[i * nj..(i + 1) * nj]
            .iter()
            .zip(dq)
            .map(|(a, b)| a * b)
            .sum();
    }
    let (g, dg) = (ws.closure, t.closure);
    let gxy = g[0].hypot(g[1]);
    let d_xy = if gxy > 0.0 {
        (g[0] * dg[0] + g[1] * dg[1]) / gxy
    } else {
        0.0
    };
    let d_ang = if g[2] > 0.0 {
        dg[2]
    } else if g[2] < 0.0 {
        -dg[2]
    } else {
        0.0
    };
    t.closure_norm = d_xy + f.l * d_ang;
    closure_jacobian_tangent(f, &t.kin, &mut t.g);

    // 2. Contact geometry: dn = (dn/dp) dp + dtheta (z x n - (dn/dp) z x p),
    //    dD = -n . dp + (p x n) dtheta.
    for j in 0..nj {
        let c = &ws.contacts[j];
        let (pj, dp) = (ws.kin.joint(f, j), t.pos[j]);
        let jac = &c.normal_jacobian;
        let mv = |v: V2| {
            [
                jac[0][0] * v[0] + jac[0][1] * v[1],
                jac[1][0] * v[0] + jac[1][1] * v[1],
            ]
        };
        let turn = sub(rot90(c.normal), mv(rot90(pj)));
        t.normal[j] = add(mv(dp), scale(theta_dir, turn));
        t.depth[j] = -dot(c.normal, dp) + fin_rate_factor(pj, c) * theta_dir;
    }

    // 3. Drag links: midpoints and outward normals.
    let inv_l = 1.0 / f.l;
    for (k, link) in ws.links.iter().enumerate() {
        let (a, b) = if link.first_joint == 0 {
            (t.kin.right[k], t.kin.right[k + 1])
        } else {
            let m = k - (n + 1);
            (t.kin.left[m], t.kin.left[m + 1])
        };
        let dt = scale(inv_l, sub(b, a));
        t.link_mid[k] = scale(0.5, add(a, b));
        t.link_normal[k] = if link.first_joint == 0 {
            [dt[1], -dt[0]]
        } else {
            [-dt[1], dt[0]]
        };
    }

    // 4. The rate problem's data tangents and the KKT residuals' derivatives at fixed (u, mu).
    solver.prepare_tangent().map_err(ModelError::Rates)?;
    let split = n + 1;
    let u = solver.u.as_slice();
    prefix_sums(split, u, |j| solver.phi[j], &mut t.prefix_a);
    let pos = &t.pos;
    prefix_sums(split, u, |j| [0.0, pos[j][0], pos[j][1]], &mut t.prefix_b);
    for (a, b) in t.bucket_a.iter_mut().zip(t.bucket_b.iter_mut()) {
        *a = [0.0; 3];
        *b = [0.0; 3];
    }
    let kp = solver.penalty.kp;
    let mut contact_joints = ws
        .contacts
        .iter()
        .enumerate()
        .filter(|(_, c)| c.depth > 0.0);
    for r in 0..solver.rows.len() {
        let row = solver.rows[r];
        let (dpsi, doffset, ddepth) = match row.kind {
            RowKind::Drag => {
                let link = &ws.links[r];
                let (m, nv) = (link.mid, link.n_out);
                let (dm, dn) = (t.link_mid[r], t.link_normal[r]);
                // The stream's offset -U n_y: d = -(dU n_y + U dn_y) (+0 when both vanish).
                let doffset = 0.0 - (dswim * nv[1] + swim_speed * dn[1]);
                ([cross(dm, nv) + cross(m, dn), -dn[1], dn[0]], doffset, 0.0)
            }
            RowKind::Contact => {
                let (j, c) = contact_joints
                    .next()
                    .expect("one contact row per touching joint");
                let (pj, dp, dn) = (ws.kin.joint(f, j), t.pos[j], t.normal[j]);
                let dpxn = cross(dp, c.normal) + cross(pj, dn);
                let doffset = omega_dir * fin_rate_factor(pj, c) + omega * dpxn;
                ([-dpxn, dn[1], -dn[0]], doffset, t.depth[j])
            }
        };
        // d(a_r . u) at fixed u, plus the offset's change.
        let data = doffset
            + row.last.map_or(0.0, |k| {
                dot3(&t.prefix_b[k], &row.psi) + dot3(&t.prefix_a[k], &dpsi)
            });
        let depth_slope = if row.kind == RowKind::Contact && solver.force[r] > 0.0 {
            kp
        } else {
            0.0
        };
        let ddepth = depth_slope * ddepth;
        t.row_dpsi[r] = dpsi;
        t.row_data[r] = data;
        t.row_depth[r] = ddepth;
        let dforce = solver.weight(r) * data + ddepth;
        if let Some(k) = row.last {
            let force = solver.force[r];
            let (ba, bb) = (&mut t.bucket_a[k], &mut t.bucket_b[k]);
            for (c, (&ps, &dps)) in row.psi.iter().zip(&dpsi).enumerate() {
                ba[c] += dforce * ps + force * dps;
                bb[c] += force * ps;
            }
        }
    }
    // d grad_j = dkappa_j + phi_j . (sum df psi + f dpsi) + dphi_j . (sum f psi) + (dG^T mu)_j
    // over the rows reaching j; dkappa_j = k/2 sec^2(Dtheta_j/2) dq_j.
    let mu = solver.mu;
    for range in [0..split, split..nj] {
        let (mut ta, mut tb) = ([0.0; 3], [0.0; 3]);
        for j in range.rev() {
            for c in 0..3 {
                ta[c] += t.bucket_a[j][c];
                tb[c] += t.bucket_b[j][c];
            }
            let tan = solver.kappa[j] / f.k;
            let dkappa = 0.5 * f.k * (1.0 + tan * tan) * dq[j];
            let dgt_mu: f64 = (0..3).map(|i| t.g[i * nj + j] * mu[i]).sum();
            let (ph, dp) = (&solver.phi[j], t.pos[j]);
            t.r1[j] = dkappa + dot3(ph, &ta) + dp[0] * tb[1] + dp[1] * tb[2] + dgt_mu;
        }
    }
    // d(G u - rhs) = dG u + beta dg.
    let beta = p.closure_gain;
    let mut r2 = [0.0; 3];
    for (i, r) in r2.iter_mut().enumerate() {
        let dgu: f64 = t.g[i * nj..(i + 1) * nj]
            .iter()
            .zip(u)
            .map(|(a, b)| a * b)
            .sum();
        *r = dgu + beta * dg[i];
    }
    let dmu = solver
        .solve_tangent(&mut t.r1, r2)
        .map_err(ModelError::Rates)?;
    t.u.copy_from_slice(&t.r1);
    t.mu = dmu;

    // Row values and forces: dz = d(a.u)|_u + a . du, df = w dz + K_p dD.
    prefix_sums(split, &t.u, |j| solver.phi[j], &mut t.prefix_a);
    for r in 0..solver.rows.len() {
        let row = &solver.rows[r];
        let dz = t.row_data[r] + row.last.map_or(0.0, |k| dot3(&t.prefix_a[k], &row.psi));
        t.row_data[r] = dz;
        t.row_force[r] = solver.weight(r) * dz + t.row_depth[r];
    }

    // 5. Joint velocities and per-stage results.
    let u = solver.u.as_slice();
    chain_velocities(
        &ws.kin.right[..=n],
        &t.kin.right[..=n],
        &u[..=n],
        &t.u[..=n],
        &mut t.vel[..=n],
    );
    chain_velocities(
        &ws.kin.left[..n],
        &t.kin.left[..n],
        &u[n + 1..],
        &t.u[n + 1..],
        &mut t.vel[n + 1..],
    );
    t.link_speed.copy_from_slice(&t.row_data[..n_links]);
    t.drag_force.copy_from_slice(&t.row_force[..n_links]);
    t.contact_fn.fill(0.0);
    t.contact_force.fill(0.0);
    t.depth_rate.fill(0.0);
    let mut r = n_links;
    let (mut tau_p, mut f_fin) = (0.0, [0.0; 2]);
    let (mut contact_diss, mut contact_stored_rate) = (0.0, 0.0);
    for (j, c) in ws.contacts.iter().enumerate() {
        if c.depth <= 0.0 {
            continue;
        }
        let (force, rate) = (solver.force[r], solver.value[r]);
        let (dforce, drate) = (t.row_force[r], t.row_data[r]);
        r += 1;
        let (pj, dp, dn) = (ws.kin.joint(f, j), t.pos[j], t.normal[j]);
        let nn = norm(c.normal);
        t.contact_fn[j] = dforce;
        t.contact_force[j] = dforce * nn + force * dot(c.normal, dn) / nn;
        t.depth_rate[j] = drate;
        f_fin = sub(f_fin, add(scale(dforce, c.normal), scale(force, dn)));
        tau_p -= dforce * fin_rate_factor(pj, c) + force * (cross(dp, c.normal) + cross(pj, dn));
        let dd = t.depth[j];
        contact_diss += (dforce - f.kp * dd) * rate + (force - f.kp * c.depth) * drate;
        contact_stored_rate += f.kp * (dd * rate + c.depth * drate);
    }

    // 6. Fluid inertia.
    let (di_f, di_f_rate) = fluid_inertia_tangent(
        f,
        &ws.kin,
        &ws.vel,
        &t.pos,
        &t.vel,
        p.fluid_density,
        p.depth,
    );

    // 7. The fin: alpha = (tau_applied + tau_p) / (I_R + I_F), or with the outer water
    // (tau_applied + tau_p + tau_R) / (I_R + I_F + I_A), I_A a constant.
    let fin = &ws.fin;
    let tau_applied = applied_torque(tau_in, p.tau_max);
    let dtau_applied = if tau_in > -p.tau_max && tau_in < p.tau_max {
        dtau
    } else {
        0.0
    };
    let inertia = p.inertia_fin + fin.inertia_fluid;
    let alpha = fin.alpha;
    let theta = st.theta();
    let x = Motion {
        theta,
        omega,
        alpha,
        swim_speed,
    };
    let mut dx = Motion {
        theta: theta_dir,
        omega: omega_dir,
        alpha: 0.0,
        swim_speed: dswim,
    };
    let dtau_reactive = model
        .plate
        .map_or(0.0, |plate| plate.torque_tangent(&x, &dx));
    let dalpha = match model.plate {
        None => (dtau_applied + tau_p - alpha * di_f) / inertia,
        Some(plate) => {
            (dtau_applied + tau_p + dtau_reactive - alpha * di_f) / (inertia + plate.inertia())
        }
    };
    dx.alpha = dalpha;
    t.outer = model.plate.map_or_else(OuterWater::default, |plate| {
        plate.outer_water_tangent(&x, &dx)
    });
    t.fin = FinResult {
        tau_applied: dtau_applied,
        tau_p,
        contact_force: f_fin,
        inertia_fluid: di_f,
        inertia_fluid_rate: di_f_rate,
        inertia_outer: 0.0,
        tau_reactive: dtau_reactive,
        tail_x: -model.plate_length * theta.sin() * theta_dir,
        alpha: dalpha,
    };

    // Forces on the body.
    let mut on_chain = [[0.0; 2]; 2];
    let mut hydro = [0.0; 2];
    for (j, c) in ws.contacts.iter().enumerate() {
        let side = usize::from(!f.is_right(j));
        let fj = add(
            scale(t.contact_fn[j], c.normal),
            scale(ws.contact_fn[j], t.normal[j]),
        );
        on_chain[side] = add(on_chain[side], fj);
    }
    for (k, link) in ws.links.iter().enumerate() {
        let side = usize::from(link.first_joint != 0);
        let fk = scale(
            -1.0,
            add(
                scale(t.drag_force[k], link.n_out),
                scale(ws.drag_force[k], t.link_normal[k]),
            ),
        );
        on_chain[side] = add(on_chain[side], fk);
        hydro = add(hydro, fk);
    }
    let lambda = [-dmu[0], -dmu[1]];
    t.loads = Loads {
        hydro,
        pivot: f_fin,
        base_right: add(on_chain[0], lambda),
        base_left: sub(on_chain[1], lambda),
        reactive: t.outer.force,
    };
    let (thrust, dthrust) = (ws.loads.thrust(), t.loads.thrust());

    // 8. Power flows.
    let elastic_rate: f64 = (0..nj)
        .map(|j| {
            let tan = solver.kappa[j] / f.k;
            0.5 * f.k * (1.0 + tan * tan) * dq[j] * u[j] + solver.kappa[j] * t.u[j]
        })
        .sum();
    let rhs = solver.rhs;
    let drhs = [-beta * dg[0], -beta * dg[1], -beta * dg[2]];
    let i_f_rate = fin.inertia_fluid_rate;
    let mut stored_rate = di_f * omega * alpha
        + inertia * (omega_dir * alpha + omega * dalpha)
        + 0.5 * di_f_rate * omega * omega
        + i_f_rate * omega * omega_dir
        + elastic_rate
        + contact_stored_rate;
    if model.plate.is_some() {
        stored_rate += t.outer.energy_rate;
    }
    t.powers = Powers {
        actuator: dtau_applied * omega + tau_applied * omega_dir,
        joint_damping: 2.0 * f.b * u.iter().zip(&t.u).map(|(a, b)| a * b).sum::<f64>(),
        contact_damping: contact_diss,
        drag: (0..n_links)
            .map(|k| t.drag_force[k] * ws.link_speed[k] + ws.drag_force[k] * t.link_speed[k])
            .sum(),
        inertia_change: 0.5 * di_f_rate * omega * omega + i_f_rate * omega * omega_dir,
        closure: -(0..3)
            .map(|i| dmu[i] * rhs[i] + mu[i] * drhs[i])
            .sum::<f64>(),
        stored_rate,
        thrust: dswim * thrust + swim_speed * dthrust,
        wake: t.outer.wake,
    };

    t.dy[0] = omega_dir;
    t.dy[1] = dalpha;
    t.dy[2..].copy_from_slice(&t.u);
    Ok(())
}
