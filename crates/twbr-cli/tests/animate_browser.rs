//! The animation page in a real browser: headless Chromium (Debian's `chromium`, which
//! `cargo xtask test` installs when missing and then requires through
//! TWBR_REQUIRE_CHROMIUM; WebGL on its software renderer, SwiftShader) loads the page of
//! each run at `?t=0` and `?t=T/2` with the network shut off, and the test checks that the
//! scene is drawn (not blank), that the two frames differ in the scene, and that the page
//! logged no error. The paper's fall, the coin and the double pendulum. A
//! second test draws a scene where the order of the bodies matters (a cube standing on a
//! slab, farther than the slab's centre: the painter's algorithm of the earlier viewer
//! painted the slab over it) and reads the colours at the cube's pixels. Screenshots are
//! kept in `target/tmp/animate-browser/` and `target/tmp/animate-depth/`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const WIDTH: usize = 900;
const HEIGHT: usize = 600;
/// The scene's part of a screenshot: right of the panel, above the controls.
const SCENE_X: usize = 290;
const SCENE_Y1: usize = 550;

fn chromium() -> Option<String> {
    let name = std::env::var("TWBR_CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let works = Command::new(&name)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    works.then_some(name)
}

fn browse(browser: &str, profile: &Path, what: &[&str], url: &str) -> Output {
    Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            // WebGL without a GPU: ANGLE on SwiftShader, allowed explicitly.
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--host-resolver-rules=MAP * ~NOTFOUND",
            "--hide-scrollbars",
            "--virtual-time-budget=1500",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={WIDTH},{HEIGHT}"))
        .args(what)
        .arg(url)
        .output()
        .expect("run chromium")
}

/// RGB rows of a PNG screenshot.
fn decode(path: &Path) -> Vec<[u8; 3]> {
    let dec = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width as usize, info.height as usize), (WIDTH, HEIGHT));
    let step = info.color_type.samples();
    buf[..info.buffer_size()]
        .chunks(step)
        .map(|p| [p[0], p[1], p[2]])
        .collect()
}

fn scene_pixels(img: &[[u8; 3]]) -> impl Iterator<Item = (usize, [u8; 3])> + '_ {
    img.iter()
        .enumerate()
        .filter(|(i, _)| i % WIDTH >= SCENE_X && i / WIDTH < SCENE_Y1)
        .map(|(i, p)| (i, *p))
}

fn twbr(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_twbr"))
        .args(args)
        .output()
        .expect("run twbr");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The browser, or `None` (the test skips) when it is not installed and not required.
fn required_chromium(test: &str) -> Option<String> {
    let browser = chromium();
    if browser.is_none() {
        assert!(
            std::env::var_os("TWBR_REQUIRE_CHROMIUM").is_none(),
            "chromium is required (TWBR_REQUIRE_CHROMIUM is set) but not installed"
        );
        eprintln!(
            "\n\n*** SKIPPED {test}: chromium is not installed (cargo xtask test installs it)\n"
        );
    }
    browser
}

/// The page's DOM after it ran: drawn, and no error logged.
fn assert_drawn_without_errors(case: &str, dom: &Output) {
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains("data-status=\"drawn\""),
        "{case}: the page did not draw: {}",
        dom.split("<pre id=\"errors\"").nth(1).unwrap_or("")
    );
    assert!(
        dom.contains("data-errors=\"0\""),
        "{case}: the page logged errors: {}",
        dom.split("<pre id=\"errors\"").nth(1).unwrap_or("")
    );
}

