//! `travlab simulate` as a user runs it: a two-round run on tiny scenes,
//! its records, summary and plot; a run cut short goes on to the same
//! rounds; a sequence; bad arguments in one line.

use std::fs;
use std::path::Path;

use serde_json::Value;
use travlab_core::{Label, Scene, io};
use travlab_tests::{repo_root, s, synth_small_set, travlab_err, travlab_ok};

fn records(run: &Path) -> Vec<Value> {
    fs::read_to_string(run.join("rounds.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// `simulate --scenes SCENES --out OUT` on the bundled model, 2 strokes
/// and 2 fine-tune steps a round, then `extra`.
fn args(scenes: &Path, out: &Path, extra: &[&str]) -> Vec<String> {
    let model = repo_root().join("sample_scenes/model");
    let mut args: Vec<String> = [
        "simulate",
        "--scenes",
        s(scenes),
        "--out",
        s(out),
        "--model",
        s(&model),
        "--strokes",
        "2",
        "--tune-steps",
        "2",
    ]
    .map(String::from)
    .to_vec();
    args.extend(extra.iter().map(|a| a.to_string()));
    args
}

fn refs(args: &[String]) -> Vec<&str> {
    args.iter().map(String::as_str).collect()
}

fn simulate(scenes: &Path, out: &Path, extra: &[&str]) -> String {
    travlab_ok(&refs(&args(scenes, out, extra)))
}

#[test]
fn two_rounds_record_strokes_and_scores_and_resume_where_they_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let set = dir.path().join("set");
    synth_small_set(&set, 5, 6000);
    // Uninterrupted: two rounds.
    let whole = dir.path().join("whole");
    let summary = simulate(
        &set,
        &whole,
        &["--strategy", "random,label-next+grow", "--rounds", "2"],
    );
    assert!(
        summary.contains("strokes to 0.85") && summary.contains("`random`"),
        "{summary}"
    );
    assert!(whole.join("summary.md").is_file() && whole.join("simulate.png").is_file());
    let random = records(&whole.join("random-s0"));
    assert_eq!(random.len(), 3, "round 0 (no strokes) and two rounds");
    assert_eq!(random[0]["strokes"], 0);
    assert_eq!(random[1]["strokes"], 2);
    assert_eq!(random[2]["strokes"], 4);
    assert!(random[2]["labelled"].as_u64().unwrap() > random[1]["labelled"].as_u64().unwrap());
    assert_eq!(random[2]["wrong"], 0, "random strokes label only the truth");
    for r in &random {
        let miou = r["miou"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&miou), "{r}");
        assert!(r["points"].as_u64().unwrap() > 0);
    }
    let grown = records(&whole.join("label-next+grow-s0"));
    assert_eq!(grown.len(), 3);
    // Cut short after one round, then asked for two: goes on at round 2.
    let parts = dir.path().join("parts");
    simulate(&set, &parts, &["--strategy", "random", "--rounds", "1"]);
    assert_eq!(records(&parts.join("random-s0")).len(), 2);
    let again = args(&set, &parts, &["--strategy", "random", "--rounds", "2"]);
    let out = travlab_tests::travlab(&refs(&again));
    assert!(out.status.success());
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains("going on after round 1"), "{said}");
    let resumed = records(&parts.join("random-s0"));
    assert_eq!(resumed.len(), 3);
    for (a, b) in resumed.iter().zip(&random) {
        assert_eq!(a["strokes"], b["strokes"]);
        assert_eq!(
            a["labelled"], b["labelled"],
            "the same strokes after the resume"
        );
        let (x, y) = (a["miou"].as_f64().unwrap(), b["miou"].as_f64().unwrap());
        assert!((x - y).abs() < 1e-3, "mIoU {x} resumed, {y} uninterrupted");
    }
    // Other settings in the same folder are refused, not mixed in.
    let other = args(&set, &parts, &["--sectors", "4", "--strategy", "random"]);
    let line = travlab_err(&refs(&other));
    assert!(line.contains("other settings"), "{line}");
}

#[test]
fn a_sequence_goes_scan_by_scan() {
    let dir = tempfile::tempdir().unwrap();
    let seq = dir.path().join("seq");
    travlab_ok(&[
        "synth",
        "--out",
        s(&seq),
        "--sequence",
        "2",
        "--points",
        "5000",
    ]);
    let out = dir.path().join("out");
    let summary = simulate(
        &seq,
        &out,
        &[
            "--sequence",
            "--strategy",
            "accept",
            "--rounds",
            "1",
            "--target",
            "0.999",
        ],
    );
    assert!(
        summary.contains("| 1 |") && summary.contains("| 2 |"),
        "{summary}"
    );
    let r = records(&out.join("accept-s0"));
    // Each scan: round 0 and one round (the target is out of reach).
    let scans: Vec<u64> = r.iter().map(|r| r["scan"].as_u64().unwrap()).collect();
    assert_eq!(scans, [0, 0, 1, 1]);
    assert!(
        r[1]["brushed"]["accepted"].as_u64().unwrap() > 0,
        "{}",
        r[1]
    );
}

#[test]
fn bad_arguments_are_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let set = repo_root().join("sample_scenes");
    let out = dir.path().join("out");
    let fails = |extra: &[&str]| travlab_err(&refs(&args(&set, &out, extra)));
    let line = fails(&["--strategy", "best"]);
    assert!(
        line.contains("unknown strategy") && line.contains("label-next+grow"),
        "{line}"
    );
    let line = fails(&["--rounds", "0"]);
    assert!(line.contains("--rounds"), "{line}");
    // Negatives only in the brushed half: the scored half has one class.
    let mut positions = Vec::new();
    let mut labels = Vec::new();
    for i in 0..2000 {
        let a = i as f32 / 2000.0 * std::f32::consts::TAU;
        positions.push([a.cos() * 10.0, a.sin() * 10.0, 0.0]);
        // The first 45-degree sector (brushed) holds the negatives.
        labels.push(if a < 0.7 {
            Label::Negative
        } else {
            Label::Positive
        });
    }
    let mut scene = Scene::from_positions(positions);
    scene.labels = labels;
    let ring = dir.path().join("ring.ply");
    io::write_scene(&ring, &scene).unwrap();
    let line = travlab_err(&refs(&args(&ring, &out, &[])));
    assert!(
        line.contains("scored half") && line.contains("one class"),
        "{line}"
    );
    // A scan without ground truth of both classes.
    let query = repo_root().join("sample_scenes/query/query_000.ply");
    let line = travlab_err(&["simulate", "--scenes", s(&query), "--out", s(&out)]);
    assert!(line.contains("ground truth"), "{line}");
}
