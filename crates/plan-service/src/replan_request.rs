//! Checks of one replan request as it arrives in shared memory (any bytes a peer may have
//! written), free of IPC: what the server answers at once, before looking the plan up.

use planner::replan::{check_changes, Changes, From, ReplanError, Scope, Skip};

use crate::request::Rejection;
use crate::wire::{changes, from, scope, skip, ReplanRequest, Status, PROTOCOL_VERSION};

/// Highest `rate_hz` of a replan reply (as for plan requests).
const MAX_RATE_HZ: f64 = 100_000.0;

/// A replan request, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Replan {
    pub plan_id: u64,
    pub from: From,
    pub changes: Changes,
    pub scope: Scope,
    pub rate_hz: Option<f64>,
}

fn bad(message: String) -> Rejection {
    Rejection {
        status: Status::BadRequest,
        message,
    }
}

/// The request's meaning, or why it is refused: version, change bits, codes, every value
/// that is used finite and in range. A field whose bit is clear (or that its `from` does not
/// use) is ignored whatever it holds. Whether the plan is kept, the leg exists and `s` or `t`
/// lie on the plan is the server's to say.
pub(crate) fn parse(req: &ReplanRequest) -> Result<Replan, Rejection> {
    if req.protocol_version != PROTOCOL_VERSION {
        return Err(Rejection {
            status: Status::BadVersion,
            message: format!(
                "protocol_version {} is not supported; this server speaks {PROTOCOL_VERSION}",
                req.protocol_version
            ),
        });
    }
    if req.changes & !changes::ALL != 0 {
        return Err(bad(format!(
            "unknown change bits {:#x}",
            req.changes & !changes::ALL
        )));
    }
    if !req.t.is_finite() {
        return Err(bad(format!("t = {} is not an instant", req.t)));
    }
    let from = match req.from {
        from::AT_TIME => From::At(req.t),
        from::RESUME => From::Resume(req.t),
        from::STATE => {
            let a_state = req.s.is_finite() && req.sd.is_finite() && req.sd >= 0.0;
            if !a_state {
                return Err(bad(format!(
                    "the state s = {}, sd = {} is not a path position and a speed ≥ 0",
                    req.s, req.sd
                )));
            }
            From::State {
                t: req.t,
                leg: req.leg as usize,
                s: req.s,
                sd: req.sd,
            }
        }
        f => {
            return Err(bad(format!(
                "from {f} is not 0 (at time), 1 (resume) or 2 (state)"
            )))
        }
    };
    let scope = match req.scope {
        scope::ALL => Scope::All,
        scope::CURRENT_LEG => Scope::CurrentLeg,
        s => {
            return Err(bad(format!(
                "scope {s} is not 0 (all legs) or 1 (current leg)"
            )))
        }
    };
    let given = |bit: u32, v: f64| (req.changes & bit != 0).then_some(v);
    let ch = Changes {
        feed_percent: given(changes::FEED, req.feed_percent),
        normal_force_n: given(changes::NORMAL_FORCE, req.normal_force_n),
        friction_coefficient: given(changes::FRICTION, req.friction_coefficient),
        disc_torque_nm: given(changes::DISC_TORQUE, req.disc_torque_nm),
        critical_percent: given(changes::CRITICAL_PERCENT, req.critical_percent),
        stop_distance_m: given(changes::STOP_DISTANCE, req.stop_distance_m),
        skip: match req.skip {
            skip::NONE => None,
            skip::NEXT_PASS => Some(Skip::NextPass),
            skip::NEXT_SUB_PATH => Some(Skip::NextSubPath),
            k => {
                return Err(bad(format!(
                    "skip {k} is not 0 (none), 1 (next pass) or 2 (next sub-path)"
                )))
            }
        },
    };
    if ch.skip.is_some() && scope != Scope::All {
        return Err(bad(
            "skip: a skip replans every remaining leg (scope 0)".into()
        ));
    }
    check_changes(&ch).map_err(|e| match e {
        ReplanError::BadChange { field, why } => bad(format!("{}: {why}", field_name(field))),
        e => bad(e.to_string()),
    })?;
    let rate_hz = given(changes::RATE, req.rate_hz);
    if let Some(r) = rate_hz {
        if !(r.is_finite() && r > 0.0 && r <= MAX_RATE_HZ) {
            return Err(bad(format!(
                "rate_hz {r} is out of range (allowed 0 < r ≤ 100 000)"
            )));
        }
    }
    Ok(Replan {
        plan_id: req.plan_id,
        from,
        changes: ch,
        scope,
        rate_hz,
    })
}

