//! `travlab experiment --quick` end to end on tiny scenes, as the README
//! runs it: every objective at every support ratio and the K ablation, the
//! tables, the plots, and a resume after an interruption.

use std::fs;
use std::path::Path;

use serde_json::Value;
use travlab_tests::{s, synth_small_set, travlab, travlab_err};

/// Short runs on tiny patches, so that the 20 runs of the quick grid take
/// seconds each in a debug build.
const TINY: &str = "epochs = 1\nsteps_per_epoch = 2\npatch_points = 256\nnorm_calibration_patches = 1\nem_components = 2\nreinit_stop_epochs = 0\nreinit_support_points = 512\n[fewshot.propagation]\nneighbours = 6\n";

fn rows(path: &Path) -> Vec<Value> {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

fn experiment(set: &Path, out: &Path, config: &Path) -> std::process::Output {
    travlab(&[
        "experiment",
        "--quick",
        "--scenes",
        s(set),
        "--out",
        s(out),
        "--config",
        s(config),
    ])
}

#[test]
fn the_quick_experiment_runs_every_cell_writes_tables_and_plots_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let set = dir.path().join("set");
    synth_small_set(&set, 5, 3000);
    let config = dir.path().join("tiny.toml");
    fs::write(&config, TINY).unwrap();
    let out = dir.path().join("exp");
    let first = experiment(&set, &out, &config);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let results = out.join("results.jsonl");
    let runs = rows(&results);
    // Table 1: 6 objectives x 3 ratios, one seed; Table 2: K = 1 and 16
    // beside Table 1's K = 128.
    assert_eq!(runs.len(), 20);
    for objective in [
        "protonet",
        "mpti",
        "supervised",
        "proxy",
        "traverse-no-reinit",
        "traverse",
    ] {
        let of: Vec<&Value> = runs
            .iter()
            .filter(|r| r["objective"] == objective)
            .collect();
        assert!(of.len() >= 3, "{objective}");
        for r in &of {
            for key in [
                "support_ratio",
                "proxies_per_class",
                "seed",
                "miou",
                "tpe",
                "network_steps",
            ] {
                assert!(r[key].is_number(), "{objective}: {key} in {r}");
            }
            let miou = r["miou"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&miou), "{r}");
            // The bank's health beside every run that has a bank.
            assert_eq!(r["bank"].is_null(), objective == "supervised", "{r}");
        }
    }
    // Equal budgets: every run trained its network the same steps.
    let steps: Vec<u64> = runs
        .iter()
        .map(|r| r["network_steps"].as_u64().unwrap())
        .collect();
    assert!(steps.iter().all(|&n| n == steps[0] && n > 0), "{steps:?}");
    let ks: Vec<u64> = runs
        .iter()
        .filter(|r| r["objective"] == "traverse" && r["support_ratio"] == 0.04)
        .map(|r| r["proxies_per_class"].as_u64().unwrap())
        .collect();
    assert_eq!(ks.len(), 3, "{ks:?}");
    let protonet = runs.iter().find(|r| r["objective"] == "protonet").unwrap();
    assert_eq!(protonet["proxies_per_class"], 1);
    let md = fs::read_to_string(out.join("results.md")).unwrap();
    for needle in [
        "Table 1",
        "Table 2",
        "`mpti`",
        "`traverse-no-reinit`",
        "paper",
    ] {
        assert!(md.contains(needle), "{needle} in results.md");
    }
    for plot in [
        "miou_vs_support_ratio.png",
        "tpe_vs_support_ratio.png",
        "miou_vs_k.png",
        "tpe_vs_k.png",
    ] {
        let bytes = fs::read(out.join(plot)).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG") && bytes.len() > 5_000,
            "{plot}: {} bytes",
            bytes.len()
        );
    }

    // An interruption: the last five runs lost, one half written.
    let text = fs::read_to_string(&results).unwrap();
    let kept: Vec<&str> = text.lines().take(15).collect();
    fs::write(&results, format!("{}\n{{\"run\":\"tra", kept.join("\n"))).unwrap();
    let again = experiment(&set, &out, &config);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{stderr}");
    assert!(
        stderr.contains("resuming: 15 of 20 runs finished"),
        "{stderr}"
    );
    let resumed = rows(&results);
    assert_eq!(resumed.len(), 20);
    // The finished runs were kept, not run again.
    assert_eq!(&resumed[..15], &runs[..15]);
}

#[test]
fn an_experiment_on_a_set_without_support_is_one_clear_line() {
    let dir = tempfile::tempdir().unwrap();
    let set = dir.path().join("set");
    fs::create_dir_all(&set).unwrap();
    fs::write(set.join("scenes.toml"), "query = []\n").unwrap();
    let line = travlab_err(&[
        "experiment",
        "--quick",
        "--scenes",
        s(&set),
        "--out",
        s(&dir.path().join("o")),
    ]);
    assert!(
        line.contains("needs query, support and eval scenes"),
        "{line}"
    );
}
