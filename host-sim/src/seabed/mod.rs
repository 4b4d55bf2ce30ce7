//! The seabed: a regular elevation grid, bilinearly interpolated, read from an ESRI ASCII
//! grid file ([`ascii`]) or rendered from a seeded synthetic description ([`synthetic`]).
//!
//! Conventions (NED, like the rest of host-sim):
//! - x = east, y = north of the local NED origin, in metres.
//! - Grid values are ELEVATION in metres, positive up (a seabed 100 m down is −100).
//! - [`SeabedGrid::depth_at`] returns the DEPTH of the seabed below the surface, positive
//!   down: `-elevation`.
//! - Rows are stored as in the file: row 1 is the northernmost, columns run west to east.
//!   Rows and columns in error messages are 1-based in that order.
//! - Interpolation runs between cell centres, so the queryable extent is the rectangle
//!   spanned by the outer cell centres.
//!
//! [`SeabedConfig`] is the serde form for a scenario's `[seabed]` table (`grid = "x.asc"`
//! or `synthetic = { ... }`); [`check::prepare`] loads and checks it with the scenario.
#![warn(missing_docs)]

pub mod ascii;
pub mod check;
pub mod config;
pub mod synthetic;

pub use config::SeabedConfig;
pub use synthetic::{Ridge, Roughness, SyntheticSeabed, Wall};

/// The seabed later code queries: one kind, whatever its origin.
pub type Seabed = SeabedGrid;

/// Everything that can go wrong loading or querying a seabed. Each message names the
/// source (file path or "synthetic"), where the problem is, the value and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SeabedError {
    /// The file could not be read.
    #[error("{source_name}: cannot read: {message}")]
    Io {
        /// File path.
        source_name: String,
        /// The operating system's message.
        message: String,
    },
    /// A required header key is absent.
    #[error("{source_name}: header is missing `{key}` (expected {expected})")]
    MissingKey {
        /// File path or "synthetic".
        source_name: String,
        /// The key (or alternatives) that is missing.
        key: String,
        /// What the header must hold.
        expected: String,
    },
    /// A header value is malformed, out of range, unknown or repeated.
    #[error("{source_name}: line {line}: header `{key}` = `{text}`, expected {expected}")]
    BadHeader {
        /// File path or "synthetic".
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// The header key as written.
        key: String,
        /// The value as written.
        text: String,
        /// What was expected.
        expected: String,
    },
    /// A data row has the wrong number of values.
    #[error(
        "{source_name}: line {line}: row {row} has {found} values, expected ncols = {expected} ({})",
        count_diff(*found, *expected)
    )]
    RowLength {
        /// File path.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// 1-based data row (row 1 is the northernmost).
        row: usize,
        /// Values found on the row.
        found: usize,
        /// ncols.
        expected: usize,
    },
    /// The data do not hold nrows × ncols values (and the rows are not one per line).
    #[error(
        "{source_name}: {found} data values on {lines} lines, expected nrows × ncols = {expected} ({})",
        count_diff(*found, *expected)
    )]
    ValueCount {
        /// File path.
        source_name: String,
        /// Values found in total.
        found: usize,
        /// Non-empty data lines.
        lines: usize,
        /// nrows × ncols.
        expected: usize,
    },
    /// A data value is not a number.
    #[error("{source_name}: line {line}: row {row}, column {col}: `{text}` is not a number")]
    BadValue {
        /// File path.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// 1-based data row (row 1 is the northernmost).
        row: usize,
        /// 1-based column (column 1 is the westernmost).
        col: usize,
        /// The value as written.
        text: String,
    },
    /// One of the four cells around the query point holds NODATA.
    #[error(
        "{source_name}: NODATA at row {row}, column {col} (cell centre north {cell_north_m} m, \
         east {cell_east_m} m) next to the query point north {north_m} m, east {east_m} m"
    )]
    NoData {
        /// File path or "synthetic".
        source_name: String,
        /// 1-based row of the NODATA cell (row 1 is the northernmost).
        row: usize,
        /// 1-based column of the NODATA cell (column 1 is the westernmost).
        col: usize,
        /// North of the NODATA cell's centre, m.
        cell_north_m: f64,
        /// East of the NODATA cell's centre, m.
        cell_east_m: f64,
        /// Query north, m.
        north_m: f64,
        /// Query east, m.
        east_m: f64,
    },
    /// The query point lies outside the rectangle of the outer cell centres.
    #[error(
        "{source_name}: position north {north_m} m, east {east_m} m is outside the grid \
         (north {north_min_m}..{north_max_m} m, east {east_min_m}..{east_max_m} m, \
         between the outer cell centres)"
    )]
    OutsideGrid {
        /// File path or "synthetic".
        source_name: String,
        /// Query north, m.
        north_m: f64,
        /// Query east, m.
        east_m: f64,
        /// Southernmost cell centre, m.
        north_min_m: f64,
        /// Northernmost cell centre, m.
        north_max_m: f64,
        /// Westernmost cell centre, m.
        east_min_m: f64,
        /// Easternmost cell centre, m.
        east_max_m: f64,
    },
    /// A scenario's `[seabed]` table names neither or both of `grid` and `synthetic`.
    #[error("[seabed] needs exactly one of `grid` and `synthetic`, {found}")]
    Source {
        /// What the table holds ("neither is given", "both are given").
        found: String,
    },
    /// A synthetic seabed parameter is out of range.
    #[error("synthetic: `{field}` = {value}, expected {expected}")]
    BadSynthetic {
        /// The configuration field.
        field: String,
        /// Its value.
        value: f64,
        /// What was expected.
        expected: String,
    },
}

