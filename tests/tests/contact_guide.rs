//! The worked example of the section "Contact forces" of docs/simulation.md, run command
//! by command with the built `twbr` in a scratch folder: every command exits as the
//! document says (`# exit N: MESSAGE` with exactly that stderr), a ```` ```json ````
//! block is the command's output (numbers to 1e-12 of their size), and each line of a
//! ```` ```text ```` block after a block of commands is a line one of them writes on
//! stderr.

mod binary;
mod doc_commands;

use doc_commands::{blocks, run_twbr_steps, section, steps};

#[test]
fn the_contact_forces_example_runs_as_documented() {
    let text = section("docs/simulation.md", "## Contact forces");
    let n = steps(&text).len();
    assert!(n >= 4, "only {n} commands");
    let (scratch, stderr_lines) = run_twbr_steps(&binary::twbr(), &text);
    let shown: Vec<String> = blocks(&text)
        .windows(2)
        .filter(|p| p[0].lang == "sh" && p[1].lang == "text")
        .flat_map(|p| p[1].lines.clone())
        .collect();
    assert!(!shown.is_empty(), "the section shows no warning");
    for line in shown {
        assert!(
            stderr_lines.contains(&line),
            "no command writes {line:?}:\n{}",
            stderr_lines.join("\n")
        );
    }
    for figure in ["yaw-contact.svg", "yaw-contact.png"] {
        let path = scratch.path().join("out/contact").join(figure);
        assert!(path.exists(), "--mu writes no {figure}");
    }
    let csv = std::fs::read_to_string(scratch.path().join("out/contact/yaw.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for wheel in ["wheel_l", "wheel_r"] {
        for what in ["normal", "longitudinal", "lateral"] {
            assert!(header.contains(&format!("{wheel}_{what}")), "{header}");
        }
    }
}
