//! Bad polygons in a job file are refused with the file, the field and the vertex.

use std::path::Path;

fn refused(from: &str, to: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("examples/jobs/stair-wall.yaml")).unwrap();
    assert!(text.contains(from), "no '{from}'");
    let text = text
        .replace(from, to)
        .replace("../../robots/", &format!("{}/robots/", root.display()));
    let dir = std::env::temp_dir().join(format!(
        "job-poly-{}-{}",
        std::process::id(),
        from.len() + to.len()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.yaml");
    std::fs::write(&path, text).unwrap();
    let e = job::Job::load(&path).map(|_| ()).unwrap_err().to_string();
    std::fs::remove_dir_all(&dir).ok();
    e
}

#[test]
fn bad_polygons_name_their_field_and_vertex() {
    let pipe = "[[3.0, 0.0], [3.06, 0.0], [2.2, 1.6], [2.14, 1.6]]";
    let cases = [
        (
            pipe,
            "[[3.0, 0.0], [3.06, 0.0], [.nan, 1.6], [2.14, 1.6]]",
            "keep_outs[0].polygon_m[2]: ",
        ),
        // A bow tie: the edge from vertex 2 crosses the one from vertex 0.
        (
            pipe,
            "[[3.0, 0.0], [3.06, 1.6], [3.06, 0.0], [3.0, 1.6]]",
            "keep_outs[0].polygon_m[2]: the edge from vertex 2",
        ),
        (
            pipe,
            "[[3.0, 0.0], [3.06, 0.0]]",
            "keep_outs[0].polygon_m: needs at least 3 vertices",
        ),
        (
            pipe,
            "[[3.0, 0.0], [4.5, 0.0], [2.2, 1.6]]",
            "keep_outs[0].polygon_m[1]: 4.5 is out of range",
        ),
        (
            "[4.0, 1.5], [1.6, 2.6]",
            "[4.0, 1.5], [1.6, 2.9]",
            "surface.outline_m[3]: 2.9 is out of range",
        ),
        (
            "  - name: socket\n    u_m: [3.5, 3.6]",
            "  - name: socket\n    polygon_m: [[0, 0], [1, 0], [1, 1]]\n    u_m: [3.5, 3.6]",
            "keep_outs[2].polygon_m: give either u_m and v_m or polygon_m, not both",
        ),
    ];
    for (from, to, want) in cases {
        let e = refused(from, to);
        assert!(
            e.contains("bad.yaml: ") && e.contains(want),
            "{to}: got '{e}', want '…{want}…'"
        );
    }
}
