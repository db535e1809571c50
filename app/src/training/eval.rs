//! A model (or the heuristic) scored on a scene set's eval scenes.

use anyhow::Result;
use travlab_core::baseline::heuristic;
use travlab_core::infer::{Prediction, predict};
use travlab_core::metrics::{ClassIdCounts, Confusion, Metrics, add_by_class_id};
use travlab_core::synth::RobotLimits;
use travlab_core::train::Model;
use travlab_core::{Role, SceneSet};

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
    let mut per_scene = Vec::with_capacity(set.eval.len());
    let mut by_class_id: Vec<ClassIdCounts> = Vec::new();
    for (i, path) in set.eval.iter().enumerate() {
        let file = set.load(path, Role::Eval)?;
        let scene = &file.scene;
        // The model's prediction or the heuristic's: (s, t) either way.
        let (positive, traversability) = match model {
            Some(m) => {
                let pred = predict(m, &scene.positions_m, scene.intensity.as_deref())
                    .map_err(|e| anyhow::anyhow!("{}: inference failed: {e}", path.display()))?;
                seen(i, &pred);
                (pred.positive, pred.traversability)
            }
            None => {
                let pred = heuristic(&scene.positions_m, &limits);
                (pred.positive, pred.traversability)
            }
        };
        let mut confusion = Confusion::default();
        confusion.add(&scene.labels, &positive, &traversability);
        per_scene.push(confusion);
        if let Some(ids) = &scene.class_ids {
            add_by_class_id(
                &mut by_class_id,
                ids,
                &scene.labels,
                &positive,
                &traversability,
            );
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
    Ok(Metrics {
        by_class_id,
        ..Metrics::of_scenes(per_scene, with_traversability)
    })
}