#[test]
fn pages_draw_the_moving_bodies_in_headless_chromium() {
    let Some(browser) = required_chromium("pages_draw_the_moving_bodies_in_headless_chromium")
    else {
        return;
    };
    let dir: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join("animate-browser");
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.to_str().unwrap();
    // One run per kind of drawing: Hominid 1 (wheels as discs, the trunk's boxes), the
    // coin (a leaning disc), the double pendulum (no wheel). The paper's other scenarios
    // (flexibility, yaw) draw the same bodies; three Chromium runs each cost about 5 s of
    // CPU, so they are left out.
    let runs: [(&str, &str, &[&str]); 3] = [
        ("fall", "fall", &["fall"]),
        (
            "rolling_disc",
            "rolling_disc",
            &[
                "--model",
                "rolling_disc",
                "--init",
                "theta_dot=5",
                "--init",
                "phi_dot=10",
            ],
        ),
        (
            "double_pendulum",
            "double_pendulum",
            &["--model", "double_pendulum", "--init", "theta_1=1"],
        ),
    ];
    let t_end = 2.0;
    for (case, stem, args) in runs {
        let mut all = vec!["simulate"];
        all.extend_from_slice(args);
        all.extend_from_slice(&[
            "--t-end",
            "2",
            "--dt",
            "0.01",
            "--animate",
            "--quiet",
            "--out",
            out,
        ]);
        twbr(&all);
        let page = dir.join(format!("{stem}.html"));
        let url = |t: f64| format!("file://{}?t={t}", page.display());
        let profile = dir.join(format!("profile-{case}"));
        let dom = browse(&browser, &profile, &["--dump-dom"], &url(0.0));
        assert_drawn_without_errors(case, &dom);
        let dom = String::from_utf8_lossy(&dom.stdout);
        assert!(dom.contains("t = 0.000 s"), "{case}: not paused at t = 0");
        let mut shots = Vec::new();
        for t in [0.0, t_end / 2.0] {
            let png = dir.join(format!("{case}-t{t}.png"));
            let o = browse(
                &browser,
                &profile,
                &[&format!("--screenshot={}", png.display())],
                &url(t),
            );
            assert!(
                png.exists(),
                "{case}: no screenshot: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            shots.push(decode(&png));
        }
        let background = shots[0][WIDTH * (SCENE_Y1 - 5) + WIDTH - 5];
        let area = (WIDTH - SCENE_X) * SCENE_Y1;
        for (shot, t) in shots.iter().zip(["0", "T/2"]) {
            // Bodies and grid, not the background: the bodies alone are more than this.
            let drawn = scene_pixels(shot)
                .filter(|(_, p)| p.iter().zip(background).any(|(a, b)| a.abs_diff(b) > 40))
                .count();
            assert!(
                drawn * 200 > area,
                "{case} at t = {t}: the scene is blank ({drawn} pixels)"
            );
        }
        let differ = scene_pixels(&shots[0])
            .filter(|(i, p)| *p != shots[1][*i])
            .count();
        assert!(
            differ * 200 > area,
            "{case}: the frames at t = 0 and T/2 differ in only {differ} pixels"
        );
    }
}

/// A blue cube standing on (and 5 cm into) a wide red slab, on the far side of the slab's
/// centre as the default camera sees it: every face of the cube is farther than the
/// centroid of the slab's top, so sorting the faces by their centroids' depth (the
/// painter's algorithm of the earlier viewer, and of the GIF before its depth buffer)
/// paints the slab's top over the cube.
#[test]
fn the_page_draws_the_nearer_body_in_front_where_the_painters_algorithm_fails() {
    use twbr_anim::camera::{Camera, AZIMUTH, DISTANCE, ELEVATION};
    use twbr_anim::Scene;
    let test = "the_page_draws_the_nearer_body_in_front_where_the_painters_algorithm_fails";
    let Some(browser) = required_chromium(test) else {
        return;
    };
    let dir: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join("animate-depth");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (scene, cube) = Scene::cube_on_slab();
    let page = dir.join("depth.html");
    std::fs::write(&page, twbr_anim::html::page(&scene, 1.0)).unwrap();
    let url = format!("file://{}?t=0", page.display());
    let profile = dir.join("profile");
    assert_drawn_without_errors("depth", &browse(&browser, &profile, &["--dump-dom"], &url));
    let png = dir.join("depth.png");
    let o = browse(
        &browser,
        &profile,
        &[&format!("--screenshot={}", png.display())],
        &url,
    );
    assert!(
        png.exists(),
        "no screenshot: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let img = decode(&png);
    // The page's camera is the GIF's (camera.rs): the same point, the same pixel.
    let cam = Camera::orbit(
        scene.centre(&scene.frames[0]),
        AZIMUTH,
        ELEVATION,
        DISTANCE * scene.size,
        WIDTH as f64,
        HEIGHT as f64,
    );
    let at = |p: [f64; 3]| {
        let (x, y, _) = cam.project(p).unwrap();
        assert!(
            x as usize >= SCENE_X && (y as usize) < SCENE_Y1,
            "{p:?} is not in view"
        );
        img[WIDTH * y as usize + x as usize]
    };
    // The cube's centre and a point of it just above the slab: blue, not the slab's red.
    for p in [cube, [cube[0], cube[1], 0.15]] {
        let [r, _, b] = at(p);
        assert!(
            b > r.saturating_add(60),
            "the cube at {p:?} is drawn {:?} (the slab over it?); {}",
            at(p),
            png.display()
        );
    }
    // The slab's top near the camera: red.
    let [r, _, b] = at([0.9 * AZIMUTH.cos(), 0.9 * AZIMUTH.sin(), 0.1]);
    assert!(
        r > b.saturating_add(60),
        "the slab is drawn {:?}; {}",
        [r, b],
        png.display()
    );
}
