//! Continuous feed through the zigzag's corners: each run of strokes and steps a sub-path
//! grinds without lifting off becomes one `Grind` leg, its corners rounded by blends that
//! pass within the corner tolerance (spec §7c), so that the disc rests in contact only where
//! it lands and lifts off.

use nalgebra::Vector3;

use crate::blend::Blend;
use crate::path::{Leg, LegKind, Piece, PieceShape};

/// Largest turn rounded (rad): 160° (a diagonal step onto a pass that reaches much further
/// than the one before; a 1 cm tolerance sets that blend back 1.9 cm along both lines). A
/// sharper one (a stroke retracing its pass) stops there.
const MAX_TURN_RAD: f64 = 160.0 * std::f64::consts::PI / 180.0;

/// Whether the turn from direction `a` to `b` (in the surface plane, any length) is rounded
/// by a blend rather than stopped at.
pub(crate) fn blendable(a: [f64; 2], b: [f64; 2]) -> bool {
    let (na, nb) = (a[0].hypot(a[1]), b[0].hypot(b[1]));
    na > 0.0
        && nb > 0.0
        && ((a[0] * b[0] + a[1] * b[1]) / (na * nb))
            .clamp(-1.0, 1.0)
            .acos()
            < MAX_TURN_RAD
}
/// Shortest straight leg a blend may round a corner of (m): a blend squeezed into a shorter
/// one curves so tightly that neither the samples nor the stops along it resolve it (a
/// 0.2 mm step between two passes gave stops 1 450 points below the critical line).
pub(crate) const MIN_BLEND_LEG_M: f64 = 0.01;
/// Turns below this are straight on: joined without a blend (rad).
const STRAIGHT_RAD: f64 = 1e-9;
/// Most of a straight piece a blend at either end may take: a share is left straight so
/// that two blends never meet.
const MAX_SETBACK_SHARE: f64 = 0.45;

/// `legs` with every run of consecutive straight contact legs of one sub-path joined into a
/// grind leg, its corners blended within `tolerance` (m).
pub(crate) fn join_runs(legs: Vec<Leg>, tolerance: f64) -> Vec<Leg> {
    let mut out = Vec::with_capacity(legs.len());
    let mut run: Vec<Leg> = Vec::new();
    for leg in legs {
        let joins = run.last().is_some_and(|last| continues(last, &leg));
        if !joins && !run.is_empty() {
            out.push(grind_leg(std::mem::take(&mut run), tolerance));
        }
        if matches!(leg.kind, LegKind::Stroke | LegKind::Step) {
            run.push(leg);
        } else {
            out.push(leg);
        }
    }
    if !run.is_empty() {
        out.push(grind_leg(run, tolerance));
    }
    out
}

/// The passes a sub-path of `legs` (joined by [`join_runs`]) still reaches through a stop in
/// contact, in travel order: where two contact legs of one sub-path meet, the pass entered
/// there — a step's (the pass it leads to) or a stroke's; where the disc reverses along a
/// pass, that pass if a step entered it just before (a short stroke to its end), else the
/// pass of the next step (the finished pass retraced to where the step can run).
pub(crate) fn contact_stops(legs: &[Leg]) -> Vec<usize> {
    // Every leg's straight parts (a grind leg's pieces) as (leg, kind, pass), in order.
    let mut parts: Vec<(usize, LegKind, Option<usize>)> = Vec::new();
    let mut first_part = Vec::with_capacity(legs.len());
    for (k, l) in legs.iter().enumerate() {
        first_part.push(parts.len());
        if l.pieces.is_empty() {
            parts.push((k, l.kind, l.pass));
        } else {
            parts.extend(l.pieces.iter().map(|p| (k, p.kind, p.pass)));
        }
    }
    let mut out = Vec::new();
    for (k, w) in legs.windows(2).enumerate() {
        let (a, b) = (&w[0], &w[1]);
        let at_rest_in_contact = a.contact()
            && b.contact()
            && a.sub_path == b.sub_path
            && (b.start - a.end).norm() < 1e-9;
        if !at_rest_in_contact {
            continue;
        }
        let j = first_part[k + 1];
        let ((_, prev, p_pass), (_, next, n_pass)) = (parts[j - 1], parts[j]);
        let entered = if prev == LegKind::Stroke && next == LegKind::Stroke && p_pass == n_pass {
            let entered_before =
                j >= 2 && parts[j - 2].1 == LegKind::Step && parts[j - 2].2 == p_pass;
            let next_step = parts[j..]
                .iter()
                .take_while(|(l, _, _)| legs[*l].contact() && legs[*l].sub_path == b.sub_path)
                .find(|(_, kind, _)| *kind == LegKind::Step)
                .and_then(|(_, _, pass)| *pass);
            if entered_before {
                p_pass
            } else {
                next_step.or(p_pass)
            }
        } else {
            n_pass
        };
        if let Some(pass) = entered {
            if !out.contains(&pass) {
                out.push(pass);
            }
        }
    }
    out
}

/// Whether `next` continues the contact run ending with `last` without a stop.
fn continues(last: &Leg, next: &Leg) -> bool {
    matches!(next.kind, LegKind::Stroke | LegKind::Step)
        && next.sub_path == last.sub_path
        && (next.start - last.end).norm() < 1e-9
        && turn(&direction(last), &direction(next)) < MAX_TURN_RAD
        && (turn(&direction(last), &direction(next)) < STRAIGHT_RAD
            || last.length().min(next.length()) >= MIN_BLEND_LEG_M)
}

