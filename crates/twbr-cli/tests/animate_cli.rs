//! `twbr animate` and `twbr simulate --animate`: the page is self-contained, the GIF
//! decodes with the frames it should have and they differ, the sidecar names the model,
//! and bad input exits 2 with one line and writes nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

fn fresh_dir(tag: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "animate-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn twbr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twbr"))
        .args(args)
        .output()
        .expect("run twbr")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "twbr failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn pendulum_run(dir: &Path) -> PathBuf {
    ok(&twbr(&[
        "simulate",
        "--model",
        "double_pendulum",
        "--init",
        "theta_1=1",
        "--t-end",
        "2",
        "--dt",
        "0.01",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]));
    dir.join("double_pendulum.csv")
}

fn refused(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.lines().count(), 1, "not one line: {err:?}");
    assert!(err.contains(needle), "{err:?} does not mention {needle:?}");
}

#[test]
fn the_gif_has_one_frame_per_tick_and_they_differ() {
    let dir = fresh_dir("gif");
    let csv = pendulum_run(&dir);
    let gif = dir.join("p.gif");
    ok(&twbr(&[
        "animate",
        csv.to_str().unwrap(),
        "--gif",
        gif.to_str().unwrap(),
        "--fps",
        "10",
    ]));
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = options
        .read_info(std::fs::File::open(&gif).unwrap())
        .unwrap();
    let (w, h) = (usize::from(dec.width()), usize::from(dec.height()));
    let mut frames: Vec<Vec<u8>> = Vec::new();
    while let Some(f) = dec.read_next_frame().unwrap() {
        assert_eq!((usize::from(f.width), usize::from(f.height)), (w, h));
        assert_eq!(f.delay, 10);
        frames.push(f.buffer.to_vec());
    }
    // t = 0, 0.1, …, 2: 21 frames at 10 frames per second and speed 1.
    assert_eq!(frames.len(), 21);
    let differing =
        |a: &[u8], b: &[u8]| a.chunks(4).zip(b.chunks(4)).filter(|(x, y)| x != y).count();
    for pair in frames.windows(2) {
        assert!(
            differing(&pair[0], &pair[1]) > 50,
            "two successive frames are the same"
        );
    }
    // Drawn: many pixels are not the background.
    let background = &frames[0][..4];
    let drawn = frames[0].chunks(4).filter(|p| p != &background).count();
    assert!(
        drawn > w * h / 100,
        "frame 0 is nearly blank ({drawn} pixels)"
    );
}

#[test]
fn simulate_animate_writes_a_self_contained_page_and_the_sidecar() {
    let dir = fresh_dir("page");
    let out = ok(&twbr(&[
        "simulate",
        "--model",
        "rolling_disc",
        "--init",
        "theta_dot=5",
        "--init",
        "phi_dot=10",
        "--t-end",
        "1",
        "--dt",
        "0.01",
        "--animate",
        "--out",
        dir.to_str().unwrap(),
    ]));
    assert!(out.contains("rolling_disc.html"), "{out}");
    let page = std::fs::read_to_string(dir.join("rolling_disc.html")).unwrap();
    // The one URL in it is a name, never fetched: the XHTML namespace, in three.js's
    // document.createElementNS.
    let page_urls = page.replace("\"http://www.w3.org/1999/xhtml\"", "");
    for word in [
        "http://",
        "https://",
        "<script src",
        "<link",
        "import(",
        "fetch(",
    ] {
        assert!(!page_urls.contains(word), "the page refers to {word}");
    }
    assert!(page.contains("\"model\":\"rolling_disc\""));
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("rolling_disc.run.json")).unwrap())
            .unwrap();
    assert_eq!(side["model"], "rolling_disc");
    assert_eq!(side["parameters"]["radius"], 0.05);
    // `twbr animate` reads the model from the sidecar and writes the same page.
    let again = dir.join("again.html");
    ok(&twbr(&[
        "animate",
        dir.join("rolling_disc.csv").to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]));
    assert!(
        std::fs::read_to_string(again).unwrap() == page,
        "the pages differ"
    );
}

#[test]
fn bad_input_exits_2_with_one_line_and_writes_nothing() {
    let dir = fresh_dir("bad");
    let csv = pendulum_run(&dir);
    let page = dir.join("x.html");
    let page_s = page.to_str().unwrap();
    let csv_s = csv.to_str().unwrap();
    refused(
        &twbr(&["animate", csv_s, "--model", "rigid_twbr", "--out", page_s]),
        "is a run of model double_pendulum",
    );
    std::fs::remove_file(dir.join("double_pendulum.run.json")).unwrap();
    refused(
        &twbr(&["animate", csv_s, "--out", page_s]),
        "give --model NAME",
    );
    refused(
        &twbr(&["animate", csv_s, "--model", "rigid_twbr", "--out", page_s]),
        "no column x, y, alpha, theta_b, phi_l, phi_r of model rigid_twbr",
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let cells: Vec<&str> = lines[5].split(',').collect();
    lines[5] = std::iter::once("0.04")
        .chain(std::iter::once("NaN"))
        .chain(cells[2..].iter().copied())
        .collect::<Vec<_>>()
        .join(",");
    let bad = dir.join("nan.csv");
    std::fs::write(&bad, lines.join("\n")).unwrap();
    refused(
        &twbr(&[
            "animate",
            bad.to_str().unwrap(),
            "--model",
            "double_pendulum",
            "--out",
            page_s,
        ]),
        "line 6: theta_1 = NaN is not finite",
    );
    refused(
        &twbr(&[
            "animate",
            csv_s,
            "--model",
            "double_pendulum",
            "--fps",
            "0",
            "--out",
            page_s,
        ]),
        "--fps",
    );
    assert!(!page.exists());
}
