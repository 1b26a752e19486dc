//! The FMI 3.0 partial derivatives of the built fin FMU (and the servo's and the hull's), with
//! array knowns and unknowns:
//!
//! - fmi3GetDirectionalDerivative on arrays (`q`, `der(q)`, `x_joint`, ...) equals FMI 2.0's
//!   fmi2GetDirectionalDerivative on their scalars, bit for bit, at the same point of the two
//!   FMUs (the FMI 2.0 one from its own .fmu).
//! - fmi3GetAdjointDerivative is the transposed directional Jacobian to round-off (relative
//!   1e-12), and matches Richardson-extrapolated central differences of
//!   fmi3GetContinuousStateDerivatives and fmi3GetFloat64 along each known.
//! - fmi3GetVariableDependencies, element by element, folds to the `dependencies` of the FMI 3.0
//!   modelDescription.xml (the union over an array's elements), and every nonzero entry of the
//!   exact Jacobian lies within the declared per-element dependencies.

mod fmi3_common;
mod fmu_common;

use fmi3_common::*;
use std::collections::{BTreeMap, BTreeSet};

/// A small deterministic generator: numbers in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        // splitmix64
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
    fn vec(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.next()).collect()
    }
}

/// The torque and the swimming speed of the point the derivatives are taken at.
const TAU: f64 = 0.03;
const SPEED: f64 = 0.05;

/// Moves a Model Exchange instance (Continuous-Time Mode) somewhere with film motion and
/// contact: explicit Euler from the start under torque (as the FMI 2.0 tests do); the states.
fn moving_point(i: &Inst3) -> Vec<f64> {
    i.init_ct();
    assert_eq!(i.set1("tau_A", TAU), OK);
    assert_eq!(i.set1("swim_speed", SPEED), OK);
    let mut x = i.states().unwrap();
    for _ in 0..150 {
        assert_eq!(i.set_states(&x), OK);
        let d = i.derivatives().unwrap();
        for (xi, di) in x.iter_mut().zip(&d) {
            *xi += 5e-4 * di;
        }
    }
    assert_eq!(i.set_states(&x), OK);
    x
}

/// The FMI 2.0 FMU's Model Exchange instance at states `x` (its inputs as the FMI 3.0 one's).
fn fmi2_at(x: &[f64]) -> fmu_common::Inst {
    let i = fmu_common::Inst::new(fmu_common::ME, false);
    i.init();
    assert_eq!(i.new_discrete_states(), OK);
    assert_eq!(i.enter_ct(), OK);
    assert_eq!(i.set1("tau_A", TAU), OK);
    assert_eq!(i.set1("swim_speed", SPEED), OK);
    assert_eq!(i.set_states(x), OK);
    i
}

