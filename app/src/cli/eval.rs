//! `travlab eval --scenes SET (--model DIR | --heuristic) [--json]`: mIoU,
//! IoU per class and TPE over every point of every eval scene of a set.

use std::path::Path;

use anyhow::{Result, bail};
use travlab_core::baseline::heuristic;
use travlab_core::infer::{Prediction, predict};
use travlab_core::metrics::{Confusion, Metrics};
use travlab_core::synth::RobotLimits;
use travlab_core::train::Model;
use travlab_core::{Role, SceneSet};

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

/// The metrics of `model` (or, without one, of the heuristic) over every
/// point of every eval scene of `set`.
pub fn evaluate(set: &SceneSet, model: Option<&Model>) -> Result<Metrics> {
    evaluate_with(set, model, |_, _| {})
}

/// [`evaluate`], handing each eval scene's prediction (by its index) to
/// `seen` (training logs the first to Rerun without predicting it again).
pub fn evaluate_with(
    set: &SceneSet,
    model: Option<&Model>,
    mut seen: impl FnMut(usize, &Prediction),
) -> Result<Metrics> {
    let limits = RobotLimits::default();
    let mut confusion = Confusion::default();
    for (i, path) in set.eval.iter().enumerate() {
        let file = set.load(path, Role::Eval)?;
        match model {
            Some(m) => {
                let pred = predict(m, &file.scene.positions_m, file.scene.intensity.as_deref())
                    .map_err(|e| anyhow::anyhow!("{}: inference failed: {e}", path.display()))?;
                confusion.add(&file.scene.labels, &pred.positive, &pred.traversability);
                seen(i, &pred);
            }
            None => {
                let pred = heuristic(&file.scene.positions_m, &limits);
                confusion.add(&file.scene.labels, &pred.positive, &pred.traversability);
            }
        }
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
    Ok(Metrics::new(
        &confusion,
        set.eval.len(),
        with_traversability,
    ))
}

pub fn print_metrics(metrics: &Metrics, what: &str, set: &SceneSet) {
    println!("{what} on {}", set.path.display());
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
