//! The FMU's Windows binary, run: `binaries/win64/LaminatedFin.dll` (and the servo's and the
//! hull's) out of the built FMUs, driven under wine by `fmu-drive`, the FMU tests' own loader
//! (tests/fmu_common) built for `x86_64-pc-windows-gnu`. Its runs (tests/fmu_platform: the
//! chapter's experiment for 1 s in Co-Simulation, a Model Exchange run with the tangent,
//! the servo, the hull, a part of the misuse table) are made here too, on the Linux binary of
//! the same FMU, and must agree: the same statuses, the numbers within a relative 1e-12 of
//! each series' largest magnitude. The largest difference is printed.
//!
//! Needs wine (Debian: `apt-get install wine64`), the rustup target `x86_64-pc-windows-gnu`
//! (`bash scripts/install-fmu-tools.sh` adds it) and MinGW-w64's gcc (Debian: `apt-get install
//! gcc-mingw-w64-x86-64-win32`), as the FMU's Windows build does. scripts/test-all.sh skips
//! these tests (all named
//! `under_wine_*`), with a line that says so, when any of them is missing; here a missing one
//! is a failure naming it.
//!
//! wine 8 (Debian 12) lacks `ProcessPrng`, which Rust's standard library on Windows calls; a
//! small `bcryptprimitives.dll` giving it (tests/wine/) is built next to `fmu-drive.exe`
//! (wine looks for a DLL in the program's folder first).
//! It is test scaffolding: no FMU carries it, and Windows 10 and later have the real one.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod child;
mod fmi3_common;
mod fmu_common;
mod fmu_platform;

use fmu_platform::{Record, RUNS};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

const TRIPLE: &str = "x86_64-pc-windows-gnu";
const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";
const MINGW_PACKAGE: &str = "gcc-mingw-w64-x86-64-win32";
/// The relative agreement asked of the same code on two platforms.
const TOLERANCE: f64 = 1e-12;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// wine's 64-bit loader: `LAMFIN_WINE`, `wine64` or `wine` on PATH, or Debian's
/// `/usr/lib/wine/wine64` (the wine64 package puts no command on PATH).
fn wine() -> PathBuf {
    if let Some(w) = std::env::var_os("LAMFIN_WINE") {
        return PathBuf::from(w);
    }
    for name in ["wine64", "wine"] {
        if let Ok(out) = Command::new("sh")
            .args(["-c", &format!("command -v {name}")])
            .output()
        {
            let p = String::from_utf8_lossy(&out.stdout).trim().to_string();
            if out.status.success() && !p.is_empty() {
                return PathBuf::from(p);
            }
        }
    }
    let debian = PathBuf::from("/usr/lib/wine/wine64");
    assert!(
        debian.is_file(),
        "no wine (Debian: apt-get install wine64; or set LAMFIN_WINE)"
    );
    debian
}

/// `target/wine/bin` with `fmu-drive.exe` and the `bcryptprimitives.dll` shim, built once
/// with MinGW-w64's gcc as the linker and compiler (as fmu-build links the FMU's DLL).
fn driver_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let root = root();
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let st = Command::new(cargo)
            .current_dir(&root)
            .args(["build", "-q", "--target", TRIPLE, "-p", "fmu-drive"])
            .args(["--profile", "fmu-lib", "--target-dir"])
            .arg(root.join("target"))
            .status()
            .expect("run cargo");
        assert!(
            st.success(),
            "the Windows build of fmu-drive failed (rustup target add {TRIPLE}; apt-get \
             install {MINGW_PACKAGE})"
        );
        let dir = root.join("target/wine/bin");
        std::fs::create_dir_all(&dir).unwrap();
        let exe = root.join(format!("target/{TRIPLE}/fmu-lib/fmu-drive.exe"));
        std::fs::copy(&exe, dir.join("fmu-drive.exe"))
            .unwrap_or_else(|e| panic!("{}: {e}", exe.display()));
        let shim = root.join("tests/wine");
        let st = Command::new(MINGW_GCC)
            .args(["-shared", "-O2", "-s", "-o"])
            .arg(dir.join("bcryptprimitives.dll"))
            .arg(shim.join("bcryptprimitives.c"))
            .arg(shim.join("bcryptprimitives.def"))
            .arg("-lbcrypt")
            .status()
            .unwrap_or_else(|e| panic!("run {MINGW_GCC}: {e} (apt-get install {MINGW_PACKAGE})"));
        assert!(
            st.success(),
            "{MINGW_GCC} failed on tests/wine/bcryptprimitives.c"
        );
        dir
    })
}

/// A Windows path for wine (its drive Z: is the Unix root).
fn windows_path(p: &Path) -> String {
    format!("Z:{}", p.display()).replace('/', "\\")
}

