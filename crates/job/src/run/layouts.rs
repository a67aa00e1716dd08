//! The candidate layouts (one per distance on a wall, one per configuration below a ceiling
//! or above a floor) and the best of them.

use crate::file::{err, EndStops, JobError, SurfaceKind};
use crate::geometry::Rect;
use crate::layout::{ceiling_rows, choose_levels, choose_stops, Candidate, Level, Stop};
use crate::reach::ReachMap;
use crate::scenario_gen::Placement;
use crate::shape::{slab_region, MIN_REGION_M2};

use super::Setup;

/// One probed configuration: where it stands and what it reaches.
pub(super) struct Config {
    pub distance_m: f64,
    pub slider_m: Option<f64>,
    pub map: ReachMap,
    pub centre: Option<Rect>,
}

/// One region to plan: the slab of a stop × level.
#[derive(Clone, Copy)]
pub(super) struct Piece {
    pub stop: usize,
    pub level: usize,
    pub region: Rect,
}

pub(super) struct Layout {
    pub distance_m: f64,
    pub levels: Vec<Level>,
    pub stops: Vec<Stop>,
    /// In execution order.
    pub pieces: Vec<Piece>,
}

impl Layout {
    /// Where the base stands and the slider is set for `stop` × `level`.
    pub(crate) fn placement(&self, stop: usize, level: usize) -> Placement {
        Placement {
            distance_m: self.distance_m,
            lateral_m: self.stops[stop].lateral_m,
            base_v_m: self.levels[level].base_v_m,
            slider_m: self.levels[level].slider_m,
        }
    }

    /// The base positions in execution order, each with the index of the first piece
    /// planned there (levels at one wall stop share a position).
    pub(crate) fn positions(&self) -> Vec<([f64; 2], usize)> {
        let mut out: Vec<([f64; 2], usize)> = Vec::new();
        for (k, p) in self.pieces.iter().enumerate() {
            let at = self.placement(p.stop, p.level);
            let p = [at.lateral_m, at.base_v_m];
            if out.last().is_none_or(|l| l.0 != p) {
                out.push((p, k));
            }
        }
        out
    }
}

/// The candidate layout that plans most, then fastest by estimate; an error if none has
/// anything to plan.
pub(super) fn choose_layout(setup: &Setup, configs: &[Config]) -> Result<Layout, JobError> {
    let job = setup.job;
    let layouts: Vec<Layout> = match job.kind {
        SurfaceKind::Wall => job
            .distance_candidates_m
            .iter()
            .map(|&d| lay_out(setup, configs, d))
            .collect(),
        SurfaceKind::Ceiling => (0..configs.len())
            .map(|k| lay_out_ceiling(setup, configs, k, false))
            .collect(),
        // Far stops first: the base backs away from what it has ground.
        SurfaceKind::Floor => (0..configs.len())
            .map(|k| lay_out_ceiling(setup, configs, k, true))
            .collect(),
    };
    let scores: Vec<f64> = layouts.iter().map(|l| score(setup, l)).collect();
    layouts
        .into_iter()
        .zip(scores)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(l, _)| l)
        .filter(|l| !l.pieces.is_empty())
        .ok_or_else(|| {
            err(
                &setup.file,
                "candidates",
                "no configuration has a workable region on this wall",
            )
        })
}

