//! CSV of a trajectory: one header line, one line per grid row.
//!
//! Numbers are printed as the shortest decimal that reads back to the same
//! f64 (ryu), so the text is exact, and the same run gives the same bytes.

use crate::trajectory::Trajectory;

/// The CSV text of a trajectory: header `t,<coordinates>,<quasi-velocities>,energy`.
pub fn render(traj: &Trajectory) -> String {
    render_with_inputs(traj, &[])
}

/// As [`render`], with the inputs u at each row appended as the columns
/// `<input names>` (a closed-loop run, where u is a function of the state); `inputs`
/// empty gives the plain trajectory. Rows beyond `inputs` get no input columns, so
/// `inputs` must have one entry per row when it is not empty.
pub fn render_with_inputs(traj: &Trajectory, inputs: &[Vec<f64>]) -> String {
    render_with_columns(traj, inputs, &[])
}

/// As [`render_with_inputs`], with further named columns after the inputs (the contact
/// forces, [`crate::contact::ContactSeries::columns`]), one value per row each.
pub fn render_with_columns(
    traj: &Trajectory,
    inputs: &[Vec<f64>],
    extra: &[(String, Vec<f64>)],
) -> String {
    let mut header: Vec<&str> = traj.header();
    if !inputs.is_empty() {
        header.extend(traj.info.inputs.iter().map(|s| s.name));
    }
    header.extend(extra.iter().map(|(name, _)| name.as_str()));
    let mut out = String::with_capacity((traj.t.len() + 1) * header.len() * 22);
    out.push_str(&header.join(","));
    out.push('\n');
    let mut buf = ryu::Buffer::new();
    let none: &[f64] = &[];
    let rows = traj.t.iter().zip(&traj.states).zip(&traj.energy);
    for (k, ((t, x), e)) in rows.enumerate() {
        out.push_str(buf.format(*t));
        let u = inputs.get(k).map_or(none, |u| u.as_slice());
        let more = extra.iter().filter_map(|(_, col)| col.get(k));
        for v in x.iter().chain(std::iter::once(e)).chain(u).chain(more) {
            out.push(',');
            out.push_str(buf.format(*v));
        }
        out.push('\n');
    }
    out
}

/// Parses CSV text written by [`render`] back into its header and rows
/// (for tests and tools that read the output).
pub fn parse(text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or("empty CSV")?
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .enumerate()
        .map(|(i, line)| {
            let row: Vec<f64> = line
                .split(',')
                .map(|v| {
                    v.parse::<f64>()
                        .map_err(|e| format!("line {}: {v}: {e}", i + 2))
                })
                .collect::<Result<_, _>>()?;
            if row.len() != header.len() {
                return Err(format!(
                    "line {}: {} fields, header has {}",
                    i + 2,
                    row.len(),
                    header.len()
                ));
            }
            Ok(row)
        })
        .collect::<Result<_, String>>()?;
    Ok((header, rows))
}
