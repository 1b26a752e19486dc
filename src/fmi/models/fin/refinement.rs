//! The film refinement m of an instance, a run-time property of the FMU: one library build
//! serves every m, and each FMU says which m it is in two places that must agree:
//!
//! - `resources/refinement.json`, written by fmu-build: one JSON object with one field,
//!   `{"refine": m}` (an integer from 1 to [`MAX_REFINE`]; see [`resource_json`]);
//! - the GUID of its modelDescription.xml, a hash of the interface rendered for that m
//!   ([`crate::fmi2::model_description::guid`]), which the importer passes to fmi2Instantiate.
//!
//! [`resolve`] reads the first, checks it against the second and returns the variable table of
//! that m. Tables are built on first use and kept for the life of the process (leaked: at most
//! one per m, so at most [`MAX_REFINE`]), so every instance of a refinement shares one
//! `&'static FinTable` and an instance never consults a global one.

use super::{FinModel, FinTable};
use crate::fmi::instance::{Category, Resolved, Status};
use crate::fmi::model::FmuModel;
use crate::fmi2::model_description::{guid, guid_refinement};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard};

/// The largest refinement an FMU may be built for (2001 film joints).
pub const MAX_REFINE: usize = 50;

/// The resource file naming the FMU's refinement, relative to its `resources/` directory.
pub const RESOURCE_FILE: &str = "refinement.json";

/// The text of [`RESOURCE_FILE`] for refinement `m`: `{"refine": m}` and a newline.
pub fn resource_json(m: usize) -> String {
    format!("{{\"refine\": {m}}}\n")
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ResourceFile {
    refine: usize,
}

/// The refinement written in the text of a [`RESOURCE_FILE`].
pub fn parse_resource_json(text: &str) -> Result<usize, String> {
    let f: ResourceFile =
        serde_json::from_str(text).map_err(|e| format!("not {{\"refine\": m}}: {e}"))?;
    if (1..=MAX_REFINE).contains(&f.refine) {
        Ok(f.refine)
    } else {
        Err(format!("refine = {} is outside 1..={MAX_REFINE}", f.refine))
    }
}

/// Parses an FMI resource location into a directory path: `file:///dir`, `file:/dir` and
/// `file://localhost/dir` (RFC 8089; fmpy passes Python's `Path.as_uri()`, i.e.
/// `file:///dir` with %-escapes, no trailing slash), with or without trailing slashes,
/// %-escapes decoded. On Windows the path is a drive's (`file:///C:/dir` is `C:/dir`, as
/// fmpy, Dymola and Simulink pass it) and another host names a UNC share
/// (`file://server/share/dir` is `\\server\share\dir`). None for another scheme, another host
/// (elsewhere than Windows), a relative path or a malformed escape.
pub fn resource_dir(uri: &str) -> Option<PathBuf> {
    parse_file_uri(uri, cfg!(windows)).map(PathBuf::from)
}

/// [`resource_dir`]'s parse, as a string, with the Windows rules or the Unix ones.
fn parse_file_uri(uri: &str, windows: bool) -> Option<String> {
    let rest = uri.strip_prefix("file:")?;
    let (host, path) = match rest.strip_prefix("//") {
        Some(auth_path) => {
            let slash = auth_path.find('/')?;
            let (host, path) = auth_path.split_at(slash);
            if host.eq_ignore_ascii_case("localhost") {
                ("", path)
            } else {
                (host, path)
            }
        }
        None => ("", rest),
    };
    if !path.starts_with('/') || (!host.is_empty() && !windows) {
        return None;
    }
    let b = path.as_bytes();
    let mut bytes = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b.get(i + 1..i + 3)?;
            let hex = std::str::from_utf8(hex).ok()?;
            bytes.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            bytes.push(b[i]);
            i += 1;
        }
    }
    // A trailing slash needs no stripping: a path's components ignore it.
    let path = String::from_utf8(bytes).ok()?;
    if !windows {
        return Some(path);
    }
    if !host.is_empty() {
        return Some(format!("\\\\{host}{}", path.replace('/', "\\")));
    }
    // `/C:/dir` (or the old `/C|/dir`): the drive's path, without the slash before it.
    let d = path.as_bytes();
    if d.len() >= 3 && d[1].is_ascii_alphabetic() && (d[2] == b':' || d[2] == b'|') {
        return Some(format!("{}:{}", &path[1..2], &path[3..]));
    }
    Some(path)
}

