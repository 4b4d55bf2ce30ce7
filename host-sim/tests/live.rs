//! `host-sim run --live`: a WebSocket client connects while the case study runs (at 50x real
//! time), subscribes per the Foxglove WebSocket protocol (`foxglove.websocket.v1`) and
//! receives pose, path-error and link messages during the run; their content is checked
//! against the `trajectory.csv` the same run writes, row by row, bit for bit.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use anyhow::{bail, ensure, Context, Result};
use host_sim::live::SUBPROTOCOL;
use serde_json::{json, Value};
use tungstenite::client::IntoClientRequest;
use tungstenite::Message;

const PACE: &str = "50";
/// The case study: 150 s at 10 Hz.
const STEPS: usize = 1500;

fn host_sim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_host-sim"))
}

fn out_dir(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name)
}

/// Starts a paced live run and returns the child and the address it printed.
fn start_live_run(out: &Path) -> Result<(Child, String)> {
    let mut child = host_sim()
        .args(["run", "--live", "127.0.0.1:0", "--pace", PACE, "--out"])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .context("starting host-sim")?;
    let stderr = child.stderr.take().context("no stderr")?;
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    loop {
        let line = rx
            .recv_timeout(Duration::from_secs(60))
            .context("host-sim printed no live-view address")?;
        if let Some(rest) = line.strip_prefix("live view on ws://") {
            let addr = rest.split_whitespace().next().context("no address")?;
            return Ok((child, addr.to_string()));
        }
    }
}

type Ws = tungstenite::WebSocket<TcpStream>;

fn connect(addr: &str, subprotocol: Option<&str>) -> Result<(Ws, Option<String>)> {
    // A connect interrupted by a signal (another test's child exiting) is retried.
    let stream = loop {
        match TcpStream::connect(addr) {
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            r => break r.with_context(|| format!("connecting to {addr}"))?,
        }
    };
    stream.set_read_timeout(Some(Duration::from_secs(30)))?;
    let mut request = format!("ws://{addr}/").into_client_request()?;
    if let Some(p) = subprotocol {
        request
            .headers_mut()
            .insert("Sec-WebSocket-Protocol", p.parse()?);
    }
    let (ws, response) = tungstenite::client(request, stream).map_err(|e| match e {
        tungstenite::HandshakeError::Failure(e) => anyhow::Error::from(e),
        tungstenite::HandshakeError::Interrupted(_) => anyhow::anyhow!("handshake interrupted"),
    })?;
    let chosen = response
        .headers()
        .get("Sec-WebSocket-Protocol")
        .and_then(|v| v.to_str().ok())
        .map(str::to_string);
    Ok((ws, chosen))
}

/// The next message; a read interrupted by a signal (the other tests' children exiting) is
/// retried.
fn read(ws: &mut Ws) -> tungstenite::Result<Message> {
    loop {
        match ws.read() {
            Err(tungstenite::Error::Io(e)) if e.kind() == std::io::ErrorKind::Interrupted => {}
            r => return r,
        }
    }
}

fn text(ws: &mut Ws) -> Result<Value> {
    loop {
        match read(ws)? {
            Message::Text(t) => return Ok(serde_json::from_str(&t)?),
            Message::Binary(_) => bail!("binary message before the server info"),
            _ => {}
        }
    }
}

/// trajectory.csv as rows keyed by the time in ms.
fn read_csv(path: &Path) -> Result<BTreeMap<u64, BTreeMap<String, f64>>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().context("empty csv")?.split(',').collect();
    let mut rows = BTreeMap::new();
    for line in lines {
        let row: BTreeMap<String, f64> = header
            .iter()
            .zip(line.split(','))
            .filter_map(|(h, v)| Some((h.to_string(), v.parse().ok()?)))
            .collect();
        let t_ms = (row["t_s"] * 1000.0).round() as u64;
        rows.insert(t_ms, row);
    }
    Ok(rows)
}

