//! The FMUs' binaries: one build of the cdylib per platform, shared by the three models and
//! every refinement.
//!
//! | folder | target | linker | deployment floor |
//! |---|---|---|---|
//! | `linux64` | `x86_64-unknown-linux-gnu.2.17` | cargo-zigbuild (zig cc) | glibc 2.17 |
//! | `win64` | `x86_64-pc-windows-gnu` | MinGW-w64's gcc (Debian's `gcc-mingw-w64-x86-64-win32`) | Windows 10 |
//! | `darwin64` | `x86_64-apple-darwin` + `aarch64-apple-darwin` | rust-lld (ld64.lld), one universal file | macOS 10.12 / 11.0 |
//!
//! All in the `fmu-lib` profile (fat LTO, one codegen unit, stripped). The cross builds are
//! made on x86_64 Linux hosts only, from the rustup targets and tools that
//! `scripts/install-fmu-tools.sh` brings (and, for Windows, Debian's MinGW-w64 linker); a
//! platform whose tools are missing is left out of the FMUs and named (on the terminal, in
//! `documentation/build-info.txt` and in `target/fmu/missing-platforms.txt`), with the command
//! that brings them. A build whose tools are there but which fails is an error, never a silent
//! omission.
//!
//! Why these linkers. zig (cargo-zigbuild) links the Linux binary against an old glibc, but
//! its Mach-O linker ignores `-exported_symbols_list`, so a dylib it links exports every Rust
//! symbol (about 2,200) and declares the newest macOS as its floor; its Windows linker drops
//! rustc's `.def` export list the same way, and on a fresh machine it first spends about three
//! minutes compiling the MinGW C runtime. rust-lld in its ld64 flavour takes rustc's export
//! list and `-platform_version` and signs the arm64 slice ad hoc, as Apple's linker does (its
//! one input from outside is the stub of `libSystem`, a `.tbd` text file from the ziglang
//! package); MinGW-w64's GNU ld takes rustc's `.def` and links in seconds.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The cargo profile of the FMU's library (Cargo.toml: fat LTO, one codegen unit, stripped,
/// unwinding kept for the FFI layer's catch_unwind).
pub const PROFILE: &str = "fmu-lib";
/// The portable Linux build's target: x86_64 Linux against glibc 2.17, the manylinux2014
/// floor (RHEL/CentOS 7, Debian 8, Ubuntu 14.04 and every later one). cargo-zigbuild links
/// with `zig cc` against glibc 2.17's symbol versions; the output lands in
/// `target/x86_64-unknown-linux-gnu/`, apart from the host builds.
const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";
const PORTABLE_TRIPLE: &str = "x86_64-unknown-linux-gnu";
/// The Windows build's target: MinGW-w64's ABI. Rust links MinGW's own runtime (libgcc's
/// unwinder included) statically, so the DLL needs only Windows' system DLLs.
pub const WINDOWS_TRIPLE: &str = "x86_64-pc-windows-gnu";
/// The linker rustc calls for [`WINDOWS_TRIPLE`] on a Linux host (its default there), and the
/// Debian package that has it.
const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";
const MINGW_PACKAGE: &str = "gcc-mingw-w64-x86-64-win32";
/// The macOS slices and their deployment targets (the oldest macOS each loads on: Rust's own
/// floors for the two targets).
pub const DARWIN_SLICES: [(&str, &str); 2] = [
    ("x86_64-apple-darwin", "10.12"),
    ("aarch64-apple-darwin", "11.0"),
];
/// Set (to anything but 0 or empty) to skip the portable build and use the host's toolchain.
const HOST_BUILD_VAR: &str = "LAMFIN_FMU_HOST_BUILD";
/// What a user runs to get the portable and cross builds' tools (inside the repository, and
/// the rustup targets).
pub const INSTALL_HINT: &str = "bash scripts/install-fmu-tools.sh";

/// One binary of the FMUs: where it is, its FMI platform folder and how it was made.
pub struct Library {
    pub path: PathBuf,
    /// The FMI 2.0 platform folder (`linux64`, `win64`, `darwin64`).
    pub platform: &'static str,
    /// How it was built (for build-info.txt).
    pub built_by: String,
    /// Where it loads.
    pub loads_on: String,
    /// How the project's tests check it.
    pub tested: &'static str,
    /// The FMI 3.0 platform folders (`x86_64-linux`, ...) and the file each gets: the same
    /// library, a thin slice of it for each macOS architecture.
    pub fmi3: Vec<(String, PathBuf)>,
}

impl Library {
    /// The name of the library in the FMU of `id`: `binaries/<platform>/<id>.<ext>`.
    pub fn fmu_name(&self, id: &str) -> String {
        format!(
            "binaries/{}/{id}.{}",
            self.platform,
            extension(self.platform)
        )
    }

