//! Shared test material: the worked examples of SPEC.md, worst-case values, proptest
//! strategies and small helpers.
#![allow(dead_code)] // each test binary uses a different part

use heapless::Vec as HVec;
use proptest::prelude::*;
use protocol::*;

/// A message of either direction.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum Msg {
    V(VehicleBound),
    H(HostBound),
}

impl Msg {
    pub fn frame(&self) -> Vec<u8> {
        let mut buf = [0u8; 1024];
        match self {
            Msg::V(m) => encode_vehicle_bound(m, &mut buf).unwrap().to_vec(),
            Msg::H(m) => encode_host_bound(m, &mut buf).unwrap().to_vec(),
        }
    }

    pub fn payload(&self) -> Vec<u8> {
        let mut buf = [0u8; 1024];
        match self {
            Msg::V(m) => postcard::to_slice(m, &mut buf).unwrap().to_vec(),
            Msg::H(m) => postcard::to_slice(m, &mut buf).unwrap().to_vec(),
        }
    }

    /// The documented maximum frame length of this message's kind.
    pub fn max_frame(&self) -> usize {
        match self {
            Msg::V(VehicleBound::Sensor(_)) => MAX_SENSOR_FRAME,
            Msg::V(VehicleBound::Request(s)) => match s.request {
                Request::Mission(_) => MAX_MISSION_FRAME,
                Request::MissionPage(_) => MAX_MISSION_PAGE_FRAME,
                Request::Params(_) => MAX_PARAMS_FRAME,
                Request::Command(_) => MAX_COMMAND_FRAME,
                Request::Limits(_) => MAX_LIMITS_FRAME,
            },
            Msg::V(VehicleBound::Heartbeat(_)) => MAX_HEARTBEAT_FRAME,
            Msg::H(HostBound::Heartbeat(_)) => MAX_VEHICLE_HEARTBEAT_FRAME,
            Msg::H(HostBound::Actuator(_)) => MAX_ACTUATOR_FRAME,
            Msg::H(HostBound::Telemetry(_)) => MAX_TELEMETRY_FRAME,
            Msg::H(HostBound::Ack(_)) => MAX_ACK_FRAME,
            Msg::H(HostBound::Nack { .. }) => MAX_NACK_FRAME,
        }
    }

    /// The documented maximum frame length of this message's direction.
    pub fn max_direction_frame(&self) -> usize {
        match self {
            Msg::V(_) => MAX_VEHICLE_BOUND_FRAME,
            Msg::H(_) => MAX_HOST_BOUND_FRAME,
        }
    }
}

/// Payload bytes of a vehicle-bound message (bitwise comparison that also works for NaN).
pub fn vpayload(m: &VehicleBound) -> Vec<u8> {
    Msg::V(m.clone()).payload()
}

/// Payload bytes of a host-bound message.
pub fn hpayload(m: &HostBound) -> Vec<u8> {
    Msg::H(m.clone()).payload()
}

/// The key of SPEC.md's examples (section 9.6): bytes 0x00, 0x01, .., 0x1f, key id 1.
pub const EXAMPLE_KEY: [u8; auth::KEY_LEN] = {
    let mut k = [0u8; auth::KEY_LEN];
    let mut i = 0;
    while i < k.len() {
        k[i] = i as u8;
        i += 1;
    }
    k
};
/// The key id of the examples.
pub const EXAMPLE_KEY_ID: u8 = 1;
/// The vehicle session of the examples.
pub const EXAMPLE_SESSION: u32 = 0x8badf00d;

/// `request` signed with the example key, the example session and `counter`.
pub fn example_signed(request: Request, counter: u32) -> VehicleBound {
    let key = auth::LinkKey::new(EXAMPLE_KEY_ID, &EXAMPLE_KEY);
    let tag = key.tag(EXAMPLE_SESSION, counter, &request);
    VehicleBound::Request(SignedRequest {
        request,
        auth: Auth {
            key_id: EXAMPLE_KEY_ID,
            session: EXAMPLE_SESSION,
            counter,
            tag,
        },
    })
}