/// Levels × stops at distance `d` and the regions to plan, stop by stop (levels snaking up
/// and down so the slider moves least), keep-outs cut out.
fn lay_out(setup: &Setup, configs: &[Config], d: f64) -> Layout {
    let (job, r) = (setup.job, setup.r);
    let candidates: Vec<Candidate> = configs
        .iter()
        .enumerate()
        .filter(|(_, c)| c.distance_m == d)
        .filter_map(|(k, c)| {
            c.centre.map(|centre| Candidate {
                config: k,
                slider_m: c.slider_m,
                centre,
            })
        })
        .collect();
    let levels = choose_levels(&candidates, job.height_m, r);
    let common = levels
        .iter()
        .fold([f64::NEG_INFINITY, f64::INFINITY], |a, l| {
            [a[0].max(l.centre.u[0]), a[1].min(l.centre.u[1])]
        });
    let stops = if levels.is_empty() {
        Vec::new()
    } else {
        let snaps: Vec<f64> = setup.holes.iter().flat_map(|h| h.u).collect();
        // Pushed end stops help V1 on the room wall (83.1 % instead of 81.6 %) but not V2,
        // whose plans fail at the far reach the probes call workable (18 % instead of 45 %).
        let push = job.end_stops == EndStops::Pushed;
        choose_stops(job.width_m, common, job.lateral_range_m, r, &snaps, push)
    };
    let pieces = pieces(setup, &stops, &levels);
    Layout {
        distance_m: d,
        levels,
        stops,
        pieces,
    }
}

/// A ceiling from configuration `k`: rows of stops along v × stops along u (its workable
/// rectangle relative to S), every stop at the configuration's slider height; the rows
/// snake (up the v rows at one u, down at the next). A floor (`far_first`) is laid out the
/// same way with the stops along u in reverse: the base starts at the far end and backs
/// away, so it stands and drives only on floor still to be ground (its footprint lies behind
/// the region it works, which the next stops grind).
fn lay_out_ceiling(setup: &Setup, configs: &[Config], k: usize, far_first: bool) -> Layout {
    let (job, r) = (setup.job, setup.r);
    let c = &configs[k];
    let (levels, stops) = match c.centre {
        Some(centre) => {
            let snaps_v: Vec<f64> = setup.holes.iter().flat_map(|h| h.v).collect();
            let snaps_u: Vec<f64> = setup.holes.iter().flat_map(|h| h.u).collect();
            let candidate = Candidate {
                config: k,
                slider_m: c.slider_m,
                centre,
            };
            (
                ceiling_rows(
                    job.height_m,
                    candidate,
                    job.base_v_range_m,
                    r,
                    &snaps_v,
                    job.end_stops == EndStops::Pushed,
                ),
                choose_stops(
                    job.width_m,
                    centre.u,
                    job.lateral_range_m,
                    r,
                    &snaps_u,
                    job.end_stops == EndStops::Pushed,
                ),
            )
        }
        None => (Vec::new(), Vec::new()),
    };
    let mut stops = stops;
    if far_first {
        stops.reverse();
    }
    let pieces = pieces(setup, &stops, &levels);
    Layout {
        distance_m: c.distance_m,
        levels,
        stops,
        pieces,
    }
}

/// Every stop × level slab with something to grind (the keep-outs and the outline are cut
/// out by the planner, [`crate::shape`]), stop by stop, the levels snaking.
fn pieces(setup: &Setup, stops: &[Stop], levels: &[Level]) -> Vec<Piece> {
    let mut pieces = Vec::new();
    for (s, stop) in stops.iter().enumerate() {
        let order: Vec<usize> = if s % 2 == 0 {
            (0..levels.len()).collect()
        } else {
            (0..levels.len()).rev().collect()
        };
        for l in order {
            let slab = Rect::new(stop.slab_u, levels[l].slab_v);
            if slab.width() >= crate::geometry::MIN_PIECE_M
                && slab.height() >= crate::geometry::MIN_PIECE_M
                && slab_region(setup.job, &slab).area_m2 >= MIN_REGION_M2
            {
                pieces.push(Piece {
                    stop: s,
                    level: l,
                    region: slab,
                });
            }
        }
    }
    pieces
}

/// Higher is better: planned area first (to 0.01 m²), then the estimated job time.
fn score(setup: &Setup, l: &Layout) -> f64 {
    let (job, r) = (setup.job, setup.r);
    let area: f64 = l
        .pieces
        .iter()
        .map(|p| slab_region(job, &p.region).area_m2)
        .sum();
    let grinding = area / (setup.v_tmax * 2.0 * r);
    let moves = l.positions().len() as f64 * job.base.setup_time_s
        + (job.width_m / job.base.drive_speed_m_s);
    (area * 100.0).round() * 1e6 - (grinding + moves)
}
