//! The board's output path on the case study: after every delivered chunk and board tick the
//! firmware's last command drives `firmware::pwm::ServoOutputs` over three `SetDutyCycle`
//! doubles, as the stm32f405 board's loop does, with a 2 s link outage at 60 s. Checked
//! against an independent inverse of the calibration, the modes, and the outage's failsafe.

use std::cell::RefCell;
use std::convert::Infallible;
use std::rc::Rc;
use std::time::Duration;

use embedded_hal::pwm::{ErrorType, SetDutyCycle};
use firmware::pwm::{PwmCalibration, ServoOutputs};
use host_sim::link::{InProcessLink, Link, LinkError};
use host_sim::runner::{in_process_link, run, RunOptions};
use host_sim::scenario::Scenario;
use protocol::{ActuatorCommand, Mode};

/// A timer channel counting at 1 MHz with a 20 000-count period: the duty is the pulse in µs.
struct Channel(Rc<RefCell<u16>>);

impl ErrorType for Channel {
    type Error = Infallible;
}

impl SetDutyCycle for Channel {
    fn max_duty_cycle(&self) -> u16 {
        20_000
    }
    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Infallible> {
        *self.0.borrow_mut() = duty;
        Ok(())
    }
}

/// (board time ms, the command driving the outputs, duties [dive, steering, thruster]).
type Record = (u32, ActuatorCommand, [u16; 3]);

struct OutputsLink {
    inner: InProcessLink,
    outputs: ServoOutputs<Channel, Channel, Channel>,
    duties: [Rc<RefCell<u16>>; 3],
    now_ms: u32,
    log: Rc<RefCell<Vec<Record>>>,
}

impl OutputsLink {
    fn new(s: &Scenario) -> (Self, Rc<RefCell<Vec<Record>>>) {
        let inner = in_process_link(s).unwrap();
        let cal = PwmCalibration::standard(&inner.firmware().autopilot.params().actuation);
        let duties = [(); 3].map(|()| Rc::new(RefCell::new(0u16)));
        let (outputs, written) = ServoOutputs::new(
            Channel(duties[0].clone()),
            Channel(duties[1].clone()),
            Channel(duties[2].clone()),
            cal,
        )
        .unwrap();
        written.unwrap();
        let log = Rc::new(RefCell::new(Vec::new()));
        let link = Self {
            inner,
            outputs,
            duties,
            now_ms: 0,
            log: log.clone(),
        };
        (link, log)
    }

    /// The board loop's output step, then a record of it.
    fn drive(&mut self) {
        let cmd = *self.inner.firmware().autopilot.last_command();
        self.outputs.apply(&cmd).unwrap();
        let d = [0, 1, 2].map(|i| *self.duties[i].borrow());
        self.log.borrow_mut().push((self.now_ms, cmd, d));
    }
}

impl Link for OutputsLink {
    fn send(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        self.inner.send(bytes)?;
        self.drive();
        Ok(())
    }
    fn recv(&mut self, out: &mut Vec<u8>, timeout: Duration) -> Result<usize, LinkError> {
        self.inner.recv(out, timeout)
    }
    fn board_time(&mut self, now_ms: u32) -> Result<(), LinkError> {
        self.now_ms = now_ms;
        self.inner.board_time(now_ms)?;
        self.drive();
        Ok(())
    }
    fn vehicle_key(&self) -> Option<host_sim::keys::KeyMaterial> {
        self.inner.vehicle_key()
    }
}

/// The command a pulse stands for, in f64: the inverse of the 1000-1500-2000 µs calibration.
fn command_of(pulse_us: u16, full_scale: f64) -> f64 {
    (f64::from(pulse_us) - 1500.0) / 500.0 * full_scale
}

#[test]
fn case_study_outputs_follow_commands_and_go_neutral_in_failsafe() {
    let mut s = Scenario::case_study().unwrap();
    s.faults.outages_s = vec![[60.0, 62.0]];
    let (link, log) = OutputsLink::new(&s);
    let (nominal, _) = host_sim::runner::vehicles(&s).unwrap();
    let rudder_max = f64::from(nominal.actuation.rudder_max_rad);
    let rpm_max = f64::from(nominal.actuation.rpm_max);
    run(
        &s,
        link,
        &RunOptions {
            capture: false,
            timeout: Duration::ZERO,
            key: None,
        },
        &mut |_| {},
    )
    .unwrap();
    let log = log.borrow();
    assert!(log.len() > 2000, "{} records", log.len());

    // Half a microsecond of rounding, in command units, plus f32 slack.
    let tol_rad = 0.5 / 500.0 * rudder_max + 1e-6;
    let tol_rpm = 0.5 / 500.0 * rpm_max + 1e-4;
    let (mut dive_at_end, mut steer_moved, mut ahead) = (0usize, false, 0usize);
    let mut tracking = 0usize;
    for (t, cmd, [d, st, th]) in log.iter() {
        if cmd.mode != Mode::Tracking {
            assert_eq!([*d, *st, *th], [1500; 3], "{:?} at {t} ms", cmd.mode);
            continue;
        }
        tracking += 1;
        let dive = f64::from(cmd.dive_rudder_rad).clamp(-rudder_max, rudder_max);
        let steer = f64::from(cmd.steering_rudder_rad).clamp(-rudder_max, rudder_max);
        let rpm = f64::from(cmd.rpm).clamp(-rpm_max, rpm_max);
        assert!(
            (command_of(*d, rudder_max) - dive).abs() <= tol_rad,
            "{t} ms"
        );
        assert!(
            (command_of(*st, rudder_max) - steer).abs() <= tol_rad,
            "{t} ms"
        );
        assert!((command_of(*th, rpm_max) - rpm).abs() <= tol_rpm, "{t} ms");
        dive_at_end += usize::from(*d == 1000 || *d == 2000);
        steer_moved |= st.abs_diff(1500) > 50;
        ahead += usize::from(*th > 1500);
    }
    // The case study saturates the dive rudder for much of the climb (docs/deviations.md), turns,
    // and runs the propeller ahead (no reversal while tracking).
    assert!(
        dive_at_end > 100,
        "dive rudder at a pulse end {dive_at_end} times"
    );
    assert!(steer_moved);
    assert!(ahead * 10 > tracking * 9, "{ahead} of {tracking} ahead");

    // The outage: failsafe within 500 ms of 60 s of board time, outputs neutral from then
    // until tracking resumes.
    let fs = log
        .iter()
        .position(|(_, c, _)| c.mode == Mode::Failsafe)
        .expect("failsafe entered");
    let (t_fs, _, duties) = log[fs];
    assert!((60_000..=60_500).contains(&t_fs), "failsafe at {t_fs} ms");
    assert_eq!(duties, [1500; 3]);
    let back = log[fs..]
        .iter()
        .position(|(_, c, _)| c.mode == Mode::Tracking)
        .expect("tracking again")
        + fs;
    assert!(log[fs..back].iter().all(|(_, _, d)| *d == [1500; 3]));
    assert!(
        log[fs - 1].2 != [1500; 3],
        "outputs were live before the outage"
    );
}
