//! RandLA-Net: encoder of dilated residual blocks with random
//! down-sampling, decoder with nearest up-sampling and skip connections,
//! and an l2-normalised embedding per point.

use std::sync::Arc;

use candle_core::{D, Device, Result, Tensor};
use candle_nn::VarBuilder;

use super::BackboneConfig;
use super::layers::{DilatedResidualBlock, Norm, SharedMlp};
use super::ops::gather_max;
use crate::spatial::Pyramid;

/// Rows of `x` scaled to unit length.
pub fn l2_normalize(x: &Tensor) -> Result<Tensor> {
    let norm = x
        .sqr()?
        .sum_keepdim(D::Minus1)?
        .sqrt()?
        .clamp(1e-12, f64::MAX)?;
    x.broadcast_div(&norm)
}

/// A patch's neighbourhoods, one entry per encoder layer, from a
/// [`Pyramid`]: the points as tensors, the neighbour lists as the plain
/// indices the pooling ops take.
#[derive(Clone, Debug, Default)]
pub struct Neighbourhoods {
    /// Points of each layer, `(n_l, 3)`, plus the coarsest.
    pub xyz: Vec<Tensor>,
    /// Points of each layer (without the coarsest), for the geometry.
    pub points: Vec<Arc<Vec<[f32; 3]>>>,
    /// `n_l * K` neighbours within layer `l`.
    pub neighbours: Vec<Arc<Vec<u32>>>,
    /// `n_{l+1} * K` neighbours in layer `l` of the points of layer `l + 1`.
    pub pool: Vec<Arc<Vec<u32>>>,
    /// `(n_l)` nearest point of layer `l + 1`.
    pub up: Vec<Tensor>,
}

impl Neighbourhoods {
    pub fn new(pyramid: &Pyramid, device: &Device) -> Result<Neighbourhoods> {
        let tensor = |p: &[[f32; 3]]| {
            Tensor::from_iter(p.iter().flatten().copied(), device)?.reshape(((), 3))
        };
        let mut nh = Neighbourhoods::default();
        for layer in &pyramid.layers {
            nh.xyz.push(tensor(&layer.points)?);
            nh.points.push(Arc::new(layer.points.clone()));
            nh.neighbours.push(Arc::new(layer.neighbours.clone()));
            nh.pool.push(Arc::new(layer.pool.clone()));
            nh.up
                .push(Tensor::from_slice(&layer.up, layer.up.len(), device)?);
        }
        nh.xyz.push(tensor(&pyramid.bottom)?);
        Ok(nh)
    }

    /// Several patches as one batch: each layer's points one after the
    /// other, every index shifted to its patch's rows. Batch norm then
    /// takes its statistics over all of them.
    pub fn stack(parts: &[&Neighbourhoods]) -> Result<Neighbourhoods> {
        let Some(first) = parts.first() else {
            candle_core::bail!("no patches to stack");
        };
        let layers = first.points.len();
        if parts.iter().any(|p| p.points.len() != layers) {
            candle_core::bail!("patches of different depths");
        }
        let shifted = |lists: &[&[u32]], sizes: &[usize]| -> Vec<u32> {
            let mut offset = 0u32;
            let mut out = Vec::with_capacity(lists.iter().map(|l| l.len()).sum());
            for (list, &size) in lists.iter().zip(sizes) {
                out.extend(list.iter().map(|&i| i + offset));
                offset += size as u32;
            }
            out
        };
        let mut nh = Neighbourhoods::default();
        for l in 0..=layers {
            let xyz: Vec<&Tensor> = parts.iter().map(|p| &p.xyz[l]).collect();
            nh.xyz.push(Tensor::cat(&xyz, 0)?);
        }
        for l in 0..layers {
            let sizes: Vec<usize> = parts.iter().map(|p| p.points[l].len()).collect();
            let coarser = parts
                .iter()
                .map(|p| p.xyz[l + 1].dim(0))
                .collect::<Result<Vec<_>>>()?;
            nh.points.push(Arc::new(
                parts
                    .iter()
                    .flat_map(|p| p.points[l].iter().copied())
                    .collect(),
            ));
            let lists: Vec<&[u32]> = parts.iter().map(|p| &p.neighbours[l][..]).collect();
            nh.neighbours.push(Arc::new(shifted(&lists, &sizes)));
            let lists: Vec<&[u32]> = parts.iter().map(|p| &p.pool[l][..]).collect();
            nh.pool.push(Arc::new(shifted(&lists, &sizes)));
            let ups = parts
                .iter()
                .map(|p| p.up[l].to_vec1::<u32>())
                .collect::<Result<Vec<_>>>()?;
            let lists: Vec<&[u32]> = ups.iter().map(|u| &u[..]).collect();
            let up = shifted(&lists, &coarser);
            nh.up
                .push(Tensor::from_slice(&up, up.len(), first.xyz[0].device())?);
        }
        Ok(nh)
    }
}

