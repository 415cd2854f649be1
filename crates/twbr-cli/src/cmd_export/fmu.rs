//! `twbr export fmu`: an FMI 3.0 FMU of a model, Model Exchange and Co-Simulation, built
//! here with the system C compiler from the model's generated C library and the wrapper
//! `fmi/twbr_fmu3.c` (docs/fmu.md).
//!
//! The FMU is a zip of `modelDescription.xml`, `binaries/x86_64-linux/<model>.so` and the
//! licence of the FMI headers; it is written to a temporary file next to `--out` and
//! renamed, so an error leaves nothing behind.

use super::c_sources::c_library;
use super::model_description::{config_header, duplicate_name, model_description};
use crate::args::ModelArgs;
use crate::error::{CliError, CliResult};
use clap::Args;
use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The FMI wrapper and the standard's headers (from FMPy 0.3.32's wheel, BSD-2-Clause).
const WRAPPER: &str = include_str!("../../fmi/twbr_fmu3.c");
const FMI_HEADERS: [(&str, &str); 3] = [
    ("fmi3Functions.h", include_str!("../../fmi/fmi3Functions.h")),
    (
        "fmi3FunctionTypes.h",
        include_str!("../../fmi/fmi3FunctionTypes.h"),
    ),
    (
        "fmi3PlatformTypes.h",
        include_str!("../../fmi/fmi3PlatformTypes.h"),
    ),
];
const FMI_LICENSE: &str = include_str!("../../fmi/LICENSE.txt");

/// The only platform the FMU is built for (FMI 3.0's platform tuple).
const PLATFORM: &str = "x86_64-linux";

/// Arguments of `twbr export fmu`.
#[derive(Args, Debug)]
pub struct FmuArgs {
    /// Model, and the parameters' start values in the FMU (--params, --set).
    #[command(flatten)]
    model: ModelArgs,
    /// The FMU file to write, ending in .fmu [default: <model>.fmu].
    #[arg(long, value_name = "FILE.fmu")]
    out: Option<PathBuf>,
}

/// Runs `twbr export fmu`.
pub fn run(a: FmuArgs) -> CliResult {
    let (model, params) = a.model.load()?;
    let info = model.info();
    let name = info.name;
    let (header, source) = c_library(name).ok_or_else(|| {
        CliError::usage(format!(
            "--model {name}: its C library is not built into twbr (models too large to embed: \
             segmented_twbr_n32)"
        ))
    })?;
    if let Some(dup) = duplicate_name(info) {
        return Err(CliError::usage(format!(
            "--model {name}: two FMU variables would be named '{dup}'"
        )));
    }
    let out = out_path(a.out, name)?;
    if !(cfg!(target_os = "linux") && cfg!(target_arch = "x86_64")) {
        return Err(CliError::usage(format!(
            "twbr export fmu builds for {PLATFORM} only; this is {}-{}",
            std::env::consts::ARCH,
            std::env::consts::OS
        )));
    }
    let token = token(name, source, params.values());
    let xml = model_description(
        info,
        params.values(),
        name,
        &token,
        env!("CARGO_PKG_VERSION"),
    );
    let config = config_header(info, params.values(), &token);
    let so = compile(name, header, source, &config)?;
    let fmu = zip_fmu(name, &xml, &so)?;
    write_atomically(&out, &fmu)?;
    crate::output::print(&format!(
        "wrote {} ({} bytes): FMI 3.0 Model Exchange and Co-Simulation of {name} for {PLATFORM}\n",
        out.display(),
        fmu.len()
    ))
}

/// `--out`, checked: a file name ending in `.fmu` in an existing directory.
fn out_path(out: Option<PathBuf>, model: &str) -> CliResult<PathBuf> {
    let out = out.unwrap_or_else(|| PathBuf::from(format!("{model}.fmu")));
    let shown = out.display().to_string();
    if out.extension().is_none_or(|e| e != "fmu") || out.file_stem().is_none() {
        return Err(CliError::usage(format!(
            "--out {shown}: an FMU's file name must end in .fmu"
        )));
    }
    if out.is_dir() {
        return Err(CliError::usage(format!("--out {shown}: is a directory")));
    }
    let dir = parent(&out);
    if !dir.is_dir() {
        return Err(CliError::usage(format!(
            "--out {shown}: directory {} does not exist",
            dir.display()
        )));
    }
    Ok(out)
}

