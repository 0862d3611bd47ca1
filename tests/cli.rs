//! The command-line tool: exit codes, one-line errors, and JSON output with the library's
//! keys.

use std::process::Command;

fn bumpsurf(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bumpsurf"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[test]
fn validate_accepts_a_good_file_and_rejects_a_bad_one_with_exit_2() {
    let ok = bumpsurf(&["validate", "scenarios/paper_like.json"]);
    assert!(ok.status.success());
    assert!(String::from_utf8_lossy(&ok.stdout).contains("valid scenario"));

    let dir = std::env::temp_dir().join(format!("bumpsurf-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    let text = std::fs::read_to_string("scenarios/paper_like.json")
        .unwrap()
        .replacen("\"width\": 0.25", "\"width\": -1", 1);
    std::fs::write(&bad, text).unwrap();
    let out = bumpsurf(&["validate", bad.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("robot.width: must be > 0, got -1"),
        "{stderr}"
    );

    let missing = bumpsurf(&["validate", "no/such/file.json"]);
    assert_eq!(missing.status.code(), Some(2));
}

#[test]
fn schema_is_json_with_the_top_level_keys() {
    let out = bumpsurf(&["schema"]);
    assert!(out.status.success());
    let schema: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "world", "robot", "start", "goal", "planner", "decision", "sim",
    ] {
        assert!(schema["properties"].get(key).is_some(), "{key}");
    }
}

#[test]
fn plan_writes_the_result_as_json() {
    let out_file = std::env::temp_dir().join(format!("bumpsurf-plan-{}.json", std::process::id()));
    let out = bumpsurf(&[
        "plan",
        "scenarios/crossing.json",
        "--generations",
        "20",
        "--seed",
        "3",
        "--quiet",
        "-o",
        out_file.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("exact:"));
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_file).unwrap()).unwrap();
    assert_eq!(result["status"], "exact");
    assert_eq!(result["seed"], 3);
    assert_eq!(result["generations"], 20);
    assert_eq!(result["control_points"].as_array().unwrap().len(), 8);
    assert!(
        result["poses"].as_array().unwrap()[0]
            .as_array()
            .unwrap()
            .len()
            == 3
    );
}

#[test]
fn a_bad_override_is_exit_2() {
    let out = bumpsurf(&[
        "plan",
        "scenarios/crossing.json",
        "--threads",
        "0",
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("planner.threads: must be >= 1, got 0"));
}