/// The backbone's input: xyz relative to the patch centre, plus intensity
/// when the backbone takes 4 channels. `order[j]` is the patch index of the
/// pyramid's point `j`; intensity is indexed by patch point.
pub fn input_features(
    nh: &Neighbourhoods,
    order: &[u32],
    intensity: Option<&[f32]>,
    channels: usize,
) -> Result<Tensor> {
    let xyz: Vec<[f32; 3]> = nh.xyz[0]
        .to_vec2::<f32>()?
        .into_iter()
        .map(|r| [r[0], r[1], r[2]])
        .collect();
    let rows = input_rows(&xyz, order, intensity, channels)?;
    Tensor::from_vec(rows, (xyz.len(), channels), nh.xyz[0].device())
}

/// [`input_features`] as row-major `(n, channels)` values, from the
/// pyramid's first-layer points (the fused network's input).
pub fn input_rows(
    xyz: &[[f32; 3]],
    order: &[u32],
    intensity: Option<&[f32]>,
    channels: usize,
) -> Result<Vec<f32>> {
    match (channels, intensity) {
        (3, _) => Ok(xyz.iter().flatten().copied().collect()),
        (4, Some(v)) => Ok(xyz
            .iter()
            .zip(order)
            .flat_map(|(p, &i)| [p[0], p[1], p[2], v[i as usize]])
            .collect()),
        (4, None) => candle_core::bail!(
            "the model takes intensity (4 input channels) and this scene has none"
        ),
        (c, _) => candle_core::bail!("{c} input channels: 3 (xyz) or 4 (xyz, intensity)"),
    }
}

/// The backbone `f`: per-point features of the patch's first layer in,
/// unit embeddings `(n, d)` out (in the pyramid's shuffled order).
#[derive(Clone, Debug)]
pub struct RandLaNet {
    input: SharedMlp,
    encoder: Vec<DilatedResidualBlock>,
    middle: SharedMlp,
    decoder: Vec<SharedMlp>,
    fc1: SharedMlp,
    fc2: SharedMlp,
    embed: SharedMlp,
}

impl RandLaNet {
    pub fn new(config: &BackboneConfig, vb: VarBuilder) -> Result<RandLaNet> {
        let slope = config.leaky_slope;
        let input = SharedMlp::new(config.input_channels, 8, true, Some(slope), vb.pp("input"))?;
        let mut encoder = Vec::new();
        // Channels of the skip connections: the first block's output at
        // full resolution, then each down-sampled output.
        let mut skips = Vec::new();
        let mut c = 8;
        for (i, &d_out) in config.widths.iter().enumerate() {
            encoder.push(DilatedResidualBlock::new(
                c,
                d_out,
                config.encoding,
                slope,
                vb.pp("encoder").pp(i),
            )?);
            c = 2 * d_out;
            if i == 0 {
                skips.push(c);
            }
            skips.push(c);
        }
        let middle = SharedMlp::new(c, c, true, Some(slope), vb.pp("middle"))?;
        let mut decoder = Vec::new();
        for j in 0..config.widths.len() {
            let skip = skips[skips.len() - j - 2];
            decoder.push(SharedMlp::new(
                skip + c,
                skip,
                true,
                Some(slope),
                vb.pp("decoder").pp(j),
            )?);
            c = skip;
        }
        Ok(RandLaNet {
            input,
            encoder,
            middle,
            decoder,
            fc1: SharedMlp::new(c, 64, true, Some(slope), vb.pp("fc1"))?,
            fc2: SharedMlp::new(64, 32, true, Some(slope), vb.pp("fc2"))?,
            embed: SharedMlp::new(32, config.embedding_dim, false, None, vb.pp("embed"))?,
        })
    }

