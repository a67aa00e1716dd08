//! The wire types: fixed `#[repr(C)]` layouts with explicit type names, so that a C++ or
//! Python client can match them (docs/ipc.md gives every field, size and offset).

use iceoryx2::prelude::*;

/// Bumped on any incompatible change of these types or their meaning.
pub const PROTOCOL_VERSION: u32 = 4;
/// Largest inline scenario (bytes of UTF-8 YAML).
pub const MAX_SCENARIO_BYTES: usize = 16 * 1024;
/// Joint vectors hold this many entries; entries past the robot's joint count are 0.
pub const MAX_JOINTS: usize = 8;
/// Largest plan the service returns (samples); larger plans get `Status::TooLarge`.
pub const MAX_SAMPLES: usize = 64 * 1024;
/// Length of the error message in the response header.
pub const MESSAGE_BYTES: usize = 256;

/// Which request fields override the scenario (bit flags of `PlanRequest::overrides`).
pub mod overrides {
    /// `mode` overrides the scenario's mode.
    pub const MODE: u32 = 1 << 0;
    /// `tool_speed_m_s` overrides the scenario's tool speed limit.
    pub const TOOL_SPEED: u32 = 1 << 1;
    /// `critical_percent` overrides the scenario's λ_DC.
    pub const CRITICAL_PERCENT: u32 = 1 << 2;
    /// `stop_distance_m` overrides the scenario's emergency-stop distance.
    pub const STOP_DISTANCE: u32 = 1 << 3;
    /// `segment_m` overrides the scenario's segment length.
    pub const SEGMENT: u32 = 1 << 4;
    /// `rate_hz` asks for the plan resampled at that rate.
    pub const RATE: u32 = 1 << 5;
    /// Every bit defined.
    pub const ALL: u32 = (1 << 6) - 1;
}

/// A plan request.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
#[type_name("zmpath_PlanRequest_v3")]
pub struct PlanRequest {
    /// [`PROTOCOL_VERSION`] of the client.
    pub protocol_version: u32,
    /// Bits of [`overrides`].
    pub overrides: u32,
    /// Chosen by the client; echoed in the response.
    pub request_id: u64,
    /// 0 = optimal, 1 = appendix-a (with `overrides::MODE`).
    pub mode: u32,
    /// Bytes of `scenario_yaml` in use.
    pub scenario_len: u32,
    /// Tool speed limit (m/s), with `overrides::TOOL_SPEED`.
    pub tool_speed_m_s: f64,
    /// λ_DC (%), with `overrides::CRITICAL_PERCENT`.
    pub critical_percent: f64,
    /// Emergency-stop distance (m), with `overrides::STOP_DISTANCE`.
    pub stop_distance_m: f64,
    /// Largest Δs between samples (m), with `overrides::SEGMENT`.
    pub segment_m: f64,
    /// Resample uniformly in time at this rate (Hz) (with `overrides::RATE`).
    pub rate_hz: f64,
    /// The scenario YAML; its relative `robot:` path is resolved against the server's root.
    pub scenario_yaml: [u8; MAX_SCENARIO_BYTES],
}

impl PlanRequest {
    /// A request for `yaml` with no overrides; fails if the text is too long.
    pub fn new(request_id: u64, yaml: &str) -> Result<Self, String> {
        let bytes = yaml.as_bytes();
        if bytes.len() > MAX_SCENARIO_BYTES {
            return Err(format!(
                "scenario is {} bytes, the service takes at most {MAX_SCENARIO_BYTES}",
                bytes.len()
            ));
        }
        let mut scenario_yaml = [0u8; MAX_SCENARIO_BYTES];
        scenario_yaml[..bytes.len()].copy_from_slice(bytes);
        Ok(PlanRequest {
            protocol_version: PROTOCOL_VERSION,
            overrides: 0,
            request_id,
            mode: 0,
            scenario_len: bytes.len() as u32,
            tool_speed_m_s: 0.0,
            critical_percent: 0.0,
            stop_distance_m: 0.0,
            segment_m: 0.0,
            rate_hz: 0.0,
            scenario_yaml,
        })
    }

