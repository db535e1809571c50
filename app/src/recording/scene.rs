//! A scene and its views, one `Points3D` entity each so each can be
//! toggled: positions go once per entity, later updates carry colours or
//! class ids only.

use std::collections::HashSet;
use std::sync::Arc;

use anyhow::Result;
use rerun::external::arrow::array::Float32Array;
use rerun::{AnyValues, AsComponents, Points3D, Radius, RecordingStream};
use travlab_core::Label;
use travlab_core::infer::Prediction;

use super::palette::{
    color, label_class, label_context, margin_colors, proxy_context, ramp_colors,
};
use crate::colormap::{UNLABELED, proxy_color};

/// When the views are logged: at the stream's current time (training's
/// `step`, inference's `scene`: a researcher scrubs them), or static (the
/// app: its latest state only).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Timing {
    Timed,
    Static,
}

/// What a scene's labels are: the labels it brings (support strokes, a
/// query's driven points) or ground truth (an eval scene).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LabelsAre {
    Labels,
    Truth,
}

impl LabelsAre {
    pub fn view(self) -> &'static str {
        match self {
            LabelsAre::Labels => "labels",
            LabelsAre::Truth => "truth",
        }
    }
}

/// The views of one scene under `scene/NAME`.
pub struct SceneViews {
    root: String,
    positions: Vec<[f32; 3]>,
    timing: Timing,
    /// Views whose entity has its positions already.
    sent: HashSet<&'static str>,
}

impl SceneViews {
    pub fn new(name: &str, positions: Vec<[f32; 3]>, timing: Timing) -> SceneViews {
        SceneViews {
            root: scene_root(name),
            positions,
            timing,
            sent: HashSet::new(),
        }
    }

    pub fn root(&self) -> &str {
        &self.root
    }

    pub fn entity(&self, view: &str) -> String {
        format!("{}/{view}", self.root)
    }

    /// The class context of labels, truth and `s` (it reaches every view
    /// below the scene; the proxy view has its own).
    pub fn log_contexts(&self, rec: &RecordingStream) -> Result<()> {
        rec.log_static(self.root.as_str(), &label_context())?;
        Ok(())
    }

    /// The scene's labels (`labels` or `truth`), as class ids.
    pub fn log_labels(
        &mut self,
        rec: &RecordingStream,
        labels: &[Label],
        are: LabelsAre,
    ) -> Result<()> {
        let ids = labels.iter().map(|&l| label_class(l));
        self.log(
            rec,
            are.view(),
            Points3D::update_fields().with_class_ids(ids),
            None,
        )
    }

    /// `s`, `t`, `T`, the margin and, where the model has a bank, the most
    /// similar proxy of each point (`per_class`: the bank's K).
    pub fn log_prediction(
        &mut self,
        rec: &RecordingStream,
        pred: &Prediction,
        per_class: Option<usize>,
    ) -> Result<()> {
        let s = pred.positive.iter().zip(&pred.margin).map(|(&p, m)| {
            if m.is_nan() {
                label_class(Label::Unlabeled)
            } else if p {
                label_class(Label::Positive)
            } else {
                label_class(Label::Negative)
            }
        });
        self.log(rec, "s", Points3D::update_fields().with_class_ids(s), None)?;
        for (view, values) in [("t", &pred.traversability), ("T", &pred.masked)] {
            let colors = Points3D::update_fields().with_colors(ramp_colors(values));
            self.log(rec, view, colors, Some(values_of(view, values)))?;
        }
        let colors = Points3D::update_fields().with_colors(margin_colors(&pred.margin));
        self.log(
            rec,
            "margin",
            colors,
            Some(values_of("margin", &pred.margin)),
        )?;
        if let Some(k) = per_class {
            if !self.sent.contains("proxy") {
                rec.log_static(self.entity("proxy"), &proxy_context(k))?;
            }
            // -1 (no proxy) cannot be a class id: it shows as unlabelled grey.
            let ids = pred
                .proxy
                .iter()
                .map(|&p| u16::try_from(p).unwrap_or(u16::MAX));
            let colors = pred.proxy.iter().map(|&p| match usize::try_from(p) {
                Ok(p) => color(proxy_color(p, k)),
                Err(_) => color(UNLABELED),
            });
            let update = Points3D::update_fields()
                .with_class_ids(ids)
                .with_colors(colors);
            self.log(rec, "proxy", update, None)?;
        }
        Ok(())
    }

    fn log(
        &mut self,
        rec: &RecordingStream,
        view: &'static str,
        update: Points3D,
        values: Option<AnyValues>,
    ) -> Result<()> {
        let points = if self.sent.insert(view) {
            update
                .with_positions(self.positions.iter().copied())
                .with_radii([Radius::new_ui_points(1.5)])
        } else {
            update
        };
        let mut parts: Vec<&dyn AsComponents> = vec![&points];
        if let Some(v) = &values {
            parts.push(v);
        }
        let path = self.entity(view);
        match self.timing {
            Timing::Timed => rec.log(path, &parts)?,
            Timing::Static => rec.log_static(path, &parts)?,
        }
        Ok(())
    }
}

/// A scene's name in a recording: its file's stem.
pub fn scene_name(path: &std::path::Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into())
}

/// `scene/NAME`, with the characters an entity path reserves replaced.
pub fn scene_root(name: &str) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("scene/{clean}")
}

/// A point's own value beside its colour, so hovering a point shows it.
fn values_of(name: &'static str, values: &[f32]) -> AnyValues {
    AnyValues::default()
        .with_component_from_data(name, Arc::new(Float32Array::from(values.to_vec())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_names_become_one_path_part() {
        assert_eq!(scene_root("eval_000"), "scene/eval_000");
        assert_eq!(scene_root("a b/c"), "scene/a_b_c");
    }
}
