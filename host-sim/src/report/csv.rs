//! `trajectory.csv`: one row per [`Sample`], a header row whose names carry the units.
//!
//! # Design
//! [`COLUMNS`] is the one definition of the file's layout: the required columns first
//! in their fixed order, then the rest, then the text column `mode_name`. Numbers are
//! written with Rust's shortest round-trip formatting, so parsing a cell gives back the exact
//! `f64` (non-finite values appear as `NaN`, `inf`, `-inf`). Integer fields (mode, status,
//! active leg) are written as integers.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use super::sample::Sample;

/// An accessor returning one numeric field of a sample.
pub type Column = fn(&Sample) -> f64;

/// The numeric columns of `trajectory.csv` in file order: header name (with unit) and field.
/// A final text column [`MODE_NAME_COLUMN`] follows them.
pub const COLUMNS: &[(&str, Column)] = &[
    ("t_s", |s| s.t_s),
    ("north_m", |s| s.north_m),
    ("east_m", |s| s.east_m),
    ("down_m", |s| s.down_m),
    ("roll_rad", |s| s.roll_rad),
    ("pitch_rad", |s| s.pitch_rad),
    ("yaw_rad", |s| s.yaw_rad),
    ("u_mps", |s| s.u_mps),
    ("v_mps", |s| s.v_mps),
    ("w_mps", |s| s.w_mps),
    ("p_radps", |s| s.p_radps),
    ("q_radps", |s| s.q_radps),
    ("r_radps", |s| s.r_radps),
    ("rpm", |s| s.rpm),
    ("delta_d_rad", |s| s.delta_d_rad),
    ("delta_s_rad", |s| s.delta_s_rad),
    ("cross_track_m", |s| s.cross_track_m),
    ("vertical_track_m", |s| s.vertical_track_m),
    ("mode", |s| f64::from(s.mode)),
    ("thrust_n", |s| s.thrust_n),
    ("along_track_m", |s| s.along_track_m),
    ("theta_los_rad", |s| s.theta_los_rad),
    ("psi_los_rad", |s| s.psi_los_rad),
    ("theta_d_rad", |s| s.theta_d_rad),
    ("psi_d_rad", |s| s.psi_d_rad),
    ("u_d_mps", |s| s.u_d_mps),
    ("sigma1", |s| s.sigma1),
    ("sigma2", |s| s.sigma2),
    ("status_flags", |s| f64::from(s.status)),
    ("active_leg", |s| f64::from(s.active_leg)),
    ("altitude_m", |s| s.altitude_m),
    ("altitude_measured_m", |s| s.altitude_measured_m),
    ("seabed_down_m", |s| s.seabed_down_m),
    ("vertical_mode", |s| f64::from(s.vertical_mode)),
];

/// Header name of the last column: the mode's name (see [`super::sample::mode_name`]).
pub const MODE_NAME_COLUMN: &str = "mode_name";

/// Writes the header row and one row per sample to `writer` (comma-separated, `\n` line
/// ends).
pub fn write_csv(mut writer: impl Write, samples: &[Sample]) -> io::Result<()> {
    for (name, _) in COLUMNS {
        write!(writer, "{name},")?;
    }
    writeln!(writer, "{MODE_NAME_COLUMN}")?;
    for sample in samples {
        for (_, field) in COLUMNS {
            write!(writer, "{},", field(sample))?;
        }
        writeln!(writer, "{}", sample.mode_name())?;
    }
    writer.flush()
}

