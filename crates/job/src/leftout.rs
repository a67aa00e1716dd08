//! Why each clearable cell the job's footprint misses is missed, grouped into entries with
//! their areas: inside a planned region, the plan's own reason (or the disc's shape); outside
//! every region, a keep-out's edge or what the nearest placement's probe found there.

use std::collections::BTreeMap;

use nalgebra::Vector2;
use planner::polygon::Polygon;
use planner::probe::Exclusion;
use planner::Plan;

use crate::coverage::Raster;
use crate::file::SurfaceKind;
use crate::geometry::Rect;
use crate::layout::{Level, Stop};
use crate::reach::{Cell, ReachMap};
use crate::report::LeftOut;

/// One planned region, as the classification needs it.
pub(crate) struct RegionOutcome<'a> {
    /// Its slab.
    pub region: Rect,
    /// The slab's region where it is not the plain slab (outline, keep-outs), in the job's
    /// coordinates.
    pub shape: Option<&'a planner::region::RegionShape>,
    /// Added to the plan's surface coordinates gives the job's.
    pub uv_offset_m: [f64; 2],
    pub plan: Option<&'a Plan>,
    pub error: Option<&'a str>,
}

/// Everything the classification looks at.
pub(crate) struct Context<'a> {
    pub raster: &'a Raster,
    pub regions: &'a [RegionOutcome<'a>],
    pub keep_outs: &'a [(String, Polygon)],
    pub stops: &'a [Stop],
    pub levels: &'a [Level],
    pub maps: &'a [ReachMap],
    pub kind: SurfaceKind,
    pub width_m: f64,
    pub height_m: f64,
    pub r: f64,
}

/// An exclusion's name in files (kebab-case).
pub(crate) fn kebab(e: Exclusion) -> String {
    serde_json::to_value(e)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

fn bbox_of(poly: &[[f64; 2]]) -> Option<Rect> {
    let first = poly.first()?;
    let mut r = Rect::new([first[0]; 2], [first[1]; 2]);
    for p in poly {
        r.u = [r.u[0].min(p[0]), r.u[1].max(p[0])];
        r.v = [r.v[0].min(p[1]), r.v[1].max(p[1])];
    }
    Some(r)
}

impl RegionOutcome<'_> {
    fn contains(&self, u: f64, v: f64) -> bool {
        self.region.contains(u, v) && self.shape.is_none_or(|s| s.contains(&Vector2::new(u, v)))
    }
}

impl Context<'_> {
    /// Why the cell centred at (u, v) is left out: (kebab-case reason, in words).
    pub(crate) fn reason(&self, u: f64, v: f64) -> (String, String) {
        for reg in self.regions.iter().filter(|g| g.contains(u, v)) {
            if let Some(e) = reg.error {
                return (
                    "no-plan".into(),
                    format!("the planner returned no plan: {e}"),
                );
            }
            let Some(plan) = reg.plan else { continue };
            let [du, dv] = reg.uv_offset_m;
            let entry = plan.uncovered.iter().find(|x| {
                x.reason != Exclusion::DiscShape
                    && bbox_of(&x.polygon_uv).is_some_and(|b| b.contains(u - du, v - dv))
            });
            if let Some(x) = entry {
                return (kebab(x.reason), x.reason.to_string());
            }
        }
        if self.regions.iter().any(|g| g.contains(u, v)) {
            return (
                kebab(Exclusion::DiscShape),
                Exclusion::DiscShape.to_string(),
            );
        }
        for (name, k) in self.keep_outs {
            let p = Vector2::new(u, v);
            if k.contains(&p) || k.boundary_distance(&p) <= self.r {
                return (
                    "keep-out-edge".into(),
                    format!(
                        "within a disc radius of keep-out '{name}': the disc may not grind into it"
                    ),
                );
            }
        }
        let cell = self
            .stops
            .iter()
            .min_by(|a, b| (a.lateral_m - u).abs().total_cmp(&(b.lateral_m - u).abs()))
            .zip(self.nearest_level(v))
            .and_then(|(s, l)| self.maps[l.config].nearest(u - s.lateral_m, v - l.base_v_m));
        match cell {
            Some(Cell::Excluded(e)) => (kebab(e), format!("{e} from the nearest placement")),
            Some(Cell::DirectionForbidden) => (
                "direction-forbidden".into(),
                "grinding in a required direction breaks the critical lines from the nearest placement".into(),
            ),
            _ => (
                "outside-regions".into(),
                "beyond every placement's workable rectangle".into(),
            ),
        }
    }

    fn nearest_level(&self, v: f64) -> Option<&Level> {
        let dist = |l: &Level| (l.slab_v[0] - v).max(v - l.slab_v[1]).max(0.0);
        self.levels
            .iter()
            .min_by(|a, b| dist(a).total_cmp(&dist(b)))
    }

    /// Where (u, v) lies, in words.
    pub(crate) fn zone(&self, u: f64, v: f64) -> &'static str {
        if self.kind != SurfaceKind::Wall {
            let edge = u.min(self.width_m - u).min(v).min(self.height_m - v);
            return match (edge < 0.25, self.kind) {
                (true, SurfaceKind::Floor) => "next to the edges",
                (false, SurfaceKind::Floor) => "on the floor",
                (true, _) => "next to the walls",
                (false, _) => "on the ceiling",
            };
        }
        if v < 0.25 {
            "next to the floor"
        } else if v > self.height_m - 0.25 {
            "next to the ceiling"
        } else {
            "on the wall"
        }
    }

    /// The left-out entries, largest first.
    pub(crate) fn entries(&self) -> Vec<LeftOut> {
        let ras = self.raster;
        let area = ras.cell * ras.cell;
        let mut groups: BTreeMap<(String, String, &'static str), LeftOut> = BTreeMap::new();
        for j in 0..ras.nv {
            for i in 0..ras.nu {
                if !ras.missed(j * ras.nu + i) {
                    continue;
                }
                let (u, v) = ras.centre(i, j);
                let (reason, detail) = self.reason(u, v);
                let zone = self.zone(u, v);
                let half = ras.cell / 2.0;
                let e = groups
                    .entry((reason.clone(), detail.clone(), zone))
                    .or_insert_with(|| LeftOut {
                        reason,
                        detail: format!("{detail} ({zone})"),
                        area_m2: 0.0,
                        bbox: Rect::new([u - half, u + half], [v - half, v + half]),
                    });
                e.area_m2 += area;
                e.bbox.u = [e.bbox.u[0].min(u - half), e.bbox.u[1].max(u + half)];
                e.bbox.v = [e.bbox.v[0].min(v - half), e.bbox.v[1].max(v + half)];
            }
        }
        let mut out: Vec<LeftOut> = groups.into_values().collect();
        out.sort_by(|a, b| b.area_m2.total_cmp(&a.area_m2));
        out
    }
}
