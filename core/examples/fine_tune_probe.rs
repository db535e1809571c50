//! The simulated annotator's one round, taken apart: on a scan with ground
//! truth, `STROKES` random evident strokes on the brushed half (the even
//! azimuth sectors) for each of five seeds, then one 20-step fine-tune of
//! MODEL learning from the whole scan (the rest unlabelled, as in the app)
//! and one learning from the brushed half cut out alone; each scored on
//! the held-out half (app/docs/experiments/simulated-annotator.md). The
//! query scene is the scan's training part unlabelled, as `travlab
//! simulate` makes it, or QUERY_SET's query scenes, as the app's are; the
//! fine-tune on OBJECTIVE in place of the model's (`proxy`: without the
//! unlabelled loss).
//!
//! With `KEEP_NORMS=1` the fine-tunes keep the model's running statistics
//! (`fine_tune_keeps_norms`).
//!
//! `cargo run --release -p travlab-core --example fine_tune_probe -- MODEL SCAN STROKES [QUERY_SET|-] [OBJECTIVE]`
use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use travlab_core::Scene;
use travlab_core::scene::Label;
use travlab_core::sceneset::read_labelled;
use travlab_core::simulate::{Scan, Strategy};
use travlab_core::train::{Model, Objective, TrainData, Trainer};

mod probe;
use probe::{Result, score};

/// The held-out mIoU after 20 steps learning from `support` with
/// `queries` (else `support` unlabelled) as the query scenes, and how far
/// the support scene's patches reach.
fn tuned(
    model_dir: &Path,
    support: Scene,
    queries: Option<&[Scene]>,
    objective: Option<Objective>,
    scene: &Scene,
    scan: &Scan,
) -> Result<String> {
    let mut query = support.clone();
    query.labels = vec![Label::Unlabeled; support.len()];
    let queries = match queries {
        Some(q) => q.to_vec(),
        None => vec![query],
    };
    let load = || -> Result<Model> {
        let mut m = Model::load(model_dir)?;
        m.config.steps_per_epoch = 20;
        m.config.fine_tune_keeps_norms = std::env::var_os("KEEP_NORMS").is_some();
        if let Some(o) = objective {
            m.config.objective = o;
        }
        Ok(m)
    };
    let m = load()?;
    let rate = m.config.fine_tune_defaults().1;
    let (grid_m, spacing_m, by) = (
        m.config.grid_m,
        m.config.point_spacing_m,
        m.config.resample_by,
    );
    let grid = |s: &Scene| travlab_core::train::data::grid_scene(s, grid_m);
    let data = || {
        TrainData::at_one_spacing(
            queries.iter().map(grid).collect(),
            vec![grid(&support)],
            spacing_m,
            by,
        )
        .0
    };
    let first = data();
    let extent = patch_extent_m(&first.support[0], m.config.patch_points);
    // The statistics alone: re-estimated as the run's end does, no step.
    let mut t = Trainer::fine_tune(load()?, 1, rate, first)?;
    t.calibrate_norms_on(16, 7)?;
    let norms_only = score(&t.model, scene, scan)?;
    let mut t = Trainer::fine_tune(m, 1, rate, data())?;
    while !t.done() {
        t.step()?;
    }
    Ok(format!(
        "{:.3} (statistics alone {norms_only:.3}; patches {extent:.1} m)",
        score(&t.model, scene, scan)?
    ))
}

/// The median over 32 random patches of the horizontal distance within
/// which 90 % of a patch's points lie from its centre, in metres.
fn patch_extent_m(scene: &travlab_core::train::SceneData, n: usize) -> f32 {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut r: Vec<f32> = (0..32)
        .map(|_| {
            let p = scene.random_patch(n, &mut rng);
            let mut d: Vec<f32> = p
                .points
                .iter()
                .map(|q| (q[0] * q[0] + q[1] * q[1]).sqrt())
                .collect();
            let k = (d.len() * 9 / 10).min(d.len() - 1);
            *d.select_nth_unstable_by(k, f32::total_cmp).1
        })
        .collect();
    let mid = r.len() / 2;
    *r.select_nth_unstable_by(mid, f32::total_cmp).1
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: fine_tune_probe MODEL SCAN STROKES [QUERY_SET|-] [OBJECTIVE]";
    let (model_dir, scan_path, strokes, rest) = match args.as_slice() {
        [m, s, k, rest @ ..] if rest.len() <= 2 => (m, s, k, rest),
        _ => return Err(usage.into()),
    };
    let query_set = rest.first().filter(|q| *q != "-");
    let objective: Option<Objective> = match rest.get(1) {
        Some(o) => {
            Some(Objective::from_name(o).ok_or_else(|| format!("{usage}: no objective {o}"))?)
        }
        None => None,
    };
    let queries: Option<Vec<Scene>> = match query_set {
        Some(q) => {
            let set = travlab_core::SceneSet::open(Path::new(q))?;
            let scenes = set
                .query
                .iter()
                .map(|p| set.load(p, travlab_core::Role::Query));
            Some(
                scenes
                    .map(|f| f.map(|f| f.scene))
                    .collect::<std::result::Result<_, _>>()?,
            )
        }
        None => None,
    };
    let model_dir = Path::new(model_dir);
    let scene = read_labelled(Path::new(scan_path))?.scene;
    let strokes: usize = strokes.parse()?;
    let model = Model::load(model_dir)?;
    for seed in 0..5u64 {
        let mut scan = Scan::new(scene.positions_m.clone(), scene.labels.clone(), 8, 0);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        scan.round(Strategy::Random, None, strokes, &mut rng);
        let start = score(&model, &scene, &scan)?;
        let mut whole = scene.clone();
        whole.labels = scan.learnable_labels();
        let part: Vec<usize> = (0..scene.len()).filter(|&i| scan.work[i]).collect();
        let mut cut = scene.select(&part);
        cut.labels = part.iter().map(|&i| scan.labels[i]).collect();
        println!(
            "seed {seed} ({} labelled): start {start:.3}, whole scan {}, brushed half cut out {}",
            scan.labelled(),
            tuned(
                model_dir,
                whole,
                queries.as_deref(),
                objective,
                &scene,
                &scan
            )?,
            tuned(model_dir, cut, queries.as_deref(), objective, &scene, &scan)?,
        );
    }
    Ok(())
}
