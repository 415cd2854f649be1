//! Installing a tool a step needs from Debian's packages, when this is a Debian machine run
//! as root (as on CI): pdflatex for the audit's LaTeX test, QEMU for the firmware.

use std::process::Command;

/// Whether this process runs as root.
fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .map(|o| o.stdout == b"0\n")
        .unwrap_or(false)
}

/// Installs the Debian package `package` (with its recommended packages only when
/// `recommends`) when this is a Debian machine (apt-get) run as root, saying so first with
/// `purpose`; whether apt-get succeeded. Does nothing and returns false otherwise.
pub fn install(package: &str, purpose: &str, recommends: bool) -> bool {
    if !is_root() || Command::new("apt-get").arg("--version").output().is_err() {
        return false;
    }
    println!("xtask: installing {purpose} (Debian package {package})");
    let apt = |args: &[&str]| {
        Command::new("apt-get")
            .args(args)
            .env("DEBIAN_FRONTEND", "noninteractive")
            .status()
            .map(|s| s.success())
            .unwrap_or(false)
    };
    let mut install = vec!["install", "-y", "-qq"];
    if !recommends {
        install.push("--no-install-recommends");
    }
    install.push(package);
    apt(&["update", "-qq"]) && apt(&install)
}
