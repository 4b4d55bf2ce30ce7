//! ESRI ASCII grid (`.asc`) reader and writer.
//!
//! Header: `key value` lines, keys case-insensitive, any order: `ncols`, `nrows`,
//! `xllcorner` | `xllcenter`, `yllcorner` | `yllcenter`, `cellsize`, optional
//! `nodata_value`. With `xllcorner`/`yllcorner` the lower-left corner of the lower-left cell
//! is given, so its centre is at corner + cellsize/2; with `xllcenter`/`yllcenter` the centre
//! itself. Data follow in row-major order, the first row is the northernmost. The format
//! allows rows to wrap across lines (ncols decides where a row ends), so any layout with
//! nrows × ncols values is read; when the count is wrong and the file has nrows data lines,
//! the first line without ncols values is named, otherwise the total is reported.
//! Values are elevations, m, positive up; x = east, y = north of the local NED origin.

use super::{SeabedError, SeabedGrid};
use std::fmt::Write as _;
use std::path::Path;

/// The NODATA marker the writer uses when the grid has NODATA cells but no marker of its own.
pub const DEFAULT_NODATA_VALUE: f64 = -9999.0;

const HEADER_KEYS: &str = "ncols, nrows, xllcorner|xllcenter, yllcorner|yllcenter, cellsize";

/// Reads an ESRI ASCII grid file; the path names the source in errors.
pub fn read_file(path: &Path) -> Result<SeabedGrid, SeabedError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| SeabedError::Io {
        source_name: name.clone(),
        message: e.to_string(),
    })?;
    parse(&name, &text)
}

/// Writes `grid` as an ESRI ASCII grid file (centre registration, one row per line, values
/// in Rust's shortest round-trip form, so reading it back gives the same f64s).
pub fn write_file(path: &Path, grid: &SeabedGrid) -> Result<(), SeabedError> {
    std::fs::write(path, to_string(grid)).map_err(|e| SeabedError::Io {
        source_name: path.display().to_string(),
        message: e.to_string(),
    })
}

/// The ESRI ASCII text of `grid` (see [`write_file`]).
pub fn to_string(grid: &SeabedGrid) -> String {
    let (north_min_m, _, east_min_m, _) = grid.extent_m();
    let has_nodata = grid.elevations_m.iter().any(|z| z.is_nan());
    let nodata = grid
        .nodata_value
        .or(has_nodata.then_some(DEFAULT_NODATA_VALUE));
    let mut s = String::new();
    let _ = writeln!(s, "ncols {}", grid.ncols);
    let _ = writeln!(s, "nrows {}", grid.nrows);
    let _ = writeln!(s, "xllcenter {east_min_m}");
    let _ = writeln!(s, "yllcenter {north_min_m}");
    let _ = writeln!(s, "cellsize {}", grid.cell_size_m);
    if let Some(v) = nodata {
        let _ = writeln!(s, "NODATA_value {v}");
    }
    for row in grid.elevations_m.chunks(grid.ncols) {
        let mut first = true;
        for &z in row {
            if !first {
                s.push(' ');
            }
            first = false;
            let z = if z.is_nan() { nodata.unwrap_or(z) } else { z };
            let _ = write!(s, "{z}");
        }
        s.push('\n');
    }
    s
}

/// Which of the two registrations a coordinate was given in.
#[derive(Clone, Copy)]
enum Registration {
    Corner,
    Centre,
}

