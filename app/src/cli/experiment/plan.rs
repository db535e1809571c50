//! The protocol of the paper's Tables 1 and 2 and the runs it takes: every
//! objective at support ratios 4, 2 and 1 %, and `traverse` over the proxy
//! count K at 4 %, a few seeds a cell.

use travlab_core::train::{Objective, TrainConfig};

/// Scene sets, schedule and grid of one experiment.
#[derive(Clone, Debug)]
pub struct Protocol {
    pub name: &'static str,
    /// Scenes generated when no set is given.
    pub query: usize,
    pub support: usize,
    pub eval: usize,
    pub points: usize,
    /// The synthetic worlds' seed (not the sample set's 0).
    pub synth_seed: u64,
    /// `|S| / |Q|`, Table 1's columns.
    pub ratios: Vec<f64>,
    pub seeds: Vec<u64>,
    pub objectives: Vec<Objective>,
    /// Table 2's proxy counts, for `traverse` at `k_ratio`.
    pub proxy_counts: Vec<usize>,
    pub k_ratio: f64,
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

impl Protocol {
    /// The full run: 100 query scenes, 3 seeds a cell, K = 1 to 512.
    pub fn full() -> Protocol {
        Protocol {
            name: "full",
            query: 100,
            support: 4,
            eval: 6,
            points: 20_000,
            synth_seed: 7,
            ratios: vec![0.04, 0.02, 0.01],
            seeds: vec![0, 1, 2],
            objectives: OBJECTIVES.to_vec(),
            proxy_counts: (0..10).map(|i| 1 << i).collect(),
            k_ratio: 0.04,
            config: base_config(20, 12, 4096, 2),
        }
    }

    /// The same grid, smaller: one seed, three proxy counts, short runs on
    /// smaller scenes.
    pub fn quick() -> Protocol {
        Protocol {
            name: "quick",
            points: 8_000,
            eval: 2,
            seeds: vec![0],
            proxy_counts: vec![1, 16, 128],
            config: base_config(6, 10, 2048, 1),
            ..Protocol::full()
        }
    }

    /// Support scenes at `ratio` of `query` query scenes: at least one.
    pub fn support_scenes(query: usize, ratio: f64) -> usize {
        ((query as f64 * ratio).round() as usize).max(1)
    }

    /// Every run, Table 1's first, each once (Table 2's cell at the default
    /// K is Table 1's `traverse` cell).
    pub fn runs(&self) -> Vec<Run> {
        let k = self.config.proxy.per_class;
        let mut runs = Vec::new();
        for &ratio in &self.ratios {
            for &objective in &self.objectives {
                for &seed in &self.seeds {
                    runs.push(Run {
                        objective,
                        ratio,
                        per_class: k,
                        seed,
                    });
                }
            }
        }
        if self.objectives.contains(&Objective::Traverse) {
            for &per_class in &self.proxy_counts {
                for &seed in &self.seeds {
                    let run = Run {
                        objective: Objective::Traverse,
                        ratio: self.k_ratio,
                        per_class,
                        seed,
                    };
                    if !runs.contains(&run) {
                        runs.push(run);
                    }
                }
            }
        }
        runs
    }
}

/// The sample set's schedule (sample_scenes/train.toml) cut to `epochs`
/// of `steps` episodes on `patch`-point patches, proxy membership counted
/// over spans of `span` epochs.
fn base_config(epochs: usize, steps: usize, patch: usize, span: usize) -> TrainConfig {
    let mut c = TrainConfig {
        epochs,
        steps_per_epoch: steps,
        patch_points: patch,
        learning_rate: 0.005,
        learning_rate_decay: 0.9,
        // Equal budgets: every objective trains its network the same steps.
        warmup_epochs: 1,
        warmup_on_top: true,
        membership_epochs: span,
        reinit_stop_epochs: span,
        norm_calibration_patches: 4,
        ..TrainConfig::default()
    };
    c.backbone.input_channels = 4;
    c
}

/// One training run of the grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Run {
    pub objective: Objective,
    pub ratio: f64,
    pub per_class: usize,
    pub seed: u64,
}

impl Run {
    /// A stable name: the run's folder and its key in `results.jsonl`.
    pub fn name(&self) -> String {
        format!(
            "{}-r{}-k{}-s{}",
            self.objective.name(),
            ratio_label(self.ratio),
            self.per_class,
            self.seed
        )
    }

    /// The protocol's configuration for this run.
    pub fn config(&self, base: &TrainConfig) -> TrainConfig {
        let mut c = base.clone();
        c.objective = self.objective;
        c.seed = self.seed;
        c.proxy.per_class = self.per_class;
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
        let p = Protocol::full();
        let runs = p.runs();
        // Table 1: 3 ratios x 6 objectives x 3 seeds; Table 2: 10 counts x
        // 3 seeds, less the 3 runs at K = 128 Table 1 has.
        assert_eq!(runs.len(), 54 + 30 - 3);
        let mut names: Vec<String> = runs.iter().map(Run::name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), runs.len());
        assert!(names.contains(&"traverse-r4-k512-s2".to_string()));
        assert_eq!(Protocol::support_scenes(100, 0.01), 1);
        assert_eq!(Protocol::support_scenes(100, 0.04), 4);
        assert_eq!(ratio_label(0.005), "0.5");
    }
}
