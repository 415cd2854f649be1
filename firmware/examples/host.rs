//! The firmware's control loop on the host: the reference `cargo xtask firmware` compares
//! the emulated Cortex-M4F's output with, line by line. The same library code, the same
//! libm (twbr-model without default features), printed to stdout.
//!
//! Run (from `firmware/`): `cargo run --release --example host --target <host triple>`.

use std::io::Write as _;

fn main() {
    let mut out = String::new();
    let r = twbr_firmware::run(&mut out, &mut twbr_firmware::NoTimer);
    std::io::stdout()
        .write_all(out.as_bytes())
        .expect("stdout is writable");
    if let Err(e) = r {
        eprintln!("twbr-firmware (host): {e}");
        std::process::exit(1);
    }
}
