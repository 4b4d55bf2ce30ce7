//! Monte Carlo campaigns cut into shards and merged give, run for run and bit for bit, the
//! report of one process; merge refuses shards of different campaigns, missing or repeated
//! shards. Runs the built binary, so the JSON written and read back is part of the check.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

const RUNS: &str = "12";
// Short runs: the check is on bookkeeping, not convergence (most runs do not converge in 30 s,
// so failures and NaN-free totals are both exercised).
const DURATION: &str = "30";

fn host_sim(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_host-sim"))
        .args(args)
        .output()
        .expect("host-sim runs");
    out
}

fn ok(args: &[&str]) {
    let out = host_sim(args);
    assert!(
        out.status.success(),
        "host-sim {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn campaign(dir: &Path, shard: Option<(u64, u64)>) {
    let out = dir.to_str().unwrap().to_owned();
    let mut args = vec![
        "montecarlo",
        "--runs",
        RUNS,
        "--seed",
        "7",
        "--duration-s",
        DURATION,
        "--out",
        &out,
    ];
    let s;
    if let Some((i, n)) = shard {
        s = format!("{i}/{n}");
        args.extend(["--shard", &s]);
    }
    ok(&args);
}

fn report(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("montecarlo.json")).expect("report written");
    serde_json::from_str(&text).expect("json")
}

/// The report's text without its `wall_s` line.
fn text_without_wall(dir: &Path) -> String {
    let text = std::fs::read_to_string(dir.join("montecarlo.json")).expect("report written");
    let kept: Vec<&str> = text.lines().filter(|l| !l.contains("\"wall_s\"")).collect();
    assert!(kept.len() + 1 == text.lines().count(), "one wall_s line");
    kept.join("\n")
}

/// The report without its wall time (the one figure that depends on the machine).
fn without_wall(mut v: Value) -> Value {
    v["totals"]
        .as_object_mut()
        .expect("totals")
        .remove("wall_s")
        .expect("wall_s");
    v
}

#[test]
fn merged_shards_equal_the_single_process_run() {
    let tmp = std::env::temp_dir().join(format!("mc-shards-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let single = tmp.join("single");
    campaign(&single, None);
    let whole = without_wall(report(&single));
    assert_eq!(whole["runs"].as_array().unwrap().len(), 12);
    for n in [1u64, 3, 4] {
        let dirs: Vec<_> = (0..n).map(|i| tmp.join(format!("n{n}-s{i}"))).collect();
        for (i, d) in dirs.iter().enumerate() {
            campaign(d, Some((i as u64, n)));
            let r = report(d);
            assert_eq!(r["shard"]["index"], i as u64);
            assert_eq!(r["campaign_runs"], 12);
        }
        let merged = tmp.join(format!("n{n}-merged"));
        let mut args = vec!["montecarlo".to_owned(), "merge".to_owned()];
        // Shards in reverse order: merge sorts by run index.
        args.extend(dirs.iter().rev().map(|d| d.to_str().unwrap().to_owned()));
        args.extend(["--out".to_owned(), merged.to_str().unwrap().to_owned()]);
        ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(without_wall(report(&merged)), whole, "{n} shards");
        // Byte for byte, too (every float read back exactly), but for the wall-time line.
        assert_eq!(
            text_without_wall(&merged),
            text_without_wall(&single),
            "{n} shards"
        );
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn merge_refuses_missing_repeated_and_foreign_shards() {
    let tmp = std::env::temp_dir().join(format!("mc-merge-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let d: Vec<_> = (0..3).map(|i| tmp.join(format!("s{i}"))).collect();
    for (i, dir) in d.iter().enumerate() {
        campaign(dir, Some((i as u64, 3)));
    }
    let p = |x: &Path| x.to_str().unwrap().to_owned();
    let out = p(&tmp.join("out"));
    let err = |dirs: &[String]| {
        let mut args = vec!["montecarlo", "merge"];
        args.extend(dirs.iter().map(String::as_str));
        args.extend(["--out", &out]);
        let o = host_sim(&args);
        assert!(!o.status.success(), "{dirs:?} merged");
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let e = err(&[p(&d[0]), p(&d[1])]);
    assert!(
        e.contains("run 2 of 12 is in none of the reports (missing shards of 3?)"),
        "{e}"
    );
    let e = err(&[p(&d[0]), p(&d[1]), p(&d[2]), p(&d[1])]);
    assert!(
        e.contains("run 1 is in more than one report (shard 1/3 given twice?)"),
        "{e}"
    );
    // A shard of another seed.
    let other = tmp.join("other");
    ok(&[
        "montecarlo",
        "--runs",
        RUNS,
        "--seed",
        "8",
        "--duration-s",
        DURATION,
        "--shard",
        "2/3",
        "--out",
        &p(&other),
    ]);
    let e = err(&[p(&d[0]), p(&d[1]), p(&other)]);
    assert!(
        e.contains("shard 2/3 differs from shard 0/3 in seed (8 vs 7): not the same campaign"),
        "{e}"
    );
    assert!(!tmp.join("out").exists(), "nothing written on a refusal");
    let o = host_sim(&["montecarlo", "--runs", "4", "--shard", "4/4"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("--shard \"4/4\" is not I/N with N >= 1 and 0 <= I < N"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let _ = std::fs::remove_dir_all(&tmp);
}