/// The vehicle's heartbeat of the examples.
pub fn example_vehicle_heartbeat() -> VehicleHeartbeat {
    VehicleHeartbeat {
        schema: HEARTBEAT,
        key_id: EXAMPLE_KEY_ID,
        session: EXAMPLE_SESSION,
    }
}

pub fn sensor_example() -> SensorFrame {
    SensorFrame {
        seq: 1234,
        time_ms: 123_400,
        position_ned_m: [120.5, -35.25, 12.0],
        attitude_rad: [0.01, -0.05, 1.2],
        velocity_body_mps: [1.8, 0.05, -0.02],
        water_velocity_body_mps: Some([1.75, -0.15, -0.02]),
        rates_body_radps: [0.001, -0.002, 0.01],
        valid: valid::ALL,
        altitude_m: Some(25.5),
    }
}

pub fn actuator_example() -> ActuatorCommand {
    ActuatorCommand {
        seq: 1234,
        rpm: 850.0,
        dive_rudder_rad: -0.05,
        steering_rudder_rad: 0.1,
        mode: Mode::Tracking,
        status: 0,
    }
}

/// The worked examples of SPEC.md section 6, by the name of their hex blocks.
pub fn examples() -> Vec<(&'static str, Msg)> {
    let wp = |n: f32, e: f32, d: f32, speed_mps: f32| Waypoint {
        position_ned_m: [n, e, d],
        speed_mps,
        vertical: VerticalReference::Depth,
    };
    let mission = MissionUpload {
        seq: 7,
        lookahead_horizontal_m: 30.0,
        lookahead_vertical_m: 10.0,
        acceptance_radius_m: 5.0,
        total_waypoints: 4,
        waypoints: HVec::from_slice(&[
            wp(0.0, 0.0, 2.0, 2.0),
            wp(200.0, 0.0, 10.0, 2.0),
            wp(200.0, 200.0, 20.0, 1.5),
        ])
        .unwrap(),
    };
    let page = MissionPage {
        seq: 11,
        first_index: 3,
        waypoints: HVec::from_slice(&[Waypoint {
            vertical: VerticalReference::Altitude(10.0),
            ..wp(0.0, 200.0, 20.0, 1.5)
        }])
        .unwrap(),
    };
    let limits = LimitsUpload {
        seq: 12,
        limits: OperationalLimits {
            max_depth_m: 500.0,
            min_altitude_m: 5.0,
            max_pitch_rad: 0.5,
            max_vertical_speed_mps: 1.0,
            area: OperatingArea::Box {
                north_m: [-100.0, 1000.0],
                east_m: [-500.0, 500.0],
            },
            action: FailsafeAction::Surface {
                rpm: 600.0,
                pitch_rad: 0.25,
            },
            drop_weight: false,
        },
    };
    let params = ParamUpload {
        seq: 8,
        tuning: ControllerTuning {
            surge_pitch_poles: [-0.5, -0.6, -0.7, -0.8],
            yaw_poles: [-0.5, -0.6],
            k_sigma_pitch: 0.5,
            k_sigma_yaw: 0.5,
            reference_bandwidth_radps: 0.3,
            speed_bandwidth_radps: 0.2,
            pitch_reference_limit_rad: 0.35,
            integral_los_gain: 0.0,
        },
    };
    let telemetry = Telemetry {
        seq: 1234,
        mode: Mode::Tracking,
        failsafe_reason: FailsafeReason::None,
        active_leg: 1,
        path_error_m: [50.0, -2.5, 1.0],
        los_rad: [0.0995, 0.0831],
        reference: [0.05, 0.08, 2.0],
        sliding: [0.01, -0.02],
        rejected_frames: 0,
        link: LinkCounters {
            frames_ok: 1234,
            ..LinkCounters::default()
        },
        vertical_mode: VerticalMode::Depth,
        auth: None,
    };
    vec![
        ("sensor", Msg::V(VehicleBound::Sensor(sensor_example()))),
        (
            "mission",
            Msg::V(example_signed(Request::Mission(mission), 1)),
        ),
        (
            "mission-page",
            Msg::V(example_signed(Request::MissionPage(page), 5)),
        ),
        ("params", Msg::V(example_signed(Request::Params(params), 2))),
        ("limits", Msg::V(example_signed(Request::Limits(limits), 6))),
        (
            "command-arm",
            Msg::V(example_signed(
                Request::Command(CommandRequest {
                    seq: 9,
                    command: Command::Arm,
                }),
                3,
            )),
        ),
        (
            "command-set-speed",
            Msg::V(example_signed(
                Request::Command(CommandRequest {
                    seq: 10,
                    command: Command::SetSpeed(1.5),
                }),
                4,
            )),
        ),
        (
            "heartbeat-vehicle-bound",
            Msg::V(VehicleBound::Heartbeat(HEARTBEAT)),
        ),
        ("actuator", Msg::H(HostBound::Actuator(actuator_example()))),
        ("telemetry", Msg::H(HostBound::Telemetry(telemetry))),
        ("ack", Msg::H(HostBound::Ack(7))),
        (
            "nack",
            Msg::H(HostBound::Nack {
                seq: 8,
                reason: NackReason::UnstablePoles,
            }),
        ),
        (
            "heartbeat-host-bound",
            Msg::H(HostBound::Heartbeat(example_vehicle_heartbeat())),
        ),
    ]
}