    /// The FMU entry `(binaries/<platform>/<id>.<ext>, bytes)`.
    pub fn entry(&self, id: &str) -> Result<(String, Vec<u8>), String> {
        let bytes =
            std::fs::read(&self.path).map_err(|e| format!("{}: {e}", self.path.display()))?;
        Ok((self.fmu_name(id), bytes))
    }

    /// The names of the library in the FMI 3.0 FMU of `id`: `binaries/<arch>-<os>/<id>.<ext>`.
    pub fn fmi3_names(&self, id: &str) -> Vec<String> {
        self.fmi3
            .iter()
            .map(|(folder, _)| format!("binaries/{folder}/{id}.{}", extension(self.platform)))
            .collect()
    }

    /// The FMI 3.0 FMU's entries of this library.
    pub fn fmi3_entries(&self, id: &str) -> Result<Vec<(String, Vec<u8>)>, String> {
        self.fmi3_names(id)
            .into_iter()
            .zip(&self.fmi3)
            .map(|(name, (_, path))| {
                let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
                Ok((name, bytes))
            })
            .collect()
    }
}

/// A platform left out of the FMUs: why, and the command that brings what it lacks.
pub struct Missing {
    pub platform: &'static str,
    pub why: String,
    pub remedy: String,
}

impl Missing {
    /// `why; install with: remedy`, as every report of a missing platform says it.
    pub fn note(&self) -> String {
        format!("{}; install with: {}", self.why, self.remedy)
    }
}

/// Every binary built, and the platforms left out.
pub struct Builds {
    pub libs: Vec<Library>,
    pub missing: Vec<Missing>,
}

impl Builds {
    /// The FMU's `documentation/build-info.txt` for model `id`: each binary, how it was built
    /// and where it loads; then the platforms it lacks.
    pub fn info(&self, id: &str) -> String {
        self.describe(|l| l.fmu_name(id))
    }

    /// [`Self::info`] for the FMI 3.0 FMU of `id` (its platform folders).
    pub fn info_fmi3(&self, id: &str) -> String {
        self.describe(|l| l.fmi3_names(id).join(", "))
    }

    fn describe(&self, names: impl Fn(&Library) -> String) -> String {
        let mut s = String::new();
        for l in &self.libs {
            s.push_str(&format!(
                "{}\nbuilt by: {}\nloads on: {}\ntested: {}\n",
                names(l),
                l.built_by,
                l.loads_on,
                l.tested
            ));
        }
        for m in &self.missing {
            s.push_str(&format!("not in this FMU: {} ({})\n", m.platform, m.note()));
        }
        s
    }
}

/// The file extension of a platform's shared library.
pub fn extension(platform: &str) -> &'static str {
    match platform {
        "win64" | "win32" => "dll",
        "darwin64" | "darwin32" => "dylib",
        _ => "so",
    }
}

/// The portable build's tools, as found: cargo-zigbuild and a zig for it.
struct ZigTools {
    zigbuild: PathBuf,
    zigbuild_version: String,
    /// A Python with the `ziglang` package (`python -m ziglang`), which cargo-zigbuild prefers;
    /// None: a `zig` executable.
    python: Option<PathBuf>,
    zig_version: String,
}

