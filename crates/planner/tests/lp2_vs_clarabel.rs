//! The time scaling's closed-form 2-D feasibility solver against an interior-point LP solver
//! (clarabel) on random constraint sets like the planner's.
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use planner::lp2::{x_range, Row2};
use rand::{Rng, SeedableRng};

/// max (sign = 1) or min (sign = −1) of x subject to rows, by clarabel.
fn clarabel_x(rows: &[Row2], x_max: f64, sign: f64) -> Option<f64> {
    let mut a: Vec<[f64; 2]> = rows.iter().map(|r| [r.alpha, r.beta]).collect();
    let mut b: Vec<f64> = rows.iter().map(|r| r.r).collect();
    a.push([0.0, 1.0]);
    b.push(x_max);
    a.push([0.0, -1.0]);
    b.push(0.0);
    let m = a.len();
    let dense: Vec<Vec<f64>> = a.iter().map(|r| r.to_vec()).collect();
    let a_csc = CscMatrix::from(&dense);
    let p = CscMatrix::zeros((2, 2));
    let q = [0.0, -sign];
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a_csc, &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.x[1]),
        _ => None,
    }
}

#[test]
fn x_range_matches_clarabel() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let (mut agreed, mut both_infeasible) = (0, 0);
    for _ in 0..300 {
        // ZMP-like rows: a·u + b·x ≤ r, plus |u| ≤ 20 so the set is bounded.
        let mut rows: Vec<Row2> = (0..8)
            .map(|_| Row2 {
                alpha: rng.gen_range(-1.0..1.0),
                beta: rng.gen_range(-1.0..1.0),
                r: rng.gen_range(-0.2..1.0),
            })
            .collect();
        rows.push(Row2 {
            alpha: 1.0,
            beta: 0.0,
            r: 20.0,
        });
        rows.push(Row2 {
            alpha: -1.0,
            beta: 0.0,
            r: 20.0,
        });
        let x_max = 5.0;
        let ours = x_range(&rows, 0.0, x_max);
        let hi = clarabel_x(&rows, x_max, 1.0);
        let lo = clarabel_x(&rows, x_max, -1.0);
        match (ours, hi, lo) {
            (Some((l, h)), Some(ch), Some(cl)) => {
                assert!(
                    (h - ch).abs() < 1e-6 && (l - cl).abs() < 1e-6,
                    "ours [{l}, {h}] vs clarabel [{cl}, {ch}] for {rows:?}"
                );
                agreed += 1;
            }
            (None, None, _) => both_infeasible += 1,
            other => panic!("disagreement on feasibility: {other:?} for {rows:?}"),
        }
    }
    println!("agreed {agreed}, both infeasible {both_infeasible}");
    assert!(
        agreed > 100 && both_infeasible > 10,
        "agreed {agreed}, both infeasible {both_infeasible}"
    );
}