/// The worst case of every message kind: all varints at their maximum, the way-point list
/// full, the largest enum variants, every float equal to `f32::from_bits(bits)`.
pub fn worst_cases(bits: u32) -> Vec<Msg> {
    let f = f32::from_bits(bits);
    let m = u32::MAX;
    let counters = LinkCounters {
        frames_ok: m,
        crc_errors: m,
        cobs_errors: m,
        decode_errors: m,
        overflow_errors: m,
    };
    let mut waypoints = HVec::new();
    while waypoints
        .push(Waypoint {
            position_ned_m: [f; 3],
            speed_mps: f,
            vertical: VerticalReference::Altitude(f),
        })
        .is_ok()
    {}
    let heartbeat = Heartbeat {
        protocol_version: u16::MAX,
        schema_fingerprint: m,
    };
    let signed = |request| {
        VehicleBound::Request(SignedRequest {
            request,
            auth: Auth {
                key_id: u8::MAX,
                session: m,
                counter: m,
                tag: [0xff; auth::TAG_LEN],
            },
        })
    };
    vec![
        Msg::V(VehicleBound::Sensor(SensorFrame {
            seq: m,
            time_ms: m,
            position_ned_m: [f; 3],
            attitude_rad: [f; 3],
            velocity_body_mps: [f; 3],
            water_velocity_body_mps: Some([f; 3]),
            rates_body_radps: [f; 3],
            valid: u8::MAX,
            altitude_m: Some(f),
        })),
        Msg::V(signed(Request::Mission(MissionUpload {
            seq: m,
            lookahead_horizontal_m: f,
            lookahead_vertical_m: f,
            acceptance_radius_m: f,
            total_waypoints: m,
            waypoints: waypoints.clone(),
        }))),
        Msg::V(signed(Request::MissionPage(MissionPage {
            seq: m,
            first_index: m,
            waypoints,
        }))),
        Msg::V(signed(Request::Params(ParamUpload {
            seq: m,
            tuning: ControllerTuning {
                surge_pitch_poles: [f; 4],
                yaw_poles: [f; 2],
                k_sigma_pitch: f,
                k_sigma_yaw: f,
                reference_bandwidth_radps: f,
                speed_bandwidth_radps: f,
                pitch_reference_limit_rad: f,
                integral_los_gain: f,
            },
        }))),
        Msg::V(signed(Request::Command(CommandRequest {
            seq: m,
            command: Command::SetSpeed(f),
        }))),
        Msg::V(VehicleBound::Heartbeat(heartbeat)),
        Msg::V(signed(Request::Limits(LimitsUpload {
            seq: m,
            limits: OperationalLimits {
                max_depth_m: f,
                min_altitude_m: f,
                max_pitch_rad: f,
                max_vertical_speed_mps: f,
                area: OperatingArea::Box {
                    north_m: [f; 2],
                    east_m: [f; 2],
                },
                action: FailsafeAction::Surface {
                    rpm: f,
                    pitch_rad: f,
                },
                drop_weight: true,
            },
        }))),
        Msg::H(HostBound::Actuator(ActuatorCommand {
            seq: m,
            rpm: f,
            dive_rudder_rad: f,
            steering_rudder_rad: f,
            mode: Mode::Failsafe,
            status: u8::MAX,
        })),
        Msg::H(HostBound::Telemetry(Telemetry {
            seq: m,
            mode: Mode::Failsafe,
            failsafe_reason: FailsafeReason::PitchLimit,
            active_leg: m,
            path_error_m: [f; 3],
            los_rad: [f; 2],
            reference: [f; 3],
            sliding: [f; 2],
            rejected_frames: m,
            link: counters,
            vertical_mode: VerticalMode::Surfacing,
            auth: Some(AuthCounters {
                unknown_key: m,
                stale_session: m,
                bad_tag: m,
                replayed: m,
            }),
        })),
        Msg::H(HostBound::Ack(m)),
        Msg::H(HostBound::Nack {
            seq: m,
            reason: NackReason::SchemaMismatch,
        }),
        Msg::H(HostBound::Heartbeat(VehicleHeartbeat {
            schema: heartbeat,
            key_id: u8::MAX,
            session: m,
        })),
    ]
}

