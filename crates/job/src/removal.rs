//! What the whole job removes (docs/removal.md): one removal map over the surface on the
//! coverage raster's cells, every placement's contact motion added in the job's coordinates
//! (where placements overlap, their removals add), and the figures over the clearable area.
//! The planner's summary names each piece's reason; an uncleared piece mostly where the job
//! leaves the surface out gets the job's reason instead (the left-out entries'), and an
//! over-ground piece says how much of it is over-ground only because placements overlap,
//! and which.

use std::collections::BTreeMap;

use nalgebra::Vector2;
use plan_format::removal::{PieceKind, RemovalPiece, RemovalSummary};
use plan_format::{Exclusion, Uncovered};
use planner::removal::{RemovalContext, RemovalGrid, RemovalTool};
use planner::{Plan, RemovalTargets, Sample};

use crate::coverage::{surface_uv, Raster};
use crate::leftout::{kebab, Context};

/// One placement's plan and where its surface coordinates sit in the job's.
pub(crate) struct Placed<'a> {
    pub index: usize,
    pub plan: &'a Plan,
    /// Added to the plan's surface coordinates gives the job's.
    pub offset: [f64; 2],
}

impl Placed<'_> {
    fn to_job(&self) -> impl Fn(&[f64; 3]) -> Vector2<f64> + '_ {
        let uv = surface_uv(self.plan);
        move |p| {
            let q = uv(p);
            Vector2::new(q[0] + self.offset[0], q[1] + self.offset[1])
        }
    }
}

/// A removal grid whose cells are exactly `ras`'s: the same origin, size and count.
pub(crate) fn grid_on(ras: &Raster) -> RemovalGrid {
    // The grid takes ⌈extent / cell⌉ cells; half a cell short of the raster's extent
    // rounds to its count whatever the floating-point error.
    let extent = |n: usize| (n as f64 - 0.5).max(0.5) * ras.cell;
    RemovalGrid::new(
        Vector2::zeros(),
        Vector2::new(extent(ras.nu), extent(ras.nv)),
        ras.cell,
    )
}

/// Share of an over-ground piece, over-ground only by the placements' sum, that its reason
/// mentions.
const MENTIONED_SHARE: f64 = 0.05;

/// The job's removal map on `ctx.raster`'s cells (cell (i, j) the raster's (i, j)) and its
/// figures over the clearable ones.
pub(crate) fn job_removal(
    placed: &[Placed],
    tool: RemovalTool,
    targets: RemovalTargets,
    ctx: &Context,
) -> (RemovalGrid, RemovalSummary) {
    let ras = ctx.raster;
    let mut grid = grid_on(ras);
    // The most any one placement removes in each cell: where only the sum is over the
    // maximum, the placements' overlap is why.
    let mut most_by_one = vec![0.0f64; ras.nu * ras.nv];
    for p in placed {
        grid.add_samples(&p.plan.samples, p.to_job(), &tool);
        let Some(window) = Window::around(p, tool.r, ras) else {
            continue;
        };
        let mut own = window.grid(ras.cell);
        own.add_samples(&p.plan.samples, p.to_job(), &tool);
        for (k, v) in own.removal().into_iter().enumerate() {
            let m = &mut most_by_one[window.raster_index(k, ras)];
            *m = m.max(v);
        }
    }
    let samples = samples_in_job_coordinates(placed);
    let uncovered = uncovered_in_job_coordinates(placed);
    let in_region = |p: &Vector2<f64>| clearable_at(ras, p);
    let to_uv = |p: &[f64; 3]| Vector2::new(p[0], p[1]);
    let mut summary = grid.summarize(&RemovalContext {
        min: targets.min,
        max: targets.max,
        in_region: &in_region,
        uncovered: &uncovered,
        samples: &samples,
        to_uv: &to_uv,
        tool,
    });
    let job = JobMap {
        removal: grid.removal(),
        most_by_one,
        max: targets.max,
        placed,
        r: tool.r,
        ctx,
    };
    for piece in &mut summary.pieces {
        let cells = piece_cells(piece, ras);
        piece.reason = job.reason(piece, &cells);
    }
    (grid, summary)
}

