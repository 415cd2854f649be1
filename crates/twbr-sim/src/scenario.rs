//! The paper's three simulations (Section 4, Figs. 3–5), with documented,
//! overridable initial states, torques and durations.
//!
//! All start at x = y = α = φl = φr = 0 and rest (q̇r = 0) unless said
//! otherwise; every entry can be changed with [`Scenario::set_initial`].
//!
//! | scenario      | initial state                     | torque u = [τl, τr] | locked q̇r                        | default run      | figure |
//! |---------------|-----------------------------------|---------------------|-----------------------------------|------------------|--------|
//! | `flexibility` | θb1 = 0, θb2 = 0.2 rad            | [0, 0]              | r0_dot, alpha_dot, theta_b1_dot   | 5 s, dt = 1 ms   | Fig. 3 |
//! | `fall`        | θb1 = 0, θb2 = 0.5 rad            | [0, 0]              | none                              | 10 s, dt = 1 ms  | Fig. 4 |
//! | `yaw`         | θb1 = θb2 = 0 (upright)           | [0, 1] N·m          | none                              | 10 s, dt = 1 ms  | Fig. 5 |
//!
//! Reading of the fall: the paper says "the truck is given an initial angular
//! (0.5 radian) to the upright position". In its first simulation "the truck's
//! rotational angular θb2" names body 2, the trunk; so here only the trunk is
//! tilted (θb2(0) = 0.5 rad) while the chassis starts upright (θb1(0) = 0), and
//! the spring starts loaded by k·0.5 = 12.5 N·m. The other reading (both bodies
//! tilted, spring relaxed) is `--init theta_b1=0.5`.

use crate::error::SimError;
use std::fmt;
use std::str::FromStr;
use twbr_model::ModelInfo;

/// One of the paper's three simulations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScenarioKind {
    /// Fig. 3: chassis and wheels held upright and still, the trunk released
    /// from θb2 = 0.2 rad; the waist spring makes it oscillate and the damper
    /// makes the oscillation decay.
    Flexibility,
    /// Fig. 4: released from a 0.5 rad tilt with no torque; the robot falls
    /// through the ground (no contact is modelled) and swings about θ = π.
    Fall,
    /// Fig. 5: upright and at rest, torques u = [0, 1]ᵀ N·m; the robot yaws.
    Yaw,
}

impl ScenarioKind {
    /// All scenarios, in the paper's order.
    pub const ALL: [ScenarioKind; 3] = [
        ScenarioKind::Flexibility,
        ScenarioKind::Fall,
        ScenarioKind::Yaw,
    ];

    /// The name used on the command line and in file names.
    pub fn name(self) -> &'static str {
        match self {
            ScenarioKind::Flexibility => "flexibility",
            ScenarioKind::Fall => "fall",
            ScenarioKind::Yaw => "yaw",
        }
    }

    /// The figure of the paper this scenario reproduces.
    pub fn figure(self) -> &'static str {
        match self {
            ScenarioKind::Flexibility => "Fig. 3",
            ScenarioKind::Fall => "Fig. 4",
            ScenarioKind::Yaw => "Fig. 5",
        }
    }
}

impl fmt::Display for ScenarioKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ScenarioKind {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self, SimError> {
        ScenarioKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                SimError::Config(format!(
                    "unknown scenario '{s}'; known scenarios: flexibility, fall, yaw"
                ))
            })
    }
}

/// What a scenario's figure shows: which state columns, against t.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// Figure title.
    pub title: String,
    /// The state columns plotted (names of coordinates), in legend order.
    pub columns: Vec<&'static str>,
    /// Label of the y axis, with unit.
    pub y_label: &'static str,
    /// Horizontal reference lines (value, label), e.g. θ = π for the fall.
    pub references: Vec<(f64, &'static str)>,
}

/// A scenario's initial state, input, locked coordinates and run length.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Which of the paper's simulations.
    pub kind: ScenarioKind,
    /// The model the names refer to.
    pub info: &'static ModelInfo,
    /// Initial coordinates q(0).
    pub q0: Vec<f64>,
    /// Initial quasi-velocities q̇r(0).
    pub qr_dot0: Vec<f64>,
    /// Constant torques u = [τl, τr], in N·m.
    pub torque: Vec<f64>,
    /// Indices of the quasi-velocities held at zero.
    pub locked: Vec<usize>,
    /// Default duration, in s.
    pub t_end: f64,
    /// Default step / output interval, in s.
    pub dt: f64,
}

fn index(names: &[twbr_model::Symbol], name: &str) -> Option<usize> {
    names.iter().position(|s| s.name == name)
}

