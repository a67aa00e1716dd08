//! NaN and ±inf anywhere a number goes: every numeric value of every bundled example and of
//! both robot sidecars, replaced one at a time, is refused with an error naming its field.
mod common;
use common::{example_text, root};
use std::path::Path;

/// (line number, key, byte range of one number) for every number outside comments.
fn numbers(text: &str) -> Vec<(usize, String, std::ops::Range<usize>)> {
    let mut out = Vec::new();
    let mut offset = 0;
    let mut key = String::new();
    for (ln, line) in text.split_inclusive('\n').enumerate() {
        let code = line.split('#').next().unwrap_or("");
        if let Some((k, _)) = code.split_once(':') {
            if !k.trim().is_empty() && !k.trim_start().starts_with('-') {
                key = k.trim().to_string();
            }
        }
        let bytes = code.as_bytes();
        let mut i = 0;
        while i < bytes.len() {
            let starts_number = (bytes[i].is_ascii_digit()
                || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)))
                && (i == 0 || b" [,".contains(&bytes[i - 1]));
            if starts_number {
                let end = (i + 1..bytes.len())
                    .find(|&j| !(bytes[j].is_ascii_digit() || bytes[j] == b'.'))
                    .unwrap_or(bytes.len());
                // Names such as "v1.yaml" are not numbers.
                if !bytes[end..].first().is_some_and(u8::is_ascii_alphabetic) {
                    out.push((ln + 1, key.clone(), offset + i..offset + end));
                }
                i = end;
            } else {
                i += 1;
            }
        }
        offset += line.len();
    }
    out
}

fn replaced(text: &str, at: &std::ops::Range<usize>, with: &str) -> String {
    format!("{}{with}{}", &text[..at.start], &text[at.end..])
}

#[test]
fn every_number_of_every_example_refuses_nan_and_infinity() {
    let mut tried = 0;
    for name in common::EXAMPLES {
        let text = example_text(name, &[]);
        for (line, key, at) in numbers(&text) {
            for bad in [".nan", ".inf", "-.inf"] {
                let t = replaced(&text, &at, bad);
                let leaf = key.rsplit('.').next().unwrap();
                match planner::Scenario::from_str(&t, Path::new("bad.yaml")) {
                    Ok(_) => panic!("{name} line {line} ({key}) = {bad} was accepted"),
                    Err(e) => {
                        let e = e.to_string();
                        assert!(
                            e.contains(leaf),
                            "{name} line {line}: {bad}: '{e}' does not name {key}"
                        );
                    }
                }
                tried += 1;
            }
        }
    }
    assert!(
        tried > 200,
        "only {tried} replacements: the number scan is broken"
    );
}

#[test]
fn every_number_of_both_sidecars_refuses_nan_and_infinity() {
    let dir = std::env::temp_dir().join(format!("zmpath-nonfinite-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut tried = 0;
    for robot in ["v1", "v2"] {
        let text = std::fs::read_to_string(root().join(format!("robots/{robot}.yaml")))
            .unwrap()
            .replace(
                &format!("urdf: {robot}.urdf"),
                &format!("urdf: {}/robots/{robot}.urdf", root().display()),
            );
        for (line, key, at) in numbers(&text) {
            for bad in [".nan", ".inf", "-.inf"] {
                let path = dir.join(format!("{robot}.yaml"));
                std::fs::write(&path, replaced(&text, &at, bad)).unwrap();
                match kinematics::RobotDescription::load(&path) {
                    Ok(_) => panic!("{robot}.yaml line {line} ({key}) = {bad} was accepted"),
                    Err(e) => {
                        let e = e.to_string();
                        assert!(
                            e.contains(&key),
                            "{robot}.yaml line {line}: {bad}: '{e}' does not name {key}"
                        );
                    }
                }
                tried += 1;
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(tried > 40, "only {tried} replacements");
}
