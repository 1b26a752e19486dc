//! fmu-build: packages the lamfin library as FMI 2.0 and FMI 3.0 FMUs (xtask style): LaminatedFin, and
//! the Servo and Hull to swim with it.
//!
//! `cargo run --release -p fmu-build [-- --refine m --out PATH]`
//!
//! 1. builds the cdylib in the `fmu-lib` profile (stripped, fat LTO) for each platform (see
//!    [`build`]): Linux against glibc 2.17, Windows and macOS (universal) cross-built, when
//!    their tools are there, else a host build only; one build a platform for every model and
//!    every m, so the FMUs of all refinements carry byte-identical binaries and building
//!    another m compiles nothing;
//! 2. renders modelDescription.xml from the variable table of m (the same code the library
//!    uses for its GUID);
//! 3. writes `target/fmu/LaminatedFin.fmu` (`LaminatedFin_m<m>.fmu` for m > 1): the binaries
//!    as `binaries/linux64/LaminatedFin.so`, `binaries/win64/LaminatedFin.dll` and
//!    `binaries/darwin64/LaminatedFin.dylib` (a host build: the host's platform folder and
//!    extension), `documentation/build-info.txt` (how each was built, where it loads, how it
//!    is tested, which platforms are missing), modelDescription.xml, a generated
//!    `documentation/index.html` with its picture `documentation/model.png`, the icon `model.png`
//!    (the fin and film at rest), and `resources/` with `refinement.json` (`{"refine": m}`: the
//!    library reads m from it at fmi2Instantiate and checks it against the GUID, see
//!    `lamfin::fmi2::models::fin::refinement`) and the chapter's three films as parameter JSON files;
//! 4. writes the FMI Cross-Check reference next to it: `LaminatedFin_in.csv` (a torque input),
//!    `LaminatedFin_ref.csv` (the library's CS-style run) and `LaminatedFin_ref.opt`;
//! 5. writes `Servo.fmu` and `Hull.fmu` next to it, the same library under their model
//!    identifiers, with their own modelDescription.xml and documentation page.

mod build;
mod crosscheck;
mod docs;
mod icon;

use lamfin::experiment::CHAPTER_FILMS_GFCM2;
use lamfin::fmi2::model_description::render;
use lamfin::fmi2::models::fin::refinement::{resource_json, MAX_REFINE, RESOURCE_FILE};
use lamfin::fmi2::models::fin::{FinTable as Table, MODEL_IDENTIFIER};
use lamfin::fmi2::models::{hull, servo};
use lamfin::fmi3::model_description::render as render_fmi3;
use lamfin::model::Params;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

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
    let builds = build::build_all(&root, &root.join("target"))?;
    write_missing(&root.join("target").join("fmu"), &builds)?;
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
    let page = docs::index_html(&table, &platforms(&builds, MODEL_IDENTIFIER))?;
    let mut entries = model_entries(&builds, MODEL_IDENTIFIER, xml, page)?;
    // The files besides the binaries, the description and the page, the same in both versions.
    let mut shared: Entries = Vec::new();
    // The icon importers show, at the root, and the same picture for the documentation page.
    let png = icon::model_png(m)?;
    shared.push(("documentation/model.png".into(), png.clone()));
    shared.push(("model.png".into(), png));
    shared.push((
        format!("resources/{RESOURCE_FILE}"),
        resource_json(m).into_bytes(),
    ));
    for ei in CHAPTER_FILMS_GFCM2 {
        shared.push((
            format!("resources/film_EI_{ei}_gfcm2.json"),
            (Params::with_ei_gfcm2(ei).to_json() + "\n").into_bytes(),
        ));
    }
    entries.extend(shared.iter().cloned());
    write_zip(&out, &entries)?;
    let out3 = fmi3_path(&out)?;
    let page3 = docs::index_html_fmi3(&table, &platforms_fmi3(&builds, MODEL_IDENTIFIER))?;
    let mut entries3 = model_entries_fmi3(&builds, MODEL_IDENTIFIER, render_fmi3(&table), page3)?;
    entries3.extend(shared);
    write_zip(&out3, &entries3)?;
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
    println!("fmu-build: wrote {} (FMI 3.0)", out3.display());
    write_cross_check(&out, m)?;
    // The servo and the hull, from the same library, next to it.
    for b in [servo::table(), hull::table()] {
        let t = &b.table;
        let id = t.info.identifier;
        let path = out.with_file_name(format!("{id}.fmu"));
        let page = docs::small_index_html(t, &platforms(&builds, id));
        let entries = model_entries(&builds, id, render(t), page)?;
        write_zip(&path, &entries)?;
        let path3 = fmi3_path(&path)?;
        let page3 = docs::small_index_html_fmi3(t, &platforms_fmi3(&builds, id));
        write_zip(
            &path3,
            &model_entries_fmi3(&builds, id, render_fmi3(t), page3)?,
        )?;
        println!(
            "fmu-build: wrote {} and {} (modelIdentifier {id}, {} variables, {} states)",
            path.display(),
            path3.display(),
            t.vars.len(),
            t.n_states()
        );
    }
    Ok(())
}

