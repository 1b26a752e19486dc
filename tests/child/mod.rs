//! A test that makes the FMU write to standard error (a refusal with no instance, or no logger,
//! to log it through) runs again in a child process, whose standard error comes back to the
//! test: a passing run's expected complaints stay out of the log, and the test checks them.
#![allow(dead_code)]

/// Set in the child process of [`standard_error_of`].
const CHILD: &str = "LAMFIN_TEST_CHILD";

/// What the FMU writes to standard error (where a refusal goes when there is no instance or
/// no logger to log it through) while the calling test binary's test `name` runs: the test runs alone in a
/// child process, this binary again, and its standard error comes back here, so that a passing
/// test's expected complaints stay out of the log and the test can check them. In the child
/// itself: None, and the test runs its body.
pub fn standard_error_of(name: &str) -> Option<String> {
    if std::env::var_os(CHILD).is_some() {
        return None;
    }
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([name, "--exact", "--nocapture", "--test-threads=1"])
        .env(CHILD, "1")
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    assert!(
        out.status.success() && stdout.contains("1 passed"),
        "{name} failed in its own process:\n{stdout}\n{stderr}"
    );
    Some(stderr)
}

/// The FMU's lines on standard error (each starts with `lamfin FMU: `).
pub fn complaints(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter_map(|l| l.strip_prefix("lamfin FMU: "))
        .collect()
}
