//! The case study on the paper's own constant-coefficient plant (fin force frozen at U0):
//! the comparison that shows what speed-dependent fin force costs.

use host_sim::scenario::Scenario;
use host_sim::vehicle::PlantForm;
use integration_tests::run_captured;

#[test]
fn paper_form_plant_converges_and_is_easier_vertically() {
    let mut s = Scenario::case_study().unwrap();
    s.plant_form = PlantForm::PaperForm;
    let paper = run_captured(&s).unwrap().summary;
    let real = run_captured(&Scenario::case_study().unwrap())
        .unwrap()
        .summary;
    let tz = |x: &host_sim::report::Summary| {
        x.vertical_track
            .expect("one-leg run: whole-run figures")
            .time_below_0_5m_s
            .unwrap_or(f64::INFINITY)
    };
    let (y, z) = (
        paper.cross_track.expect("one-leg run: whole-run figures"),
        paper
            .vertical_track
            .expect("one-leg run: whole-run figures"),
    );
    assert!(y.final_abs_m < 0.05 && z.final_abs_m < 0.05);
    assert!(y.overshoot_m <= 1.0 && z.overshoot_m <= 1.0);
    // At 1.25 m/s the frozen fins have 2.7x the realistic force: the climb is faster.
    assert!(
        tz(&paper) < tz(&real),
        "paper {} s vs realistic {} s",
        tz(&paper),
        tz(&real)
    );
}