/// "short by N" / "N too many" for the count messages.
fn count_diff(found: usize, expected: usize) -> String {
    if found < expected {
        format!("short by {}", expected - found)
    } else {
        format!("{} too many", found - expected)
    }
}

/// A regular elevation grid (cell centres on a square lattice), the one seabed type.
#[derive(Debug, Clone, PartialEq)]
pub struct SeabedGrid {
    source_name: String,
    ncols: usize,
    nrows: usize,
    /// East of the south-west (lower-left) cell centre, m.
    east_ll_centre_m: f64,
    /// North of the south-west (lower-left) cell centre, m.
    north_ll_centre_m: f64,
    cell_size_m: f64,
    /// The NODATA marker written to and read from files, if any.
    nodata_value: Option<f64>,
    /// Elevation, m, positive up; row-major, northernmost row first; NaN = NODATA.
    elevations_m: Vec<f64>,
}

impl SeabedGrid {
    /// A grid from elevations (m, positive up) in file order: `rows_north_to_south[0]` is
    /// the northernmost row, each row west to east. `east_ll_centre_m`/`north_ll_centre_m`
    /// place the south-west cell centre. NaN marks NODATA. `source_name` appears in errors
    /// (which report line 0: the rows come from memory, not a file).
    pub fn from_rows(
        source_name: &str,
        east_ll_centre_m: f64,
        north_ll_centre_m: f64,
        cell_size_m: f64,
        rows_north_to_south: &[Vec<f64>],
    ) -> Result<Self, SeabedError> {
        let nrows = rows_north_to_south.len();
        let ncols = rows_north_to_south.first().map_or(0, Vec::len);
        let bad = |key: &str, text: String, expected: &str| SeabedError::BadHeader {
            source_name: source_name.to_string(),
            line: 0,
            key: key.to_string(),
            text,
            expected: expected.to_string(),
        };
        if nrows == 0 {
            return Err(bad("nrows", "0".into(), "a positive integer"));
        }
        if ncols == 0 {
            return Err(bad("ncols", "0".into(), "a positive integer"));
        }
        if !(cell_size_m.is_finite() && cell_size_m > 0.0) {
            return Err(bad("cellsize", cell_size_m.to_string(), "a number > 0"));
        }
        let mut elevations_m = Vec::with_capacity(nrows * ncols);
        for (r, row) in rows_north_to_south.iter().enumerate() {
            if row.len() != ncols {
                return Err(SeabedError::RowLength {
                    source_name: source_name.to_string(),
                    line: 0,
                    row: r + 1,
                    found: row.len(),
                    expected: ncols,
                });
            }
            elevations_m.extend_from_slice(row);
        }
        Ok(Self::from_parts(
            source_name.to_string(),
            ncols,
            nrows,
            east_ll_centre_m,
            north_ll_centre_m,
            cell_size_m,
            None,
            elevations_m,
        ))
    }

