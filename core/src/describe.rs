//! Summaries of scenes and scene sets (what `travlab info` prints).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::classmap::semantic_kitti_name;
use crate::io::las::asprs_class_name;
use crate::io::{Format, SceneFile};
use crate::scene::Label;
use crate::synth::class_name as synth_class_name;

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct LabelCounts {
    pub unlabeled: usize,
    pub positive: usize,
    pub negative: usize,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ClassCount {
    pub id: u16,
    pub name: Option<&'static str>,
    pub count: usize,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct TraversabilityStats {
    /// Points with a known value (not NaN).
    pub known: usize,
    pub min: f32,
    pub mean: f32,
    pub max: f32,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SceneInfo {
    pub path: String,
    pub format: String,
    pub points: usize,
    pub origin_m: [f64; 3],
    /// World bounds (origin added).
    pub bounds_min_m: [f64; 3],
    pub bounds_max_m: [f64; 3],
    pub properties: Vec<(String, String)>,
    pub labels: LabelCounts,
    pub labels_from: &'static str,
    pub classes: Vec<ClassCount>,
    pub traversability: Option<TraversabilityStats>,
    /// Points the file held but the scene does not: a PCD's NaN points.
    pub dropped_nan: usize,
}

/// Summarises one scene file.
pub fn describe_scene(file: &SceneFile) -> SceneInfo {
    let scene = &file.scene;
    let (lo, hi) = scene.bounds_m().unwrap_or(([0.0; 3], [0.0; 3]));
    let o = scene.origin_m;
    let counts = scene.label_counts();
    let (format, names): (String, fn(u16) -> Option<&'static str>) = match &file.format {
        Format::Ply { encoding, .. } => (format!("ply {encoding}"), synth_class_name),
        Format::SemanticKitti { .. } => ("semantickitti".to_string(), semantic_kitti_name),
        Format::Pcd { encoding, .. } => (format!("pcd {encoding}"), synth_class_name),
        Format::Las(info) => (
            format!(
                "{} {} (point format {})",
                if info.compressed { "laz" } else { "las" },
                info.version,
                info.point_format
            ),
            asprs_class_name,
        ),
    };
    let dropped_nan = match file.format {
        Format::Pcd { dropped_nan, .. } => dropped_nan,
        _ => 0,
    };
    let classes = scene.class_ids.as_ref().map(|ids| {
        let mut hist = BTreeMap::new();
        for &id in ids {
            *hist.entry(id).or_insert(0usize) += 1;
        }
        hist.into_iter()
            .map(|(id, count)| ClassCount {
                id,
                name: names(id),
                count,
            })
            .collect()
    });
    let traversability = scene.traversability.as_ref().map(|t| {
        let known: Vec<f32> = t.iter().copied().filter(|v| !v.is_nan()).collect();
        let sum: f64 = known.iter().map(|&v| v as f64).sum();
        TraversabilityStats {
            known: known.len(),
            min: known.iter().copied().fold(f32::INFINITY, f32::min),
            mean: if known.is_empty() {
                f32::NAN
            } else {
                (sum / known.len() as f64) as f32
            },
            max: known.iter().copied().fold(f32::NEG_INFINITY, f32::max),
        }
    });
    SceneInfo {
        path: file.path.display().to_string(),
        format,
        points: scene.len(),
        origin_m: o,
        bounds_min_m: [0, 1, 2].map(|a| o[a] + lo[a] as f64),
        bounds_max_m: [0, 1, 2].map(|a| o[a] + hi[a] as f64),
        properties: file.properties.clone(),
        labels: LabelCounts {
            unlabeled: counts[Label::Unlabeled as usize],
            positive: counts[Label::Positive as usize],
            negative: counts[Label::Negative as usize],
        },
        labels_from: if file.labels_from_file {
            "label property"
        } else if matches!(
            file.format,
            Format::Pcd {
                labels_as_classes: true,
                ..
            }
        ) {
            "class map (the label field held ids above 2)"
        } else if scene.class_ids.is_some() {
            "class map"
        } else {
            "none"
        },
        classes: classes.unwrap_or_default(),
        traversability,
        dropped_nan,
    }
}
