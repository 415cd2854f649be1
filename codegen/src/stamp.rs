//! Stamps: the second line of every generated model file records which codegen and which IR
//! text made it, and a seal of the file's own contents,
//!
//! ```text
//! // Stamp: codegen sha256 <64 hex>, IR sha256 <64 hex>, contents sha256 <64 hex>.
//! ```
//!
//! so that `cargo xtask regen` need not generate a file again whose IR and codegen are
//! unchanged ([`reusable`]), and a hand edit of a generated file is still noticed (its
//! contents no longer match the seal). The codegen hash ([`CODEGEN_SHA256`], computed by
//! `build.rs`) covers this crate's sources, its manifest and the locked versions of its
//! dependencies, so a changed generator regenerates everything.

use sha2::{Digest, Sha256};

/// SHA-256 of the codegen itself (its `src/`, `Cargo.toml`, `build.rs` and the locked
/// versions of its dependencies).
pub const CODEGEN_SHA256: &str = env!("TWBR_CODEGEN_SHA256");

const PREFIX: &str = "// Stamp: codegen sha256 ";

/// Lowercase hex SHA-256 of `bytes`.
pub fn sha256(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn line(ir_sha256: &str, contents_sha256: &str) -> String {
    format!("{PREFIX}{CODEGEN_SHA256}, IR sha256 {ir_sha256}, contents sha256 {contents_sha256}.")
}

/// `text` (a generated file, its first line the header) with the stamp inserted as its
/// second line: this codegen, the IR text's hash, and the hash of `text` itself.
pub fn stamp(text: &str, ir_sha256: &str) -> String {
    let (first, rest) = text.split_once('\n').unwrap_or((text, ""));
    let contents = sha256(text.as_bytes());
    format!("{first}\n{}\n{rest}", line(ir_sha256, &contents))
}

/// The file without its stamp line and the three hashes the stamp records, if it has one.
fn parts(text: &str) -> Option<(String, [&str; 3])> {
    let (first, rest) = text.split_once('\n')?;
    let (stamp, rest) = rest.split_once('\n')?;
    let fields = stamp.strip_prefix(PREFIX)?.strip_suffix('.')?;
    let (codegen, fields) = fields.split_once(", IR sha256 ")?;
    let (ir, contents) = fields.split_once(", contents sha256 ")?;
    Some((format!("{first}\n{rest}"), [codegen, ir, contents]))
}

/// `text` without its stamp line (as it was before [`stamp`]); unchanged if it has none.
/// Two files made from IR texts that differ only where the file does not look are equal
/// but for their stamps.
pub fn without_stamp(text: &str) -> String {
    parts(text).map_or_else(|| text.to_string(), |(unstamped, _)| unstamped)
}

/// True when `committed` was made by this codegen from an IR text of hash `ir_sha256`
/// and is intact: generating it again would give the same bytes.
pub fn reusable(committed: &str, ir_sha256: &str) -> bool {
    match parts(committed) {
        Some((unstamped, [codegen, ir, contents])) => {
            codegen == CODEGEN_SHA256 && ir == ir_sha256 && contents == sha256(unstamped.as_bytes())
        }
        None => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "// header\n//! docs\npub const N: usize = 2;\n";

    #[test]
    fn a_stamped_file_is_reusable_for_its_ir_only() {
        let ir = sha256(b"ir");
        let text = stamp(FILE, &ir);
        assert!(text.starts_with("// header\n// Stamp: codegen sha256 "));
        assert!(text.ends_with("//! docs\npub const N: usize = 2;\n"));
        assert!(reusable(&text, &ir));
        assert!(!reusable(&text, &sha256(b"other ir")));
        assert!(!reusable(FILE, &ir), "an unstamped file is never reused");
        assert_eq!(without_stamp(&text), FILE);
        assert_eq!(without_stamp(FILE), FILE);
    }

    #[test]
    fn a_hand_edit_breaks_the_seal() {
        let ir = sha256(b"ir");
        let text = stamp(FILE, &ir).replace("N: usize = 2", "N: usize = 3");
        assert!(!reusable(&text, &ir));
    }

    #[test]
    fn another_codegen_is_not_reused() {
        let ir = sha256(b"ir");
        let text = stamp(FILE, &ir).replacen(CODEGEN_SHA256, &sha256(b"old codegen"), 1);
        assert!(!reusable(&text, &ir));
    }
}