fn direction(leg: &Leg) -> Vector3<f64> {
    (leg.end - leg.start).normalize()
}

fn turn(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.dot(b).clamp(-1.0, 1.0).acos()
}

/// One leg of `run` (straight contact legs, each continuing the one before): itself alone, or
/// the grind leg through all of them.
fn grind_leg(run: Vec<Leg>, tolerance: f64) -> Leg {
    if run.len() == 1 {
        return run.into_iter().next().unwrap_or_else(|| unreachable!());
    }
    let dirs: Vec<Vector3<f64>> = run.iter().map(direction).collect();
    let lens: Vec<f64> = run.iter().map(|l| (l.end - l.start).norm()).collect();
    // The setback at the corner after leg k (0: straight on).
    let setback: Vec<f64> = (0..run.len() - 1)
        .map(|k| {
            if turn(&dirs[k], &dirs[k + 1]) < STRAIGHT_RAD {
                return 0.0;
            }
            let room = MAX_SETBACK_SHARE * lens[k].min(lens[k + 1]);
            Blend::setback_for(&dirs[k], &dirs[k + 1], tolerance).min(room)
        })
        .collect();
    let mut pieces: Vec<Piece> = Vec::new();
    let mut s0 = 0.0;
    let mut push = |kind, pass, shape: PieceShape, pieces: &mut Vec<Piece>| {
        let piece = Piece {
            kind,
            pass,
            s0,
            shape,
        };
        s0 += piece.length();
        pieces.push(piece);
    };
    for (k, leg) in run.iter().enumerate() {
        let back_in = if k > 0 { setback[k - 1] } else { 0.0 };
        let back_out = setback.get(k).copied().unwrap_or(0.0);
        let start = leg.start + dirs[k] * back_in;
        let end = leg.end - dirs[k] * back_out;
        if (end - start).norm() > 1e-12 {
            push(
                leg.kind,
                leg.pass,
                PieceShape::Line { start, end },
                &mut pieces,
            );
        }
        if back_out > 0.0 {
            let blend = Blend::new(&leg.end, &dirs[k], &dirs[k + 1], back_out);
            let pass = if leg.kind == LegKind::Stroke {
                leg.pass
            } else {
                run[k + 1].pass
            };
            push(
                LegKind::Blend,
                pass,
                PieceShape::Blend(Box::new(blend)),
                &mut pieces,
            );
        }
    }
    let first = &run[0];
    Leg {
        end: run[run.len() - 1].end,
        pieces,
        pass: first.pass,
        ..Leg::new(first.start, first.start, LegKind::Grind, first.sub_path)
    }
    .with_reference(first.reference)
}

impl Leg {
    fn with_reference(mut self, reference: Option<kinematics::JointVector>) -> Leg {
        self.reference = reference;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leg(a: [f64; 3], b: [f64; 3], kind: LegKind, pass: usize) -> Leg {
        Leg {
            pass: Some(pass),
            ..Leg::new(Vector3::from(a), Vector3::from(b), kind, 0)
        }
    }

    #[test]
    fn a_zigzag_becomes_one_grind_leg_with_a_blend_at_every_corner() {
        let legs = vec![
            leg([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], LegKind::Stroke, 0),
            leg([0.0, 1.0, 0.0], [0.16, 1.0, 0.0], LegKind::Step, 1),
            leg([0.16, 1.0, 0.0], [0.16, 0.0, 0.0], LegKind::Stroke, 1),
        ];
        let straight: f64 = 2.16;
        let out = join_runs(legs, 0.01);
        assert_eq!(out.len(), 1);
        let g = &out[0];
        assert_eq!(g.kind, LegKind::Grind);
        let kinds: Vec<LegKind> = g.pieces.iter().map(|p| p.kind).collect();
        use LegKind::*;
        assert_eq!(kinds, [Stroke, Blend, Step, Blend, Stroke]);
        // Each blend is shorter than the two setbacks it replaces.
        assert!(g.length() < straight && g.length() > straight - 0.03);
        // Position and direction are continuous along the leg.
        let n = 20_000;
        let h = g.length() / n as f64;
        for k in 0..n {
            let (a, da) = g.at(h * k as f64);
            let (b, db) = g.at(h * (k + 1) as f64);
            assert!(((b - a).norm() - h).abs() < 1e-9, "at {}", h * k as f64);
            assert!(
                (da.normalize() - db.normalize()).norm() < 0.1,
                "at {}",
                h * k as f64
            );
        }
        assert!((g.at(0.0).0 - Vector3::zeros()).norm() < 1e-12);
        assert!((g.at(g.length()).0 - Vector3::new(0.16, 0.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn a_retrace_and_the_air_keep_their_stops() {
        let legs = vec![
            leg([0.0, 0.0, 0.0], [0.0, 1.0, 0.0], LegKind::Stroke, 0),
            leg([0.0, 1.0, 0.0], [0.0, 0.9, 0.0], LegKind::Stroke, 0),
            Leg::new(
                Vector3::new(0.0, 0.9, 0.0),
                Vector3::new(0.0, 0.9, 0.1),
                LegKind::Air,
                0,
            ),
        ];
        let out = join_runs(legs, 0.01);
        let kinds: Vec<LegKind> = out.iter().map(|l| l.kind).collect();
        assert_eq!(kinds, [LegKind::Stroke, LegKind::Stroke, LegKind::Air]);
    }
}
