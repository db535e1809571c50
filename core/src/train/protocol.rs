//! Training protocols by name: the schedule a run's configuration starts
//! from, before a file's keys are laid over it.
//!
//! - `paper`: the paper's own (its Implementation Details): Adam at 1e-4
//!   for the network and the proxies alike, exponential decay, 50 epochs of
//!   one episode per query scene, the first 5 of them updating the proxies
//!   only, K = 128, delta = 0.01, lambda = 20, T = 0.05.
//! - `fast`: a short schedule for many runs on 2 cores (the earlier
//!   experiments', re-initialising once a pass instead of every other
//!   epoch): 20 epochs of 12 episodes at 50 times the paper's rate (decay
//!   0.9 an epoch), the proxies at 100 times that (SoftTriple's code), one
//!   warm-up epoch on top so that every objective trains its network the
//!   same steps.
//!
//! Both count proxy membership over one pass through the query scenes and
//! re-initialise empty proxies at its end, as the paper's Algorithm 1 does
//! at each of its epochs.

use serde::{Deserialize, Serialize};

use super::config::TrainConfig;
use crate::bank::proxy::ProxyConfig;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    Paper,
    Fast,
}

impl Protocol {
    pub const ALL: [Protocol; 2] = [Protocol::Paper, Protocol::Fast];

    pub fn name(self) -> &'static str {
        match self {
            Protocol::Paper => "paper",
            Protocol::Fast => "fast",
        }
    }

    pub fn from_name(name: &str) -> Option<Protocol> {
        Protocol::ALL.into_iter().find(|p| p.name() == name)
    }

    /// One line for tables: the schedule in numbers.
    pub fn summary(self) -> &'static str {
        match self {
            Protocol::Paper => {
                "Adam 1e-4 for network and proxies, exponential decay (0.95 an epoch: the paper names no rate), 50 epochs of one episode per query scene, the first 5 proxies only, empty proxies re-initialised after every epoch"
            }
            Protocol::Fast => {
                "Adam 5e-3 (proxies 100 times that), decay 0.9 an epoch, 20 epochs of 12 episodes, 1 proxies-only epoch on top, empty proxies re-initialised after each pass over the query scenes but the last 2 epochs"
            }
        }
    }

    /// The protocol's training configuration; every field it does not name
    /// is [`TrainConfig::default`]'s.
    pub fn config(self) -> TrainConfig {
        let base = TrainConfig {
            proxy: ProxyConfig {
                per_class: 128,
                margin: 0.01,
                scale: 20.0,
                temperature: 0.05,
                ..ProxyConfig::default()
            },
            ..TrainConfig::default()
        };
        match self {
            Protocol::Paper => TrainConfig {
                epochs: 50,
                steps_per_epoch: 0,
                learning_rate: 1e-4,
                learning_rate_decay: 0.95,
                proxy_learning_rate_factor: 1.0,
                warmup_epochs: 5,
                warmup_on_top: false,
                // Algorithm 1 re-initialises after every epoch, the last too.
                reinit_stop_epochs: 0,
                ..base
            },
            Protocol::Fast => TrainConfig {
                epochs: 20,
                steps_per_epoch: 12,
                learning_rate: 0.005,
                learning_rate_decay: 0.9,
                proxy_learning_rate_factor: 100.0,
                warmup_epochs: 1,
                warmup_on_top: true,
                reinit_stop_epochs: 2,
                ..base
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::Objective;

    #[test]
    fn the_paper_protocol_is_the_papers_schedule() {
        let c = Protocol::Paper.config();
        assert_eq!(c.validate(), Ok(()));
        assert_eq!((c.epochs, c.warmup_epochs, c.steps_per_epoch), (50, 5, 0));
        assert_eq!(c.learning_rate, 1e-4);
        assert_eq!(c.learning_rate * c.proxy_learning_rate_factor, 1e-4);
        assert!(!c.warmup_on_top);
        // 98 query scenes, as the paper's Dtrail: 4,900 steps, 4,410 of the network.
        assert_eq!(c.run_epochs() * c.epoch_steps(98), 4_900);
        assert_eq!(c.network_epochs() * c.epoch_steps(98), 4_410);
        let p = &c.proxy;
        assert_eq!(
            (p.per_class, p.margin, p.scale, p.temperature),
            (128, 0.01, 20.0, 0.05)
        );
        // Re-initialisation once a pass over the query scenes.
        assert_eq!(c.membership_span(98), 1);
    }

    #[test]
    fn the_fast_protocol_trains_every_objective_the_same_network_steps() {
        let mut c = Protocol::Fast.config();
        assert_eq!(c.validate(), Ok(()));
        let steps = |c: &TrainConfig| c.network_epochs() * c.epoch_steps(100);
        c.objective = Objective::Supervised;
        let supervised = steps(&c);
        c.objective = Objective::Traverse;
        assert_eq!(steps(&c), supervised);
        assert_eq!(supervised, 240);
        // A pass over 100 query scenes takes 9 epochs of 12 episodes.
        assert_eq!(c.membership_span(100), 9);
        for p in Protocol::ALL {
            assert_eq!(Protocol::from_name(p.name()), Some(p));
        }
        assert_eq!(Protocol::from_name("papers"), None);
    }
}
