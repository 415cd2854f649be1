//! The C library of a one-link pendulum (m l² θ̈ = −m g l sin θ + τ), with one input and
//! without any: the text, and, where gcc is installed, that it compiles warning-free and
//! computes θ̈ (with `NULL` for u and B when there are no inputs), and reports an m that is
//! not positive definite.

use super::{files, header, source};
use crate::ir::Ir;
use serde_json::json;

/// The pendulum's IR, with `nu` = 0 or 1 inputs.
fn pendulum(nu: usize) -> Ir {
    let quantity = |name: &str, unit: &str, default: Option<f64>| json!({"name": name, "unit": unit, "meaning": name, "latex": name, "default": default});
    let out = |name: &str, rows: usize, cols: usize, entries: serde_json::Value| json!({"name": name, "rows": rows, "cols": cols, "entries": entries});
    let gravity = json!([
        ["input", "q", 0],
        ["sin", 0],
        ["input", "p", 0],
        ["input", "p", 1],
        ["input", "p", 2],
        ["mul", 2, 3],
        ["mul", 5, 4],
        ["mul", 6, 1],
        ["neg", 7]
    ]);
    let stiffness = json!([
        ["input", "q", 0],
        ["cos", 0],
        ["input", "p", 0],
        ["input", "p", 1],
        ["input", "p", 2],
        ["mul", 2, 3],
        ["mul", 5, 4],
        ["mul", 6, 1],
        ["neg", 7]
    ]);
    let se_entries = if nu == 1 {
        json!([[0, 0, 0]])
    } else {
        json!([])
    };
    let inputs: Vec<_> = (0..nu).map(|_| quantity("tau", "N*m", None)).collect();
    let doc = json!({
        "ir_version": 1,
        "model": {"name": "pendulum", "title": "Pendulum", "description": "One link",
                  "source": "pendulum.py", "source_sha256": "0",
                  "equations": {"mass_matrix": "(1)"}},
        "generator": {},
        "sizes": {"q": 1, "qr_dot": 1, "u": nu, "p": 3},
        "coordinates": [quantity("theta", "rad", None)],
        "quasi_velocities": [quantity("omega", "rad/s", None)],
        "inputs": inputs,
        "parameters": [quantity("m", "kg", Some(2.0)), quantity("l", "m", Some(0.5)),
                       quantity("g", "m/s^2", Some(-9.81))],
        "notes": [],
        "functions": [
            {"name": "mass_matrix", "arguments": ["q", "p"],
             "tape": [["input", "p", 0], ["input", "p", 1], ["sq", 1], ["mul", 0, 2]],
             "outputs": [out("m", 1, 1, json!([[0, 0, 3]]))]},
            {"name": "forces", "arguments": ["q", "qr_dot", "p"], "tape": gravity,
             "outputs": [out("f", 1, 1, json!([[0, 0, 8]]))]},
            {"name": "input_matrix", "arguments": ["q", "p"], "tape": [["const", 1.0]],
             "outputs": [out("se", 1, nu, se_entries)]},
            {"name": "velocity_map", "arguments": ["q", "p"], "tape": [["const", 1.0]],
             "outputs": [out("s_t", 1, 1, json!([[0, 0, 0]]))]},
            {"name": "energy", "arguments": ["q", "qr_dot", "p"], "tape": [["const", 0.0]],
             "outputs": [out("kinetic", 1, 1, json!([])), out("potential", 1, 1, json!([])),
                         out("dissipation", 1, 1, json!([]))]},
            {"name": "residual_jacobian", "arguments": ["q", "qr_dot", "qr_ddot", "u", "p"],
             "tape": stiffness,
             "outputs": [out("dr_dq", 1, 1, json!([[0, 0, 8]])), out("dr_dqr", 1, 1, json!([]))]},
            {"name": "velocity_jacobian", "arguments": ["q", "qr_dot", "p"],
             "tape": [["const", 0.0]], "outputs": [out("dqdot_dq", 1, 1, json!([]))]},
            {"name": "parameter_jacobian", "arguments": ["q", "qr_dot", "qr_ddot", "u", "p"],
             "tape": [["const", 0.0]], "outputs": [out("dr_dp", 1, 3, json!([]))]}
        ],
        "latex": {}
    });
    Ir::parse("pendulum.json", &doc.to_string()).unwrap()
}

#[test]
fn the_header_declares_sizes_and_both_precisions() {
    let h = header(&pendulum(1));
    assert!(h.starts_with(crate::HEADER));
    for want in [
        "#ifndef TWBR_PENDULUM_H",
        "#define TWBR_PENDULUM_NQ 1",
        "#define TWBR_PENDULUM_NU 1",
        "#define TWBR_PENDULUM_NP 3",
        "extern \"C\" {",
        "void twbr_pendulum_default_params(double *p);",
        "void twbr_pendulum_mass_matrix(const double *q, const double *p, double *m);",
        "int twbr_pendulum_state_derivative(const double *q, const double *qr_dot, \
         const double *u, const double *p, double *q_dot, double *qr_ddot);",
        "int twbr_pendulum_linearize_f32(const float *q, const float *qr_dot, \
         const float *u, const float *p, float *a, float *b);",
        "void twbr_pendulum_energy(const double *q, const double *qr_dot, const double *p, \
         double *kinetic, double *potential, double *dissipation);",
        "Equation (1) of the model's source.",
    ] {
        assert!(h.contains(want), "missing {want:?} in\n{h}");
    }
    assert_eq!(
        h.matches("Equation").count(),
        2,
        "only m cites (1), in f64 and f32"
    );
}

