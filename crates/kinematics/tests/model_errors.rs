//! Malformed URDFs give one clear error naming the file and the element.
mod common;
use common::HAND_URDF;
use kinematics::Robot;

fn err(text: &str, tool: &str) -> String {
    Robot::from_urdf_str(text, "bad.urdf", tool)
        .expect_err("must be refused")
        .to_string()
}

#[test]
fn unknown_parent_is_named() {
    let text = HAND_URDF.replace(r#"<parent link="l2"/>"#, r#"<parent link="ghost"/>"#);
    let e = err(&text, "tool");
    assert!(e.starts_with("bad.urdf: joint 'pitch'"), "{e}");
    assert!(e.contains("'ghost'"), "{e}");
}

#[test]
fn tree_is_refused() {
    let text = HAND_URDF.replace(
        "<link name=\"tool\"/>",
        "<link name=\"tool\"/><link name=\"extra\"/><joint name=\"branch\" type=\"fixed\"><parent link=\"l1\"/><child link=\"extra\"/></joint>",
    );
    let e = err(&text, "tool");
    assert!(e.contains("link 'l1'") && e.contains("serial chain"), "{e}");
}

#[test]
fn nan_origin_is_refused() {
    let text = HAND_URDF.replace(r#"<origin xyz="0.5 0 0"/>"#, r#"<origin xyz="0.5 NaN 0"/>"#);
    let e = err(&text, "tool");
    assert!(
        e.contains("joint 'pitch' <origin> xyz") && e.contains("non-finite"),
        "{e}"
    );
}

#[test]
fn missing_tool_frame_is_refused() {
    let e = err(HAND_URDF, "disc");
    assert!(e.contains("link 'disc'") && e.contains("tool frame"), "{e}");
}

#[test]
fn bad_limits_and_xml_are_refused() {
    let text = HAND_URDF.replace(
        r#"lower="-3" upper="3" effort="1" velocity="1.5"/></joint>
  <joint name="tool_joint""#,
        r#"lower="3" upper="-3" effort="1" velocity="1.5"/></joint>
  <joint name="tool_joint""#,
    );
    let e = err(&text, "tool");
    assert!(e.contains("joint 'pitch' <limit>"), "{e}");
    let e = err("<robot name='x'><link name='a'>", "tool");
    assert!(e.starts_with("bad.urdf: malformed URDF"), "{e}");
    let e = err(
        &HAND_URDF.replace("<mass value=\"3\"/>", "<mass value=\"-3\"/>"),
        "tool",
    );
    assert!(e.contains("link 'l2' <inertial> <mass>"), "{e}");
}

#[test]
fn xml_that_crashes_the_urdf_parser_is_an_error() {
    // Found by the `urdf` fuzz target: RustyXML (under urdf-rs) panics formatting an element
    // whose attribute namespace has no prefix. Kept in fuzz/regressions/urdf/.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/regressions/urdf/rustyxml-namespace-panic.urdf");
    let text = String::from_utf8(std::fs::read(path).unwrap()).unwrap();
    let e = err(&text, "tool");
    assert!(
        e.starts_with("bad.urdf: ") && e.contains("XML parser failed"),
        "{e}"
    );
}

#[test]
fn sidecar_errors_say_sidecar_not_urdf() {
    let dir = std::env::temp_dir().join(format!("zmpath-sidecar-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("robot.yaml");
    std::fs::write(&path, "name: x\nurdf: x.urdf\ndisc_thickness: 0.01\n").unwrap();
    let e = match kinematics::RobotDescription::load(&path) {
        Ok(_) => panic!("an unknown field must be refused"),
        Err(e) => e.to_string(),
    };
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(e.contains("malformed robot sidecar"), "{e}");
    assert!(e.contains("disc_thickness") && !e.contains("URDF"), "{e}");
}
