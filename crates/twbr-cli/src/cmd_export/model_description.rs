//! The FMU's `modelDescription.xml` (FMI 3.0) and the C configuration header of the
//! wrapper (`fmi/twbr_fmu3.c`), both from the model's `ModelInfo`, with one numbering of
//! the value references (the wrapper's `VR_*`).

use std::fmt::Write as _;
use twbr_model::ModelInfo;

/// The largest step of the Co-Simulation's RK4 by default, s: `twbr simulate`'s `--dt`.
pub const RK4_STEP: f64 = 1e-3;

/// The energy outputs, after the parameters: (name, unit, description).
pub const OUTPUTS: [(&str, &str, &str); 4] = [
    ("kinetic_energy", "J", "kinetic energy T"),
    ("potential_energy", "J", "potential energy U"),
    (
        "energy",
        "J",
        "total energy T + U (the energy column of twbr simulate)",
    ),
    (
        "dissipated_power",
        "W",
        "dissipated power q_dot^T dD/dq_dot of the dissipation function D",
    ),
];

/// Name of the fixed parameter holding the Co-Simulation's largest RK4 step.
pub const STEP_NAME: &str = "rk4_step";

/// A model variable of the FMU, in value-reference order.
struct Variable {
    name: String,
    unit: String,
    description: String,
    kind: Kind,
}

enum Kind {
    Time,
    State { start: f64 },
    Derivative { of: u32 },
    Input,
    Parameter { start: f64 },
    Output,
    Step,
}

/// The FMU's variables for `info` with parameter start values `params`.
fn variables(info: &ModelInfo, params: &[f64]) -> Vec<Variable> {
    let states: Vec<_> = info
        .coordinates
        .iter()
        .chain(info.quasi_velocities)
        .collect();
    let mut v = vec![Variable {
        name: "time".into(),
        unit: "s".into(),
        description: "simulation time".into(),
        kind: Kind::Time,
    }];
    for s in &states {
        v.push(Variable {
            name: s.name.into(),
            unit: s.unit.into(),
            description: s.meaning.into(),
            kind: Kind::State { start: 0.0 },
        });
    }
    for (i, s) in states.iter().enumerate() {
        v.push(Variable {
            name: format!("der({})", s.name),
            unit: per_second(s.unit),
            description: format!("time derivative of {}", s.name),
            kind: Kind::Derivative { of: 1 + i as u32 },
        });
    }
    for s in info.inputs {
        v.push(Variable {
            name: s.name.into(),
            unit: s.unit.into(),
            description: s.meaning.into(),
            kind: Kind::Input,
        });
    }
    for (p, start) in info.parameters.iter().zip(params) {
        v.push(Variable {
            name: p.name.into(),
            unit: p.unit.into(),
            description: if p.positive {
                format!("{} (must be positive)", p.meaning)
            } else {
                p.meaning.into()
            },
            kind: Kind::Parameter { start: *start },
        });
    }
    for (name, unit, description) in OUTPUTS {
        v.push(Variable {
            name: name.into(),
            unit: unit.into(),
            description: description.into(),
            kind: Kind::Output,
        });
    }
    v.push(Variable {
        name: STEP_NAME.into(),
        unit: "s".into(),
        description: "largest step of the Co-Simulation's fixed-step RK4 (a communication \
                      step is cut into equal substeps no longer than this)"
            .into(),
        kind: Kind::Step,
    });
    v
}

/// The unit of the time derivative of a quantity in `unit`.
fn per_second(unit: &str) -> String {
    if unit.is_empty() || unit == "1" {
        "1/s".into()
    } else if let Some(base) = unit.strip_suffix("/s") {
        format!("{base}/s^2")
    } else {
        format!("{unit}/s")
    }
}

/// The name of a variable that two of them share, if any (a parameter named `energy`, …).
pub fn duplicate_name(info: &ModelInfo) -> Option<String> {
    let vars = variables(info, &info.default_params());
    let mut seen = std::collections::HashSet::new();
    vars.into_iter()
        .map(|v| v.name)
        .find(|n| !seen.insert(n.clone()))
}

/// XML text with `&`, `<`, `>`, `"` and `'` escaped.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A double as the shortest text that reads back to it (`{:?}`: 10.0, 0.001, 1e-5).
fn number(x: f64) -> String {
    format!("{x:?}")
}

