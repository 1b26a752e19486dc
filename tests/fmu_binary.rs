//! The FMU's binaries as files, out of `target/fmu/LaminatedFin.fmu` (built by fmu-build
//! first, as the other FMU tests do, unless `LAMFIN_FMU` names one), read with the `object`
//! crate.
//!
//! `binaries/linux64/LaminatedFin.so`:
//! - portable: no symbol version it needs from the C library is newer than GLIBC_2.17 (the
//!   manylinux2014 floor fmu-build's cargo-zigbuild build targets); a host build on a recent
//!   distribution needs e.g. hypot@GLIBC_2.35 and fails here, naming the symbols;
//! - lean: no debug info (`.debug_*`) and no static symbol table (`.symtab`): the `fmu-lib`
//!   profile strips them;
//! - and the stripping kept what importers look up: the 44 functions of fmi2Functions.h and
//!   the 75 of fmi3Functions.h (the one library serves both versions) are exported, and
//!   nothing else is.
//!
//! `binaries/win64/LaminatedFin.dll` (run under wine by tests/fmu_win64.rs): the 119 exports
//! and nothing else, and only DLLs that every Windows 10 has (no MinGW runtime DLL).
//!
//! `binaries/darwin64/LaminatedFin.dylib` (not run: no macOS machine here): one universal file
//! with an x86_64 and an arm64 slice, each exporting the 119 and nothing else, linking
//! `/usr/lib/libSystem.B.dylib` only, with the deployment targets macOS 10.12 and 11.0; the
//! arm64 slice carries a code signature (arm64 macOS loads no unsigned code).
//!
//! The FMI 3.0 FMU (`target/fmu/fmi3/LaminatedFin.fmu`) carries the same binaries, byte for
//! byte: `x86_64-linux` and `x86_64-windows` are the files above, `x86_64-darwin` and
//! `aarch64-darwin` the universal file's two slices; so every check here holds for them too.
//!
//! Every binary is at most 2.5 MB. The tests of a platform are named after it (`win64_`,
//! `darwin64_`): scripts/test-all.sh skips those of a platform fmu-build could not build.
#![cfg(all(target_os = "linux", target_arch = "x86_64"))]

mod fmi2_functions;
mod fmi3_functions;
use fmi2_functions::FMI2_FUNCTIONS;
use fmi3_functions::FMI3_FUNCTIONS;
use object::macho;
use object::read::elf::ElfFile64;
use object::read::macho::{LoadCommandVariant, MachOFatFile32, MachOFile64};
use object::read::pe::PeFile64;
use object::{Endianness, Object, ObjectSection, ObjectSymbol};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The oldest glibc the FMU must load on: manylinux2014 (RHEL/CentOS 7).
const GLIBC_FLOOR: (u32, u32) = (2, 17);
const SO: &str = "binaries/linux64/LaminatedFin.so";

const DLL: &str = "binaries/win64/LaminatedFin.dll";
const DYLIB: &str = "binaries/darwin64/LaminatedFin.dylib";
/// The largest binary the FMU may carry, in bytes.
const MAX_BYTES: usize = 2_500_000;

/// The FMU's path and its binaries (path in the FMU -> bytes), read once per test process.
fn fmu() -> &'static (PathBuf, BTreeMap<String, Vec<u8>>) {
    static FMU: OnceLock<(PathBuf, BTreeMap<String, Vec<u8>>)> = OnceLock::new();
    FMU.get_or_init(|| {
        let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
        let fmu = match std::env::var_os("LAMFIN_FMU") {
            Some(p) => PathBuf::from(p),
            None => {
                let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
                let st = std::process::Command::new(cargo)
                    .current_dir(&root)
                    .args(["run", "--release", "-q", "-p", "fmu-build"])
                    .env("CARGO_TERM_QUIET", "true") // and fmu-build\'s own cargo builds
                    .stdout(std::process::Stdio::null())
                    .status()
                    .expect("run fmu-build");
                assert!(st.success(), "fmu-build failed");
                root.join("target/fmu/LaminatedFin.fmu")
            }
        };
        let file = std::fs::File::open(&fmu).unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
        let mut zip = zip::ZipArchive::new(file).expect("the .fmu is a zip archive");
        let mut binaries = BTreeMap::new();
        for k in 0..zip.len() {
            let mut f = zip.by_index(k).unwrap();
            if f.name().starts_with("binaries/") && !f.is_dir() {
                let mut bytes = Vec::new();
                f.read_to_end(&mut bytes).unwrap();
                binaries.insert(f.name().to_string(), bytes);
            }
        }
        (fmu, binaries)
    })
}

