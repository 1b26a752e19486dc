//! The Windows DLL's export list, for cross builds with zig as the linker (fmu-build's win64
//! binary, made with cargo-zigbuild on Linux). rustc hands the linker a `.def` file naming
//! the cdylib's exports, but cargo-zigbuild drops it (zig's linker does not take it in that
//! form), and a MinGW link with no `.def` exports every global symbol: thousands of Rust
//! functions beside the 44 of fmi2Functions.h. This writes the 44 into a `.def` of its own and
//! gives it to the cdylib's link only, for `*-windows-gnu` built on a host other than Windows.
//! Elsewhere it does nothing: on Linux and macOS rustc's own export lists are honoured.

#[path = "tests/fmi2_functions/mod.rs"]
mod fmi2_functions;

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=tests/fmi2_functions/mod.rs");
    let target = std::env::var("TARGET").unwrap_or_default();
    let host = std::env::var("HOST").unwrap_or_default();
    if !target.ends_with("-windows-gnu") || host.contains("-windows-") {
        return;
    }
    let out = std::path::PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    let def = out.join("fmi2_exports.def");
    let mut text = String::from("EXPORTS\n");
    for f in fmi2_functions::FMI2_FUNCTIONS {
        text.push_str("    ");
        text.push_str(f);
        text.push('\n');
    }
    std::fs::write(&def, text).expect("write the .def file");
    println!("cargo:rustc-cdylib-link-arg={}", def.display());
}
