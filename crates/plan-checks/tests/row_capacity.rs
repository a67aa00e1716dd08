//! A support polygon with more edges than the ZMP rows hold is refused with a typed error
//! that names the scenario and the field, never planned with an edge silently left out.
mod common;

use std::path::Path;

/// A copy of the V1 sidecar whose support polygon is a regular `n`-gon about S (radius
/// 0.3 m, counter-clockwise), in a directory of its own; the scenario text pointing at it.
fn scenario_with_polygon(n: usize) -> (tempdir::Dir, String) {
    let dir = tempdir::Dir::new(&format!("row-capacity-{n}"));
    let root = common::root();
    let sidecar = std::fs::read_to_string(root.join("robots/v1.yaml")).unwrap();
    let urdf = root.join("robots/v1.urdf");
    let polygon: String = (0..n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            format!("  - [{:.6}, {:.6}]\n", 0.3 * a.cos(), 0.3 * a.sin())
        })
        .collect();
    let rect = "  - [0.35, 0.275]\n  - [-0.35, 0.275]\n  - [-0.35, -0.275]\n  - [0.35, -0.275]\n";
    assert!(sidecar.contains(rect), "the V1 sidecar's polygon changed");
    let sidecar = sidecar
        .replace(rect, &polygon)
        .replace("urdf: v1.urdf", &format!("urdf: {}", urdf.display()));
    let path = dir.0.join("robot.yaml");
    std::fs::write(&path, sidecar).unwrap();
    let text = common::example_text("ground.yaml", &[]).replace(
        &format!("robot: {}/robots/v1.yaml", root.display()),
        &format!("robot: {}", path.display()),
    );
    (dir, text)
}

mod tempdir {
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// A fresh directory under the system's temporary one, removed on drop. Tests run in
    /// parallel threads of one process, so the name carries a per-process counter too:
    /// two tests asking for the same polygon must not share (and delete) one directory.
    pub struct Dir(pub std::path::PathBuf);
    impl Dir {
        pub fn new(name: &str) -> Self {
            static NEXT: AtomicUsize = AtomicUsize::new(0);
            let k = NEXT.fetch_add(1, Ordering::Relaxed);
            let p = std::env::temp_dir().join(format!("zmpath-{name}-{}-{k}", std::process::id()));
            let _ = std::fs::remove_dir_all(&p);
            std::fs::create_dir_all(&p).unwrap();
            Dir(p)
        }
    }
    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

#[test]
fn too_many_polygon_edges_is_a_scenario_error() {
    let edges = zmp::polygon::MAX_EDGES;
    // At capacity the polygon is taken and every edge has its row.
    let (_dir, text) = scenario_with_polygon(edges);
    let sc = planner::Scenario::from_str(&text, Path::new("ok.yaml")).unwrap();
    assert_eq!(sc.model.polygon.edges().len(), edges);
    // One more is refused where the polygon is made, naming the file and the field.
    let (_dir, text) = scenario_with_polygon(edges + 1);
    let msg = match planner::Scenario::from_str(&text, Path::new("bad.yaml")) {
        Ok(_) => panic!("a {}-gon must be refused", edges + 1),
        Err(e) => e.to_string(),
    };
    assert!(msg.starts_with("bad.yaml: robot"), "{msg}");
    assert!(msg.contains("support polygon"), "{msg}");
    assert!(
        msg.contains(&format!("need {} rows", edges + 2))
            && msg.contains(&format!("holds {}", zmp::rows::MAX_ROWS)),
        "{msg}"
    );
}

#[test]
fn the_polygon_error_is_typed() {
    let n = zmp::polygon::MAX_EDGES + 1;
    let v: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            [a.cos(), a.sin()]
        })
        .collect();
    match zmp::SupportPolygon::new(&v) {
        Err(zmp::PolygonError::TooManyEdges(c)) => {
            assert_eq!((c.needed, c.capacity), (n + 1, zmp::rows::MAX_ROWS))
        }
        other => panic!("expected TooManyEdges, got {other:?}"),
    }
}

#[test]
fn every_edge_of_a_full_polygon_gets_its_row() {
    // The rows of a 16-gon at rest, no wrench: one row per edge plus N, and each edge row is
    // the edge's own condition nₑ·zmp ≤ k·hₑ (checked against the ZMP directly).
    let sc = {
        let (_dir, text) = scenario_with_polygon(zmp::polygon::MAX_EDGES);
        planner::Scenario::from_str(&text, Path::new("ok.yaml")).unwrap()
    };
    let robot = &sc.model.robot;
    let mut ws = kinematics::KinState::new(robot);
    let q = sc.model.home_q();
    let z = kinematics::JointVector::zeros();
    let w = zmp::Wrench::zero(nalgebra::Vector3::zeros());
    let condition = zmp::SupportCondition {
        polygon: &sc.model.polygon,
        line_percent: 10.0,
        min_normal_n: 1.0,
    };
    let rows = condition.rows(robot, &mut ws, &q, &z, &z, &w);
    assert_eq!(rows.as_slice().len(), zmp::polygon::MAX_EDGES + 1);
    let t = rows.terms_at(0.0, 0.0);
    let p = t.zmp().unwrap();
    for (row, (n, h, _)) in rows.edge_rows().iter().zip(sc.model.polygon.edges()) {
        let direct = (n.dot(&p) - 0.9 * h) * t.n;
        assert!((row.c - direct).abs() < 1e-9 * t.n, "{} vs {direct}", row.c);
    }
}
