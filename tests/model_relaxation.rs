//! With zero torque and the fin held clear of the film (a short fin), the film stays closed
//! and relaxes to its rest shape; from a deformed start its elastic energy falls at every step.

use lamfin::integrate::Simulator;
use lamfin::model::film::project_closure;
use lamfin::model::params::PROTOTYPE_EI_GFCM2;
use lamfin::model::{stored_energy, Params, State};

fn clear_fin(ei_gfcm2: f64) -> Params {
    Params {
        fin_length: 0.02, // ends 60 mm below the film's bends: never touches
        ..Params::with_ei_gfcm2(ei_gfcm2)
    }
}

#[test]
fn film_at_rest_stays_at_rest_and_closed() {
    let mut sim = Simulator::new(clear_fin(PROTOTYPE_EI_GFCM2), 1).unwrap();
    let start = sim.state().to_vec();
    for _ in 0..500 {
        sim.advance(1e-3).unwrap();
    }
    let moved = sim
        .state()
        .iter()
        .zip(&start)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved < 1e-9, "the rest state moved by {moved:e}");
    assert!(sim.closure_max() < 1e-9, "closure {:e}", sim.closure_max());
}

#[test]
fn deformed_film_relaxes_monotonically_to_rest() {
    // EI = 314 gf cm^2: relaxation time 2b/k = 0.065 s, so 1 s is many time constants.
    let mut sim = Simulator::new(clear_fin(314.0), 1).unwrap();
    let model = sim.model().clone();
    let rest = State::initial(&model).y;
    let mut y = rest.clone();
    for (j, q) in y[2..].iter_mut().enumerate() {
        *q += 0.08 * ((j as f64) * 0.9).sin();
    }
    project_closure(&model.film, &mut y[2..], 1e-13);
    sim.set_state(&y);
    let mut last = f64::INFINITY;
    let mut first = None;
    for k in 0..1000 {
        sim.evaluate().unwrap();
        let e = stored_energy(&model, sim.state(), sim.workspace());
        first.get_or_insert(e);
        assert!(
            e <= last,
            "step {k}: elastic energy rose from {last:e} to {e:e}"
        );
        last = e;
        sim.advance(1e-3).unwrap();
    }
    let e0 = first.unwrap();
    assert!(e0 > 1e-5, "the start must be deformed ({e0:e} J)");
    assert!(last < 1e-6 * e0, "energy {e0:e} -> {last:e} J after 1 s");
    let off = sim.state()[2..]
        .iter()
        .zip(&rest[2..])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(off < 1e-4, "film ends {off:e} rad from its rest shape");
    assert!(sim.closure_max() < 1e-7, "closure {:e}", sim.closure_max());
    // The fin never moved: no torque and no contact.
    assert_eq!(sim.state()[0], model.params.theta_start);
}