// ---- proptest strategies: every value the types can hold, NaN and infinities included ----

/// Any `f32` bit pattern.
pub fn any_f32() -> impl Strategy<Value = f32> {
    any::<u32>().prop_map(f32::from_bits)
}

/// A `u32` spread over every varint length (uniform `any::<u32>()` is almost always 5 bytes).
pub fn any_varint_u32() -> impl Strategy<Value = u32> {
    (0u32..=32, any::<u32>()).prop_map(|(bits, x)| x.checked_shr(32 - bits).unwrap_or(0))
}

fn f3() -> impl Strategy<Value = [f32; 3]> {
    [any_f32(), any_f32(), any_f32()]
}

fn f2() -> impl Strategy<Value = [f32; 2]> {
    [any_f32(), any_f32()]
}

pub fn any_sensor() -> impl Strategy<Value = SensorFrame> {
    (
        any_varint_u32(),
        any_varint_u32(),
        f3(),
        f3(),
        f3(),
        proptest::option::of(f3()),
        f3(),
        any::<u8>(),
        proptest::option::of(any_f32()),
    )
        .prop_map(
            |(seq, time_ms, p, a, v, vw, r, valid, altitude_m)| SensorFrame {
                seq,
                time_ms,
                position_ned_m: p,
                attitude_rad: a,
                velocity_body_mps: v,
                water_velocity_body_mps: vw,
                rates_body_radps: r,
                valid,
                altitude_m,
            },
        )
}

fn any_waypoints() -> impl Strategy<Value = HVec<Waypoint, MAX_PAGE_WAYPOINTS>> {
    let vertical = prop_oneof![
        Just(VerticalReference::Depth),
        any_f32().prop_map(VerticalReference::Altitude),
    ];
    let wp =
        (f3(), any_f32(), vertical).prop_map(|(position_ned_m, speed_mps, vertical)| Waypoint {
            position_ned_m,
            speed_mps,
            vertical,
        });
    proptest::collection::vec(wp, 0..=MAX_PAGE_WAYPOINTS)
        .prop_map(|wps| HVec::from_slice(&wps).unwrap())
}

pub fn any_mission() -> impl Strategy<Value = MissionUpload> {
    (
        any_varint_u32(),
        any_f32(),
        any_f32(),
        any_f32(),
        any_varint_u32(),
        any_waypoints(),
    )
        .prop_map(|(seq, h, v, r, total, waypoints)| MissionUpload {
            seq,
            lookahead_horizontal_m: h,
            lookahead_vertical_m: v,
            acceptance_radius_m: r,
            total_waypoints: total,
            waypoints,
        })
}

