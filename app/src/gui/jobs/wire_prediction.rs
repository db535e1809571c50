//! A prediction as a worker sends it (`#[serde(with)]` on
//! [`super::predict_work::Predicted`]): each per-point vector as one run
//! of little-endian bytes. Serde's own form tags every value; for a
//! 1M-point scan with its embeddings that is tens of millions of items
//! the page decodes on its one thread, seconds without a frame.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_bytes::ByteBuf;
use travlab_core::infer::Prediction;
use travlab_core::spacing::Resampling;

use super::wire_scene::{bytes_of, values_of};

#[derive(Serialize, Deserialize)]
struct Wire {
    /// One byte a point, 0 or 1.
    positive: ByteBuf,
    traversability: ByteBuf,
    masked: ByteBuf,
    margin: ByteBuf,
    proxy: ByteBuf,
    embedding: ByteBuf,
    embedding_dim: usize,
    patches: usize,
    subsampled: usize,
    resampling: Resampling,
}

pub fn serialize<S: Serializer>(p: &Prediction, s: S) -> Result<S::Ok, S::Error> {
    Wire {
        positive: ByteBuf::from(p.positive.iter().map(|&b| b as u8).collect::<Vec<_>>()),
        traversability: ByteBuf::from(bytes_of(&p.traversability)),
        masked: ByteBuf::from(bytes_of(&p.masked)),
        margin: ByteBuf::from(bytes_of(&p.margin)),
        proxy: ByteBuf::from(bytes_of(&p.proxy)),
        embedding: ByteBuf::from(bytes_of(&p.embedding)),
        embedding_dim: p.embedding_dim,
        patches: p.patches,
        subsampled: p.subsampled,
        resampling: p.resampling,
    }
    .serialize(s)
}

pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Prediction, D::Error> {
    let w = Wire::deserialize(d)?;
    // Each vector as long as its bytes say (a prediction's are the scene's
    // length; the wire keeps any as it was).
    fn all<T: bytemuck::Pod, E: serde::de::Error>(b: &ByteBuf, what: &str) -> Result<Vec<T>, E> {
        values_of::<T>(b, b.len() / std::mem::size_of::<T>(), what).map_err(E::custom)
    }
    Ok(Prediction {
        positive: w.positive.iter().map(|&b| b != 0).collect(),
        traversability: all::<f32, D::Error>(&w.traversability, "traversability")?,
        masked: all::<f32, D::Error>(&w.masked, "masked")?,
        margin: all::<f32, D::Error>(&w.margin, "margin")?,
        proxy: all::<i32, D::Error>(&w.proxy, "proxy")?,
        embedding: all::<i8, D::Error>(&w.embedding, "embedding")?,
        embedding_dim: w.embedding_dim,
        patches: w.patches,
        subsampled: w.subsampled,
        resampling: w.resampling,
    })
}

#[cfg(test)]
mod tests {
    use crate::gui::jobs::predict_work::{PredictEvent, Predicted};
    use crate::gui::platform::{decode, encode};
    use travlab_core::infer::Prediction;

    fn predicted(n: usize, dim: usize) -> PredictEvent {
        Ok(Some(Predicted {
            prediction: Prediction {
                positive: (0..n).map(|i| i % 3 == 0).collect(),
                traversability: (0..n).map(|i| i as f32 / n as f32).collect(),
                masked: vec![0.5; n],
                margin: (0..n).map(|i| i as f32 - 7.25).collect(),
                proxy: (0..n as i32).map(|i| i - 1).collect(),
                embedding: (0..n * dim).map(|i| (i % 255) as i8).collect(),
                embedding_dim: dim,
                patches: 4,
                subsampled: n,
                ..Default::default()
            },
            secs: 2.0,
            bank: None,
        }))
    }

    #[test]
    fn a_prediction_crosses_whole_in_about_its_bytes() {
        let sent = predicted(1000, 32);
        let wire = encode(&sent);
        // A byte, 3 floats and an i32 a point, with its 32 embedding bytes.
        assert!(
            wire.len() < 1000 * (1 + 12 + 4 + 32) + 400,
            "{} bytes",
            wire.len()
        );
        let back = decode::<PredictEvent>(&wire).unwrap().unwrap().unwrap();
        let want = sent.unwrap().unwrap();
        assert_eq!(back.prediction, want.prediction);
        assert_eq!(back.secs, 2.0);
    }
}
