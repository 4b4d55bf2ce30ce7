//! The printed form of a [`Summary`]: aligned plain-text tables, one block per topic.

use super::{AxisSummary, SpeedSettling, Summary};

/// Formats a summary as aligned plain-text tables for the terminal (ends with a newline):
/// the run line, then blocks separated by blank lines (whole-run path errors and speed
/// settling on a one-leg run, the per-leg table, actuator quality, status flags, extremes).
pub fn print_table(summary: &Summary) -> String {
    let source = summary.scenario_path.as_deref().unwrap_or("built in");
    let mut out = format!(
        "run: {:.2} s simulated, {} samples; scenario {} ({source}); host-sim {}\n",
        summary.duration_s, summary.samples, summary.scenario_name, summary.host_sim_version
    );
    if let (Some(y), Some(z)) = (&summary.cross_track, &summary.vertical_track) {
        out.push('\n');
        out.push_str(&path_errors(y, z));
    }
    if let Some(steps) = summary.speed_settling.as_ref().filter(|s| !s.is_empty()) {
        out.push('\n');
        out.push_str(&speed_settling(steps));
    }
    if !summary.legs.is_empty() {
        out.push('\n');
        out.push_str(&legs(summary));
    }
    out.push('\n');
    out.push_str(&actuators(summary));
    out.push('\n');
    out.push_str(&flags(summary));
    out.push('\n');
    out.push_str(&extremes(summary));
    out
}

fn path_errors(y: &AxisSummary, z: &AxisSummary) -> String {
    let mut errors = Table::new(["path error", "cross-track y", "vertical-track z"]);
    for (label, ty, tz) in [
        (
            "time to |e| < 1 m [s]",
            y.time_below_1m_s,
            z.time_below_1m_s,
        ),
        (
            "time to |e| < 0.5 m [s]",
            y.time_below_0_5m_s,
            z.time_below_0_5m_s,
        ),
        (
            "time to |e| < 0.1 m [s]",
            y.time_below_0_1m_s,
            z.time_below_0_1m_s,
        ),
    ] {
        errors.row([label.to_string(), time(ty), time(tz)]);
    }
    for (label, vy, vz) in [
        ("overshoot [m]", y.overshoot_m, z.overshoot_m),
        ("final |e| [m]", y.final_abs_m, z.final_abs_m),
        ("RMS last 30 s [m]", y.rms_last_30s_m, z.rms_last_30s_m),
    ] {
        errors.row([label.to_string(), format!("{vy:.3}"), format!("{vz:.3}")]);
    }
    errors.render()
}

fn speed_settling(steps: &[SpeedSettling]) -> String {
    let mut speed = Table::new([
        "speed step",
        "at [s]",
        "u_d [m/s]",
        "size [m/s]",
        "band [m/s]",
        "settling [s]",
    ]);
    for (k, step) in steps.iter().enumerate() {
        speed.row([
            format!("{}", k + 1),
            format!("{:.2}", step.step_time_s),
            format!("{:.3}", step.u_d_mps),
            format!("{:.3}", step.step_size_mps),
            format!("{:.3}", step.band_mps),
            time(step.settling_time_s),
        ]);
    }
    speed.render()
}

fn legs(summary: &Summary) -> String {
    let mut legs = Table::new([
        "leg",
        "start [s]",
        "switch [s]",
        "turn [deg]",
        "psi os [deg]",
        "y os [m]",
        "y<0.5 after [s]",
        "y RMS [m]",
        "z os [m]",
        "z<0.5 after [s]",
        "z RMS [m]",
    ]);
    let opt =
        |v: Option<f64>, digits: usize| v.map_or_else(|| "-".to_string(), |v| fixed(v, digits));
    for leg in &summary.legs {
        let (y, z) = (&leg.cross_track, &leg.vertical_track);
        legs.row([
            format!("{}", leg.leg),
            fixed(leg.start_s, 2),
            opt(leg.switch_s, 2),
            opt(leg.course_change_deg, 1),
            opt(leg.heading_overshoot_deg, 2),
            fixed(y.overshoot_m, 3),
            time(y.time_below_0_5m_s),
            opt(y.rms_after_convergence_m, 3),
            fixed(z.overshoot_m, 3),
            time(z.time_below_0_5m_s),
            opt(z.rms_after_convergence_m, 3),
        ]);
    }
    legs.render()
}

fn actuators(summary: &Summary) -> String {
    let a = &summary.actuators;
    let mut table = Table::new([
        "actuator",
        "reversals",
        "max in 10 s",
        "total variation",
        "at limit [%]",
    ]);
    for (label, q) in [
        ("propeller [RPM]", &a.propeller_rpm),
        ("dive rudder [deg]", &a.dive_rudder_deg),
        ("steering rudder [deg]", &a.steering_rudder_deg),
    ] {
        table.row([
            label.to_string(),
            format!("{}", q.reversals),
            format!("{}", q.max_reversals_in_window),
            fixed(q.total_variation, 1),
            percent(q.at_limit_fraction),
        ]);
    }
    table.render()
}

fn flags(summary: &Summary) -> String {
    let f = &summary.status_fractions;
    let mut flags = Table::new([
        "share of samples",
        "rpm sat.",
        "dive rudder sat.",
        "steering rudder sat.",
        "low authority",
        "input rejected",
    ]);
    flags.row([
        "[%]".to_string(),
        percent(f.rpm_saturated),
        percent(f.dive_rudder_saturated),
        percent(f.steering_rudder_saturated),
        percent(f.low_authority),
        percent(f.input_rejected),
    ]);
    flags.render()
}

fn extremes(summary: &Summary) -> String {
    let mut extremes = Table::new(["extremes", "value"]);
    extremes.row([
        "max |pitch| [deg]".to_string(),
        fixed(summary.max_abs_pitch_deg, 2),
    ]);
    extremes.row([
        "max |roll| [deg]".to_string(),
        fixed(summary.max_abs_roll_deg, 2),
    ]);
    extremes.row(["min u [m/s]".to_string(), fixed(summary.min_u_mps, 3)]);
    extremes.render()
}

fn fixed(v: f64, digits: usize) -> String {
    format!("{v:.digits$}")
}

fn time(t: Option<f64>) -> String {
    t.map_or_else(|| "never".to_string(), |t| format!("{t:.2}"))
}

fn percent(share: f64) -> String {
    format!("{:.1}", 100.0 * share)
}

/// A text table: first column left-aligned, the others right-aligned, two spaces apart.
struct Table<const N: usize> {
    rows: Vec<[String; N]>,
}

impl<const N: usize> Table<N> {
    fn new(header: [&str; N]) -> Self {
        Self {
            rows: vec![header.map(str::to_string)],
        }
    }

    fn row(&mut self, cells: [String; N]) {
        self.rows.push(cells);
    }

    fn render(&self) -> String {
        let mut widths = [0_usize; N];
        for row in &self.rows {
            for (width, cell) in widths.iter_mut().zip(row) {
                *width = (*width).max(cell.chars().count());
            }
        }
        let mut out = String::new();
        for row in &self.rows {
            for (i, (cell, width)) in row.iter().zip(widths).enumerate() {
                if i == 0 {
                    out.push_str(&format!("{cell:<width$}"));
                } else {
                    out.push_str(&format!("  {cell:>width$}"));
                }
            }
            out.push('\n');
        }
        out
    }
}