/// The raster cells a placement's disc can reach: the box around its contact positions
/// grown by the disc radius and a cell, clipped to the raster (cells `i0..i0 + ni`,
/// `j0..j0 + nj`). One placement's own removal is computed on it alone, not on the whole
/// surface.
struct Window {
    i0: usize,
    j0: usize,
    ni: usize,
    nj: usize,
}

impl Window {
    fn around(p: &Placed, r: f64, ras: &Raster) -> Option<Window> {
        let to_job = p.to_job();
        let (mut lo, mut hi) = (
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(f64::NEG_INFINITY),
        );
        for s in p.plan.samples.iter().filter(|s| s.contact) {
            let c = to_job(&s.tool_position);
            lo = lo.inf(&c);
            hi = hi.sup(&c);
        }
        if !(lo.x.is_finite() && hi.x.is_finite()) {
            return None;
        }
        let grow = r + ras.cell;
        let cell = |x: f64, n: usize| ((x / ras.cell).floor().max(0.0) as usize).min(n);
        let (i0, j0) = (cell(lo.x - grow, ras.nu), cell(lo.y - grow, ras.nv));
        let (i1, j1) = (
            cell(hi.x + grow, ras.nu.saturating_sub(1)) + 1,
            cell(hi.y + grow, ras.nv.saturating_sub(1)) + 1,
        );
        (i1 > i0 && j1 > j0).then_some(Window {
            i0,
            j0,
            ni: i1 - i0,
            nj: j1 - j0,
        })
    }

    /// A grid on exactly the window's raster cells (see [`grid_on`]).
    fn grid(&self, cell: f64) -> RemovalGrid {
        let corner = |i: usize, n: usize| (i as f64 * cell, (i as f64 + n as f64 - 0.5) * cell);
        let ((u0, u1), (v0, v1)) = (corner(self.i0, self.ni), corner(self.j0, self.nj));
        RemovalGrid::new(Vector2::new(u0, v0), Vector2::new(u1, v1), cell)
    }

    /// The raster's index of the window grid's cell `k`.
    fn raster_index(&self, k: usize, ras: &Raster) -> usize {
        (self.j0 + k / self.ni) * ras.nu + self.i0 + k % self.ni
    }
}

/// Whether the raster cell holding `p` is clearable (the grid asks at cell centres).
fn clearable_at(ras: &Raster, p: &Vector2<f64>) -> bool {
    let (i, j) = ((p.x / ras.cell).floor(), (p.y / ras.cell).floor());
    if i < 0.0 || j < 0.0 || i >= ras.nu as f64 || j >= ras.nv as f64 {
        return false;
    }
    ras.clearable[j as usize * ras.nu + i as usize]
}

/// Every placement's contact samples with the tool position replaced by its job
/// coordinates `[u, v, 0]`, one plan after the other, and one sample out of contact wherever
/// contact breaks (within a plan and between plans: no pass seems to run on from one into
/// the next). What the planner's reasons read of the motion; the air moves add nothing.
fn samples_in_job_coordinates(placed: &[Placed]) -> Vec<Sample> {
    let mut out: Vec<Sample> = Vec::new();
    for p in placed {
        let to_job = p.to_job();
        for s in &p.plan.samples {
            if !s.contact && out.last().is_none_or(|l| !l.contact) {
                continue;
            }
            let uv = to_job(&s.tool_position);
            let mut s = s.clone();
            s.tool_position = [uv.x, uv.y, 0.0];
            out.push(s);
        }
        if let Some(last) = out.last().filter(|l| l.contact) {
            let mut gap = last.clone();
            gap.contact = false;
            out.push(gap);
        }
    }
    out
}

/// Every placement's left-out stretches (those with a polygon), in job coordinates.
fn uncovered_in_job_coordinates(placed: &[Placed]) -> Vec<Uncovered> {
    let shift = |p: &[f64; 2], o: &[f64; 2]| [p[0] + o[0], p[1] + o[1]];
    placed
        .iter()
        .flat_map(|p| {
            p.plan
                .uncovered
                .iter()
                .filter(|u| u.polygon_uv.len() >= 3)
                .map(|u| Uncovered {
                    from_uv: shift(&u.from_uv, &p.offset),
                    to_uv: shift(&u.to_uv, &p.offset),
                    polygon_uv: u.polygon_uv.iter().map(|v| shift(v, &p.offset)).collect(),
                    ..u.clone()
                })
        })
        .collect()
}

