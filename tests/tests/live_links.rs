//! The live view over the serial link: the case study flown by a board on the far end of a
//! pty pair (`integration_tests::pty_board`), observed by `host_sim::live::LiveView`, with a
//! WebSocket client subscribed (per `foxglove.websocket.v1`) before the first step. Every
//! step's pose and link counters reach the client, equal to the run's own samples.
#![cfg(target_os = "linux")]

use std::collections::BTreeMap;
use std::net::TcpStream;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use host_sim::live::{LiveView, SUBPROTOCOL};
use host_sim::runner::{run_observed, RunOptions};
use host_sim::scenario::Scenario;
use integration_tests::pty_board::board_and_link;
use serde_json::{json, Value};
use tungstenite::client::IntoClientRequest;
use tungstenite::Message;

type Received = Vec<(String, u64, Value)>;

/// Connects, subscribes to `topics`, reports that it has, and collects data messages until
/// the server closes.
fn client(addr: String, topics: &'static [&'static str], ready: mpsc::Sender<()>) -> Received {
    let stream = TcpStream::connect(&addr).expect("connect");
    stream
        .set_read_timeout(Some(Duration::from_secs(60)))
        .expect("timeout");
    let mut request = format!("ws://{addr}/")
        .into_client_request()
        .expect("request");
    request.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        SUBPROTOCOL.parse().expect("header"),
    );
    let (mut ws, _) = tungstenite::client(request, stream).expect("handshake");
    let mut ids = BTreeMap::new();
    let mut got = Vec::new();
    loop {
        let msg = match ws.read() {
            Ok(m) => m,
            Err(tungstenite::Error::Io(e)) if e.kind() == std::io::ErrorKind::Interrupted => {
                continue
            }
            Err(_) => return got,
        };
        match msg {
            Message::Text(t) => {
                let v: Value = serde_json::from_str(&t).expect("json");
                if v["op"] != "advertise" {
                    continue;
                }
                let channels = v["channels"].as_array().expect("channels");
                let subs: Vec<Value> = topics
                    .iter()
                    .enumerate()
                    .map(|(i, t)| {
                        let c = channels.iter().find(|c| c["topic"] == *t).expect("topic");
                        ids.insert(i as u32, t.to_string());
                        json!({ "id": i, "channelId": c["id"] })
                    })
                    .collect();
                let subscribe = json!({ "op": "subscribe", "subscriptions": subs });
                ws.send(Message::text(subscribe.to_string()))
                    .expect("subscribe");
                let _ = ready.send(());
            }
            Message::Binary(b) if b.first() == Some(&1) => {
                let sub = u32::from_le_bytes(b[1..5].try_into().expect("4 bytes"));
                let ns = u64::from_le_bytes(b[5..13].try_into().expect("8 bytes"));
                let payload = serde_json::from_slice(&b[13..]).expect("json payload");
                got.push((ids[&sub].clone(), ns, payload));
            }
            _ => {}
        }
    }
}

#[test]
fn a_serial_link_run_streams_every_step_live() {
    let s = Scenario::case_study().unwrap();
    let mut view = LiveView::bind("127.0.0.1:0".parse().unwrap(), &s.name).unwrap();
    let addr = view.local_addr().to_string();
    let (ready_tx, ready) = mpsc::channel();
    let topics: &'static [&'static str] = &["/tf", "/link"];
    let reader = std::thread::spawn(move || client(addr, topics, ready_tx));
    ready
        .recv_timeout(Duration::from_secs(30))
        .expect("client subscribed");
    // The server reads the request within its poll period (10 ms).
    let t0 = Instant::now();
    while view.clients() == 0 && t0.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(200));

    let (board, link) = board_and_link(&s);
    let opts = RunOptions {
        timeout: Duration::from_secs(5),
        key: None,
        ..RunOptions::default()
    };
    let out = run_observed(&s, link, &opts, &mut |_| {}, &mut view).expect("serial run");
    drop(view);
    board.finish();
    let got = reader.join().expect("client thread");

    let poses: Vec<&(String, u64, Value)> = got.iter().filter(|m| m.0 == "/tf").collect();
    let links: Vec<&(String, u64, Value)> = got.iter().filter(|m| m.0 == "/link").collect();
    assert_eq!(poses.len(), out.samples.len(), "every step's pose");
    assert_eq!(links.len(), out.samples.len(), "every step's link counters");
    for ((pose, link), sample) in poses.iter().zip(&links).zip(&out.samples) {
        assert_eq!(pose.1, (sample.t_s * 1e9).round() as u64);
        let p = &pose.2["translation"];
        assert_eq!(
            [p["x"].as_f64(), p["y"].as_f64(), p["z"].as_f64()],
            [
                Some(sample.north_m),
                Some(sample.east_m),
                Some(sample.down_m)
            ]
        );
        let l = &link.2;
        assert_eq!(l["bytes_up"].as_u64(), Some(sample.link.bytes_up));
        assert_eq!(l["bytes_down"].as_u64(), Some(sample.link.bytes_down));
        assert_eq!(
            l["host"]["frames_ok"].as_u64(),
            Some(u64::from(sample.link.host.frames_ok))
        );
    }
}