/// The request field a change of `planner::replan` is (its names are the CLI's flags).
fn field_name(change: &str) -> &'static str {
    match change {
        "feed" => "feed_percent",
        "normal-force" => "normal_force_n",
        "friction" => "friction_coefficient",
        "disc-torque" => "disc_torque_nm",
        "critical-percent" => "critical_percent",
        "stop-distance" => "stop_distance_m",
        _ => "a change",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok() -> ReplanRequest {
        ReplanRequest::at_time(1, 7, 2.5)
    }

    #[test]
    fn a_valid_request_means_what_its_fields_say() {
        let mut r = ok().with_changes(&Changes {
            normal_force_n: Some(120.0),
            feed_percent: Some(50.0),
            ..Default::default()
        });
        // Clear bits: ignored whatever the field holds.
        r.friction_coefficient = f64::NAN;
        r.s = f64::NAN;
        let p = parse(&r).unwrap();
        assert_eq!(p.plan_id, 7);
        assert_eq!(p.from, From::At(2.5));
        assert_eq!(p.changes.normal_force_n, Some(120.0));
        assert_eq!(p.changes.feed_percent, Some(50.0));
        assert_eq!(p.changes.friction_coefficient, None);
        assert_eq!((p.scope, p.rate_hz), (Scope::All, None));
        r.from = from::STATE;
        r.s = 0.25;
        r.sd = 0.1;
        r.leg = 3;
        r.scope = scope::CURRENT_LEG;
        r.changes |= changes::RATE;
        r.rate_hz = 1000.0;
        let p = parse(&r).unwrap();
        assert_eq!(
            p.from,
            From::State {
                t: 2.5,
                leg: 3,
                s: 0.25,
                sd: 0.1
            }
        );
        assert_eq!((p.scope, p.rate_hz), (Scope::CurrentLeg, Some(1000.0)));
        assert_eq!(p.changes.skip, None);
        let mut r = ok();
        r.skip = skip::NEXT_SUB_PATH;
        assert_eq!(parse(&r).unwrap().changes.skip, Some(Skip::NextSubPath));
    }

    #[test]
    fn every_bad_field_is_refused_by_name() {
        type Edit = Box<dyn Fn(&mut ReplanRequest)>;
        let cases: Vec<(Edit, Status, &str)> = vec![
            (
                Box::new(|r| r.protocol_version = 2),
                Status::BadVersion,
                "protocol_version 2",
            ),
            (
                Box::new(|r| r.changes = 1 << 20),
                Status::BadRequest,
                "change bits 0x100000",
            ),
            (Box::new(|r| r.t = f64::NAN), Status::BadRequest, "t = NaN"),
            (
                Box::new(|r| r.t = f64::INFINITY),
                Status::BadRequest,
                "t = inf",
            ),
            (Box::new(|r| r.from = 3), Status::BadRequest, "from 3"),
            (Box::new(|r| r.scope = 9), Status::BadRequest, "scope 9"),
            (Box::new(|r| r.skip = 3), Status::BadRequest, "skip 3"),
            (
                Box::new(|r| {
                    r.skip = skip::NEXT_PASS;
                    r.scope = scope::CURRENT_LEG;
                }),
                Status::BadRequest,
                "skip: a skip replans every remaining leg",
            ),
            (
                Box::new(|r| {
                    r.from = from::STATE;
                    r.sd = -0.1;
                }),
                Status::BadRequest,
                "sd = -0.1",
            ),
            (
                Box::new(|r| {
                    r.changes = changes::NORMAL_FORCE;
                    r.normal_force_n = f64::NAN;
                }),
                Status::BadRequest,
                "normal_force_n: NaN",
            ),
            (
                Box::new(|r| {
                    r.changes = changes::FEED;
                    r.feed_percent = 0.0;
                }),
                Status::BadRequest,
                "feed_percent: 0 is outside (0, 100]",
            ),
            (
                Box::new(|r| {
                    r.changes = changes::FRICTION;
                    r.friction_coefficient = 2.5;
                }),
                Status::BadRequest,
                "friction_coefficient",
            ),
            (
                Box::new(|r| {
                    r.changes = changes::CRITICAL_PERCENT;
                    r.critical_percent = -1.0;
                }),
                Status::BadRequest,
                "critical_percent",
            ),
            (
                Box::new(|r| {
                    r.changes = changes::STOP_DISTANCE;
                    r.stop_distance_m = 1e300;
                }),
                Status::BadRequest,
                "stop_distance_m",
            ),
            (
                Box::new(|r| {
                    r.changes = changes::DISC_TORQUE;
                    r.disc_torque_nm = f64::NEG_INFINITY;
                }),
                Status::BadRequest,
                "disc_torque_nm",
            ),
            (
                Box::new(|r| {
                    r.changes = changes::RATE;
                    r.rate_hz = 0.0;
                }),
                Status::BadRequest,
                "rate_hz 0",
            ),
        ];
        for (edit, status, needle) in cases {
            let mut r = ok();
            edit(&mut r);
            let e = parse(&r).unwrap_err();
            assert_eq!(e.status, status, "{}", e.message);
            assert!(
                e.message.contains(needle),
                "'{}' lacks '{needle}'",
                e.message
            );
        }
    }
}