pub fn any_mission_page() -> impl Strategy<Value = MissionPage> {
    (any_varint_u32(), any_varint_u32(), any_waypoints()).prop_map(
        |(seq, first_index, waypoints)| MissionPage {
            seq,
            first_index,
            waypoints,
        },
    )
}

pub fn any_tuning() -> impl Strategy<Value = ControllerTuning> {
    proptest::array::uniform12(any_f32()).prop_map(|x| ControllerTuning {
        surge_pitch_poles: [x[0], x[1], x[2], x[3]],
        yaw_poles: [x[4], x[5]],
        k_sigma_pitch: x[6],
        k_sigma_yaw: x[7],
        reference_bandwidth_radps: x[8],
        speed_bandwidth_radps: x[9],
        pitch_reference_limit_rad: x[10],
        integral_los_gain: x[11],
    })
}

pub fn any_command() -> impl Strategy<Value = Command> {
    prop_oneof![
        Just(Command::Arm),
        Just(Command::Start),
        Just(Command::Abort),
        Just(Command::Shutdown),
        any_f32().prop_map(Command::SetSpeed),
    ]
}

pub fn any_heartbeat() -> impl Strategy<Value = Heartbeat> {
    (any::<u16>(), any::<u32>()).prop_map(|(protocol_version, schema_fingerprint)| Heartbeat {
        protocol_version,
        schema_fingerprint,
    })
}

pub fn any_request() -> impl Strategy<Value = Request> {
    prop_oneof![
        any_mission().prop_map(Request::Mission),
        (any_varint_u32(), any_tuning())
            .prop_map(|(seq, tuning)| Request::Params(ParamUpload { seq, tuning })),
        (any_varint_u32(), any_command())
            .prop_map(|(seq, command)| Request::Command(CommandRequest { seq, command })),
        any_mission_page().prop_map(Request::MissionPage),
        (any_varint_u32(), any_limits())
            .prop_map(|(seq, limits)| Request::Limits(LimitsUpload { seq, limits })),
    ]
}

pub fn any_auth() -> impl Strategy<Value = Auth> {
    (
        any::<u8>(),
        any_varint_u32(),
        any_varint_u32(),
        any::<[u8; auth::TAG_LEN]>(),
    )
        .prop_map(|(key_id, session, counter, tag)| Auth {
            key_id,
            session,
            counter,
            tag,
        })
}

pub fn any_vehicle_bound() -> impl Strategy<Value = VehicleBound> {
    prop_oneof![
        4 => any_sensor().prop_map(VehicleBound::Sensor),
        5 => (any_request(), any_auth())
            .prop_map(|(request, auth)| VehicleBound::Request(SignedRequest { request, auth })),
        1 => any_heartbeat().prop_map(VehicleBound::Heartbeat),
    ]
}

pub fn any_limits() -> impl Strategy<Value = OperationalLimits> {
    let area = prop_oneof![
        Just(OperatingArea::Unlimited),
        (f2(), f2()).prop_map(|(north_m, east_m)| OperatingArea::Box { north_m, east_m }),
    ];
    let action = prop_oneof![
        Just(FailsafeAction::Stop),
        (any_f32(), any_f32())
            .prop_map(|(rpm, pitch_rad)| FailsafeAction::Surface { rpm, pitch_rad }),
    ];
    (
        proptest::array::uniform4(any_f32()),
        area,
        action,
        any::<bool>(),
    )
        .prop_map(|(x, area, action, drop_weight)| OperationalLimits {
            max_depth_m: x[0],
            min_altitude_m: x[1],
            max_pitch_rad: x[2],
            max_vertical_speed_mps: x[3],
            area,
            action,
            drop_weight,
        })
}

pub fn any_vertical_mode() -> impl Strategy<Value = VerticalMode> {
    prop_oneof![
        Just(VerticalMode::Depth),
        Just(VerticalMode::Altitude),
        Just(VerticalMode::BottomLockLost),
        Just(VerticalMode::Surfacing),
    ]
}

