//! Cuts one labelled scan into a scene set for the "few strokes on part of
//! one scan" experiment (app/docs/experiments/real-scan.md): the scan's
//! even azimuth sectors (around the sensor) become the query scene
//! (unlabelled) and the support scene (brush strokes on evident points of
//! the ground truth, as an annotator would paint them); the odd sectors,
//! with their ground truth, the eval scene. Fold 1 swaps the two halves,
//! so one scan gives two folds.
//!
//! `cargo run --release -p travlab-core --example split_scan -- SCAN OUT [SECTORS] [SEED] [FOLD]`

use std::f32::consts::TAU;
use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use travlab_core::io::write_scene;
use travlab_core::sceneset::read_labelled;
use travlab_core::synth::truth::brush_support;
use travlab_core::{Label, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scan, out, rest @ ..] = args.as_slice() else {
        return Err("usage: split_scan SCAN OUT [SECTORS] [SEED] [FOLD]".into());
    };
    let sectors: usize = rest.first().map_or(Ok(8), |s| s.parse())?;
    let seed: u64 = rest.get(1).map_or(Ok(0), |s| s.parse())?;
    let fold: usize = rest.get(2).map_or(Ok(0), |s| s.parse())?;
    if fold > 1 {
        return Err("FOLD is 0 (even sectors train) or 1 (odd sectors train)".into());
    }
    let file = read_labelled(&PathBuf::from(scan))?;
    let scene = file.scene;
    let sector_of = |p: &[f32; 3]| {
        let a = p[1].atan2(p[0]).rem_euclid(TAU);
        ((a / TAU * sectors as f32) as usize).min(sectors - 1)
    };
    let (mut train, mut eval) = (Vec::new(), Vec::new());
    for (i, p) in scene.positions_m.iter().enumerate() {
        if sector_of(p) % 2 == fold {
            train.push(i);
        } else {
            eval.push(i);
        }
    }
    let out = PathBuf::from(out);
    let truth = scene.select(&train);
    let mut support = truth.clone();
    support.labels = brush_support(
        &support.positions_m,
        &truth.labels,
        &mut ChaCha8Rng::seed_from_u64(seed),
    );
    let mut query = truth.clone();
    query.labels = vec![Label::Unlabeled; query.len()];
    let eval_scene = scene.select(&eval);
    for (dir, s) in [
        ("query", &query),
        ("support", &support),
        ("eval", &eval_scene),
    ] {
        std::fs::create_dir_all(out.join(dir))?;
        write_scene(&out.join(dir).join(format!("{dir}.ply")), s)?;
    }
    std::fs::write(
        out.join("scenes.toml"),
        "query = [\"query/*.ply\"]\nsupport = [\"support/*.ply\"]\neval = [\"eval/*.ply\"]\n",
    )?;
    let count = |s: &Scene, l: Label| s.labels.iter().filter(|&&x| x == l).count();
    println!(
        "{}: {} points; query and support {} (strokes: {} traversable, {} not), eval {} ({} traversable, {} not)",
        out.display(),
        scene.len(),
        support.len(),
        count(&support, Label::Positive),
        count(&support, Label::Negative),
        eval_scene.len(),
        count(&eval_scene, Label::Positive),
        count(&eval_scene, Label::Negative),
    );
    Ok(())
}
