//! An input schedule u(t) read from a CSV file: columns `t` and the model's input names,
//! held between the rows as a zero-order hold (piecewise constant, the optimiser's
//! controls) or linearly.
//!
//! Zero-order hold: u(t) = u_k for t_k ≤ t < t_{k+1}; the last row holds to the end and
//! the first row applies before it. Inside a fixed step [t0, t0 + h] of rk4 the stages are
//! looked up at their time moved 1e-9·h into the step, so a stage at a step's end that
//! falls on a knot takes the value on the step's side of it: a schedule whose knots are the
//! rk4 grid is applied exactly as piecewise-constant controls, one value per step, as a
//! multiple-shooting optimiser with RK4 assumes. Linear hold: interpolation between the
//! rows, the first and last values held outside them.

use crate::error::SimError;
use crate::system::Input;

/// How the schedule is held between its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Piecewise constant: each row's values until the next row's time.
    Zoh,
    /// Linear interpolation between rows.
    Linear,
}

/// u(t) from rows (t_k, u_k) with strictly increasing t_k.
#[derive(Debug, Clone, PartialEq)]
pub struct InputSchedule {
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
    hold: Hold,
}

impl InputSchedule {
    /// The schedule from rows (t_k, u_k); one row at least, times finite and strictly
    /// increasing, values finite and all of one length.
    pub fn new(times: Vec<f64>, values: Vec<Vec<f64>>, hold: Hold) -> Result<Self, SimError> {
        let bad = |m: String| Err(SimError::Config(m));
        if times.is_empty() || times.len() != values.len() {
            return bad("an input schedule needs one row or more, each with its time".into());
        }
        if !times.iter().all(|t| t.is_finite()) {
            return bad("input schedule: every time must be a finite number".into());
        }
        if let Some(k) = (1..times.len()).find(|&k| times[k] <= times[k - 1]) {
            return bad(format!(
                "input schedule: the time of row {} is not after the previous",
                k + 1
            ));
        }
        let n = values[0].len();
        if values.iter().any(|v| v.len() != n) || !values.iter().flatten().all(|v| v.is_finite()) {
            return bad("input schedule: every row needs the same number of finite values".into());
        }
        Ok(InputSchedule {
            times,
            values,
            hold,
        })
    }

    /// Reads the CSV `text` of file `file` for a model with inputs `names`: a header `t` and
    /// each input name once (any order), then one row of numbers per time. A mistake is one
    /// line naming the file, the line and the column.
    pub fn parse(text: &str, file: &str, names: &[&str], hold: Hold) -> Result<Self, SimError> {
        let err = |line: usize, col: Option<(usize, &str)>, what: String| {
            SimError::Config(match col {
                Some((c, name)) => format!("{file}: line {line}, column {c} ({name}): {what}"),
                None => format!("{file}: line {line}: {what}"),
            })
        };
        let expected = std::iter::once("t")
            .chain(names.iter().copied())
            .collect::<Vec<_>>()
            .join(",");
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((h, header)) = lines.next() else {
            return Err(SimError::Config(format!(
                "{file}: empty; expected the header {expected}"
            )));
        };
        let header: Vec<&str> = header.split(',').map(str::trim).collect();
        let mut seen: Vec<Option<usize>> = vec![None; names.len()];
        let mut t_col = None;
        for (c, name) in header.iter().enumerate() {
            let slot = if *name == "t" {
                &mut t_col
            } else if let Some(i) = names.iter().position(|n| n == name) {
                &mut seen[i]
            } else {
                return Err(err(
                    h + 1,
                    Some((c + 1, name)),
                    format!("not an input of the model; expected the header {expected}"),
                ));
            };
            if slot.replace(c).is_some() {
                return Err(err(h + 1, Some((c + 1, name)), "column given twice".into()));
            }
        }
        let Some(t_col) = t_col else {
            return Err(err(
                h + 1,
                None,
                format!("no column t; expected the header {expected}"),
            ));
        };
        if let Some(i) = seen.iter().position(Option::is_none) {
            return Err(err(
                h + 1,
                None,
                format!("no column {}; expected the header {expected}", names[i]),
            ));
        }
        let (mut times, mut values) = (Vec::new(), Vec::new());
        for (l, line) in lines {
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if fields.len() != header.len() {
                return Err(err(
                    l + 1,
                    None,
                    format!("{} fields, the header has {}", fields.len(), header.len()),
                ));
            }
            let number = |c: usize| -> Result<f64, SimError> {
                match fields[c].parse::<f64>() {
                    Ok(v) if v.is_finite() => Ok(v),
                    _ => Err(err(
                        l + 1,
                        Some((c + 1, header[c])),
                        format!("{:?} is not a finite number", fields[c]),
                    )),
                }
            };
            let t = number(t_col)?;
            if let Some(&prev) = times.last() {
                if t <= prev {
                    return Err(err(
                        l + 1,
                        Some((t_col + 1, "t")),
                        format!("t = {t} is not after the previous row's {prev}"),
                    ));
                }
            }
            times.push(t);
            values.push(
                seen.iter()
                    .map(|c| number(c.expect("checked above")))
                    .collect::<Result<Vec<_>, _>>()?,
            );
        }
        if times.is_empty() {
            return Err(err(
                h + 1,
                None,
                "a header and no rows; give one row or more".into(),
            ));
        }
        Self::new(times, values, hold)
    }

    /// The hold between rows.
    pub fn hold(&self) -> Hold {
        self.hold
    }