#[test]
fn live_run_streams_pose_errors_and_link_counters_over_the_foxglove_protocol() -> Result<()> {
    let out = out_dir("live_run");
    let (mut child, addr) = start_live_run(&out)?;
    let (mut ws, chosen) = connect(&addr, Some(SUBPROTOCOL))?;
    ensure!(
        chosen.as_deref() == Some(SUBPROTOCOL),
        "subprotocol {chosen:?}"
    );

    let info = text(&mut ws)?;
    assert_eq!(info["op"], "serverInfo");
    assert!(info["capabilities"]
        .as_array()
        .is_some_and(|c| c.contains(&json!("time"))));
    let advertise = text(&mut ws)?;
    assert_eq!(advertise["op"], "advertise");
    let mut channel = BTreeMap::new();
    for c in advertise["channels"].as_array().context("no channels")? {
        assert_eq!(c["encoding"], "json");
        assert_eq!(c["schemaEncoding"], "jsonschema");
        let schema: Value = serde_json::from_str(c["schema"].as_str().context("schema")?)?;
        assert_eq!(schema["title"], c["schemaName"]);
        channel.insert(
            c["topic"].as_str().context("topic")?.to_string(),
            c["id"].clone(),
        );
    }
    for topic in host_sim::report::mcap::PER_STEP_TOPICS
        .iter()
        .chain(&host_sim::report::mcap::ONCE_TOPICS)
    {
        ensure!(channel.contains_key(*topic), "{topic} not advertised");
    }
    // Subscription ids chosen by the client, as the protocol has it.
    let topics = ["/tf", "/path_errors", "/link", "/tf_static"];
    let subscriptions: Vec<Value> = topics
        .iter()
        .enumerate()
        .map(|(i, t)| json!({ "id": 100 + i, "channelId": channel[*t] }))
        .collect();
    let subscribe = json!({ "op": "subscribe", "subscriptions": subscriptions });
    ws.send(Message::text(subscribe.to_string()))?;

    let mut got: BTreeMap<&str, Vec<(u64, Value)>> = BTreeMap::new();
    let mut times = Vec::new();
    let mut running_at_first_message = None;
    loop {
        let msg = match read(&mut ws) {
            Ok(m) => m,
            Err(tungstenite::Error::ConnectionClosed | tungstenite::Error::AlreadyClosed) => break,
            Err(tungstenite::Error::Protocol(_)) => break,
            Err(e) => return Err(e.into()),
        };
        let Message::Binary(b) = msg else { continue };
        match b.first() {
            Some(1) => {
                let sub = u32::from_le_bytes(b[1..5].try_into()?) as usize;
                let ns = u64::from_le_bytes(b[5..13].try_into()?);
                let topic = topics.get(sub - 100).context("unknown subscription id")?;
                if running_at_first_message.is_none() {
                    running_at_first_message = Some(child.try_wait()?.is_none());
                }
                got.entry(topic)
                    .or_default()
                    .push((ns, serde_json::from_slice(&b[13..])?));
            }
            Some(2) => times.push(u64::from_le_bytes(b[1..9].try_into()?)),
            other => bail!("unexpected opcode {other:?}"),
        }
    }
    let status = child.wait()?;
    ensure!(status.success(), "host-sim exited with {status}");
    assert_eq!(
        running_at_first_message,
        Some(true),
        "no message during the run"
    );

    // The static transform is latched: it arrives although it was sent before we subscribed.
    let tf_static = &got["/tf_static"];
    assert_eq!(tf_static.len(), 1);
    assert_eq!(tf_static[0].1["parent_frame_id"], "world");
    assert_eq!(tf_static[0].1["child_frame_id"], "ned");

    let rows = read_csv(&out.join("trajectory.csv"))?;
    assert_eq!(rows.len(), STEPS);
    let tf = &got["/tf"];
    // Connecting takes well under the run's 3 s of wall time: most steps arrive, in order,
    // one per 100 ms of simulated time, up to the last.
    assert!(tf.len() > STEPS / 2, "{} of {STEPS} poses", tf.len());
    for w in tf.windows(2) {
        assert_eq!(w[1].0 - w[0].0, 100_000_000, "poses not one step apart");
    }
    assert_eq!(tf.last().map(|m| m.0), Some(149_900_000_000));
    for (ns, m) in tf {
        let row = &rows[&(ns / 1_000_000)];
        assert_eq!(m["parent_frame_id"], "ned");
        assert_eq!(m["child_frame_id"], "vehicle");
        assert_eq!(m["timestamp"]["sec"], ns / 1_000_000_000);
        let p = &m["translation"];
        for (axis, column) in [("x", "north_m"), ("y", "east_m"), ("z", "down_m")] {
            assert_eq!(p[axis].as_f64(), Some(row[column]), "{axis} at {ns} ns");
        }
    }
    let errors = &got["/path_errors"];
    assert_eq!(errors.len(), tf.len());
    for (ns, m) in errors {
        let row = &rows[&(ns / 1_000_000)];
        for column in ["cross_track_m", "vertical_track_m", "along_track_m"] {
            assert_eq!(m[column].as_f64(), Some(row[column]), "{column} at {ns} ns");
        }
    }
    // The run converges (the case study's figure): the last cross-track error is small.
    let last_y = errors.last().and_then(|m| m.1["cross_track_m"].as_f64());
    assert!(last_y.is_some_and(|y| y.abs() < 0.5), "last y {last_y:?}");

    // Link counters: every step sends a frame and receives its reply, without errors.
    let link = &got["/link"];
    assert_eq!(link.len(), tf.len());
    for w in link.windows(2) {
        let (a, b) = (&w[0].1, &w[1].1);
        assert!(b["bytes_up"].as_u64() > a["bytes_up"].as_u64());
        assert!(b["bytes_down"].as_u64() > a["bytes_down"].as_u64());
        assert!(b["host"]["frames_ok"].as_u64() > a["host"]["frames_ok"].as_u64());
        assert!(b["vehicle"]["frames_ok"].as_u64() > a["vehicle"]["frames_ok"].as_u64());
        assert_eq!(b["host"]["crc_errors"], 0);
        assert_eq!(b["reply_lost"], false);
        assert_eq!(b["telemetry_received"], true);
    }
    // Time messages: the simulated clock, never going back, reaching the last step.
    assert!(times.windows(2).all(|w| w[1] >= w[0]));
    assert_eq!(times.last(), Some(&149_900_000_000));
    Ok(())
}

