//! The FMUs of an `.ssp` on disk, as an importer needs them: a temporary directory of this
//! process (removed when dropped, on success and on error alike), each FMU unpacked into a
//! folder of it (its `modelDescription.xml`, its `resources/`, its binary for this platform),
//! and the `file:` URI of a folder, which fmi2Instantiate takes as the resource location (FMI
//! 3.0's fmi3InstantiateCoSimulation takes the folder's native path, [`native_dir`]).

use crate::ssp::FmiVersion;
use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

/// The FMI 2.0 platform folder of the binaries this program can load.
pub const PLATFORM: &str = if cfg!(windows) {
    "win64"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else {
    "linux64"
};

/// The FMI 3.0 platform tuple (`<arch>-<sys>`) of the binaries this program can load.
pub const PLATFORM3: &str = if cfg!(all(target_arch = "x86_64", windows)) {
    "x86_64-windows"
} else if cfg!(all(target_arch = "x86_64", target_os = "macos")) {
    "x86_64-darwin"
} else if cfg!(all(target_arch = "aarch64", target_os = "macos")) {
    "aarch64-darwin"
} else if cfg!(all(target_arch = "aarch64", windows)) {
    "aarch64-windows"
} else if cfg!(target_arch = "aarch64") {
    "aarch64-linux"
} else {
    "x86_64-linux"
};

/// The platform folder under `binaries/` of the binaries this program can load, in an FMU of
/// FMI `version`.
pub fn platform(version: FmiVersion) -> &'static str {
    match version {
        FmiVersion::Fmi2 => PLATFORM,
        FmiVersion::Fmi3 => PLATFORM3,
    }
}

/// The path inside an FMU of FMI `version` of the binary of model `id` for this platform.
pub fn binary_entry(version: FmiVersion, id: &str) -> String {
    format!(
        "binaries/{}/{id}.{}",
        platform(version),
        std::env::consts::DLL_EXTENSION
    )
}

/// A directory under the system's temporary directory, removed with its contents on drop.
#[derive(Debug)]
pub struct TempDir {
    path: PathBuf,
}

impl TempDir {
    /// A new, empty directory named after this program, the process and the time.
    pub fn new() -> Result<TempDir, String> {
        static COUNT: AtomicU32 = AtomicU32::new(0);
        let base = std::env::temp_dir();
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let mut last = None;
        for _ in 0..16 {
            let n = COUNT.fetch_add(1, Ordering::Relaxed);
            let path = base.join(format!("lamfin-swim-{}-{nanos}-{n}", std::process::id()));
            match std::fs::create_dir(&path) {
                Ok(()) => return Ok(TempDir { path }),
                Err(e) => last = Some(e),
            }
        }
        Err(format!(
            "cannot create a temporary directory in {}: {}",
            base.display(),
            last.map_or_else(String::new, |e| e.to_string())
        ))
    }

    /// Its path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

/// Unpacks the FMU `fmu` (its bytes, named `what` in messages) into the new folder `dir`:
/// every entry but the binaries of other platforms (this platform's are in its FMI 2.0 folder
/// or its FMI 3.0 one, whichever the FMU's version has).
pub fn unpack_fmu(fmu: Vec<u8>, dir: &Path, what: &str) -> Result<(), String> {
    let mut zip =
        zip::ZipArchive::new(Cursor::new(fmu)).map_err(|e| format!("{what}: not an FMU ({e})"))?;
    let ours = [
        format!("binaries/{PLATFORM}/"),
        format!("binaries/{PLATFORM3}/"),
    ];
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for k in 0..zip.len() {
        let mut entry = zip
            .by_index(k)
            .map_err(|e| format!("{what}: entry {k}: {e}"))?;
        let name = entry.name().to_string();
        if name.starts_with("binaries/") && !ours.iter().any(|o| name.starts_with(o.as_str())) {
            continue;
        }
        let Some(relative) = entry.enclosed_name() else {
            return Err(format!("{what}: entry {name:?} points outside the FMU"));
        };
        let path = dir.join(relative);
        let io = |e: std::io::Error| format!("{what}: {name}: {e}");
        if entry.is_dir() {
            std::fs::create_dir_all(&path).map_err(io)?;
            continue;
        }
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).map_err(io)?;
        }
        let mut data = Vec::with_capacity(usize::try_from(entry.size()).unwrap_or(0));
        entry.read_to_end(&mut data).map_err(io)?;
        std::fs::write(&path, data).map_err(io)?;
    }
    Ok(())
}

/// The `file:` URI of an absolute directory: `file:///dir` on Unix, `file:///C:/dir` on
/// Windows (RFC 8089), every byte but the unreserved ones, `/` and `:` percent-encoded.
pub fn file_uri(dir: &Path) -> String {
    let path = dir.to_string_lossy().replace('\\', "/");
    let mut out = String::from(if path.starts_with('/') {
        "file://"
    } else {
        "file:///"
    });
    for b in path.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/:".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// The native path of a directory with a trailing separator, which fmi3InstantiateCoSimulation
/// takes as the resource path.
pub fn native_dir(dir: &Path) -> String {
    let mut path = dir.to_string_lossy().into_owned();
    if !path.ends_with(std::path::MAIN_SEPARATOR) {
        path.push(std::path::MAIN_SEPARATOR);
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_and_binaries() {
        if cfg!(unix) {
            assert_eq!(
                file_uri(Path::new("/tmp/a b/100%/résumé")),
                "file:///tmp/a%20b/100%25/r%C3%A9sum%C3%A9"
            );
        }
        if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
            assert_eq!(
                binary_entry(FmiVersion::Fmi2, "Hull"),
                "binaries/linux64/Hull.so"
            );
            assert_eq!(
                binary_entry(FmiVersion::Fmi3, "Hull"),
                "binaries/x86_64-linux/Hull.so"
            );
        }
        if cfg!(unix) {
            assert_eq!(
                native_dir(Path::new("/tmp/a b/resources")),
                "/tmp/a b/resources/"
            );
            assert_eq!(native_dir(Path::new("/tmp/r/")), "/tmp/r/");
        }
    }

    #[test]
    fn a_temporary_directory_goes_with_its_contents() {
        let dir = TempDir::new().unwrap();
        let path = dir.path().to_path_buf();
        std::fs::create_dir_all(path.join("x/y")).unwrap();
        std::fs::write(path.join("x/y/z"), b"1").unwrap();
        let other = TempDir::new().unwrap();
        assert_ne!(other.path(), path);
        drop(dir);
        assert!(!path.exists());
    }
}
