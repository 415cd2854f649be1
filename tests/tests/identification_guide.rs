//! The worked example of docs/identification.md ("A worked example"), run command by
//! command with the built `twbr` in a scratch folder: each command exits 0, and the
//! ```` ```json ```` block is `twbr identify`'s output (numbers to 1e-12 of their size).

mod binary;
mod doc_commands;

use doc_commands::{run_twbr_steps, section, steps};

#[test]
fn the_identification_example_runs_as_documented() {
    let text = section("docs/identification.md", "## A worked example");
    let steps = steps(&text);
    assert_eq!(steps.len(), 2, "a simulation and its identification");
    assert!(
        steps[1].stdout.is_some(),
        "the identification's output is in the document"
    );
    let (scratch, _) = run_twbr_steps(&binary::twbr(), &text);
    assert!(scratch.path().join("run/double_pendulum.csv").exists());
}
