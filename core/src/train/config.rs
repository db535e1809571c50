//! The training configuration: the paper's defaults in one serde struct
//! (a TOML file overrides any field).

use serde::{Deserialize, Serialize};

use crate::spacing::ResampleBy;

use super::augment::AugmentConfig;
pub use super::epoch_support::ReinitEmbeddings;
use crate::bank::proxy::ProxyConfig;
pub use crate::bank::reinit::ReinitFrom;
pub use crate::fewshot::FewShotConfig;
use crate::model::BackboneConfig;

pub use super::objective::Objective;

/// Everything a training run depends on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    pub objective: Objective,
    pub epochs: usize,
    /// Steps (episodes) an epoch: the schedule's unit, so that a set of one
    /// scan and a set of a hundred both train that many steps an epoch.
    /// Query scenes are taken in shuffled turns. 0: one step per query scene.
    pub steps_per_epoch: usize,
    pub seed: u64,
    /// Adam's initial learning rate.
    pub learning_rate: f64,
    /// Exponential decay: the rate is multiplied by this after each epoch.
    pub learning_rate_decay: f64,
    /// Epochs at the start in which only the proxy bank is optimised.
    pub warmup_epochs: usize,
    /// The warm-up comes on top of `epochs` (the network trains `epochs`
    /// epochs whatever the objective, and its rate decays only after the
    /// warm-up), so that objectives compare at equal network steps; else
    /// the paper's protocol: the warm-up is the first of `epochs`, and the
    /// bank objectives train their network for fewer steps than `supervised`.
    pub warmup_on_top: bool,
    /// Points per patch (the k nearest of a random seed point).
    pub patch_points: usize,
    /// Grid sub-sampling cell of every scene, in training and inference
    /// (RandLA-Net's 0.06 m); 0 keeps every point.
    pub grid_m: f32,
    /// The point spacing (median distance to the 16th neighbour, after the
    /// grid) the training scenes are brought to and inference brings every
    /// scene to. 0: `travlab train` takes the sparsest training scene's and
    /// records it here; a model whose `model.json` has 0 predicts at `grid_m`.
    pub point_spacing_m: f32,
    /// How a scene denser than `point_spacing_m` is brought to it: `thin`
    /// (a seeded random share of its points) or `grid` (a coarser cell).
    pub resample_by: ResampleBy,
    /// Epochs over which proxy membership is counted: empty proxies are
    /// re-initialised at the end of each such span. 0: one pass over the
    /// query scenes (the paper's Algorithm 1: its epoch is one episode per
    /// query scene), as many epochs as take every query scene once.
    pub membership_epochs: usize,
    /// Mixture components per class for re-initialisation; 0: as many as
    /// the class has empty proxies (at least one).
    pub em_components: usize,
    pub em_iterations: usize,
    /// vMF concentration of the EM components.
    pub em_concentration: f32,
    /// Perturbation of a re-initialised proxy (per coordinate, before it is
    /// normalised); a draw within cosine 0.9 of another proxy of its class
    /// is drawn again, the perturbation doubling every 8 tries.
    pub reinit_sigma: f32,
    /// What an empty proxy is drawn from: an EM centre of its class
    /// (`centres`), or a support embedding drawn by a centre's
    /// responsibility (`members`).
    pub reinit_from: ReinitFrom,
    /// With `reinit_from = "centres"`: empty proxies of a class take its EM
    /// centres in turn (a random order of the centres, again once all are
    /// taken), instead of each drawing one at random.
    pub reinit_share_centres: bool,
    /// A re-initialised proxy gets the mean norm of its class's other
    /// proxies instead of norm 1, so that Adam turns it as fast as them.
    pub reinit_bank_scale: bool,
    /// A re-initialised proxy restarts in Adam (moments zeroed, its own
    /// bias corrections: a fresh optimiser's first steps); else it keeps
    /// its moments, as overwriting a parameter's rows leaves an
    /// optimiser's state (the paper says nothing of it). Restarted, proxies
    /// step a full rate per coordinate from their first update, however
    /// small their gradient, and merge more (app/docs/TRAINING.md).
    pub reinit_reset_moments: bool,
    /// No re-initialisation in this many last epochs, so the bank settles
    /// before the model is saved.
    pub reinit_stop_epochs: usize,
    /// Balanced patches of each support scene embedded for EM; 0: as many
    /// as its labelled points fill (the whole support set, as the paper's
    /// Algorithm 1 feeds it).
    pub reinit_support_patches: usize,
    /// At most this many labelled support points per class go to EM (a
    /// seeded random share of those embedded); 0: all of them.
    pub reinit_support_points: usize,
    /// Where EM's support embeddings come from: the epoch's own steps
    /// (`steps`, no forward at the epoch's end) or balanced patches
    /// embedded afresh (`fresh`). `steps` needs `reinit_batch_stats` (the
    /// steps embed on batch statistics); without it they are fresh.
    pub reinit_embeddings: ReinitEmbeddings,
    /// The proxies' learning rate as a multiple of the network's
    /// (SoftTriple's code gives proxies 100 times the model's).
    pub proxy_learning_rate_factor: f64,
    /// Embed the support data for EM as the loss sees it, on batch
    /// statistics next to a query patch (the space the proxies are trained
    /// in), instead of on the running statistics as inference does.
    pub reinit_batch_stats: bool,
    /// The last this many training steps of each epoch average their batch
    /// statistics into every batch norm's running statistics (an equal
    /// mean, where the running average of the other steps weights the
    /// latest a tenth): the statistics inference uses, of the weights the
    /// epoch ends with, at no cost beyond the steps themselves.
    pub norm_calibration_steps: usize,
    /// Random patches of the training scenes, forwarded after a fresh
    /// run's last step, whose batch statistics become the running ones of
    /// the model saved; 0: it keeps the last steps' mean, as every epoch
    /// before does. The steps' mean lies closer to 32 fresh patches'
    /// statistics than 16 fresh patches do, and scores level with them
    /// (app/docs/TRAINING.md), so it costs no forward.
    pub norm_calibration_patches: usize,
    /// The same for a fine-tune, whose steps' patches sit on its few
    /// strokes: its statistics come from patches anywhere, as inference
    /// lays them.
    pub fine_tune_calibration_patches: usize,
    /// Each episode's query and support patches go through the backbone as
    /// one batch, so batch norm takes its statistics over both (as
    /// RandLA-Net normalises a batch of clouds); else each patch is
    /// normalised by its own.
    pub joint_norm: bool,
    /// A fine-tune leaves every batch norm's running statistics as the
    /// model it starts from has them (its steps still normalise by their
    /// batches'), instead of re-estimating them on its own scenes. Off: on
    /// a real scan the re-estimate is worth 0.15 mIoU, on synthetic scenes
    /// keeping them 0.01 (app/docs/TRAINING.md, Fine-tuning). Fresh runs
    /// always update them.
    pub fine_tune_keeps_norms: bool,
    /// Set by a fine-tune (and recorded in its model.json, so a resumed
    /// one knows it); a fresh run clears it.
    pub fine_tune: bool,
    /// Augmentation of the training patches.
    pub augment: AugmentConfig,
    pub backbone: BackboneConfig,
    pub proxy: ProxyConfig,
    /// ProtoNet's and MPTI's constants (their prototypes per class are
    /// `proxy.per_class` for MPTI, one for ProtoNet).
    pub fewshot: FewShotConfig,
}

