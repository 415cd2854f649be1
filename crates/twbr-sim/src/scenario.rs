//! The paper's three simulations (Section 4, Figs. 3–5), with documented,
//! overridable initial states, torques and durations — and the free run of any
//! model ([`Scenario::free`]): from q = 0, q̇r = 0 with constant inputs 0.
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
//!
//! The three scenarios run on any model with the paper's names (the
//! coordinates, quasi-velocities and inputs each one uses, see
//! [`ScenarioKind::needs`]); [`Scenario::new`] names the missing ones.

use crate::error::SimError;
use crate::plot::PlotSpec;
use crate::trajectory::Trajectory;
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

    /// The names the scenario uses: (coordinates, quasi-velocities, inputs).
    /// Its initial state, locked quasi-velocities, torques and plot refer to them.
    pub fn needs(
        self,
    ) -> (
        &'static [&'static str],
        &'static [&'static str],
        &'static [&'static str],
    ) {
        match self {
            ScenarioKind::Flexibility => (
                &["theta_b1", "theta_b2"],
                &["r0_dot", "alpha_dot", "theta_b1_dot"],
                &[],
            ),
            ScenarioKind::Fall => (&["theta_b1", "theta_b2", "alpha"], &[], &[]),
            ScenarioKind::Yaw => (&["alpha"], &[], &["tau_l", "tau_r"]),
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

/// A scenario's initial state, input, locked coordinates and run length.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Which of the paper's simulations; `None` for the free run of a model
    /// ([`Scenario::free`]).
    pub kind: Option<ScenarioKind>,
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
    /// The columns to plot, when chosen (`--plot`); otherwise the scenario's
    /// (for a free run: the coordinates that move).
    pub plot_columns: Option<Vec<&'static str>>,
}

fn index(names: &[twbr_model::Symbol], name: &str) -> Option<usize> {
    names.iter().position(|s| s.name == name)
}

impl Scenario {
    /// The free run of any model: q(0) = 0, q̇r(0) = 0, inputs u = 0 (none for
    /// a model without inputs), nothing locked, 10 s at dt = 1 ms. Change it
    /// with [`Scenario::set_initial`] and the public fields.
    pub fn free(info: &'static ModelInfo) -> Scenario {
        let (nq, nk, nu, _) = info.sizes();
        Scenario {
            kind: None,
            info,
            q0: vec![0.0; nq],
            qr_dot0: vec![0.0; nk],
            torque: vec![0.0; nu],
            locked: Vec::new(),
            t_end: 10.0,
            dt: 1e-3,
            plot_columns: None,
        }
    }

    /// The scenario's defaults for `info`, which must have the names the
    /// scenario uses ([`ScenarioKind::needs`]: theta_b1, theta_b2, …); the
    /// error names every missing one.
    pub fn new(kind: ScenarioKind, info: &'static ModelInfo) -> Result<Scenario, SimError> {
        let (coords, qrs, inputs) = kind.needs();
        let has = |list: &[twbr_model::Symbol], n: &str| index(list, n).is_some();
        let missing: Vec<&str> = coords
            .iter()
            .filter(|n| !has(info.coordinates, n))
            .chain(qrs.iter().filter(|n| !has(info.quasi_velocities, n)))
            .chain(inputs.iter().filter(|n| !has(info.inputs, n)))
            .copied()
            .collect();
        if !missing.is_empty() {
            return Err(SimError::Config(format!(
                "scenario {kind} needs {}, which model {} does not have; \
                 run the model without a scenario instead (twbr simulate --model {})",
                missing.join(", "),
                info.name,
                info.name
            )));
        }
        let mut s = Scenario {
            kind: Some(kind),
            ..Scenario::free(info)
        };
        match kind {
            ScenarioKind::Flexibility => {
                s.set_initial("theta_b2", 0.2)?;
                for name in qrs {
                    s.locked.extend(index(info.quasi_velocities, name));
                }
                s.t_end = 5.0;
            }
            ScenarioKind::Fall => s.set_initial("theta_b2", 0.5)?,
            ScenarioKind::Yaw => {
                // u = [τl, τr] = [0, 1] N·m, whatever the order of the inputs.
                if let Some(i) = index(info.inputs, "tau_r") {
                    s.torque[i] = 1.0;
                }
            }
        }
        Ok(s)
    }

    /// The scenario's name (`fall`, …), or the model's for a free run: the
    /// stem of the files a run writes.
    pub fn name(&self) -> &'static str {
        match self.kind {
            Some(k) => k.name(),
            None => self.info.name,
        }
    }

    /// The names `--plot` accepts: the coordinates, the quasi-velocities, `energy`.
    pub fn column_names(&self) -> Vec<&'static str> {
        let mut v = self.state_names();
        v.push("energy");
        v
    }

    /// Chooses the plotted columns; each must be a coordinate, a
    /// quasi-velocity or `energy`, given once.
    pub fn set_plot_columns(&mut self, names: &[&str]) -> Result<(), SimError> {
        let valid = self.column_names();
        let mut cols: Vec<&'static str> = Vec::new();
        for name in names {
            let col = valid.iter().find(|v| *v == name).ok_or_else(|| {
                SimError::Config(format!(
                    "unknown column '{name}' for model {}; valid names: {}",
                    self.info.name,
                    valid.join(", ")
                ))
            })?;
            if cols.contains(col) {
                return Err(SimError::Config(format!("column '{name}' given twice")));
            }
            cols.push(col);
        }
        if cols.is_empty() {
            return Err(SimError::Config("no column to plot".into()));
        }
        self.plot_columns = Some(cols);
        Ok(())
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
                    self.name(),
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

    /// What the figure of a run shows. A paper scenario shows what the paper's
    /// figure shows, with a title naming the actual initial tilt or torques; a
    /// free run shows the coordinates that move in `traj` (all of them if
    /// none does). `--plot` ([`Scenario::set_plot_columns`]) overrides both.
    pub fn plot(&self, traj: &Trajectory) -> PlotSpec {
        let init = |name| self.initial(name).unwrap_or(f64::NAN);
        let u = self
            .torque
            .iter()
            .map(|v| format!("{v}"))
            .collect::<Vec<_>>()
            .join(", ");
        let (title, columns, references) = match self.kind {
            Some(ScenarioKind::Flexibility) => (
                format!(
                    "Flexibility: chassis and wheels held, θb2(0) = {} rad (cf. paper Fig. 3)",
                    init("theta_b2")
                ),
                vec!["theta_b1", "theta_b2"],
                Vec::new(),
            ),
            Some(ScenarioKind::Fall) => (
                format!(
                    "Fall from θb1(0) = {}, θb2(0) = {} rad, u = [{u}] N·m (cf. paper Fig. 4)",
                    init("theta_b1"),
                    init("theta_b2")
                ),
                vec!["theta_b1", "theta_b2", "alpha"],
                vec![(std::f64::consts::PI, "θ = π")],
            ),
            Some(ScenarioKind::Yaw) => (
                format!("Yaw under u = [τl, τr] = [{u}] N·m (cf. paper Fig. 5)"),
                vec!["alpha"],
                Vec::new(),
            ),
            None => (self.free_title(), self.moving_coordinates(traj), Vec::new()),
        };
        let columns = self.plot_columns.clone().unwrap_or(columns);
        let units: Vec<&'static str> = columns.iter().map(|c| self.unit(c)).collect();
        let (y_label, column_units) = if units.iter().all(|u| *u == units[0]) {
            let label = match units[0] {
                "rad" => "angle (rad)".to_string(),
                u => format!("value ({u})"),
            };
            (label, Vec::new())
        } else {
            ("value (units in the legend)".to_string(), units)
        };
        PlotSpec {
            title,
            columns,
            y_label,
            column_units,
            references,
        }
    }

    /// Title of a free run: the model, the initial values that are not 0, the inputs.
    fn free_title(&self) -> String {
        let mut buf = ryu::Buffer::new();
        let set: Vec<String> = self
            .state_names()
            .into_iter()
            .zip(self.initial_state())
            .filter(|(_, v)| *v != 0.0)
            .map(|(n, v)| format!("{}(0) = {}", crate::plot::symbol(n), buf.format(v)))
            .collect();
        let start = if set.is_empty() {
            "from rest at q = 0".to_string()
        } else {
            format!("from {}", set.join(", "))
        };
        let inputs = if self.torque.is_empty() {
            "no inputs".to_string()
        } else {
            format!(
                "u = [{}]",
                self.torque
                    .iter()
                    .map(|v| format!("{v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        format!("{}: {start}, {inputs}", self.info.name)
    }

    /// The coordinates whose value changes during `traj`, in the model's order
    /// (all coordinates when none changes).
    fn moving_coordinates(&self, traj: &Trajectory) -> Vec<&'static str> {
        let Some(first) = traj.states.first() else {
            return self.info.coordinates.iter().map(|s| s.name).collect();
        };
        let moving: Vec<&'static str> = self
            .info
            .coordinates
            .iter()
            .enumerate()
            .filter(|(i, _)| traj.states.iter().any(|x| x[*i] != first[*i]))
            .map(|(_, s)| s.name)
            .collect();
        if moving.is_empty() {
            self.info.coordinates.iter().map(|s| s.name).collect()
        } else {
            moving
        }
    }

    /// The SI unit of a column (`J` for the energy).
    fn unit(&self, column: &str) -> &'static str {
        self.info
            .coordinates
            .iter()
            .chain(self.info.quasi_velocities)
            .find(|s| s.name == column)
            .map_or("J", |s| s.unit)
    }
}
