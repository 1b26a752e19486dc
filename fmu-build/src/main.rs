//! fmu-build: packages the lamfin library as FMI 2.0 FMUs (xtask style): LaminatedFin, and
//! the Servo and Hull to swim with it.
//!
//! `cargo run --release -p fmu-build [-- --refine m --out PATH]`
//!
//! 1. builds the cdylib in the `fmu-lib` profile (stripped, fat LTO), against glibc 2.17 with
//!    cargo-zigbuild when its tools are there, else for the host (see [`build_library`]): one
//!    build for every m, so the FMUs of all refinements carry byte-identical binaries and
//!    building another m compiles nothing;
//! 2. renders modelDescription.xml from the variable table of m (the same code the library
//!    uses for its GUID);
//! 3. writes `target/fmu/LaminatedFin.fmu` (`LaminatedFin_m<m>.fmu` for m > 1): the binary as
//!    `binaries/linux64/LaminatedFin.so` (a host build: the host's platform folder and
//!    extension), `documentation/build-info.txt` (which build it is), modelDescription.xml, a generated
//!    `documentation/index.html` with its picture `documentation/model.png`, the icon `model.png`
//!    (the fin and film at rest), and `resources/` with `refinement.json` (`{"refine": m}`: the
//!    library reads m from it at fmi2Instantiate and checks it against the GUID, see
//!    `lamfin::fmi2::models::fin::refinement`) and the chapter's three films as parameter JSON files;
//! 4. writes the FMI Cross-Check reference next to it: `LaminatedFin_in.csv` (a torque input),
//!    `LaminatedFin_ref.csv` (the library's CS-style run) and `LaminatedFin_ref.opt`;
//! 5. writes `Servo.fmu` and `Hull.fmu` next to it, the same library under their model
//!    identifiers, with their own modelDescription.xml and documentation page.

mod crosscheck;
mod docs;
mod icon;

use lamfin::experiment::CHAPTER_FILMS_GFCM2;
use lamfin::fmi2::model_description::render;
use lamfin::fmi2::models::fin::refinement::{resource_json, MAX_REFINE, RESOURCE_FILE};
use lamfin::fmi2::models::fin::{FinTable as Table, MODEL_IDENTIFIER};
use lamfin::fmi2::models::{hull, servo};
use lamfin::model::Params;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

const USAGE: &str = "usage: cargo run --release -p fmu-build [-- --refine M] [--out PATH]

  --refine M   film refinement m (every 5 mm link split in m; 2*20*m+1 joints); default 1
  --out PATH   where to write the .fmu; default target/fmu/LaminatedFin.fmu
               (target/fmu/LaminatedFin_m<M>.fmu for M > 1)";

struct Options {
    refine: usize,
    out: Option<PathBuf>,
}

fn main() -> ExitCode {
    match try_main() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-build: {e}");
            ExitCode::FAILURE
        }
    }
}

fn parse_args() -> Result<Options, String> {
    let mut o = Options {
        refine: 1,
        out: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--refine" => {
                let v = args.next().ok_or("--refine needs a value")?;
                o.refine = v
                    .parse()
                    .ok()
                    .filter(|&m: &usize| (1..=MAX_REFINE).contains(&m))
                    .ok_or(format!(
                        "--refine {v}: must be an integer from 1 to {MAX_REFINE}"
                    ))?;
            }
            "--out" => o.out = Some(args.next().ok_or("--out needs a path")?.into()),
            "-h" | "--help" => {
                println!("{USAGE}");
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument {other:?}\n{USAGE}")),
        }
    }
    Ok(o)
}