/// Parses ESRI ASCII grid text; `source_name` names it in errors.
pub fn parse(source_name: &str, text: &str) -> Result<SeabedGrid, SeabedError> {
    let src = || source_name.to_string();
    let bad = |line: usize, key: &str, value: &str, expected: &str| SeabedError::BadHeader {
        source_name: src(),
        line,
        key: key.to_string(),
        text: value.to_string(),
        expected: expected.to_string(),
    };
    let mut ncols: Option<usize> = None;
    let mut nrows: Option<usize> = None;
    let mut x: Option<(f64, Registration)> = None;
    let mut y: Option<(f64, Registration)> = None;
    let mut cellsize: Option<f64> = None;
    let mut nodata: Option<f64> = None;

    let mut lines = text.lines().enumerate().peekable();
    // Header: lines whose first token starts with a letter.
    while let Some(&(i, line)) = lines.peek() {
        let mut tokens = line.split_whitespace();
        let Some(key) = tokens.next() else {
            lines.next();
            continue;
        };
        if !key.starts_with(|c: char| c.is_ascii_alphabetic()) {
            break;
        }
        lines.next();
        let line_no = i + 1;
        let value = tokens.next().unwrap_or("");
        if let Some(extra) = tokens.next() {
            return Err(bad(line_no, key, extra, "one value after the key"));
        }
        let lower = key.to_ascii_lowercase();
        let number = |expected: &str| -> Result<f64, SeabedError> {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(line_no, key, value, expected))
        };
        let count = || -> Result<usize, SeabedError> {
            value
                .parse::<usize>()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| bad(line_no, key, value, "a positive integer"))
        };
        let repeated = |seen: bool| {
            if seen {
                Err(bad(line_no, key, value, "each key once"))
            } else {
                Ok(())
            }
        };
        match lower.as_str() {
            "ncols" => {
                repeated(ncols.is_some())?;
                ncols = Some(count()?);
            }
            "nrows" => {
                repeated(nrows.is_some())?;
                nrows = Some(count()?);
            }
            "xllcorner" | "xllcenter" => {
                repeated(x.is_some())?;
                let reg = if lower == "xllcorner" {
                    Registration::Corner
                } else {
                    Registration::Centre
                };
                x = Some((number("a finite number")?, reg));
            }
            "yllcorner" | "yllcenter" => {
                repeated(y.is_some())?;
                let reg = if lower == "yllcorner" {
                    Registration::Corner
                } else {
                    Registration::Centre
                };
                y = Some((number("a finite number")?, reg));
            }
            "cellsize" => {
                repeated(cellsize.is_some())?;
                let c = number("a number > 0")?;
                if c <= 0.0 {
                    return Err(bad(line_no, key, value, "a number > 0"));
                }
                cellsize = Some(c);
            }
            "nodata_value" => {
                repeated(nodata.is_some())?;
                nodata = Some(number("a finite number")?);
            }
            _ => {
                return Err(bad(
                    line_no,
                    key,
                    value,
                    &format!("one of the keys {HEADER_KEYS}, nodata_value"),
                ))
            }
        }
    }
    let missing = |key: &str| SeabedError::MissingKey {
        source_name: src(),
        key: key.to_string(),
        expected: HEADER_KEYS.to_string(),
    };
    let ncols = ncols.ok_or_else(|| missing("ncols"))?;
    let nrows = nrows.ok_or_else(|| missing("nrows"))?;
    let (x, xreg) = x.ok_or_else(|| missing("xllcorner|xllcenter"))?;
    let (y, yreg) = y.ok_or_else(|| missing("yllcorner|yllcenter"))?;
    let cell_size_m = cellsize.ok_or_else(|| missing("cellsize"))?;
    let centre = |v: f64, reg: Registration| match reg {
        Registration::Corner => v + 0.5 * cell_size_m,
        Registration::Centre => v,
    };
    let east_ll_centre_m = centre(x, xreg);
    let north_ll_centre_m = centre(y, yreg);

    // Data: keep (line number, tokens) per non-empty line.
    let data: Vec<(usize, Vec<&str>)> = lines
        .map(|(i, l)| (i + 1, l.split_whitespace().collect::<Vec<_>>()))
        .filter(|(_, t)| !t.is_empty())
        .collect();
    let expected = ncols * nrows;
    let found: usize = data.iter().map(|(_, t)| t.len()).sum();
    if found == expected {
        // Any layout holding nrows × ncols values is a valid file.
    } else if data.len() == nrows {
        for (r, (line, tokens)) in data.iter().enumerate() {
            if tokens.len() != ncols {
                return Err(SeabedError::RowLength {
                    source_name: src(),
                    line: *line,
                    row: r + 1,
                    found: tokens.len(),
                    expected: ncols,
                });
            }
        }
    } else if found != expected {
        return Err(SeabedError::ValueCount {
            source_name: src(),
            found,
            lines: data.len(),
            expected,
        });
    }
    let mut elevations_m = Vec::with_capacity(expected);
    for (line, tokens) in &data {
        for t in tokens {
            let k = elevations_m.len();
            let v = t
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| SeabedError::BadValue {
                    source_name: src(),
                    line: *line,
                    row: k / ncols + 1,
                    col: k % ncols + 1,
                    text: (*t).to_string(),
                })?;
            elevations_m.push(if Some(v) == nodata { f64::NAN } else { v });
        }
    }
    Ok(SeabedGrid::from_parts(
        src(),
        ncols,
        nrows,
        east_ll_centre_m,
        north_ll_centre_m,
        cell_size_m,
        nodata,
        elevations_m,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse("a.asc", text).unwrap_err().to_string()
    }

    const OK: &str = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n";

    #[test]
    fn seabed_ascii_corner_vs_centre() {
        let corner = parse("a.asc", &format!("{OK}1 2 3\n4 5 6\n")).unwrap();
        assert_eq!(corner.extent_m(), (5.0, 15.0, 5.0, 25.0));
        let centre = parse(
            "a.asc",
            "NCOLS 3\nNROWS 2\nXLLCENTER 0\nYLLCENTER 0\nCELLSIZE 10\n1 2 3\n4 5 6\n",
        )
        .unwrap();
        assert_eq!(centre.extent_m(), (0.0, 10.0, 0.0, 20.0));
        // Keys in another order, mixed case, rows wrapped across lines.
        let wrapped = parse(
            "a.asc",
            "CellSize 10\nyllCorner 0\nNODATA_value -9999\nxllcorner 0\nnrows 2\nncols 3\n\
             1 2\n3 4 5 6\n",
        )
        .unwrap();
        assert_eq!(wrapped.cell_elevation_m(2, 1), 4.0);
        assert_eq!(wrapped.nodata_value(), Some(-9999.0));
    }

    #[test]
    fn seabed_ascii_missing_key_message() {
        assert_eq!(
            err("ncols 3\nnrows 2\nxllcorner 0\ncellsize 10\n1 2 3\n4 5 6\n"),
            "a.asc: header is missing `yllcorner|yllcenter` (expected ncols, nrows, \
             xllcorner|xllcenter, yllcorner|yllcenter, cellsize)"
        );
    }

    #[test]
    fn seabed_ascii_bad_number_message() {
        assert_eq!(
            err("ncols 3\nnrows 2\nxllcorner 0x10\nyllcorner 0\ncellsize 10\n"),
            "a.asc: line 3: header `xllcorner` = `0x10`, expected a finite number"
        );
    }

    #[test]
    fn seabed_ascii_bad_count_message() {
        assert_eq!(
            err("ncols 3\nnrows 0\nxllcorner 0\nyllcorner 0\ncellsize 10\n"),
            "a.asc: line 2: header `nrows` = `0`, expected a positive integer"
        );
        assert_eq!(
            err("ncols 2.5\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n"),
            "a.asc: line 1: header `ncols` = `2.5`, expected a positive integer"
        );
    }

    #[test]
    fn seabed_ascii_bad_cellsize_message() {
        assert_eq!(
            err("ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -10\n"),
            "a.asc: line 5: header `cellsize` = `-10`, expected a number > 0"
        );
    }

    #[test]
    fn seabed_ascii_unknown_and_repeated_key_messages() {
        assert_eq!(
            err("ncols 3\nnrows 2\nxllcorner 0\nxllcenter 0\n"),
            "a.asc: line 4: header `xllcenter` = `0`, expected each key once"
        );
        assert_eq!(
            err("ncols 3\ndx 2\n"),
            "a.asc: line 2: header `dx` = `2`, expected one of the keys ncols, nrows, \
             xllcorner|xllcenter, yllcorner|yllcenter, cellsize, nodata_value"
        );
    }

    #[test]
    fn seabed_ascii_short_row_message() {
        assert_eq!(
            err(&format!("{OK}1 2 3\n4 5\n")),
            "a.asc: line 7: row 2 has 2 values, expected ncols = 3 (short by 1)"
        );
    }

    #[test]
    fn seabed_ascii_value_count_message() {
        assert_eq!(
            err(&format!("{OK}1 2 3\n4 5 6\n7\n")),
            "a.asc: 7 data values on 3 lines, expected nrows × ncols = 6 (1 too many)"
        );
    }

    #[test]
    fn seabed_ascii_bad_value_message() {
        assert_eq!(
            err(&format!("{OK}1 2 3\n4 five 6\n")),
            "a.asc: line 7: row 2, column 2: `five` is not a number"
        );
    }

    #[test]
    fn seabed_ascii_write_parse_round_trip() {
        let g = SeabedGrid::from_rows(
            "x",
            -5.0,
            7.25,
            2.5,
            &[vec![-0.1, f64::NAN], vec![-1e-7, -123.456_789_012_345]],
        )
        .unwrap();
        let text = to_string(&g);
        assert!(text.contains("NODATA_value -9999\n"), "{text}");
        let back = parse("y", &text).unwrap();
        assert_eq!(back.extent_m(), g.extent_m());
        assert_eq!(back.cell_elevation_m(2, 2), -123.456_789_012_345);
        assert!(back.cell_elevation_m(1, 2).is_nan());
    }
}
