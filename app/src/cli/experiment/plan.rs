//! The plan of an experiment: the paper's Table 1 (every objective at
//! support ratios 4, 2 and 1 %), Table 2 (`traverse` over the proxy count
//! K), and the budget curve (`traverse` and `supervised` at 1 % over
//! network steps), under one training protocol, on scenes of one regime.

use travlab_core::synth::Regime;
use travlab_core::train::{Objective, Protocol, TrainConfig};

/// Scene sets, protocol and grid of one experiment.
#[derive(Clone, Debug)]
pub struct Plan {
    /// `full` or `quick`.
    pub name: &'static str,
    pub protocol: Protocol,
    pub regime: Regime,
    /// Scenes generated when no set is given.
    pub query: usize,
    pub support: usize,
    pub eval: usize,
    /// Points of each query and support scene.
    pub points: usize,
    /// Points of each eval scene.
    pub eval_points: usize,
    /// The synthetic worlds' seed (not the sample set's 0).
    pub synth_seed: u64,
    /// `|S| / |Q|`, Table 1's columns.
    pub ratios: Vec<f64>,
    pub objectives: Vec<Objective>,
    /// Seeds of every cell of Table 1 ...
    pub seeds: Vec<u64>,
    /// ... and of the cells a verdict is drawn on (these objectives at
    /// these ratios).
    pub verdict_seeds: Vec<u64>,
    pub verdict_objectives: Vec<Objective>,
    pub verdict_ratios: Vec<f64>,
    /// Table 2's proxy counts, for `traverse` at `k_ratio`, with its seeds.
    pub proxy_counts: Vec<usize>,
    pub k_ratio: f64,
    pub k_seeds: Vec<u64>,
    /// The budget curve: epochs of `traverse` and `supervised` at
    /// `budget_ratio`, with the verdict seeds (the protocol's own epochs
    /// are Table 1's cell).
    pub budget_epochs: Vec<usize>,
    pub budget_ratio: f64,
    /// The training configuration every run starts from.
    pub config: TrainConfig,
}

/// Table 1's order: the baselines, then the paper's ablation.
pub const OBJECTIVES: [Objective; 6] = [
    Objective::Protonet,
    Objective::Mpti,
    Objective::Supervised,
    Objective::Proxy,
    Objective::TraverseNoReinit,
    Objective::Traverse,
];

/// The objectives a verdict is drawn between: the method and what it is
/// compared against in the paper's text.
pub const VERDICT: [Objective; 4] = [
    Objective::Supervised,
    Objective::Proxy,
    Objective::TraverseNoReinit,
    Objective::Traverse,
];

impl Plan {
    /// The full run: 100 query scenes, 17 eval scenes of 60,000 points; 3
    /// seeds a cell, 5 where the verdict is drawn; K = 1 to 512 on one seed;
    /// the budget curve at 1 %.
    pub fn full(protocol: Protocol, regime: Regime) -> Plan {
        let mut config = protocol.config();
        // Scaled to 20,000-point scenes (app/docs/experiments/paper-tables.md).
        config.patch_points = 2048;
        config.backbone.input_channels = 4;
        let budget_epochs = match protocol {
            Protocol::Paper => vec![3, 11, config.epochs],
            Protocol::Fast => vec![5, config.epochs],
        };
        Plan {
            name: "full",
            protocol,
            regime,
            query: 100,
            support: 4,
            eval: 17,
            points: 20_000,
            eval_points: 60_000,
            synth_seed: 7,
            ratios: vec![0.04, 0.02, 0.01],
            objectives: OBJECTIVES.to_vec(),
            seeds: vec![0, 1, 2],
            verdict_seeds: vec![0, 1, 2, 3, 4],
            verdict_objectives: VERDICT.to_vec(),
            verdict_ratios: vec![0.04, 0.01],
            proxy_counts: (0..10).map(|i| 1 << i).collect(),
            k_ratio: 0.04,
            k_seeds: vec![0],
            budget_epochs,
            budget_ratio: 0.01,
            config,
        }
    }

