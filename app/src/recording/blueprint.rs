//! The layout a recording opens in: the scene's views as tabs of 3-D views
//! on the left; the bank, its occupancy, the loss curves and the health
//! scalars on the right.

use rerun::blueprint::{
    BarChartView, Blueprint, ContainerLike, Horizontal, Spatial3DView, Tabs, TimePanel,
    TimeSeriesView, Vertical,
};

use super::scene::LabelsAre;

/// What the recording holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// `travlab train`: curves on the `step` timeline.
    Training,
    /// `travlab infer`: one scene after another on the `scene` timeline.
    Inference,
    /// The app: the open scene, static.
    App,
}

/// The scene views in the order of their tabs: what the model made first
/// for training and inference, the labels first in the app.
fn views(layout: Layout, labels: LabelsAre) -> Vec<&'static str> {
    let model = ["s", "T", "t", "margin", "proxy"];
    match layout {
        Layout::App => std::iter::once(labels.view()).chain(model).collect(),
        _ => model.into_iter().chain([labels.view()]).collect(),
    }
}

/// The blueprint for the scenes under `roots` (`scene/NAME`), whose labels
/// are `labels`.
pub fn blueprint(roots: &[String], layout: Layout, labels: LabelsAre) -> Blueprint {
    let view_tabs: Vec<ContainerLike> = views(layout, labels)
        .iter()
        .map(|view| {
            let contents: Vec<String> = roots.iter().map(|r| format!("/{r}/{view}")).collect();
            Spatial3DView::new(title(view))
                .with_origin("/scene")
                .with_contents(contents)
                .into()
        })
        .collect();
    let bank = Spatial3DView::new("proxy bank (PCA of the unit proxies)")
        .with_origin("/bank/proxies")
        .into();
    let occupancy = BarChartView::new("points per proxy")
        .with_origin("/bank/occupancy")
        .into();
    let health = Tabs::new([
        TimeSeriesView::new("occupied and distinct proxies")
            .with_origin("/health")
            .with_contents([
                "/health/occupied/**",
                "/health/distinct/**",
                "/health/distinct_after_reinit/**",
                "/health/reinitialised",
            ])
            .into(),
        TimeSeriesView::new("closest positive/negative cosine")
            .with_origin("/health/closest_cross_cosine")
            .into(),
        TimeSeriesView::new("pairs above cosine 0.9")
            .with_origin("/health/cross_pairs_above_0_9")
            .into(),
    ])
    .into();
    let mut right: Vec<ContainerLike> = vec![bank, occupancy];
    if layout == Layout::Training {
        let curves = Tabs::new([
            TimeSeriesView::new("losses").with_origin("/loss").into(),
            TimeSeriesView::new("empty proxies")
                .with_origin("/train/empty_proxies")
                .into(),
            TimeSeriesView::new("learning rate")
                .with_origin("/train/learning_rate")
                .into(),
        ])
        .into();
        right.insert(0, curves);
    }
    if layout != Layout::App {
        right.push(health);
    }
    let root = Horizontal::new([Tabs::new(view_tabs).into(), Vertical::new(right).into()])
        .with_column_shares([0.6, 0.4]);
    let timeline = match layout {
        Layout::Training => "step",
        Layout::Inference => "scene",
        Layout::App => "log_time",
    };
    Blueprint::new(root)
        .with_auto_views(false)
        .with_time_panel(TimePanel::new().with_timeline(timeline))
}

fn title(view: &str) -> &'static str {
    match view {
        "labels" => "labels",
        "truth" => "ground truth",
        "s" => "s: segmentation",
        "t" => "t: traversability",
        "T" => "T: masked traversability",
        "margin" => "margin S_pos - S_neg",
        "proxy" => "most similar proxy",
        _ => "view",
    }
}
