//! Seabed grids through real files: ESRI ASCII written, read back, interpolated, oriented,
//! and refused with exact messages.

use host_sim::seabed::{ascii, SeabedGrid, SyntheticSeabed};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("seabed_grid");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn write(name: &str, text: &str) -> PathBuf {
    let p = tmp(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// 3 columns × 2 rows, corner registration: cell centres at east 1025, 1075, 1125 m and
/// north 2075 m (first row, the northern one) and 2025 m (second row).
const GRID_3X2: &str = "ncols 3\nnrows 2\nxllcorner 1000\nyllcorner 2000\ncellsize 50\n\
                        -100 -110 -130\n-104 -116 -140\n";

#[test]
fn seabed_grid_round_trip_and_bilinear_by_hand() {
    let path = write("3x2.asc", GRID_3X2);
    let g = ascii::read_file(&path).unwrap();
    // Grid points: depth = -elevation, rows north to south.
    let points = [
        (2075.0, 1025.0, 100.0),
        (2075.0, 1075.0, 110.0),
        (2075.0, 1125.0, 130.0),
        (2025.0, 1025.0, 104.0),
        (2025.0, 1075.0, 116.0),
        (2025.0, 1125.0, 140.0),
    ];
    for (n, e, d) in points {
        assert!((g.depth_at(n, e).unwrap() - d).abs() < 1e-9, "{n} {e}");
    }
    // East 1/4 of the way from 1025 to 1075 (1037.5), north 3/4 of the way from 2025 to
    // 2075 (2062.5). South row: -104 + 0.25 (-116 + 104) = -107. North row:
    // -100 + 0.25 (-110 + 100) = -102.5. Between: -107 + 0.75 (-102.5 + 107) = -103.625.
    assert!((g.depth_at(2062.5, 1037.5).unwrap() - 103.625).abs() < 1e-9);
    // East 3/4 from 1075 to 1125 (1112.5), north 1/4 from 2025 to 2075 (2037.5).
    // South: -116 + 0.75 (-24) = -134. North: -110 + 0.75 (-20) = -125.
    // Between: -134 + 0.25 (9) = -131.75.
    assert!((g.depth_at(2037.5, 1112.5).unwrap() - 131.75).abs() < 1e-9);

    // Written by the writer and read back: the same grid, value for value.
    let out = tmp("3x2_rewritten.asc");
    ascii::write_file(&out, &g).unwrap();
    let back = ascii::read_file(&out).unwrap();
    assert_eq!(back.extent_m(), (2025.0, 2075.0, 1025.0, 1125.0));
    for (n, e, d) in points {
        assert!((back.depth_at(n, e).unwrap() - d).abs() < 1e-9);
    }
    assert_eq!(
        back.depth_at(2062.5, 1037.5).unwrap(),
        g.depth_at(2062.5, 1037.5).unwrap()
    );
}

#[test]
fn seabed_grid_orientation_north_and_east() {
    // Elevation rises to the north: the first (northern) row is the shallowest.
    let north = write(
        "rises_north.asc",
        "ncols 2\nnrows 3\nxllcenter 0\nyllcenter 0\ncellsize 10\n-80 -80\n-90 -90\n-100 -100\n",
    );
    let g = ascii::read_file(&north).unwrap();
    let d_dn = (g.depth_at(15.0, 5.0).unwrap() - g.depth_at(5.0, 5.0).unwrap()) / 10.0;
    let d_de = (g.depth_at(10.0, 7.5).unwrap() - g.depth_at(10.0, 2.5).unwrap()) / 5.0;
    assert_eq!((d_dn, d_de), (-1.0, 0.0));
    // Elevation rises to the east: the last column is the shallowest.
    let east = write(
        "rises_east.asc",
        "ncols 3\nnrows 2\nxllcenter 0\nyllcenter 0\ncellsize 10\n-100 -90 -80\n-100 -90 -80\n",
    );
    let g = ascii::read_file(&east).unwrap();
    let d_de = (g.depth_at(5.0, 15.0).unwrap() - g.depth_at(5.0, 5.0).unwrap()) / 10.0;
    let d_dn = (g.depth_at(7.5, 10.0).unwrap() - g.depth_at(2.5, 10.0).unwrap()) / 5.0;
    assert_eq!((d_de, d_dn), (-1.0, 0.0));
}

#[test]
fn seabed_grid_file_errors_name_the_file() {
    let p = write(
        "short.asc",
        "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\n1 2 3\n4 5\n",
    );
    assert_eq!(
        ascii::read_file(&p).unwrap_err().to_string(),
        format!(
            "{}: line 7: row 2 has 2 values, expected ncols = 3 (short by 1)",
            p.display()
        )
    );
    let p = write(
        "nodata.asc",
        "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 10\nnodata_value -9999\n\
         -1 -2 -3\n-4 -5 -9999\n",
    );
    let g = ascii::read_file(&p).unwrap();
    assert_eq!(g.depth_at(10.0, 10.0).unwrap(), 3.0);
    assert_eq!(
        g.depth_at(10.0, 20.0).unwrap_err().to_string(),
        format!(
            "{}: NODATA at row 2, column 3 (cell centre north 5 m, east 25 m) next to the \
             query point north 10 m, east 20 m",
            p.display()
        )
    );
    let missing = tmp("does_not_exist.asc");
    let e = ascii::read_file(&missing).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}: cannot read: ", missing.display())),
        "{e}"
    );
}

#[test]
fn seabed_grid_synthetic_saved_and_reloaded_bit_for_bit() {
    let mut s = SyntheticSeabed::slope_and_ridge_example();
    s.north_max_m = 1000.0;
    s.east_max_m = 2500.0;
    let g = s.render().unwrap();
    let p = tmp("synthetic.asc");
    ascii::write_file(&p, &g).unwrap();
    let back: SeabedGrid = ascii::read_file(&p).unwrap();
    assert_eq!(back.extent_m(), g.extent_m());
    for r in 1..=g.nrows() {
        for c in 1..=g.ncols() {
            assert_eq!(
                back.cell_elevation_m(r, c).to_bits(),
                g.cell_elevation_m(r, c).to_bits()
            );
        }
    }
    assert_eq!(
        back.depth_at(512.3, 1987.6).unwrap(),
        g.depth_at(512.3, 1987.6).unwrap()
    );
}
