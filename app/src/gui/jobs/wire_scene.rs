//! A scene as a worker sends it: each per-point vector as one run of
//! little-endian bytes. Serde's own form of a [`Scene`] writes a label as
//! its name and a position as three floats, each tagged: for a 4M-point
//! scan that is tens of megabytes more, and seconds, on every crossing.

use serde::{Deserialize, Serialize};
use travlab_core::Scene;
use travlab_core::scene::Label;

#[derive(Debug, Serialize, Deserialize)]
pub struct WireScene {
    origin_m: [f64; 3],
    #[serde(with = "serde_bytes")]
    positions_m: Vec<u8>,
    intensity: Option<serde_bytes::ByteBuf>,
    /// One byte a point, the label's stored value.
    #[serde(with = "serde_bytes")]
    labels: Vec<u8>,
    traversability: Option<serde_bytes::ByteBuf>,
    class_ids: Option<serde_bytes::ByteBuf>,
}

pub(super) fn bytes_of<T: bytemuck::NoUninit>(v: &[T]) -> Vec<u8> {
    bytemuck::cast_slice(v).to_vec()
}

/// The values of `bytes` (read unaligned), `n` of them, or why not.
pub(super) fn values_of<T: bytemuck::Pod>(
    bytes: &[u8],
    n: usize,
    what: &str,
) -> Result<Vec<T>, String> {
    let size = std::mem::size_of::<T>();
    if bytes.len() != n * size {
        return Err(format!(
            "{what}: {} bytes for {n} points of {size}",
            bytes.len()
        ));
    }
    Ok(bytemuck::pod_collect_to_vec(bytes))
}

/// Positions as one run of bytes, for `#[serde(with)]` (a model run's).
pub mod positions {
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(p: &[[f32; 3]], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(bytemuck::cast_slice(p))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<[f32; 3]>, D::Error> {
        let bytes = serde_bytes::ByteBuf::deserialize(d)?;
        let flat = crate::gui::jobs::wire_scene::values_of::<f32>(
            &bytes,
            bytes.len() / 12 * 3,
            "positions",
        )
        .map_err(D::Error::custom)?;
        Ok(flat.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect())
    }
}

impl From<&Scene> for WireScene {
    fn from(s: &Scene) -> WireScene {
        let opt = |v: Option<Vec<u8>>| v.map(serde_bytes::ByteBuf::from);
        WireScene {
            origin_m: s.origin_m,
            positions_m: bytes_of(&s.positions_m),
            intensity: opt(s.intensity.as_deref().map(bytes_of)),
            labels: s.labels.iter().map(|l| *l as u8).collect(),
            traversability: opt(s.traversability.as_deref().map(bytes_of)),
            class_ids: opt(s.class_ids.as_deref().map(bytes_of)),
        }
    }
}

impl TryFrom<WireScene> for Scene {
    type Error = String;

    fn try_from(w: WireScene) -> Result<Scene, String> {
        let n = w.labels.len();
        let positions: Vec<f32> = values_of(&w.positions_m, n * 3, "positions")?;
        let labels = w
            .labels
            .iter()
            .map(|&v| Label::from_u8(v).ok_or_else(|| format!("label value {v}")))
            .collect::<Result<Vec<_>, _>>()?;
        let f32s = |b: Option<serde_bytes::ByteBuf>, what| {
            b.map(|b| values_of::<f32>(&b, n, what)).transpose()
        };
        Ok(Scene {
            origin_m: w.origin_m,
            positions_m: positions
                .chunks_exact(3)
                .map(|p| [p[0], p[1], p[2]])
                .collect(),
            intensity: f32s(w.intensity, "intensity")?,
            labels,
            traversability: f32s(w.traversability, "traversability")?,
            class_ids: w
                .class_ids
                .map(|b| values_of::<u16>(&b, n, "class ids"))
                .transpose()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::platform::{decode, encode};

    #[test]
    fn a_scene_crosses_whole_and_small() {
        let mut s = Scene::from_positions(vec![[1.0, -2.5, 3.25], [0.0, 0.5, f32::MAX]]);
        s.origin_m = [500_000.5, 4_000_000.25, 12.0];
        s.labels = vec![Label::Negative, Label::Positive];
        s.intensity = Some(vec![0.25, 7.0]);
        s.traversability = Some(vec![f32::NAN, 0.75]);
        s.class_ids = Some(vec![40, 65_535]);
        let wire = encode(&WireScene::from(&s));
        let back = Scene::try_from(decode::<WireScene>(&wire).unwrap()).unwrap();
        assert_eq!(back, s);
        // 2 points: 24 bytes of positions, 2 of labels, 8 + 8 + 4 more.
        assert!(wire.len() < 24 + 2 + 20 + 120, "{} bytes", wire.len());
        let plain = Scene::from_positions(vec![[0.0; 3]; 1000]);
        let sent = encode(&WireScene::from(&plain)).len();
        assert!(sent < 13 * 1000 + 200, "{sent} bytes for 1000 points");
    }

    #[test]
    fn positions_cross_as_their_bytes() {
        #[derive(serde::Serialize, serde::Deserialize)]
        struct P(#[serde(with = "positions")] Vec<[f32; 3]>);
        let p = P((0..100).map(|i| [i as f32, -0.5, f32::MAX]).collect());
        let wire = encode(&p);
        assert!(wire.len() < 1200 + 16, "{} bytes", wire.len());
        assert_eq!(decode::<P>(&wire).unwrap().0, p.0);
    }

    #[test]
    fn a_short_or_bad_vector_is_refused() {
        let s = Scene::from_positions(vec![[0.0; 3]; 3]);
        let mut w = WireScene::from(&s);
        w.positions_m.pop();
        assert!(Scene::try_from(w).unwrap_err().contains("positions"));
        let mut w = WireScene::from(&s);
        w.labels[1] = 9;
        assert!(Scene::try_from(w).unwrap_err().contains("label value 9"));
    }
}