/// Builds the binaries (one build per platform serves every model and refinement).
///
/// The first is this machine's platform. On an x86_64 Linux host with the tools at hand it is
/// the portable build, `cargo-zigbuild zigbuild --target x86_64-unknown-linux-gnu.2.17`, so
/// that the FMU loads on any Linux with glibc 2.17 or newer (a host build needs glibc 2.35 when
/// made on Debian 12). cargo-zigbuild is looked for in `target/tools/bin` (where
/// `cargo install --locked --root target/tools cargo-zigbuild` puts it) and then on PATH; zig in
/// the `ziglang` package of `./venv`, then `python3 -m ziglang`, then `zig` on PATH (the order
/// cargo-zigbuild itself follows: `CARGO_ZIGBUILD_PYTHON_PATH` and `CARGO_ZIGBUILD_ZIG_PATH`
/// are honoured). Their caches go to `target/tools/cache`, not the user's home. Otherwise, or
/// with `LAMFIN_FMU_HOST_BUILD=1`, it is a plain `cargo build` for the host, in the host's FMI
/// platform folder: an FMU for machines like this one.
///
/// Then, on x86_64 Linux (after either Linux build), the Windows and macOS builds
/// ([`build_windows`], [`build_darwin`]), each with its own tools.
pub fn build_all(root: &Path, target: &Path) -> Result<Builds, String> {
    let rustc = command_version(Command::new(rustc_program()).arg("-V"))
        .unwrap_or_else(|| "rustc (version unknown)".into());
    let tools = match std::env::var(HOST_BUILD_VAR) {
        Ok(v) if !v.is_empty() && v != "0" => Err(format!("{HOST_BUILD_VAR}={v} is set")),
        _ => find_zig_tools(root),
    };
    let mut builds = Builds {
        libs: Vec::new(),
        missing: Vec::new(),
    };
    let host = match &tools {
        Ok(z) => timed("linux64", || build_portable(root, target, z))?,
        Err(why) => timed("host", || build_host(root, target, why))?,
    };
    let host_platform = host.platform;
    builds.libs.push(host);
    if !(host_platform == "linux64" && cfg!(all(target_os = "linux", target_arch = "x86_64"))) {
        for platform in ["win64", "darwin64"] {
            builds.missing.push(Missing {
                platform,
                why: "the cross builds are made on x86_64 Linux hosts".into(),
                remedy: "build the FMU on x86_64 Linux".into(),
            });
        }
        return finish(builds, &rustc);
    }
    let sysroot = command_version(Command::new(rustc_program()).args(["--print", "sysroot"]))
        .map(PathBuf::from);
    // The rustup targets that are not installed (their standard library is not in the sysroot).
    let lacking = |triples: &[&str]| -> Option<String> {
        let absent: Vec<&str> = triples
            .iter()
            .copied()
            .filter(|t| {
                !sysroot
                    .as_ref()
                    .is_some_and(|s| s.join("lib/rustlib").join(t).join("lib").is_dir())
            })
            .collect();
        (!absent.is_empty()).then(|| format!("no rustup target {}", absent.join(", ")))
    };
    let mingw = command_version(Command::new(MINGW_GCC).arg("--version"));
    let triples: Vec<&str> = DARWIN_SLICES.iter().map(|(t, _)| *t).collect();
    let python = tools.as_ref().ok().and_then(|z| z.python.clone());
    let darwin_tools = (lacking(&triples), libsystem_tbd(root, python));
    // The macOS slices build in a second lane, beside the Windows build: most of a fat-LTO
    // build is one thread (the crate's one codegen unit and its LTO), so two lanes keep both
    // cores busy. The lane has its own target directory (cargo locks one per build), at the
    // cost of building the host's proc-macros twice.
    let darwin_target = target.join("darwin-lane");
    let (windows, darwin) = std::thread::scope(|s| {
        let darwin = s.spawn(|| match &darwin_tools {
            (None, Some(tbd)) => Some(timed("darwin64", || {
                build_darwin(root, &darwin_target, tbd)
            })),
            _ => None,
        });
        let windows = match (lacking(&[WINDOWS_TRIPLE]), mingw) {
            (None, Some(gcc)) => Ok(timed("win64", || build_windows(root, target, &gcc))),
            (Some(why), _) => Err(Missing {
                platform: "win64",
                why,
                remedy: INSTALL_HINT.into(),
            }),
            (None, None) => Err(Missing {
                platform: "win64",
                why: format!("no {MINGW_GCC}, the MinGW-w64 linker"),
                remedy: format!("apt-get install {MINGW_PACKAGE}"),
            }),
        };
        let darwin = darwin
            .join()
            .unwrap_or_else(|_| Some(Err("the macOS build panicked".into())));
        (windows, darwin)
    });
    match windows {
        Ok(lib) => builds.libs.push(lib?),
        Err(missing) => builds.missing.push(missing),
    }
    match darwin {
        Some(lib) => builds.libs.push(lib?),
        None => {
            let (absent, tbd) = darwin_tools;
            let mut why: Vec<String> = absent.into_iter().collect();
            if tbd.is_none() {
                why.push("no libSystem.tbd (the ziglang package's lib/libc/darwin)".into());
            }
            builds.missing.push(Missing {
                platform: "darwin64",
                why: why.join("; "),
                remedy: INSTALL_HINT.into(),
            });
        }
    }
    finish(builds, &rustc)
}

/// Checks that every binary is there, adds the compiler to their build notes and says what
/// was built and what is missing.
fn finish(mut builds: Builds, rustc: &str) -> Result<Builds, String> {
    for l in &mut builds.libs {
        if !l.path.is_file() {
            return Err(format!("{} was not built", l.path.display()));
        }
        l.built_by = format!("{}, cargo profile {PROFILE}, {rustc}", l.built_by);
    }
    for l in &builds.libs {
        println!(
            "fmu-build: built {} ({} bytes) as {}",
            l.path.display(),
            std::fs::metadata(&l.path).map_or(0, |m| m.len()),
            l.fmu_name("<id>")
        );
    }
    if !builds.missing.is_empty() {
        let names: Vec<String> = builds
            .missing
            .iter()
            .map(|m| format!("{} ({})", m.platform, m.note()))
            .collect();
        println!("fmu-build: MISSING PLATFORMS: {}", names.join(", "));
    }
    Ok(builds)
}