/// The bytes of the FMU's binary `name`; a failure naming the FMU's build-info if absent.
fn binary(name: &str) -> &'static [u8] {
    let (fmu, binaries) = fmu();
    binaries.get(name).map(Vec::as_slice).unwrap_or_else(|| {
        panic!(
            "{name} is not in {} (its binaries: {:?}); documentation/build-info.txt says which \
             platforms fmu-build left out and why (bash scripts/install-fmu-tools.sh brings \
             their tools)",
            fmu.display(),
            binaries.keys().collect::<Vec<_>>()
        )
    })
}

/// The FMU's path and the Linux .so's bytes.
fn so() -> (&'static PathBuf, &'static [u8]) {
    (&fmu().0, binary(SO))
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
fn exports_the_fmi2_and_fmi3_functions_and_nothing_else() {
    let (_, bytes) = so();
    let file = elf(bytes);
    let exported: BTreeSet<&str> = file
        .dynamic_symbols()
        .filter(|s| s.is_definition() && s.is_global())
        .filter_map(|s| s.name().ok())
        .collect();
    exports_exactly_the_fmi_functions(SO, &exported);
}

/// `exported` is the 44 function names of fmi2Functions.h and the 75 of fmi3Functions.h, no
/// more and no fewer.
fn exports_exactly_the_fmi_functions(what: &str, exported: &BTreeSet<&str>) {
    let standard: BTreeSet<&str> = FMI2_FUNCTIONS.into_iter().chain(FMI3_FUNCTIONS).collect();
    assert_eq!(standard.len(), 44 + 75);
    let missing: Vec<_> = standard.difference(exported).collect();
    let extra: Vec<_> = exported.difference(&standard).take(20).collect();
    assert!(missing.is_empty(), "{what} does not export {missing:?}");
    assert!(
        extra.is_empty(),
        "{what} exports more than fmi2Functions.h and fmi3Functions.h ({} names), among them \
         {extra:?}",
        exported.len()
    );
}

#[test]
fn the_readme_states_the_size_of_each_binary() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let (_, binaries) = fmu();
    assert!(binaries.contains_key(SO));
    for (name, bytes) in binaries {
        let claim = format!("`{name}`: about ");
        let at = readme
            .find(&claim)
            .unwrap_or_else(|| panic!("the README has no {claim:?}... MB"));
        let figure = &readme[at + claim.len()..];
        let stated: f64 = figure[..figure.find(" MB").expect("a size in MB")]
            .parse()
            .expect("a number of MB");
        let actual = bytes.len() as f64 / 1e6;
        // "about 0.8 MB": the figure rounded to its one decimal.
        assert!(
            (actual - stated).abs() <= 0.05,
            "the README says about {stated} MB; {name} is {actual:.3} MB"
        );
    }
}

#[test]
fn every_binary_is_at_most_2_5_mb() {
    let (fmu, binaries) = fmu();
    assert!(binaries.contains_key(SO), "no {SO} in {}", fmu.display());
    for (name, bytes) in binaries {
        println!("{name}: {:.2} MB", bytes.len() as f64 / 1e6);
        assert!(
            bytes.len() <= MAX_BYTES,
            "{name} is {} bytes, above {MAX_BYTES}",
            bytes.len()
        );
    }
}

fn pe(bytes: &[u8]) -> PeFile64<'_> {
    PeFile64::parse(bytes).expect("the .dll is a 64-bit PE file")
}

#[test]
fn win64_dll_exports_the_fmi2_and_fmi3_functions_and_nothing_else() {
    let file = pe(binary(DLL));
    assert_eq!(file.architecture(), object::Architecture::X86_64);
    let exports = file.exports().expect("the DLL's export table");
    let names: Vec<String> = exports
        .map(|e| {
            String::from_utf8_lossy(e.expect("an export").name().name().unwrap_or(b"<ordinal>"))
                .into_owned()
        })
        .collect();
    exports_exactly_the_fmi_functions(DLL, &names.iter().map(String::as_str).collect());
}