fn try_main() -> Result<(), String> {
    let opts = parse_args()?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("no workspace root")?
        .to_path_buf();
    let m = opts.refine;
    let lib = build_library(&root, &root.join("target"))?;
    let table = Table::new(m);
    let xml = render(&table);
    let out = opts.out.unwrap_or_else(|| {
        let name = if m == 1 {
            format!("{MODEL_IDENTIFIER}.fmu")
        } else {
            format!("{MODEL_IDENTIFIER}_m{m}.fmu")
        };
        root.join("target").join("fmu").join(name)
    });
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let binary = lib.entry(MODEL_IDENTIFIER)?;
    let page = docs::index_html(&table, &binary.0)?;
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.clone().into_bytes()),
        binary,
        ("documentation/index.html".into(), page.into_bytes()),
        // How the binary was built (portable or host build) and where it loads.
        (
            "documentation/build-info.txt".into(),
            lib.info(MODEL_IDENTIFIER).into_bytes(),
        ),
    ];
    // The icon importers show, at the root, and the same picture for the documentation page.
    let png = icon::model_png(m)?;
    entries.push(("documentation/model.png".into(), png.clone()));
    entries.push(("model.png".into(), png));
    entries.push((
        format!("resources/{RESOURCE_FILE}"),
        resource_json(m).into_bytes(),
    ));
    for ei in CHAPTER_FILMS_GFCM2 {
        entries.push((
            format!("resources/film_EI_{ei}_gfcm2.json"),
            (Params::with_ei_gfcm2(ei).to_json() + "\n").into_bytes(),
        ));
    }
    write_zip(&out, &entries)?;
    println!(
        "fmu-build: wrote {} (modelIdentifier {MODEL_IDENTIFIER}, refinement m = {m}, {} film joints, {} variables, {} states, {} event indicators)",
        out.display(),
        table.joints,
        table.vars.len(),
        table.n_states(),
        table.n_event_indicators()
    );
    for (name, data) in &entries {
        println!("  {:>9} bytes  {name}", data.len());
    }
    write_cross_check(&out, m)?;
    // The servo and the hull, from the same library, next to it.
    for b in [servo::table(), hull::table()] {
        let t = &b.table;
        let id = t.info.identifier;
        let path = out.with_file_name(format!("{id}.fmu"));
        let binary = lib.entry(id)?;
        let page = docs::small_index_html(t, &binary.0);
        let entries: Vec<(String, Vec<u8>)> = vec![
            ("modelDescription.xml".into(), render(t).into_bytes()),
            binary,
            ("documentation/index.html".into(), page.into_bytes()),
            (
                "documentation/build-info.txt".into(),
                lib.info(id).into_bytes(),
            ),
        ];
        write_zip(&path, &entries)?;
        println!(
            "fmu-build: wrote {} (modelIdentifier {id}, {} variables, {} states)",
            path.display(),
            t.vars.len(),
            t.n_states()
        );
    }
    Ok(())
}

/// The FMI Cross-Check reference files next to the FMU: `<stem>_in.csv`, `_ref.csv`, `_ref.opt`.
fn write_cross_check(fmu: &Path, m: usize) -> Result<(), String> {
    let stem = fmu
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or(format!("{}: no file name", fmu.display()))?;
    let files = crosscheck::reference(m)?;
    println!(
        "fmu-build: cross-check reference (FMU defaults, CS at {} s, {} to {} s, RelTol {}):",
        crosscheck::STEP_SIZE,
        crosscheck::START_TIME,
        crosscheck::STOP_TIME,
        crosscheck::REL_TOL
    );
    for (suffix, text) in [
        ("_in.csv", &files.input_csv),
        ("_ref.csv", &files.ref_csv),
        ("_ref.opt", &files.ref_opt),
    ] {
        let path = fmu.with_file_name(format!("{stem}{suffix}"));
        // As for the .fmu: a temporary of this process's own, then a rename.
        let tmp = fmu.with_file_name(format!("{stem}{suffix}.{}.tmp", std::process::id()));
        std::fs::write(&tmp, text)
            .and_then(|()| std::fs::rename(&tmp, &path))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        println!("  {:>9} bytes  {}", text.len(), path.display());
    }
    Ok(())
}

/// The cargo profile of the FMU's library (Cargo.toml: fat LTO, one codegen unit, stripped,
/// unwinding kept for the FFI layer's catch_unwind).
const PROFILE: &str = "fmu-lib";
/// The portable build's target: x86_64 Linux against glibc 2.17, the manylinux2014 floor
/// (RHEL/CentOS 7, Debian 8, Ubuntu 14.04 and every later one). cargo-zigbuild links with
/// `zig cc` against glibc 2.17's symbol versions; the output lands in
/// `target/x86_64-unknown-linux-gnu/`, apart from the host builds.
const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";
const PORTABLE_TRIPLE: &str = "x86_64-unknown-linux-gnu";
/// Set (to anything but 0 or empty) to skip the portable build and use the host's toolchain.
const HOST_BUILD_VAR: &str = "LAMFIN_FMU_HOST_BUILD";
/// What a user runs to get the portable build's tools into the repository (no root).
const INSTALL_HINT: &str =
    "bash scripts/install-fmu-tools.sh (cargo-zigbuild into target/tools, ziglang into ./venv)";

