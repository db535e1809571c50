//! `travlab inspect`: the proxy bank's health, as the project's
//! weights-only reader (`../shared/tools/bank_health.py`) sees it too.

use std::process::Command;

use serde_json::Value;
use travlab_tests::{repo_root, s, travlab_err, travlab_ok};

#[test]
fn inspect_agrees_with_the_weights_only_reader() {
    let model = repo_root().join("sample_scenes/model");
    let ours: Value =
        serde_json::from_str(&travlab_ok(&["inspect", "--model", s(&model), "--json"])).unwrap();
    let tool = repo_root()
        .parent()
        .unwrap()
        .join("shared/tools/bank_health.py");
    assert!(tool.is_file(), "{} is missing", tool.display());
    let out = Command::new("python3")
        .arg(&tool)
        .arg(&model)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(ours["positive"]["proxies"], theirs["proxies_per_class"]);
    assert_eq!(ours["negative"]["proxies"], theirs["proxies_per_class"]);
    assert_eq!(ours["positive"]["distinct"], theirs["positive_distinct"]);
    assert_eq!(ours["negative"]["distinct"], theirs["negative_distinct"]);
    assert_eq!(ours["cross_pairs_above_0_9"], theirs["cross_pairs_above"]);
    let (a, b) = (
        ours["closest_cross_cosine"].as_f64().unwrap(),
        theirs["closest_cross_cosine"].as_f64().unwrap(),
    );
    assert!((a - b).abs() <= 5e-5, "{a} vs {b}");
    assert!(ours["positive"]["occupied"].is_null(), "no points seen");
    assert!(ours.get("room").is_none(), "no room without points");
}

#[test]
fn inspect_counts_the_points_each_proxy_takes() {
    let root = repo_root();
    let model = root.join("sample_scenes/model");
    // One scene of each role keeps the test short.
    let dir = tempfile::tempdir().unwrap();
    let sample = root.join("sample_scenes");
    let scenes = dir.path().join("scenes.toml");
    std::fs::write(
        &scenes,
        format!(
            "query = [{:?}]\nsupport = [{:?}]\neval = [{:?}]\n",
            s(&sample.join("query/query_000.ply")),
            s(&sample.join("support/support_000.ply")),
            s(&sample.join("eval/eval_000.ply")),
        ),
    )
    .unwrap();
    let h: Value = serde_json::from_str(&travlab_ok(&[
        "inspect",
        "--model",
        s(&model),
        "--scenes",
        s(&scenes),
        "--json",
    ]))
    .unwrap();
    for (i, class) in ["positive", "negative"].into_iter().enumerate() {
        let occupied = h[class]["occupied"].as_u64().unwrap();
        assert!(
            (1..=128).contains(&occupied),
            "{class}: {occupied} of 128 proxies occupied"
        );
        // Room on the class's points brackets the packing, from at least
        // one point up, and the sample's classes hold more than one spot.
        let room = &h["room"][i];
        let (lower, upper) = (
            room["lower"].as_u64().unwrap(),
            room["upper"].as_u64().unwrap(),
        );
        assert!(1 < lower && lower <= upper, "{class}: room {room}");
        assert!(
            upper <= room["points"].as_u64().unwrap(),
            "{class}: room {room}"
        );
    }
    let text = travlab_ok(&["inspect", "--model", s(&model)]);
    assert!(
        text.contains("distinct") && text.contains("cosine"),
        "{text}"
    );
}

#[test]
fn inspect_refuses_what_has_no_bank() {
    let e = travlab_err(&["inspect", "--model", "/nonexistent/model"]);
    assert!(e.contains("model.json"), "{e}");
}