/// Every run's records from the Windows binary under wine, by label; and what fmu-drive said
/// on stderr (each run's wall time).
fn windows() -> &'static (BTreeMap<String, Record>, String) {
    static OUT: OnceLock<(BTreeMap<String, Record>, String)> = OnceLock::new();
    OUT.get_or_init(|| {
        let fmu = fmu_common::fin_fmu();
        let dir = driver_dir();
        let prefix = root().join("target/wine/prefix");
        std::fs::create_dir_all(&prefix).unwrap();
        let out = Command::new(wine())
            .arg(dir.join("fmu-drive.exe"))
            .arg(windows_path(&fmu))
            .env("WINEPREFIX", &prefix)
            .env("WINEDEBUG", "-all")
            // No Mono or Gecko installer at the prefix's first start; no window.
            .env("WINEDLLOVERRIDES", "mscoree,mshtml=")
            .env_remove("DISPLAY")
            .env_remove("LAMFIN_FMU")
            .output()
            .expect("run wine");
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(
            out.status.success(),
            "fmu-drive.exe under wine failed ({}):\n{stderr}",
            out.status
        );
        let records = String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(|l| Record::parse(l).unwrap_or_else(|e| panic!("{e}")))
            .map(|r| (r.label.clone(), r))
            .collect();
        let said = stderr
            .lines()
            .filter(|l| l.starts_with("fmu-drive:"))
            .collect::<Vec<_>>()
            .join("\n");
        (records, said)
    })
}

/// Runs `name` on the Linux binary and compares it with the Windows binary's records: the
/// largest relative difference over its series.
fn compare(name: &str) -> f64 {
    let (win, said) = windows();
    let linux = fmu_platform::run(name);
    assert!(!linux.is_empty(), "run {name} made no records");
    let mut worst: f64 = 0.0;
    for l in &linux {
        let w = win
            .get(&l.label)
            .unwrap_or_else(|| panic!("no record {:?} from the Windows binary", l.label));
        assert_eq!(
            w.statuses, l.statuses,
            "{}: the statuses differ (Windows, Linux)",
            l.label
        );
        assert_eq!(w.values.len(), l.values.len(), "{}: lengths", l.label);
        assert!(
            l.values.iter().all(|v| v.is_finite()),
            "{}: a non-finite number on Linux",
            l.label
        );
        let scale = l.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, (a, b)) in w.values.iter().zip(&l.values).enumerate() {
            let d = if scale > 0.0 {
                (a - b).abs() / scale
            } else {
                (a - b).abs()
            };
            assert!(
                d <= TOLERANCE,
                "{} [{k}]: Windows {a:e}, Linux {b:e}: {d:e} of the series' largest {scale:e}",
                l.label
            );
            worst = worst.max(d);
        }
    }
    let values: usize = linux.iter().map(|r| r.values.len()).sum();
    let statuses: usize = linux.iter().map(|r| r.statuses.len()).sum();
    println!(
        "win64 {name}: {} records, {values} numbers, {statuses} statuses; largest relative \
         difference {worst:e}\n{said}",
        linux.len()
    );
    worst
}

#[test]
fn under_wine_win64_runs_the_chapters_experiment_in_co_simulation_as_linux_does() {
    compare("cs_chapter");
}

#[test]
fn under_wine_win64_runs_model_exchange_and_its_tangent_as_linux_does() {
    compare("me_rk4");
}

#[test]
fn under_wine_win64_runs_the_servo_and_the_hull_as_linux_does() {
    compare("servo");
    compare("hull");
}

#[test]
fn under_wine_win64_refuses_misuse_with_the_statuses_linux_returns() {
    // The Linux side calls the FMU with a NULL instance, which can only complain to standard
    // error: that part runs in a child process, which checks the lines.
    let name = "under_wine_win64_refuses_misuse_with_the_statuses_linux_returns";
    if let Some(stderr) = child::standard_error_of(name) {
        let lines = child::complaints(&stderr);
        assert_eq!(lines.len(), 2, "{stderr}");
        assert!(
            lines[0].starts_with("fmi2DoStep: the instance 0x0 "),
            "{stderr}"
        );
        return;
    }
    compare("misuse");
    let (win, _) = windows();
    // The table's refusals are there at all: fmi2Error for the wrong-state calls.
    let wrong = &win["misuse wrong state"].statuses;
    assert!(wrong.contains(&fmu_common::ERROR), "{wrong:?}");
}

#[test]
fn under_wine_win64_runs_the_fmi3_functions_as_linux_does() {
    compare("fmi3");
    // The FMI 3.0 run's numbers are the FMI 2.0 run's: the same library.
    let linux = fmu_platform::run("cs_chapter");
    let theta = linux.iter().find(|r| r.label == "cs theta").unwrap();
    let (win, _) = windows();
    let cs3 = &win["fmi3 cs"];
    // fmi3 cs holds (theta, omega, thrust) every 10 ms for 0.5 s; cs theta every 10 ms for 1 s.
    for k in 0..50 {
        assert_eq!(
            cs3.values[3 * k].to_bits(),
            theta.values[k].to_bits(),
            "theta at {k}"
        );
    }
    assert!(win["fmi3 refusals"]
        .statuses
        .iter()
        .all(|&s| s == fmu_common::ERROR));
}

#[test]
fn under_wine_win64_driver_makes_every_run() {
    let (win, _) = windows();
    for name in RUNS {
        let prefix = match name {
            "cs_chapter" => "cs ",
            "me_rk4" => "me ",
            other => other,
        };
        assert!(
            win.keys().any(|k| k.starts_with(prefix)),
            "no record of run {name} from the Windows binary: {:?}",
            win.keys().collect::<Vec<_>>()
        );
    }
}
