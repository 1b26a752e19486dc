//! The film refinement is a run-time property of the FMU: fmu-build packs one library build
//! for every m (byte-identical, and building another m compiles nothing), the library reads m
//! from `resources/refinement.json` at fmi2Instantiate, and resources that disagree with the
//! modelDescription's GUID are refused with a message naming both.

mod fmu_common;

use fmu_common::*;
use lamfin::fmi2::model_description::guid;
use lamfin::fmi2::models::fin::refinement::{resource_json, RESOURCE_FILE};
use lamfin::fmi2::models::fin::FinTable as Table;
use lamfin::integrate::Simulator;
use lamfin::model::Params;
use std::ffi::CString;
use std::io::Read;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("lamfin-refinement-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A resources directory whose refinement.json says m.
fn resources_saying(m: usize) -> (PathBuf, CString) {
    let d = temp_dir(&format!("res-m{m}"));
    std::fs::write(d.join(RESOURCE_FILE), resource_json(m)).unwrap();
    let uri = CString::new(format!("file://{}/", d.display())).unwrap();
    (d, uri)
}

fn table(m: usize) -> &'static Table {
    lamfin::fmi2::models::fin::refinement::table(m).unwrap()
}

fn guid_c(m: usize) -> CString {
    CString::new(guid(table(m))).unwrap()
}

/// fmu-build's binary, built (once per test process) but not run through `cargo run`: that
/// would also rebuild the lamfin rlib fmu-build links, which is not the library build in
/// question (see `one_library_build_serves_every_refinement`).
fn fmu_build_exe() -> &'static Path {
    static EXE: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    EXE.get_or_init(|| {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let st = std::process::Command::new(cargo)
            .current_dir(root())
            .args([
                "build",
                "--release",
                "-q",
                "-p",
                "fmu-build",
                "--bin",
                "fmu-build",
            ])
            .status()
            .expect("build fmu-build");
        assert!(st.success(), "cargo build -p fmu-build failed");
        root().join("target/release/fmu-build")
    })
}

/// Runs fmu-build for m into `out`; its standard error (the library build's cargo output).
fn fmu_build(m: usize, out: &Path) -> String {
    let o = std::process::Command::new(fmu_build_exe())
        .current_dir(root())
        .arg("--refine")
        .arg(m.to_string())
        .arg("--out")
        .arg(out)
        .output()
        .expect("run fmu-build");
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(
        o.status.success(),
        "fmu-build --refine {m} failed: {stderr}"
    );
    stderr
}

fn entry(fmu: &Path, name: &str) -> Vec<u8> {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut f = zip
        .by_name(name)
        .unwrap_or_else(|e| panic!("{name} in {}: {e}", fmu.display()));
    let mut v = Vec::new();
    f.read_to_end(&mut v).unwrap();
    v
}

#[test]
fn one_library_build_serves_every_refinement() {
    let d = temp_dir("build");
    let (f1, f2) = (d.join("LaminatedFin.fmu"), d.join("LaminatedFin_m2.fmu"));
    let first = fmu_build(1, &f1);
    // Back to back: the second FMU needs no compilation (the library does not depend on m; it
    // did when m was a compile-time constant, and each m had its own target directory).
    let second = fmu_build(2, &f2);
    assert!(
        !second.contains("Compiling"),
        "fmu-build --refine 2 after --refine 1 recompiled:\n{second}\n(first: {first})"
    );
    let so = "binaries/linux64/LaminatedFin.so";
    let (so1, so2) = (entry(&f1, so), entry(&f2, so));
    assert!(so1.len() > 100_000);
    assert!(so1 == so2, "the .so of m = 1 and m = 2 differ");
    // What differs is the resources' m and the modelDescription rendered for it.
    for (f, m) in [(&f1, 1), (&f2, 2)] {
        let res = entry(f, &format!("resources/{RESOURCE_FILE}"));
        assert_eq!(String::from_utf8(res).unwrap(), resource_json(m));
        let xml = String::from_utf8(entry(f, "modelDescription.xml")).unwrap();
        assert!(
            xml.contains(&format!("guid=\"{}\"", guid(table(m)))),
            "m = {m}"
        );
    }
}