impl Scenario {
    /// The scenario's defaults for `info` (which must have the flexible robot's
    /// coordinate names: theta_b1, theta_b2, …).
    pub fn new(kind: ScenarioKind, info: &'static ModelInfo) -> Result<Scenario, SimError> {
        let (nq, nk, nu, _) = info.sizes();
        let mut s = Scenario {
            kind,
            info,
            q0: vec![0.0; nq],
            qr_dot0: vec![0.0; nk],
            torque: vec![0.0; nu],
            locked: Vec::new(),
            t_end: 10.0,
            dt: 1e-3,
        };
        match kind {
            ScenarioKind::Flexibility => {
                s.set_initial("theta_b2", 0.2)?;
                for name in ["r0_dot", "alpha_dot", "theta_b1_dot"] {
                    let i = index(info.quasi_velocities, name).ok_or_else(|| s.missing(name))?;
                    s.locked.push(i);
                }
                s.t_end = 5.0;
            }
            ScenarioKind::Fall => s.set_initial("theta_b2", 0.5)?,
            ScenarioKind::Yaw => {
                if nu != 2 {
                    return Err(s.missing("tau_l, tau_r"));
                }
                s.torque = vec![0.0, 1.0];
            }
        }
        Ok(s)
    }

    fn missing(&self, name: &str) -> SimError {
        SimError::Config(format!(
            "scenario {} needs {name}, which model {} does not have",
            self.kind, self.info.name
        ))
    }

    /// The names `--init` accepts: the coordinates, then the quasi-velocities.
    pub fn state_names(&self) -> Vec<&'static str> {
        self.info
            .coordinates
            .iter()
            .chain(self.info.quasi_velocities)
            .map(|s| s.name)
            .collect()
    }

    /// Sets one initial coordinate or quasi-velocity by name. A locked
    /// quasi-velocity can only be 0; the value must be finite.
    pub fn set_initial(&mut self, name: &str, value: f64) -> Result<(), SimError> {
        if !value.is_finite() {
            return Err(SimError::Config(format!(
                "initial {name} = {value} is not finite"
            )));
        }
        if let Some(i) = index(self.info.coordinates, name) {
            self.q0[i] = value;
            return Ok(());
        }
        if let Some(i) = index(self.info.quasi_velocities, name) {
            if self.locked.contains(&i) && value != 0.0 {
                return Err(SimError::Config(format!(
                    "initial {name} = {value}: {name} is held at 0 in scenario {} (locked: {})",
                    self.kind,
                    self.locked_names().join(", ")
                )));
            }
            self.qr_dot0[i] = value;
            return Ok(());
        }
        Err(SimError::Config(format!(
            "unknown state name '{name}'; valid names: {}",
            self.state_names().join(", ")
        )))
    }

    /// Names of the locked quasi-velocities.
    pub fn locked_names(&self) -> Vec<&'static str> {
        self.locked
            .iter()
            .map(|&i| self.info.quasi_velocities[i].name)
            .collect()
    }

    /// The initial state X(0) = [q(0), q̇r(0)].
    pub fn initial_state(&self) -> Vec<f64> {
        self.q0.iter().chain(&self.qr_dot0).copied().collect()
    }

    /// The initial value of a coordinate or quasi-velocity (None for an unknown name).
    pub fn initial(&self, name: &str) -> Option<f64> {
        index(self.info.coordinates, name)
            .map(|i| self.q0[i])
            .or_else(|| index(self.info.quasi_velocities, name).map(|i| self.qr_dot0[i]))
    }

    /// What the scenario's figure shows (what the paper's figure shows), with
    /// a title naming the actual initial tilt or torques.
    pub fn plot(&self) -> PlotSpec {
        let init = |name| self.initial(name).unwrap_or(f64::NAN);
        let u = self
            .torque
            .iter()
            .map(|v| format!("{v}"))
            .collect::<Vec<_>>()
            .join(", ");
        let (title, columns) = match self.kind {
            ScenarioKind::Flexibility => (
                format!(
                    "Flexibility: chassis and wheels held, θb2(0) = {} rad (cf. paper Fig. 3)",
                    init("theta_b2")
                ),
                vec!["theta_b1", "theta_b2"],
            ),
            ScenarioKind::Fall => (
                format!(
                    "Fall from θb1(0) = {}, θb2(0) = {} rad, u = [{u}] N·m (cf. paper Fig. 4)",
                    init("theta_b1"),
                    init("theta_b2")
                ),
                vec!["theta_b1", "theta_b2", "alpha"],
            ),
            ScenarioKind::Yaw => (
                format!("Yaw under u = [τl, τr] = [{u}] N·m (cf. paper Fig. 5)"),
                vec!["alpha"],
            ),
        };
        let references = match self.kind {
            ScenarioKind::Fall => vec![(std::f64::consts::PI, "θ = π")],
            _ => Vec::new(),
        };
        PlotSpec {
            title,
            columns,
            y_label: "angle (rad)",
            references,
        }
    }
}
