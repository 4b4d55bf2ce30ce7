//! Vehicle-file loading: the shipped file loads, errors name the file, field and value, and
//! the mismatch helper scales what it says.

use std::path::Path;

use host_sim::plant::dynamics::Model;
use host_sim::vehicle::{
    hugin_1000, load_vehicle, parse_vehicle, vehicles_dir, Mismatch, PlantForm, VehicleError,
    HUGIN_1000_TOML,
};

fn edited(from: &str, to: &str) -> String {
    assert!(
        HUGIN_1000_TOML.contains(from),
        "fixture text `{from}` not in the vehicle file"
    );
    HUGIN_1000_TOML.replacen(from, to, 1)
}

fn err_text(text: &str) -> String {
    parse_vehicle(text, Path::new("test-vehicle.toml"))
        .unwrap_err()
        .to_string()
}

#[test]
fn shipped_vehicle_loads_and_matches_the_embedded_copy() {
    let from_disk = load_vehicle(vehicles_dir().join("hugin-1000.toml")).unwrap();
    assert_eq!(from_disk, hugin_1000().unwrap());
    // Spot values of the scaled REMUS set (docs/vehicle-model.md).
    assert_eq!(from_disk.mass.m22, 2555.6);
    assert_eq!(from_disk.actuation.rpm_max, 230.0);
    assert!((f64::from(from_disk.actuation.rudder_max_rad).to_degrees() - 20.0).abs() < 1e-5);
}

#[test]
fn errors_name_the_file_the_field_and_the_value() {
    let e = err_text(&edited("d1u = 18.55", "d1u = -18.55"));
    assert!(
        e.contains("test-vehicle.toml") && e.contains("damping.d1u") && e.contains("-18.55"),
        "{e}"
    );
    let e = err_text(&edited("m15 = 78.29", "m15 = 7.829"));
    assert!(
        e.contains("mass.m15") && e.contains("7.829") && e.contains("78.2"),
        "{e}"
    );
    let e = err_text(&edited("weight_n = 11581.0", "weight_n = 1158.1"));
    assert!(e.contains("mass.weight_n"), "{e}");
    let e = err_text(&edited("m22 = 2555.6", "m22 = 1000.0"));
    assert!(e.contains("mass.m22") && e.contains("added mass"), "{e}");
    let e = err_text(&edited("buoyancy_n = 11581.0", "buoyancy_n = 15000.0"));
    assert!(e.contains("mass.buoyancy_n"), "{e}");
    // Unknown and missing keys come from the TOML parser, which names the key.
    let e = err_text(&edited("d44 = 174.2", "d44 = 174.2\nd45 = 1.0"));
    assert!(e.contains("d45"), "{e}");
    let e = err_text(&edited("n_rr = -41680.0", ""));
    assert!(e.contains("n_rr"), "{e}");
    // M not positive definite (a huge coupling term), reported by validate().
    let e = err_text(&edited("m26 = -252.93", "m26 = -5000.0"));
    assert!(e.contains("positive definite"), "{e}");
    let e = load_vehicle("/nonexistent/vehicle.toml").unwrap_err();
    assert!(
        matches!(e, VehicleError::Read { .. })
            && e.to_string().contains("/nonexistent/vehicle.toml")
    );
}

#[test]
fn plant_form_parses_from_scenario_spelling() {
    #[derive(serde::Deserialize)]
    struct S {
        form: PlantForm,
    }
    let s: S = toml::from_str("form = \"paper_form\"").unwrap();
    assert_eq!(s.form, PlantForm::PaperForm);
    let s: S = toml::from_str("form = \"realistic\"").unwrap();
    assert_eq!(s.form, PlantForm::Realistic);
    assert!(toml::from_str::<S>("form = \"paper\"").is_err());
}

#[test]
fn mismatch_scales_damping_and_fins_only() {
    let p = hugin_1000().unwrap();
    let q = Mismatch {
        damping: 1.3,
        fin: 0.5,
    }
    .apply(&p, Path::new("hugin"))
    .unwrap();
    let (mp, mq) = (
        Model::new(&p, PlantForm::Realistic).unwrap(),
        Model::new(&q, PlantForm::Realistic).unwrap(),
    );
    for (a, b) in [
        (mp.d1u, mq.d1u),
        (mp.d44, mq.d44),
        (mp.body_lift_per_u, mq.body_lift_per_u),
        (mp.body_lift_moment_per_u, mq.body_lift_moment_per_u),
        (mp.y_vv, mq.y_vv),
        (mp.m_qq, mq.m_qq),
    ] {
        assert!((b / a - 1.3).abs() < 1e-6, "{a} -> {b}");
    }
    assert!((mq.fin_lift / mp.fin_lift - 0.5).abs() < 1e-6);
    assert_eq!(mp.mass, mq.mass);
    assert_eq!(p.mass, q.mass);
    assert_eq!(
        Mismatch::default().apply(&p, Path::new("hugin")).unwrap(),
        p
    );
    let e = Mismatch {
        damping: 0.0,
        fin: 1.0,
    }
    .apply(&p, Path::new("hugin"))
    .unwrap_err();
    assert!(e.to_string().contains("damping"), "{e}");
    assert!(Mismatch {
        damping: 1.0,
        fin: f64::NAN
    }
    .apply(&p, Path::new("hugin"))
    .is_err());
}
