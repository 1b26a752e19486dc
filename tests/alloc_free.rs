//! One derivative evaluation and one integrator step allocate nothing on the heap once the
//! simulator is built: a counting global allocator, counting on this test's thread only,
//! watches evaluations and steps of all three integrators through the chapter's contacts.

use lamfin::integrate::Simulator;
use lamfin::model::{derivatives, Integrator, Params, Workspace};
use lamfin::servo::Servo;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // try_with: the allocator can run while a thread's locals are being torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

// SAFETY: every call is forwarded unchanged to the system allocator; counting touches only a
// const-initialised thread-local Cell, which itself never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn evaluations_and_steps_do_not_allocate() {
    let servo = Servo::default();
    for integrator in Integrator::ALL {
        for refine in [1, 4] {
            let params = Params {
                integrator,
                ..Params::default()
            };
            let mut sim = Simulator::new(params, refine).unwrap();
            let model = sim.model().clone();
            let mut ws = Workspace::new(&model);
            let mut dy = vec![0.0; model.state_len()];
            let before = allocations();
            let mut contacts = 0;
            // 0.3 s of the experiment: start-up, saturation, the first stroke's contacts.
            for k in 0..300 {
                let t = k as f64 * 1e-3;
                sim.set_time(t);
                let tau = servo.torque(t, sim.state()[0], sim.state()[1]);
                sim.set_input(tau);
                let w = sim.evaluate().unwrap();
                contacts += w.contact_force.iter().filter(|f| **f > 0.0).count();
                derivatives(&model, sim.state(), tau, &mut ws, &mut dy).unwrap();
                sim.advance(1e-3).unwrap();
            }
            let n = allocations() - before;
            assert!(
                contacts > 0,
                "{integrator:?}: the run must reach the contacts"
            );
            assert_eq!(
                n, 0,
                "{integrator:?}, m = {refine}: {n} heap allocations in 300 steps"
            );
        }
    }
    // The counter works: a Vec allocates.
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 64]);
    assert!(allocations() > before && v.len() == 64);
}