/// A configuration that cannot train, with what to change.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct InvalidConfig(pub &'static str);

impl TrainConfig {
    /// Checks what the trainer needs of the settings: `Trainer::new` and
    /// `Trainer::fine_tune` refuse a configuration that fails it, and the
    /// command line and the app's training panel ask first, before they
    /// load the scenes.
    pub fn validate(&self) -> Result<(), InvalidConfig> {
        let fails = [
            (self.epochs == 0, "epochs must be at least 1"),
            (self.patch_points < 64, "patch_points must be at least 64"),
            (
                !(self.grid_m >= 0.0 && self.grid_m.is_finite()),
                "grid_m must be 0 (no sub-sampling) or a positive size in metres",
            ),
            (
                !matches!(self.backbone.input_channels, 3 | 4),
                "backbone.input_channels must be 3 (xyz) or 4 (xyz and intensity)",
            ),
            (
                self.proxy.per_class == 0,
                "the bank needs at least one proxy per class",
            ),
            (
                !(self.reinit_sigma >= 0.0 && self.reinit_sigma.is_finite()),
                "reinit_sigma must be 0 or positive",
            ),
            (
                !(self.learning_rate > 0.0 && self.learning_rate.is_finite()),
                "learning_rate must be positive",
            ),
        ];
        match fails.into_iter().find(|(fails, _)| *fails) {
            Some((_, why)) => Err(InvalidConfig(why)),
            None => Ok(()),
        }
    }

    /// A fine-tune's epochs and starting rate by default: a third of this
    /// run's epochs, from the rate its last epoch trained at.
    pub fn fine_tune_defaults(&self) -> (usize, f64) {
        let last = self.epochs.saturating_sub(1) as i32;
        (
            (self.epochs / 3).max(1),
            self.learning_rate * self.learning_rate_decay.powi(last),
        )
    }

    /// Whether the network is frozen in epoch `epoch` (the warm-up of the
    /// bank objectives).
    pub fn warmup_at(&self, epoch: usize) -> bool {
        self.objective.learns_bank() && epoch < self.warmup_epochs
    }

    /// Epochs of the whole run: `epochs`, plus the warm-up when it comes on
    /// top.
    pub fn run_epochs(&self) -> usize {
        if self.warmup_on_top && self.objective.learns_bank() {
            self.epochs + self.warmup_epochs
        } else {
            self.epochs
        }
    }