    /// The request that `bytes`, laid out as in shared memory, amount to: what the server
    /// sees when a peer wrote them (every bit pattern is a valid `PlanRequest`, its fields
    /// being integers, floats and bytes). Missing bytes read as zero, extra ones are ignored.
    pub fn from_wire_bytes(bytes: &[u8]) -> PlanRequest {
        use std::mem::offset_of;
        let b = WireBytes::of::<PlanRequest>(bytes);
        let (word, long, real) = (|at| b.word(at), |at| b.long(at), |at| b.real(at));
        let mut scenario_yaml = [0u8; MAX_SCENARIO_BYTES];
        let yaml_at = offset_of!(PlanRequest, scenario_yaml);
        scenario_yaml.copy_from_slice(&b.0[yaml_at..yaml_at + MAX_SCENARIO_BYTES]);
        PlanRequest {
            protocol_version: word(offset_of!(PlanRequest, protocol_version)),
            overrides: word(offset_of!(PlanRequest, overrides)),
            request_id: long(offset_of!(PlanRequest, request_id)),
            mode: word(offset_of!(PlanRequest, mode)),
            scenario_len: word(offset_of!(PlanRequest, scenario_len)),
            tool_speed_m_s: real(offset_of!(PlanRequest, tool_speed_m_s)),
            critical_percent: real(offset_of!(PlanRequest, critical_percent)),
            stop_distance_m: real(offset_of!(PlanRequest, stop_distance_m)),
            segment_m: real(offset_of!(PlanRequest, segment_m)),
            rate_hz: real(offset_of!(PlanRequest, rate_hz)),
            scenario_yaml,
        }
    }
}

/// A request's bytes as a peer wrote them into shared memory, padded with zeros (or cut) to
/// the size of its type, read field by field at their offsets.
struct WireBytes(Vec<u8>);

impl WireBytes {
    fn of<T>(bytes: &[u8]) -> WireBytes {
        let mut b = vec![0u8; std::mem::size_of::<T>()];
        let n = bytes.len().min(b.len());
        b[..n].copy_from_slice(&bytes[..n]);
        WireBytes(b)
    }

    fn word(&self, at: usize) -> u32 {
        let b = &self.0;
        u32::from_ne_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
    }

    fn long(&self, at: usize) -> u64 {
        let mut w = [0u8; 8];
        w.copy_from_slice(&self.0[at..at + 8]);
        u64::from_ne_bytes(w)
    }

    fn real(&self, at: usize) -> f64 {
        f64::from_bits(self.long(at))
    }
}

/// Which changes a replan request applies (bit flags of `ReplanRequest::changes`); a field
/// whose bit is clear keeps the plan's value, whatever it holds.
pub mod changes {
    /// `feed_percent` applies.
    pub const FEED: u32 = 1 << 0;
    /// `normal_force_n` applies.
    pub const NORMAL_FORCE: u32 = 1 << 1;
    /// `friction_coefficient` applies.
    pub const FRICTION: u32 = 1 << 2;
    /// `disc_torque_nm` applies.
    pub const DISC_TORQUE: u32 = 1 << 3;
    /// `critical_percent` applies.
    pub const CRITICAL_PERCENT: u32 = 1 << 4;
    /// `stop_distance_m` applies.
    pub const STOP_DISTANCE: u32 = 1 << 5;
    /// Not a change of conditions: resample the reply at `rate_hz`.
    pub const RATE: u32 = 1 << 6;
    /// Every bit defined.
    pub const ALL: u32 = (1 << 7) - 1;
}

/// Codes of `ReplanRequest::from`: where the new plan starts.
pub mod from {
    /// The plan's state at instant `t` (its own s, ṡ there).
    pub const AT_TIME: u32 = 0;
    /// An emergency stop was pressed at `t`: at rest where the planned stop ends.
    pub const RESUME: u32 = 1;
    /// A measured state: path position `s` on leg `leg` at speed `sd`, at instant `t`.
    pub const STATE: u32 = 2;
}

