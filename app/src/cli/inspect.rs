//! `travlab inspect --model DIR [--scenes SET] [--json]`: the proxy bank's
//! health, from the weights and, with a scene set, from the points that
//! take each proxy.

use std::path::Path;

use anyhow::{Result, bail};
use travlab_core::health::{BankHealth, ClassHealth};
use travlab_core::infer::predict;
use travlab_core::train::Model;
use travlab_core::{Role, SceneSet};

use crate::recording::Occupancy;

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
    let members = match scenes {
        Some(path) => Some(members(&model, &SceneSet::open(path)?, proxies)?),
        None => None,
    };
    let health = model
        .bank_health(members.as_deref())?
        .expect("a model with a bank has its health");
    if json {
        println!("{}", serde_json::to_string(&health)?);
    } else {
        print_health(&health, model_dir, scenes);
    }
    Ok(())
}

/// How many points of every scene of `set` take each proxy as their most
/// similar.
fn members(model: &Model, set: &SceneSet, proxies: usize) -> Result<Vec<u64>> {
    let mut occupancy = Occupancy::new(proxies);
    for role in Role::ALL {
        for path in set.scenes(role) {
            let file = set.load(path, role)?;
            let pred = predict(
                model,
                &file.scene.positions_m,
                file.scene.intensity.as_deref(),
            )
            .map_err(|e| anyhow::anyhow!("{}: inference failed: {e}", path.display()))?;
            occupancy.add(&pred);
        }
    }
    Ok(occupancy.counts)
}

fn print_health(h: &BankHealth, model_dir: &Path, scenes: Option<&Path>) {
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
}
