//! What the tests of printed figures share (tests/examples.rs and examples/fmi-importer's
//! test): the short horizon, the library's own figures for it, a program's standard output,
//! and the comparison to the printed precision.

#![allow(dead_code)]

use lamfin::experiment::{Experiment, Summary};
use std::process::Command;

/// The horizon of the runs: 0.75 s, so that the figures' window from 0.5 s holds half a cycle.
pub const T_END: f64 = 0.75;
/// The programs print 6 decimals: half a unit of the last one, and a little more.
pub const PRINTED: f64 = 6e-7;

/// The library's figures of the chapter's experiment over [`T_END`].
pub fn chapter(ei_gfcm2: f64) -> Summary {
    let mut exp = Experiment::chapter(ei_gfcm2);
    exp.t_end = T_END;
    exp.run().expect("the chapter's experiment runs").summary
}

/// Runs `cmd` (named `name` in messages), asserts it succeeded, and returns its output.
pub fn stdout_of(name: &str, cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{name} failed: {}\n{stdout}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// A printed figure against the library's.
pub fn close(name: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{name}: printed {got}, the library's figure is {want}"
    );
}
