mod common;
use firmware::gains::synthesis::{synthesize, SynthesisTuning};
use firmware::model::ControlModel;
#[test]
fn dbg() {
    let model = ControlModel::<f64>::new(&common::hugin()).unwrap();
    for yp in [
        [-0.2, -0.3],
        [-0.3, -0.5],
        [-0.6, -0.7],
        [-1.0, -1.2],
        [-0.3, -2.0],
        [-2.0, -3.0],
        [-0.1, -0.15],
    ] {
        for sp in [
            [-0.3, -0.35, -0.6, -0.7],
            [-0.3, -0.35, -0.2, -0.3],
            [-0.3, -0.35, -1.0, -1.5],
            [-0.3, -0.35, -0.3, -2.0],
        ] {
            let t = SynthesisTuning {
                surge_pitch_poles: sp,
                yaw_poles: yp,
                thrust_weight: 0.0,
                k_sigma_pitch: 0.5,
            };
            let u = 1.25;
            let g = match synthesize(&model, u, &t) {
                Ok(g) => g,
                Err(e) => {
                    println!("yaw {yp:?} sp {sp:?} ERR {e:?}");
                    continue;
                }
            };
            println!(
                "yaw {yp:?} h2={:.3?} g2={:.1} k2={:.1?} | sp {sp:?} h1={:.3?} g1={:.1}",
                g.h2.as_slice(),
                g.g2,
                g.k2.as_slice(),
                g.h1.as_slice(),
                g.g1[1]
            );
        }
    }
}