/// Codes of `ReplanRequest::skip`: what of the plan the replan skips.
pub mod skip {
    /// Nothing is skipped.
    pub const NONE: u32 = 0;
    /// The rest of the current pass: brake to rest, lift off, go on with the next pass.
    pub const NEXT_PASS: u32 = 1;
    /// The rest of the current sub-path: go on with the next one (or retract and end).
    pub const NEXT_SUB_PATH: u32 = 2;
}

/// Codes of `ReplanRequest::scope`: how much of the plan the reply covers.
pub mod scope {
    /// Every remaining leg.
    pub const ALL: u32 = 0;
    /// The rest of the current leg only (the later legs start from rest: a second request
    /// from the leg's end gets them).
    pub const CURRENT_LEG: u32 = 1;
}

/// A replan request (service [`crate::REPLAN_SERVICE_NAME`]): the rest of a plan the server
/// served, from a state on it, under changed conditions.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
#[type_name("zmpath_ReplanRequest_v3")]
pub struct ReplanRequest {
    /// [`PROTOCOL_VERSION`] of the client.
    pub protocol_version: u32,
    /// Bits of [`changes`].
    pub changes: u32,
    /// Chosen by the client; echoed in the response.
    pub request_id: u64,
    /// The `plan_id` of a reply of this server (a plan or a replan).
    pub plan_id: u64,
    /// A [`from`] code.
    pub from: u32,
    /// A [`scope`] code.
    pub scope: u32,
    /// Instant on the plan's clock (s).
    pub t: f64,
    /// With `from::STATE`: path position (m; rad on transfer legs) and speed on `leg`.
    pub s: f64,
    /// With `from::STATE`: the path speed ṡ there.
    pub sd: f64,
    /// With `from::STATE`: the leg the state is on.
    pub leg: u32,
    /// A [`skip`] code.
    pub skip: u32,
    /// Feed override, % of the plan's tool speed limit (with `changes::FEED`).
    pub feed_percent: f64,
    /// Normal force from now on (N; with `changes::NORMAL_FORCE`).
    pub normal_force_n: f64,
    /// Friction coefficient from now on (with `changes::FRICTION`).
    pub friction_coefficient: f64,
    /// Disc reaction torque from now on (N·m; with `changes::DISC_TORQUE`).
    pub disc_torque_nm: f64,
    /// λ_DC from now on (%; with `changes::CRITICAL_PERCENT`).
    pub critical_percent: f64,
    /// Emergency-stop distance from now on (m; with `changes::STOP_DISTANCE`).
    pub stop_distance_m: f64,
    /// Resample the reply at this rate (Hz; with `changes::RATE`).
    pub rate_hz: f64,
}

impl ReplanRequest {
    /// The request that `bytes`, laid out as in shared memory, amount to (every bit pattern
    /// is a valid `ReplanRequest`: integers and floats). Missing bytes read as zero, extra
    /// ones are ignored.
    pub fn from_wire_bytes(bytes: &[u8]) -> ReplanRequest {
        use std::mem::offset_of;
        let b = WireBytes::of::<ReplanRequest>(bytes);
        let (word, long, real) = (|at| b.word(at), |at| b.long(at), |at| b.real(at));
        ReplanRequest {
            protocol_version: word(offset_of!(ReplanRequest, protocol_version)),
            changes: word(offset_of!(ReplanRequest, changes)),
            request_id: long(offset_of!(ReplanRequest, request_id)),
            plan_id: long(offset_of!(ReplanRequest, plan_id)),
            from: word(offset_of!(ReplanRequest, from)),
            scope: word(offset_of!(ReplanRequest, scope)),
            t: real(offset_of!(ReplanRequest, t)),
            s: real(offset_of!(ReplanRequest, s)),
            sd: real(offset_of!(ReplanRequest, sd)),
            leg: word(offset_of!(ReplanRequest, leg)),
            skip: word(offset_of!(ReplanRequest, skip)),
            feed_percent: real(offset_of!(ReplanRequest, feed_percent)),
            normal_force_n: real(offset_of!(ReplanRequest, normal_force_n)),
            friction_coefficient: real(offset_of!(ReplanRequest, friction_coefficient)),
            disc_torque_nm: real(offset_of!(ReplanRequest, disc_torque_nm)),
            critical_percent: real(offset_of!(ReplanRequest, critical_percent)),
            stop_distance_m: real(offset_of!(ReplanRequest, stop_distance_m)),
            rate_hz: real(offset_of!(ReplanRequest, rate_hz)),
        }
    }

