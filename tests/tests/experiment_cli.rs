//! `travlab experiment --protocol paper --quick` end to end on tiny scenes,
//! as the README runs it: every objective at every support ratio, the K
//! ablation and the budget curve, the tables with their intervals, the
//! plots, and a resume after an interruption.

use std::fs;
use std::path::{Path, PathBuf};

use serde_json::Value;
use travlab_tests::{s, synth_small_set, travlab, travlab_err};

/// Short runs on tiny patches, so that the 32 runs of the quick grid take
/// seconds each in a debug build: 3 epochs of 2 episodes, the first the
/// bank's alone (the paper protocol's warm-up, inside the epochs).
const TINY: &str = "epochs = 3\nsteps_per_epoch = 2\npatch_points = 256\nnorm_calibration_patches = 1\nem_components = 2\nreinit_stop_epochs = 0\nreinit_support_points = 512\n[fewshot.propagation]\nneighbours = 6\n";

fn rows(path: &Path) -> Vec<Value> {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter_map(|l| serde_json::from_str(l).ok())
        .collect()
}

/// A small synthetic set, the tiny configuration and the grid's folder,
/// in `dir`.
fn tiny_set(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let set = dir.join("set");
    synth_small_set(&set, 5, 3000);
    let config = dir.join("tiny.toml");
    fs::write(&config, TINY).unwrap();
    (set, config, dir.join("exp"))
}

/// The quick grid's arguments on `set` into `out`, then `more`.
fn quick_args<'a>(
    set: &'a Path,
    out: &'a Path,
    config: &'a Path,
    more: &[&'a str],
) -> Vec<&'a str> {
    let mut args = vec![
        "experiment",
        "--quick",
        "--protocol",
        "paper",
        "--scenes",
        s(set),
        "--out",
        s(out),
        "--config",
        s(config),
    ];
    args.extend_from_slice(more);
    args
}

fn experiment(set: &Path, out: &Path, config: &Path) -> std::process::Output {
    travlab(&quick_args(set, out, config, &[]))
}