/// The FMUs' shared library as built (one for all three): where it is, its FMI platform
/// folder and how it was made.
struct Library {
    path: PathBuf,
    /// `binaries/<platform>`.
    platform_dir: String,
    /// How it was built and where it loads (for build-info.txt).
    built: String,
}

impl Library {
    /// The name of the library in the FMU of `id`: `binaries/<platform>/<id>.<ext>`.
    fn fmu_name(&self, id: &str) -> String {
        format!(
            "{}/{id}.{}",
            self.platform_dir,
            std::env::consts::DLL_EXTENSION
        )
    }

    /// The FMU entry `(binaries/<platform>/<id>.<ext>, bytes)`.
    fn entry(&self, id: &str) -> Result<(String, Vec<u8>), String> {
        let bytes =
            std::fs::read(&self.path).map_err(|e| format!("{}: {e}", self.path.display()))?;
        Ok((self.fmu_name(id), bytes))
    }

    /// The FMU's `documentation/build-info.txt`: the tool chain and where the binary loads.
    fn info(&self, id: &str) -> String {
        format!("{}\n{}", self.fmu_name(id), self.built)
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

/// Builds the cdylib (one build serves every refinement) and returns it.
///
/// The default, on an x86_64 Linux host with the tools at hand, is the portable build:
/// `cargo-zigbuild zigbuild --target x86_64-unknown-linux-gnu.2.17`, so that the FMU loads on
/// any Linux with glibc 2.17 or newer (a host build needs glibc 2.35 when made on Debian 12,
/// whose glibc is 2.36). cargo-zigbuild is looked for in `target/tools/bin` (where
/// `cargo install --locked --root target/tools cargo-zigbuild` puts it) and then on PATH; zig in
/// the `ziglang` package of `./venv`, then `python3 -m ziglang`, then `zig` on PATH (the order
/// cargo-zigbuild itself follows: `CARGO_ZIGBUILD_PYTHON_PATH` and `CARGO_ZIGBUILD_ZIG_PATH`
/// are honoured). Their caches go to `target/tools/cache`, not the user's home.
///
/// Otherwise, or with `LAMFIN_FMU_HOST_BUILD=1`, it is a plain `cargo build` for the host, in the
/// host's FMI platform folder and extension (linux64/.so, darwin64/.dylib, win64/.dll): an FMU
/// for machines like this one. Either way the profile is `fmu-lib`, and fmu-build says which
/// build it made, as does the FMU's `documentation/build-info.txt`. When the tools are there but
/// the portable build fails, that is an error, not a silent fallback to a less portable FMU.
fn build_library(root: &Path, target: &Path) -> Result<Library, String> {
    let rustc = command_version(
        Command::new(std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into())).arg("-V"),
    )
    .unwrap_or_else(|| "rustc (version unknown)".into());
    let tools = match std::env::var(HOST_BUILD_VAR) {
        Ok(v) if !v.is_empty() && v != "0" => Err(format!("{HOST_BUILD_VAR}={v} is set")),
        _ => find_zig_tools(root),
    };
    let Built {
        lib,
        platform,
        built_by,
        loads_on,
    } = match tools {
        Ok(z) => build_portable(root, target, &z)?,
        Err(why) => build_host(root, target, &why)?,
    };
    if !lib.is_file() {
        return Err(format!("{} was not built", lib.display()));
    }
    let library = Library {
        path: lib,
        platform_dir: format!("binaries/{platform}"),
        built: format!(
            "built by: {built_by}, cargo profile {PROFILE}, {rustc}\nloads on: {loads_on}\n"
        ),
    };
    println!(
        "fmu-build: built {} as {}",
        library.path.display(),
        library.fmu_name(MODEL_IDENTIFIER)
    );
    Ok(library)
}

/// What one build made: the library, its FMI platform folder, and for build-info.txt how it
/// was built and where it loads.
struct Built {
    lib: PathBuf,
    platform: &'static str,
    built_by: String,
    loads_on: String,
}

/// The portable build: cargo-zigbuild for x86_64 Linux with glibc 2.17.
fn build_portable(root: &Path, target: &Path, z: &ZigTools) -> Result<Built, String> {
    // The FMU's build-info names no path of the build machine; the output does.
    let (zig, found) = match &z.python {
        Some(py) => (
            format!("zig {} (PyPI ziglang)", z.zig_version),
            format!("{} -m ziglang", py.display()),
        ),
        None => (format!("zig {}", z.zig_version), "zig on PATH".into()),
    };
    let how = format!(
        "{} with {zig}, --target {PORTABLE_TARGET}",
        z.zigbuild_version
    );
    println!(
        "fmu-build: portable build of the library: {how}, profile {PROFILE} ({}, {found})",
        z.zigbuild.display()
    );
    let mut c = Command::new(&z.zigbuild);
    c.arg("zigbuild").args(["--target", PORTABLE_TARGET]);
    if let Some(py) = &z.python {
        c.env("CARGO_ZIGBUILD_PYTHON_PATH", py);
    }
    // Their caches inside the repository's target/, unless the user chose others.
    let cache = root.join("target").join("tools").join("cache");
    for (var, dir) in [
        ("CARGO_ZIGBUILD_CACHE_DIR", "cargo-zigbuild"),
        ("ZIG_GLOBAL_CACHE_DIR", "zig"),
    ] {
        if std::env::var_os(var).is_none() {
            c.env(var, cache.join(dir));
        }
    }
    run_build(c, root, target).map_err(|e| {
        format!(
            "{e}\n  (the portable build failed; {HOST_BUILD_VAR}=1 builds for this machine only)"
        )
    })?;
    let lib = target
        .join(PORTABLE_TRIPLE)
        .join(PROFILE)
        .join("liblamfin.so");
    let loads_on = "Linux x86_64 with glibc 2.17 or newer (manylinux2014: RHEL/CentOS 7, \
                    Debian 8, Ubuntu 14.04 and later)";
    Ok(Built {
        lib,
        platform: "linux64",
        built_by: how,
        loads_on: loads_on.into(),
    })
}

/// The host build: plain `cargo build`, for machines like this one; `why` the portable one
/// was not made.
fn build_host(root: &Path, target: &Path, why: &str) -> Result<Built, String> {
    let platform = host_platform()?;
    println!(
        "fmu-build: HOST build of the library (cargo build, profile {PROFILE}, for {platform} \
         machines like this one; not the portable glibc 2.17 build): {why}"
    );
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        println!("  for the portable build: {INSTALL_HINT}");
    }
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.arg("build");
    run_build(c, root, target)?;
    let name = format!(
        "{}lamfin{}",
        std::env::consts::DLL_PREFIX,
        std::env::consts::DLL_SUFFIX
    );
    let built_by = format!("cargo build for the host ({platform}; the host fallback: {why})");
    // On Linux the floor is this machine's glibc (a symbol may bind to its newest version).
    let libc = command_version(Command::new("getconf").arg("GNU_LIBC_VERSION"))
        .map(|v| format!(" ({v})"))
        .unwrap_or_default();
    let loads_on = format!(
        "{platform} machines with this build machine's system libraries{libc} or newer; not the \
         portable glibc 2.17 build"
    );
    Ok(Built {
        lib: target.join(PROFILE).join(name),
        platform,
        built_by,
        loads_on,
    })
}

/// Runs one build of the library (`cargo build` or `cargo-zigbuild zigbuild`, already given its
/// subcommand) in the `fmu-lib` profile.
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

fn write_zip(out: &Path, entries: &[(String, Vec<u8>)]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", out.display());
    // A name of this process's own: two builds in one tree must not write one temporary file.
    let tmp = out.with_extension(format!("fmu.{}.tmp", std::process::id()));
    let file = std::fs::File::create(&tmp).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, data) in entries {
        zip.start_file(name.as_str(), opts).map_err(|e| err(&e))?;
        zip.write_all(data).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    std::fs::rename(&tmp, out).map_err(|e| err(&e))?;
    Ok(())
}