    /// A request to continue plan `plan_id` from its state at `t`, with no change.
    pub fn at_time(request_id: u64, plan_id: u64, t: f64) -> ReplanRequest {
        ReplanRequest {
            protocol_version: PROTOCOL_VERSION,
            changes: 0,
            request_id,
            plan_id,
            from: from::AT_TIME,
            scope: scope::ALL,
            t,
            s: 0.0,
            sd: 0.0,
            leg: 0,
            skip: skip::NONE,
            feed_percent: 0.0,
            normal_force_n: 0.0,
            friction_coefficient: 0.0,
            disc_torque_nm: 0.0,
            critical_percent: 0.0,
            stop_distance_m: 0.0,
            rate_hz: 0.0,
        }
    }

    /// Sets the changes of `c` that are given (and their bits).
    pub fn with_changes(mut self, c: &planner::replan::Changes) -> ReplanRequest {
        let given = [
            (changes::FEED, c.feed_percent, &mut self.feed_percent),
            (
                changes::NORMAL_FORCE,
                c.normal_force_n,
                &mut self.normal_force_n,
            ),
            (
                changes::FRICTION,
                c.friction_coefficient,
                &mut self.friction_coefficient,
            ),
            (
                changes::DISC_TORQUE,
                c.disc_torque_nm,
                &mut self.disc_torque_nm,
            ),
            (
                changes::CRITICAL_PERCENT,
                c.critical_percent,
                &mut self.critical_percent,
            ),
            (
                changes::STOP_DISTANCE,
                c.stop_distance_m,
                &mut self.stop_distance_m,
            ),
        ];
        let mut bits = 0;
        for (bit, value, field) in given {
            if let Some(v) = value {
                bits |= bit;
                *field = v;
            }
        }
        self.changes |= bits;
        self.skip = match c.skip {
            None => skip::NONE,
            Some(planner::replan::Skip::NextPass) => skip::NEXT_PASS,
            Some(planner::replan::Skip::NextSubPath) => skip::NEXT_SUB_PATH,
        };
        self
    }
}

/// Result of a request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Status {
    /// A plan (or replan) in the slice.
    Ok = 0,
    /// `protocol_version` is not [`PROTOCOL_VERSION`].
    BadVersion = 1,
    /// Lengths, flags or override values are invalid.
    BadRequest = 2,
    /// The scenario YAML does not parse or validate (message: file, field, reason).
    BadScenario = 3,
    /// The planner refused: unreachable region, no safe speed profile, … (message says why).
    NoPlan = 4,
    /// The reply would have more than [`MAX_SAMPLES`] samples: coarsen Δs, or ask for a
    /// (lower) rate. Found from the plan's duration before any resampling.
    TooLarge = 5,
    /// A bug in the planner (a panic), or anything else.
    Internal = 6,
    /// The plan was not done within the server's compute budget (`serve --max-compute-ms`);
    /// the computation is cancelled.
    Timeout = 7,
    /// A replan request names a plan this server does not keep (never served, evicted from
    /// its store of recent plans, served by an earlier run, or not replannable).
    UnknownPlan = 8,
    /// A replan whose state is not admissible under the new conditions and that no
    /// continuation keeps every limit from: the slice holds the continuation, whose first
    /// samples are the transition the header's `transition_*` fields describe, and `message`
    /// says what braking at the e-stop's deceleration would violate instead. Not an error.
    /// (A slow-down to a lower feed within every limit is `Ok`.)
    UnsafeFromHere = 9,
}