    /// The same grid, small: one seed (two where the verdict is drawn),
    /// three proxy counts, two budgets, short runs on small scenes.
    pub fn quick(protocol: Protocol, regime: Regime) -> Plan {
        let full = Plan::full(protocol, regime);
        let mut config = full.config.clone();
        config.epochs = 6;
        config.steps_per_epoch = 10;
        config.warmup_epochs = 1;
        config.reinit_stop_epochs = 1;
        // 60 episodes cannot pass over 100 query scenes: membership is
        // counted over two epochs instead.
        config.membership_epochs = 2;
        Plan {
            name: "quick",
            points: 8_000,
            eval: 3,
            eval_points: 8_000,
            seeds: vec![0],
            verdict_seeds: vec![0, 1],
            proxy_counts: vec![1, 16, 128],
            k_seeds: vec![0],
            budget_epochs: vec![2, config.epochs],
            config,
            ..full
        }
    }

    /// The budgets shorter than the configuration's epochs, and its own
    /// (after a `--config` changed them).
    pub fn fit_budgets(&mut self) {
        let epochs = self.config.epochs;
        self.budget_epochs.retain(|&e| e < epochs);
        self.budget_epochs.push(epochs);
    }

    /// Support scenes at `ratio` of `query` query scenes: at least one.
    pub fn support_scenes(query: usize, ratio: f64) -> usize {
        ((query as f64 * ratio).round() as usize).max(1)
    }

    /// The seeds of Table 1's cell of `objective` at `ratio`.
    pub fn seeds_of(&self, objective: Objective, ratio: f64) -> &[u64] {
        if self.verdict_objectives.contains(&objective) && self.verdict_ratios.contains(&ratio) {
            &self.verdict_seeds
        } else {
            &self.seeds
        }
    }

    /// Every run, each once (Table 2's cell at the default K and the
    /// budget curve's at the protocol's epochs are Table 1's), in the order
    /// that makes a grid run in parts tell the most first: the verdict's
    /// cells seed by seed, then the rest of Table 1, the budget curve and
    /// Table 2.
    pub fn runs(&self) -> Vec<Run> {
        let k = self.config.proxy.per_class;
        let mut runs = Vec::new();
        let mut add = |run: Run| {
            if !runs.contains(&run) {
                runs.push(run);
            }
        };
        for &seed in &self.verdict_seeds {
            for &ratio in &self.verdict_ratios {
                for &objective in self.verdict_objectives.iter().rev() {
                    if self.objectives.contains(&objective) && self.ratios.contains(&ratio) {
                        add(Run::new(objective, ratio, k, seed));
                    }
                }
            }
        }
        for &ratio in &self.ratios {
            for &objective in &self.objectives {
                for &seed in self.seeds_of(objective, ratio) {
                    add(Run::new(objective, ratio, k, seed));
                }
            }
        }
        for &epochs in &self.budget_epochs {
            for objective in [Objective::Traverse, Objective::Supervised] {
                if !self.objectives.contains(&objective) {
                    continue;
                }
                for &seed in &self.verdict_seeds {
                    let run = Run::new(objective, self.budget_ratio, k, seed);
                    add(Run {
                        epochs: (epochs != self.config.epochs).then_some(epochs),
                        ..run
                    });
                }
            }
        }
        if self.objectives.contains(&Objective::Traverse) {
            for &per_class in &self.proxy_counts {
                for &seed in &self.k_seeds {
                    add(Run::new(Objective::Traverse, self.k_ratio, per_class, seed));
                }
            }
        }
        runs
    }
}

/// One training run of the grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Run {
    pub objective: Objective,
    pub ratio: f64,
    pub per_class: usize,
    pub seed: u64,
    /// Epochs other than the protocol's (the budget curve).
    pub epochs: Option<usize>,
}