/// Runs one platform's build and says how long it took.
fn timed<T>(what: &str, f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    let start = Instant::now();
    let r = f();
    if r.is_ok() {
        println!(
            "fmu-build: the {what} build took {:.1} s",
            start.elapsed().as_secs_f64()
        );
    }
    r
}

fn rustc_program() -> String {
    std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into())
}

/// A `cargo` command: the cargo running fmu-build (`CARGO`), else the one on PATH.
fn cargo_command() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

/// A cargo-zigbuild command with the zig it found and its caches inside the repository's
/// target/, unless the user chose others.
fn zigbuild_command(root: &Path, z: &ZigTools) -> Command {
    let mut c = Command::new(&z.zigbuild);
    c.arg("zigbuild");
    if let Some(py) = &z.python {
        c.env("CARGO_ZIGBUILD_PYTHON_PATH", py);
    }
    let cache = root.join("target").join("tools").join("cache");
    for (var, dir) in [
        ("CARGO_ZIGBUILD_CACHE_DIR", "cargo-zigbuild"),
        ("ZIG_GLOBAL_CACHE_DIR", "zig"),
    ] {
        if std::env::var_os(var).is_none() {
            c.env(var, cache.join(dir));
        }
    }
    c
}

/// `cargo-zigbuild 0.25.0 with zig 0.17.1 (PyPI ziglang)`, for build-info.txt (no path of the
/// build machine).
fn zig_how(z: &ZigTools) -> String {
    let zig = match &z.python {
        Some(_) => format!("zig {} (PyPI ziglang)", z.zig_version),
        None => format!("zig {}", z.zig_version),
    };
    format!("{} with {zig}", z.zigbuild_version)
}

/// The portable build: cargo-zigbuild for x86_64 Linux with glibc 2.17.
fn build_portable(root: &Path, target: &Path, z: &ZigTools) -> Result<Library, String> {
    let found = match &z.python {
        Some(py) => format!("{} -m ziglang", py.display()),
        None => "zig on PATH".into(),
    };
    let how = format!("{}, --target {PORTABLE_TARGET}", zig_how(z));
    println!(
        "fmu-build: portable build of the library: {how}, profile {PROFILE} ({}, {found})",
        z.zigbuild.display()
    );
    let mut c = zigbuild_command(root, z);
    c.args(["--target", PORTABLE_TARGET]);
    run_build(c, root, target).map_err(|e| {
        format!(
            "{e}\n  (the portable build failed; {HOST_BUILD_VAR}=1 builds for this machine only)"
        )
    })?;
    let path = target
        .join(PORTABLE_TRIPLE)
        .join(PROFILE)
        .join("liblamfin.so");
    Ok(Library {
        fmi3: vec![("x86_64-linux".into(), path.clone())],
        path,
        platform: "linux64",
        built_by: how,
        loads_on: "Linux x86_64 with glibc 2.17 or newer (manylinux2014: RHEL/CentOS 7, \
                   Debian 8, Ubuntu 14.04 and later)"
            .into(),
        tested: "run by the project's tests (Rust and fmpy) on Linux",
    })
}

/// The Windows build: `cargo build --target x86_64-pc-windows-gnu`, linked by MinGW-w64's gcc
/// (`gcc`: its version line), which takes rustc's `.def` list of the cdylib's exports.
fn build_windows(root: &Path, target: &Path, gcc: &str) -> Result<Library, String> {
    let how = format!("cargo build --target {WINDOWS_TRIPLE}, linked by {gcc}");
    println!("fmu-build: Windows build of the library: {how}, profile {PROFILE}");
    let mut c = cargo_command();
    c.arg("build").args(["--target", WINDOWS_TRIPLE]);
    run_build(c, root, target).map_err(|e| format!("{e} (the win64 build)"))?;
    let path = target.join(WINDOWS_TRIPLE).join(PROFILE).join("lamfin.dll");
    Ok(Library {
        fmi3: vec![("x86_64-windows".into(), path.clone())],
        path,
        platform: "win64",
        built_by: how,
        loads_on: "Windows 10 or later, x86-64 (system DLLs only: KERNEL32, ntdll, msvcrt, \
                   bcryptprimitives, WS2_32, USERENV, api-ms-win-core-synch)"
            .into(),
        tested: "run under wine by the project's tests (tests/fmu_win64.rs), its results \
                 compared with the Linux binary's; its exports and imports checked \
                 (tests/fmu_binary.rs)",
    })
}