/// The raster cells (row-major indices) a piece's rings enclose: its outline less its holes.
/// The rings run along cell edges, so a row of cell centres crosses only their vertical
/// edges, each at a cell boundary; between alternate crossings lie the piece's cells.
pub(crate) fn piece_cells(piece: &RemovalPiece, ras: &Raster) -> Vec<usize> {
    let index = |x: f64| (x / ras.cell).round() as i64;
    let mut crossings: BTreeMap<i64, Vec<i64>> = BTreeMap::new();
    for ring in &piece.rings {
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            let (ia, ja, jb) = (index(a[0]), index(a[1]), index(b[1]));
            if ia != index(b[0]) {
                continue;
            }
            for j in ja.min(jb)..ja.max(jb) {
                crossings.entry(j).or_default().push(ia);
            }
        }
    }
    let mut cells = Vec::new();
    for (j, mut xs) in crossings {
        if j < 0 || j >= ras.nv as i64 {
            continue;
        }
        xs.sort_unstable();
        for pair in xs.chunks_exact(2) {
            let (i0, i1) = (pair[0].max(0), pair[1].min(ras.nu as i64));
            cells.extend((i0..i1).map(|i| j as usize * ras.nu + i as usize));
        }
    }
    cells
}

/// What a piece's reason in the job is drawn from.
struct JobMap<'a> {
    /// The job's removal per cell.
    removal: Vec<f64>,
    /// The most one placement removes per cell.
    most_by_one: Vec<f64>,
    /// The most removal before a cell is over-ground.
    max: f64,
    placed: &'a [Placed<'a>],
    r: f64,
    ctx: &'a Context<'a>,
}

impl JobMap<'_> {
    fn centre(&self, k: usize) -> Vector2<f64> {
        let ras = self.ctx.raster;
        let (u, v) = ras.centre(k % ras.nu, k / ras.nu);
        Vector2::new(u, v)
    }

    /// The piece's reason in the job: an over-ground piece most of which no placement
    /// over-grinds alone is the placements' overlap (a smaller share of it is mentioned);
    /// under- and untouched pieces most of
    /// whose cells lie where the job leaves them out (outside every region, no plan, by a
    /// keep-out) say why, as the left-out entries do; the planner's reason otherwise.
    fn reason(&self, piece: &RemovalPiece, cells: &[usize]) -> String {
        match piece.kind {
            PieceKind::Over => self.over_reason(piece, cells),
            PieceKind::Under | PieceKind::Untouched => self.left_out_reason(piece, cells),
        }
    }

    fn over_reason(&self, piece: &RemovalPiece, cells: &[usize]) -> String {
        let by_sum: Vec<usize> = cells
            .iter()
            .copied()
            .filter(|&k| self.most_by_one[k] <= self.max)
            .collect();
        let most = |ks: &[usize]| {
            ks.iter()
                .copied()
                .max_by(|a, b| self.removal[*a].total_cmp(&self.removal[*b]))
        };
        let grinders = |k: usize| placements_over(self.placed, self.centre(k), self.r);
        let share = by_sum.len() as f64 / cells.len().max(1) as f64;
        match (most(&by_sum), most(cells)) {
            (Some(k), _) if share > 0.5 => format!(
                "placements {} overlap here: none grinds it past {} alone, together up to {:.2}",
                list(&grinders(k)),
                self.max,
                self.removal[k]
            ),
            (Some(k), _) if share >= MENTIONED_SHARE => format!(
                "{}; {:.0} % of it only where placements {} overlap",
                piece.reason,
                100.0 * share,
                list(&grinders(k))
            ),
            (_, Some(k)) => match grinders(k) {
                by if by.len() >= 2 => {
                    format!("{}; placements {} grind it", piece.reason, list(&by))
                }
                _ => piece.reason.clone(),
            },
            _ => piece.reason.clone(),
        }
    }

    fn left_out_reason(&self, piece: &RemovalPiece, cells: &[usize]) -> String {
        if piece.reason.starts_with("left out") {
            return piece.reason.clone();
        }
        let ctx = self.ctx;
        let disc_shape = kebab(Exclusion::DiscShape);
        let mut votes: BTreeMap<(String, &'static str), usize> = BTreeMap::new();
        let mut inside_regions = 0;
        for &k in cells {
            let c = self.centre(k);
            let (kind, detail) = ctx.reason(c.x, c.y);
            if kind == disc_shape {
                inside_regions += 1;
            } else {
                *votes.entry((detail, ctx.zone(c.x, c.y))).or_default() += 1;
            }
        }
        match votes.into_iter().max_by_key(|(_, n)| *n) {
            Some(((detail, zone), n)) if n > inside_regions => {
                format!("left out: {detail} ({zone})")
            }
            _ => piece.reason.clone(),
        }
    }
}