/// Tables and GUIDs computed so far, by m - 1.
struct Cache {
    tables: [Option<&'static FinTable>; MAX_REFINE],
    guids: [Option<String>; MAX_REFINE],
}

static CACHE: Mutex<Cache> = Mutex::new(Cache {
    tables: [None; MAX_REFINE],
    guids: [const { None }; MAX_REFINE],
});

fn cache() -> MutexGuard<'static, Cache> {
    // No panic happens while the lock is held (FinTable::new and the rendering do not panic);
    // recover from poisoning all the same.
    CACHE.lock().unwrap_or_else(|p| p.into_inner())
}

/// The variable table of refinement `m` (None outside 1..=[`MAX_REFINE`]), built once.
pub fn table(m: usize) -> Option<&'static FinTable> {
    if !(1..=MAX_REFINE).contains(&m) {
        return None;
    }
    let mut c = cache();
    Some(table_in(&mut c, m))
}

fn table_in(c: &mut Cache, m: usize) -> &'static FinTable {
    c.tables[m - 1].get_or_insert_with(|| Box::leak(Box::new(FinTable::new(m))))
}

/// The GUID of the FMU of refinement `m` (None outside 1..=[`MAX_REFINE`]), computed once.
pub fn guid_of_refinement(m: usize) -> Option<String> {
    if !(1..=MAX_REFINE).contains(&m) {
        return None;
    }
    let mut c = cache();
    Some(guid_in(&mut c, m))
}

fn guid_in(c: &mut Cache, m: usize) -> String {
    if let Some(g) = &c.guids[m - 1] {
        return g.clone();
    }
    // The table of an instantiated m is reused; for any other m (a GUID checked but not
    // instantiated) only the GUID is kept and its table dropped (the one of m = 50 holds some
    // 2000 joints' variables).
    let g = match c.tables[m - 1] {
        Some(t) => guid(t),
        None => guid(&FinTable::new(m)),
    };
    c.guids[m - 1] = Some(g.clone());
    g
}

/// The refinement whose GUID is `g`, if any: the one its third group names
/// ([`guid_refinement`]), if `g` is that refinement's GUID.
pub fn refinement_of_guid(g: &str) -> Option<usize> {
    let m = guid_refinement(g).filter(|m| (1..=MAX_REFINE).contains(m))?;
    let mut c = cache();
    (guid_in(&mut c, m) == g).then_some(m)
}

/// The fin's [`Resolved`] of refinement `m`: its table and GUID, a maker of [`FinModel`]s.
pub fn resolved_bare(m: usize) -> Option<Resolved> {
    let table = table(m)?;
    Some(Resolved {
        table,
        guid: guid_of_refinement(m)?,
        make: Box::new(move |kind| Ok(Box::new(FinModel::new(table, kind)?) as Box<dyn FmuModel>)),
        resources: None,
        notes: Vec::new(),
    })
}

/// The refinement of the FMU being instantiated with `fmu_guid` and `location` (the
/// `fmuResourceLocation`, None when the importer passed NULL): the m of
/// `resources/refinement.json`, whose GUID must be `fmu_guid`. Err (the message to log) when
/// they disagree, the file does not parse, or the location is not a file URI.
///
/// When the file cannot be read (a NULL location, which FMI 2.0 importers sometimes pass, a
/// directory that does not exist or has no refinement.json), m is identified from the GUID
/// instead, with a warning that says so. That is as safe as reading the file: the GUID is a
/// hash of the whole interface of one m (and of this version), so it names at most one m and
/// the table found is exactly the one the importer's modelDescription.xml describes; what
/// refusing would add is only a failure for an importer that never reads resources. A GUID of
/// no refinement is refused as before.
pub fn resolve(fmu_guid: &str, location: Option<&str>) -> Result<Resolved, String> {
    resolve_at(fmu_guid, Location::Uri(location))
}