#[test]
fn the_quick_experiment_runs_every_cell_writes_tables_and_plots_and_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let (set, config, out) = tiny_set(dir.path());
    let first = experiment(&set, &out, &config);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let results = out.join("results.jsonl");
    let runs = rows(&results);
    // Table 1: 6 objectives x 3 ratios, one seed, and a second seed for the
    // four verdict objectives at 4 and 1 %; Table 2: K = 1 and 16 beside
    // Table 1's K = 128; the budget curve: 2 epochs for traverse and
    // supervised at 1 %, both seeds, beside Table 1's 3.
    assert_eq!(runs.len(), 18 + 8 + 2 + 4);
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
                "tpe_paper",
                "network_steps",
                "epochs",
                "train_seconds",
            ] {
                assert!(r[key].is_number(), "{objective}: {key} in {r}");
            }
            let miou = r["miou"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&miou), "{r}");
            // The bank's health beside every run that has a bank.
            assert_eq!(r["bank"].is_null(), objective == "supervised", "{r}");
            // Every eval scene's counts, for the intervals, and the counts
            // by material.
            assert_eq!(r["per_scene"].as_array().unwrap().len(), 1, "{r}");
            assert!(r["by_class_id"].as_array().unwrap().len() > 3, "{r}");
            assert_eq!(
                (r["protocol"].as_str(), r["regime"].as_str()),
                (Some("paper"), Some("given"))
            );
        }
    }
    // The paper's protocol: the warm-up is the first epoch of the three, so
    // the bank objectives train their network 2 epochs, the others 3.
    for r in runs.iter().filter(|r| r["epochs"] == 3) {
        let learns_bank =
            ["proxy", "traverse-no-reinit", "traverse"].contains(&r["objective"].as_str().unwrap());
        let want = if learns_bank { 4 } else { 6 };
        assert_eq!(r["network_steps"], want, "{r}");
    }
    let ks: Vec<u64> = runs
        .iter()
        .filter(|r| r["objective"] == "traverse" && r["support_ratio"] == 0.04 && r["seed"] == 0)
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
        "protocol `paper`",
        "TPE Eq. 6",
        "`traverse` against each objective",
        "What support costs",
        "Does the bank need time?",
        "Where the errors are",
        "| `supervised` | 1 % | 2 |",
    ] {
        assert!(md.contains(needle), "{needle} in results.md");
    }
    for plot in [
        "miou_vs_support_ratio.png",
        "tpe_vs_support_ratio.png",
        "miou_vs_k.png",
        "tpe_vs_k.png",
        "budget_traverse_minus_supervised.png",
    ] {
        let bytes = fs::read(out.join(plot)).unwrap();
        assert!(
            bytes.starts_with(b"\x89PNG") && bytes.len() > 5_000,
            "{plot}: {} bytes",
            bytes.len()
        );
    }

    // The verdict rows: two seeds of traverse against supervised at 1 %.
    assert!(
        md.lines()
            .any(|l| l.starts_with("| 1 % | `supervised` | 2 |")),
        "{md}"
    );

    // An interruption: the last runs lost, one half written.
    let text = fs::read_to_string(&results).unwrap();
    let kept: Vec<&str> = text.lines().take(27).collect();
    fs::write(&results, format!("{}\n{{\"run\":\"tra", kept.join("\n"))).unwrap();
    let again = experiment(&set, &out, &config);
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(again.status.success(), "{stderr}");
    assert!(
        stderr.contains("resuming: 27 of 32 runs finished"),
        "{stderr}"
    );
    let resumed = rows(&results);
    assert_eq!(resumed.len(), 32);
    // The finished runs were kept, not run again.
    assert_eq!(&resumed[..27], &runs[..27]);
    // The lost lines' runs had trained to their end: only scored again.
    for again in &resumed[27..] {
        let before = runs.iter().find(|r| r["run"] == again["run"]).unwrap();
        assert_eq!(again["miou"], before["miou"], "{}", again["run"]);
        assert_eq!(
            again["resumed_at_epoch"], again["epochs"],
            "{}",
            again["run"]
        );
    }
    // The tables alone, from the runs so far: nothing runs again.
    fs::remove_file(out.join("results.md")).unwrap();
    let tables = travlab(&quick_args(&set, &out, &config, &["--tables-only"]));
    let stderr = String::from_utf8_lossy(&tables.stderr);
    assert!(
        tables.status.success() && stderr.contains("tables of 32 of 32 runs"),
        "{stderr}"
    );
    assert!(
        fs::read_to_string(out.join("results.md"))
            .unwrap()
            .contains("Table 1")
    );
    assert_eq!(rows(&results).len(), 32);
    // A folder of another protocol's runs is not mixed in.
    let line = travlab_err(&[
        "experiment",
        "--quick",
        "--protocol",
        "fast",
        "--scenes",
        s(&set),
        "--out",
        s(&out),
    ]);
    assert!(
        line.contains("holds runs of protocol 'paper' on 'given' scenes"),
        "{line}"
    );
}

#[test]
fn objectives_run_alone_and_an_unknown_one_is_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let (set, config, out) = tiny_set(dir.path());
    let mut args = quick_args(&set, &out, &config, &["--objectives", "supervised"]);
    let run = travlab(&args);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    // supervised's cells of the quick grid: 3 ratios on seed 0, seed 1 at 4
    // and 1 %, and the budget curve's 2 epochs on both seeds.
    let runs = rows(&out.join("results.jsonl"));
    assert_eq!(runs.len(), 3 + 2 + 2);
    assert!(runs.iter().all(|r| r["objective"] == "supervised"));
    let md = fs::read_to_string(out.join("results.md")).unwrap();
    assert!(md.contains("| `traverse` |"), "the other rows stay, empty");
    *args.last_mut().unwrap() = "supervised,travers";
    let line = travlab_err(&args);
    assert!(
        line.contains("unknown objective 'travers'") && line.contains("traverse"),
        "{line}"
    );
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