/// Writes `samples` as CSV to the file at `path`, creating or truncating it.
pub fn write_csv_file(path: &Path, samples: &[Sample]) -> io::Result<()> {
    write_csv(BufWriter::new(File::create(path)?), samples)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sample whose every field holds a distinct value derived from `i`.
    fn distinct(i: u8) -> Sample {
        let k = f64::from(i);
        Sample {
            t_s: 0.1 * k,
            north_m: 1.0 + k,
            east_m: -2.0 - k,
            down_m: 3.25 + k,
            roll_rad: 0.01 * k,
            pitch_rad: -0.02 * k,
            yaw_rad: 3.0 - 0.03 * k,
            u_mps: 1.5 + 1e-3 * k,
            v_mps: -0.05,
            w_mps: 0.07 / 3.0,
            p_radps: 1e-5,
            q_radps: -2e-4 * k,
            r_radps: 3e-3,
            rpm: 230.0 - k,
            thrust_n: 100.0 * k,
            delta_d_rad: -0.349,
            delta_s_rad: 0.1 * k,
            cross_track_m: 50.0 / (1.0 + k),
            vertical_track_m: -30.0 / (1.0 + k),
            along_track_m: 7.0 * k,
            theta_los_rad: 0.5,
            psi_los_rad: -1.0,
            theta_d_rad: 0.4,
            psi_d_rad: -0.9,
            u_d_mps: 1.25,
            sigma1: 1e-9,
            sigma2: -7.5,
            mode: i % 5,
            status: 0b10101,
            active_leg: u32::from(i),
            altitude_m: 10.0 + k,
            altitude_measured_m: 10.5 - k,
            seabed_down_m: 40.0 + 2.0 * k,
            vertical_mode: i % 4,
            // Not a CSV column.
            ..Sample::default()
        }
    }

    #[test]
    fn header_starts_with_the_required_columns_in_order() {
        let mut out = Vec::new();
        write_csv(&mut out, &[]).unwrap();
        let text = String::from_utf8(out).unwrap();
        let required = "t_s,north_m,east_m,down_m,roll_rad,pitch_rad,yaw_rad,u_mps,v_mps,\
                        w_mps,p_radps,q_radps,r_radps,rpm,delta_d_rad,delta_s_rad,\
                        cross_track_m,vertical_track_m,mode,";
        assert!(text.starts_with(required), "{text}");
        assert!(text.ends_with(",mode_name\n"), "{text}");
        assert_eq!(text.lines().count(), 1);
    }

    #[test]
    fn rows_parse_back_to_the_written_samples() {
        let samples: Vec<Sample> = (0..7).map(distinct).collect();
        let mut out = Vec::new();
        write_csv(&mut out, &samples).unwrap();
        let text = String::from_utf8(out).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), samples.len());
        // Every field of the struct, named here independently of `COLUMNS`.
        for (row, s) in rows.iter().zip(&samples) {
            assert_eq!(row.len(), header.len());
            let cell = |name: &str| {
                let i = header.iter().position(|h| *h == name).unwrap();
                row[i].parse::<f64>().unwrap()
            };
            let expected = [
                ("t_s", s.t_s),
                ("north_m", s.north_m),
                ("east_m", s.east_m),
                ("down_m", s.down_m),
                ("roll_rad", s.roll_rad),
                ("pitch_rad", s.pitch_rad),
                ("yaw_rad", s.yaw_rad),
                ("u_mps", s.u_mps),
                ("v_mps", s.v_mps),
                ("w_mps", s.w_mps),
                ("p_radps", s.p_radps),
                ("q_radps", s.q_radps),
                ("r_radps", s.r_radps),
                ("rpm", s.rpm),
                ("thrust_n", s.thrust_n),
                ("delta_d_rad", s.delta_d_rad),
                ("delta_s_rad", s.delta_s_rad),
                ("cross_track_m", s.cross_track_m),
                ("vertical_track_m", s.vertical_track_m),
                ("along_track_m", s.along_track_m),
                ("theta_los_rad", s.theta_los_rad),
                ("psi_los_rad", s.psi_los_rad),
                ("theta_d_rad", s.theta_d_rad),
                ("psi_d_rad", s.psi_d_rad),
                ("u_d_mps", s.u_d_mps),
                ("sigma1", s.sigma1),
                ("sigma2", s.sigma2),
                ("mode", f64::from(s.mode)),
                ("status_flags", f64::from(s.status)),
                ("active_leg", f64::from(s.active_leg)),
                ("altitude_m", s.altitude_m),
                ("altitude_measured_m", s.altitude_measured_m),
                ("seabed_down_m", s.seabed_down_m),
                ("vertical_mode", f64::from(s.vertical_mode)),
            ];
            for (name, value) in expected {
                // Exact: the shortest round-trip formatting loses nothing.
                assert_eq!(cell(name).to_bits(), value.to_bits(), "{name}");
            }
            let mode_name = header.iter().position(|h| *h == "mode_name").unwrap();
            assert_eq!(row[mode_name], s.mode_name());
            // Integer fields are written without a fraction.
            let mode = header.iter().position(|h| *h == "mode").unwrap();
            assert_eq!(row[mode], s.mode.to_string());
        }
        // Every header name appears once.
        let mut sorted = header.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), header.len());
        assert_eq!(header.len(), 35);
    }
}
