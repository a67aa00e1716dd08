//! Bad scenario values give an error naming the file, the field and the value.
mod common;
use common::scenario_err;

#[test]
fn out_of_range_values_name_their_field() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "normal_force_n: 80",
            "normal_force_n: -5",
            "process.normal_force_n",
        ),
        (
            "friction_coefficient: 0.3",
            "friction_coefficient: -0.1",
            "process.friction_coefficient",
        ),
        ("segment_m: 0.001", "segment_m: 0", "limits.segment_m"),
        ("segment_m: 0.001", "segment_m: .nan", "limits.segment_m"),
        (
            "critical_percent: 10 ",
            "critical_percent: 120 ",
            "limits.critical_percent",
        ),
        (
            "tool_speed_m_s: 0.25",
            "tool_speed_m_s: -1",
            "limits.tool_speed_m_s",
        ),
        ("slider_m: 1.675", "slider_m: 2.5", "placement.slider_m"),
        (
            "distance_m: 1.14",
            "distance_m: 0.2",
            "placement.distance_m",
        ),
        ("u_m: [-0.69, 0.69]", "u_m: [0.5, 0.5]", "region.u_m"),
        ("overlap_m: 0.04", "overlap_m: 0.3", "tool.overlap_m"),
        (
            "segment_m: 0.001",
            "segment_m: 0.001\n  clearance_m: -0.02",
            "limits.clearance_m",
        ),
        (
            "segment_m: 0.001",
            "segment_m: 0.001\n  contact_tolerance_m: 0.5",
            "limits.contact_tolerance_m",
        ),
        (
            "ceiling_height_m: 3.0",
            "ceiling_height_m: 3.0\n  side_walls_u_m: [1.0, -1.0]",
            "room.side_walls_u_m",
        ),
        (
            "ceiling_height_m: 3.0",
            "ceiling_height_m: 3.0\n  planes: [{name: pillar, point: [0.5, 0.5, 0], normal: [0, 0, 0]}]",
            "room.planes[0].normal",
        ),
        (
            "ceiling_height_m: 3.0",
            "ceiling_height_m: 3.0\n  planes: [{name: pillar, point: [0.5, 0, 0], normal: [1, 0, 0]}]",
            "room.planes[0]",
        ),
    ];
    for (from, to, field) in cases {
        let e = scenario_err("wall.yaml", &[(from, to)]);
        assert!(
            e.starts_with("bad.yaml: ") && e.contains(field),
            "{to}: {e}"
        );
    }
}

#[test]
fn surface_behind_the_robot_is_refused() {
    let e = scenario_err(
        "wall.yaml",
        &[("  kind: wall\n", "  kind: plane\n  point: [-1.0, 0.0, 0.0]\n  normal: [-1.0, 0.0, 0.0]\n  x_hint: [0.0, -1.0, 0.0]\n")],
    );
    assert!(e.contains("surface.normal") && e.contains("behind"), "{e}");
}

#[test]
fn zero_size_grid_and_unknown_fields_are_refused() {
    let e = scenario_err(
        "wall.yaml",
        &[(
            "stroke: vertical",
            "stroke: vertical\nmap:\n  grid:\n    rings: 0",
        )],
    );
    assert!(e.contains("map.grid"), "{e}");
    let e = scenario_err("wall.yaml", &[("mode: optimal", "mode: optimal\nspeed: 3")]);
    assert!(e.contains("unknown field `speed`"), "{e}");
    let e = scenario_err("wall.yaml", &[("mode: optimal", "mode: fastest")]);
    assert!(e.contains("fastest"), "{e}");
    let e = scenario_err("wall.yaml", &[("robot: ", "robot: missing/")]);
    assert!(e.contains("robot") && e.contains("cannot read"), "{e}");
}