/// Where an importer says the resources are (None: it passed NULL): FMI 2.0's
/// `fmuResourceLocation` (a file URI) or FMI 3.0's `resourcePath` (a native path).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location<'a> {
    /// A file URI.
    Uri(Option<&'a str>),
    /// A directory path.
    Path(Option<&'a str>),
}

impl Location<'_> {
    /// The directory, if the location names one (as a path; it may not exist).
    pub fn dir(self) -> Option<PathBuf> {
        match self {
            Location::Uri(uri) => uri.and_then(resource_dir),
            Location::Path(p) => p.filter(|p| !p.is_empty()).map(PathBuf::from),
        }
    }

    /// The names the standard of the location's version gives the token and the location.
    fn words(self) -> (&'static str, &'static str) {
        match self {
            Location::Path(_) => ("instantiationToken", "resourcePath"),
            Location::Uri(_) => ("fmuGUID", "fmuResourceLocation"),
        }
    }

    /// Whether the importer passed NULL.
    fn is_null(self) -> bool {
        matches!(self, Location::Uri(None) | Location::Path(None))
    }
}

/// [`resolve`] for either version's location.
pub fn resolve_at(fmu_guid: &str, place: Location) -> Result<Resolved, String> {
    let (token, loc) = place.words();
    let mut notes = Vec::new();
    if place.is_null() {
        let m = from_guid(fmu_guid, token, &format!("{loc} is NULL"))?;
        notes.push((
            Category::StatusWarning,
            Status::Warning,
            format!(
                "{loc} is NULL, so resources/{RESOURCE_FILE} was not read: \
                 refinement m = {m} identified from {token}"
            ),
        ));
        return resolved(m, None, notes);
    }
    let dir = place.dir().ok_or_else(|| match place {
        Location::Uri(uri) => format!(
            "fmuResourceLocation {:?} is not a file URI (file:///path/to/resources)",
            uri.unwrap_or_default()
        ),
        Location::Path(_) => "resourcePath is empty (the path of the unpacked resources/)".into(),
    })?;
    let resources = dir.is_dir().then(|| dir.clone());
    if resources.is_some() {
        notes.push((
            Category::Events,
            Status::Ok,
            format!("resources in {}", dir.display()),
        ));
    }
    let file = dir.join(RESOURCE_FILE);
    let text = match std::fs::read_to_string(&file) {
        Ok(text) => text,
        Err(e) => {
            let why = match (resources.is_some(), place) {
                (true, _) => format!("{} cannot be read ({e})", file.display()),
                (false, Location::Uri(uri)) => format!(
                    "resource location {:?} is not a local directory",
                    uri.unwrap_or_default()
                ),
                (false, Location::Path(p)) => format!(
                    "resourcePath {:?} is not a directory",
                    p.unwrap_or_default()
                ),
            };
            let m = from_guid(fmu_guid, token, &why)?;
            notes.push((
                Category::StatusWarning,
                Status::Warning,
                format!("{why}: refinement m = {m} identified from {token}"),
            ));
            return resolved(m, resources, notes);
        }
    };
    let m = parse_resource_json(&text).map_err(|e| format!("{}: {e}", file.display()))?;
    // The table first, so that its GUID is rendered from it rather than from a second one.
    table(m);
    let want = guid_of_refinement(m).unwrap_or_default();
    if fmu_guid != want {
        return Err(mismatch(fmu_guid, token, &file, m, &want));
    }
    notes.push((
        Category::Events,
        Status::Ok,
        format!("refinement m = {m} (from {})", file.display()),
    ));
    resolved(m, resources, notes)
}

