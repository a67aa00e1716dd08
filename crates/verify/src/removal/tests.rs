//! Verify's raster against hand-solved passes (spec §7c): the chord profile of one pass,
//! Preston's profile and mean, a rest's spot, a pass that slows down, the classes.

use super::*;

const R: f64 = 0.1;
const V: f64 = 0.25;

fn sample(t: f64, u: f64, v: f64, sd: f64, contact: bool) -> Sample {
    Sample::tool_motion(t, [u, v, 0.0], sd, contact)
}

/// A straight pass along u at height `v` from u = −0.5 to 0.5 at constant `speed`, in
/// samples `step` apart.
fn pass(v: f64, speed: f64, step: f64) -> Vec<Sample> {
    let n = (1.0 / step).round() as usize;
    (0..=n)
        .map(|k| {
            sample(
                k as f64 * step / speed,
                -0.5 + k as f64 * step,
                v,
                speed,
                true,
            )
        })
        .collect()
}

fn uv(p: &[f64; 3]) -> [f64; 2] {
    [p[0], p[1]]
}

fn tool(influence: Influence) -> Tool {
    Tool {
        radius_m: R,
        reference_speed_m_s: V,
        influence,
    }
}

fn raster_of_samples(samples: &[Sample], influence: Influence) -> Raster {
    let mut g = Raster::new([-0.3, -0.15, 0.3, 0.35], 0.005).unwrap();
    g.add_contact_motion(samples, &uv, &tool(influence));
    g
}

/// Cell (i, j) holding the point (u, v) of the test raster.
fn cell_at(u: f64, v: f64) -> (usize, usize) {
    (((u + 0.3) / 0.005) as usize, ((v + 0.15) / 0.005) as usize)
}

#[test]
fn one_pass_at_the_speed_limit_gives_the_chord_profile() {
    // Coarse samples (1 cm) and fine ones give the same: the chord times are exact.
    for step in [0.001, 0.01] {
        let g = raster_of_samples(&pass(0.0, V, step), Influence::Uniform);
        for k in 0..20 {
            let y = 0.0025 + 0.005 * k as f64;
            let (i, j) = cell_at(0.0, y);
            let want = (1.0 - (y / R).powi(2)).sqrt();
            assert!(
                (g.removal(i, j) - want).abs() < 1e-9,
                "y = {y}: {}",
                g.removal(i, j)
            );
            assert!(g.touched(i, j));
        }
        let (i, j) = cell_at(0.0, 0.1025);
        assert!(!g.touched(i, j) && g.removal(i, j) == 0.0);
    }
}

#[test]
fn preston_gives_its_profile_and_the_uniform_mean() {
    let g = raster_of_samples(&pass(0.0, V, 0.002), Influence::Preston);
    let mut sum = 0.0;
    for k in 0..20 {
        let y: f64 = 0.0025 + 0.005 * k as f64;
        let (i, j) = cell_at(0.0, y);
        // (3/(4r²))·∫ √(x² + y²) dx over the chord, x = ±w.
        let w = (R * R - y * y).sqrt();
        let want = 3.0 / (4.0 * R * R) * (w * R + y * y * ((w + R) / y).ln());
        assert!(
            (g.removal(i, j) - want).abs() < 1e-6,
            "y = {y}: {} vs {want}",
            g.removal(i, j)
        );
        sum += g.removal(i, j);
    }
    // The mean over the swept width is π/4 (to the 5 mm rows' midpoint rule).
    assert!(
        (sum / 20.0 - std::f64::consts::FRAC_PI_4).abs() < 2e-3,
        "{}",
        sum / 20.0
    );
}

#[test]
fn a_rest_grinds_a_disc_sized_spot() {
    // 0.8 s at rest: 0.8 / (2r/V) = 1.0 nominal passes under the whole disc.
    let rest = [
        sample(0.0, 0.0, 0.1, 0.0, true),
        sample(0.8, 0.0, 0.1, 0.0, true),
    ];
    let g = raster_of_samples(&rest, Influence::Uniform);
    let (i, j) = cell_at(0.05, 0.13);
    assert!((g.removal(i, j) - 1.0).abs() < 1e-12);
    let (i, j) = cell_at(0.09, 0.19);
    assert!(g.removal(i, j) == 0.0 && !g.touched(i, j));
    assert!((g.contact_time_s() - 0.8).abs() < 1e-15);
    // Preston: ρ at the cell times the rest.
    let g = raster_of_samples(&rest, Influence::Preston);
    let (i, j) = cell_at(0.05, 0.13);
    let c = g.centre(i, j);
    let rho = c[0].hypot(c[1] - 0.1);
    assert!((g.removal(i, j) - 0.8 * rho * 3.0 * V / (4.0 * R * R)).abs() < 1e-12);
}