    /// `features (n_0, c_in)` -> unit embeddings `(n_0, d)`.
    pub fn forward_t(&self, features: &Tensor, nh: &Neighbourhoods, norm: Norm) -> Result<Tensor> {
        let mut f = self.input.forward_t(features, norm)?;
        let mut skips = Vec::new();
        for (l, block) in self.encoder.iter().enumerate() {
            let encoded = block.forward_t(&f, &nh.points[l], &nh.neighbours[l], norm)?;
            // Random down-sampling: max over each kept point's neighbourhood.
            let sampled = gather_max(&encoded, &nh.pool[l])?;
            if l == 0 {
                skips.push(encoded);
            }
            skips.push(sampled.clone());
            f = sampled;
        }
        f = self.middle.forward_t(&f, norm)?;
        let layers = self.encoder.len();
        for (j, mlp) in self.decoder.iter().enumerate() {
            // Nearest up-sampling to layer `layers - j - 1`, then the skip.
            let skip = &skips[skips.len() - j - 2];
            f = mlp.forward_up(skip, &f, &nh.up[layers - j - 1], norm)?;
        }
        let f = self.fc2.forward_t(&self.fc1.forward_t(&f, norm)?, norm)?;
        l2_normalize(&self.embed.forward_t(&f, norm)?)
    }
}

/// A head on the embeddings: an MLP to one value, through a sigmoid
/// (`h`: traversability; `g`: the supervised baseline's segmentation).
#[derive(Clone, Debug)]
pub struct Head {
    hidden: SharedMlp,
    out: SharedMlp,
}

impl Head {
    pub fn new(embedding_dim: usize, vb: VarBuilder) -> Result<Head> {
        Ok(Head {
            hidden: SharedMlp::new(embedding_dim, 32, false, Some(0.2), vb.pp("hidden"))?,
            out: SharedMlp::new(32, 1, false, None, vb.pp("out"))?,
        })
    }

    /// The logit before the sigmoid, `(n)`.
    pub fn logit(&self, x: &Tensor) -> Result<Tensor> {
        self.out
            .forward_t(&self.hidden.forward_t(x, Norm::Running)?, Norm::Running)?
            .squeeze(1)
    }