impl Status {
    /// The name of a status code (`Ok`, `TooLarge`, …; `unknown` for a code not listed).
    pub fn name(code: u32) -> &'static str {
        match Status::from_code(code) {
            Some(Status::Ok) => "Ok",
            Some(Status::BadVersion) => "BadVersion",
            Some(Status::BadRequest) => "BadRequest",
            Some(Status::BadScenario) => "BadScenario",
            Some(Status::NoPlan) => "NoPlan",
            Some(Status::TooLarge) => "TooLarge",
            Some(Status::Internal) => "Internal",
            Some(Status::Timeout) => "Timeout",
            Some(Status::UnknownPlan) => "UnknownPlan",
            Some(Status::UnsafeFromHere) => "UnsafeFromHere",
            None => "unknown",
        }
    }

    /// The status of a code, or None for a code not listed.
    pub fn from_code(code: u32) -> Option<Status> {
        [
            Status::Ok,
            Status::BadVersion,
            Status::BadRequest,
            Status::BadScenario,
            Status::NoPlan,
            Status::TooLarge,
            Status::Internal,
            Status::Timeout,
            Status::UnknownPlan,
            Status::UnsafeFromHere,
        ]
        .into_iter()
        .find(|s| *s as u32 == code)
    }
}

/// The response's user header: status, the echoed request id and the plan's summary.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
#[type_name("zmpath_PlanResponseHeader_v3")]
pub struct PlanResponseHeader {
    /// [`PROTOCOL_VERSION`] of the server.
    pub protocol_version: u32,
    /// A [`Status`] code.
    pub status: u32,
    /// The request's `request_id`.
    pub request_id: u64,
    /// Samples in the response slice (0 on error).
    pub sample_count: u64,
    /// Joints per sample in use (the rest of each joint vector is 0).
    pub joint_count: u32,
    /// Bytes of `message` in use.
    pub message_len: u32,
    /// The plan's duration (s).
    pub duration_s: f64,
    /// Tool travel (m).
    pub path_length_m: f64,
    /// Smallest longitudinal margin over the samples (%).
    pub min_s_long: f64,
    /// Smallest lateral margin over the samples (%).
    pub min_s_lat: f64,
    /// Smallest longitudinal stop margin over the samples (%).
    pub min_stop_s_long: f64,
    /// Smallest lateral stop margin over the samples (%).
    pub min_stop_s_lat: f64,
    /// Wall-clock time of planning (s).
    pub compute_time_s: f64,
    /// Largest |τ_i| / effort_i over the samples.
    pub max_torque_ratio: f64,
    /// Smallest distance to a surface in the air (m); −1 when the plan has no air move.
    pub min_air_clearance_m: f64,
    /// UTF-8 error message (`message_len` bytes), empty on success; with `UnsafeFromHere`,
    /// what braking at the e-stop's deceleration would violate.
    pub message: [u8; MESSAGE_BYTES],
    /// The id under which the server keeps this reply's plan for replan requests; 0 when it
    /// is not kept (an error, an appendix-a plan, `serve --keep-plans 0`).
    pub plan_id: u64,
    /// What follows describes a replan (0 in plan replies): its [`replan_outcome`] code.
    pub replan_outcome: u32,
    /// The original plan's leg that the reply's leg 0 is.
    pub first_leg: u32,
    /// [`transition_kind`] code: 0 without a transition; a slow-down (status `Ok`) or the
    /// transition of an `UnsafeFromHere` reply.
    pub transition_kind: u32,
    /// 1 when the reply starts at rest after the planned emergency stop.
    pub resumed: u32,
    /// Percentage points the critical line had to be moved out (0 for a slow-down).
    pub transition_relaxed_by_percent: f64,
    /// Worst margin at the transition's samples and between them (%).
    pub transition_worst_margin_percent: f64,
    /// Worst margin of the stops from the transition's samples (%).
    pub transition_worst_stop_margin_percent: f64,
    /// Path length of the transition (m; rad on transfer legs).
    pub transition_length: f64,
    /// Its duration (s).
    pub transition_time_s: f64,
    /// Its samples.
    pub transition_samples: u64,
    /// A resume: the planned stop's length along the path (m; rad on transfer legs).
    pub stop_length: f64,
    /// Its duration (s).
    pub stop_duration_s: f64,
    /// Its worst margin (%).
    pub stop_min_margin_percent: f64,
}