    /// Epochs in which the network trains.
    pub fn network_epochs(&self) -> usize {
        (0..self.run_epochs())
            .filter(|&e| !self.warmup_at(e))
            .count()
    }

    /// Fresh patches the saved model's norms are calibrated on after the
    /// run's last step (0: none).
    pub fn calibration_patches(&self) -> usize {
        if self.fine_tune {
            self.fine_tune_calibration_patches
        } else {
            self.norm_calibration_patches
        }
    }

    /// Epochs over which membership is counted with `query_scenes` query
    /// scenes: `membership_epochs`, or the epochs of one pass over them.
    pub fn membership_span(&self, query_scenes: usize) -> usize {
        match self.membership_epochs {
            0 => query_scenes
                .div_ceil(self.epoch_steps(query_scenes).max(1))
                .max(1),
            n => n,
        }
    }

    /// Steps an epoch with `query_scenes` query scenes.
    pub fn epoch_steps(&self, query_scenes: usize) -> usize {
        match self.steps_per_epoch {
            0 => query_scenes,
            n => n,
        }
    }
}

impl Default for TrainConfig {
    fn default() -> TrainConfig {
        TrainConfig {
            objective: Objective::Traverse,
            epochs: 50,
            // The paper's epoch: one episode per each of its 98 query scenes.
            steps_per_epoch: 98,
            seed: 0,
            learning_rate: 1e-4,
            learning_rate_decay: 0.95,
            warmup_epochs: 5,
            warmup_on_top: false,
            patch_points: 45_056,
            grid_m: 0.06,
            point_spacing_m: 0.0,
            resample_by: ResampleBy::Thin,
            membership_epochs: 0,
            // One component per empty proxy, each centre taken once
            // (app/docs/experiments/distinct-proxies.md).
            em_components: 0,
            em_iterations: 20,
            em_concentration: 20.0,
            reinit_sigma: 0.01,
            reinit_from: ReinitFrom::Centres,
            // A bank that stays healthy, chosen on a validation set of other
            // worlds (app/docs/experiments/healthy-bank.md).
            reinit_share_centres: true,
            reinit_bank_scale: true,
            reinit_reset_moments: false,
            reinit_stop_epochs: 5,
            reinit_support_patches: 0,
            reinit_support_points: 16_384,
            reinit_embeddings: ReinitEmbeddings::Steps,
            proxy_learning_rate_factor: 100.0,
            reinit_batch_stats: true,
            norm_calibration_steps: 16,
            norm_calibration_patches: 0,
            fine_tune_calibration_patches: 16,
            joint_norm: true,
            fine_tune_keeps_norms: false,
            fine_tune: false,
            augment: AugmentConfig::default(),
            backbone: BackboneConfig::default(),
            proxy: ProxyConfig::default(),
            fewshot: FewShotConfig::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validate_names_the_first_setting_that_cannot_train() {
        assert_eq!(TrainConfig::default().validate(), Ok(()));
        let bad = |f: fn(&mut TrainConfig)| {
            let mut c = TrainConfig::default();
            f(&mut c);
            c.validate().unwrap_err().to_string()
        };
        assert_eq!(bad(|c| c.epochs = 0), "epochs must be at least 1");
        assert!(bad(|c| c.patch_points = 63).starts_with("patch_points"));
        assert!(bad(|c| c.grid_m = f32::NAN).starts_with("grid_m"));
        assert!(bad(|c| c.backbone.input_channels = 5).starts_with("backbone.input_channels"));
        assert!(bad(|c| c.proxy.per_class = 0).contains("one proxy per class"));
        assert!(bad(|c| c.reinit_sigma = -1.0).starts_with("reinit_sigma"));
        assert!(bad(|c| c.learning_rate = 0.0).starts_with("learning_rate"));
        assert_eq!(
            bad(|c| {
                c.epochs = 0;
                c.learning_rate = 0.0
            }),
            "epochs must be at least 1"
        );
    }

    #[test]
    fn names_round_trip_and_toml_overrides() {
        for o in Objective::ALL {
            assert_eq!(Objective::from_name(o.name()), Some(o));
        }
        assert_eq!(Objective::from_name("nope"), None);
        let c: TrainConfig =
            toml::from_str("objective = \"proxy\"\nepochs = 3\n[proxy]\nper_class = 8\n").unwrap();
        assert_eq!(c.objective, Objective::Proxy);
        assert_eq!((c.epochs, c.proxy.per_class, c.proxy.dim), (3, 8, 32));
        assert_eq!(c.learning_rate, 1e-4);
        assert!(
            toml::from_str::<TrainConfig>("epoch = 3").is_err(),
            "unknown keys are refused"
        );
        // A key written below a table lands in it: refused there too, not
        // silently dropped.
        for table in ["backbone", "proxy", "augment"] {
            let text = format!("[{table}]\nreinit_share_centres = false\n");
            assert!(toml::from_str::<TrainConfig>(&text).is_err(), "{table}");
        }
    }
}