impl Run {
    pub fn new(objective: Objective, ratio: f64, per_class: usize, seed: u64) -> Run {
        Run {
            objective,
            ratio,
            per_class,
            seed,
            epochs: None,
        }
    }

    /// A stable name: the run's folder and its key in `results.jsonl`.
    pub fn name(&self) -> String {
        let epochs = self.epochs.map_or(String::new(), |e| format!("-e{e}"));
        format!(
            "{}-r{}-k{}-s{}{epochs}",
            self.objective.name(),
            ratio_label(self.ratio),
            self.per_class,
            self.seed
        )
    }

    /// The plan's configuration for this run. A run of other epochs keeps
    /// the protocol's shares of warm-up and of quiet epochs at the end.
    pub fn config(&self, base: &TrainConfig) -> TrainConfig {
        let mut c = base.clone();
        c.objective = self.objective;
        c.seed = self.seed;
        c.proxy.per_class = self.per_class;
        if let Some(epochs) = self.epochs {
            let share = |n: usize| {
                if n == 0 {
                    0
                } else {
                    ((n * epochs) as f64 / base.epochs as f64).round().max(1.0) as usize
                }
            };
            c.warmup_epochs = share(base.warmup_epochs);
            c.reinit_stop_epochs = share(base.reinit_stop_epochs);
            c.epochs = epochs;
        }
        c
    }
}

/// `0.04` as `4`, `0.005` as `0.5`: the percentage, shortest form.
pub fn ratio_label(ratio: f64) -> String {
    let pct = (ratio * 1000.0).round() / 10.0;
    if pct.fract() == 0.0 {
        format!("{}", pct as i64)
    } else {
        format!("{pct}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_full_grid_has_every_cell_once() {
        let p = Plan::full(Protocol::Paper, Regime::Hard);
        let runs = p.runs();
        // Table 1: 3 ratios x 6 objectives x 3 seeds, plus 2 more seeds for
        // the four verdict objectives at 4 and 1 %; Table 2: 9 other counts
        // on one seed; the budget curve: 2 short budgets x 2 objectives x 5
        // seeds.
        assert_eq!(runs.len(), 54 + 16 + 9 + 20);
        let mut names: Vec<String> = runs.iter().map(Run::name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), runs.len());
        for name in [
            "traverse-r4-k512-s0",
            "traverse-r1-k128-s4",
            "supervised-r1-k128-s4-e11",
            "protonet-r2-k128-s2",
        ] {
            assert!(names.contains(&name.to_string()), "{name}");
        }
        assert!(!names.contains(&"protonet-r1-k128-s4".to_string()));
        // The verdict's cells come first, seed by seed.
        let first: Vec<String> = runs[..4].iter().map(Run::name).collect();
        assert_eq!(
            first,
            [
                "traverse-r4-k128-s0",
                "traverse-no-reinit-r4-k128-s0",
                "proxy-r4-k128-s0",
                "supervised-r4-k128-s0"
            ]
        );
        assert_eq!(runs[4].name(), "traverse-r1-k128-s0");
        assert_eq!(Plan::support_scenes(100, 0.01), 1);
        assert_eq!(Plan::support_scenes(100, 0.04), 4);
        assert_eq!(ratio_label(0.005), "0.5");
        assert!(p.eval * p.eval_points >= 1_000_000 && p.eval >= 17);
    }

    #[test]
    fn a_shorter_budget_keeps_the_protocols_shares() {
        let base = Protocol::Paper.config();
        let run = Run {
            epochs: Some(11),
            ..Run::new(Objective::Traverse, 0.01, 128, 3)
        };
        let c = run.config(&base);
        assert_eq!(
            (c.epochs, c.warmup_epochs, c.reinit_stop_epochs),
            (11, 1, 0)
        );
        assert_eq!((c.seed, c.objective), (3, Objective::Traverse));
        let c = Run::new(Objective::Supervised, 0.01, 128, 0).config(&base);
        assert_eq!((c.epochs, c.warmup_epochs), (50, 5));
    }
}