/// The files of an FMU: (path in the archive, bytes).
type Entries = Vec<(String, Vec<u8>)>;

/// What every FMU of model `id` holds: its modelDescription.xml, each platform's binary, its
/// documentation page and `documentation/build-info.txt` (how each binary was built, where it
/// loads, how it is tested; the platforms missing).
fn model_entries(
    builds: &build::Builds,
    id: &str,
    xml: String,
    page: String,
) -> Result<Entries, String> {
    let mut entries: Entries = vec![("modelDescription.xml".into(), xml.into_bytes())];
    for lib in &builds.libs {
        entries.push(lib.entry(id)?);
    }
    entries.push(("documentation/index.html".into(), page.into_bytes()));
    entries.push((
        "documentation/build-info.txt".into(),
        builds.info(id).into_bytes(),
    ));
    Ok(entries)
}

/// Where the FMI 3.0 FMU of the FMI 2.0 FMU at `fmi2` goes: the same name, in `fmi3/` beside it.
fn fmi3_path(fmi2: &Path) -> Result<PathBuf, String> {
    let name = fmi2.file_name().unwrap_or_default();
    let dir = fmi2.with_file_name("fmi3");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(dir.join(name))
}

/// [`model_entries`] of the FMI 3.0 FMU: its platform folders and build-info.
fn model_entries_fmi3(
    builds: &build::Builds,
    id: &str,
    xml: String,
    page: String,
) -> Result<Entries, String> {
    let mut entries: Entries = vec![("modelDescription.xml".into(), xml.into_bytes())];
    for lib in &builds.libs {
        entries.extend(lib.fmi3_entries(id)?);
    }
    entries.push(("documentation/index.html".into(), page.into_bytes()));
    entries.push((
        "documentation/build-info.txt".into(),
        builds.info_fmi3(id).into_bytes(),
    ));
    Ok(entries)
}

/// [`platforms`] of the FMI 3.0 FMU of `id`.
fn platforms_fmi3(builds: &build::Builds, id: &str) -> docs::Platforms {
    docs::Platforms {
        binaries: builds
            .libs
            .iter()
            .map(|l| {
                (
                    l.fmi3_names(id).join(", "),
                    l.loads_on.clone(),
                    l.tested.to_string(),
                )
            })
            .collect(),
        ..platforms(builds, id)
    }
}

/// The FMU's binaries for its documentation page: each one's path in the FMU of `id`, where
/// it loads and how it is tested; then the platforms missing.
fn platforms(builds: &build::Builds, id: &str) -> docs::Platforms {
    docs::Platforms {
        binaries: builds
            .libs
            .iter()
            .map(|l| (l.fmu_name(id), l.loads_on.clone(), l.tested.to_string()))
            .collect(),
        missing: builds
            .missing
            .iter()
            .map(|m| (m.platform.to_string(), m.note()))
            .collect(),
    }
}

/// `target/fmu/missing-platforms.txt`: a line per platform left out of the FMUs (`win64:
/// why; install with: command`), empty when none is; scripts/test-all.sh reads it to skip that platform's tests.
fn write_missing(dir: &Path, builds: &build::Builds) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let text: String = builds
        .missing
        .iter()
        .map(|m| format!("{}: {}\n", m.platform, m.note()))
        .collect();
    let path = dir.join("missing-platforms.txt");
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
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
