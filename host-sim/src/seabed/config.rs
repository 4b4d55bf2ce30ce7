//! Scenario configuration for a seabed (serde): a `[seabed]` table holding either
//! `grid = "path.asc"` or `[seabed.synthetic]`.

use super::{ascii, SeabedError, SeabedGrid, SyntheticSeabed};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Where the seabed comes from: exactly one of `grid` and `synthetic`.
#[derive(Debug, Clone, PartialEq, Default, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SeabedConfig {
    /// An ESRI ASCII grid file (elevations, positive up); a relative path is taken from the
    /// scenario's directory.
    #[serde(default)]
    pub grid: Option<PathBuf>,
    /// A synthetic seabed rendered at load time (instead of `grid`).
    #[serde(default)]
    pub synthetic: Option<SyntheticSeabed>,
}

impl SeabedConfig {
    /// Loads the seabed; `base_dir` is the directory relative grid paths start from.
    pub fn load(&self, base_dir: &Path) -> Result<SeabedGrid, SeabedError> {
        match (&self.grid, &self.synthetic) {
            (Some(path), None) => ascii::read_file(&base_dir.join(path)),
            (None, Some(s)) => s.render(),
            (grid, _) => Err(SeabedError::Source {
                found: if grid.is_some() {
                    "both are given".into()
                } else {
                    "neither is given".into()
                },
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Deserialize)]
    struct Scenario {
        seabed: SeabedConfig,
    }

    #[test]
    fn seabed_config_grid_and_synthetic() {
        let s: Scenario = toml::from_str("[seabed]\ngrid = \"maps/fjord.asc\"\n").unwrap();
        assert_eq!(s.seabed.grid, Some(PathBuf::from("maps/fjord.asc")));
        let e = s.seabed.load(Path::new("/nonexistent")).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("/nonexistent/maps/fjord.asc: cannot read: "),
            "{e}"
        );
        let s: Scenario = toml::from_str(
            "[seabed.synthetic]\nbase_depth_m = 100.0\nslope_deg = 10.0\n\
             slope_direction_deg = 90.0\nnorth_min_m = 0.0\nnorth_max_m = 100.0\n\
             east_min_m = 0.0\neast_max_m = 100.0\ncell_size_m = 10.0\n",
        )
        .unwrap();
        let g = s.seabed.load(Path::new(".")).unwrap();
        assert_eq!(g.source_name(), "synthetic");
        assert!((g.depth_at(0.0, 0.0).unwrap() - 100.0).abs() < 1e-12);
        let none: Scenario = toml::from_str("[seabed]\n").unwrap();
        let e = none.seabed.load(Path::new(".")).unwrap_err().to_string();
        assert_eq!(
            e,
            "[seabed] needs exactly one of `grid` and `synthetic`, neither is given"
        );
    }
}
