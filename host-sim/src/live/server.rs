//! The WebSocket server of the live view: the server side of `foxglove.websocket.v1`
//! (server info, advertise, subscribe/unsubscribe, message data, time, status), one thread
//! per client over `tungstenite`'s blocking WebSocket.
//!
//! # Design
//! - **Threads.** An accept thread polls a non-blocking listener; each client gets a thread
//!   that owns its WebSocket and alternates between writing what was published (an `mpsc`
//!   queue per client) and reading the client's requests with a short read timeout
//!   ([`POLL`]). Publishing never blocks the run: it only queues.
//! - **Latched channels.** A message on a latched channel (`/tf_static`, `/scene`) is kept and
//!   sent to every later subscriber of that channel, so a viewer that connects mid-run still
//!   has the static transform and the path.
//! - **Shutdown.** Dropping the [`Server`] stops accepting, lets every client thread send what
//!   is queued and a close frame, and joins the threads (a stalled client is cut off by the
//!   write timeout, [`WRITE_TIMEOUT`]).

use std::collections::BTreeMap;
use std::io::ErrorKind;
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender, TryRecvError};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

use serde_json::{json, Value};
use tungstenite::handshake::server::{ErrorResponse, Request, Response};
use tungstenite::http::{HeaderValue, StatusCode};
use tungstenite::{Message, WebSocket};

/// The WebSocket subprotocol of the Foxglove WebSocket protocol, version 1.
pub const SUBPROTOCOL: &str = "foxglove.websocket.v1";
/// Opcode of a binary Message Data message.
pub const OP_MESSAGE_DATA: u8 = 0x01;
/// Opcode of a binary Time message.
pub const OP_TIME: u8 = 0x02;
/// How long a client thread waits for a request before it looks at its queue again.
pub const POLL: Duration = Duration::from_millis(10);
/// A client that takes longer than this to accept a write (or to finish its handshake) is
/// disconnected.
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(5);

/// One advertised channel.
#[derive(Debug, Clone)]
pub struct Channel {
    /// Channel id (unique per server).
    pub id: u32,
    /// Topic.
    pub topic: String,
    /// Schema name.
    pub schema_name: String,
    /// The JSON Schema, as text.
    pub schema: String,
    /// Whether the last message is kept for later subscribers.
    pub latched: bool,
}

/// What the run hands to every client.
enum Out {
    Data {
        channel: u32,
        ns: u64,
        payload: Arc<[u8]>,
    },
    Time(u64),
}

/// The last message of each latched channel: channel id -> (timestamp, payload).
type Latched = BTreeMap<u32, (u64, Arc<[u8]>)>;

struct Shared {
    name: String,
    channels: Vec<Channel>,
    clients: Mutex<Vec<Sender<Arc<Out>>>>,
    latched: Mutex<Latched>,
    threads: Mutex<Vec<JoinHandle<()>>>,
    stop: AtomicBool,
}

/// A running live-view server (see the module doc).
pub struct Server {
    addr: SocketAddr,
    shared: Arc<Shared>,
    accept: Option<JoinHandle<()>>,
}

impl Server {
    /// Listens on `addr` (port 0 picks a free port, see [`Server::local_addr`]) and serves
    /// `channels` under the server name `name`.
    pub fn bind(addr: SocketAddr, name: &str, channels: Vec<Channel>) -> std::io::Result<Self> {
        let listener = TcpListener::bind(addr)?;
        listener.set_nonblocking(true)?;
        let addr = listener.local_addr()?;
        let shared = Arc::new(Shared {
            name: name.to_string(),
            channels,
            clients: Mutex::new(Vec::new()),
            latched: Mutex::new(BTreeMap::new()),
            threads: Mutex::new(Vec::new()),
            stop: AtomicBool::new(false),
        });
        let for_thread = Arc::clone(&shared);
        let accept = std::thread::Builder::new()
            .name("live-accept".into())
            .spawn(move || accept_loop(&listener, &for_thread))?;
        Ok(Self {
            addr,
            shared,
            accept: Some(accept),
        })
    }

    /// The address the server listens on.
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// Number of clients connected now (handshake done).
    pub fn clients(&self) -> usize {
        lock(&self.shared.clients).len()
    }