fn resolved(
    m: usize,
    resources: Option<PathBuf>,
    notes: Vec<(Category, Status, String)>,
) -> Result<Resolved, String> {
    let r = resolved_bare(m).ok_or(format!("refinement m = {m} out of range"))?;
    Ok(Resolved {
        resources,
        notes,
        ..r
    })
}

fn from_guid(fmu_guid: &str, token: &str, why: &str) -> Result<usize, String> {
    refinement_of_guid(fmu_guid).ok_or_else(|| {
        format!(
            "{token} {fmu_guid} is the GUID of no FMU of this binary (LaminatedFin of refinement \
             m = 1..={MAX_REFINE}, Servo, Hull: modelDescription.xml of another build or \
             version?), and the refinement cannot be read from the resources: {why}"
        )
    })
}

fn mismatch(fmu_guid: &str, token: &str, file: &Path, m: usize, want: &str) -> String {
    let other = match refinement_of_guid(fmu_guid) {
        Some(k) => format!("the modelDescription.xml of refinement m = {k}"),
        None => "no refinement of this binary (another build or version?)".into(),
    };
    format!(
        "the resources and the modelDescription.xml disagree: {} says refinement m = {m}, whose \
         GUID is {want}, but {token} is {fmu_guid}, {other}",
        file.display()
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_locations() {
        for uri in [
            "file:///tmp/res",
            "file:///tmp/res/",
            "file:/tmp/res",
            "file:/tmp/res//",
            "file://localhost/tmp/res/",
            "file://LOCALHOST/tmp/res",
            "file:///tmp/%72es",
        ] {
            assert_eq!(resource_dir(uri), Some(PathBuf::from("/tmp/res")), "{uri}");
        }
        // fmpy: pathlib.Path("/tmp/a b/resources").as_uri().
        assert_eq!(
            resource_dir("file:///tmp/a%20b/resources"),
            Some(PathBuf::from("/tmp/a b/resources"))
        );
        assert_eq!(resource_dir("file:///a%20b/"), Some(PathBuf::from("/a b")));
        assert_eq!(
            resource_dir("file:///%C3%A9t%C3%A9"),
            Some(PathBuf::from("/\u{e9}t\u{e9}"))
        );
        assert_eq!(resource_dir("file:///"), Some(PathBuf::from("/")));
        for bad in [
            "http://x/",
            "resources/",
            "C:\\temp",
            "file://otherhost/tmp/res",
            "file:relative/res",
            "file://",
            "file:///a%2",
            "file:///a%zz",
            "file:///%FF",
        ] {
            assert_eq!(resource_dir(bad), None, "{bad}");
        }
    }

    #[test]
    fn windows_resource_locations_are_drive_and_share_paths() {
        let win = |uri| parse_file_uri(uri, true);
        for uri in [
            "file:///C:/Users/a%20b/resources",
            "file:///C|/Users/a%20b/resources",
            "file://localhost/C:/Users/a%20b/resources",
            "file:/C:/Users/a%20b/resources",
        ] {
            assert_eq!(win(uri).as_deref(), Some("C:/Users/a b/resources"), "{uri}");
        }
        assert_eq!(
            win("file://server/share/fmu/resources").as_deref(),
            Some("\\\\server\\share\\fmu\\resources")
        );
        // A path without a drive stays as it is (the current drive's root).
        assert_eq!(win("file:///tmp/res").as_deref(), Some("/tmp/res"));
        assert_eq!(win("file:///C").as_deref(), Some("/C"));
        assert_eq!(win("file:///1:/x").as_deref(), Some("/1:/x"));
        // The Unix rules: no drives, no shares.
        assert_eq!(
            parse_file_uri("file:///C:/x", false).as_deref(),
            Some("/C:/x")
        );
        assert_eq!(parse_file_uri("file://server/share", false), None);
        for bad in ["C:\\temp", "file:C:/x", "file:///a%zz"] {
            assert_eq!(win(bad), None, "{bad}");
        }
    }

    #[test]
    fn resource_file_round_trips_and_refuses_nonsense() {
        for m in [1, 2, MAX_REFINE] {
            assert_eq!(parse_resource_json(&resource_json(m)), Ok(m));
        }
        assert_eq!(resource_json(2), "{\"refine\": 2}\n");
        for bad in [
            "",
            "{}",
            "{\"refine\": 0}",
            "{\"refine\": 51}",
            "{\"refine\": -1}",
            "{\"refine\": 1.5}",
            "{\"refine\": \"2\"}",
            "{\"refine\": 2, \"extra\": 1}",
        ] {
            assert!(parse_resource_json(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn tables_are_shared_and_guids_identify_the_refinement() {
        let a = table(2).unwrap();
        assert!(std::ptr::eq(a, table(2).unwrap()));
        assert_eq!(a.refine, 2);
        assert!(table(0).is_none() && table(MAX_REFINE + 1).is_none());
        let g3 = guid_of_refinement(3).unwrap();
        assert_eq!(g3, guid(&FinTable::new(3)));
        assert_eq!(refinement_of_guid(&g3), Some(3));
        assert_eq!(refinement_of_guid(&guid_of_refinement(1).unwrap()), Some(1));
        assert_eq!(refinement_of_guid("{wrong}"), None);
        // The right third group, the wrong hash: no refinement.
        let forged = "{00000000-0000-0003-0000-000000000000}";
        assert_eq!(refinement_of_guid(forged), None);
    }

    fn temp_resources(tag: &str, text: Option<&str>) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("lamfin-refinement-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        if let Some(t) = text {
            std::fs::write(dir.join(RESOURCE_FILE), t).unwrap();
        }
        dir
    }

    #[test]
    fn resolve_reads_the_file_checks_the_guid_and_falls_back_on_the_guid() {
        let g1 = guid_of_refinement(1).unwrap();
        let g2 = guid_of_refinement(2).unwrap();
        let d2 = temp_resources("m2", Some(&resource_json(2)));
        let uri = format!("file://{}/", d2.display());
        let r = resolve(&g2, Some(&uri)).unwrap();
        assert_eq!(r.table.info.variant, 2);
        assert_eq!(r.resources.as_deref(), Some(d2.as_path()));
        assert!(r.notes.iter().all(|n| n.1 == Status::Ok), "{:?}", r.notes);
        // The resources say m = 2, the modelDescription is m = 1's: refused, naming both.
        let e = resolve(&g1, Some(&uri)).unwrap_err();
        assert!(e.contains("m = 2") && e.contains(&g2), "{e}");
        assert!(e.contains(&g1) && e.contains("m = 1"), "{e}");
        // NULL, a missing directory, a directory without the file: the GUID decides, warned.
        let empty = temp_resources("empty", None);
        for loc in [
            None,
            Some("file:///nonexistent/lamfin/".to_string()),
            Some(format!("file://{}", empty.display())),
        ] {
            let r = resolve(&g2, loc.as_deref()).unwrap();
            assert_eq!(r.table.info.variant, 2, "{loc:?}");
            let warnings: Vec<_> = r.notes.iter().filter(|n| n.1 == Status::Warning).collect();
            assert_eq!(warnings.len(), 1, "{loc:?}: {:?}", r.notes);
            assert!(warnings[0].2.contains("identified from fmuGUID"));
            assert!(resolve("{wrong}", loc.as_deref())
                .unwrap_err()
                .contains("{wrong}"));
        }
        // A file that does not parse is a broken FMU, not a missing file: refused.
        let broken = temp_resources("broken", Some("{\"refine\": 0}"));
        let e = resolve(&g1, Some(&format!("file:{}", broken.display()))).unwrap_err();
        assert!(e.contains(RESOURCE_FILE) && e.contains("outside"), "{e}");
        assert!(resolve(&g1, Some("http://x/"))
            .unwrap_err()
            .contains("file URI"));
    }
}
