//! The `lamfin-swim` binary on an `.ssp` packed here, in a temporary directory, from
//! `examples/swim` (SystemStructure.ssd, resources/swim.ssv) and the three FMUs that
//! `cargo run --release -p fmu-build` puts in `target/fmu`: a short run (2 s, not steady)
//! and its figures, cycle means and series, the same run with the drag-only fin (`k_A = 0`),
//! the same run with the FMI 3.0 FMUs of `target/fmu/fmi3` (and with both versions mixed), and
//! the refusals (exit status and message).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

const MODELS: [&str; 3] = ["Servo", "LaminatedFin", "Hull"];

/// A directory of this test, removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let dir =
            std::env::temp_dir().join(format!("swim-master-test-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn example(file: &str) -> String {
    let path = repo().join("examples/swim").join(file);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Packs `ssd` (the text of SystemStructure.ssd), the example's parameter set and the built
/// FMI 2.0 FMUs into `dir/swim.ssp`.
fn pack(dir: &Path, ssd: &str) -> PathBuf {
    pack_versions(dir, ssd, [2, 2, 2])
}

/// [`pack`] with the FMU of each model (servo, fin, hull) of the FMI version given: 2 from
/// `target/fmu`, 3 from `target/fmu/fmi3`.
fn pack_versions(dir: &Path, ssd: &str, versions: [u8; 3]) -> PathBuf {
    let mut entries: Vec<(String, Vec<u8>)> = vec![
        ("SystemStructure.ssd".into(), ssd.as_bytes().to_vec()),
        (
            "resources/swim.ssv".into(),
            example("resources/swim.ssv").into_bytes(),
        ),
    ];
    for (model, version) in MODELS.into_iter().zip(versions) {
        let folder = if version == 3 {
            "target/fmu/fmi3"
        } else {
            "target/fmu"
        };
        let fmu = repo().join(folder).join(format!("{model}.fmu"));
        let bytes = std::fs::read(&fmu).unwrap_or_else(|e| {
            panic!(
                "{}: {e}: build the FMUs first (cargo run --release -p fmu-build)",
                fmu.display()
            )
        });
        entries.push((format!("resources/{model}.fmu"), bytes));
    }
    let path = dir.join("swim.ssp");
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
    for (name, bytes) in entries {
        // The FMUs are zips already: stored; the XML deflated.
        let method = if name.ends_with(".fmu") {
            zip::CompressionMethod::Stored
        } else {
            zip::CompressionMethod::Deflated
        };
        let options = zip::write::SimpleFileOptions::default().compression_method(method);
        zip.start_file(name, options).unwrap();
        zip.write_all(&bytes).unwrap();
    }
    zip.finish().unwrap();
    path
}

fn swim(ssp: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lamfin-swim"))
        .arg(ssp)
        .args(args)
        .output()
        .expect("run lamfin-swim")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The exit status and the message of a refused run (its stdout empty).
fn refused(out: &Output) -> (i32, String) {
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let text = stderr(out);
    assert!(text.starts_with("lamfin-swim: error: "), "{text}");
    (out.status.code().unwrap(), text)
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")))
        .collect()
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs())
}

#[test]
fn a_two_second_swim() {
    let scratch = Scratch::new("run");
    let ssp = pack(&scratch.0, &example("SystemStructure.ssd"));
    let csv = scratch.0.join("series.csv");
    let out = swim(&ssp, &["--t-end", "2", "--series", csv.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(
        r["plan"],
        serde_json::json!([
            "fin.theta -> servo.theta",
            "fin.omega -> servo.omega",
            "servo.tau_A -> fin.tau_A",
            "hull.swim_speed -> fin.swim_speed",
            "fin.thrust -> hull.thrust"
        ])
    );
    let columns: Vec<&str> = r["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(
        columns,
        [
            "servo.theta_ref",
            "fin.theta",
            "fin.omega",
            "fin.tau_applied",
            "fin.thrust",
            "fin.P_thrust",
            "fin.P_actuator",
            "fin.W_actuator",
            "fin.W_thrust",
            "fin.x_tail",
            "fin.x_joint[21]",
            "hull.swim_speed",
            "hull.distance",
            "hull.hull_drag"
        ]
    );
    // Not steady after 2 s (4 cycles at 2 Hz); every figure but t_steady is a number.
    assert_eq!(r["steady"], false);
    assert_eq!(r["t_steady"], 2.0);
    assert_eq!(r["frequency"], 2.0);
    assert_eq!(r["step"], 0.001);
    assert_eq!(r["samples"], 2001);
    assert_eq!(r["bounds"], serde_json::json!([0, 500, 1000, 1500, 2000]));
    let f = &r["figures"];
    assert_eq!(f["steady"], 0.0);
    assert!(f["t_steady"].is_null());
    for name in [
        "steady_speed",
        "mean_thrust",
        "mean_power",
        "efficiency",
        "cost_of_transport",
        "strouhal",
    ] {
        let x = f[name]
            .as_f64()
            .unwrap_or_else(|| panic!("{name}: {}", f[name]));
        assert!(x.is_finite() && x > 0.0, "{name} = {x}");
    }
    // The parameter set's fin has the outer water's reactive force (k_A = 1).
    let u = f["steady_speed"].as_f64().unwrap();
    assert!((0.150..0.300).contains(&u), "U = {u} m/s after 2 s");
    assert!(f["efficiency"].as_f64().unwrap() < 1.0);
    let hull = &r["hull"];
    assert_eq!(hull["M"], 0.4);
    assert_eq!(hull["C_hull"], 0.3);
    assert_eq!(hull["U_start"], 0.0);
    // The cost of transport is P / (M g U) with the hull's M.
    let p = f["mean_power"].as_f64().unwrap();
    assert!(close(
        f["cost_of_transport"].as_f64().unwrap(),
        p / (0.4 * 9.80665 * u),
        1e-15
    ));

    let cycles = &r["cycles"];
    let speeds = floats(&cycles["U"]);
    assert_eq!(speeds.len(), 4);
    assert!(
        speeds.windows(2).all(|w| w[1] > w[0]),
        "from rest, faster every cycle: {speeds:?}"
    );
    assert_eq!(floats(&cycles["t_end"]), [0.5, 1.0, 1.5, 2.0]);
    let (pa, pt) = (floats(&cycles["P_actuator"]), floats(&cycles["P_thrust"]));
    assert!(pa.iter().chain(&pt).all(|&x| x > 0.0), "{pa:?} {pt:?}");
    assert_eq!(floats(&cycles["drag"]).len(), 4);
    let excursion = floats(&cycles["tail_excursion"]);
    assert_eq!(excursion.len(), 4);
    assert_eq!(*speeds.last().unwrap(), u);
    assert_eq!(*pa.last().unwrap(), p);

    // The series: t and the columns, read back exactly; the last cycle's figures again.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), format!("t,{}", columns.join(",")));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2001);
    assert!(rows.iter().all(|r| r.len() == columns.len() + 1));
    assert_eq!(rows[1500][0], 1500.0 * 0.001);
    let col = |name: &str| 1 + columns.iter().position(|c| *c == name).unwrap();
    let (a, b) = (1500, 2000);
    let mean_u: f64 = rows[a..b]
        .iter()
        .map(|r| r[col("hull.swim_speed")])
        .sum::<f64>()
        / 500.0;
    assert!(close(mean_u, u, 1e-12), "{mean_u} vs {u}");
    let (wa, wt) = (col("fin.W_actuator"), col("fin.W_thrust"));
    assert!(close((rows[b][wa] - rows[a][wa]) / 0.5, p, 1e-12));
    assert!(close(
        (rows[b][wt] - rows[a][wt]) / 0.5,
        *pt.last().unwrap(),
        1e-12
    ));
    // The Strouhal number: the tail's excursion peak to peak over the cycle's samples a .. b - 1,
    // times the frequency, over the mean speed; both read back exactly.
    let tail: Vec<f64> = rows[a..b].iter().map(|r| r[col("fin.x_tail")]).collect();
    let (lo, hi) = tail
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    assert_eq!(*excursion.last().unwrap(), hi - lo);
    let strouhal = f["strouhal"].as_f64().unwrap();
    assert_eq!(strouhal, (hi - lo) * 2.0 / u);
    // The plate's tail sweeps some 24 mm at 2 Hz; at 2 s the robot is still speeding up
    // (0.2176 seen, 0.1747 once steady).
    assert!((0.15..0.3).contains(&strouhal), "St = {strouhal}");
    // The actuator's work over the last cycle is the applied torque (held over each step)
    // times the angle swept.
    let (tau, theta) = (col("fin.tau_applied"), col("fin.theta"));
    let swept: f64 = (a..b)
        .map(|k| rows[k][tau] * (rows[k + 1][theta] - rows[k][theta]))
        .sum();
    let work = rows[b][wa] - rows[a][wa];
    assert!(
        close(swept, work, 1e-9),
        "sum tau dtheta = {swept}, W = {work}"
    );
    // The mean sampled power agrees with the work's to a fraction (the samples are points).
    let sampled: f64 = rows[a..b]
        .iter()
        .map(|r| r[col("fin.P_actuator")])
        .sum::<f64>()
        / 500.0;
    assert!(close(sampled, p, 0.05), "{sampled} vs {p}");
}

#[test]
fn the_drag_only_fin_swims_slower() {
    // The same 2 s with k_A = 0 (the chapter's drag-only fin) and with the parameter set's k_A.
    let scratch = Scratch::new("drag-only");
    let ssp = pack(&scratch.0, &example("SystemStructure.ssd"));
    let figures = |args: &[&str]| {
        let out = swim(&ssp, args);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
        let f = |name: &str| r["figures"][name].as_f64().unwrap();
        (f("steady_speed"), f("mean_thrust"), f("strouhal"))
    };
    let (u0, t0, st0) = figures(&["--t-end", "2", "--set", "fin.k_A=0"]);
    let (u1, t1, st1) = figures(&["--t-end", "2"]);
    assert!(
        (0.010..0.100).contains(&u0),
        "U = {u0} m/s after 2 s, k_A = 0"
    );
    assert!(
        u1 > 5.0 * u0 && t1 > 5.0 * t0,
        "U {u0} -> {u1} m/s, T {t0} -> {t1} N"
    );
    // Slow, the drag-only robot's tail sweeps more than its own swimming speed per cycle.
    assert!(st0 > 1.0 && st1 < 0.2 * st0, "St {st0} -> {st1}");
}

#[test]
fn the_fmi3_fmus_swim_as_the_fmi2_ones_to_the_bit() {
    // The same 2 s (the shortest horizon here) with the FMI 2.0 FMUs, the FMI 3.0 ones and a
    // mix. The two versions' FMUs carry the same shared library and model, and the master makes
    // the same calls in both (set, get, step, with the same values), so every number must be the
    // same double: the figures, the cycle means and the series, x_joint[21] too (an element of
    // an FMI 3.0 array); a tolerance would hide a wrong value reference or a parameter not set.
    let scratch = Scratch::new("fmi3");
    let ssd = example("SystemStructure.ssd");
    let run = |name: &str, versions: [u8; 3]| {
        let dir = scratch.0.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let ssp = pack_versions(&dir, &ssd, versions);
        let csv = dir.join("series.csv");
        let out = swim(&ssp, &["--t-end", "2", "--series", csv.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(0), "{name}: {}", stderr(&out));
        let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
        (r, std::fs::read_to_string(&csv).unwrap())
    };
    let (fmi2, series2) = run("fmi2", [2, 2, 2]);
    let (fmi3, series3) = run("fmi3", [3, 3, 3]);
    let speed = |r: &serde_json::Value| r["figures"]["steady_speed"].as_f64().unwrap();
    let (u2, u3) = (speed(&fmi2), speed(&fmi3));
    assert!(u2 > 0.1, "U = {u2} m/s after 2 s");
    assert_eq!(
        u3.to_bits(),
        u2.to_bits(),
        "last-cycle speed: FMI 3.0 {u3:?}, FMI 2.0 {u2:?} m/s"
    );
    assert_eq!(fmi3, fmi2, "the whole result, FMI 3.0 against FMI 2.0");
    assert!(series2
        .lines()
        .next()
        .unwrap()
        .ends_with(",fin.x_joint[21],hull.swim_speed,hull.distance,hull.hull_drag"));
    assert!(series3 == series2, "the series, FMI 3.0 against FMI 2.0");
    // A system may mix the versions: each FMU is loaded and called as its own says.
    let (mixed, series_mixed) = run("mixed", [3, 2, 3]);
    assert_eq!(
        mixed, fmi2,
        "the whole result, servo and hull FMI 3.0, fin FMI 2.0"
    );
    assert!(series_mixed == series2, "the series, mixed against FMI 2.0");
}

#[test]
fn refusals_name_what_is_refused() {
    let scratch = Scratch::new("refused");
    let ssd = example("SystemStructure.ssd");
    let ssp = pack(&scratch.0, &ssd);

    // The fin refuses at fmi2SetReal: a run that fails, in the FMU's words.
    let (code, text) = refused(&swim(
        &ssp,
        &["--t-end", "2", "--set", "fin.fin_length=0.2"],
    ));
    assert_eq!(code, 1, "{text}");
    assert!(
        text.contains("fin: fmi2SetReal failed with status 3 (error)"),
        "{text}"
    );
    assert!(text.contains("fin_length"), "the FMU's message: {text}");

    // No such component or parameter, a value that is not a number, a horizon of one cycle:
    // bad usage.
    let (code, text) = refused(&swim(&ssp, &["--set", "nosuch.x=1"]));
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("unknown parameter nosuch.x; known: fin.EI,"),
        "{text}"
    );
    let (code, text) = refused(&swim(&ssp, &["--set", "fin.EI=soft"]));
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("\"soft\" is not a number"), "{text}");
    let (code, text) = refused(&swim(&ssp, &["--t-end", "0.9"]));
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains("t_end = 0.9 s holds 1 cycle(s) at 2.0 Hz"),
        "{text}"
    );
    let (code, text) = refused(&swim(&scratch.0.join("none.ssp"), &[]));
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("none.ssp"), "{text}");
    let (code, text) = refused(&swim(&scratch.0.join("../"), &["--frobnicate"]));
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--frobnicate"), "{text}");

    // A hull connector the hull does not have, named.
    let renamed = ssd.replace(
        r#"startElement="hull" startConnector="swim_speed""#,
        r#"startElement="hull" startConnector="speed""#,
    );
    assert_ne!(renamed, ssd);
    let dir = scratch.0.join("renamed");
    std::fs::create_dir_all(&dir).unwrap();
    let (code, text) = refused(&swim(&pack(&dir, &renamed), &["--t-end", "2"]));
    assert_eq!(code, 2, "{text}");
    assert!(
        text.ends_with("connection hull.speed -> fin.swim_speed: hull has no output 'speed'\n"),
        "{text}"
    );

    // A hull mass the hull does not have, named by the master annotation.
    let unmassed = ssd.replace(r#" hullMass="M""#, "").replace(
        r#"steadyTolerance="0.001""#,
        r#"steadyTolerance="0.001" hullMass="mass""#,
    );
    assert!(unmassed.contains(r#"hullMass="mass""#));
    let dir = scratch.0.join("unmassed");
    std::fs::create_dir_all(&dir).unwrap();
    let (code, text) = refused(&swim(&pack(&dir, &unmassed), &["--t-end", "2"]));
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains(
            "the master annotation's hullMass 'mass' is not a parameter of the hull (Hull)"
        ),
        "{text}"
    );

    // An algebraic loop: the servo's torque depends on its angle input, fed by the fin's
    // applied torque, which depends on the fin's torque input, fed by the servo. The fin's
    // thrust, which depends on that torque too (its reactive part), waits with them.
    let looped = ssd.replace(
        r#"startElement="fin" startConnector="theta""#,
        r#"startElement="fin" startConnector="tau_applied""#,
    );
    assert_ne!(looped, ssd);
    let dir = scratch.0.join("looped");
    std::fs::create_dir_all(&dir).unwrap();
    let (code, text) = refused(&swim(&pack(&dir, &looped), &["--t-end", "2"]));
    assert_eq!(code, 2, "{text}");
    assert!(
        text.contains(
            "algebraic loop: each of fin.tau_applied -> servo.theta; servo.tau_A -> fin.tau_A; \
             fin.thrust -> hull.thrust reads"
        ),
        "{text}"
    );
}
