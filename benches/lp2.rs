//! One x_range call, Seidel's exact LP against the ternary search + bisection it replaced, on
//! a seeded sequence of 64 sets of 32 rows drifting like the planner's from point to point:
//! with both bounds inside the feasible range (the planner's case at every point of the
//! bundled examples) and with both outside it (both ends are LP vertices).
#![allow(missing_docs)] // criterion_group! makes a public fn that cannot carry a doc comment
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use planner::lp2::{x_range, x_range_warm, Row2, Warm};
use rand::{Rng, SeedableRng};

#[path = "../crates/planner/tests/lp2_sets/mod.rs"]
mod lp2_sets;

/// The drifting sets with their feasible ranges.
fn sequence() -> Vec<(Vec<Row2>, (f64, f64))> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let mut rows = lp2_sets::centred_rows(&mut rng, 30);
    let mut out = Vec::new();
    while out.len() < 64 {
        for row in rows.iter_mut() {
            row.alpha += rng.gen_range(-0.005..0.005);
            row.beta += rng.gen_range(-0.005..0.005);
        }
        if let Some(range) = lp2_sets::bisection_x_range(&rows, -10.0, 10.0) {
            out.push((rows.clone(), range));
        }
    }
    out
}

type Solver = fn(&[Row2], f64, f64, &mut Warm) -> Option<(f64, f64)>;

fn bench(c: &mut Criterion) {
    let sets = sequence();
    let mut group = c.benchmark_group("lp2_x_range_64_sets");
    let solvers: [(&str, Solver); 3] = [
        ("seidel_warm", |rows, lo, hi, warm| {
            x_range_warm(rows, lo, hi, warm).map(|(lo, hi)| (lo.x, hi.x))
        }),
        ("seidel_cold", |rows, lo, hi, _| x_range(rows, lo, hi)),
        ("bisection", |rows, lo, hi, _| {
            lp2_sets::bisection_x_range(rows, lo, hi)
        }),
    ];
    for (kind, inside) in [("bounds_feasible", true), ("bounds_cut", false)] {
        let boxes: Vec<(f64, f64)> = sets
            .iter()
            .map(|(_, (l, h))| {
                if inside {
                    (l + 0.1 * (h - l), h - 0.1 * (h - l))
                } else {
                    (l - 1.0, h + 1.0)
                }
            })
            .collect();
        for (name, solve) in solvers {
            group.bench_function(format!("{kind}/{name}"), |b| {
                let mut warm = Warm::default();
                b.iter(|| {
                    for ((rows, _), (lo, hi)) in sets.iter().zip(&boxes) {
                        black_box(solve(black_box(rows), *lo, *hi, &mut warm));
                    }
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
