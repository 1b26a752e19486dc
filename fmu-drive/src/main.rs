//! fmu-drive: the loader of the FMU tests as a program. It unpacks the binary of the platform
//! it runs on from a built FMU (`binaries/win64/LaminatedFin.dll` when built for Windows),
//! makes the runs of `tests/fmu_platform` through the C API and prints their records, one a
//! line (`label|statuses|values as f64 bits in hex`), then each run's wall time on stderr.
//!
//! ```sh
//! fmu-drive PATH/LaminatedFin.fmu [RUN ...]      # every run when none is named
//! ```
//!
//! `tests/fmu_win64.rs` builds it for `x86_64-pc-windows-gnu`, runs it under wine on the
//! FMU's Windows DLL and compares the records with the same runs on the Linux library.
//! `Servo.fmu` and `Hull.fmu` are looked for next to the fin's FMU.

#[path = "../../tests/fmi3_common/mod.rs"]
mod fmi3_common;
#[path = "../../tests/fmu_common/mod.rs"]
mod fmu_common;
#[path = "../../tests/fmu_platform/mod.rs"]
mod fmu_platform;

use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(fmu) = args.next().filter(|a| !a.starts_with('-')) else {
        eprintln!(
            "usage: fmu-drive PATH/LaminatedFin.fmu [RUN ...]\n  runs: {}",
            fmu_platform::RUNS.join(" ")
        );
        return ExitCode::from(2);
    };
    let runs: Vec<String> = args.collect();
    if let Some(bad) = runs
        .iter()
        .find(|r| !fmu_platform::RUNS.contains(&r.as_str()))
    {
        eprintln!(
            "fmu-drive: no run {bad:?}; the runs: {}",
            fmu_platform::RUNS.join(" ")
        );
        return ExitCode::from(2);
    }
    // The loader finds the FMU through LAMFIN_FMU, as in the tests.
    std::env::set_var("LAMFIN_FMU", &fmu);
    let names: Vec<&str> = if runs.is_empty() {
        fmu_platform::RUNS.to_vec()
    } else {
        runs.iter().map(String::as_str).collect()
    };
    eprintln!(
        "fmu-drive: {} through {}",
        fmu,
        fmu_common::binary_entry("LaminatedFin")
    );
    for name in names {
        let start = Instant::now();
        let records = fmu_platform::run(name);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        for r in &records {
            println!("{}", r.line());
        }
        eprintln!("fmu-drive: {name}: {} records in {ms:.1} ms", records.len());
    }
    ExitCode::SUCCESS
}
