//! The hardware edge: bytes in, decoded requests to the autopilot, replies framed out.
//!
//! The serial port is an `embedded_io::Write` byte sink (a UART, an in-process pipe and a pty
//! are three implementations of the same thing); received bytes are handed in as they arrive,
//! in chunks of any size, so the same code serves an interrupt-driven UART and a host pipe.
//! A damaged frame is dropped and counted by the decoder; the counters reach the host in
//! telemetry.

use crate::autopilot::{Autopilot, AutopilotError, GainsProgress};
use crate::config::AutopilotConfig;
use crate::model::VehicleParams;
use embedded_io::Write;
use protocol::{
    encode_host_bound, ControllerTuning, HostBound, VehicleBound, VehicleDecoder,
    MAX_HOST_BOUND_FRAME,
};

/// Why a reply could not be sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkError<E> {
    /// The byte sink failed.
    Write(E),
    /// A reply did not fit the frame buffer (a protocol sizing bug; the reply is dropped).
    Encode(protocol::FrameError),
}

/// The autopilot behind its serial link.
#[derive(Debug)]
pub struct FirmwareLink {
    /// The autopilot.
    pub autopilot: Autopilot,
    decoder: VehicleDecoder,
    tx: [u8; MAX_HOST_BOUND_FRAME],
    steps: u32,
    /// Whether the board calls [`FirmwareLink::background`] (else `tick` runs the slices).
    background_used: bool,
}

impl FirmwareLink {
    /// Wraps an autopilot.
    pub fn new(autopilot: Autopilot) -> Self {
        Self {
            autopilot,
            decoder: VehicleDecoder::new(),
            tx: [0; MAX_HOST_BOUND_FRAME],
            steps: 0,
            background_used: false,
        }
    }

    /// Builds the autopilot ([`Autopilot::new`]) straight into a new link. A board that builds
    /// its link in a frame of its own (mps2-an386: `boot`) holds one autopilot-sized
    /// temporary there instead of the two that `new(Autopilot::new(..)?)` takes.
    pub fn build(
        params: VehicleParams,
        cfg: AutopilotConfig,
        tuning: ControllerTuning,
    ) -> Result<Self, AutopilotError> {
        Ok(Self {
            autopilot: Autopilot::new(params, cfg, tuning)?,
            decoder: VehicleDecoder::new(),
            tx: [0; MAX_HOST_BOUND_FRAME],
            steps: 0,
            background_used: false,
        })
    }

    /// Sensor frames handled (autopilot steps run) since construction, wrapping. A board
    /// compares it around [`FirmwareLink::on_bytes`] to attribute that call's work to a sensor
    /// step rather than to an upload or command (the mps2-an386 board's step cost figure).
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Receiver counters (frames accepted and dropped by cause).
    pub fn counters(&self) -> protocol::LinkCounters {
        self.decoder.counters()
    }

    /// Feeds received bytes; every decoded request is handled and its replies written to
    /// `out`. Returns the number of requests handled.
    pub fn on_bytes<W: Write>(
        &mut self,
        bytes: &[u8],
        out: &mut W,
    ) -> Result<usize, LinkError<W::Error>> {
        let mut handled = 0usize;
        // The decoded request stays in this slot and is handled in place (`feed_into` lends
        // it: the `VehicleBound` enum is over 500 bytes, and every move of it is a copy of them
        // all). The decoder takes the chunk up to each delimiter in one call.
        let mut slot = None;
        let mut rest = bytes;
        while !rest.is_empty() {
            let (consumed, frame) = self.decoder.feed_into(rest, &mut slot);
            rest = rest.get(consumed..).unwrap_or(&[]);
            if consumed == 0 {
                break; // not reached: a non-empty chunk always advances
            }
            if let Some(Ok(msg)) = frame {
                self.autopilot.set_link_counters(self.decoder.counters());
                if matches!(msg, VehicleBound::Sensor(_)) {
                    self.steps = self.steps.wrapping_add(1);
                }
                let replies = self.autopilot.handle(msg);
                for r in replies.iter() {
                    self.send(r, out)?;
                }
                handled = handled.saturating_add(1);
            }
        }
        Ok(handled)
    }

    /// Work between frames: one slice of a pending gain synthesis
    /// ([`Autopilot::synthesis_slice`]). A board calls it from its main loop while no byte is
    /// waiting, so an upload's synthesis never lands inside a step.
    pub fn background(&mut self) -> GainsProgress {
        self.background_used = true;
        self.autopilot.synthesis_slice()
    }

    /// Board-time watchdog (see [`Autopilot::board_tick`]); sends the failsafe command when it
    /// fires. Returns true if it fired. On a board that never calls
    /// [`FirmwareLink::background`], it also runs the synthesis slice, so an upload's gains
    /// still swap in (a frame then may wait for a slice per loop pass it spans).
    pub fn tick<W: Write>(
        &mut self,
        now_ms: u32,
        out: &mut W,
    ) -> Result<bool, LinkError<W::Error>> {
        if !self.background_used {
            let _ = self.autopilot.synthesis_slice();
        }
        match self.autopilot.board_tick(now_ms) {
            Some(cmd) => {
                self.send(&HostBound::Actuator(cmd), out)?;
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Frames and writes one message.
    pub fn send<W: Write>(
        &mut self,
        msg: &HostBound,
        out: &mut W,
    ) -> Result<(), LinkError<W::Error>> {
        let frame = encode_host_bound(msg, &mut self.tx).map_err(LinkError::Encode)?;
        out.write_all(frame).map_err(LinkError::Write)
    }
}
