//! The firmware's control model in each form against the simulator's plant in the same form:
//! the five controlled rows of the plant's generalised force (roll rate and roll angle 0)
//! equal `M (A nu + B tau + f)` of the control model, at many speeds and motions. This is
//! what makes the paper reproduction a matched-model run, and shows the mismatch the
//! realistic model would have on the paper-form plant.

use firmware::model::{ControlModel, ControlModelForm, Vec5};
use host_sim::actuators::ActuatorPosition;
use host_sim::plant::dynamics::{generalized_force, Model};
use host_sim::plant::kinematics::EulerTrig;
use host_sim::plant::PlantForm;
use host_sim::vehicle::hugin_1000;
use nalgebra::{SVector, Vector6};

/// Largest relative difference between the plant's force and the model's over a grid.
fn worst(form: PlantForm, model_form: ControlModelForm) -> f64 {
    let mut vp = hugin_1000().unwrap();
    vp.control_model = model_form;
    let plant = Model::new(&vp, form).unwrap();
    let cm = ControlModel::<f64>::new(&vp).unwrap();
    let mut worst = 0.0f64;
    for u in [0.3, 0.8, 1.25, 1.75, 2.058, 2.6] {
        for (k, theta) in [-0.4f64, 0.0, 0.3].into_iter().enumerate() {
            let s = if k % 2 == 0 { 1.0 } else { -1.0 };
            let (v, w, q, r) = (0.12 * s, -0.07, 0.03 * s, -0.05);
            let (rpm, dd, ds) = (150.0, 0.2 * s, -0.15);
            let nu6 = Vector6::new(u, v, w, 0.0, q, r);
            let act = ActuatorPosition {
                rpm,
                dive_rudder_rad: dd,
                steering_rudder_rad: ds,
            };
            let g = generalized_force(&plant, &EulerTrig::new(0.0, theta, 0.4), &nu6, &act);
            let want = [g[0], g[1], g[2], g[4], g[5]];
            let thrust = f64::from(vp.actuation.thrust_per_rpm2) * rpm * rpm;
            let nu = Vec5::new(u, v, w, q, r);
            let tau = SVector::<f64, 3>::new(thrust, dd, ds);
            let force = cm.mass_matrix() * cm.acceleration(&nu, theta, &tau);
            for (a, b) in want.iter().zip(force.iter()) {
                worst = worst.max((a - b).abs() / want.iter().fold(1.0f64, |m, x| m.max(x.abs())));
            }
        }
    }
    worst
}

#[test]
fn each_control_model_form_matches_the_plant_of_the_same_form() {
    let paper = worst(PlantForm::PaperForm, ControlModelForm::PaperForm);
    let real = worst(PlantForm::Realistic, ControlModelForm::Realistic);
    println!("paper {paper:e}, realistic {real:e}");
    assert!(paper < 1e-6, "paper form: {paper}");
    assert!(real < 1e-6, "realistic: {real}");
    // And the forms really differ: the realistic model on the paper-form plant is off.
    let crossed = worst(PlantForm::PaperForm, ControlModelForm::Realistic);
    println!("crossed {crossed:e}");
    assert!(crossed > 0.05, "crossed: {crossed}");
}

#[test]
fn the_paper_form_vehicle_is_the_shipped_one_but_for_the_model_form() {
    let dir = host_sim::vehicle::vehicles_dir();
    let base = host_sim::vehicle::load_vehicle(dir.join("hugin-1000.toml")).unwrap();
    let paper = host_sim::vehicle::load_vehicle(dir.join("hugin-1000-paper-form.toml")).unwrap();
    assert_eq!(base.control_model, ControlModelForm::Realistic);
    assert_eq!(paper.control_model, ControlModelForm::PaperForm);
    assert_eq!(
        firmware::model::VehicleParams {
            control_model: ControlModelForm::Realistic,
            ..paper
        },
        base
    );
    // The field is optional: a file without it builds the realistic model.
    let text = std::fs::read_to_string(dir.join("hugin-1000.toml")).unwrap();
    let without: String = text
        .lines()
        .filter(|l| !l.starts_with("control_model"))
        .map(|l| format!("{l}\n"))
        .collect();
    let parsed: firmware::model::VehicleParams = toml::from_str(&without).unwrap();
    assert_eq!(parsed, base);
}