/// The macOS build: the two slices of [`DARWIN_SLICES`], each linked by rust-lld with its own
/// deployment target against the `libSystem` stub `tbd`, then joined into one universal file
/// (`target/universal-apple-darwin/fmu-lib/liblamfin.dylib`).
fn build_darwin(root: &Path, target: &Path, tbd: &Path) -> Result<Library, String> {
    let sdk = target.join("tools").join("macos-sdk");
    write_sdk(tbd, &sdk)?;
    let mut slices = Vec::new();
    let mut fmi3 = Vec::new();
    for (triple, floor) in DARWIN_SLICES {
        println!(
            "fmu-build: macOS build of the library: --target {triple}, rust-lld (ld64.lld), \
             MACOSX_DEPLOYMENT_TARGET={floor}, profile {PROFILE}"
        );
        let env_name = triple.to_uppercase().replace('-', "_");
        let mut c = cargo_command();
        c.arg("build")
            .args(["--target", triple])
            .env(format!("CARGO_TARGET_{env_name}_LINKER"), "rust-lld")
            .env(
                format!("CARGO_TARGET_{env_name}_RUSTFLAGS"),
                "-Clinker-flavor=ld64.lld",
            )
            .env("SDKROOT", &sdk)
            .env("MACOSX_DEPLOYMENT_TARGET", floor);
        run_build(c, root, target).map_err(|e| format!("{e} (the {triple} slice)"))?;
        let path = target.join(triple).join(PROFILE).join("liblamfin.dylib");
        slices.push(std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?);
        let arch = triple.split('-').next().unwrap_or(triple);
        fmi3.push((format!("{arch}-darwin"), path));
    }
    let [(x86, x86_floor), (arm, arm_floor)] = DARWIN_SLICES;
    let fat = universal(&slices)?;
    let dir = target.join("universal-apple-darwin").join(PROFILE);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let path = dir.join("liblamfin.dylib");
    std::fs::write(&path, fat).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Library {
        path,
        fmi3,
        platform: "darwin64",
        built_by: format!(
            "cargo build with rust-lld (ld64.lld) for {x86} (MACOSX_DEPLOYMENT_TARGET={x86_floor}) \
             and {arm} ({arm_floor}, signed ad hoc), joined into one universal file by fmu-build"
        ),
        loads_on: format!(
            "macOS {x86_floor} or later on Intel, macOS {arm_floor} or later on Apple silicon \
             (links only /usr/lib/libSystem.B.dylib)"
        ),
        tested: "built and inspected by the project's tests (tests/fmu_binary.rs: both slices, \
                 the exports, the linked libraries, the arm64 signature, the deployment \
                 targets), not run: the tests have no macOS machine",
    })
}

/// The `libSystem` stub of the ziglang package: that of the Python the portable build uses
/// (`python`), else of `./venv`'s or `python3`'s.
fn libsystem_tbd(root: &Path, python: Option<PathBuf>) -> Option<PathBuf> {
    let candidates = python
        .into_iter()
        .chain([root.join("venv/bin/python"), PathBuf::from("python3")]);
    candidates.into_iter().find_map(|py| {
        let dir = command_version(Command::new(py).args([
            "-c",
            "import ziglang, os; print(os.path.dirname(ziglang.__file__))",
        ]))?;
        let tbd = Path::new(&dir).join("lib/libc/darwin/libSystem.tbd");
        tbd.is_file().then_some(tbd)
    })
}

