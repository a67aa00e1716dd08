//! Helpers shared by the plan-log tests: plans of the bundled examples, temporary paths,
//! reading MCAP files back, a small JSON Schema validator and Foxglove's schema rules.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::Value;

pub const TOPICS: [&str; 7] = [
    "/zmpath/plan",
    "/zmpath/samples",
    "/zmpath/scene",
    "/zmpath/zmp",
    "/tf",
    "/zmpath/robot",
    "/robot_description",
];

pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// The optimal plan of `examples/<name>`.
pub fn plan_of(name: &str) -> planner::Plan {
    let sc = planner::Scenario::load(&example(name)).expect("bundled scenario loads");
    sc.solve()
        .map(planner::Trajectory::into_plan)
        .expect("bundled scenario plans")
}

/// A fresh, not yet existing `path` in a directory of its own, removed on drop.
pub struct TempFile {
    dir: PathBuf,
    pub path: PathBuf,
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

pub fn temp_path(name: &str) -> TempFile {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "plan-log-test-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    TempFile { dir, path }
}

#[derive(Debug, Clone)]
pub struct Msg {
    pub topic: String,
    pub schema_name: String,
    pub schema_encoding: String,
    pub schema: Vec<u8>,
    pub message_encoding: String,
    pub sequence: u32,
    pub log_time: u64,
    pub publish_time: u64,
    pub data: Vec<u8>,
}

fn to_msg(m: mcap::Message) -> Msg {
    let schema = m.channel.schema.as_ref();
    Msg {
        topic: m.channel.topic.clone(),
        schema_name: schema.map(|s| s.name.clone()).unwrap_or_default(),
        schema_encoding: schema.map(|s| s.encoding.clone()).unwrap_or_default(),
        schema: schema.map(|s| s.data.to_vec()).unwrap_or_default(),
        message_encoding: m.channel.message_encoding.clone(),
        sequence: m.sequence,
        log_time: m.log_time,
        publish_time: m.publish_time,
        data: m.data.to_vec(),
    }
}

/// Every message of a finished file, in file order; any read error fails the test.
pub fn read_all(bytes: &[u8]) -> Vec<Msg> {
    mcap::MessageStream::new(bytes)
        .expect("MCAP header")
        .map(|m| to_msg(m.expect("readable message")))
        .collect()
}

/// The messages of a possibly unfinished file up to the first error, and that error.
pub fn read_tolerant(bytes: &[u8]) -> (Vec<Msg>, Option<String>) {
    let mut out = Vec::new();
    let stream = match mcap::MessageStream::new(bytes) {
        Ok(s) => s,
        Err(e) => return (out, Some(e.to_string())),
    };
    for m in stream {
        match m {
            Ok(m) => out.push(to_msg(m)),
            Err(e) => return (out, Some(e.to_string())),
        }
    }
    (out, None)
}

pub fn on<'a>(msgs: &'a [Msg], topic: &str) -> Vec<&'a Msg> {
    msgs.iter().filter(|m| m.topic == topic).collect()
}

pub fn json_of(m: &Msg) -> Value {
    serde_json::from_slice(&m.data).expect("JSON message")
}

/// Indices of the samples that get a `/tf` and `/zmpath/zmp` message (at most one per
/// 10 ms of plan time, the first always).
pub fn marker_samples(plan: &planner::Plan) -> Vec<usize> {
    let mut last: Option<f64> = None;
    let mut out = Vec::new();
    for (i, s) in plan.samples.iter().enumerate() {
        if last.is_none_or(|t| s.t - t >= plan_log::MARKER_PERIOD_S - 1e-9) {
            out.push(i);
            last = Some(s.t);
        }
    }
    out
}

/// Validates `value` against the JSON Schema subset these schemas use (type, properties,
/// required, additionalProperties: false, items, minItems, maxItems, minimum, enum).
pub fn validate(schema: &Value, value: &Value, path: &str, errors: &mut Vec<String>) {
    let ty = schema.get("type").and_then(Value::as_str);
    let ok = match ty {
        None => true,
        Some("object") => value.is_object(),
        Some("array") => value.is_array(),
        Some("string") => value.is_string(),
        Some("number") => value.is_number(),
        Some("integer") => value.is_u64() || value.is_i64(),
        Some("boolean") => value.is_boolean(),
        Some(other) => {
            errors.push(format!("{path}: unknown schema type {other}"));
            false
        }
    };
    if !ok {
        errors.push(format!(
            "{path}: {value} is not of type {}",
            ty.unwrap_or("?")
        ));
        return;
    }
    if let Some(allowed) = schema.get("enum").and_then(Value::as_array) {
        if !allowed.contains(value) {
            errors.push(format!("{path}: {value} not in {allowed:?}"));
        }
    }
    if let (Some(min), Some(v)) = (
        schema.get("minimum").and_then(Value::as_f64),
        value.as_f64(),
    ) {
        if v < min {
            errors.push(format!("{path}: {v} < minimum {min}"));
        }
    }
    if let Value::Object(map) = value {
        let props = schema.get("properties").and_then(Value::as_object);
        for key in schema
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            if let Some(k) = key.as_str() {
                if !map.contains_key(k) {
                    errors.push(format!("{path}: missing required {k}"));
                }
            }
        }
        for (k, v) in map {
            match props.and_then(|p| p.get(k)) {
                Some(s) => validate(s, v, &format!("{path}.{k}"), errors),
                None if schema.get("additionalProperties") == Some(&Value::Bool(false)) => {
                    errors.push(format!("{path}: unexpected property {k}"))
                }
                None => {}
            }
        }
    }
    if let Value::Array(items) = value {
        let n = items.len() as u64;
        if let Some(min) = schema.get("minItems").and_then(Value::as_u64) {
            if n < min {
                errors.push(format!("{path}: {n} items < minItems {min}"));
            }
        }
        if let Some(max) = schema.get("maxItems").and_then(Value::as_u64) {
            if n > max {
                errors.push(format!("{path}: {n} items > maxItems {max}"));
            }
        }
        if let Some(item_schema) = schema.get("items") {
            for (i, v) in items.iter().enumerate() {
                validate(item_schema, v, &format!("{path}[{i}]"), errors);
            }
        }
    }
}