    /// Sends `payload` on `channel` with timestamp `ns` to every subscriber (and keeps it for
    /// later ones if the channel is latched).
    pub fn publish(&self, channel: u32, ns: u64, payload: Vec<u8>) {
        let payload: Arc<[u8]> = payload.into();
        if self
            .shared
            .channels
            .iter()
            .any(|c| c.id == channel && c.latched)
        {
            lock(&self.shared.latched).insert(channel, (ns, Arc::clone(&payload)));
        }
        self.broadcast(Out::Data {
            channel,
            ns,
            payload,
        });
    }

    /// Sends a Time message (the server's clock, here the simulated time) to every client.
    pub fn time(&self, ns: u64) {
        self.broadcast(Out::Time(ns));
    }

    fn broadcast(&self, out: Out) {
        let out = Arc::new(out);
        // A client whose thread has ended (disconnected) is dropped from the list.
        lock(&self.shared.clients).retain(|tx| tx.send(Arc::clone(&out)).is_ok());
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::SeqCst);
        if let Some(a) = self.accept.take() {
            let _ = a.join();
        }
        let threads = std::mem::take(&mut *lock(&self.shared.threads));
        for t in threads {
            let _ = t.join();
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(PoisonError::into_inner)
}

fn accept_loop(listener: &TcpListener, shared: &Arc<Shared>) {
    while !shared.stop.load(Ordering::SeqCst) {
        match listener.accept() {
            Ok((stream, _)) => {
                let for_thread = Arc::clone(shared);
                let spawned = std::thread::Builder::new()
                    .name("live-client".into())
                    .spawn(move || {
                        // A client that fails (handshake, closed socket) only ends its thread.
                        let _ = serve(stream, &for_thread);
                    });
                if let Ok(t) = spawned {
                    lock(&shared.threads).push(t);
                }
            }
            // Nothing pending (or a transient failure such as too many open files).
            Err(_) => std::thread::sleep(POLL),
        }
    }
}

/// Accepts the client's offer of [`SUBPROTOCOL`], or refuses the connection.
#[allow(clippy::result_large_err)] // the handshake callback's type is tungstenite's
fn negotiate(request: &Request, mut response: Response) -> Result<Response, ErrorResponse> {
    let offered = request
        .headers()
        .get_all("Sec-WebSocket-Protocol")
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .any(|p| p.trim() == SUBPROTOCOL);
    if offered {
        response.headers_mut().insert(
            "Sec-WebSocket-Protocol",
            HeaderValue::from_static(SUBPROTOCOL),
        );
        Ok(response)
    } else {
        let mut refusal = ErrorResponse::new(Some(format!(
            "this server speaks the WebSocket subprotocol {SUBPROTOCOL} only"
        )));
        *refusal.status_mut() = StatusCode::BAD_REQUEST;
        Err(refusal)
    }
}

fn server_info(shared: &Shared) -> Value {
    json!({
        "op": "serverInfo",
        "name": shared.name,
        "capabilities": ["time"],
        "supportedEncodings": [],
        "metadata": {},
        "sessionId": format!("{}", std::process::id()),
    })
}

fn advertise(shared: &Shared) -> Value {
    let channels: Vec<Value> = shared
        .channels
        .iter()
        .map(|c| {
            json!({
                "id": c.id,
                "topic": c.topic,
                "encoding": "json",
                "schemaName": c.schema_name,
                "schema": c.schema,
                "schemaEncoding": "jsonschema",
            })
        })
        .collect();
    json!({ "op": "advertise", "channels": channels })
}

fn status(level: u8, message: &str) -> Message {
    Message::text(json!({ "op": "status", "level": level, "message": message }).to_string())
}

fn data_frame(subscription: u32, ns: u64, payload: &[u8]) -> Message {
    let mut bytes = Vec::with_capacity(13 + payload.len());
    bytes.push(OP_MESSAGE_DATA);
    bytes.extend_from_slice(&subscription.to_le_bytes());
    bytes.extend_from_slice(&ns.to_le_bytes());
    bytes.extend_from_slice(payload);
    Message::binary(bytes)
}

type Ws = WebSocket<TcpStream>;

fn serve(stream: TcpStream, shared: &Shared) -> Result<(), tungstenite::Error> {
    stream.set_nonblocking(false)?;
    stream.set_nodelay(true)?;
    stream.set_read_timeout(Some(WRITE_TIMEOUT))?;
    stream.set_write_timeout(Some(WRITE_TIMEOUT))?;
    let mut ws = tungstenite::accept_hdr(stream, negotiate).map_err(|e| match e {
        tungstenite::HandshakeError::Failure(e) => e,
        tungstenite::HandshakeError::Interrupted(_) => {
            tungstenite::Error::Io(ErrorKind::TimedOut.into())
        }
    })?;
    ws.get_ref().set_read_timeout(Some(POLL))?;
    ws.send(Message::text(server_info(shared).to_string()))?;
    ws.send(Message::text(advertise(shared).to_string()))?;
    let (tx, rx) = mpsc::channel();
    lock(&shared.clients).push(tx);
    // Subscription id -> channel id.
    let mut subscriptions = BTreeMap::new();
    loop {
        let stopping = shared.stop.load(Ordering::SeqCst);
        let open = drain(&mut ws, &rx, &subscriptions)?;
        ws.flush()?;
        if stopping || !open {
            ws.close(None)?;
            return ws.flush();
        }
        match ws.read() {
            Ok(Message::Text(text)) => request(&mut ws, shared, &mut subscriptions, &text)?,
            Ok(Message::Close(_)) => return Ok(()),
            Ok(_) => {}
            Err(tungstenite::Error::Io(e))
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                ) => {}
            Err(e) => return Err(e),
        }
    }
}