/// The DLLs of every Windows 10 and later (lower case): the kernel, the system C runtime
/// (msvcrt, or the Universal C Runtime and its API sets), and the few system libraries Rust's
/// standard library links.
fn is_system_dll(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    n.starts_with("api-ms-win-")
        || [
            "kernel32.dll",
            "ntdll.dll",
            "ws2_32.dll",
            "userenv.dll",
            "advapi32.dll",
            "bcrypt.dll",
            "bcryptprimitives.dll",
            "msvcrt.dll",
            "ucrtbase.dll",
        ]
        .contains(&n.as_str())
}

#[test]
fn win64_dll_needs_system_dlls_only() {
    let file = pe(binary(DLL));
    let libraries: BTreeSet<String> = file
        .imports()
        .expect("the DLL's import table")
        .map(|i| String::from_utf8_lossy(i.expect("an import").library()).into_owned())
        .collect();
    assert!(
        libraries
            .iter()
            .any(|l| l.eq_ignore_ascii_case("kernel32.dll")),
        "the import table was not read: {libraries:?}"
    );
    let foreign: Vec<&String> = libraries.iter().filter(|l| !is_system_dll(l)).collect();
    assert!(
        foreign.is_empty(),
        "{DLL} needs DLLs a Windows user may lack (a MinGW runtime?): {foreign:?}"
    );
    assert!(!is_system_dll("libgcc_s_seh-1.dll") && !is_system_dll("libwinpthread-1.dll"));
    println!("{DLL} imports from {libraries:?}");
}

/// The slices of the universal dylib: (architecture, bytes).
fn darwin_slices() -> Vec<(object::Architecture, &'static [u8])> {
    let bytes = binary(DYLIB);
    let fat = MachOFatFile32::parse(bytes).expect("the .dylib is a universal (fat) Mach-O file");
    fat.arches()
        .iter()
        .map(|a| {
            use object::read::macho::FatArch;
            (a.architecture(), a.data(bytes).expect("the slice's bytes"))
        })
        .collect()
}

fn macho_slice(bytes: &[u8]) -> MachOFile64<'_, Endianness> {
    MachOFile64::parse(bytes).expect("a 64-bit Mach-O slice")
}

#[test]
fn darwin64_dylib_is_universal_with_x86_64_and_arm64_slices() {
    let arches: Vec<object::Architecture> = darwin_slices().iter().map(|(a, _)| *a).collect();
    assert_eq!(
        arches,
        [object::Architecture::X86_64, object::Architecture::Aarch64],
        "{DYLIB}'s slices"
    );
    for (arch, bytes) in darwin_slices() {
        let file = macho_slice(bytes);
        assert_eq!(file.architecture(), arch, "the slice's own header");
        assert_eq!(
            file.kind(),
            object::ObjectKind::Dynamic,
            "{arch:?}: a dylib"
        );
    }
}

#[test]
fn darwin64_slices_export_the_fmi2_and_fmi3_functions_and_nothing_else() {
    for (arch, bytes) in darwin_slices() {
        let file = macho_slice(bytes);
        let names: Vec<String> = file
            .exports()
            .expect("the export trie")
            .map(|e| {
                String::from_utf8_lossy(e.expect("an export").name().name().unwrap_or(b"<ordinal>"))
                    .into_owned()
            })
            .collect();
        // Mach-O symbol names carry the C compiler's leading underscore.
        let names: BTreeSet<&str> = names
            .iter()
            .map(|n| n.strip_prefix('_').unwrap_or(n))
            .collect();
        exports_exactly_the_fmi_functions(&format!("{DYLIB} ({arch:?})"), &names);
    }
}

/// A slice's load commands of interest: the libraries it loads, its deployment target
/// (`LC_VERSION_MIN_MACOSX` or `LC_BUILD_VERSION`'s minos, as (major, minor)) and whether it
/// has `LC_CODE_SIGNATURE`.
fn load_commands(bytes: &[u8]) -> (Vec<String>, Option<(u32, u32)>, bool) {
    let file = macho_slice(bytes);
    let endian = file.endian();
    let mut libs = Vec::new();
    let mut floor = None;
    let mut signed = false;
    let version = |v: macho::Version| (u32::from(v.major()), u32::from(v.minor()));
    let mut commands = file.macho_load_commands().expect("load commands");
    while let Some(cmd) = commands.next().expect("a load command") {
        match cmd.variant().expect("a known load command") {
            LoadCommandVariant::Dylib(d) => {
                let name = cmd.string(endian, d.dylib.name).expect("a dylib name");
                libs.push(String::from_utf8_lossy(name).into_owned());
            }
            LoadCommandVariant::VersionMin(v) if cmd.cmd() == macho::LC_VERSION_MIN_MACOSX => {
                floor = Some(version(v.version.get(endian)));
            }
            LoadCommandVariant::BuildVersion(b, _)
                if b.platform.get(endian) == macho::PLATFORM_MACOS =>
            {
                floor = Some(version(b.minos.get(endian)));
            }
            LoadCommandVariant::LinkeditData(_) if cmd.cmd() == macho::LC_CODE_SIGNATURE => {
                signed = true;
            }
            _ => {}
        }
    }
    (libs, floor, signed)
}

