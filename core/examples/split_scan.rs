//! Cuts one labelled scan into a scene set for the "few strokes on part of
//! one scan" experiment (app/docs/experiments/real-scan.md): the scan's
//! even azimuth sectors (around the sensor) become the query scene
//! (unlabelled) and the support scene (brush strokes on evident points of
//! the ground truth, as an annotator would paint them); the odd sectors,
//! with their ground truth, the eval scene. Fold 1 swaps the two halves,
//! so one scan gives two folds.
//!
//! Mode `paper` follows the paper's protocol instead, as far as one scan
//! allows: of the training half's sectors the first is the support scene
//! with its full labels and each other one a query scene whose only
//! positives are road (the default class map's query ids), the rest
//! unlabeled.
//!
//! CLASSES names the scan's class ids: `semantickitti` (the default) or
//! `rellis3d`; an Ouster frame's no-returns (points at the origin) are
//! dropped.
//!
//! `cargo run --release -p travlab-core --example split_scan -- SCAN OUT [SECTORS] [SEED] [FOLD] [strokes|paper] [CLASSES]`

use std::path::PathBuf;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use travlab_core::io::{kitti, write_scene};
use travlab_core::sceneset::read_labelled;
use travlab_core::simulate::sector_of;
use travlab_core::synth::truth::brush_support;
use travlab_core::{ClassMap, Label, Role, Scene};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scan, out, rest @ ..] = args.as_slice() else {
        return Err(
            "usage: split_scan SCAN OUT [SECTORS] [SEED] [FOLD] [strokes|paper] [CLASSES]".into(),
        );
    };
    let paper = match rest.get(3).map(String::as_str) {
        None | Some("strokes") => false,
        Some("paper") => true,
        Some(other) => return Err(format!("unknown mode {other}: strokes or paper").into()),
    };
    let sectors: usize = rest.first().map_or(Ok(8), |s| s.parse())?;
    let seed: u64 = rest.get(1).map_or(Ok(0), |s| s.parse())?;
    let fold: usize = rest.get(2).map_or(Ok(0), |s| s.parse())?;
    if fold > 1 {
        return Err("FOLD is 0 (even sectors train) or 1 (odd sectors train)".into());
    }
    let path = PathBuf::from(scan);
    let (map, mut scene) = match rest.get(4).map(String::as_str) {
        None | Some("semantickitti") => (ClassMap::default(), read_labelled(&path)?.scene),
        // RELLIS-3D keeps its own ids in SemanticKITTI's layout.
        Some("rellis3d") => {
            let mut scene = kitti::read_scan(&std::fs::read(&path)?)?;
            let labels = kitti::label_path_for(&path).ok_or("no .label file beside the scan")?;
            let ids = kitti::read_label_ids(&std::fs::read(labels)?, scene.len())?;
            scene.class_ids = Some(ids);
            let map = ClassMap::rellis3d();
            map.label_scene(&mut scene, Role::Eval);
            (map, scene)
        }
        Some(other) => {
            return Err(format!("unknown classes {other}: semantickitti or rellis3d").into());
        }
    };
    let returns: Vec<usize> = (0..scene.len())
        .filter(|&i| scene.positions_m[i] != [0.0; 3])
        .collect();
    scene = scene.select(&returns);
    let sector_of = |p: &[f32; 3]| sector_of(p, [0.0, 0.0], sectors);
    if sectors < 2 || (paper && sectors < 4) {
        return Err("SECTORS must be at least 2 (4 in mode paper)".into());
    }
    // Training sectors: those of the fold's parity, one list each.
    let mut by_sector: Vec<Vec<usize>> = vec![Vec::new(); sectors];
    for (i, p) in scene.positions_m.iter().enumerate() {
        by_sector[sector_of(p)].push(i);
    }
    let (mut train, mut eval) = (Vec::new(), Vec::new());
    for (k, points) in by_sector.iter().enumerate() {
        if k % 2 == fold {
            train.push(points.clone());
        } else {
            eval.extend_from_slice(points);
        }
    }
    let out = PathBuf::from(out);
    let mut scenes: Vec<(&str, String, Scene)> = Vec::new();
    if paper {
        if scene.class_ids.is_none() {
            return Err("mode paper needs the scan's class ids (its .label file)".into());
        }
        scenes.push(("support", "support".into(), scene.select(&train[0])));
        for (n, points) in train.iter().enumerate().skip(1) {
            let mut query = scene.select(points);
            map.label_scene(&mut query, Role::Query);
            scenes.push(("query", format!("query{n}"), query));
        }
    } else {
        // In the scan's order, so the strokes' seed gives the same strokes.
        let mut all: Vec<usize> = train.concat();
        all.sort_unstable();
        let truth = scene.select(&all);
        let mut support = truth.clone();
        support.labels = brush_support(
            &support.positions_m,
            &truth.labels,
            &mut ChaCha8Rng::seed_from_u64(seed),
        );
        let mut query = truth;
        query.labels = vec![Label::Unlabeled; query.len()];
        scenes.push(("query", "query".into(), query));
        scenes.push(("support", "support".into(), support));
    }
    scenes.push(("eval", "eval".into(), scene.select(&eval)));
    for (dir, name, s) in &scenes {
        std::fs::create_dir_all(out.join(dir))?;
        write_scene(&out.join(dir).join(format!("{name}.ply")), s)?;
    }
    std::fs::write(
        out.join("scenes.toml"),
        "query = [\"query/*.ply\"]\nsupport = [\"support/*.ply\"]\neval = [\"eval/*.ply\"]\n",
    )?;
    println!("{}: {} points", out.display(), scene.len());
    for (_, name, s) in &scenes {
        let [_, positive, negative] = s.label_counts();
        println!(
            "  {name}: {} points ({positive} traversable, {negative} not)",
            s.len()
        );
    }
    Ok(())
}
