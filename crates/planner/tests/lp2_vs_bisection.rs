//! The exact LP (Seidel) against the solver it replaced (ternary search + bisection, kept in
//! `lp2_sets` as a reference) on seeded random sets of every family: an exact end is at
//! least as far out as a feasible one found by bisection, and still feasible.
mod lp2_sets;

use lp2_sets::{bisection_x_range, centred_rows, family, feasible_end, FAMILIES};
use planner::lp2::{u_interval, x_range, x_range_warm, Row2, Warm};
use rand::{Rng, SeedableRng};

/// Slack for "at least as far out": bisection's ends are feasible floats next to the exact
/// vertex; the exact vertex is rounded too, and may be settled inward by a few ε of the
/// range. Ends here are at most ~10.
const TOL: f64 = 1e-9;

#[test]
fn exact_ends_are_at_least_as_far_out_as_bisection() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(2024);
    for (k, name) in FAMILIES.iter().enumerate() {
        let (mut both, mut only_exact, mut neither, mut largest) = (0, 0, 0, 0.0f64);
        // Ends held to TOL only (no float-feasible x within TOL of the vertex).
        let mut thin = 0;
        for _ in 0..4000 {
            let n = rng.gen_range(1..40);
            let rows = family(k, &mut rng, n);
            let x_max = rng.gen_range(0.0..5.0);
            let old = bisection_x_range(&rows, 0.0, x_max);
            let ends = x_range_warm(&rows, 0.0, x_max, &mut Warm::default());
            if let Some((lo, hi)) = ends {
                assert!(lo.u == u_interval(&rows, lo.x) && hi.u == u_interval(&rows, hi.x));
                thin += usize::from(!lo.feasible()) + usize::from(!hi.feasible());
            }
            let new = ends.map(|(lo, hi)| (lo.x, hi.x));
            match (old, new) {
                (Some((l, h)), Some((nl, nh))) => {
                    assert!(
                        nh >= h - TOL && nl <= l + TOL,
                        "{name}: exact [{nl}, {nh}] inside bisection's [{l}, {h}] for {rows:?}"
                    );
                    largest = largest.max((nh - h).abs()).max((nl - l).abs());
                    both += 1;
                }
                (Some(old), None) => {
                    panic!("{name}: bisection found {old:?}, exact nothing, for {rows:?}")
                }
                // Bisection's ternary search can miss a set thinner than its last step.
                (None, Some(_)) => only_exact += 1,
                (None, None) => neither += 1,
            }
            if let Some((nl, nh)) = new {
                assert!(
                    feasible_end(&rows, nl) && feasible_end(&rows, nh),
                    "{name}: ends [{nl}, {nh}] not feasible for {rows:?}"
                );
            }
        }
        println!(
            "{name}: both {both}, only exact {only_exact}, neither {neither}, \
             largest |Δ end| {largest:.3e}, ends held to TOL only {thin}"
        );
        assert!(both > 300, "{name}: too few feasible sets");
    }
}

/// Along a path the rows drift slowly; warm starts (the last vertex's rows first) must give
/// what a cold start gives, to rounding (a different pair of rows through one vertex). The
/// rows drift around a drifting point they keep slack at, so the sets stay feasible.
#[test]
fn warm_starts_agree_with_cold_starts() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(77);
    let mut rows = centred_rows(&mut rng, 30);
    let mut warm = Warm::default();
    let (mut uc, mut xc) = (0.0, 2.0);
    let mut normals: Vec<(f64, f64, f64)> = (0..30)
        .map(|_| {
            (
                rng.gen_range(-1.0..1.0),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(0.0..1.0),
            )
        })
        .collect();
    for _ in 0..5000 {
        let mut drift = |v: f64, lo: f64, hi: f64| (v + rng.gen_range(-0.01..0.01)).clamp(lo, hi);
        uc = drift(uc, -5.0, 5.0);
        xc = drift(xc, 0.0, 5.0);
        for ((alpha, beta, slack), row) in normals.iter_mut().zip(rows.iter_mut()) {
            (*alpha, *beta, *slack) = (
                drift(*alpha, -1.0, 1.0),
                drift(*beta, -1.0, 1.0),
                drift(*slack, 0.0, 1.0),
            );
            *row = Row2 {
                alpha: *alpha,
                beta: *beta,
                r: *alpha * uc + *beta * xc + *slack,
            };
        }
        let cold = x_range(&rows, 0.0, 5.0);
        let hot = x_range_warm(&rows, 0.0, 5.0, &mut warm).map(|(lo, hi)| (lo.x, hi.x));
        let (Some((l, h)), Some((wl, wh))) = (cold, hot) else {
            panic!("a feasible set: cold {cold:?}, warm {hot:?} for {rows:?}");
        };
        assert!(
            (l - wl).abs() < TOL && (h - wh).abs() < TOL,
            "cold [{l}, {h}], warm [{wl}, {wh}] for {rows:?}"
        );
    }
}

/// The tolerances are relative: scaling each row by its own factor (10⁻³…10⁴, as the
/// planner's ZMP, torque and speed rows differ) leaves the answer as it was, to rounding.
#[test]
fn row_scaling_does_not_change_the_answer() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(9);
    for (k, name) in FAMILIES.iter().enumerate() {
        let mut flips = 0;
        for _ in 0..2000 {
            let n = rng.gen_range(1..40);
            let rows = family(k, &mut rng, n);
            let scaled: Vec<Row2> = rows
                .iter()
                .map(|row| {
                    let f = 10f64.powf(rng.gen_range(-3.0..4.0));
                    Row2 {
                        alpha: f * row.alpha,
                        beta: f * row.beta,
                        r: f * row.r,
                    }
                })
                .collect();
            match (x_range(&rows, 0.0, 5.0), x_range(&scaled, 0.0, 5.0)) {
                (Some((l, h)), Some((sl, sh))) => assert!(
                    (l - sl).abs() < TOL && (h - sh).abs() < TOL,
                    "{name}: [{l}, {h}] scaled to [{sl}, {sh}] for {rows:?}"
                ),
                (None, None) => {}
                _ => flips += 1,
            }
        }
        println!("{name}: feasibility changed by scaling in {flips} of 2000");
    }
}