#[test]
fn darwin64_slices_link_only_libsystem() {
    for (arch, bytes) in darwin_slices() {
        let (libs, _, _) = load_commands(bytes);
        assert_eq!(
            libs,
            ["/usr/lib/libSystem.B.dylib"],
            "{DYLIB} ({arch:?}) loads libraries beyond libSystem"
        );
    }
}

#[test]
fn darwin64_deployment_targets_are_macos_10_12_and_11_0() {
    let want = [
        (object::Architecture::X86_64, (10, 12)),
        (object::Architecture::Aarch64, (11, 0)),
    ];
    for ((arch, bytes), (want_arch, floor)) in darwin_slices().into_iter().zip(want) {
        assert_eq!(arch, want_arch);
        let (_, got, _) = load_commands(bytes);
        assert_eq!(
            got,
            Some(floor),
            "{DYLIB} ({arch:?}): the macOS it needs at least"
        );
    }
}

#[test]
fn darwin64_arm64_slice_is_code_signed() {
    let slices = darwin_slices();
    let (_, arm64) = slices
        .iter()
        .find(|(a, _)| *a == object::Architecture::Aarch64)
        .expect("an arm64 slice");
    let (_, _, signed) = load_commands(arm64);
    assert!(
        signed,
        "{DYLIB}'s arm64 slice has no LC_CODE_SIGNATURE: arm64 macOS refuses to load it"
    );
}

/// The binaries of the FMI 3.0 FMU next to the FMI 2.0 one (`fmi3/` beside it).
fn fmi3_binaries() -> BTreeMap<String, Vec<u8>> {
    let fmu3 = fmu()
        .0
        .with_file_name("fmi3")
        .join(fmu().0.file_name().unwrap());
    let file = std::fs::File::open(&fmu3).unwrap_or_else(|e| panic!("{}: {e}", fmu3.display()));
    let mut zip = zip::ZipArchive::new(file).expect("the FMI 3.0 .fmu is a zip archive");
    let mut binaries = BTreeMap::new();
    for k in 0..zip.len() {
        let mut f = zip.by_index(k).unwrap();
        if f.name().starts_with("binaries/") && !f.is_dir() {
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            binaries.insert(f.name().to_string(), bytes);
        }
    }
    binaries
}

#[test]
fn the_fmi3_fmu_carries_the_same_binaries() {
    let b3 = fmi3_binaries();
    let so3 = b3
        .get("binaries/x86_64-linux/LaminatedFin.so")
        .expect("x86_64-linux");
    assert!(so3 == binary(SO), "x86_64-linux is not the linux64 .so");
    let (_, all) = fmu();
    let mut want = 1;
    if all.contains_key(DLL) {
        let dll3 = b3
            .get("binaries/x86_64-windows/LaminatedFin.dll")
            .expect("x86_64-windows");
        assert!(dll3 == binary(DLL), "x86_64-windows is not the win64 .dll");
        want += 1;
    }
    if all.contains_key(DYLIB) {
        for (arch, slice) in darwin_slices() {
            let folder = match arch {
                object::Architecture::X86_64 => "x86_64-darwin",
                object::Architecture::Aarch64 => "aarch64-darwin",
                a => panic!("unexpected slice {a:?}"),
            };
            let thin = b3
                .get(&format!("binaries/{folder}/LaminatedFin.dylib"))
                .unwrap_or_else(|| panic!("{folder}"));
            assert!(
                thin == slice,
                "{folder} is not the universal file's {arch:?} slice"
            );
            want += 1;
        }
    }
    assert_eq!(b3.len(), want, "{:?}", b3.keys().collect::<Vec<_>>());
}
