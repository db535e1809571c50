//! `travlab eval --scenes SET --heuristic [--json]`: mIoU, IoU per class and
//! TPE over every point of every eval scene of a set.

use std::path::Path;

use anyhow::{Result, bail};
use travlab_core::baseline::heuristic;
use travlab_core::metrics::{Confusion, Metrics};
use travlab_core::synth::RobotLimits;
use travlab_core::{Role, SceneSet};

pub fn run(scenes: &Path, use_heuristic: bool, json: bool) -> Result<()> {
    if !use_heuristic {
        bail!("say what to evaluate: --heuristic (the geometric baseline)");
    }
    let set = SceneSet::open(scenes)?;
    if set.eval.is_empty() {
        bail!("{}: the scene set has no eval scenes", set.path.display());
    }
    let limits = RobotLimits::default();
    let mut confusion = Confusion::default();
    for path in &set.eval {
        let file = set.load(path, Role::Eval)?;
        let pred = heuristic(&file.scene.positions_m, &limits);
        confusion.add(&file.scene.labels, &pred.positive, &pred.traversability);
    }
    // Segmentation-only sets (SemanticKITTI) carry no traversability: no TPE.
    let mut with_traversability = false;
    for path in &set.query {
        let file = set.load(path, Role::Query)?;
        if file
            .scene
            .traversability
            .as_ref()
            .is_some_and(|t| t.iter().any(|v| !v.is_nan()))
        {
            with_traversability = true;
            break;
        }
    }
    let metrics = Metrics::new(&confusion, set.eval.len(), with_traversability);
    if json {
        println!("{}", serde_json::to_string(&metrics)?);
    } else {
        println!(
            "heuristic (height above ground, slope) on {}",
            set.path.display()
        );
        println!("  scenes        {}", metrics.scenes);
        println!("  points        {}", metrics.points);
        println!("  mIoU          {:.4}", metrics.miou);
        println!("  IoU positive  {:.4}", metrics.iou_positive);
        println!("  IoU negative  {:.4}", metrics.iou_negative);
        match metrics.tpe {
            Some(t) => println!("  TPE           {t:.4}"),
            None => println!("  TPE           -   (no query scene has traversability)"),
        }
    }
    Ok(())
}
