//! Ablations of the firmware configuration on the case study (`cargo run --release -p host-sim
//! --example ablation`): each line changes one compiled-in setting and prints the metrics.
use firmware::link::FirmwareLink;
use firmware::{Autopilot, AutopilotConfig, DEFAULT_TUNING};
use host_sim::link::InProcessLink;
use host_sim::runner::{run, vehicles, RunOptions};
use host_sim::scenario::Scenario;
use host_sim::vehicle::PlantForm;

fn main() -> anyhow::Result<()> {
    let base = AutopilotConfig::default();
    let cases: Vec<(&str, AutopilotConfig)> = vec![
        ("defaults", base),
        (
            "thrust_weight = 1 (paper eq. 33)",
            AutopilotConfig {
                thrust_weight: 1.0,
                ..base
            },
        ),
        (
            "engage at 0.5 m/s",
            AutopilotConfig {
                min_authority_speed_mps: 0.5,
                ..base
            },
        ),
        (
            "no pole scaling below 1.5 m/s",
            AutopilotConfig {
                pole_reference_speed_mps: 0.5,
                ..base
            },
        ),
        (
            "pitch rate limit 0.2 rad/s",
            AutopilotConfig {
                pitch_rate_max_radps: 0.2,
                ..base
            },
        ),
    ];
    for form in [PlantForm::Realistic, PlantForm::PaperForm] {
        let mut s = Scenario::case_study()?;
        s.plant_form = form;
        for (name, cfg) in &cases {
            let (nominal, _) = vehicles(&s)?;
            let cfg = AutopilotConfig {
                loop_period_s: s.period_s() as f32,
                ..*cfg
            };
            let ap = Autopilot::new(nominal, cfg, DEFAULT_TUNING)
                .map_err(|e| anyhow::anyhow!("{e:?}"))?;
            // A fresh key and session per run, as `in_process_link` draws them.
            let key = host_sim::keys::KeyMaterial::random(host_sim::keys::DEFAULT_KEY_ID)?;
            let ap = ap.with_link_key(key.link_key(), host_sim::keys::random_session()?);
            let link = InProcessLink::new(FirmwareLink::new(ap), key);
            match run(&s, link, &RunOptions::default(), &mut |_| {}) {
                Ok(out) => {
                    let m = &out.summary;
                    let (Some(y), Some(z)) = (m.cross_track, m.vertical_track) else {
                        println!("{form:?} {name:34} switched legs: no whole-run figures");
                        continue;
                    };
                    let min_rpm = out
                        .samples
                        .iter()
                        .map(|x| x.rpm)
                        .fold(f64::INFINITY, f64::min);
                    println!(
                        "{form:?} {name:34} y<0.5 {:>7.1?} z<0.5 {:>7.1?} os {:.2}/{:.2} fin {:.3}/{:.3} min_u {:.2} min_rpm {:.0} dd_sat {:.2}",
                        y.time_below_0_5m_s, z.time_below_0_5m_s,
                        y.overshoot_m, z.overshoot_m,
                        y.final_abs_m, z.final_abs_m, m.min_u_mps, min_rpm,
                        m.status_fractions.dive_rudder_saturated
                    );
                }
                Err(e) => println!("{form:?} {name:34} FAILED: {e:#}"),
            }
        }
    }
    Ok(())
}