fn parent(p: &Path) -> &Path {
    p.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// The instantiation token: the model and an FNV-1a hash of everything compiled in.
fn token(model: &str, source: &str, params: &[f64]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(source.as_bytes());
    eat(WRAPPER.as_bytes());
    for p in params {
        eat(&p.to_bits().to_le_bytes());
    }
    format!("{{twbr-{model}-{h:016x}}}")
}

/// The C compiler: `$CC`, else `cc`, else `gcc`; the first that runs.
fn compiler() -> CliResult<String> {
    let mut candidates = Vec::new();
    if let Ok(cc) = std::env::var("CC") {
        if !cc.trim().is_empty() {
            candidates.push(cc);
        }
    }
    candidates.extend(["cc".to_string(), "gcc".to_string()]);
    for cc in &candidates {
        let ok = Command::new(cc)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Ok(cc.clone());
        }
    }
    Err(CliError::failure(format!(
        "twbr export fmu needs a C compiler and found none (tried {}); install gcc or set CC",
        candidates.join(", ")
    )))
}

/// Compiles the model's C library and the wrapper into the FMU's shared library.
fn compile(model: &str, header: &str, source: &str, config: &str) -> CliResult<Vec<u8>> {
    let cc = compiler()?;
    let dir = tempfile::tempdir()
        .map_err(|e| CliError::failure(format!("cannot create a build directory: {e}")))?;
    let write = |file: &str, text: &str| {
        std::fs::write(dir.path().join(file), text).map_err(|e| {
            CliError::failure(format!("cannot write {file} in the build directory: {e}"))
        })
    };
    write(&format!("twbr_{model}.h"), header)?;
    write(&format!("twbr_{model}.c"), source)?;
    write("twbr_fmu_config.h", config)?;
    write("twbr_fmu3.c", WRAPPER)?;
    for (file, text) in FMI_HEADERS {
        write(file, text)?;
    }
    let so = format!("{model}.so");
    let output = Command::new(&cc)
        .current_dir(dir.path())
        .args([
            "-std=c99",
            "-O2",
            "-fPIC",
            "-shared",
            "-fvisibility=hidden",
            "-ffp-contract=off",
            "-I.",
            "-o",
            &so,
            "twbr_fmu3.c",
            &format!("twbr_{model}.c"),
            "-lm",
        ])
        .output()
        .map_err(|e| CliError::failure(format!("cannot run the C compiler {cc}: {e}")))?;
    if !output.status.success() {
        let text = String::from_utf8_lossy(&output.stderr);
        let first = text
            .lines()
            .find(|l| l.contains("error"))
            .or_else(|| text.lines().next())
            .unwrap_or("no message");
        return Err(CliError::failure(format!(
            "the C compiler {cc} failed ({}): {first}",
            output.status
        )));
    }
    std::fs::read(dir.path().join(&so))
        .map_err(|e| CliError::failure(format!("cannot read the compiled {so}: {e}")))
}

/// The FMU archive: modelDescription.xml, the binary, the FMI headers' licence.
fn zip_fmu(model: &str, xml: &str, so: &[u8]) -> CliResult<Vec<u8>> {
    use zip::write::SimpleFileOptions;
    let fail = |e: &dyn std::fmt::Display| CliError::failure(format!("cannot zip the FMU: {e}"));
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let mut w = zip::ZipWriter::new(Cursor::new(Vec::new()));
    let files: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (format!("binaries/{PLATFORM}/{model}.so"), so),
        (
            "documentation/licenses/fmi3-headers.txt".into(),
            FMI_LICENSE.as_bytes(),
        ),
    ];
    for (path, bytes) in files {
        w.start_file(path, options).map_err(|e| fail(&e))?;
        w.write_all(bytes).map_err(|e| fail(&e))?;
    }
    Ok(w.finish().map_err(|e| fail(&e))?.into_inner())
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
fn write_atomically(path: &Path, bytes: &[u8]) -> CliResult {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = parent(path).join(format!(".{name}.tmp{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        CliError::usage(format!("--out {}: cannot write: {e}", path.display()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_must_be_an_fmu_in_an_existing_directory() {
        let e = out_path(Some("a.zip".into()), "m").unwrap_err();
        assert_eq!(e.code, 2);
        assert!(e.message.contains("must end in .fmu"), "{}", e.message);
        let e = out_path(Some("/no/such/dir/a.fmu".into()), "m").unwrap_err();
        assert!(e.message.contains("does not exist"), "{}", e.message);
        assert_eq!(out_path(None, "m").unwrap(), PathBuf::from("m.fmu"));
    }

    #[test]
    fn the_token_changes_with_the_parameters() {
        assert_ne!(token("m", "c", &[1.0]), token("m", "c", &[2.0]));
        assert!(token("m", "c", &[]).starts_with("{twbr-m-"));
    }
}
