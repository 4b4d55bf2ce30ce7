//! The paper reproduction and the realistic case study side by side: runs
//! `host-sim/scenarios/paper-reproduction.toml` and the shipped case study in-process, prints
//! both summaries' path-error rows and writes `paper_vs_realistic.png` (both error histories
//! on one figure) to `--out DIR` (default `out/paper-overlay`):
//! `cargo run --release -p host-sim --example paper_overlay -- --out out/paper-overlay`.

use anyhow::{bail, Context, Result};
use host_sim::report::plots::plot_error_overlay;
use host_sim::runner::{run_in_process, RunOptions};
use host_sim::scenario::{scenarios_dir, Scenario};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = match args.as_slice() {
        [] => "out/paper-overlay".into(),
        [flag, dir] if flag == "--out" => dir.clone(),
        _ => bail!("usage: paper_overlay [--out DIR] (got {args:?})"),
    };
    std::fs::create_dir_all(&out).with_context(|| format!("creating --out {out}"))?;
    let paper = Scenario::load(scenarios_dir().join("paper-reproduction.toml"))?;
    let real = Scenario::case_study()?;
    let opts = RunOptions::default();
    let a = run_in_process(&paper, &opts, &mut |_| {})?;
    let b = run_in_process(&real, &opts, &mut |_| {})?;
    for (name, run) in [("paper reproduction", &a), ("realistic plant", &b)] {
        let Some((y, z)) = run.summary.whole_run() else {
            bail!("{name}: no whole-run figures");
        };
        let f = |x: Option<f64>| x.map_or("never".into(), |v| format!("{v:.1} s"));
        println!(
            "{name:20} |y| < 0.5 m from {}, |z| < 0.5 m from {}, overshoot {:.2} / {:.2} m, \
             at 150 s {:.3} / {:.3} m",
            f(y.time_below_0_5m_s),
            f(z.time_below_0_5m_s),
            y.overshoot_m,
            z.overshoot_m,
            y.final_abs_m,
            z.final_abs_m
        );
    }
    let png = std::path::Path::new(&out).join("paper_vs_realistic.png");
    plot_error_overlay(
        &png,
        ("paper reproduction", &a.samples),
        ("realistic plant", &b.samples),
    )?;
    println!("wrote {}", png.display());
    Ok(())
}
