//! `travlab eval --scenes SET (--model DIR | --heuristic) [--json]`: mIoU,
//! IoU per class and TPE over every point of every eval scene of a set.

use std::path::Path;

use anyhow::{Result, bail};
use travlab_core::SceneSet;
use travlab_core::metrics::Metrics;
use travlab_core::train::Model;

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
    if !metrics.per_class.is_empty() {
        println!("  by class      points   positive   wrong");
        for c in &metrics.per_class {
            let name = class_name(set, c.class).map_or(String::new(), |n| format!(" {n}"));
            println!(
                "  {:>5}{name:<14} {:>9} {:>9.1} % {:>6.1} %",
                c.class,
                c.counts.points(),
                100.0 * c.positive_share(),
                100.0 * c.error()
            );
        }
    }
}

/// The name of a class id where the set says whose ids they are: the
/// synthetic generator's materials in PLY, SemanticKITTI's in `.bin`;
/// none under a set's own class map (RELLIS-3D's ids are not KITTI's).
fn class_name(set: &SceneSet, id: u16) -> Option<&'static str> {
    if set.class_map.is_some() {
        return None;
    }
    let ext = set
        .eval
        .first()?
        .extension()?
        .to_str()?
        .to_ascii_lowercase();
    match ext.as_str() {
        "ply" => travlab_core::synth::class_name(id),
        "bin" => travlab_core::classmap::semantic_kitti_name(id),
        _ => None,
    }
}