/// What Foxglove's JSON Schema parser rejects: a property without exactly one type string
/// (type arrays), `$ref` / `anyOf` / `oneOf` / `allOf`, an object without `properties`, an
/// array without typed `items` or with array items.
pub fn foxglove_lint(schema: &Value, path: &str, problems: &mut Vec<String>) {
    for key in ["$ref", "anyOf", "oneOf", "allOf"] {
        if schema.get(key).is_some() {
            problems.push(format!("{path}: uses {key}"));
        }
    }
    match schema.get("type").and_then(Value::as_str) {
        Some("object") => match schema.get("properties").and_then(Value::as_object) {
            Some(props) => {
                for (k, v) in props {
                    foxglove_lint(v, &format!("{path}.{k}"), problems)
                }
            }
            None => problems.push(format!("{path}: object without properties")),
        },
        Some("array") => match schema.get("items") {
            Some(items) => {
                match items.get("type").and_then(Value::as_str) {
                    Some("boolean" | "string" | "number" | "integer" | "object") => {}
                    other => problems.push(format!("{path}: array items of type {other:?}")),
                }
                foxglove_lint(items, &format!("{path}[]"), problems);
            }
            None => problems.push(format!("{path}: array without items")),
        },
        Some("boolean" | "string" | "number") => {}
        Some("integer") => {
            if schema.get("minimum").and_then(Value::as_f64) != Some(0.0) {
                problems.push(format!("{path}: integer without minimum 0"));
            }
        }
        _ => problems.push(format!(
            "{path}: type {:?} is not one supported type string",
            schema.get("type")
        )),
    }
}

/// Runs `validate_mcap.py` on `file` with `extra` arguments; `None` when python3 or the
/// `mcap` packages are missing outside CI (the skip is printed). In CI (env `CI` set) a
/// missing package fails the test.
pub fn run_python_validator(file: &Path, extra: &[&str]) -> Option<std::process::Output> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/validate_mcap.py");
    let probe = Command::new("python3")
        .args(["-c", "import mcap, mcap_protobuf"])
        .output();
    let missing = match probe {
        Err(e) => Some(format!("python3 not runnable: {e}")),
        Ok(o) if !o.status.success() => Some(format!(
            "python3 lacks the mcap / mcap-protobuf-support packages: {}",
            String::from_utf8_lossy(&o.stderr)
                .trim()
                .lines()
                .last()
                .unwrap_or("")
        )),
        Ok(_) => None,
    };
    if let Some(why) = missing {
        if std::env::var_os("CI").is_some_and(|v| !v.is_empty()) {
            panic!("{why} (CI is set, so this is a failure: pip install mcap mcap-protobuf-support jsonschema)");
        }
        println!("SKIPPED Python MCAP validation: {why} (pip install mcap mcap-protobuf-support jsonschema)");
        eprintln!("SKIPPED Python MCAP validation: {why}");
        return None;
    }
    let out = Command::new("python3")
        .arg(&script)
        .args(extra)
        .arg(file)
        .output()
        .expect("run validate_mcap.py");
    println!(
        "validate_mcap.py stdout:\n{}",
        String::from_utf8_lossy(&out.stdout)
    );
    println!(
        "validate_mcap.py stderr:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    Some(out)
}

/// The exact text a sample's message must have: the sample as JSON (serde, shortest
/// round-trip numbers) without a null `zmp`, plus `plan_index`. Comparing bytes is exact
/// whatever the precision of a JSON parser.
pub fn expected_sample_text(plan_index: usize, sample: &planner::Sample) -> Vec<u8> {
    let mut v = serde_json::to_value(sample).unwrap();
    let map = v.as_object_mut().unwrap();
    if map["zmp"].is_null() {
        map.remove("zmp");
    }
    map.insert("plan_index".into(), serde_json::json!(plan_index));
    serde_json::to_vec(&v).unwrap()
}

/// JSON values equal up to float parsing: serde_json's default float parser (without its
/// `float_roundtrip` feature) can be a couple of ulps off, so numbers are compared to 4 ulps.
/// (The written text itself is exact: [`expected_sample_text`] compares it byte for byte.)
pub fn values_close(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            x == y || (x - y).abs() <= 4.0 * f64::EPSILON * x.abs().max(y.abs())
        }
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(a, b)| values_close(a, b))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| values_close(v, w)))
        }
        _ => a == b,
    }
}

/// A sample message parsed back with serde_json equals the original (see [`values_close`]).
pub fn assert_same_sample(back: &planner::Sample, original: &planner::Sample) {
    let (a, b) = (
        serde_json::to_value(back).unwrap(),
        serde_json::to_value(original).unwrap(),
    );
    assert!(values_close(&a, &b), "sample differs:\n{a}\n{b}");
}
