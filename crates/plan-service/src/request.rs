//! Checks of one plan request as it arrives in shared memory, where a misbehaving peer may
//! have written any bytes. Free of IPC, so that they can be tested and fuzzed on their own.

use std::path::Path;

use planner::{Mode, Scenario};

use crate::wire::{overrides, PlanRequest, Status, MAX_SCENARIO_BYTES, PROTOCOL_VERSION};

/// Why a request is answered with an error status.
#[derive(Debug, Clone, PartialEq)]
pub struct Rejection {
    pub status: Status,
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

/// The scenario a request asks for: its text parsed and validated (relative robot paths
/// resolved against `root`), then its overrides applied and checked.
pub fn request_scenario(req: &PlanRequest, text: &str, root: &Path) -> Result<Scenario, Rejection> {
    let mut sc = Scenario::from_str(text, &root.join("request.yaml"))
        .map_err(|e| reject(Status::BadScenario, e.to_string()))?;
    apply_overrides(&mut sc, req).map_err(|m| reject(Status::BadRequest, m))?;
    Ok(sc)
}

/// Applies the overrides flagged in the request, each checked against its range.
pub fn apply_overrides(sc: &mut Scenario, req: &PlanRequest) -> Result<(), String> {
    let o = req.overrides;
    if o & overrides::MODE != 0 {
        sc.mode = match req.mode {
            0 => Mode::Optimal,
            1 => Mode::AppendixA,
            m => return Err(format!("mode {m} is not 0 (optimal) or 1 (appendix-a)")),
        };
    }
    let l = &mut sc.limits;
    let check = |name: &str, v: f64, lo: f64, hi: f64| -> Result<f64, String> {
        if v.is_finite() && v > lo && v <= hi {
            Ok(v)
        } else {
            Err(format!(
                "{name} override {v} is out of range ({lo} < value ≤ {hi})"
            ))
        }
    };
    if o & overrides::TOOL_SPEED != 0 {
        l.tool_speed_m_s = check("tool_speed_m_s", req.tool_speed_m_s, 0.0, 5.0)?;
    }
    if o & overrides::CRITICAL_PERCENT != 0 {
        l.critical_percent =
            check("critical_percent", req.critical_percent + 1e-300, 0.0, 99.0)?.max(0.0);
    }
    if o & overrides::STOP_DISTANCE != 0 {
        l.stop_distance_m = check("stop_distance_m", req.stop_distance_m, 0.0, 1.0)?;
    }
    if o & overrides::SEGMENT != 0 {
        l.segment_m = check("segment_m", req.segment_m, 1e-4 - 1e-12, 0.05)?;
    }
    if o & overrides::RATE != 0 {
        check("rate_hz", req.rate_hz, 0.0, 100_000.0)?;
    }
    Ok(())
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
        assert_eq!(sc.limits.tool_speed_m_s, 0.1);
        assert_eq!(sc.mode, Mode::AppendixA);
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
                "tool_speed_m_s override NaN",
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
                "request.yaml",
            ),
        ];
        for (edit, status, needle) in cases {
            let mut req = wall();
            edit(&mut req);
            let (got, message) = status_of(&req).unwrap_err();
            assert_eq!(got, status, "{message}");
            assert!(message.contains(needle), "'{message}' lacks '{needle}'");
        }
    }
}
