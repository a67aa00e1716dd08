//! The time scaling's exact 2-variable LP (Seidel's algorithm) against an interior-point LP
//! solver (clarabel) on random constraint sets like the planner's, and on degenerate,
//! parallel, infeasible and unbounded ones.
mod lp2_sets;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use lp2_sets::{family, feasible_end, random_rows, FAMILIES};
use planner::lp2::{x_range, Row2};
use rand::{Rng, SeedableRng};

/// Sets whose feasibility margin (below) is within this of 0 are near-degenerate: either
/// answer is right to within clarabel's own accuracy (1e-10 gaps), so only the ends' values
/// and feasibility are checked there, not which answer.
const MARGIN: f64 = 1e-7;
/// Agreement of the ends with clarabel's (its tolerances are 1e-10; the ends are at most of
/// order 10, and a flat-topped set leaves clarabel's x less sharp than its objective).
const AGREE: f64 = 1e-6;

/// max over (u, x, τ) of cᵀ(u, x, τ) s.t. rows (each given its τ coefficient) ≤ b, by clarabel:
/// `Some(solution)` when solved, `None` when infeasible or failed.
fn clarabel_lp(a: &[[f64; 3]], b: &[f64], c: [f64; 3]) -> Option<[f64; 3]> {
    let dense: Vec<Vec<f64>> = a.iter().map(|r| r.to_vec()).collect();
    let a_csc = CscMatrix::from(&dense);
    let p = CscMatrix::zeros((3, 3));
    let q = [-c[0], -c[1], -c[2]];
    let cones = [SupportedConeT::NonnegativeConeT(a.len())];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a_csc, b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = &solver.solution.x;
            Some([x[0], x[1], x[2]])
        }
        _ => None,
    }
}

/// The rows and the box x_min ≤ x ≤ x_max as (u, x, τ) rows, τ with coefficient `tau`
/// times each row's normal length.
fn lp_rows(rows: &[Row2], x_min: f64, x_max: f64, tau: f64) -> (Vec<[f64; 3]>, Vec<f64>) {
    let mut a: Vec<[f64; 3]> = rows
        .iter()
        .map(|r| [r.alpha, r.beta, tau * r.alpha.hypot(r.beta)])
        .collect();
    let mut b: Vec<f64> = rows.iter().map(|r| r.r).collect();
    a.push([0.0, 1.0, tau]);
    b.push(x_max);
    a.push([0.0, -1.0, tau]);
    b.push(-x_min);
    (a, b)
}

/// max (sign = 1) or min (sign = −1) of x subject to the rows and the box, by clarabel.
fn clarabel_x(rows: &[Row2], x_min: f64, x_max: f64, sign: f64) -> Option<f64> {
    let (mut a, mut b) = lp_rows(rows, x_min, x_max, 0.0);
    // τ is not used: pin it.
    a.push([0.0, 0.0, 1.0]);
    b.push(0.0);
    clarabel_lp(&a, &b, [0.0, sign, 0.0]).map(|z| z[1])
}

/// Feasibility margin: the largest τ ≤ 1 such that every row and bound still holds moved in
/// by τ along its unit normal (> 0: a disc of radius τ fits; < 0: infeasible by that much).
fn margin(rows: &[Row2], x_min: f64, x_max: f64) -> f64 {
    let (mut a, mut b) = lp_rows(rows, x_min, x_max, 1.0);
    a.push([0.0, 0.0, 1.0]);
    b.push(1.0);
    clarabel_lp(&a, &b, [0.0, 0.0, 1.0]).map_or(f64::NAN, |z| z[2])
}

#[derive(Default, Debug)]
struct Tally {
    agreed: usize,
    infeasible: usize,
    near_degenerate: usize,
}

/// Checks one set against clarabel; panics with the set on a disagreement.
fn check(rows: &[Row2], x_min: f64, x_max: f64, tally: &mut Tally) {
    let ours = x_range(rows, x_min, x_max);
    let m = margin(rows, x_min, x_max);
    assert!(m.is_finite(), "margin LP failed for {rows:?}");
    if let Some((l, h)) = ours {
        assert!(
            x_min <= l && l <= h && h <= x_max,
            "[{l}, {h}] outside [{x_min}, {x_max}]"
        );
        assert!(
            feasible_end(rows, l) && feasible_end(rows, h),
            "ends [{l}, {h}] not feasible for {rows:?}"
        );
    }
    if m < -MARGIN {
        assert!(
            ours.is_none(),
            "clarabel: infeasible by {m}; ours {ours:?} for {rows:?}"
        );
        tally.infeasible += 1;
        return;
    }
    if m <= MARGIN {
        tally.near_degenerate += 1;
    }
    let (Some((l, h)), Some(ch), Some(cl)) = (
        ours,
        clarabel_x(rows, x_min, x_max, 1.0),
        clarabel_x(rows, x_min, x_max, -1.0),
    ) else {
        assert!(
            m <= MARGIN,
            "margin {m} but ours {ours:?}, or clarabel failed, for {rows:?}"
        );
        return;
    };
    assert!(
        (h - ch).abs() < AGREE && (l - cl).abs() < AGREE,
        "ours [{l}, {h}] vs clarabel [{cl}, {ch}] (margin {m}) for {rows:?}"
    );
    if m > MARGIN {
        tally.agreed += 1;
    }
}

#[test]
fn x_range_matches_clarabel() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let mut tally = Tally::default();
    for _ in 0..300 {
        check(&random_rows(&mut rng, 8), 0.0, 5.0, &mut tally);
    }
    println!("{tally:?}");
    assert!(
        tally.agreed > 100 && tally.infeasible > 10,
        "{tally:?}: too few of each kind"
    );
}

/// Every family (random, duplicated rows, rows through one vertex, parallel and antiparallel
/// rows, u unbounded with x clipped by the box), at several sizes and boxes.
#[test]
fn every_family_matches_clarabel() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(12);
    for (k, name) in FAMILIES.iter().enumerate() {
        let mut tally = Tally::default();
        for _ in 0..400 {
            let n = rng.gen_range(1..30);
            let rows = family(k, &mut rng, n);
            let x_min = if rng.gen_bool(0.3) {
                rng.gen_range(0.0..2.0)
            } else {
                0.0
            };
            check(&rows, x_min, x_min + rng.gen_range(0.0..5.0), &mut tally);
        }
        println!("{name}: {tally:?}");
        assert!(tally.agreed > 50, "{name}: {tally:?}: too few feasible");
        if *name != "unbounded" {
            assert!(
                tally.infeasible > 10,
                "{name}: {tally:?}: too few infeasible"
            );
        }
    }
}