/// Codes of [`PlanResponseHeader::replan_outcome`].
pub mod replan_outcome {
    /// A plan reply (or an error).
    pub const NONE: u32 = 0;
    /// Every limit kept from the first sample on (the state is admissible, or slows down to
    /// a lower feed within every limit: `transition_kind` says which).
    pub const SAFE: u32 = 1;
    /// Status `UnsafeFromHere`: the first samples are the transition described.
    pub const UNSAFE_FROM_HERE: u32 = 2;
}

/// Codes of [`PlanResponseHeader::transition_kind`].
pub mod transition_kind {
    /// No transition.
    pub const NONE: u32 = 0;
    /// Faster than the new speed limits: braking as hard as the rows allow, every stability
    /// row kept (status `Ok` when the speed limits in force at the state are kept too).
    pub const SLOWING_DOWN: u32 = 1;
    /// Outside the new rows: every row relaxed alike by `transition_relaxed_by_percent`, for
    /// a while (status `Ok` when that stays within λ_DC and the actuators' limits).
    pub const BELOW_CRITICAL: u32 = 2;
    /// Outside the new rows: braking at the e-stop's deceleration until back inside them,
    /// every limit kept (status `Ok`).
    pub const STOP_BRAKING: u32 = 3;
}

impl Default for PlanResponseHeader {
    fn default() -> Self {
        PlanResponseHeader {
            protocol_version: PROTOCOL_VERSION,
            status: Status::Internal as u32,
            request_id: 0,
            sample_count: 0,
            joint_count: 0,
            message_len: 0,
            duration_s: 0.0,
            path_length_m: 0.0,
            min_s_long: 0.0,
            min_s_lat: 0.0,
            min_stop_s_long: 0.0,
            min_stop_s_lat: 0.0,
            compute_time_s: 0.0,
            max_torque_ratio: 0.0,
            min_air_clearance_m: -1.0,
            message: [0; MESSAGE_BYTES],
            plan_id: 0,
            replan_outcome: replan_outcome::NONE,
            first_leg: 0,
            transition_kind: transition_kind::NONE,
            resumed: 0,
            transition_relaxed_by_percent: 0.0,
            transition_worst_margin_percent: 0.0,
            transition_worst_stop_margin_percent: 0.0,
            transition_length: 0.0,
            transition_time_s: 0.0,
            transition_samples: 0,
            stop_length: 0.0,
            stop_duration_s: 0.0,
            stop_min_margin_percent: 0.0,
        }
    }
}

impl PlanResponseHeader {
    /// Sets the message (truncated at a character boundary to fit).
    pub(crate) fn set_message(&mut self, text: &str) {
        let mut end = text.len().min(MESSAGE_BYTES);
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        self.message = [0; MESSAGE_BYTES];
        self.message[..end].copy_from_slice(&text.as_bytes()[..end]);
        self.message_len = end as u32;
    }

    /// The message, as text.
    pub fn message(&self) -> String {
        let n = (self.message_len as usize).min(MESSAGE_BYTES);
        String::from_utf8_lossy(&self.message[..n]).into_owned()
    }
}

