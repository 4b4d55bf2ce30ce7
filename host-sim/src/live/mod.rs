//! The live view (`host-sim run --live [ADDR]`): the channels of `run.mcap`, served over the
//! Foxglove WebSocket protocol (`foxglove.websocket.v1`) while the run goes, and the pacing
//! of a run to wall-clock time (`--pace`).
//!
//! # What a client gets
//! The same topics, schema names, JSON Schemas and JSON messages as `run.mcap`
//! ([`crate::report::mcap`]), message timestamps and Time messages in simulated time
//! (nanoseconds since the start of the run). `/tf_static` and `/scene` are latched: a client
//! that subscribes mid-run still gets them. `/scene` carries the planned path and the
//! vehicle at the start, then, once per simulated second, the track so far (a point every
//! [`TRACK_POINT_S`] s).
//!
//! # Pacing
//! [`Pacer`] holds step k back until `t_k / pace` seconds of wall time have passed since
//! the first step, so `--pace 1.0` runs in real time (a HIL run as the vehicle would fly it)
//! and `--pace 10` ten times faster. A step that is already late (a slow link) is not held.
//! It works with every link; the lock-step exchange itself is unchanged.

pub mod server;

use std::net::SocketAddr;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};

use crate::report::mcap::{self, time_ns};
use crate::report::{RunContext, Sample};
use crate::runner::StepObserver;
pub use server::{Channel, Server, SUBPROTOCOL};

/// Where `--live` listens when no address is given.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";
/// The pace `--live` runs at when `--pace` is not given: real time.
pub const DEFAULT_PACE: f64 = 1.0;
/// Largest `--pace`.
pub const MAX_PACE: f64 = 10_000.0;
/// Simulated time between two points of the live track, s.
pub const TRACK_POINT_S: f64 = 0.5;
/// Simulated time between two live `/scene` updates, s.
pub const SCENE_UPDATE_S: f64 = 1.0;

/// Checks `--pace X`: finite, in (0, [`MAX_PACE`]].
pub fn check_pace(pace: f64) -> Result<()> {
    anyhow::ensure!(
        pace.is_finite() && pace > 0.0 && pace <= MAX_PACE,
        "--pace {pace} is out of range (0, {MAX_PACE}] (1 = real time)"
    );
    Ok(())
}

/// Paces a run to wall-clock time (module doc, "Pacing").
#[derive(Debug, Clone)]
pub struct Pacer {
    pace: f64,
    first: Option<Instant>,
}

impl Pacer {
    /// A pacer at `pace` times real time (checked by [`check_pace`]).
    pub fn new(pace: f64) -> Result<Self> {
        check_pace(pace)?;
        Ok(Self { pace, first: None })
    }
}

impl StepObserver for Pacer {
    fn step(&mut self, sample: &Sample) -> Result<()> {
        let first = *self.first.get_or_insert_with(Instant::now);
        let due = Duration::from_secs_f64(sample.t_s.max(0.0) / self.pace);
        if let Some(wait) = due.checked_sub(first.elapsed()) {
            std::thread::sleep(wait);
        }
        Ok(())
    }
}

/// Publishes every step of a run to the live-view server (module doc).
pub struct LiveView {
    server: Server,
    tf_static_id: u32,
    scene_id: u32,
    waypoints_ned_m: Vec<[f64; 3]>,
    track: Vec<Sample>,
    next_scene_s: f64,
}

/// Channel ids: the position in [`mcap::channels`], from 1.
fn channel_id(index: usize) -> u32 {
    u32::try_from(index + 1).unwrap_or(u32::MAX)
}

impl LiveView {
    /// Starts the server on `addr` for the scenario `name` (fails, naming the address, if it
    /// cannot listen there).
    pub fn bind(addr: SocketAddr, name: &str) -> Result<Self> {
        let channels = mcap::channels()
            .into_iter()
            .enumerate()
            .map(|(i, c)| Channel {
                id: channel_id(i),
                topic: c.topic.to_string(),
                schema_name: c.schema_name.to_string(),
                schema: c.schema.to_string(),
                latched: mcap::ONCE_TOPICS.contains(&c.topic),
            })
            .collect::<Vec<_>>();
        let id_of = |topic: &str| {
            channels
                .iter()
                .find(|c| c.topic == topic)
                .map(|c| c.id)
                .with_context(|| format!("no channel {topic}"))
        };
        let (tf_static_id, scene_id) = (id_of("/tf_static")?, id_of("/scene")?);
        let server = Server::bind(addr, &format!("host-sim: {name}"), channels)
            .with_context(|| format!("--live {addr}: cannot listen there"))?;
        Ok(Self {
            server,
            tf_static_id,
            scene_id,
            waypoints_ned_m: Vec::new(),
            track: Vec::new(),
            next_scene_s: SCENE_UPDATE_S,
        })
    }

    /// The address the server listens on (the port is known once bound, e.g. for port 0).
    pub fn local_addr(&self) -> SocketAddr {
        self.server.local_addr()
    }

    /// Number of connected clients.
    pub fn clients(&self) -> usize {
        self.server.clients()
    }

    fn publish_scene(&self) -> Result<()> {
        let scene = mcap::scene(&self.track, &self.waypoints_ned_m);
        let ns = self.track.last().map_or(0, |s| time_ns(s.t_s));
        self.server
            .publish(self.scene_id, ns, serde_json::to_vec(&scene)?);
        Ok(())
    }
}

impl StepObserver for LiveView {
    fn start(&mut self, context: &RunContext) -> Result<()> {
        self.waypoints_ned_m = context.path.planned_path_ned_m.clone();
        self.server.time(0);
        let tf = serde_json::to_vec(&mcap::static_transform())?;
        self.server.publish(self.tf_static_id, 0, tf);
        self.publish_scene()
    }

    fn step(&mut self, sample: &Sample) -> Result<()> {
        let ns = time_ns(sample.t_s);
        self.server.time(ns);
        let first = mcap::ONCE_TOPICS.len();
        for (i, data) in mcap::step_messages(sample)?.into_iter().enumerate() {
            self.server.publish(channel_id(first + i), ns, data);
        }
        let last_point = self.track.last().map_or(f64::NEG_INFINITY, |s| s.t_s);
        if sample.t_s >= last_point + TRACK_POINT_S {
            self.track.push(*sample);
        }
        if sample.t_s >= self.next_scene_s {
            self.next_scene_s += SCENE_UPDATE_S;
            self.publish_scene()?;
        }
        Ok(())
    }
}