    /// The time of the last row.
    pub fn last_time(&self) -> f64 {
        *self.times.last().expect("one row or more")
    }

    /// u(t) written into `u`.
    pub fn at(&self, t: f64, u: &mut [f64]) {
        // k: the last row with t_k ≤ t (0 before the first row).
        let k = self.times.partition_point(|&tk| tk <= t).saturating_sub(1);
        match self.hold {
            Hold::Linear if k + 1 < self.times.len() && t > self.times[k] => {
                let (t0, t1) = (self.times[k], self.times[k + 1]);
                let s = (t - t0) / (t1 - t0);
                for (i, ui) in u.iter_mut().enumerate() {
                    let (a, b) = (self.values[k][i], self.values[k + 1][i]);
                    *ui = a + s * (b - a);
                }
            }
            _ => u.copy_from_slice(&self.values[k]),
        }
    }

    /// u(t) as a vector.
    pub fn value(&self, t: f64) -> Vec<f64> {
        let mut u = vec![0.0; self.values[0].len()];
        self.at(t, &mut u);
        u
    }
}

impl Input for InputSchedule {
    fn torque(&self, t: f64, _q: &[f64], _qr_dot: &[f64], u: &mut [f64]) {
        self.at(t, u);
    }

    fn torque_in_step(&self, t: f64, step: (f64, f64), q: &[f64], qr_dot: &[f64], u: &mut [f64]) {
        let (t0, h) = step;
        let inside = if self.hold == Hold::Zoh && h > 0.0 {
            t.clamp(t0 + 1e-9 * h, t0 + h - 1e-9 * h)
        } else {
            t
        };
        self.torque(inside, q, qr_dot, u);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAMES: &[&str] = &["tau_l", "tau_r"];

    fn parse(text: &str) -> Result<InputSchedule, String> {
        InputSchedule::parse(text, "u.csv", NAMES, Hold::Zoh).map_err(|e| e.to_string())
    }

    #[test]
    fn zoh_holds_each_row_and_the_last_to_the_end() {
        let s = parse("t,tau_r,tau_l\n0,1,2\n0.5,3,4\n").unwrap();
        assert_eq!(s.value(-1.0), vec![2.0, 1.0]);
        assert_eq!(s.value(0.0), vec![2.0, 1.0]);
        assert_eq!(s.value(0.4999), vec![2.0, 1.0]);
        assert_eq!(s.value(0.5), vec![4.0, 3.0]);
        assert_eq!(s.value(9.0), vec![4.0, 3.0]);
    }

    #[test]
    fn a_stage_at_a_steps_end_takes_the_steps_value() {
        let s = parse("t,tau_l,tau_r\n0,1,1\n0.1,2,2\n").unwrap();
        let mut u = [0.0; 2];
        // Step [0, 0.1]: its last stage at t = 0.1 (on the knot) still takes row 1.
        s.torque_in_step(0.1, (0.0, 0.1), &[], &[], &mut u);
        assert_eq!(u, [1.0, 1.0]);
        // Step [0.1, 0.2]: its first stage at the same time takes row 2.
        s.torque_in_step(0.1, (0.1, 0.1), &[], &[], &mut u);
        assert_eq!(u, [2.0, 2.0]);
        // A step start rounded just below the knot still takes the knot's row.
        let below = f64::from_bits(0.1f64.to_bits() - 1);
        s.torque_in_step(below, (below, 0.1), &[], &[], &mut u);
        assert_eq!(u, [2.0, 2.0]);
    }

    #[test]
    fn linear_interpolates_and_holds_outside() {
        let s = InputSchedule::parse(
            "t,tau_l,tau_r\n0,0,10\n1,1,20\n",
            "u.csv",
            NAMES,
            Hold::Linear,
        )
        .unwrap();
        assert_eq!(s.value(0.25), vec![0.25, 12.5]);
        assert_eq!(s.value(2.0), vec![1.0, 20.0]);
        assert_eq!(s.value(-1.0), vec![0.0, 10.0]);
    }

    #[test]
    fn bad_files_name_file_line_and_column() {
        for (text, message) in [
            ("", "u.csv: empty; expected the header t,tau_l,tau_r"),
            ("t,tau_l\n0,1\n", "u.csv: line 1: no column tau_r; expected the header t,tau_l,tau_r"),
            ("t,tau_l,tau_x\n", "u.csv: line 1, column 3 (tau_x): not an input of the model; expected the header t,tau_l,tau_r"),
            ("t,tau_l,tau_l,tau_r\n", "u.csv: line 1, column 3 (tau_l): column given twice"),
            ("tau_l,tau_r\n", "u.csv: line 1: no column t; expected the header t,tau_l,tau_r"),
            ("t,tau_l,tau_r\n", "u.csv: line 1: a header and no rows; give one row or more"),
            ("t,tau_l,tau_r\n0,1,2\n0.1,x,2\n", "u.csv: line 3, column 2 (tau_l): \"x\" is not a finite number"),
            ("t,tau_l,tau_r\n0,1,inf\n", "u.csv: line 2, column 3 (tau_r): \"inf\" is not a finite number"),
            ("t,tau_l,tau_r\n0,1\n", "u.csv: line 2: 2 fields, the header has 3"),
            ("t,tau_l,tau_r\n0,1,2\n0,1,2\n", "u.csv: line 3, column 1 (t): t = 0 is not after the previous row's 0"),
        ] {
            assert_eq!(parse(text).unwrap_err(), message, "{text:?}");
        }
    }
}
