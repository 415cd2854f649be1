//! `twbr lqr --c-header FILE.h`: the designed gain as a C99 header for firmware that
//! calls the generated C library (`crates/twbr-model/c/twbr_<model>.h`): the operating
//! point x* = [q*, q̇r*] and u*, the design state's indices in x, and K, so that the
//! firmware computes u = u* − K·(x_d − x_d*).

use nalgebra::DMatrix;

/// What the header holds.
pub struct Gain<'a> {
    /// The model's name (the prefix of every identifier).
    pub model: &'a str,
    /// The names of x = [q, q̇r], in order.
    pub state: &'a [&'a str],
    /// The indices in x of the design state, in the order of K's columns.
    pub design: &'a [usize],
    /// x* = [q*, q̇r*].
    pub x0: &'a [f64],
    /// u*.
    pub u0: &'a [f64],
    /// The names of the inputs.
    pub inputs: &'a [&'a str],
    /// K, NU × ND.
    pub k: &'a DMatrix<f64>,
    /// The sampling period of a discrete design; `None` for a continuous one.
    pub dt: Option<f64>,
    /// The command line that wrote it.
    pub command: &'a str,
}

/// A C double literal that reads back as exactly `v` (Rust's shortest round trip).
fn literal(v: f64) -> String {
    format!("{v:e}")
}

fn list(values: impl Iterator<Item = String>) -> String {
    values.collect::<Vec<_>>().join(", ")
}

/// The header's text.
pub fn render(g: &Gain) -> String {
    let upper = g.model.to_uppercase();
    let guard = format!("TWBR_{upper}_GAIN_H");
    let (nu, nd) = (g.k.nrows(), g.k.ncols());
    let mut s = String::new();
    s.push_str(&format!(
        "/* Written by `{}`. Do not edit.\n *\n * The LQR gain of model {} for u = u* - K (x_d - x_d*), where x = [q, qr_dot] is the\n * state of twbr_{}.h and x_d its entries at the indices twbr_{}_gain_design.\n",
        g.command, g.model, g.model, g.model
    ));
    match g.dt {
        Some(dt) => s.push_str(&format!(
            " * Discrete design: the controller samples every {dt} s and holds u (ZOH).\n"
        )),
        None => s.push_str(" * Continuous-time design.\n"),
    }
    s.push_str(" */\n");
    s.push_str(&format!("#ifndef {guard}\n#define {guard}\n\n"));
    if let Some(dt) = g.dt {
        s.push_str(&format!(
            "/* Sampling period, s. */\n#define TWBR_{upper}_GAIN_DT {}\n",
            literal(dt)
        ));
    }
    s.push_str(&format!(
        "/* Size of the design state x_d. */\n#define TWBR_{upper}_GAIN_ND {nd}\n\n"
    ));
    let design_names = list(g.design.iter().map(|&i| g.state[i].to_string()));
    s.push_str(&format!(
        "/* Index in x of each design-state entry: {design_names}. */\nstatic const int twbr_{}_gain_design[{nd}] = {{{}}};\n\n",
        g.model,
        list(g.design.iter().map(|i| i.to_string()))
    ));
    s.push_str(&format!(
        "/* The operating point x* = [{}]. */\nstatic const double twbr_{}_gain_x0[{}] = {{{}}};\n\n",
        g.state.join(", "),
        g.model,
        g.x0.len(),
        list(g.x0.iter().map(|v| literal(*v)))
    ));
    s.push_str(&format!(
        "/* The torques u* = [{}] at the operating point, N m. */\nstatic const double twbr_{}_gain_u0[{nu}] = {{{}}};\n\n",
        g.inputs.join(", "),
        g.model,
        list(g.u0.iter().map(|v| literal(*v)))
    ));
    let rows = (0..nu).map(|r| format!("{{{}}}", list((0..nd).map(|c| literal(g.k[(r, c)])))));
    s.push_str(&format!(
        "/* K, one row per input, one column per design-state entry. */\nstatic const double twbr_{}_gain_k[{nu}][{nd}] = {{\n    {}\n}};\n\n",
        g.model,
        rows.collect::<Vec<_>>().join(",\n    ")
    ));
    s.push_str(&format!("#endif /* {guard} */\n"));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literals_read_back_exactly() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -19.94239658837708,
            7.500000000000001e-1,
            5e-3,
            1e-300,
        ] {
            assert_eq!(literal(v).parse::<f64>().unwrap().to_bits(), v.to_bits());
        }
    }

    #[test]
    fn the_header_declares_what_the_firmware_reads() {
        let k = DMatrix::from_row_slice(1, 2, &[-2.5, 0.125]);
        let h = render(&Gain {
            model: "toy",
            state: &["a", "b", "a_dot"],
            design: &[1, 2],
            x0: &[0.0, 0.5, 0.0],
            u0: &[0.25],
            inputs: &["tau"],
            k: &k,
            dt: Some(0.01),
            command: "twbr lqr",
        });
        for line in [
            "#define TWBR_TOY_GAIN_DT 1e-2",
            "#define TWBR_TOY_GAIN_ND 2",
            "static const int twbr_toy_gain_design[2] = {1, 2};",
            "static const double twbr_toy_gain_x0[3] = {0e0, 5e-1, 0e0};",
            "static const double twbr_toy_gain_u0[1] = {2.5e-1};",
            "    {-2.5e0, 1.25e-1}",
        ] {
            assert!(h.lines().any(|l| l == line), "no line {line:?} in\n{h}");
        }
        assert!(h.starts_with("/* Written by `twbr lqr`."));
        assert!(h.ends_with("#endif /* TWBR_TOY_GAIN_H */\n"));
    }
}
