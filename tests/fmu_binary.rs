//! The FMU's shared library as a file: `binaries/linux64/LaminatedFin.so` out of
//! `target/fmu/LaminatedFin.fmu` (built by fmu-build first, as the other FMU tests do, unless
//! `LAMFIN_FMU` names one), read with the `object` crate.
//!
//! - portable: no symbol version it needs from the C library is newer than GLIBC_2.17 (the
//!   manylinux2014 floor fmu-build's cargo-zigbuild build targets); a host build on a recent
//!   distribution needs e.g. hypot@GLIBC_2.35 and fails here, naming the symbols;
//! - lean: no debug info (`.debug_*`) and no static symbol table (`.symtab`): the `fmu-lib`
//!   profile strips them;
//! - and the stripping kept what importers look up: the 44 functions of fmi2Functions.h are
//!   exported, and nothing else is.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod fmi2_functions;
use fmi2_functions::FMI2_FUNCTIONS;
use object::read::elf::ElfFile64;
use object::{Endianness, Object, ObjectSection, ObjectSymbol};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The oldest glibc the FMU must load on: manylinux2014 (RHEL/CentOS 7).
const GLIBC_FLOOR: (u32, u32) = (2, 17);
const SO: &str = "binaries/linux64/LaminatedFin.so";

/// The FMU's path and its .so's bytes, read once per test process.
fn so() -> &'static (PathBuf, Vec<u8>) {
    static SO_BYTES: OnceLock<(PathBuf, Vec<u8>)> = OnceLock::new();
    SO_BYTES.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let fmu = match std::env::var_os("LAMFIN_FMU") {
            Some(p) => PathBuf::from(p),
            None => {
                let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
                let st = std::process::Command::new(cargo)
                    .current_dir(&root)
                    .args(["run", "--release", "-q", "-p", "fmu-build"])
                    .stdout(std::process::Stdio::null())
                    .status()
                    .expect("run fmu-build");
                assert!(st.success(), "fmu-build failed");
                root.join("target/fmu/LaminatedFin.fmu")
            }
        };
        let file = std::fs::File::open(&fmu).unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
        let mut zip = zip::ZipArchive::new(file).expect("the .fmu is a zip archive");
        let mut bytes = Vec::new();
        zip.by_name(SO)
            .unwrap_or_else(|e| panic!("{SO} in {}: {e}", fmu.display()))
            .read_to_end(&mut bytes)
            .unwrap();
        (fmu, bytes)
    })
}

fn elf(bytes: &[u8]) -> ElfFile64<'_, Endianness> {
    ElfFile64::parse(bytes).expect("the .so is a 64-bit ELF file")
}

/// "GLIBC_2.2.5" -> (2, 2); None for any other version name (GCC_3.0, a library's own).
fn glibc_version(name: &str) -> Option<(u32, u32)> {
    let mut parts = name.strip_prefix("GLIBC_")?.split('.');
    let major = parts.next()?.parse().ok()?;
    let minor = parts.next()?.parse().ok()?;
    Some((major, minor))
}

/// The glibc requirements of the FMU's .so: the .gnu.version_r entries (version name -> the
/// library that must define it) and, for each, the undefined dynamic symbols bound to it.
type Requirements = BTreeMap<String, (String, BTreeSet<String>)>;

fn glibc_requirements(bytes: &[u8]) -> Requirements {
    let file = elf(bytes);
    let endian = file.endian();
    let sections = file.elf_section_table();
    let (mut needs, link) = sections
        .gnu_verneed(endian, bytes)
        .expect("a readable .gnu.version_r")
        .expect("a .gnu.version_r section: the .so needs versioned symbols of the C library");
    let strings = sections.strings(endian, bytes, link).expect("its strings");
    let mut reqs = Requirements::new();
    while let Some((need, mut aux)) = needs.next().expect("a verneed entry") {
        let lib = need.file(endian, strings).expect("vn_file");
        while let Some(a) = aux.next().expect("a vernaux entry") {
            let name = String::from_utf8_lossy(a.name(endian, strings).expect("vna_name"));
            if glibc_version(&name).is_some() {
                let lib = String::from_utf8_lossy(lib).into_owned();
                reqs.insert(name.into_owned(), (lib, BTreeSet::new()));
            }
        }
    }
    let versions = sections
        .versions(endian, bytes)
        .expect("a readable .gnu.version")
        .expect("a .gnu.version section next to .gnu.version_r");
    for sym in file.dynamic_symbols() {
        let index = versions.version_index(endian, sym.index()).index();
        let Some(version) = versions.version(index).expect("a valid version index") else {
            continue;
        };
        let name = String::from_utf8_lossy(version.name());
        if let Some((_, symbols)) = reqs.get_mut(name.as_ref()) {
            symbols.insert(sym.name().expect("symbol name").to_string());
        }
    }
    reqs
}

