//! Checks of one plan request as it arrives in shared memory, where a misbehaving peer may
//! have written any bytes. Free of IPC, so that they can be tested and fuzzed on their own.

use std::path::Path;

use planner::{Mode, Overrides, Scenario};

use crate::wire::{overrides, PlanRequest, Status, MAX_SCENARIO_BYTES, PROTOCOL_VERSION};

/// Why a request is answered with an error status.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    /// The status the reply carries.
    pub status: Status,
    /// The message it carries (why).
    pub message: String,
}

fn reject(status: Status, message: String) -> Rejection {
    Rejection { status, message }
}

/// The request's scenario text, after the checks of its fixed fields (protocol version,
/// length, override bits, UTF-8).
pub fn scenario_text(req: &PlanRequest) -> Result<&str, Rejection> {
    if req.protocol_version != PROTOCOL_VERSION {
        return Err(reject(
            Status::BadVersion,
            format!(
                "protocol_version {} is not supported; this server speaks {PROTOCOL_VERSION}",
                req.protocol_version
            ),
        ));
    }
    let len = req.scenario_len as usize;
    if len > MAX_SCENARIO_BYTES {
        return Err(reject(
            Status::BadRequest,
            format!("scenario_len {len} exceeds {MAX_SCENARIO_BYTES}"),
        ));
    }
    if req.overrides & !overrides::ALL != 0 {
        return Err(reject(
            Status::BadRequest,
            format!(
                "unknown override bits {:#x}",
                req.overrides & !overrides::ALL
            ),
        ));
    }
    std::str::from_utf8(&req.scenario_yaml[..len])
        .map_err(|_| reject(Status::BadRequest, "scenario_yaml is not UTF-8".into()))
}

/// What names an inline scenario in error messages (and in the plan's `scenario` field).
pub(crate) const REQUEST_NAME: &str = "<request>";

/// The scenario a request asks for: its text parsed and validated with its overrides in
/// place of the text's own values (one validation, so an override is range-checked exactly
/// as a value in the file; relative robot paths resolved against `root`, errors naming
/// `<request>`). An error about an override is a bad request, one about the text a bad
/// scenario.
pub fn request_scenario(req: &PlanRequest, text: &str, root: &Path) -> Result<Scenario, Rejection> {
    let o = request_overrides(req).map_err(|m| reject(Status::BadRequest, m))?;
    Scenario::from_source_with(text, Path::new(REQUEST_NAME), root, &o).map_err(|e| {
        let status = if e.is_about_an_override() {
            Status::BadRequest
        } else {
            Status::BadScenario
        };
        reject(status, e.to_string())
    })
}

/// The overrides whose bit is set (fields whose bit is clear are ignored, whatever they
/// hold); the rate, which is not a scenario value, is checked here.
pub(crate) fn request_overrides(req: &PlanRequest) -> Result<Overrides, String> {
    let o = req.overrides;
    let flagged = |bit: u32, v: f64| (o & bit != 0).then_some(v);
    let mode = match (o & overrides::MODE != 0).then_some(req.mode) {
        None => None,
        Some(0) => Some(Mode::Optimal),
        Some(1) => Some(Mode::AppendixA),
        Some(m) => return Err(format!("mode {m} is not 0 (optimal) or 1 (appendix-a)")),
    };
    if o & overrides::RATE != 0 {
        check_rate(req.rate_hz)?;
    }
    Ok(Overrides {
        mode,
        tool_speed_m_s: flagged(overrides::TOOL_SPEED, req.tool_speed_m_s),
        critical_percent: flagged(overrides::CRITICAL_PERCENT, req.critical_percent),
        stop_distance_m: flagged(overrides::STOP_DISTANCE, req.stop_distance_m),
        segment_m: flagged(overrides::SEGMENT, req.segment_m),
    })
}

/// The resampling rate a request may ask for: 0 < r ≤ 100 000 Hz.
fn check_rate(v: f64) -> Result<f64, String> {
    if v.is_finite() && v > 0.0 && v <= 100_000.0 {
        Ok(v)
    } else {
        Err(format!(
            "rate_hz override {v} is out of range (allowed 0 < r ≤ 100 000)"
        ))
    }
}

/// What identifies a request's reply for the cache: the scenario text, the override bits,
/// and the value of each override whose bit is set (a field whose bit is clear is ignored,
/// so it does not enter the key either). The request id and protocol version do not count.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub(crate) struct RequestKey {
    text: Vec<u8>,
    overrides: u32,
    values: [u64; 6],
}

/// The cache key of a request whose fixed fields passed [`scenario_text`].
pub(crate) fn request_key(req: &PlanRequest, text: &str) -> RequestKey {
    RequestKey {
        text: text.as_bytes().to_vec(),
        overrides: req.overrides,
        values: override_values(req),
    }
}