/// A minimal macOS SDK for rust-lld in `sdk`: `usr/lib/libSystem.tbd` (and `libc.tbd`,
/// `libm.tbd`, which name the same library, as in Apple's SDK) from zig's stub, with the
/// target lists rewritten by [`tbd_for_lld`].
fn write_sdk(tbd: &Path, sdk: &Path) -> Result<(), String> {
    let text = std::fs::read_to_string(tbd).map_err(|e| format!("{}: {e}", tbd.display()))?;
    let text = tbd_for_lld(&text);
    let lib = sdk.join("usr").join("lib");
    std::fs::create_dir_all(&lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    for name in ["libSystem.tbd", "libc.tbd", "libm.tbd"] {
        let path = lib.join(name);
        std::fs::write(&path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

/// zig's `libSystem.tbd` as LLVM's TAPI reader takes it: zig merges the stubs of every Apple
/// target into one file, whose target lists name `arm64e.x1-*` (which LLVM's reader refuses
/// as malformed) and `arm64e-macos` but not plain `arm64-macos` (which the arm64 slice links
/// for). In each flow list `[ ... ]` of targets (`-macos`, `-maccatalyst`), the `arm64e.x1` entries
/// are dropped and `arm64-macos` is added beside `arm64e-macos`; nothing else changes.
pub fn tbd_for_lld(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 4096);
    let mut rest = text;
    while let Some(open) = rest.find('[') {
        let Some(len) = rest[open..].find(']') else {
            break;
        };
        let list = &rest[open + 1..open + len];
        out.push_str(&rest[..=open]);
        let is_targets = list
            .split(',')
            .map(str::trim)
            .any(|s| s.ends_with("-macos") || s.ends_with("-maccatalyst"));
        if is_targets && !list.contains('\'') {
            let mut items: Vec<&str> = list
                .split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty() && !s.starts_with("arm64e.x1-"))
                .collect();
            if let Some(at) = items.iter().position(|s| *s == "arm64e-macos") {
                if !items.contains(&"arm64-macos") {
                    items.insert(at, "arm64-macos");
                }
            }
            out.push(' ');
            out.push_str(&items.join(", "));
            out.push(' ');
        } else {
            out.push_str(list);
        }
        out.push(']');
        rest = &rest[open + len + 1..];
    }
    out.push_str(rest);
    out
}

/// One universal ("fat") Mach-O file of thin slices: the big-endian fat header, one
/// `fat_arch` entry a slice (its CPU type and subtype read from the slice's own header), and
/// each slice at an offset aligned to 2^14 bytes (the page size of arm64 macOS, and a
/// multiple of x86_64's 2^12), as Apple's `lipo` lays them out.
pub fn universal(slices: &[Vec<u8>]) -> Result<Vec<u8>, String> {
    const FAT_MAGIC: u32 = 0xcafe_babe;
    const MH_MAGIC_64: u32 = 0xfeed_facf;
    const ALIGN: u32 = 14;
    let n = u32::try_from(slices.len()).map_err(|_| "too many slices")?;
    let mut out = Vec::new();
    out.extend(FAT_MAGIC.to_be_bytes());
    out.extend(n.to_be_bytes());
    let mut offset = (8 + 20 * slices.len()) as u64;
    let mut layout = Vec::new();
    for (k, s) in slices.iter().enumerate() {
        let word = |at: usize| {
            s.get(at..at + 4)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        };
        if word(0) != Some(MH_MAGIC_64) {
            return Err(format!(
                "slice {k} is not a 64-bit little-endian Mach-O file"
            ));
        }
        let (cputype, cpusubtype) = (word(4).unwrap_or(0), word(8).unwrap_or(0));
        offset = offset.div_ceil(1 << ALIGN) << ALIGN;
        let off = u32::try_from(offset).map_err(|_| "universal file over 4 GiB")?;
        let size = u32::try_from(s.len()).map_err(|_| "slice over 4 GiB")?;
        for v in [cputype, cpusubtype, off, size, ALIGN] {
            out.extend(v.to_be_bytes());
        }
        layout.push(offset as usize);
        offset += s.len() as u64;
    }
    for (s, at) in slices.iter().zip(layout) {
        out.resize(at, 0);
        out.extend_from_slice(s);
    }
    Ok(out)
}

/// The host build: plain `cargo build`, for machines like this one; `why` the portable one
/// was not made.
fn build_host(root: &Path, target: &Path, why: &str) -> Result<Library, String> {
    let platform = host_platform()?;
    println!(
        "fmu-build: HOST build of the library (cargo build, profile {PROFILE}, for {platform} \
         machines like this one; not the portable glibc 2.17 build): {why}"
    );
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        println!("  for the portable build and the Windows and macOS ones: {INSTALL_HINT}");
    }
    let mut c = cargo_command();
    c.arg("build");
    run_build(c, root, target)?;
    let name = format!(
        "{}lamfin{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    // On Linux the floor is this machine's glibc (a symbol may bind to its newest version).
    let libc = command_version(Command::new("getconf").arg("GNU_LIBC_VERSION"))
        .map(|v| format!(" ({v})"))
        .unwrap_or_default();
    let path = target.join(PROFILE).join(name);
    let os = match std::env::consts::OS {
        "macos" => "darwin",
        os => os,
    };
    Ok(Library {
        fmi3: vec![(format!("{}-{os}", std::env::consts::ARCH), path.clone())],
        path,
        platform,
        built_by: format!("cargo build for the host ({platform}; the host fallback: {why})"),
        loads_on: format!(
            "{platform} machines with this build machine's system libraries{libc} or newer; \
             not the portable glibc 2.17 build"
        ),
        tested: "where the project's tests run on the machine that built it",
    })
}

/// Runs one build of the library (`cargo build` or `cargo-zigbuild zigbuild`, already given its
/// subcommand and target) in the `fmu-lib` profile.
fn run_build(mut c: Command, root: &Path, target: &Path) -> Result<(), String> {
    let program = c.get_program().to_string_lossy().into_owned();
    let status = c
        .current_dir(root)
        .args([
            "--profile",
            PROFILE,
            "--lib",
            "-p",
            "lamfin",
            "--target-dir",
        ])
        .arg(target)
        .status()
        .map_err(|e| format!("cannot run {program}: {e}"))?;
    if !status.success() {
        return Err(format!(
            "{program}: the build of the library failed ({status})"
        ));
    }
    Ok(())
}

/// The FMI 2.0 platform folder of the host (`binaries/<platform>/`), for the host build.
fn host_platform() -> Result<&'static str, String> {
    let bits64 = cfg!(target_pointer_width = "64");
    Ok(match std::env::consts::OS {
        "linux" if bits64 => "linux64",
        "linux" => "linux32",
        "macos" if bits64 => "darwin64",
        "macos" => "darwin32",
        "windows" if bits64 => "win64",
        "windows" => "win32",
        os => {
            return Err(format!(
                "FMI 2.0 defines binaries for Linux, macOS and Windows only, not {os}"
            ))
        }
    })
}

/// cargo-zigbuild and a zig for the portable build, or why there are none.
fn find_zig_tools(root: &Path) -> Result<ZigTools, String> {
    if !cfg!(all(
        target_os = "linux",
        target_arch = "x86_64",
        target_env = "gnu"
    )) {
        return Err("the portable build is made on x86_64 Linux (glibc) hosts only".into());
    }
    let local = root.join("target/tools/bin/cargo-zigbuild");
    let (zigbuild, zigbuild_version) = [local.clone(), PathBuf::from("cargo-zigbuild")]
        .into_iter()
        .find_map(|p| {
            Some((
                p.clone(),
                command_version(Command::new(p).arg("--version"))?,
            ))
        })
        .ok_or(format!(
            "cargo-zigbuild not found (neither {} nor on PATH)",
            local.display()
        ))?;
    let pythons = match std::env::var_os("CARGO_ZIGBUILD_PYTHON_PATH") {
        Some(p) => vec![PathBuf::from(p)],
        None => vec![root.join("venv/bin/python"), PathBuf::from("python3")],
    };
    let tried: Vec<String> = pythons.iter().map(|p| p.display().to_string()).collect();
    for py in pythons {
        if let Some(v) = command_version(Command::new(&py).args(["-m", "ziglang", "version"])) {
            return Ok(ZigTools {
                zigbuild,
                zigbuild_version,
                python: Some(py),
                zig_version: v,
            });
        }
    }
    let zig = std::env::var_os("CARGO_ZIGBUILD_ZIG_PATH").unwrap_or_else(|| "zig".into());
    let zig_version = command_version(Command::new(&zig).arg("version")).ok_or(format!(
        "zig not found (no ziglang package for {}; no {} on PATH)",
        tried.join(" or "),
        zig.to_string_lossy()
    ))?;
    Ok(ZigTools {
        zigbuild,
        zigbuild_version,
        python: None,
        zig_version,
    })
}

/// The first line a version query prints, if the program runs and succeeds.
fn command_version(c: &mut Command) -> Option<String> {
    let out = c
        .stdin(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    let text = String::from_utf8(out.stdout).ok()?;
    let line = text.lines().next()?.trim();
    (out.status.success() && !line.is_empty()).then(|| line.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tbd_target_lists_drop_arm64e_x1_and_gain_arm64() {
        let text = "targets: [ x86_64-macos, arm64e-macos, arm64e.x1-macos ]\n\
                    - targets: [ x86_64-maccatalyst, arm64e.x1-maccatalyst ]\n\
                    - targets: [ x86_64-macos, arm64-macos, arm64e-macos ]\n\
                    symbols: [ _a, 'R8$_b', _arm64e-macos_c ]\n\
                    re: [ '/usr/lib/x-macos.dylib' ]\nend [ open";
        let want = "targets: [ x86_64-macos, arm64-macos, arm64e-macos ]\n\
                    - targets: [ x86_64-maccatalyst ]\n\
                    - targets: [ x86_64-macos, arm64-macos, arm64e-macos ]\n\
                    symbols: [ _a, 'R8$_b', _arm64e-macos_c ]\n\
                    re: [ '/usr/lib/x-macos.dylib' ]\nend [ open";
        assert_eq!(tbd_for_lld(text), want);
        // A symbol list (no target in it) keeps its layout to the byte.
        let symbols = "symbols:  [ _x,\n   _y ]";
        assert_eq!(tbd_for_lld(symbols), symbols);
        assert_eq!(tbd_for_lld("no lists"), "no lists");
    }

    /// A thin 64-bit Mach-O header of CPU `cputype`/`subtype`, padded to `len` bytes.
    fn slice(cputype: u32, subtype: u32, len: usize, fill: u8) -> Vec<u8> {
        let mut s = Vec::new();
        for w in [0xfeed_facf_u32, cputype, subtype] {
            s.extend(w.to_le_bytes());
        }
        s.resize(len, fill);
        s
    }

    fn be(b: &[u8], at: usize) -> u32 {
        u32::from_be_bytes(b[at..at + 4].try_into().unwrap())
    }

    #[test]
    fn universal_file_has_a_fat_header_and_aligned_slices() {
        let x86 = slice(0x0100_0007, 3, 20_000, 0xaa);
        let arm = slice(0x0100_000c, 0, 5_000, 0xbb);
        let fat = universal(&[x86.clone(), arm.clone()]).unwrap();
        assert_eq!(be(&fat, 0), 0xcafe_babe);
        assert_eq!(be(&fat, 4), 2);
        let mut end = 0;
        for (k, (s, cpu, sub)) in [(&x86, 0x0100_0007, 3), (&arm, 0x0100_000c, 0)]
            .into_iter()
            .enumerate()
        {
            let e = 8 + 20 * k;
            assert_eq!(
                (be(&fat, e), be(&fat, e + 4)),
                (cpu, sub),
                "slice {k}'s CPU"
            );
            let (off, size) = (be(&fat, e + 8) as usize, be(&fat, e + 12) as usize);
            assert_eq!(be(&fat, e + 16), 14, "alignment 2^14");
            assert_eq!(off % (1 << 14), 0, "slice {k} at {off}");
            assert!(off >= end, "slice {k} overlaps the one before");
            assert_eq!(size, s.len());
            assert_eq!(&fat[off..off + size], &s[..]);
            end = off + size;
        }
        assert_eq!(fat.len(), end, "nothing after the last slice");
        assert_eq!(
            be(&fat, 8 + 8),
            1 << 14,
            "the first slice on the first aligned offset"
        );
        assert_eq!(
            be(&fat, 28 + 8),
            3 << 14,
            "the second at the next aligned offset"
        );
    }

    #[test]
    fn universal_file_puts_the_first_slice_past_the_fat_header() {
        // 820 entries of 20 bytes and the 8 of the header pass 2^14 bytes: the first slice
        // goes to the next aligned offset, and none overlaps the header.
        let slices = vec![slice(0x0100_0007, 3, 12, 1); 820];
        let fat = universal(&slices).unwrap();
        assert_eq!(be(&fat, 16), 2 << 14);
        assert_eq!(be(&fat, 36), 3 << 14);
        assert_eq!(fat.len(), (821 << 14) + 12);
    }

    #[test]
    fn universal_file_refuses_what_is_not_a_thin_mach_o_slice() {
        let mut not_macho = slice(7, 3, 64, 0);
        not_macho[0] = 0;
        assert!(universal(&[not_macho]).unwrap_err().contains("slice 0"));
        assert!(universal(&[vec![0xcf, 0xfa]]).is_err());
    }

    #[test]
    fn builds_info_names_each_binary_and_each_missing_platform() {
        let builds = Builds {
            libs: vec![Library {
                path: PathBuf::from("x.dll"),
                platform: "win64",
                built_by: "zig".into(),
                loads_on: "Windows 10".into(),
                tested: "under wine",
                fmi3: vec![("x86_64-windows".into(), PathBuf::from("x.dll"))],
            }],
            missing: vec![Missing {
                platform: "darwin64",
                why: "no rustup target".into(),
                remedy: "bash x.sh".into(),
            }],
        };
        assert_eq!(
            builds.info("Hull"),
            format!(
                "binaries/win64/Hull.dll\nbuilt by: zig\nloads on: Windows 10\ntested: under \
                 wine\nnot in this FMU: darwin64 (no rustup target; install with: bash x.sh)\n"
            )
        );
        assert!(
            builds
                .info_fmi3("Hull")
                .starts_with("binaries/x86_64-windows/Hull.dll\nbuilt by: zig\n"),
            "{}",
            builds.info_fmi3("Hull")
        );
        assert_eq!(extension("darwin64"), "dylib");
        assert_eq!(extension("win64"), "dll");
        assert_eq!(extension("win32"), "dll");
        assert_eq!(extension("darwin32"), "dylib");
        assert_eq!(extension("linux64"), "so");
    }
}