    /// Internal constructor; the caller has validated sizes.
    #[allow(clippy::too_many_arguments)]
    fn from_parts(
        source_name: String,
        ncols: usize,
        nrows: usize,
        east_ll_centre_m: f64,
        north_ll_centre_m: f64,
        cell_size_m: f64,
        nodata_value: Option<f64>,
        elevations_m: Vec<f64>,
    ) -> Self {
        debug_assert_eq!(elevations_m.len(), ncols * nrows);
        Self {
            source_name,
            ncols,
            nrows,
            east_ll_centre_m,
            north_ll_centre_m,
            cell_size_m,
            nodata_value,
            elevations_m,
        }
    }

    /// The file path or "synthetic", as used in error messages.
    pub fn source_name(&self) -> &str {
        &self.source_name
    }

    /// Number of columns (west to east).
    pub fn ncols(&self) -> usize {
        self.ncols
    }

    /// Number of rows (north to south).
    pub fn nrows(&self) -> usize {
        self.nrows
    }

    /// Cell size, m.
    pub fn cell_size_m(&self) -> f64 {
        self.cell_size_m
    }

    /// The NODATA marker the grid was read with (or will be written with), if any.
    pub fn nodata_value(&self) -> Option<f64> {
        self.nodata_value
    }

    /// Queryable extent between the outer cell centres:
    /// `(north_min_m, north_max_m, east_min_m, east_max_m)`.
    pub fn extent_m(&self) -> (f64, f64, f64, f64) {
        (
            self.north_ll_centre_m,
            self.north_ll_centre_m + (self.nrows - 1) as f64 * self.cell_size_m,
            self.east_ll_centre_m,
            self.east_ll_centre_m + (self.ncols - 1) as f64 * self.cell_size_m,
        )
    }

    /// Elevation (m, positive up; NaN = NODATA) of the cell at 1-based `row` (1 = north)
    /// and `col` (1 = west), as stored. Panics outside 1..=nrows, 1..=ncols.
    pub fn cell_elevation_m(&self, row: usize, col: usize) -> f64 {
        assert!((1..=self.nrows).contains(&row) && (1..=self.ncols).contains(&col));
        self.elevations_m[(row - 1) * self.ncols + (col - 1)]
    }

    /// Centre of the cell at 1-based `row` (1 = north) and `col` (1 = west):
    /// `(north_m, east_m)`.
    pub fn cell_centre_m(&self, row: usize, col: usize) -> (f64, f64) {
        (
            self.north_ll_centre_m + (self.nrows - row) as f64 * self.cell_size_m,
            self.east_ll_centre_m + (col - 1) as f64 * self.cell_size_m,
        )
    }

    /// Bilinearly interpolated elevation (m, positive up) at `north_m`, `east_m`.
    pub fn elevation_at(&self, north_m: f64, east_m: f64) -> Result<f64, SeabedError> {
        let (n_min, n_max, e_min, e_max) = self.extent_m();
        let inside = north_m.is_finite()
            && east_m.is_finite()
            && (n_min..=n_max).contains(&north_m)
            && (e_min..=e_max).contains(&east_m);
        if !inside {
            return Err(SeabedError::OutsideGrid {
                source_name: self.source_name.clone(),
                north_m,
                east_m,
                north_min_m: n_min,
                north_max_m: n_max,
                east_min_m: e_min,
                east_max_m: e_max,
            });
        }
        // Fractional indices from the south-west centre; clamp the lower corner so the
        // north/east edges use the last cell pair.
        let fx = ((east_m - e_min) / self.cell_size_m).clamp(0.0, (self.ncols - 1) as f64);
        let fy = ((north_m - n_min) / self.cell_size_m).clamp(0.0, (self.nrows - 1) as f64);
        let i0 = (fx.floor() as usize).min(self.ncols.saturating_sub(2));
        let j0 = (fy.floor() as usize).min(self.nrows.saturating_sub(2));
        let i1 = (i0 + 1).min(self.ncols - 1);
        let j1 = (j0 + 1).min(self.nrows - 1);
        let tx = fx - i0 as f64;
        let ty = fy - j0 as f64;
        // j counts from the south; file row (1-based) = nrows - j.
        let corner = |j: usize, i: usize| -> Result<f64, SeabedError> {
            let (row, col) = (self.nrows - j, i + 1);
            let z = self.cell_elevation_m(row, col);
            if z.is_nan() {
                let (cell_north_m, cell_east_m) = self.cell_centre_m(row, col);
                return Err(SeabedError::NoData {
                    source_name: self.source_name.clone(),
                    row,
                    col,
                    cell_north_m,
                    cell_east_m,
                    north_m,
                    east_m,
                });
            }
            Ok(z)
        };
        let z00 = corner(j0, i0)?;
        let z01 = corner(j0, i1)?;
        let z10 = corner(j1, i0)?;
        let z11 = corner(j1, i1)?;
        let south = z00 + (z01 - z00) * tx;
        let north = z10 + (z11 - z10) * tx;
        Ok(south + (north - south) * ty)
    }