/// `modelDescription.xml` of the FMU of `info` with parameter start values `params`,
/// model identifier `id` and instantiation token `token`.
pub fn model_description(
    info: &ModelInfo,
    params: &[f64],
    id: &str,
    token: &str,
    version: &str,
) -> String {
    let vars = variables(info, params);
    let mut units: Vec<&str> = vars
        .iter()
        .map(|v| v.unit.as_str())
        .filter(|u| !u.is_empty())
        .collect();
    units.sort_unstable();
    units.dedup();
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" description="{}" generationTool="twbr {} (twbr export fmu)" instantiationToken="{}" variableNamingConvention="flat">"#,
        escape(info.name),
        escape(info.title),
        escape(version),
        escape(token)
    );
    let _ = writeln!(
        x,
        r#"  <ModelExchange modelIdentifier="{id}" canGetAndSetFMUState="false" canSerializeFMUState="false" needsCompletedIntegratorStep="false" providesDirectionalDerivatives="false"/>"#
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{id}" canGetAndSetFMUState="false" canSerializeFMUState="false" canHandleVariableCommunicationStepSize="true" hasEventMode="false" providesDirectionalDerivatives="false"/>"#
    );
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in &units {
        let _ = writeln!(x, r#"    <Unit name="{}"/>"#, escape(u));
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
    let _ = writeln!(x, "  <LogCategories>");
    let _ = writeln!(
        x,
        r#"    <Category name="logStatusError" description="a call failed: m(q) not positive definite, a non-finite state or result, a bad argument"/>"#
    );
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="10.0" stepSize="{}"/>"#,
        number(RK4_STEP)
    );
    let _ = writeln!(x, "  <ModelVariables>");
    for (vr, v) in vars.iter().enumerate() {
        let common = format!(
            r#"name="{}" valueReference="{vr}" description="{}""#,
            escape(&v.name),
            escape(&v.description)
        );
        let unit = if v.unit.is_empty() {
            String::new()
        } else {
            format!(r#" unit="{}""#, escape(&v.unit))
        };
        let rest = match &v.kind {
            Kind::Time => r#"causality="independent" variability="continuous""#.to_string(),
            Kind::State { start } => format!(
                r#"causality="output" variability="continuous" initial="exact" start="{}""#,
                number(*start)
            ),
            Kind::Derivative { of } => {
                format!(r#"causality="local" variability="continuous" derivative="{of}""#)
            }
            Kind::Input => r#"causality="input" variability="continuous" start="0.0""#.into(),
            Kind::Parameter { start } => format!(
                r#"causality="parameter" variability="tunable" start="{}""#,
                number(*start)
            ),
            Kind::Output => r#"causality="output" variability="continuous""#.into(),
            Kind::Step => format!(
                r#"causality="parameter" variability="fixed" start="{}""#,
                number(RK4_STEP)
            ),
        };
        let _ = writeln!(x, "    <Float64 {common} {rest}{unit}/>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    for (vr, v) in vars.iter().enumerate() {
        if matches!(v.kind, Kind::State { .. } | Kind::Output) {
            let _ = writeln!(x, r#"    <Output valueReference="{vr}"/>"#);
        }
    }
    for (vr, v) in vars.iter().enumerate() {
        if matches!(v.kind, Kind::Derivative { .. }) {
            let _ = writeln!(
                x,
                r#"    <ContinuousStateDerivative valueReference="{vr}"/>"#
            );
        }
    }
    for (vr, v) in vars.iter().enumerate() {
        if matches!(v.kind, Kind::Derivative { .. } | Kind::Output) {
            let _ = writeln!(x, r#"    <InitialUnknown valueReference="{vr}"/>"#);
        }
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}

/// A C string literal of `s` (the names are ASCII identifiers; `"` and `\` escaped anyway).
fn c_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_ascii() && !c.is_ascii_control() => out.push(c),
            c => {
                let mut buf = [0u8; 4];
                for b in c.encode_utf8(&mut buf).bytes() {
                    let _ = write!(out, "\\{b:03o}");
                }
            }
        }
    }
    out.push('"');
    out
}

/// A C initializer list, `{ "" }` or `{ 0 }` when empty (C99 has no empty arrays).
fn c_list(items: Vec<String>, empty: &str) -> String {
    if items.is_empty() {
        format!("{{ {empty} }}")
    } else {
        format!("{{ {} }}", items.join(", "))
    }
}

/// `twbr_fmu_config.h`: the sizes, the model's functions, names, parameter start values
/// and signs, and the token, for `fmi/twbr_fmu3.c`.
pub fn config_header(info: &ModelInfo, params: &[f64], token: &str) -> String {
    let upper = info.name.to_uppercase();
    let name = info.name;
    let states: Vec<String> = info
        .coordinates
        .iter()
        .chain(info.quasi_velocities)
        .map(|s| c_string(s.name))
        .collect();
    let inputs: Vec<String> = info.inputs.iter().map(|s| c_string(s.name)).collect();
    let pnames: Vec<String> = info.parameters.iter().map(|p| c_string(p.name)).collect();
    let starts: Vec<String> = params.iter().map(|v| format!("{v:e}")).collect();
    let positive: Vec<String> = info
        .parameters
        .iter()
        .map(|p| u8::from(p.positive).to_string())
        .collect();
    let mut h = String::new();
    let _ = writeln!(
        h,
        "/* Written by `twbr export fmu --model {name}`: the model's part of twbr_fmu3.c. */"
    );
    let _ = writeln!(h, "#ifndef TWBR_FMU_CONFIG_H\n#define TWBR_FMU_CONFIG_H\n");
    let _ = writeln!(h, "#include \"twbr_{name}.h\"\n");
    for n in ["NQ", "NK", "NU", "NP"] {
        let _ = writeln!(h, "#define TWBR_FMU_{n} TWBR_{upper}_{n}");
    }
    let _ = writeln!(
        h,
        "#define TWBR_FMU_STATE_DERIVATIVE twbr_{name}_state_derivative"
    );
    let _ = writeln!(h, "#define TWBR_FMU_ENERGY twbr_{name}_energy");
    let _ = writeln!(h, "#define TWBR_FMU_TOKEN {}", c_string(token));
    let _ = writeln!(h, "#define TWBR_FMU_RK4_STEP {RK4_STEP:e}\n");
    let _ = writeln!(
        h,
        "static const char *const twbr_fmu_state_names[] = {};",
        c_list(states, "\"\"")
    );
    let _ = writeln!(
        h,
        "static const char *const twbr_fmu_input_names[] = {};",
        c_list(inputs, "\"\"")
    );
    let _ = writeln!(
        h,
        "static const char *const twbr_fmu_param_names[] = {};",
        c_list(pnames, "\"\"")
    );
    let _ = writeln!(
        h,
        "static const double twbr_fmu_param_start[] = {};",
        c_list(starts, "0.0")
    );
    let _ = writeln!(
        h,
        "static const int twbr_fmu_param_positive[] = {};",
        c_list(positive, "0")
    );
    let _ = writeln!(h, "\n#endif");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_of_derivatives() {
        assert_eq!(per_second("m"), "m/s");
        assert_eq!(per_second("rad/s"), "rad/s^2");
        assert_eq!(per_second(""), "1/s");
    }

    #[test]
    fn escaping() {
        assert_eq!(
            escape(r#"a<b & "c" 'd'>"#),
            "a&lt;b &amp; &quot;c&quot; &apos;d&apos;&gt;"
        );
        assert_eq!(c_string("θ\"x"), "\"\\316\\270\\\"x\"");
    }

    #[test]
    fn no_model_has_a_variable_name_twice() {
        for m in twbr_model::MODELS {
            assert_eq!(duplicate_name(m.info()), None, "{}", m.info().name);
        }
    }

    #[test]
    fn value_references_follow_the_wrapper_layout() {
        let info = twbr_model::model("flexible_twbr").unwrap().info();
        let xml = model_description(info, &info.default_params(), "id", "tok", "0");
        // time 0, 11 states 1–11, 11 derivatives 12–22, 2 inputs 23–24, 20 parameters
        // 25–44, 4 outputs 45–48, rk4_step 49.
        assert!(xml.contains(r#"name="x" valueReference="1""#));
        assert!(xml.contains(r#"name="der(x)" valueReference="12""#));
        assert!(xml.contains(r#"derivative="1""#));
        assert!(xml.contains(r#"name="tau_l" valueReference="23""#));
        assert!(xml.contains(r#"name="m_b1" valueReference="25""#));
        assert!(xml.contains(r#"name="kinetic_energy" valueReference="45""#));
        assert!(xml.contains(r#"name="rk4_step" valueReference="49""#));
    }
}