/// The placements whose disc passes over `at` in contact.
fn placements_over(placed: &[Placed], at: Vector2<f64>, r: f64) -> Vec<usize> {
    placed
        .iter()
        .filter(|p| {
            let to_job = p.to_job();
            p.plan
                .samples
                .iter()
                .any(|s| s.contact && (to_job(&s.tool_position) - at).norm() <= r)
        })
        .map(|p| p.index)
        .collect()
}

/// "0 and 3", "0, 1 and 3".
fn list(ix: &[usize]) -> String {
    let names: Vec<String> = ix.iter().map(usize::to_string).collect();
    match names.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} and {last}", rest.join(", ")),
        _ => names.join(""),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raster(nu: usize, nv: usize) -> Raster {
        Raster {
            cell: 0.005,
            nu,
            nv,
            clearable: vec![true; nu * nv],
            covered: vec![false; nu * nv],
        }
    }

    fn ring(pts: &[(i32, i32)]) -> Vec<[f64; 2]> {
        pts.iter()
            .map(|&(i, j)| [i as f64 * 0.005, j as f64 * 0.005])
            .collect()
    }

    #[test]
    fn a_pieces_cells_are_its_outline_less_its_holes() {
        let ras = raster(10, 10);
        // Cells 1..6 × 1..5 (25), less a hole at cells 2..4 × 2..3 (2).
        let piece = RemovalPiece {
            kind: PieceKind::Under,
            rings: vec![
                ring(&[(1, 1), (6, 1), (6, 6), (1, 6)]),
                ring(&[(2, 2), (2, 3), (4, 3), (4, 2)]),
            ],
            area_m2: 0.0,
            extreme: 0.0,
            reason: String::new(),
        };
        let cells = piece_cells(&piece, &ras);
        assert_eq!(cells.len(), 25 - 2);
        for (i, j) in [(1, 1), (5, 5), (4, 2), (1, 2)] {
            assert!(cells.contains(&(j * 10 + i)), "({i}, {j})");
        }
        for (i, j) in [(2, 2), (3, 2), (0, 0), (6, 1), (1, 6)] {
            assert!(!cells.contains(&(j * 10 + i)), "({i}, {j})");
        }
    }

    #[test]
    fn the_grid_has_the_rasters_cells() {
        for (nu, nv) in [(1, 1), (311, 197), (800, 520), (601, 481)] {
            let ras = raster(nu, nv);
            let g = grid_on(&ras);
            assert_eq!(g.removal().len(), nu * nv, "{nu} × {nv}");
            let (u, v) = ras.centre(nu - 1, nv - 1);
            assert!((g.centre(nu - 1, nv - 1) - Vector2::new(u, v)).norm() < 1e-12);
        }
    }

    #[test]
    fn a_windows_cells_are_the_rasters() {
        let ras = raster(300, 200);
        let w = Window {
            i0: 17,
            j0: 40,
            ni: 61,
            nj: 33,
        };
        let g = w.grid(ras.cell);
        assert_eq!(g.removal().len(), 61 * 33);
        for k in [0, 60, 61, 61 * 33 - 1, 500] {
            let c = g.centre(k % 61, k / 61);
            let r = w.raster_index(k, &ras);
            let (u, v) = ras.centre(r % ras.nu, r / ras.nu);
            assert!((c - Vector2::new(u, v)).norm() < 1e-12, "cell {k}");
        }
    }

    #[test]
    fn lists_read_as_words() {
        assert_eq!(list(&[2]), "2");
        assert_eq!(list(&[0, 3]), "0 and 3");
        assert_eq!(list(&[0, 1, 3]), "0, 1 and 3");
    }
}