#[test]
fn needs_nothing_newer_than_glibc_2_17() {
    let (fmu, bytes) = so();
    let reqs = glibc_requirements(bytes);
    // A check that reads nothing passes anything: the library does call into glibc.
    assert!(
        reqs.values().any(|(_, symbols)| !symbols.is_empty()),
        "no symbol bound to a GLIBC_* version found in {SO}: {reqs:?}"
    );
    let newest = reqs.keys().filter_map(|v| glibc_version(v)).max().unwrap();
    let offending: Vec<String> = reqs
        .iter()
        .filter(|(v, _)| glibc_version(v).is_some_and(|v| v > GLIBC_FLOOR))
        .map(|(v, (lib, symbols))| {
            let symbols: Vec<&str> = symbols.iter().map(String::as_str).collect();
            format!("  {v} ({lib}): {}", symbols.join(", "))
        })
        .collect();
    assert!(
        offending.is_empty(),
        "{SO} in {} needs glibc {}.{}, above the floor {}.{} (RHEL/CentOS 7): it does not load \
         on Linux systems older than that glibc. Was it built by fmu-build's host fallback \
         (see documentation/build-info.txt in the FMU)? The portable build needs cargo-zigbuild \
         and zig: bash scripts/install-fmu-tools.sh. The symbols by version:\n{}",
        fmu.display(),
        newest.0,
        newest.1,
        GLIBC_FLOOR.0,
        GLIBC_FLOOR.1,
        offending.join("\n")
    );
    println!(
        "{SO}: newest glibc needed {}.{} ({} GLIBC versions)",
        newest.0,
        newest.1,
        reqs.len()
    );
}

#[test]
fn has_no_debug_info_and_no_static_symbol_table() {
    let (_, bytes) = so();
    let file = elf(bytes);
    let names: Vec<&str> = file.sections().filter_map(|s| s.name().ok()).collect();
    assert!(
        names.contains(&".dynsym") && names.contains(&".text"),
        "the section names were not read: {names:?}"
    );
    let heavy: Vec<&&str> = names
        .iter()
        .filter(|n| n.starts_with(".debug") || n.starts_with(".zdebug") || **n == ".symtab")
        .collect();
    assert!(
        heavy.is_empty(),
        "{SO} is not stripped (profile fmu-lib: debug = 0, strip = \"symbols\"): {heavy:?}"
    );
    assert_eq!(file.symbols().count(), 0, "static symbols in {SO}");
}

#[test]
fn exports_the_44_fmi2_functions_and_nothing_else() {
    let (_, bytes) = so();
    let file = elf(bytes);
    let exported: BTreeSet<&str> = file
        .dynamic_symbols()
        .filter(|s| s.is_definition() && s.is_global())
        .filter_map(|s| s.name().ok())
        .collect();
    let standard: BTreeSet<&str> = FMI2_FUNCTIONS.into_iter().collect();
    assert_eq!(standard.len(), 44);
    let missing: Vec<_> = standard.difference(&exported).collect();
    let extra: Vec<_> = exported.difference(&standard).collect();
    assert!(missing.is_empty(), "{SO} does not export {missing:?}");
    assert!(
        extra.is_empty(),
        "{SO} exports more than fmi2Functions.h: {extra:?}"
    );
}

#[test]
fn the_readme_states_the_size_of_the_binary() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let claim = format!("`{SO}`: about ");
    let at = readme
        .find(&claim)
        .unwrap_or_else(|| panic!("the README has no {claim:?}... MB"));
    let figure = &readme[at + claim.len()..];
    let stated: f64 = figure[..figure.find(" MB").expect("a size in MB")]
        .parse()
        .expect("a number of MB");
    let actual = so().1.len() as f64 / 1e6;
    // "about 0.8 MB": the figure rounded to its one decimal.
    assert!(
        (actual - stated).abs() <= 0.05,
        "the README says about {stated} MB; the .so is {actual:.3} MB"
    );
}
