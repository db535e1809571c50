//! `travlab inspect --model DIR [--scenes SET] [--json]`: the proxy bank's
//! health, from the weights and, with a scene set, from the points that
//! take each proxy and the room their embeddings leave for distinct ones.

use std::path::Path;

use anyhow::{Result, bail};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use travlab_core::bank::health::{BankHealth, ClassHealth};
use travlab_core::bank::room::{Room, room};
use travlab_core::infer::{Watch, predict_with};
use travlab_core::train::Model;
use travlab_core::{Role, SceneSet};

use crate::bank::Occupancy;

/// Points a class's room is estimated on: the greedy cover is quadratic in
/// its size, and a random sample of this many settles it to a few percent.
const ROOM_POINTS: usize = 8192;

/// What `--json` prints: the health, and with a scene set the room.
#[derive(Serialize)]
struct Inspection {
    #[serde(flatten)]
    health: BankHealth,
    #[serde(skip_serializing_if = "Option::is_none")]
    room: Option<[Room; 2]>,
}

pub fn run(model_dir: &Path, scenes: Option<&Path>, json: bool) -> Result<()> {
    let model = Model::load(model_dir)?;
    let Some(bank) = model.bank() else {
        bail!(
            "{}: a {} model has no proxy bank to inspect",
            model_dir.display(),
            model.config.objective.name()
        );
    };
    let proxies = 2 * bank.config.per_class;
    let seen = match scenes {
        Some(path) => Some(members(&model, &SceneSet::open(path)?, proxies)?),
        None => None,
    };
    let health = model
        .bank_health(seen.as_ref().map(|(counts, _)| counts.as_slice()))?
        .expect("a model with a bank has its health");
    let inspection = Inspection {
        health,
        room: seen.map(|(_, room)| room),
    };
    if json {
        println!("{}", serde_json::to_string(&inspection)?);
    } else {
        print_health(&inspection, model_dir, scenes);
    }
    Ok(())
}

/// How many points of every scene of `set` take each proxy as their most
/// similar, and the room for distinct proxies among the embeddings of the
/// points each class takes.
fn members(model: &Model, set: &SceneSet, proxies: usize) -> Result<(Vec<u64>, [Room; 2])> {
    let mut occupancy = Occupancy::new(proxies);
    let per_class = proxies / 2;
    let mut class_rows: [Vec<Vec<i8>>; 2] = [Vec::new(), Vec::new()];
    for role in Role::ALL {
        for path in set.scenes(role) {
            let file = set.load(path, role)?;
            let mut go_on = |_: usize, _: usize| true;
            let watch = Watch {
                embeddings: true,
                progress: &mut go_on,
            };
            let pred = predict_with(
                model,
                &file.scene.positions_m,
                file.scene.intensity.as_deref(),
                watch,
            )
            .map_err(|e| anyhow::anyhow!("{}: inference failed: {e}", path.display()))?
            .unwrap_or_default();
            occupancy.add(&pred);
            for (i, &p) in pred.proxy.iter().enumerate() {
                if let Ok(p) = usize::try_from(p) {
                    class_rows[usize::from(p >= per_class)].push(pred.embedding_of(i).to_vec());
                }
            }
        }
    }
    let dim = model.config.backbone.embedding_dim;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let room = class_rows.map(|mut rows| {
        rows.shuffle(&mut rng);
        let sample: Vec<f32> = rows
            .iter()
            .take(ROOM_POINTS)
            .flat_map(|r| r.iter().map(|&v| f32::from(v)))
            .collect();
        room(&sample, dim)
    });
    Ok((occupancy.counts, room))
}

fn print_health(inspection: &Inspection, model_dir: &Path, scenes: Option<&Path>) {
    let h = &inspection.health;
    println!("proxy bank of {}", model_dir.display());
    let occupied = |c: &ClassHealth| match c.occupied {
        Some(o) => format!("{o:>9}"),
        None => format!("{:>9}", "-"),
    };
    println!("  class      proxies  distinct  occupied");
    for (name, c) in [("positive", &h.positive), ("negative", &h.negative)] {
        println!(
            "  {name:<9} {:>8}  {:>8}  {}",
            c.proxies,
            c.distinct,
            occupied(c)
        );
    }
    println!(
        "  closest positive/negative pair: cosine {:.4}",
        h.closest_cross_cosine
    );
    println!(
        "  positive/negative pairs above cosine 0.9: {}{}",
        h.cross_pairs_above_0_9,
        if h.cross_pairs_above_0_9 == 0 {
            " (healthy)"
        } else {
            " (proxies of both classes on one spot)"
        }
    );
    match scenes {
        Some(set) => println!(
            "  occupied: the most similar proxy of a point of {}",
            set.display()
        ),
        None => println!("  occupied: give --scenes SET to count the points each proxy takes"),
    }
    println!("  distinct: no other proxy of its class within cosine 0.9");
    if let Some(room) = &inspection.room {
        for (name, r) in ["positive", "negative"].iter().zip(room) {
            println!(
                "  room for distinct proxies on the {name} points' embeddings: {} to {} ({} points)",
                r.lower, r.upper, r.points
            );
        }
        println!(
            "  room: the most of a class's points pairwise under cosine 0.9, bracketed by a greedy packing and a greedy cover at half the angle"
        );
    }
}
