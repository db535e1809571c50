//! The named choices of the command line (objectives, protocols, regimes),
//! each parsed to one error line that lists the names there are.

use anyhow::{Result, anyhow};
use travlab_core::simulate::Strategy;
use travlab_core::synth::Regime;
use travlab_core::train::{Objective, Protocol};

/// The `what` called `name` among `all`, by their names.
fn named<T: Copy>(what: &str, name: &str, all: &[T], name_of: fn(T) -> &'static str) -> Result<T> {
    all.iter()
        .copied()
        .find(|&t| name_of(t) == name)
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|&t| name_of(t)).collect();
            anyhow!("unknown {what} '{name}': use one of {}", names.join(", "))
        })
}

pub fn objective(name: &str) -> Result<Objective> {
    named("objective", name, &Objective::ALL, Objective::name)
}

pub fn protocol(name: &str) -> Result<Protocol> {
    named("protocol", name, &Protocol::ALL, Protocol::name)
}

pub fn regime(name: &str) -> Result<Regime> {
    named("regime", name, &Regime::ALL, Regime::name)
}

pub fn strategy(name: &str) -> Result<Strategy> {
    named("strategy", name, &Strategy::ALL, Strategy::name)
}
