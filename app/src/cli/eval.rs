//! `travlab eval --scenes SET (--model DIR | --heuristic) [--json]`: mIoU,
//! IoU per class and TPE over every point of every eval scene of a set.

use std::path::Path;

use anyhow::{Result, bail};
use travlab_core::SceneSet;
use travlab_core::metrics::Metrics;
use travlab_core::train::Model;

use super::class_names::Ids;
use crate::training::eval::evaluate;

pub fn run(scenes: &Path, model_dir: Option<&Path>, use_heuristic: bool, json: bool) -> Result<()> {
    let model = match (model_dir, use_heuristic) {
        (Some(_), true) => bail!("evaluate one thing: --model DIR or --heuristic, not both"),
        (None, false) => {
            bail!(
                "say what to evaluate: --model DIR (a trained model) or --heuristic (the geometric baseline)"
            )
        }
        (Some(dir), false) => Some(Model::load(dir)?),
        (None, true) => None,
    };
    let set = SceneSet::open(scenes)?;
    if set.eval.is_empty() {
        bail!("{}: the scene set has no eval scenes", set.path.display());
    }
    let metrics = evaluate(&set, model.as_ref())?;
    if json {
        println!("{}", serde_json::to_string(&metrics)?);
    } else {
        let what = match (&model, model_dir) {
            (Some(m), Some(dir)) => {
                format!("model {} ({})", dir.display(), m.config.objective.name())
            }
            _ => "heuristic (height above ground, slope)".to_string(),
        };
        print_metrics(&metrics, &what, &set);
    }
    Ok(())
}

pub fn print_metrics(metrics: &Metrics, what: &str, set: &SceneSet) {
    println!("{what} on {}", set.path.display());
    println!("  scenes        {}", metrics.scenes);
    println!("  points        {}", metrics.points);
    println!("  mIoU          {:.4}", metrics.miou);
    println!("  IoU positive  {:.4}", metrics.iou_positive);
    println!("  IoU negative  {:.4}", metrics.iou_negative);
    match metrics.tpe {
        Some(t) => {
            println!("  TPE           {t:.4}");
            if let Some(p) = metrics.tpe_paper {
                println!("  TPE (Eq. 6)   {p:.4}   (the paper's formula read literally)");
            }
        }
        None => println!("  TPE           -   (no query scene has traversability)"),
    }
    if !metrics.by_class_id.is_empty() {
        let ids = Ids::guess(
            metrics.by_class_id.iter().map(|c| c.class_id),
            kitti_scans(set),
        );
        println!(
            "  {:<24} {:>9} {:>9} {:>8}",
            "class id", "points", "positive", "wrong"
        );
        for c in metrics.by_class_id.iter().filter(|c| c.counts.points() > 0) {
            println!(
                "  {:>5} {:<18} {:>9} {:>7.1} % {:>6.1} %",
                c.class_id,
                ids.name(c.class_id).unwrap_or(""),
                c.counts.points(),
                100.0 * c.positive_share(),
                100.0 * c.error()
            );
        }
    }
}

/// Whether the set's eval scenes are SemanticKITTI scans read by the
/// format's own class map.
fn kitti_scans(set: &SceneSet) -> bool {
    set.class_map.is_none()
        && !set.eval.is_empty()
        && set
            .eval
            .iter()
            .all(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("bin")))
}
