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

    // removed when the test ends
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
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
    let tmp = tempfile::tempdir().unwrap();
    let out_file = tmp.path().join("plan.json");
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

#[test]
fn demo_reproduces_the_papers_experiment_and_writes_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("demo");
    let out = bumpsurf(&["demo", "--out", dir.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    // the paper's sequence: accelerate for the crossing mover, a 5-point detour for the
    // head-on one, then the goal without a collision
    let accelerate = stdout
        .find("robot       accelerate")
        .expect("an acceleration");
    let detour = stdout
        .find("replan            detour of 5 control points")
        .expect("a 5-point detour");
    assert!(accelerate < detour, "{stdout}");
    assert!(stdout.contains("reached_goal: reached goal true, collided false"));
    let sim: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sim.json")).unwrap()).unwrap();
    assert_eq!(sim["local_paths"][0]["obstacle"], 1);
    assert_eq!(
        sim["local_paths"][0]["control_points"]
            .as_array()
            .unwrap()
            .len(),
        5
    );
    let scenario = bumpsurf(&["validate", dir.join("scenario.json").to_str().unwrap()]);
    assert!(scenario.status.success());
    assert!(dir.join("plan.json").exists());
}

#[test]
fn scenario_random_is_seeded_and_places_movers_on_the_path() {
    // removed when the test ends
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    let file = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let (a, b) = (file("a.json"), file("b.json"));
    for out in [&a, &b] {
        let run = bumpsurf(&[
            "scenario",
            "random",
            "--seed",
            "3",
            "--kind",
            "cluttered",
            "--moving",
            "2",
            "-o",
            out,
        ]);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&a).unwrap()).unwrap();
    assert_eq!(s["moving_obstacles"].as_array().unwrap().len(), 2);
    assert!(bumpsurf(&["validate", &a]).status.success());

    let bad = bumpsurf(&[
        "scenario", "random", "--seed", "1", "--kind", "maze", "-o", &a,
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("kind: must be one of"));
}

#[test]
fn a_usage_error_is_one_line_and_exit_2_and_help_is_exit_0() {
    for args in [&["frobnicate"][..], &["plan"], &[]] {
        let out = bumpsurf(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.starts_with("bumpsurf: "), "{stderr}");
    }
    let help = bumpsurf(&["--help"]);
    assert!(help.status.success());
    assert!(String::from_utf8_lossy(&help.stdout).contains("Usage: bumpsurf <COMMAND>"));
}

#[test]
fn import_writes_a_valid_scenario_and_names_a_bad_line() {
    // removed when the test ends
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    let out = dir.join("den.json");
    let ok = bumpsurf(&[
        "import",
        "movingai",
        "data/movingai/den312d.map",
        "--scen",
        "data/movingai/den312d.map.scen",
        "--problem",
        "3",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let valid = bumpsurf(&["validate", out.to_str().unwrap()]);
    assert!(valid.status.success());

    let bad = dir.join("bad.txt");
    std::fs::write(&bad, "10 1 0 0\n20 1 0.4 oops\n").unwrap();
    let failed = bumpsurf(&[
        "import",
        "ethucy",
        bad.to_str().unwrap(),
        "--start",
        "0,0,0",
        "--goal",
        "1,0,0",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(failed.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&failed.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("bad.txt: line 2: y must be a number, got \"oops\""),
        "{stderr}"
    );

    let commonroad = bumpsurf(&["import", "commonroad", "x.xml", "-o", "x.json"]);
    assert_eq!(commonroad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&commonroad.stderr).contains("python -m bumpsurf_rs"));
}

#[test]
fn the_binary_lists_the_python_only_subcommands_and_says_where_they_run() {
    let help = bumpsurf(&["--help"]);
    assert!(help.status.success());
    let text = String::from_utf8_lossy(&help.stdout);
    for name in ["plot", "study"] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(name))
            .unwrap_or_else(|| panic!("{name} is not listed:\n{text}"));
        assert!(line.contains("[needs the Python package]"), "{line}");
    }
    assert!(text.contains("python -m bumpsurf_rs"), "{text}");
    for args in [
        &["plot", "scenarios/head_on.json"][..],
        &[
            "study",
            "studies/safety.toml",
            "--out",
            "o",
            "--limit",
            "-1",
        ][..],
    ] {
        let out = bumpsurf(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains("needs the Python package"), "{stderr}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn a_negative_or_extreme_number_is_refused_by_the_options_rule() {
    let map = "data/movingai/den312d.map";
    let scen = "data/movingai/den312d.map.scen";
    for (args, want) in [
        (
            vec![
                "import",
                "movingai",
                map,
                "--scen",
                scen,
                "--cell-size",
                "-1",
                "-o",
                "x",
            ],
            "invalid value '-1' for '--cell-size <CELL_SIZE>': must be a number > 0",
        ),
        (
            vec![
                "import",
                "movingai",
                map,
                "--scen",
                scen,
                "--problem",
                "-1",
                "-o",
                "x",
            ],
            "invalid value '-1' for '--problem <PROBLEM>': must be a whole number >= 0",
        ),
        (
            vec!["scenario", "random", "--seed", "-3", "-o", "x"],
            "invalid value '-3' for '--seed <SEED>': must be a whole number in",
        ),
        (
            vec![
                "import",
                "movingai",
                map,
                "--scen",
                scen,
                "--cell-size",
                "1e-300",
                "--problem",
                "0",
                "-o",
                "/nonexistent-dir/x.json",
            ],
            "",
        ),
    ] {
        let out = bumpsurf(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(stderr.contains(want), "{args:?}: {stderr}");
    }
    // removed when the test ends
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    let out = dir.join("den.json");
    let tiny = bumpsurf(&[
        "import",
        "movingai",
        map,
        "--scen",
        scen,
        "--cell-size",
        "1e-300",
        "--problem",
        "0",
        "-o",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&tiny.stderr);
    assert_eq!(tiny.status.code(), Some(2));
    assert!(stderr.contains("cell_size: must be at least"), "{stderr}");
}