    /// Depth of the seabed below the surface (m, positive down) at `north_m`, `east_m`:
    /// minus the bilinearly interpolated elevation.
    pub fn depth_at(&self, north_m: f64, east_m: f64) -> Result<f64, SeabedError> {
        self.elevation_at(north_m, east_m).map(|z| -z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3 columns × 2 rows, cell 10 m, south-west centre at east 100 m, north 200 m.
    /// North row (north 210): -10 -20 -30; south row (north 200): -40 -50 -60.
    fn grid_3x2() -> SeabedGrid {
        SeabedGrid::from_rows(
            "t",
            100.0,
            200.0,
            10.0,
            &[vec![-10.0, -20.0, -30.0], vec![-40.0, -50.0, -60.0]],
        )
        .unwrap()
    }

    #[test]
    fn seabed_bilinear_hand_computed() {
        let g = grid_3x2();
        // Grid points.
        assert_eq!(g.depth_at(210.0, 100.0).unwrap(), 10.0);
        assert_eq!(g.depth_at(200.0, 120.0).unwrap(), 60.0);
        // East 1/4 of the way from column 2 (110) to 3 (120): 112.5; north 3/4 of the way
        // from the south row (200) to the north row (210): 207.5.
        // South edge: -50 + 0.25 (-60 - -50) = -52.5; north edge: -20 + 0.25 (-10) = -22.5;
        // between: -52.5 + 0.75 (30) = -30.0 → depth 30.0.
        assert!((g.depth_at(207.5, 112.5).unwrap() - 30.0).abs() < 1e-12);
    }

    #[test]
    fn seabed_edges_are_inside() {
        let g = grid_3x2();
        assert_eq!(g.depth_at(210.0, 120.0).unwrap(), 30.0);
        assert_eq!(g.extent_m(), (200.0, 210.0, 100.0, 120.0));
    }

    #[test]
    fn seabed_outside_message() {
        let e = grid_3x2().depth_at(211.0, 105.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t: position north 211 m, east 105 m is outside the grid (north 200..210 m, \
             east 100..120 m, between the outer cell centres)"
        );
        assert!(grid_3x2().depth_at(f64::NAN, 105.0).is_err());
    }

    #[test]
    fn seabed_nodata_message() {
        let g = SeabedGrid::from_rows(
            "t",
            0.0,
            0.0,
            10.0,
            &[vec![-1.0, f64::NAN, -3.0], vec![-4.0, -5.0, -6.0]],
        )
        .unwrap();
        // Both column pairs (1-2 and 2-3) touch row 1, column 2.
        assert!(g.depth_at(5.0, 15.0).is_err());
        let e = g.depth_at(5.0, 5.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t: NODATA at row 1, column 2 (cell centre north 10 m, east 10 m) next to the query \
             point north 5 m, east 5 m"
        );
        // A NODATA cell outside the four around the query point does not matter.
        let g2 = SeabedGrid::from_rows("t", 0.0, 0.0, 10.0, &vec![vec![-1.0, -2.0, f64::NAN]; 2]);
        assert_eq!(g2.unwrap().depth_at(0.0, 5.0).unwrap(), 1.5);
    }

    #[test]
    fn seabed_from_rows_short_row_message() {
        let e =
            SeabedGrid::from_rows("t", 0.0, 0.0, 1.0, &[vec![1.0, 2.0], vec![1.0]]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "t: line 0: row 2 has 1 values, expected ncols = 2 (short by 1)"
        );
    }
}