    /// `sigmoid(logit)`, `(n)` in [0, 1].
    pub fn forward(&self, x: &Tensor) -> Result<Tensor> {
        candle_nn::ops::sigmoid(&self.logit(x)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Encoding;
    use candle_core::DType;
    use candle_nn::VarMap;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn patch(n: usize) -> Vec<[f32; 3]> {
        let side = (n as f32).sqrt() as usize;
        (0..n)
            .map(|i| {
                [
                    (i % side) as f32 * 0.1,
                    (i / side) as f32 * 0.1,
                    ((i * 7) % 5) as f32 * 0.02,
                ]
            })
            .collect()
    }

    #[test]
    fn stacked_patches_predict_as_each_alone_on_running_statistics() {
        let config = BackboneConfig::default();
        let dev = Device::Cpu;
        let vm = VarMap::new();
        let net = RandLaNet::new(&config, VarBuilder::from_varmap(&vm, DType::F32, &dev)).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let a: Vec<[f32; 3]> = patch(1024);
        let b: Vec<[f32; 3]> = patch(600)
            .iter()
            .map(|p| [p[1], p[0] * 2.0, -p[2]])
            .collect();
        let nh: Vec<Neighbourhoods> = [&a, &b]
            .iter()
            .map(|p| Neighbourhoods::new(&Pyramid::new(p, &config.ratios, &mut rng), &dev).unwrap())
            .collect();
        let stacked = Neighbourhoods::stack(&[&nh[0], &nh[1]]).unwrap();
        assert_eq!(stacked.xyz[0].dims(), &[1624, 3]);
        let alone: Vec<Vec<Vec<f32>>> = nh
            .iter()
            .map(|n| {
                let emb = net.forward_t(&n.xyz[0], n, Norm::Running).unwrap();
                emb.to_vec2::<f32>().unwrap()
            })
            .collect();
        let together = net
            .forward_t(&stacked.xyz[0], &stacked, Norm::Running)
            .unwrap()
            .to_vec2::<f32>()
            .unwrap();
        let expected: Vec<&Vec<f32>> = alone.iter().flatten().collect();
        assert_eq!(together.len(), expected.len());
        for (t, e) in together.iter().zip(expected) {
            for (x, y) in t.iter().zip(e) {
                assert!((x - y).abs() < 1e-5, "{x} vs {y}");
            }
        }
        // With batch statistics the batch is one: the rows differ from alone.
        let trained = net
            .forward_t(&stacked.xyz[0], &stacked, Norm::TRAIN)
            .unwrap();
        let first = net.forward_t(&nh[0].xyz[0], &nh[0], Norm::TRAIN).unwrap();
        let diff = (trained.narrow(0, 0, 1024).unwrap() - first)
            .unwrap()
            .abs()
            .unwrap()
            .max_all()
            .unwrap()
            .to_scalar::<f32>()
            .unwrap();
        assert!(diff > 1e-4, "joint statistics change the patch's rows");
    }

    #[test]
    fn shapes_through_the_network() {
        for encoding in [Encoding::Relative, Encoding::WithGlobal] {
            let config = BackboneConfig {
                encoding,
                ..BackboneConfig::default()
            };
            let pts = patch(1024);
            let pyramid = Pyramid::new(&pts, &config.ratios, &mut ChaCha8Rng::seed_from_u64(1));
            let dev = Device::Cpu;
            let nh = Neighbourhoods::new(&pyramid, &dev).unwrap();
            assert_eq!(nh.xyz[2].dims(), &[64, 3]);
            let vm = VarMap::new();
            let vb = VarBuilder::from_varmap(&vm, DType::F32, &dev);
            let net = RandLaNet::new(&config, vb.pp("backbone")).unwrap();
            let head = Head::new(config.embedding_dim, vb.pp("h")).unwrap();
            let features = nh.xyz[0].clone();
            let emb = net.forward_t(&features, &nh, Norm::TRAIN).unwrap();
            assert_eq!(emb.dims(), &[1024, 32]);
            let norms = emb.sqr().unwrap().sum(1).unwrap().to_vec1::<f32>().unwrap();
            assert!(
                norms.iter().all(|n| (n - 1.0).abs() < 1e-4),
                "unit embeddings"
            );
            let t = head.forward(&emb).unwrap().to_vec1::<f32>().unwrap();
            assert_eq!(t.len(), 1024);
            assert!(t.iter().all(|v| (0.0..=1.0).contains(v)));
            // Every trainable weight gets a gradient.
            let loss = head.forward(&emb).unwrap().mean_all().unwrap();
            let grads = loss.backward().unwrap();
            let data = vm.data().lock().unwrap();
            let missing: Vec<&String> = data
                .iter()
                .filter(|(name, _)| !name.contains("running"))
                // Batch norm removes a linear bias before it: training
                // leaves the bias out of the product, so it gets none.
                .filter(|(name, _)| {
                    let layer = name.strip_suffix(".linear.bias");
                    layer.is_none_or(|l| !data.contains_key(&format!("{l}.norm.weight")))
                })
                .filter(|(_, v)| grads.get(v.as_tensor()).is_none())
                .map(|(name, _)| name)
                .collect();
            assert!(missing.is_empty(), "no gradient for {missing:?}");
        }
    }
}