#[test]
fn the_source_is_straight_line_c_in_double_and_float() {
    let c = source(&pendulum(1));
    for want in [
        "#include <math.h>",
        "#include \"twbr_pendulum.h\"",
        "    const double t0 = p[1] * p[1];",
        "    m[0] = t1; /* m11 */",
        "    p[2] = -9.81; /* g [m/s^2] */",
        "    p[2] = -9.81f; /* g [m/s^2] */",
        "const float t0 = sinf(q[0]);",
        "    (void)u;",
        "static void twbr_pendulum_velocity_jacobian_f32(",
        "static void twbr_pendulum_dynamics(const double *q, const double *qr_dot, \
         const double *p, double *m, double *f, double *se, double *s_t)",
    ] {
        assert!(c.contains(want), "missing {want:?} in\n{c}");
    }
    assert!(!c.contains("malloc") && !c.contains("static double"));
}

#[test]
fn literals_read_back_exactly_in_their_type() {
    use super::Precision::{F32, F64};
    assert_eq!(F64.literal(0.1), "0.1");
    assert_eq!(F64.operand(-2.0), "(-2.0)");
    assert_eq!(F64.literal(1e-300), "1e-300");
    assert_eq!(F32.literal(0.1), "0.1f");
    assert_eq!(F32.literal(3.0), "3.0f");
    assert_eq!(F32.literal(-1e300), "-HUGE_VALF");
    assert_eq!(F32.math("atan2"), "atan2f");
}

#[test]
fn without_inputs_se_is_not_written() {
    let c = source(&pendulum(0));
    assert!(c.contains("(void)se;"), "{c}");
    assert!(
        c.contains("se[1]"),
        "a buffer of length 1 in place of NK x 0"
    );
    assert!(header(&pendulum(0)).contains("#define TWBR_PENDULUM_NU 0"));
}

/// Compiles the files and a `main` with gcc's strictest flags and runs it.
fn compile_and_run(nu: usize, main: &str) -> Option<String> {
    let gcc = std::process::Command::new("gcc").arg("--version").output();
    if gcc.map(|o| !o.status.success()).unwrap_or(true) {
        eprintln!("gcc not found: the C is not compiled");
        return None;
    }
    let dir = std::env::temp_dir().join(format!("twbr-codegen-c-{}-{nu}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (path, text) in files(&pendulum(nu)) {
        std::fs::write(dir.join(path.rsplit('/').next().unwrap()), text).unwrap();
    }
    std::fs::write(dir.join("main.c"), main).unwrap();
    let exe = dir.join("main");
    let out = std::process::Command::new("gcc")
        .args([
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
            "-O2",
        ])
        .arg(dir.join("main.c"))
        .arg(dir.join("twbr_pendulum.c"))
        .arg("-o")
        .arg(&exe)
        .arg("-lm")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = std::process::Command::new(&exe).output().unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(run.status.success(), "{:?}", run.status);
    Some(String::from_utf8(run.stdout).unwrap())
}

#[test]
fn it_compiles_and_computes_the_pendulum() {
    for nu in [0, 1] {
        let main = format!(
            r#"#include <stdio.h>
#include "twbr_pendulum.h"
int main(void)
{{
    double q[1] = {{0.5}}, w[1] = {{0.0}}, u[1] = {{1.0}}, p[TWBR_PENDULUM_NP];
    double qd[1], wd[1], a[4], b[2];
    float qf[1] = {{0.5f}}, wf[1] = {{0.0f}}, uf[1] = {{1.0f}}, pf[3], qdf[1], wdf[1];
    (void)u; (void)uf; (void)b;
    twbr_pendulum_default_params(p);
    twbr_pendulum_default_params_f32(pf);
    if (twbr_pendulum_state_derivative(q, w, {u}, p, qd, wd)) return 1;
    if (twbr_pendulum_linearize(q, w, {u}, p, a, {bp})) return 1;
    if (twbr_pendulum_state_derivative_f32(qf, wf, {uf}, pf, qdf, wdf)) return 1;
    printf("%.17g %.17g %.17g %.9g\n", wd[0], a[2], {b}, (double)wdf[0]);
    p[0] = 0.0; /* m = 0: not positive definite */
    return twbr_pendulum_state_derivative(q, w, {u}, p, qd, wd) == 1 ? 0 : 4;
}}
"#,
            b = if nu == 1 { "b[1]" } else { "0.0" },
            u = if nu == 1 { "u" } else { "NULL" },
            uf = if nu == 1 { "uf" } else { "NULL" },
            bp = if nu == 1 { "b" } else { "NULL" },
        );
        let Some(out) = compile_and_run(nu, &main) else {
            return;
        };
        let v: Vec<f64> = out.split_whitespace().map(|x| x.parse().unwrap()).collect();
        let (m, l, g, theta) = (2.0_f64, 0.5_f64, -9.81_f64, 0.5_f64);
        let ml2 = m * l * l;
        let want = (-m * g * l * theta.sin() + nu as f64) / ml2;
        assert!((v[0] - want).abs() < 1e-14, "{} vs {want}", v[0]);
        assert!(
            (v[1] + m * g * l * theta.cos() / ml2).abs() < 1e-14,
            "A21 {}",
            v[1]
        );
        assert!((v[2] - nu as f64 / ml2).abs() < 1e-14, "B21 {}", v[2]);
        assert!((v[3] - want).abs() < 1e-5 * want.abs(), "f32 {}", v[3]);
    }
}