/// One plan sample in a fixed layout (the fields of `planner::Sample`; joint vectors padded
/// to [`MAX_JOINTS`]).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("zmpath_PlanSample_v3")]
pub struct PlanSample {
    /// Time since the start of the plan (s).
    pub t: f64,
    /// Path position (m; rad on transfer legs).
    pub s: f64,
    /// Path speed ṡ.
    pub sd: f64,
    /// Path acceleration s̈ of the segment that starts here.
    pub sdd: f64,
    /// Joint positions (rad or m).
    pub q: [f64; MAX_JOINTS],
    /// Joint speeds.
    pub qd: [f64; MAX_JOINTS],
    /// Joint accelerations.
    pub qdd: [f64; MAX_JOINTS],
    /// Disc centre in S (m).
    pub tool_position: [f64; 3],
    /// Tool linear velocity in S (m/s).
    pub tool_velocity: [f64; 3],
    /// Force the surface exerts on the tool (N).
    pub force: [f64; 3],
    /// Pure moment the surface exerts on the tool (N·m).
    pub torque: [f64; 3],
    /// Where `force` acts (m).
    pub contact_point: [f64; 3],
    /// Valid when `zmp_valid` is 1 (0 on lift-off).
    pub zmp: [f64; 2],
    /// Vertical ground reaction (N).
    pub normal_force: f64,
    /// Longitudinal margin (%).
    pub s_long: f64,
    /// Lateral margin (%).
    pub s_lat: f64,
    /// Worst longitudinal margin of the emergency stop from here (%).
    pub stop_s_long: f64,
    /// Worst lateral margin of that stop (%).
    pub stop_s_lat: f64,
    /// Index of the leg.
    pub leg: u32,
    /// 1 while grinding, 0 in the air.
    pub contact: u32,
    /// 1 when `zmp` holds the ZMP, 0 on lift-off.
    pub zmp_valid: u32,
    /// Padding (0).
    pub reserved: u32,
    /// Joint torques (N·m, or N for prismatic joints).
    pub tau: [f64; MAX_JOINTS],
}

fn padded(v: &[f64]) -> [f64; MAX_JOINTS] {
    let mut out = [0.0; MAX_JOINTS];
    for (o, x) in out.iter_mut().zip(v) {
        *o = *x;
    }
    out
}