#[test]
fn resources_of_one_refinement_with_the_guid_of_another_are_refused() {
    let (dir2, uri2) = resources_saying(2);
    for kind in [CS, ME] {
        let logs = Inst::with(kind, false, &guid_c(1), Some(&uri2), table(1))
            .err()
            .expect("resources m = 2 with the GUID of m = 1 refused");
        let m = logs
            .iter()
            .find(|l| l.status == ERROR && l.message.starts_with("fmi2Instantiate"))
            .unwrap_or_else(|| panic!("no fmi2Instantiate error in {logs:?}"))
            .message
            .clone();
        eprintln!("refused: {m}");
        for piece in [
            "the resources and the modelDescription.xml disagree".to_string(),
            dir2.join(RESOURCE_FILE).display().to_string(),
            format!("refinement m = 2, whose GUID is {}", guid(table(2))),
            format!("fmuGUID is {}", guid(table(1))),
            "the modelDescription.xml of refinement m = 1".into(),
        ] {
            assert!(m.contains(&piece), "{m:?} lacks {piece:?}");
        }
    }
    // And the other way round.
    let (_, uri1) = resources_saying(1);
    let logs = Inst::with(CS, false, &guid_c(2), Some(&uri1), table(2))
        .err()
        .expect("resources m = 1 with the GUID of m = 2 refused");
    assert!(logs
        .iter()
        .any(|l| l.message.contains("refinement m = 1, whose GUID")));
    // A refinement.json that does not parse is refused too, with the file named.
    let bad = temp_dir("res-bad");
    std::fs::write(bad.join(RESOURCE_FILE), "{\"refine\": \"two\"}").unwrap();
    let uri = CString::new(format!("file://{}", bad.display())).unwrap();
    let logs = Inst::with(CS, false, &api().guid, Some(&uri), api().table)
        .err()
        .expect("a broken refinement.json refused");
    assert!(logs.iter().any(|l| l.status == ERROR
        && l.message
            .contains(&bad.join(RESOURCE_FILE).display().to_string())));
}

#[test]
fn the_same_library_instantiates_a_refined_fmu_from_its_resources() {
    let (_, uri2) = resources_saying(2);
    let t2 = table(2);
    let i = Inst::with(CS, true, &guid_c(2), Some(&uri2), t2).expect("m = 2 instantiates");
    let logs = i.logs.lock().unwrap().clone();
    assert!(logs
        .iter()
        .any(|l| l.message.contains("of LaminatedFin, 92 states")));
    assert!(logs
        .iter()
        .any(|l| l.message.contains("refinement m = 2 (from")));
    i.init();
    // The plant's 83 states and the nine works.
    assert_eq!(i.get(&t2.state_vr).unwrap().len(), 83 + 9);
    // f_contact[81] exists for m = 2 only; the steps are the library's m = 2 run.
    assert_eq!(i.set1("tau_A", 0.02), OK);
    let mut sim = Simulator::new(Params::default(), 2).unwrap();
    sim.set_input(0.02);
    for k in 0..10 {
        assert_eq!(i.step(k as f64 * 1e-3, 1e-3), OK);
        sim.advance(1e-3).unwrap();
    }
    assert_eq!(i.get(&t2.state_vr).unwrap(), sim.state_and_energy());
    assert!(i.get1("f_contact[81]").is_ok());
    // An instance of m = 1 from the same library, at the same time, keeps its own table.
    let j = Inst::new(ME, false);
    j.init();
    assert_eq!(j.states().unwrap().len(), 43 + 9);
    // With a NULL resource location the GUID names the refinement (and a warning says so).
    let k = Inst::with(ME, true, &guid_c(2), None, t2).expect("m = 2 from its GUID");
    assert!(k
        .logs
        .lock()
        .unwrap()
        .iter()
        .any(|l| l.status == WARNING && l.message.contains("identified from fmuGUID")));
    k.init();
    assert_eq!(k.states().unwrap().len(), 92);
    // The instance's own table: m = 1's 52 states are the wrong length for it.
    let mut x = vec![0.0; 52];
    // SAFETY: room for 52 values.
    let st = unsafe { (k.api.get_states)(k.c, x.as_mut_ptr(), x.len()) };
    assert_eq!(st, ERROR);
    assert!(
        k.last_error().is_some_and(|e| e.contains("92")),
        "{:?}",
        k.last_error()
    );
}

/// `cargo build` of one target of the workspace; its standard error (cargo's progress lines).
fn cargo_build(args: &[&str]) -> String {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let o = std::process::Command::new(cargo)
        .current_dir(root())
        .args(["build", "--release"])
        .args(args)
        .output()
        .expect("run cargo build");
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "cargo build {args:?} failed: {stderr}");
    stderr
}

#[test]
fn switching_between_fmu_build_and_the_cli_compiles_nothing() {
    // Both built once; then each switch must be a no-op. It was not while fmu-build's graph
    // turned on a feature of a shared dependency (memchr's `default`, through zip) that the
    // CLI's lacked: lamfin was compiled anew at every switch.
    let fmu_build = ["-p", "fmu-build", "--bin", "fmu-build"];
    let cli = ["-p", "lamfin", "--bin", "lamfin"];
    cargo_build(&fmu_build);
    cargo_build(&cli);
    for (name, args) in [
        ("fmu-build", &fmu_build),
        ("lamfin", &cli),
        ("fmu-build", &fmu_build),
    ] {
        let out = cargo_build(args);
        assert!(
            !out.contains("Compiling"),
            "building {name} after the other recompiled:\n{out}"
        );
    }
}