impl RequestKey {
    /// Whether `req` (with its scenario `text`) has this key; allocates nothing, so that a
    /// cache hit needs no memory.
    pub(crate) fn matches(&self, req: &PlanRequest, text: &str) -> bool {
        self.overrides == req.overrides
            && self.values == override_values(req)
            && self.text == text.as_bytes()
    }
}

/// The value of each override whose bit is set, 0 for the others.
fn override_values(req: &PlanRequest) -> [u64; 6] {
    let o = req.overrides;
    let bits = |flag: u32, v: f64| if o & flag != 0 { v.to_bits() } else { 0 };
    [
        if o & overrides::MODE != 0 {
            u64::from(req.mode)
        } else {
            0
        },
        bits(overrides::TOOL_SPEED, req.tool_speed_m_s),
        bits(overrides::CRITICAL_PERCENT, req.critical_percent),
        bits(overrides::STOP_DISTANCE, req.stop_distance_m),
        bits(overrides::SEGMENT, req.segment_m),
        bits(overrides::RATE, req.rate_hz),
    ]
}

/// Samples of the reply to a plan of `plan_samples` samples running from `first_t` to
/// `last_t` seconds: the plan itself, or resampled at `rate_hz` the count `planner::resample`
/// gives (t = k / rate for k = ⌈first_t · rate⌉ … ⌊last_t · rate⌋, plus the final instant
/// unless it falls on one of those), which is ⌈duration × rate⌉ + 1 for a plan from t = 0.
/// Known as soon as the plan's duration is, so that an oversize reply is refused before it
/// is resampled. A float, as a peer's rate can make it astronomically large.
pub(crate) fn reply_samples(
    plan_samples: usize,
    first_t: f64,
    last_t: f64,
    rate_hz: Option<f64>,
) -> f64 {
    match rate_hz {
        Some(rate) if plan_samples > 0 => {
            let dt = 1.0 / rate;
            let n_out = (last_t / dt).floor();
            let k0 = (first_t / dt).ceil().max(0.0);
            let final_extra = if (last_t - n_out * dt).abs() < 1e-12 {
                0.0
            } else {
                1.0
            };
            (n_out - k0 + 1.0).max(0.0) + final_extra
        }
        _ => plan_samples as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root() -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
    }

    fn wall() -> PlanRequest {
        let text = std::fs::read_to_string(root().join("examples/wall.yaml")).unwrap();
        // The service resolves relative robot paths against its root, not examples/.
        PlanRequest::new(1, &text.replace("../robots/", "robots/")).unwrap()
    }

    fn status_of(req: &PlanRequest) -> Result<(), (Status, String)> {
        let text = scenario_text(req).map_err(|r| (r.status, r.message))?;
        request_scenario(req, text, &root())
            .map(|_| ())
            .map_err(|r| (r.status, r.message))
    }

    #[test]
    fn a_valid_request_gives_its_scenario_with_overrides() {
        let mut req = wall();
        req.overrides = overrides::TOOL_SPEED | overrides::MODE;
        req.tool_speed_m_s = 0.1;
        req.mode = 1;
        let text = scenario_text(&req).unwrap();
        let sc = request_scenario(&req, text, &root()).unwrap();
        assert_eq!(sc.problem.limits.tool_speed_m_s, 0.1);
        assert_eq!(sc.problem.mode, Mode::AppendixA);
    }

    #[test]
    fn every_bad_field_gets_its_status_and_names_the_field() {
        type Edit = Box<dyn Fn(&mut PlanRequest)>;
        let cases: Vec<(Edit, Status, &str)> = vec![
            (
                Box::new(|r| r.protocol_version = 9),
                Status::BadVersion,
                "protocol_version 9",
            ),
            (
                Box::new(|r| r.scenario_len = u32::MAX),
                Status::BadRequest,
                "scenario_len",
            ),
            (
                Box::new(|r| r.overrides = 1 << 31),
                Status::BadRequest,
                "override bits",
            ),
            (
                Box::new(|r| r.scenario_yaml[0] = 0xff),
                Status::BadRequest,
                "UTF-8",
            ),
            (
                Box::new(|r| {
                    r.overrides = overrides::TOOL_SPEED;
                    r.tool_speed_m_s = f64::NAN;
                }),
                Status::BadRequest,
                "<request>: limits.tool_speed_m_s (override): NaN must be positive",
            ),
            (
                Box::new(|r| {
                    r.overrides = overrides::SEGMENT;
                    r.segment_m = 0.0;
                }),
                Status::BadRequest,
                "segment_m",
            ),
            (
                Box::new(|r| {
                    r.overrides = overrides::MODE;
                    r.mode = 7;
                }),
                Status::BadRequest,
                "mode 7",
            ),
            (
                Box::new(|r| r.scenario_len = 3),
                Status::BadScenario,
                "<request>: ",
            ),
            (
                Box::new(|r| {
                    r.overrides = overrides::SEGMENT;
                    r.segment_m = 0.9e-4;
                }),
                Status::BadRequest,
                "<request>: limits.segment_m (override): 0.00009 is below 0.1 mm",
            ),
            (
                Box::new(|r| {
                    r.overrides = overrides::CRITICAL_PERCENT;
                    r.critical_percent = 99.5;
                }),
                Status::BadRequest,
                "<request>: limits.critical_percent (override): 99.5 is out of range (allowed 0 to 99)",
            ),
            (
                Box::new(|r| {
                    r.overrides = overrides::RATE;
                    r.rate_hz = 1e6;
                }),
                Status::BadRequest,
                "rate_hz override 1000000 is out of range (allowed 0 < r ≤ 100 000)",
            ),
        ];
        for (edit, status, needle) in cases {
            let mut req = wall();
            edit(&mut req);
            let (got, message) = status_of(&req).unwrap_err();
            assert_eq!(got, status, "{message}");
            assert!(message.contains(needle), "'{message}' lacks '{needle}'");
            assert!(
                !message.contains("request.yaml") && !message.contains("99999"),
                "{message}"
            );
        }
    }

    #[test]
    fn range_ends_are_as_documented() {
        let ok = |edit: &dyn Fn(&mut PlanRequest)| {
            let mut req = wall();
            edit(&mut req);
            status_of(&req)
        };
        assert!(ok(&|r| {
            r.overrides = overrides::SEGMENT;
            r.segment_m = 1e-4;
        })
        .is_ok());
        assert!(ok(&|r| {
            r.overrides = overrides::CRITICAL_PERCENT;
            r.critical_percent = 0.0;
        })
        .is_ok());
        assert!(ok(&|r| {
            r.overrides = overrides::CRITICAL_PERCENT;
            r.critical_percent = 99.0;
        })
        .is_ok());
        assert!(ok(&|r| {
            r.overrides = overrides::TOOL_SPEED;
            r.tool_speed_m_s = 0.0;
        })
        .is_err());
        assert!(ok(&|r| {
            r.overrides = overrides::RATE;
            r.rate_hz = 100_000.0;
        })
        .is_ok());
    }

    #[test]
    fn fields_whose_bit_is_clear_do_not_enter_the_cache_key() {
        let a = wall();
        let mut b = wall();
        b.request_id = 99;
        b.rate_hz = f64::NAN;
        b.segment_m = 7.0;
        b.mode = 3;
        let text = scenario_text(&a).unwrap();
        assert_eq!(request_key(&a, text), request_key(&b, text));
        assert!(request_key(&a, text).matches(&b, text));
        b.overrides = overrides::RATE;
        b.rate_hz = 100.0;
        let mut c = b;
        c.rate_hz = 101.0;
        assert_ne!(request_key(&a, text), request_key(&b, text));
        assert_ne!(request_key(&b, text), request_key(&c, text));
        assert!(!request_key(&b, text).matches(&c, text));
        assert!(!request_key(&a, text).matches(&a, &text[1..]));
    }

    #[test]
    fn the_reply_size_bound_is_the_resampled_plans_length() {
        let req = wall();
        let text = scenario_text(&req).unwrap();
        let mut sc = request_scenario(&req, text, &root()).unwrap();
        // A short plan keeps this test quick: the first two passes of the wall.
        sc.problem.region.max.x = sc.problem.region.min.x + 0.2;
        let plan = sc.solve().map(planner::Trajectory::into_plan).unwrap();
        let last_t = plan.samples.last().unwrap().t;
        assert_eq!(
            reply_samples(plan.samples.len(), 0.0, last_t, None),
            plan.samples.len() as f64
        );
        for rate in [1e-9, 0.5, 1.0 / last_t, 3.0, 10.0, 33.3, 100.0, 250.0] {
            let resampled = planner::resample::resample(&plan, rate).unwrap();
            assert_eq!(
                reply_samples(plan.samples.len(), 0.0, last_t, Some(rate)),
                resampled.samples.len() as f64,
                "rate {rate} Hz over {last_t} s"
            );
            let ceil_bound = (last_t * rate).ceil() + 1.0;
            assert!(
                (reply_samples(plan.samples.len(), 0.0, last_t, Some(rate)) - ceil_bound).abs()
                    <= 1.0
            );
        }
        // The wall at 100 kHz: millions, never computed.
        assert!(reply_samples(9572, 0.0, 38.61, Some(100_000.0)) > 3.8e6);
    }
}