impl From<&planner::Sample> for PlanSample {
    fn from(s: &planner::Sample) -> Self {
        PlanSample {
            t: s.t,
            s: s.s,
            sd: s.sd,
            sdd: s.sdd,
            q: padded(&s.q),
            qd: padded(&s.qd),
            qdd: padded(&s.qdd),
            tool_position: s.tool_position,
            tool_velocity: s.tool_velocity,
            force: s.force,
            torque: s.torque,
            contact_point: s.contact_point,
            zmp: s.zmp.unwrap_or([0.0, 0.0]),
            normal_force: s.normal_force,
            s_long: s.s_long,
            s_lat: s.s_lat,
            stop_s_long: s.stop_s_long,
            stop_s_lat: s.stop_s_lat,
            leg: s.leg as u32,
            contact: u32::from(s.contact),
            zmp_valid: u32::from(s.zmp.is_some()),
            reserved: 0,
            tau: padded(&s.tau),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_are_what_docs_ipc_md_says() {
        assert_eq!(std::mem::size_of::<PlanRequest>(), 64 + MAX_SCENARIO_BYTES);
        assert_eq!(std::mem::align_of::<PlanRequest>(), 8);
        assert_eq!(std::mem::size_of::<PlanSample>(), 480);
        assert_eq!(std::mem::align_of::<PlanSample>(), 8);
        assert_eq!(std::mem::offset_of!(PlanSample, q), 32);
        assert_eq!(std::mem::offset_of!(PlanSample, tool_position), 224);
        assert_eq!(std::mem::offset_of!(PlanSample, zmp), 344);
        assert_eq!(std::mem::offset_of!(PlanSample, leg), 400);
        assert_eq!(std::mem::offset_of!(PlanSample, tau), 416);
        assert_eq!(
            std::mem::offset_of!(PlanResponseHeader, max_torque_ratio),
            88
        );
        assert_eq!(std::mem::offset_of!(PlanRequest, scenario_yaml), 64);
        assert_eq!(std::mem::offset_of!(PlanResponseHeader, message), 104);
        assert_eq!(std::mem::offset_of!(PlanResponseHeader, plan_id), 360);
        assert_eq!(
            std::mem::offset_of!(PlanResponseHeader, replan_outcome),
            368
        );
        assert_eq!(std::mem::offset_of!(PlanResponseHeader, resumed), 380);
        assert_eq!(
            std::mem::offset_of!(PlanResponseHeader, transition_relaxed_by_percent),
            384
        );
        assert_eq!(
            std::mem::offset_of!(PlanResponseHeader, transition_samples),
            424
        );
        assert_eq!(
            std::mem::offset_of!(PlanResponseHeader, stop_min_margin_percent),
            448
        );
        assert_eq!(std::mem::size_of::<PlanResponseHeader>(), 456);
        assert_eq!(std::mem::size_of::<ReplanRequest>(), 120);
        assert_eq!(std::mem::align_of::<ReplanRequest>(), 8);
        assert_eq!(std::mem::offset_of!(ReplanRequest, plan_id), 16);
        assert_eq!(std::mem::offset_of!(ReplanRequest, from), 24);
        assert_eq!(std::mem::offset_of!(ReplanRequest, t), 32);
        assert_eq!(std::mem::offset_of!(ReplanRequest, leg), 56);
        assert_eq!(std::mem::offset_of!(ReplanRequest, skip), 60);
        assert_eq!(std::mem::offset_of!(ReplanRequest, feed_percent), 64);
        assert_eq!(std::mem::offset_of!(ReplanRequest, stop_distance_m), 104);
        assert_eq!(std::mem::offset_of!(ReplanRequest, rate_hz), 112);
    }

    #[test]
    fn wire_bytes_decode_to_the_request_that_wrote_them() {
        let mut req = PlanRequest::new(42, "robot: x\n").unwrap();
        req.overrides = overrides::TOOL_SPEED | overrides::RATE;
        // A distinct value in every field, so that swapped offsets cannot go unnoticed.
        req.protocol_version = 0x0102_0304;
        req.mode = 1;
        req.tool_speed_m_s = 0.125;
        req.critical_percent = 12.5;
        req.stop_distance_m = 0.03;
        req.segment_m = 0.002;
        req.rate_hz = f64::NAN;
        // SAFETY: PlanRequest is repr(C) of 4- and 8-byte fields in an order that leaves no
        // padding (its size is the sum of its fields', asserted above), so all of its bytes
        // are initialised.
        let bytes = unsafe {
            std::slice::from_raw_parts(
                (&req as *const PlanRequest).cast::<u8>(),
                std::mem::size_of::<PlanRequest>(),
            )
        };
        let back = PlanRequest::from_wire_bytes(bytes);
        assert_eq!(back.protocol_version, 0x0102_0304);
        assert_eq!(back.request_id, 42);
        assert_eq!(
            (back.critical_percent, back.stop_distance_m, back.segment_m),
            (12.5, 0.03, 0.002)
        );
        assert_eq!(back.overrides, req.overrides);
        assert_eq!(back.mode, 1);
        assert_eq!(back.scenario_len, 9);
        assert_eq!(back.tool_speed_m_s, 0.125);
        assert!(back.rate_hz.is_nan());
        assert_eq!(back.scenario_yaml, req.scenario_yaml);
        // Short input: the rest reads as zero.
        let short = PlanRequest::from_wire_bytes(&bytes[..12]);
        assert_eq!(
            (short.protocol_version, short.request_id),
            (0x0102_0304, 42)
        );
        assert_eq!((short.scenario_len, short.tool_speed_m_s), (0, 0.0));
    }

    #[test]
    fn message_truncates_on_a_char_boundary() {
        let mut h = PlanResponseHeader::default();
        h.set_message(&"é".repeat(200));
        assert!(h.message_len as usize <= MESSAGE_BYTES && h.message().chars().all(|c| c == 'é'));
    }
}
