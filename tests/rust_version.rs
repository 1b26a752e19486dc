//! The declared `rust-version` is the truth: no package of the build (dependencies of the
//! library, the FMU builder, the tests and benchmarks) asks for a newer Rust, and the README's
//! set-up line says the same version. (That this Rust really builds everything was checked with
//! `cargo +<version> check --workspace --all-targets`; this test keeps the declaration from
//! falling behind a dependency update.)

use std::process::Command;

fn version(v: &str) -> Vec<u32> {
    v.split('.').map(|p| p.parse().unwrap()).collect()
}

/// Packages of the workspace and of its resolved dependency graph, with their `rust-version`.
///
/// Every package of the lock file, for every platform: cargo downloads the ones the build did
/// not need (the `fmi` crate's when `examples/fmi-importer` is skipped, Android's and
/// Windows' when building on Linux), so this is not `--offline`: on a cold crate cache that
/// stopped at the first crate no build had fetched. `--locked` keeps the lock file as it is.
fn packages() -> Vec<(String, Option<String>, bool)> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--locked"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let members: Vec<&str> = meta["workspace_members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap())
        .collect();
    meta["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                format!("{} {}", p["name"].as_str().unwrap(), p["version"]),
                p["rust_version"].as_str().map(str::to_owned),
                members.contains(&p["id"].as_str().unwrap()),
            )
        })
        .collect()
}

#[test]
fn declared_rust_version_covers_every_dependency_and_the_readme_says_it() {
    let packages = packages();
    let declared: Vec<&str> = packages
        .iter()
        .filter(|(_, _, member)| *member)
        .map(|(name, rv, _)| {
            rv.as_deref()
                .unwrap_or_else(|| panic!("workspace member {name} declares no rust-version"))
        })
        .collect();
    assert!(declared.len() >= 2, "the library and fmu-build");
    assert!(
        declared.iter().all(|v| *v == declared[0]),
        "members disagree: {declared:?}"
    );
    let ours = version(declared[0]);
    let newer: Vec<String> = packages
        .iter()
        .filter_map(|(name, rv, _)| {
            let rv = rv.as_deref()?;
            (version(rv) > ours).then(|| format!("{name} needs {rv}"))
        })
        .collect();
    assert!(
        newer.is_empty(),
        "rust-version {} is too old: {newer:?}",
        declared[0]
    );
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let claim = format!("Rust {} or newer", declared[0]);
    assert!(readme.contains(&claim), "the README does not say {claim:?}");
}