pub fn any_mode() -> impl Strategy<Value = Mode> {
    prop_oneof![
        Just(Mode::Idle),
        Just(Mode::Armed),
        Just(Mode::Tracking),
        Just(Mode::Complete),
        Just(Mode::Failsafe),
    ]
}

pub fn any_failsafe_reason() -> impl Strategy<Value = FailsafeReason> {
    prop_oneof![
        Just(FailsafeReason::None),
        Just(FailsafeReason::StaleSensor),
        Just(FailsafeReason::InvalidSensor),
        Just(FailsafeReason::Abort),
        Just(FailsafeReason::DepthLimit),
        Just(FailsafeReason::PitchLimit),
        Just(FailsafeReason::AltitudeLimit),
        Just(FailsafeReason::VerticalSpeedLimit),
        Just(FailsafeReason::AreaLimit),
    ]
}

pub fn any_nack_reason() -> impl Strategy<Value = NackReason> {
    use NackReason::*;
    proptest::sample::select(vec![
        NonFinite,
        WaypointCount,
        ZeroLengthLeg,
        BadGeometry,
        BadSpeed,
        UnstablePoles,
        BadGain,
        SynthesisFailed,
        WrongMode,
        NoMission,
        SchemaMismatch,
        PageOutOfOrder,
        WindowFull,
        BadLimits,
        UnknownKey,
        StaleSession,
        BadTag,
        Replayed,
    ])
}

pub fn any_actuator() -> impl Strategy<Value = ActuatorCommand> {
    (any_varint_u32(), f3(), any_mode(), any::<u8>()).prop_map(|(seq, x, mode, status)| {
        ActuatorCommand {
            seq,
            rpm: x[0],
            dive_rudder_rad: x[1],
            steering_rudder_rad: x[2],
            mode,
            status,
        }
    })
}

pub fn any_telemetry() -> impl Strategy<Value = Telemetry> {
    let counters = proptest::array::uniform5(any_varint_u32()).prop_map(|c| LinkCounters {
        frames_ok: c[0],
        crc_errors: c[1],
        cobs_errors: c[2],
        decode_errors: c[3],
        overflow_errors: c[4],
    });
    (
        (
            any_varint_u32(),
            any_mode(),
            any_failsafe_reason(),
            any_varint_u32(),
        ),
        (f3(), f2(), f3(), f2()),
        (
            any_varint_u32(),
            counters,
            any_vertical_mode(),
            proptest::option::of(proptest::array::uniform4(any_varint_u32())),
        ),
    )
        .prop_map(
            |((seq, mode, failsafe_reason, active_leg), (p, l, r, s), (rejected, link, vm, a))| {
                Telemetry {
                    seq,
                    mode,
                    failsafe_reason,
                    active_leg,
                    path_error_m: p,
                    los_rad: l,
                    reference: r,
                    sliding: s,
                    rejected_frames: rejected,
                    link,
                    vertical_mode: vm,
                    auth: a.map(|a| AuthCounters {
                        unknown_key: a[0],
                        stale_session: a[1],
                        bad_tag: a[2],
                        replayed: a[3],
                    }),
                }
            },
        )
}

pub fn any_host_bound() -> impl Strategy<Value = HostBound> {
    prop_oneof![
        4 => any_actuator().prop_map(HostBound::Actuator),
        2 => any_telemetry().prop_map(HostBound::Telemetry),
        1 => any_varint_u32().prop_map(HostBound::Ack),
        1 => (any_varint_u32(), any_nack_reason())
            .prop_map(|(seq, reason)| HostBound::Nack { seq, reason }),
        1 => (any_heartbeat(), any::<u8>(), any_varint_u32()).prop_map(|(schema, key_id, session)| {
            HostBound::Heartbeat(VehicleHeartbeat { schema, key_id, session })
        }),
    ]
}

pub fn any_msg() -> impl Strategy<Value = Msg> {
    prop_oneof![
        any_vehicle_bound().prop_map(Msg::V),
        any_host_bound().prop_map(Msg::H),
    ]
}