/// Writes everything queued for this client; false once the server side is gone.
fn drain(
    ws: &mut Ws,
    rx: &Receiver<Arc<Out>>,
    subscriptions: &BTreeMap<u32, u32>,
) -> Result<bool, tungstenite::Error> {
    loop {
        let out = match rx.try_recv() {
            Ok(out) => out,
            Err(TryRecvError::Empty) => return Ok(true),
            Err(TryRecvError::Disconnected) => return Ok(false),
        };
        match &*out {
            Out::Data {
                channel,
                ns,
                payload,
            } => {
                for (&sub, _) in subscriptions.iter().filter(|(_, &c)| c == *channel) {
                    ws.write(data_frame(sub, *ns, payload))?;
                }
            }
            Out::Time(ns) => {
                let mut bytes = vec![OP_TIME];
                bytes.extend_from_slice(&ns.to_le_bytes());
                ws.write(Message::binary(bytes))?;
            }
        }
    }
}

/// Handles one JSON request of the client: `subscribe` and `unsubscribe`; anything else is
/// answered with a warning status.
fn request(
    ws: &mut Ws,
    shared: &Shared,
    subscriptions: &mut BTreeMap<u32, u32>,
    text: &str,
) -> Result<(), tungstenite::Error> {
    let v: Value = serde_json::from_str(text).unwrap_or(Value::Null);
    match v["op"].as_str() {
        Some("subscribe") => {
            for s in v["subscriptions"].as_array().into_iter().flatten() {
                let (Some(id), Some(channel)) = (s["id"].as_u64(), s["channelId"].as_u64()) else {
                    ws.send(status(2, &format!("malformed subscription {s}")))?;
                    continue;
                };
                let (Ok(id), Ok(channel)) = (u32::try_from(id), u32::try_from(channel)) else {
                    ws.send(status(2, &format!("subscription {s}: ids are 32-bit")))?;
                    continue;
                };
                if !shared.channels.iter().any(|c| c.id == channel) {
                    ws.send(status(1, &format!("no channel {channel}")))?;
                    continue;
                }
                match subscriptions.entry(id) {
                    std::collections::btree_map::Entry::Occupied(_) => {
                        ws.send(status(1, &format!("subscription id {id} is in use")))?;
                    }
                    std::collections::btree_map::Entry::Vacant(slot) => {
                        slot.insert(channel);
                        let latched = lock(&shared.latched).get(&channel).cloned();
                        if let Some((ns, payload)) = latched {
                            ws.send(data_frame(id, ns, &payload))?;
                        }
                    }
                }
            }
            Ok(())
        }
        Some("unsubscribe") => {
            for id in v["subscriptionIds"].as_array().into_iter().flatten() {
                if let Some(id) = id.as_u64().and_then(|i| u32::try_from(i).ok()) {
                    subscriptions.remove(&id);
                }
            }
            Ok(())
        }
        other => ws.send(status(
            1,
            &format!("unsupported request {other:?}: this server only streams channels"),
        )),
    }
}
