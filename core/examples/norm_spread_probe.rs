//! How far the batch-norm statistics' re-estimation moves a model's
//! held-out mIoU on a scan, and how much of that is the draw of patches:
//! the statistics re-estimated (no training step) from COUNT random
//! patches of the whole scan and of its brushed half (the even azimuth
//! sectors) for five draws each; scored on the held-out half
//! (app/docs/experiments/simulated-annotator.md).
//!
//! FOLD 1 brushes the odd sectors and scores the even ones. With
//! `CONTROL=SET` the statistics are also re-estimated from that scene
//! set's query and support scenes (the model's own training scenes: the
//! procedure alone, no adaptation to the scan).
//!
//! `cargo run --release -p travlab-core --example norm_spread_probe -- MODEL SCAN FOLD COUNT...`
use std::path::Path;

use travlab_core::Scene;
use travlab_core::scene::Label;
use travlab_core::sceneset::read_labelled;
use travlab_core::simulate::Scan;
use travlab_core::train::{Model, TrainData, Trainer};

mod probe;
use probe::{Result, score};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [model_dir, scan_path, fold, counts @ ..] = args.as_slice() else {
        return Err("usage: norm_spread_probe MODEL SCAN FOLD COUNT...".into());
    };
    let model_dir = Path::new(model_dir);
    let scene = read_labelled(Path::new(scan_path))?.scene;
    let scan = Scan::new(
        scene.positions_m.clone(),
        scene.labels.clone(),
        8,
        fold.parse()?,
    );
    let model = Model::load(model_dir)?;
    println!("start {:.3}", score(&model, &scene, &scan)?);
    let part: Vec<usize> = (0..scene.len()).filter(|&i| scan.work[i]).collect();
    let mut whole = scene.clone();
    whole.labels = scan.learnable_labels();
    let mut cut = scene.select(&part);
    cut.labels = part.iter().map(|&i| scan.labels[i]).collect();
    let c = &model.config;
    let data = |s: &Scene| {
        let grid = |s: &Scene| travlab_core::train::data::grid_scene(s, c.grid_m);
        let mut q = s.clone();
        q.labels = vec![Label::Unlabeled; s.len()];
        TrainData::at_one_spacing(
            vec![grid(&q)],
            vec![grid(s)],
            c.point_spacing_m,
            c.resample_by,
        )
        .0
    };
    let control: Option<(Vec<Scene>, Vec<Scene>)> = match std::env::var("CONTROL") {
        Ok(set) => {
            let set = travlab_core::SceneSet::open(Path::new(&set))?;
            let load = |paths: &[std::path::PathBuf], role| -> Result<Vec<Scene>> {
                paths
                    .iter()
                    .map(|p| Ok(set.load(p, role)?.scene))
                    .map(|s: Result<Scene>| {
                        s.map(|s| travlab_core::train::data::grid_scene(&s, c.grid_m))
                    })
                    .collect()
            };
            let query = load(&set.query, travlab_core::Role::Query)?;
            let support = load(&set.support, travlab_core::Role::Support)?;
            Some((query, support))
        }
        Err(_) => None,
    };
    for count in counts {
        let count: usize = count.parse()?;
        if let Some((query, support)) = &control {
            let mut scores = Vec::new();
            for draw in 0..5u64 {
                let data = TrainData::at_one_spacing(
                    query.clone(),
                    support.clone(),
                    c.point_spacing_m,
                    c.resample_by,
                )
                .0;
                let mut t = Trainer::fine_tune(Model::load(model_dir)?, 1, 1e-9, data)?;
                t.calibrate_norms_on(count, 100 + draw)?;
                scores.push(score(&t.model, &scene, &scan)?);
            }
            let text: Vec<String> = scores.iter().map(|v| format!("{v:.3}")).collect();
            println!(
                "{count} patches, control set: mean {:.3} ({})",
                scores.iter().sum::<f64>() / 5.0,
                text.join(", ")
            );
        }
        for (name, s) in [("whole scan", &whole), ("brushed half", &cut)] {
            let mut scores = Vec::new();
            for draw in 0..5u64 {
                let mut t = Trainer::fine_tune(Model::load(model_dir)?, 1, 1e-9, data(s))?;
                t.calibrate_norms_on(count, 100 + draw)?;
                scores.push(score(&t.model, &scene, &scan)?);
            }
            let m = scores.iter().sum::<f64>() / 5.0;
            let text: Vec<String> = scores.iter().map(|v| format!("{v:.3}")).collect();
            println!("{count} patches, {name}: mean {m:.3} ({})", text.join(", "));
        }
    }
    Ok(())
}
