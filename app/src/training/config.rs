//! A training configuration file laid over another configuration.

use std::fs;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Deserialize;
use travlab_core::train::TrainConfig;

/// `base` with the keys of the TOML file `path` laid over it (tables key
/// by key), so a fine-tune keeps every field of its model the file leaves out.
pub fn overlay_config(base: &TrainConfig, path: &Path) -> Result<TrainConfig> {
    fn merge(into: &mut toml::Table, from: toml::Table) {
        for (k, v) in from {
            match (into.get_mut(&k), v) {
                (Some(toml::Value::Table(a)), toml::Value::Table(b)) => merge(a, b),
                (_, v) => {
                    into.insert(k, v);
                }
            }
        }
    }
    let text =
        fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let bad = |e: &dyn std::fmt::Display| {
        anyhow::anyhow!(
            "{}: {}",
            path.display(),
            travlab_core::io::one_line(&e.to_string())
        )
    };
    let over: toml::Table = toml::from_str(&text).map_err(|e| bad(&e))?;
    let mut table = toml::Table::try_from(base).map_err(|e| bad(&e))?;
    merge(&mut table, over);
    TrainConfig::deserialize(table).map_err(|e| bad(&e))
}