#[test]
fn a_client_without_the_foxglove_subprotocol_is_refused() -> Result<()> {
    let out = out_dir("live_refused");
    let (mut child, addr) = start_live_run(&out)?;
    let refused = connect(&addr, None);
    let _ = child.kill();
    let _ = child.wait();
    let e = refused
        .err()
        .context("a client without the subprotocol was accepted")?;
    let http = e.downcast_ref::<tungstenite::Error>();
    match http {
        Some(tungstenite::Error::Http(r)) => assert_eq!(r.status(), 400),
        other => bail!("expected an HTTP 400 refusal, got {other:?} ({e})"),
    }
    Ok(())
}

#[test]
fn pace_out_of_range_and_a_busy_address_are_refused_before_the_run() -> Result<()> {
    for pace in ["0", "-1", "NaN", "20000"] {
        let o = host_sim()
            .args(["run", &format!("--pace={pace}"), "--out"])
            .arg(out_dir("live_pace"))
            .output()?;
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "--pace {pace} accepted");
        assert!(
            err.contains(&format!("--pace {pace}")) && err.contains("(0, 10000]"),
            "--pace {pace}: {err}"
        );
    }
    let busy = std::net::TcpListener::bind("127.0.0.1:0")?;
    let addr = busy.local_addr()?.to_string();
    let o = host_sim()
        .args(["run", "--live", &addr, "--out"])
        .arg(out_dir("live_busy"))
        .output()?;
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains(&format!("--live {addr}: cannot listen")),
        "{err}"
    );
    assert!(o.stdout.is_empty(), "the run went on: {:?}", o.stdout);
    Ok(())
}
