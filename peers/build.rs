//! Compiles the peers' generated C (`python -m twbr_compare.peers --out DIR`, the folder in
//! `TWBR_PEERS_DIR`) with `gcc -O3` (no `-march=native`) into one static library.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The C files `twbr_compare.peers` writes.
const SOURCES: &[&str] = &[
    "peers_casadi_m_f_se.c",
    "peers_casadi_sd.c",
    "peers_casadi_cse_m_f_se.c",
    "peers_casadi_cse_sd.c",
    "peers_sympy.c",
];

fn run(cmd: &mut Command) {
    let status = cmd
        .status()
        .unwrap_or_else(|e| panic!("starting {cmd:?}: {e}"));
    assert!(status.success(), "{cmd:?} failed ({status})");
}

fn main() {
    println!("cargo:rerun-if-env-changed=TWBR_PEERS_DIR");
    let Some(dir) = std::env::var_os("TWBR_PEERS_DIR") else {
        panic!("TWBR_PEERS_DIR is not set: build this crate with `cargo xtask bench-peers`");
    };
    let dir = PathBuf::from(dir);
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let mut objects = Vec::new();
    for name in SOURCES {
        let src = dir.join(name);
        assert!(
            src.is_file(),
            "{} is missing: run `cargo xtask bench-peers`",
            src.display()
        );
        println!("cargo:rerun-if-changed={}", src.display());
        let obj = out.join(Path::new(name).with_extension("o"));
        run(Command::new("gcc")
            .args(["-O3", "-c"])
            .arg(&src)
            .arg("-o")
            .arg(&obj));
        objects.push(obj);
    }
    let lib = out.join("libtwbr_peers_c.a");
    let _ = std::fs::remove_file(&lib);
    run(Command::new("ar").arg("crs").arg(&lib).args(&objects));
    println!("cargo:rustc-link-search=native={}", out.display());
    println!("cargo:rustc-link-lib=static=twbr_peers_c");
    println!("cargo:rustc-link-lib=m");
}
