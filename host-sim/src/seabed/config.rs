//! Scenario configuration for a seabed (serde), not yet wired into the runner or plant:
//! a `[seabed]` table holding either `grid = "path.asc"` or `synthetic = { ... }`.

use super::{ascii, SeabedError, SeabedGrid, SyntheticSeabed};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Where the seabed comes from: one key, `grid` or `synthetic`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SeabedConfig {
    /// An ESRI ASCII grid file; a relative path is taken from the scenario's directory.
    Grid(PathBuf),
    /// A synthetic seabed rendered at load time.
    Synthetic(SyntheticSeabed),
}

impl SeabedConfig {
    /// Loads the seabed; `base_dir` is the directory relative grid paths start from.
    pub fn load(&self, base_dir: &Path) -> Result<SeabedGrid, SeabedError> {
        match self {
            Self::Grid(path) => ascii::read_file(&base_dir.join(path)),
            Self::Synthetic(s) => s.render(),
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
        assert_eq!(
            s.seabed,
            SeabedConfig::Grid(PathBuf::from("maps/fjord.asc"))
        );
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
        assert!(toml::from_str::<Scenario>("[seabed]\n").is_err());
    }
}