#[test]
fn a_pass_that_brakes_to_rest_dwells_by_the_time_law() {
    // From 0.25 m/s to rest over 0.1 m (s̈ = −0.3125 m/s²) in one segment: the centre of
    // the disc's end position spends ∫ from the point 0.1 m before the end.
    let brake = [
        sample(0.0, -0.1, 0.0, V, true),
        sample(0.8, 0.0, 0.0, 0.0, true),
    ];
    let g = raster_of_samples(&brake, Influence::Uniform);
    // A cell at u = −0.0475 near the centre line is under the disc for the whole segment.
    let (i, j) = cell_at(-0.0475, 0.0025);
    let c = g.centre(i, j);
    assert!(((c[0] + 0.0475).abs() + (c[1] - 0.0025).abs()) < 1e-12);
    assert!((g.removal(i, j) - 0.8 * V / (2.0 * R)).abs() < 1e-12);
    // A cell at u = −0.1975, v = 0.0025 is under it from the start until the disc centre
    // has moved past u = −0.1975 + √(r² − 0.0025²); s(τ) = 0.25τ − 0.15625τ².
    let (i, j) = cell_at(-0.1975, 0.0025);
    let reach = -0.1975 + (R * R - 0.0025f64.powi(2)).sqrt() + 0.1;
    let tau = (0.25 - (0.0625 - 4.0 * 0.15625 * reach).sqrt()) / (2.0 * 0.15625);
    assert!(
        (g.removal(i, j) - tau * V / (2.0 * R)).abs() < 1e-9,
        "{}",
        g.removal(i, j)
    );
}

#[test]
fn motion_out_of_contact_or_out_of_the_raster_removes_nothing() {
    let mut air = pass(0.0, V, 0.01);
    for s in air.iter_mut().step_by(2) {
        s.contact = false;
    }
    let g = raster_of_samples(&air, Influence::Uniform);
    let (nx, ny) = g.size();
    assert!((0..ny).all(|j| (0..nx).all(|i| !g.touched(i, j))));
    let far = [
        sample(0.0, 5.0, 5.0, V, true),
        sample(1.0, 5.25, 5.0, V, true),
    ];
    let g = raster_of_samples(&far, Influence::Preston);
    assert!((0..ny).all(|j| (0..nx).all(|i| !g.touched(i, j))));
}

#[test]
fn the_classes_count_the_region_cells_only() {
    // Two passes 0.16 m apart: seams ≈ 1.2, a band under 0.75 outside, untouched beyond.
    let mut samples = pass(0.0, V, 0.005);
    let t_end = samples.last().unwrap().t;
    samples.extend(pass(0.16, V, 0.005).into_iter().map(|mut s| {
        s.t += t_end + 1.0;
        s
    }));
    // Out of contact between them.
    let k = samples.len() / 2;
    samples[k - 1].contact = false;
    samples[k].contact = false;
    let g = raster_of_samples(&samples, Influence::Uniform);
    let region = Region {
        bounds: [-0.3, -0.15, 0.3, 0.35],
        outline: None,
        keep_outs: vec![],
    };
    let f = figures(&g, &region, Targets::default(), Influence::Uniform);
    assert!((f.region_m2 - 0.6 * 0.5).abs() < 1e-9);
    let sum = f.cleared_m2 + f.under_m2 + f.untouched_m2;
    assert!((sum - f.region_m2).abs() < 1e-9);
    // Cleared: |y| ≤ 0.66 r about each line (0.1323 m per pass band, 5 mm cells) plus the
    // seam between them; untouched: v below −0.1 and above 0.26.
    assert!(
        (f.untouched_m2 - 0.6 * (0.05 + 0.09)).abs() < 0.6 * 0.006,
        "{f:?}"
    );
    assert!(f.over_m2 == 0.0 && f.peak < 1.5 && f.peak > 1.0, "{f:?}");
    // Between the lines, 0.0825 from one and 0.0775 from the other: two chords.
    let (i, j) = cell_at(0.0, 0.0825);
    let want = (1.0 - 0.825f64.powi(2)).sqrt() + (1.0 - 0.775f64.powi(2)).sqrt();
    assert!(
        (g.removal(i, j) - want).abs() < 1e-9,
        "{} vs {want}",
        g.removal(i, j)
    );
    let tight = Targets {
        min: 0.75,
        max: 1.1,
    };
    assert!(figures(&g, &region, tight, Influence::Uniform).over_m2 > 0.0);
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    assert!(Raster::new([0.0, 0.0, f64::INFINITY, 1.0], 0.005).is_err());
    assert!(Raster::new([1.0, 0.0, 0.0, 1.0], 0.005).is_err());
    assert!(matches!(
        Raster::new([0.0, 0.0, 1e6, 1e6], 0.005),
        Err(RemovalError::TooLarge { .. })
    ));
    assert!(check_targets(Targets { min: 0.0, max: 1.0 }).is_err());
    assert!(check_targets(Targets { min: 1.0, max: 0.5 }).is_err());
    assert!(check_targets(Targets {
        min: f64::NAN,
        max: 1.0
    })
    .is_err());
}
