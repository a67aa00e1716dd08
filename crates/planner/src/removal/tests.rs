//! The removal map against hand-solved passes (docs/removal.md's formulas).

use super::*;

const R: f64 = 0.1;
const V: f64 = 0.25;

fn sample(t: f64, u: f64, v: f64, sd: f64) -> Sample {
    Sample::tool_motion(t, [u, v, 0.0], sd, true)
}

/// A straight pass along u at height `v`, speed `speed`, from u = −0.5 to 0.5 in 1 mm
/// samples.
fn pass(v: f64, speed: f64, t0: f64) -> Vec<Sample> {
    (0..=1000)
        .map(|k| {
            let u = -0.5 + k as f64 * 0.001;
            sample(t0 + k as f64 * 0.001 / speed, u, v, speed)
        })
        .collect()
}

fn uv(p: &[f64; 3]) -> Vector2<f64> {
    Vector2::new(p[0], p[1])
}

fn tool(influence: Influence) -> RemovalTool {
    RemovalTool {
        r: R,
        v_ref: V,
        influence,
    }
}

fn grid_with(samples: &[Sample], influence: Influence) -> (RemovalGrid, Vec<f64>) {
    let mut g = RemovalGrid::new(Vector2::new(-0.3, -0.15), Vector2::new(0.3, 0.35), 0.005);
    g.add_samples(samples, uv, &tool(influence));
    let removal = g.removal();
    (g, removal)
}

/// The removal at the cell containing (u, v).
fn at(g: &RemovalGrid, removal: &[f64], u: f64, v: f64) -> f64 {
    let i = ((u - g.origin.x) / g.cell) as usize;
    let j = ((v - g.origin.y) / g.cell) as usize;
    removal[j * g.nx + i]
}

#[test]
fn one_pass_at_the_speed_limit_gives_the_chord_profile() {
    let (g, removal) = grid_with(&pass(0.0, V, 0.0), Influence::Uniform);
    for k in 0..20 {
        // cell centres at v = ±0.0025, ±0.0075, …
        let y = 0.0025 + 0.005 * k as f64;
        let expected = (1.0 - (y / R).powi(2)).sqrt();
        let got = at(&g, &removal, 0.0, y);
        // the midpoint rule resolves the chord to one 1 mm step at each end
        assert!(
            (got - expected).abs() <= 0.002 / (2.0 * R) + 1e-12,
            "y = {y}: {got} vs {expected}"
        );
    }
    assert_eq!(at(&g, &removal, 0.0, 0.1025), 0.0);
}

#[test]
fn removal_scales_with_time_under_the_disc() {
    let (g, removal) = grid_with(&pass(0.0, V / 2.0, 0.0), Influence::Uniform);
    assert!(
        (at(&g, &removal, 0.0, 0.0025) - 2.0 * (1.0f64 - 0.025f64.powi(2)).sqrt()).abs() < 0.02
    );
    // A rest of 0.4 s at one point adds 0.4 / (2r/V) = 0.5 under the whole disc.
    let rest = [sample(0.0, 0.0, 0.0, 0.0), sample(0.4, 0.0, 0.0, 0.0)];
    let (g, removal) = grid_with(&rest, Influence::Uniform);
    assert!((at(&g, &removal, 0.05, 0.05) - 0.5).abs() < 1e-12);
    assert_eq!(at(&g, &removal, 0.08, 0.08), 0.0);
}

#[test]
fn accelerating_segments_split_their_time_by_the_constant_acceleration_law() {
    // From rest to v over L: half the length takes 1/√2 of the time.
    let f = time_fraction(0.0, 1.0, 0.25);
    assert!((f - 0.5).abs() < 1e-12);
    assert!((time_fraction(1.0, 1.0, 0.3) - 0.3).abs() < 1e-12);
}

#[test]
fn two_passes_add_at_the_seam() {
    let d = 0.16;
    let mut s = pass(0.0, V, 0.0);
    s.push(Sample {
        contact: false, // lifted off between the passes
        ..sample(5.0, 0.5, 0.0, 0.0)
    });
    s.extend(pass(d, V, 10.0).into_iter().map(|p| Sample {
        contact: p.t > 10.0,
        ..p
    }));
    let (g, removal) = grid_with(&s, Influence::Uniform);
    let y = 0.0775; // a cell centre 2.5 mm below the seam
    let expected = (1.0 - (y / R).powi(2)).sqrt() + (1.0 - ((d - y) / R).powi(2)).sqrt();
    assert!((at(&g, &removal, 0.0, y) - expected).abs() < 0.02);
}

#[test]
fn prestons_pass_has_the_uniform_mean_over_its_width() {
    let (g, removal) = grid_with(&pass(0.0, V, 0.0), Influence::Preston);
    // Centre line: (3V/4r²)·(1/V)·∫|x|dx over [−r, r] = 3/4.
    assert!((at(&g, &removal, 0.0, 0.0025) - 0.75).abs() < 0.01);
    let mean: f64 = (0..40)
        .map(|k| at(&g, &removal, 0.0, -0.0975 + 0.005 * k as f64))
        .sum::<f64>()
        / 40.0;
    assert!((mean - std::f64::consts::FRAC_PI_4).abs() < 0.01, "{mean}");
}

#[test]
fn the_summary_counts_the_regions_cells_and_outlines_its_pieces() {
    let (g, _) = grid_with(&pass(0.0, V, 0.0), Influence::Uniform);
    let samples = pass(0.0, V, 0.0);
    let in_region = |p: &Vector2<f64>| p.x.abs() < 0.2 && p.y.abs() < 0.1;
    let ctx = RemovalContext {
        min: 0.75,
        max: 1.5,
        in_region: &in_region,
        uncovered: &[],
        samples: &samples,
        to_uv: &uv,
        tool: tool(Influence::Uniform),
    };
    let s = g.summarize(&ctx);
    assert!((s.region_m2 - 0.4 * 0.2).abs() < 1e-9);
    // Cleared where √(1 − (y/r)²) ≥ 0.75: |y| ≤ 0.0661 m, 13 rows of cells each side.
    assert!((s.cleared_m2 - 0.4 * 0.13).abs() < 1e-9, "{}", s.cleared_m2);
    assert!((s.under_m2 - 0.4 * 0.07).abs() < 1e-9);
    assert_eq!(s.untouched_m2, 0.0);
    assert_eq!(s.over_m2, 0.0);
    // Two under strips along the edges, each a 0.4 × 0.035 rectangle.
    assert_eq!(s.pieces.len(), 2);
    for p in &s.pieces {
        assert_eq!(p.kind, PieceKind::Under);
        assert_eq!(p.rings.len(), 1);
        assert_eq!(p.rings[0].len(), 4);
        assert!((p.boundary_m() - 2.0 * (0.4 + 0.035)).abs() < 1e-9);
        assert!(p.reason.contains("edge"), "{}", p.reason);
    }
}

#[test]
fn outlines_of_an_l_and_a_ring() {
    // An L of three cells in a 3 × 3 raster.
    let l = outline::rings(&[0, 1, 3], 3, 3);
    assert_eq!(l.len(), 1);
    assert_eq!(l[0].len(), 6);
    assert_eq!(outline::area2(&l[0]), 6);
    // Eight cells around a hole.
    let ring: Vec<usize> = (0..9).filter(|&c| c != 4).collect();
    let r = outline::rings(&ring, 3, 3);
    assert_eq!(r.len(), 2);
    assert_eq!(outline::area2(&r[0]), 18);
    assert_eq!(outline::area2(&r[1]), -2);
}
