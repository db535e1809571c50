//! A model: backbone, heads and segmenter with the configuration that
//! built them, saved as `model.safetensors` + `model.json`.

use std::fs;
use std::path::{Path, PathBuf};

use candle_core::{DType, Device, Tensor};
use candle_nn::{VarBuilder, VarMap};
use serde::{Deserialize, Serialize};

use super::TrainConfig;
use super::objective::HeadKind;
pub use super::objective::Segmenter;
use crate::bank::health::{BankHealth, bank_health};
use crate::bank::proxy::{ProxyBank, ProxyConfig};
use crate::io::IoError;
use crate::model::{FusedBank, FusedNet, Head, RandLaNet};

/// Version of the model folder's layout and weight names.
pub const FORMAT_VERSION: u32 = 1;

/// `model.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelInfo {
    pub format_version: u32,
    /// The travlab that wrote it.
    pub travlab_version: String,
    /// Architecture and training configuration.
    pub config: TrainConfig,
}

/// A model's two files as bytes.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelFiles {
    /// `model.json`.
    #[serde(with = "serde_bytes")]
    pub json: Vec<u8>,
    /// `model.safetensors`.
    #[serde(with = "serde_bytes")]
    pub weights: Vec<u8>,
}

/// The networks of one training run.
pub struct Model {
    pub config: TrainConfig,
    pub varmap: VarMap,
    pub device: Device,
    pub backbone: RandLaNet,
    /// `h`: traversability.
    pub regression: Head,
    /// `g`: what says traversable or not.
    pub segmenter: Segmenter,
}

impl Model {
    /// Fresh networks for `config` (weights as candle initialises them).
    pub fn new(mut config: TrainConfig) -> candle_core::Result<Model> {
        let head = config.objective.family().head(config.proxy.per_class);
        if let HeadKind::Bank { per_class } = head {
            config.proxy.per_class = per_class;
        }
        let device = Device::Cpu;
        let varmap = VarMap::new();
        let vb = VarBuilder::from_varmap(&varmap, DType::F32, &device);
        let dim = config.backbone.embedding_dim;
        let backbone = RandLaNet::new(&config.backbone, vb.pp("backbone"))?;
        let regression = Head::new(dim, vb.pp("regression"))?;
        let segmenter = match head {
            HeadKind::Bank { .. } => {
                let proxy = ProxyConfig {
                    dim,
                    ..config.proxy.clone()
                };
                Segmenter::Bank(ProxyBank::new(proxy, vb.pp("bank"))?)
            }
            HeadKind::Classifier => Segmenter::Classifier(Head::new(dim, vb.pp("classifier"))?),
        };
        Ok(Model {
            config,
            varmap,
            device,
            backbone,
            regression,
            segmenter,
        })
    }

    /// The proxy bank, for the metric objectives.
    pub fn bank(&self) -> Option<&ProxyBank> {
        match &self.segmenter {
            Segmenter::Bank(bank) => Some(bank),
            Segmenter::Classifier(_) => None,
        }
    }

    /// The proxy bank's health ([`bank_health`]); `members` counts the
    /// points that took each proxy. `None` for `supervised`.
    pub fn bank_health(&self, members: Option<&[u64]>) -> candle_core::Result<Option<BankHealth>> {
        let Some(bank) = self.bank() else {
            return Ok(None);
        };
        let raw = bank.raw().flatten_all()?.to_vec1::<f32>()?;
        let (k, dim) = (bank.config.per_class, bank.config.dim);
        Ok(Some(bank_health(&raw, k, dim, members)))
    }

    /// The inference network and, for the metric objectives, the bank, as
    /// `travlab infer` runs them (no autograd, fused kernels).
    pub fn fused(&self) -> candle_core::Result<(FusedNet, Option<FusedBank>)> {
        let vars = self.varmap.data().lock().expect("varmap lock").clone();
        let net = FusedNet::new(&self.config.backbone, &vars)?;
        let bank = match self.bank() {
            Some(bank) => Some(FusedBank::new(
                bank.normalized()?.flatten_all()?.to_vec1()?,
                bank.config.per_class,
                bank.config.temperature as f32,
            )?),
            None => None,
        };
        Ok((net, bank))
    }

    /// `model.json` and `model.safetensors` as bytes: what [`Model::save`]
    /// writes, for a page that downloads them.
    pub fn to_bytes(&self) -> candle_core::Result<ModelFiles> {
        let data = self.varmap.data().lock().expect("varmap lock");
        let mut tensors: Vec<(String, Tensor)> = data
            .iter()
            .map(|(k, v)| (k.clone(), v.as_tensor().clone()))
            .collect();
        tensors.sort_by(|a, b| a.0.cmp(&b.0));
        let weights = safetensors::serialize(tensors.iter().map(|(k, t)| (k.as_str(), t)), None)
            .map_err(|e| candle_core::Error::Msg(e.to_string()))?;
        let info = ModelInfo {
            format_version: FORMAT_VERSION,
            travlab_version: env!("CARGO_PKG_VERSION").to_string(),
            config: self.config.clone(),
        };
        let json =
            serde_json::to_vec_pretty(&info).map_err(|e| candle_core::Error::Msg(e.to_string()))?;
        Ok(ModelFiles { json, weights })
    }

    /// Writes `dir/model.safetensors` and `dir/model.json`, each atomically.
    pub fn save(&self, dir: &Path) -> Result<(), IoError> {
        fs::create_dir_all(dir).map_err(|e| IoError::io(dir, e))?;
        let weights = dir.join("model.safetensors");
        let json_path = dir.join("model.json");
        let files = self.to_bytes().map_err(|e| IoError::format(&weights, e))?;
        crate::io::remove_stale_temporaries(dir, "model.safetensors");
        let write = |path: &Path, bytes: &[u8]| {
            crate::io::write_atomic(path, |w| {
                w.write_all(bytes)
                    .map_err(|e| crate::io::FormatError::new(e.to_string()))
            })
        };
        write(&weights, &files.weights)?;
        write(&json_path, &files.json)
    }

