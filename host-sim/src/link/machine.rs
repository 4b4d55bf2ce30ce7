//! The QEMU machines [`crate::link::pty::PtyLink`] runs a board image on, and how each says it
//! is ready.
//!
//! # Design
//! - **mps2-an386** (Arm MPS2+ AN386, `cargo board`): UART0 on `-serial`, semihosting on; the
//!   image prints [`crate::link::pty::READY_LINE`] on the semihosting console once it listens
//!   and exits through semihosting after a Shutdown command.
//! - **b-l475e-iot01a** (ST B-L475E-IOT01A, STM32L475VG, QEMU 9.1 or later, `cargo
//!   board-l475`): USART1 on the first `-serial` (the kit's ST-LINK virtual COM port).
//!   The image is the one a real kit runs: no semihosting, so no console, no ready line and no
//!   exit. Readiness is the first answered heartbeat ([`probe_heartbeat`]): the link sends a
//!   heartbeat every [`PROBE_INTERVAL`] until one is answered, then waits for the answers to
//!   probes that were already queued (the board's receive ring holds two frames) to stop for
//!   [`PROBE_QUIET`], so the run's own handshake starts on a quiet link. Dropping the link
//!   kills QEMU at once: the board keeps running after Shutdown, as on a bench.

use crate::link::stream::StreamRx;
use protocol::{encode_vehicle_bound, HostBound, HostDecoder, VehicleBound};
use std::io::Write;
use std::time::{Duration, Instant};

/// Time between heartbeat probes while the board boots.
pub const PROBE_INTERVAL: Duration = Duration::from_millis(50);
/// Silence after the first answered probe that ends the start-up (module docs).
pub const PROBE_QUIET: Duration = Duration::from_millis(300);

/// A QEMU machine with a board image for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Machine {
    /// `-M mps2-an386`: the mps2-an386 image.
    #[default]
    Mps2An386,
    /// `-M b-l475e-iot01a`: the stm32l475 image.
    BL475eIot01a,
}

impl Machine {
    /// Every machine, in `--machine` order.
    pub const ALL: [Machine; 2] = [Machine::Mps2An386, Machine::BL475eIot01a];

    /// QEMU's machine name (`-M`), also the `--machine` spelling.
    pub fn name(self) -> &'static str {
        match self {
            Machine::Mps2An386 => "mps2-an386",
            Machine::BL475eIot01a => "b-l475e-iot01a",
        }
    }

    /// The serial port of the board that QEMU puts on the pty.
    pub fn port(self) -> &'static str {
        match self {
            Machine::Mps2An386 => "UART0",
            Machine::BL475eIot01a => "USART1",
        }
    }

    /// The board image built by [`Self::build_command`], relative to the repository root.
    pub fn default_firmware(self) -> &'static str {
        match self {
            Machine::Mps2An386 => {
                "firmware/boards/mps2-an386/target/thumbv7em-none-eabihf/release/mps2-an386"
            }
            Machine::BL475eIot01a => {
                "firmware/boards/stm32/target/thumbv7em-none-eabihf/release/stm32l475"
            }
        }
    }

    /// The cargo alias that builds the machine's image.
    pub fn build_command(self) -> &'static str {
        match self {
            Machine::Mps2An386 => "cargo board",
            Machine::BL475eIot01a => "cargo board-l475",
        }
    }

    /// True if the image prints a ready line on the semihosting console and exits through
    /// semihosting (module docs); false if readiness is probed with heartbeats.
    pub fn semihosting(self) -> bool {
        matches!(self, Machine::Mps2An386)
    }

    /// QEMU's arguments before `-serial pty -kernel ELF`.
    pub fn qemu_args(self) -> Vec<&'static str> {
        let mut args = vec!["-M", self.name(), "-display", "none", "-monitor", "none"];
        if self.semihosting() {
            args.extend(["-semihosting-config", "enable=on,target=native"]);
        }
        args
    }
}

impl std::str::FromStr for Machine {
    type Err = String;

    /// Parses a `--machine` value; the error names the value and the machines accepted.
    fn from_str(s: &str) -> Result<Self, String> {
        Machine::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                let names: Vec<_> = Machine::ALL.iter().map(|m| m.name()).collect();
                format!("`{s}`: expected one of {}", names.join(", "))
            })
    }
}

/// Sends heartbeats on `port` every [`PROBE_INTERVAL`] until the board answers one, then
/// drains until [`PROBE_QUIET`] passes without a byte (module docs). Returns when the first
/// answer was decoded; `Err` names what failed (the caller adds QEMU's status and console).
pub fn probe_heartbeat(
    port: &mut impl Write,
    rx: &mut StreamRx,
    deadline: Instant,
    alive: &mut dyn FnMut() -> Option<String>,
) -> Result<Instant, String> {
    let mut buf = [0u8; protocol::MAX_VEHICLE_BOUND_FRAME];
    let frame = encode_vehicle_bound(&VehicleBound::Heartbeat(protocol::HEARTBEAT), &mut buf)
        .map_err(|e| format!("cannot frame the heartbeat probe: {e:?}"))?
        .to_vec();
    let mut decoder = HostDecoder::new();
    let mut bytes = Vec::new();
    let answered = loop {
        let now = Instant::now();
        if now >= deadline {
            return Err("no heartbeat answered".into());
        }
        port.write_all(&frame)
            .map_err(|e| format!("pty write failed: {e}"))?;
        let wait = PROBE_INTERVAL.min(deadline - now);
        let until = Instant::now() + wait;
        let mut got = false;
        while !got && Instant::now() < until {
            bytes.clear();
            let left = until.saturating_duration_since(Instant::now());
            rx.recv(&mut bytes, left, alive)?;
            got = decoder
                .feed(&bytes)
                .flatten()
                .any(|m| matches!(m, HostBound::Heartbeat(_)));
        }
        if got {
            break Instant::now();
        }
    };
    loop {
        bytes.clear();
        if rx.recv(&mut bytes, PROBE_QUIET, alive)? == 0 {
            return Ok(answered);
        }
        if Instant::now() >= deadline {
            return Err("the board kept answering after its first heartbeat".into());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_machine_parses_from_its_name_and_nothing_else_does() {
        for m in Machine::ALL {
            assert_eq!(m.name().parse::<Machine>(), Ok(m));
        }
        let e = "netduinoplus2".parse::<Machine>().unwrap_err();
        assert!(e.contains("netduinoplus2") && e.contains("mps2-an386, b-l475e-iot01a"));
    }

    #[test]
    fn only_the_mps2_image_gets_semihosting() {
        assert!(Machine::Mps2An386
            .qemu_args()
            .contains(&"-semihosting-config"));
        assert!(!Machine::BL475eIot01a
            .qemu_args()
            .contains(&"-semihosting-config"));
        assert_eq!(Machine::BL475eIot01a.qemu_args()[1], "b-l475e-iot01a");
    }
}
