//! Where on the plan a replan starts: the plan's state at an instant, a measured state, or
//! the end of the planned stop for a resume, as a position between two samples.

use super::base::Base;
use super::parts::{Loc, StartAt};
use super::request::{From, ReplanError};

/// Path positions closer than this (m) to a sample are that sample.
const SNAP_M: f64 = 1e-12;

/// The latest instant (s) a replan may start at: its samples' clock keeps a resolution of
/// 1e-10 s there (one ulp of 1e6 is 1.2e-10).
const MAX_CLOCK_S: f64 = 1e6;

impl Base {
    /// Where a replan from `from` starts: the state on the plan (after the planned stop for
    /// a resume; at a leg's last sample, the next leg's start at rest), the stop, and the
    /// instant asked for.
    pub(super) fn start_at(&self, from: From) -> Result<StartAt, ReplanError> {
        let samples = &self.plan.samples;
        let (t0, t1) = (samples[0].t, samples[samples.len() - 1].t);
        let at_t = match from {
            From::At(t) | From::Resume(t) | From::State { t, .. } => t,
        };
        if !(at_t >= t0 && at_t <= t1) {
            return Err(ReplanError::TimeOutside {
                t: at_t,
                start: t0,
                end: t1,
            });
        }
        let mut loc = match from {
            From::State { leg, s, sd, .. } => self.locate_state(leg, s, sd, at_t)?,
            From::At(_) | From::Resume(_) => self.locate_time(at_t),
        };
        let mut stop = None;
        if let From::Resume(_) = from {
            let sd = loc.sd;
            if sd > 0.0 {
                let s = self.plan.samples[loc.k].s + loc.off;
                // The stop as planned: the original plan's stop distance and model.
                let st = self
                    .stop_query(loc.leg, s, sd)
                    .map_err(ReplanError::Inconsistent)?;
                // The stop brakes at constant deceleration over its distance d, so it takes
                // 2d/ṡ: from a crawl (a hair after a start) it ends past what the clock of a
                // plan resolves, and the resumed samples would all share one instant.
                let t_end = at_t + st.duration_s;
                if t_end.is_nan() || t_end > MAX_CLOCK_S {
                    return Err(ReplanError::BadState(format!(
                        "the planned stop from ṡ = {sd:.3e} takes {:.3e} s: the resume would start at t = {t_end:.3e} s, past what a plan's clock resolves ({MAX_CLOCK_S:e} s)",
                        st.duration_s
                    )));
                }
                loc = self.locate_s(loc.leg, st.end_s, t_end);
                stop = Some(st);
            }
        }
        // At a leg's last sample the leg is done: the next one starts there, at rest.
        if loc.k + 1 == self.legs[loc.leg].end {
            let first_leg = loc.leg + 1;
            if first_leg == self.legs.len() {
                return Err(ReplanError::NothingLeft { t: at_t });
            }
            loc = Loc {
                leg: first_leg,
                k: self.legs[first_leg].start,
                off: 0.0,
                sd: 0.0,
                t: loc.t,
            };
        }
        Ok(StartAt { loc, stop, at_t })
    }

    /// The plan's state at instant `t` (the last sample at or before it, and the offset).
    fn locate_time(&self, t: f64) -> Loc {
        let samples = &self.plan.samples;
        let k = samples.partition_point(|p| p.t <= t).saturating_sub(1);
        let a = &samples[k];
        let leg = a.leg;
        if k + 1 == self.legs[leg].end {
            return Loc {
                leg,
                k,
                off: 0.0,
                sd: 0.0,
                t: a.t,
            };
        }
        let seg = samples[k + 1].s - a.s;
        let (off, sd) = plan_format::interp::advance(a.sd, a.sdd, t - a.t);
        self.snap(Loc {
            leg,
            k,
            off: off.clamp(0.0, seg),
            sd,
            t,
        })
    }

    /// A measured state: at `s` on `leg` at speed `sd`, at instant `t`.
    fn locate_state(&self, leg: usize, s: f64, sd: f64, t: f64) -> Result<Loc, ReplanError> {
        let bad = |why: String| Err(ReplanError::BadState(why));
        let Some(r) = self.legs.get(leg) else {
            return bad(format!(
                "leg {leg} is not in the plan ({} legs)",
                self.legs.len()
            ));
        };
        let samples = &self.plan.samples;
        let (s0, s1) = (samples[r.start].s, samples[r.end - 1].s);
        if !(s.is_finite() && s >= s0 && s <= s1) {
            return bad(format!(
                "s = {s} is not on leg {leg} (it runs from {s0} to {s1})"
            ));
        }
        if !(sd.is_finite() && sd >= 0.0) {
            return bad(format!("ṡ = {sd} is not a speed ≥ 0"));
        }
        let mut loc = self.locate_s(leg, s, t);
        if loc.k + 1 == r.end && sd > 0.0 {
            return bad(format!("ṡ = {sd} at the end of leg {leg}, where it stops"));
        }
        loc.sd = sd;
        Ok(loc)
    }

    /// At rest at path position `s` of leg `leg`, at instant `t`.
    fn locate_s(&self, leg: usize, s: f64, t: f64) -> Loc {
        let r = self.legs[leg].clone();
        let run = &self.plan.samples[r.clone()];
        let k = r.start + run.partition_point(|p| p.s <= s).saturating_sub(1);
        let off = (s - self.plan.samples[k].s).max(0.0);
        self.snap(Loc {
            leg,
            k,
            off,
            sd: 0.0,
            t,
        })
    }

    /// A state within a rounding of the next sample is that sample.
    fn snap(&self, mut loc: Loc) -> Loc {
        let samples = &self.plan.samples;
        if loc.k + 1 < self.legs[loc.leg].end {
            let seg = samples[loc.k + 1].s - samples[loc.k].s;
            if seg - loc.off <= SNAP_M {
                loc.k += 1;
                loc.off = 0.0;
            }
        }
        if loc.off <= SNAP_M {
            loc.off = 0.0;
        }
        loc
    }
}