    /// Reads a model folder. A folder from another format version, or
    /// whose weights do not fit the architecture its `model.json` names,
    /// is refused with the reason.
    pub fn load(dir: &Path) -> Result<Model, IoError> {
        let json_path = dir.join("model.json");
        let weights = dir.join("model.safetensors");
        let json = fs::read(&json_path).map_err(|e| IoError::io(&json_path, e))?;
        let bytes = fs::read(&weights).map_err(|e| IoError::io(&weights, e))?;
        Model::from_bytes(
            &ModelFiles {
                json,
                weights: bytes,
            },
            dir,
        )
    }

    /// A model from its two files' bytes (a browser has no folder); `dir`
    /// names them in errors.
    pub fn from_bytes(files: &ModelFiles, dir: &Path) -> Result<Model, IoError> {
        let json_path = dir.join("model.json");
        let value: serde_json::Value =
            serde_json::from_slice(&files.json).map_err(|e| IoError::format(&json_path, e))?;
        let version = value.get("format_version").and_then(|v| v.as_u64());
        if version != Some(FORMAT_VERSION as u64) {
            return Err(IoError::format(
                &json_path,
                format!(
                    "model format {} is not this travlab's ({FORMAT_VERSION}): retrain it, or use the travlab that wrote it ({})",
                    version.map_or("missing".to_string(), |v| v.to_string()),
                    value
                        .get("travlab_version")
                        .and_then(|v| v.as_str())
                        .unwrap_or("unknown")
                ),
            ));
        }
        let info: ModelInfo =
            serde_json::from_value(value).map_err(|e| IoError::format(&json_path, e))?;
        let model = Model::new(info.config).map_err(|e| IoError::format(&json_path, e))?;
        let weights: PathBuf = dir.join("model.safetensors");
        let tensors = candle_core::safetensors::load_buffer(&files.weights, &model.device)
            .map_err(|e| IoError::format(&weights, e))?;
        {
            let data = model.varmap.data().lock().expect("varmap lock");
            let mut names: Vec<&String> = data.keys().collect();
            names.sort();
            for name in names {
                let var = &data[name];
                let t = tensors.get(name).ok_or_else(|| {
                    IoError::format(&weights, format!("no tensor '{name}': the weights are of a different architecture than model.json describes"))
                })?;
                if t.dims() != var.dims() {
                    return Err(IoError::format(
                        &weights,
                        format!(
                            "tensor '{name}' has shape {:?}, the architecture in model.json needs {:?}",
                            t.dims(),
                            var.dims()
                        ),
                    ));
                }
                var.set(
                    &t.to_dtype(DType::F32)
                        .map_err(|e| IoError::format(&weights, e))?,
                )
                .map_err(|e| IoError::format(&weights, e))?;
            }
        }
        Ok(model)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Neighbourhoods, Norm};
    use crate::spatial::Pyramid;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn small() -> TrainConfig {
        TrainConfig {
            proxy: ProxyConfig {
                per_class: 4,
                ..Default::default()
            },
            ..TrainConfig::default()
        }
    }

    #[test]
    fn a_saved_model_reloads_and_predicts_the_same() {
        let model = Model::new(small()).unwrap();
        let pts: Vec<[f32; 3]> = (0..300)
            .map(|i| {
                [
                    (i % 20) as f32 * 0.1,
                    (i / 20) as f32 * 0.1,
                    (i % 7) as f32 * 0.01,
                ]
            })
            .collect();
        let pyramid = Pyramid::new(&pts, &[4, 4], &mut ChaCha8Rng::seed_from_u64(1));
        let nh = Neighbourhoods::new(&pyramid, &Device::Cpu).unwrap();
        let predict = |m: &Model| {
            let emb = m
                .backbone
                .forward_t(&nh.xyz[0], &nh, Norm::Running)
                .unwrap();
            let t = m
                .regression
                .forward(&emb)
                .unwrap()
                .to_vec1::<f32>()
                .unwrap();
            let bank = m.bank().unwrap();
            let s = bank
                .similarity(&bank.logits(&emb).unwrap())
                .unwrap()
                .to_vec2::<f32>()
                .unwrap();
            (t, s)
        };
        let dir = tempfile::tempdir().unwrap();
        model.save(dir.path()).unwrap();
        let back = Model::load(dir.path()).unwrap();
        assert_eq!(back.config, model.config);
        assert!(
            predict(&model) == predict(&back),
            "identical predictions after a reload"
        );
    }

    #[test]
    fn other_architectures_and_versions_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        Model::new(small()).unwrap().save(dir.path()).unwrap();
        // The same weights described as a wider network.
        let json = dir.path().join("model.json");
        let text = fs::read_to_string(&json).unwrap();
        fs::write(
            &json,
            text.replace("\"embedding_dim\": 32", "\"embedding_dim\": 64"),
        )
        .unwrap();
        let e = Model::load(dir.path()).err().unwrap().to_string();
        assert!(
            e.contains("model.safetensors") && e.contains("shape"),
            "{e}"
        );
        fs::write(
            &json,
            text.replace("\"format_version\": 1", "\"format_version\": 99"),
        )
        .unwrap();
        let e = Model::load(dir.path()).err().unwrap().to_string();
        assert!(e.contains("model format 99"), "{e}");
        let e = Model::load(&dir.path().join("missing"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("model.json"), "{e}");
    }
}