/// fmi2GetDirectionalDerivative.
fn fmi2_directional(
    i: &fmu_common::Inst,
    unknowns: &[Vr],
    knowns: &[Vr],
    seed: &[f64],
) -> Vec<f64> {
    assert_eq!(knowns.len(), seed.len());
    let mut out = vec![0.0; unknowns.len()];
    // SAFETY: arrays of the lengths passed.
    let s = unsafe {
        (i.api.directional)(
            i.c,
            unknowns.as_ptr(),
            unknowns.len(),
            knowns.as_ptr(),
            knowns.len(),
            seed.as_ptr(),
            out.as_mut_ptr(),
        )
    };
    assert_eq!(s, OK, "{:?}", i.last_error());
    out
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// The states and the inputs of a description (the knowns), as variables.
fn knowns(md: &Md) -> Vec<&Var> {
    let mut k = md.states();
    k.extend(md.inputs());
    k
}

/// The outputs and the state derivatives (the unknowns), as variables.
fn unknowns(md: &Md) -> Vec<&Var> {
    md.unknowns()
        .iter()
        .map(|u| md.by_vr(u.vr).unwrap())
        .collect()
}

#[test]
fn fmi3_arrays_hold_the_fmi2_scalars_by_value_reference() {
    let md = &api().md;
    let fmi2: BTreeMap<String, Vr> = fmi2_scalars(&fmu_common::fin_fmu()).into_iter().collect();
    let mut arrays = 0;
    for v in &md.vars {
        if v.vr >= TIME_VR {
            continue;
        }
        if !v.array {
            assert_eq!(fmi2.get(&v.name), Some(&v.vr), "{}", v.name);
            continue;
        }
        arrays += 1;
        for k in 1..=v.len {
            // x_joint[k], der(q[k]).
            let name = match v.name.strip_prefix("der(") {
                Some(inner) => format!("der({}[{k}])", inner.trim_end_matches(')')),
                None => format!("{}[{k}]", v.name),
            };
            assert_eq!(fmi2.get(&name), Some(&(v.vr + k as Vr - 1)), "{name}");
        }
    }
    // f_contact, x_joint, y_joint, q, der(q) (contact_depth has no FMI 2.0 scalars).
    assert_eq!(arrays, 5);
    assert_eq!(md.scalars(&[md.vr("x_joint"), md.vr("theta")]).len(), 42);
    // Every FMI 2.0 scalar is held by exactly one FMI 3.0 variable.
    let held: BTreeSet<Vr> = md
        .vars
        .iter()
        .filter(|v| v.vr < TIME_VR)
        .flat_map(|v| md.scalars(&[v.vr]))
        .collect();
    assert_eq!(held, fmi2.values().copied().collect());
}

#[test]
fn directional_derivatives_of_arrays_equal_fmi2s_on_the_scalars_bit_for_bit() {
    let i = Inst3::new(Kind::Me);
    let md = i.md();
    let x = moving_point(&i);
    let two = fmi2_at(&x);
    // The same point: the same derivatives, to the bit.
    assert!(same_bits(
        &i.derivatives().unwrap(),
        &two.derivatives().unwrap()
    ));
    let v = |n: &str| md.vr(n);
    let mut rng = Rng(7);
    let all_u: Vec<Vr> = unknowns(md).iter().map(|u| u.vr).collect();
    let all_k: Vec<Vr> = knowns(md).iter().map(|k| k.vr).collect();
    let cases: Vec<(Vec<Vr>, Vec<Vr>)> = vec![
        (vec![v("der(q)")], vec![v("q")]),
        (vec![v("x_joint")], vec![v("q")]),
        (vec![v("der(q)"), v("x_joint")], vec![v("q"), v("theta")]),
        (
            vec![
                v("der(theta)"),
                v("der(omega)"),
                v("der(q)"),
                v("y_joint"),
                v("f_contact"),
                v("thrust"),
            ],
            vec![v("theta"), v("omega"), v("q"), v("tau_A"), v("swim_speed")],
        ),
        (vec![v("der(omega)"), v("tau_applied")], vec![v("tau_A")]),
        // The same known twice: the seeds add up.
        (vec![v("der(q)")], vec![v("q"), v("q")]),
        (all_u.clone(), all_k.clone()),
    ];
    let mut compared = 0;
    for (u, k) in &cases {
        let (su, sk) = (md.scalars(u), md.scalars(k));
        for seed in [rng.vec(sk.len()), vec![1.0; sk.len()]] {
            let three = i.directional(u, k, &seed).unwrap();
            let fmi2 = fmi2_directional(&two, &su, &sk, &seed);
            assert_eq!(three.len(), su.len());
            assert!(same_bits(&three, &fmi2), "{u:?} by {k:?}");
            assert!(three.iter().all(|d| d.is_finite()));
            compared += three.len();
        }
    }
    // Every column of the full Jacobian (each known element alone), both versions.
    let sk = md.scalars(&all_k);
    for j in 0..sk.len() {
        let mut seed = vec![0.0; sk.len()];
        seed[j] = 1.0;
        let three = i.directional(&all_u, &all_k, &seed).unwrap();
        let fmi2 = fmi2_directional(&two, &md.scalars(&all_u), &[sk[j]], &[1.0]);
        assert!(same_bits(&three, &fmi2), "column {j}");
        compared += three.len();
    }
    assert!(compared > 12_000, "{compared}");
    // Co-Simulation too, after a few steps: outputs by the inputs and the states.
    let cs = Inst3::new(Kind::Cs);
    let cs2 = fmu_common::Inst::new(fmu_common::CS, false);
    cs.init();
    cs2.init();
    for (a, b) in [("tau_A", TAU), ("swim_speed", SPEED)] {
        assert_eq!(cs.set1(a, b), OK);
        assert_eq!(cs2.set1(a, b), OK);
    }
    for s in 0..20 {
        assert_eq!(cs.step(s as f64 * 1e-3, 1e-3), OK);
        assert_eq!(cs2.step(s as f64 * 1e-3, 1e-3), OK);
    }
    let (u, k) = (
        vec![v("x_joint"), v("thrust"), v("P_actuator"), v("der(q)")],
        vec![v("tau_A"), v("swim_speed"), v("q")],
    );
    let seed = rng.vec(md.count(&k));
    let three = cs.directional(&u, &k, &seed).unwrap();
    let fmi2 = fmi2_directional(&cs2, &md.scalars(&u), &md.scalars(&k), &seed);
    assert!(same_bits(&three, &fmi2), "Co-Simulation");
}

/// The exact Jacobian of `u` by `k` (each column a directional derivative), row-major: `j[r][c]`.
fn jacobian(i: &Inst3, u: &[Vr], k: &[Vr]) -> Vec<Vec<f64>> {
    let nk = i.md().count(k);
    let nu = i.md().count(u);
    let mut rows = vec![vec![0.0; nk]; nu];
    for c in 0..nk {
        let mut seed = vec![0.0; nk];
        seed[c] = 1.0;
        let col = i.directional(u, k, &seed).unwrap();
        for r in 0..nu {
            rows[r][c] = col[r];
        }
    }
    rows
}

#[test]
fn adjoint_derivatives_are_the_transposed_directional_jacobian() {
    let i = Inst3::new(Kind::Me);
    let md = i.md();
    moving_point(&i);
    let v = |n: &str| md.vr(n);
    let u = [
        v("der(theta)"),
        v("der(omega)"),
        v("der(q)"),
        v("x_joint"),
        v("F_contact_x"),
        v("thrust"),
        v("P_actuator"),
        v("der(W_actuator)"),
    ];
    let k = [v("theta"), v("omega"), v("q"), v("tau_A"), v("swim_speed")];
    let j = jacobian(&i, &u, &k);
    let (nu, nk) = (j.len(), j[0].len());
    assert_eq!((nu, nk), (2 + 41 + 41 + 4, 2 + 41 + 2));
    let nonzero = j.iter().flatten().filter(|x| **x != 0.0).count();
    assert!(nonzero > 2000, "{nonzero} nonzero entries");
    let mut rng = Rng(11);
    let mut worst: f64 = 0.0;
    for trial in 0..4 {
        let w = if trial == 0 {
            vec![1.0; nu]
        } else {
            rng.vec(nu)
        };
        let adj = i.adjoint(&u, &k, &w).unwrap();
        assert_eq!(adj.len(), nk);
        for c in 0..nk {
            let terms: Vec<f64> = (0..nu).map(|r| j[r][c] * w[r]).collect();
            let want: f64 = terms.iter().sum();
            let scale: f64 = terms.iter().map(|t| t.abs()).sum();
            let err = (adj[c] - want).abs();
            assert!(
                err <= 1e-12 * scale,
                "column {c}: adjoint {} vs J^T w {want} (scale {scale:e})",
                adj[c]
            );
            if scale > 0.0 {
                worst = worst.max(err / scale);
            }
        }
    }
    // A unit seed on one unknown element: that row of the Jacobian.
    for r in [0, 1, 2, 30, 43, 60, 84, 87] {
        let mut w = vec![0.0; nu];
        w[r] = 1.0;
        let adj = i.adjoint(&u, &k, &w).unwrap();
        for c in 0..nk {
            assert!(
                (adj[c] - j[r][c]).abs() <= 1e-12 * j[r][c].abs(),
                "row {r} column {c}: {} vs {}",
                adj[c],
                j[r][c]
            );
        }
    }
    // Linear in the seed.
    let (w1, w2) = (rng.vec(nu), rng.vec(nu));
    let w12: Vec<f64> = w1.iter().zip(&w2).map(|(a, b)| a + b).collect();
    let (a1, a2, a12) = (
        i.adjoint(&u, &k, &w1).unwrap(),
        i.adjoint(&u, &k, &w2).unwrap(),
        i.adjoint(&u, &k, &w12).unwrap(),
    );
    for c in 0..nk {
        let scale = (0..nu)
            .map(|r| (j[r][c] * w1[r]).abs() + (j[r][c] * w2[r]).abs())
            .sum::<f64>();
        assert!(
            (a12[c] - a1[c] - a2[c]).abs() <= 1e-12 * scale,
            "column {c}"
        );
    }
    eprintln!("adjoint vs transposed directional Jacobian: worst relative error {worst:e}");
}

#[test]
fn adjoint_derivatives_match_central_differences_of_the_derivatives_and_outputs() {
    // The adjoint's entry for known j, with a random seed w over the unknowns, against the
    // same combination of Richardson-extrapolated central differences of every unknown along
    // known j: R = (4 D(h/2) - D(h)) / 3, D(h) = (F(x + h e_j) - F(x - h e_j)) / (2 h), with
    // h = 1e-5 (rad, rad/s, N m, m/s). R's truncation error is O(h^4) = O(1e-20) times a fifth
    // derivative; its rounding error is (8 + 1) / 3 eps |F| / h = 3 eps |F| / h, 6.7e-11 |F|.
    // With every |F| <= 1e3 at this point (checked), an exact entry and R agree to
    // 1e-7 (1 + |J|) (the FMI 2.0 test's bound), and w . R agrees with the adjoint's entry to
    // the sum of those bounds weighted by |w|. The point is away from kinks (no contact onset,
    // torque clip or drag switch within h).
    let i = Inst3::new(Kind::Me);
    let md = i.md();
    let x = moving_point(&i);
    let v = |n: &str| md.vr(n);
    // The unknowns: every state derivative and the outputs that are smooth functions of the
    // point (not the closure residual's size, |g| at g = 0).
    let outs: Vec<Vr> = md
        .outputs
        .iter()
        .map(|o| o.vr)
        .filter(|&o| o != v("closure_residual"))
        .collect();
    let mut u: Vec<Vr> = md.derivatives.iter().map(|d| d.vr).collect();
    u.extend(&outs);
    let k: Vec<Vr> = knowns(md).iter().map(|k| k.vr).collect();
    let nx = md.n_states();
    let nu = md.count(&u);
    let nk = md.count(&k);
    assert_eq!(nk, nx + 2);
    let mut rng = Rng(3);
    let w = rng.vec(nu);
    let adj = i.adjoint(&u, &k, &w).unwrap();
    let j = jacobian(&i, &u, &k);
    // F at a point: the derivatives, then the outputs, through FMI 3.0.
    let eval = |y: &[f64], tau: f64, speed: f64| -> Vec<f64> {
        assert_eq!(i.set_states(y), OK);
        assert_eq!(i.set(&[v("tau_A"), v("swim_speed")], &[tau, speed]), OK);
        let mut f = i.derivatives().unwrap();
        f.extend(i.get(&outs).unwrap());
        f
    };
    let f0 = eval(&x, TAU, SPEED);
    assert_eq!(f0.len(), nu);
    let f_max = f0.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(
        f_max <= 1e3,
        "|F| up to {f_max:e}: the rounding bound assumes 1e3"
    );
    // Columns: theta, omega, five film joints, a work (whose column is zero), the torque and
    // the swimming speed.
    let columns = [0, 1, 2, 12, 22, 32, 42, nx - 9, nx, nx + 1];
    let h = 1e-5;
    let mut worst: f64 = 0.0;
    for &c in &columns {
        let shifted = |s: f64| {
            let mut p = x.clone();
            let (mut tau, mut speed) = (TAU, SPEED);
            match c {
                _ if c < nx => p[c] += s,
                _ if c == nx => tau += s,
                _ => speed += s,
            }
            eval(&p, tau, speed)
        };
        let d = |h: f64| -> Vec<f64> {
            let (fp, fm) = (shifted(h), shifted(-h));
            fp.iter()
                .zip(&fm)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect()
        };
        let (d1, d2) = (d(h), d(h / 2.0));
        let rich: Vec<f64> = d1
            .iter()
            .zip(&d2)
            .map(|(a, b)| (4.0 * b - a) / 3.0)
            .collect();
        // Element by element first (the bound itself), then the adjoint's combination.
        for r in 0..nu {
            let err = (rich[r] - j[r][c]).abs() / (1.0 + j[r][c].abs());
            assert!(
                err < 1e-7,
                "unknown {r}, known {c}: exact {} vs differences {}",
                j[r][c],
                rich[r]
            );
            worst = worst.max(err);
        }
        let fd: f64 = (0..nu).map(|r| w[r] * rich[r]).sum();
        let tol: f64 = (0..nu)
            .map(|r| w[r].abs() * 1e-7 * (1.0 + j[r][c].abs()))
            .sum();
        assert!(
            (adj[c] - fd).abs() <= tol,
            "known {c}: adjoint {} vs differences {fd} (bound {tol:e})",
            adj[c]
        );
        if c == nx - 9 {
            // Only the work itself (an output) depends on a work.
            let nonzero: Vec<usize> = (0..nu).filter(|&r| j[r][c] != 0.0).collect();
            assert_eq!(nonzero.len(), 1);
            assert_eq!(j[nonzero[0]][c], 1.0);
            assert_eq!(adj[c], w[nonzero[0]]);
        }
    }
    eprintln!(
        "exact Jacobian vs Richardson differences: worst scaled error {worst:e} (|F| <= {f_max:e})"
    );
}

/// The per-element dependencies of every unknown of an FMU, checked against its description;
/// returns them by unknown.
fn checked_dependencies(
    api: &'static Api,
    kind: Kind,
) -> BTreeMap<Vr, Vec<(usize, Vr, usize, i32)>> {
    let i = Inst3::of(api, kind);
    let md = &api.md;
    // FMI 3.0's knowns of Output and ContinuousStateDerivative elements (2.4.8, attribute
    // `dependencies`): the inputs, the continuous states, the parameters and the independent
    // variable.
    let knowns: BTreeMap<Vr, &Var> = md
        .vars
        .iter()
        .filter(|v| {
            matches!(v.causality.as_str(), "input" | "parameter" | "independent")
                || md.states().iter().any(|s| s.vr == v.vr)
        })
        .map(|k| (k.vr, k))
        .collect();
    let mut out = BTreeMap::new();
    for u in md.unknowns() {
        let var = md.by_vr(u.vr).unwrap();
        let deps = i.dependencies(u.vr).unwrap_or_else(|s| {
            panic!("{} {}: status {s}, {:?}", api.id, var.name, i.last_error())
        });
        let mut union = BTreeSet::new();
        let mut seen = BTreeSet::new();
        for &(e, ind, ie, kind_) in &deps {
            assert_eq!(kind_, DEPENDENT, "{}: kind", var.name);
            if var.array {
                assert!((1..=var.len).contains(&e), "{}: element {e}", var.name);
            } else {
                assert_eq!(e, 0, "{}: a scalar's element index", var.name);
            }
            let k = knowns.get(&ind).unwrap_or_else(|| {
                panic!(
                    "{} depends on {ind}, neither a state nor an input",
                    var.name
                )
            });
            if k.array {
                assert!(
                    (1..=k.len).contains(&ie),
                    "{} on {}: element {ie}",
                    var.name,
                    k.name
                );
            } else {
                assert_eq!(ie, 0, "{} on {}", var.name, k.name);
            }
            assert!(
                seen.insert((e, ind, ie)),
                "{}: a dependency twice",
                var.name
            );
            union.insert(ind);
        }
        let declared: BTreeSet<Vr> = u
            .dependencies
            .as_ref()
            .unwrap_or_else(|| panic!("{}: no dependencies attribute", var.name))
            .iter()
            .copied()
            .collect();
        assert_eq!(
            union, declared,
            "{} {}: per element vs the description",
            api.id, var.name
        );
        out.insert(u.vr, deps);
    }
    assert!(!out.is_empty());
    out
}

#[test]
fn variable_dependencies_per_element_fold_to_the_model_descriptions() {
    for id in ["LaminatedFin", "Servo", "Hull"] {
        let api = api_of(id);
        let me = checked_dependencies(api, Kind::Me);
        let cs = checked_dependencies(api, Kind::Cs);
        assert_eq!(me, cs, "{id}: the same in both interfaces");
        if id == "LaminatedFin" {
            let md = &api.md;
            let (theta, q, dq) = (md.vr("theta"), md.vr("q"), md.vr("der(q)"));
            // An output that is a state depends on itself.
            assert_eq!(me[&theta], [(0, theta, 0, DEPENDENT)]);
            // Element 3 of der(q) depends on q's elements one by one.
            let on_q: Vec<usize> = me[&dq]
                .iter()
                .filter(|d| d.0 == 3 && d.1 == q)
                .map(|d| d.2)
                .collect();
            assert_eq!(on_q, (1..=41).collect::<Vec<_>>());
            // x_joint[k] is the film's shape: of the states and inputs, the joint angles only
            // (besides the parameters).
            let params: BTreeSet<Vr> = md
                .vars
                .iter()
                .filter(|v| v.causality == "parameter")
                .map(|v| v.vr)
                .collect();
            assert!(me[&md.vr("x_joint")]
                .iter()
                .all(|d| d.1 == q || params.contains(&d.1)));
            assert!(me[&md.vr("x_joint")]
                .iter()
                .any(|d| d.1 == md.vr("link_length") && d.2 == 0));
        }
    }
}

#[test]
fn every_nonzero_jacobian_entry_lies_within_the_declared_dependencies() {
    for id in ["LaminatedFin", "Hull", "Servo"] {
        let api = api_of(id);
        let md = &api.md;
        let deps = checked_dependencies(api, Kind::Me);
        let i = Inst3::of(api, Kind::Me);
        if id == "LaminatedFin" {
            moving_point(&i);
        } else {
            i.init_ct();
            // Near the inputs' start values (the servo's torque unsaturated).
            for inp in md.inputs() {
                let start: f64 = inp.start.as_deref().unwrap_or("0").parse().unwrap();
                assert_eq!(i.set(&[inp.vr], &[start + 1e-3]), OK);
            }
        }
        let u: Vec<&Var> = unknowns(md);
        let uvr: Vec<Vr> = u.iter().map(|v| v.vr).collect();
        let k = knowns(md);
        let kvr: Vec<Vr> = k.iter().map(|v| v.vr).collect();
        // Where each unknown element sits: (variable, element index).
        let rows: Vec<(&Var, usize)> = u
            .iter()
            .flat_map(|v| (1..=v.len).map(move |e| (*v, if v.array { e } else { 0 })))
            .collect();
        let cols: Vec<(&Var, usize)> = k
            .iter()
            .flat_map(|v| (1..=v.len).map(move |e| (*v, if v.array { e } else { 0 })))
            .collect();
        let mut entries = 0;
        for (c, &(kv, ke)) in cols.iter().enumerate() {
            let mut seed = vec![0.0; cols.len()];
            seed[c] = 1.0;
            let col = i.directional(&uvr, &kvr, &seed).unwrap();
            assert_eq!(col.len(), rows.len());
            for (r, &(uv, ue)) in rows.iter().enumerate() {
                if col[r] == 0.0 {
                    continue;
                }
                assert!(col[r].is_finite());
                entries += 1;
                let declared = deps[&uv.vr].iter().any(|&(e, ind, ie, _)| {
                    (e == ue || e == 0) && ind == kv.vr && (ie == ke || ie == 0)
                });
                assert!(
                    declared,
                    "{id}: d {}[{ue}] / d {}[{ke}] = {:e}, not among the declared dependencies",
                    uv.name, kv.name, col[r]
                );
            }
        }
        let want = match id {
            "LaminatedFin" => 3000,
            _ => 2,
        };
        assert!(entries >= want, "{id}: only {entries} nonzero entries");
        eprintln!("{id}: {entries} nonzero Jacobian entries, all declared");
    }
}

/// FMI 3.0 counts the parameters and the independent variable among the knowns (2.4.8), and the
/// description's `dependencies` list them (der(omega) on inertia_fin, the servo's reference on
/// time); the FMU's derivatives are by the states and the inputs only (docs/fmu.md), so
/// fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative refuse a parameter or `time` as a
/// known, with fmi3Error and a message that says so, and the instance recovers by fmi3Reset.
#[test]
fn derivatives_by_the_parameters_and_time_are_refused_by_name() {
    let i = Inst3::new(Kind::Me);
    let md = i.md();
    moving_point(&i);
    let (dw, inertia) = (md.vr("der(omega)"), md.vr("inertia_fin"));
    let deps = md.derivatives.iter().find(|d| d.vr == dw).unwrap();
    assert!(deps.dependencies.as_ref().unwrap().contains(&inertia));
    assert_eq!(i.directional(&[dw], &[inertia], &[1.0]), Err(ERROR));
    let m = i.last_error().unwrap();
    assert!(
        m.starts_with(
            "fmi3GetDirectionalDerivative: known inertia_fin is neither a state nor an input"
        ) && m.contains("by the states and the inputs only"),
        "{m}"
    );
    let servo = Inst3::of(api_of("Servo"), Kind::Me);
    servo.init_ct();
    let r = servo.vr("theta_ref");
    assert_eq!(servo.directional(&[r], &[TIME_VR], &[1.0]), Err(ERROR));
    let m = servo.last_error().unwrap();
    assert!(
        m.contains("time (value reference 1073741824) is not a state or an input")
            && m.contains("by the states and the inputs only"),
        "{m}"
    );
}
