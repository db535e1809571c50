//! A patch as the network sees it: its pyramid's neighbourhoods, input
//! features and labels in the pyramid's shuffled order.

use candle_core::{Device, Result, Tensor};
use rand_chacha::ChaCha8Rng;

use super::data::Patch;
use crate::model::{BackboneConfig, Neighbourhoods, input_features};
use crate::scene::Label;
use crate::spatial::{Pyramid, shuffled};

/// A patch as the network sees it: neighbourhoods, and the labels in the
/// pyramid's shuffled order.
pub(super) struct Prepared {
    pub nh: Neighbourhoods,
    pub features: Tensor,
    pub labels: Vec<Label>,
    pub traversability: Vec<f32>,
    /// The patch index of each row.
    pub order: Vec<u32>,
}

impl Prepared {
    pub fn new(
        patch: &Patch,
        backbone: &BackboneConfig,
        rng: &mut ChaCha8Rng,
        device: &Device,
    ) -> Result<Prepared> {
        let order = shuffled(patch.points.len(), rng);
        let pyramid = match &patch.neighbours {
            Some(nb) => Pyramid::with_input_neighbours(&patch.points, &backbone.ratios, order, nb),
            None => Pyramid::with_order(&patch.points, &backbone.ratios, order),
        };
        let labels = pyramid
            .order
            .iter()
            .map(|&i| patch.labels[i as usize])
            .collect();
        let traversability = pyramid
            .order
            .iter()
            .map(|&i| patch.traversability[i as usize])
            .collect();
        let nh = Neighbourhoods::new(&pyramid, device)?;
        let features = input_features(
            &nh,
            &pyramid.order,
            patch.intensity.as_deref(),
            backbone.input_channels,
        )?;
        Ok(Prepared {
            nh,
            features,
            labels,
            traversability,
            order: pyramid.order,
        })
    }

    /// Two patches as one batch (query rows first) for the backbone.
    pub fn stack(a: &Prepared, b: &Prepared) -> Result<(Neighbourhoods, Tensor)> {
        Ok((
            Neighbourhoods::stack(&[&a.nh, &b.nh])?,
            Tensor::cat(&[&a.features, &b.features], 0)?,
        ))
    }

    pub fn indices(&self, keep: impl Fn(usize) -> bool) -> Vec<u32> {
        (0..self.labels.len() as u32)
            .filter(|&i| keep(i as usize))
            .collect()
    }
}
