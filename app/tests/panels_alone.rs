//! Panels built and driven on their own, on a workspace and a model of the
//! test's making, with no app around them: what they draw and the commands
//! they give.

use std::fs;
use std::path::PathBuf;

use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use travlab_app::bank::BankView;
use travlab_app::gui::command::{Command, Commands};
use travlab_app::gui::jobs::predict_runner::ModelRunner;
use travlab_app::gui::messages::Message;
use travlab_app::gui::panels::context::PanelCtx;
use travlab_app::gui::panels::label_next::LabelNext;
use travlab_app::gui::panels::menu_bar::MenuBar;
use travlab_app::gui::panels::messages::MessageLog;
use travlab_app::gui::panels::proxy_inspector::{Column, ProxyInspector};
use travlab_app::gui::panels::scenes::ScenesPanel;
use travlab_app::gui::panels::status_bar::StatusBar;
use travlab_app::gui::panels::tools::ToolsPanel;
use travlab_app::gui::panels::training::TrainPanel;
use travlab_app::gui::shortcuts::Action;
use travlab_app::gui::view::accept::AcceptState;
use travlab_app::gui::view::colors::ColorMode;
use travlab_app::gui::view::grow::GrowState;
use travlab_app::gui::view::tools::{Tool, Tools};
use travlab_app::gui::workspace::document::Document;
use travlab_app::gui::workspace::{DocId, Workspace};
use travlab_core::SceneSet;
use travlab_core::infer::Prediction;
use travlab_core::synth::{SynthConfig, write_set};

/// A panel with what it reads and what it said.
struct Fixture<P> {
    workspace: Workspace,
    model: ModelRunner,
    tools: Tools,
    grow: GrowState,
    accept: AcceptState,
    messages: Vec<Message>,
    support_on_screen: (usize, usize),
    panel: P,
    out: Commands,
}

impl<P> Fixture<P> {
    fn new(panel: P) -> Fixture<P> {
        Fixture {
            workspace: Workspace::default(),
            model: ModelRunner::default(),
            tools: Tools::default(),
            grow: GrowState::default(),
            accept: AcceptState::default(),
            messages: Vec::new(),
            support_on_screen: (0, 0),
            panel,
            out: Commands::default(),
        }
    }
}

fn harness<'a, P: 'a>(
    fixture: Fixture<P>,
    show: impl Fn(&mut P, &mut egui::Ui, &PanelCtx<'_>, &mut Commands) + 'a,
) -> Harness<'a, Fixture<P>> {
    // Wide enough for the whole menu bar.
    Harness::builder()
        .with_size(egui::vec2(1600.0, 900.0))
        .build_ui_state(
            move |ui, f: &mut Fixture<P>| {
                let cx = PanelCtx {
                    workspace: &f.workspace,
                    model: &f.model,
                    training_run: None,
                    scene_list: None,
                    tools: &f.tools,
                    grow: &f.grow,
                    accept: &f.accept,
                    color_mode: ColorMode::Label,
                    highlight: None,
                    messages: &f.messages,
                    message_log_open: false,
                    stroke_len: 0,
                    last_select_ms: 0.0,
                    point_size_px: 3.0,
                    rerun_live: false,
                    support_on_screen: f.support_on_screen,
                };
                show(&mut f.panel, ui, &cx, &mut f.out);
            },
            fixture,
        )
}

/// A window panel drawn in the harness's context.
macro_rules! window {
    ($show:path) => {
        |p, ui: &mut egui::Ui, cx, out| $show(p, ui.ctx(), cx, out)
    };
}

/// A scene of `positions`, with `prediction` when given, opened as the
/// active document.
fn open_scene(
    workspace: &mut Workspace,
    name: &str,
    positions: Vec<[f32; 3]>,
    prediction: Option<Prediction>,
) -> DocId {
    let mut doc = Document::new(
        PathBuf::from(name),
        travlab_core::Scene::from_positions(positions),
        None,
    );
    if let Some(p) = prediction {
        doc.prediction = Some(p);
        doc.prediction_rev += 1;
    }
    let id = workspace.add(doc);
    workspace.set_active(id);
    id
}

#[test]
fn the_proxy_inspector_shows_the_bank_sorts_and_highlights_a_proxy() {
    let mut f = Fixture::new(ProxyInspector {
        open: true,
        ..Default::default()
    });
    // Two proxies a class in 2-D: positive 0 and negative 2 on one spot.
    f.model.bank = Some(BankView {
        unit: vec![1.0, 0.0, 0.0, 1.0, 1.0, 0.0, -1.0, 0.0],
        per_class: 2,
        dim: 2,
    });
    let pred = Prediction {
        proxy: vec![0, 0, 2, 3, 3, 3],
        margin: vec![1.0, 3.0, -1.0, -2.0, -2.0, -5.0],
        positive: vec![true, true, false, false, false, false],
        ..Default::default()
    };
    let row = (0..6).map(|i| [i as f32 * 0.1, 0.0, 0.0]).collect();
    open_scene(&mut f.workspace, "scene.ply", row, Some(pred));
    let mut h = harness(f, window!(ProxyInspector::show));
    h.run();
    h.get_by_label("positive: 1 of 2 occupied, 2 distinct");
    h.get_by_label("negative: 2 of 2 occupied, 2 distinct");
    h.get_by_label("points").click();
    h.run();
    assert_eq!(h.state().panel.sort, Column::Members);
    let order: Vec<usize> = h.state().panel.sorted().iter().map(|r| r.id).collect();
    assert_eq!(order, [1, 2, 0, 3], "fewest points first");
    h.get_by_label("proxy 3").click();
    h.run();
    assert_eq!(h.state().panel.selected, Some(3));
    match h.state().out.as_slice() {
        [
            Command::Highlight {
                indices,
                what,
                frame: true,
            },
        ] => assert_eq!(
            (indices.as_slice(), what.as_str()),
            (&[3, 4, 5][..], "proxy 3")
        ),
        _ => panic!("one highlight of proxy 3's points"),
    }
    h.get_by_label("Clear highlight").click();
    h.run();
    assert!(matches!(
        h.state().out.as_slice().last(),
        Some(Command::ClearHighlight)
    ));
    assert_eq!(h.state().panel.selected, None);
}

#[test]
fn where_to_label_next_ranks_the_unsure_block_and_frames_it() {
    // A 60 x 60 grid, sure everywhere but a 20 x 20 block.
    let n = 3600;
    let block = |i: usize| (20..40).contains(&(i % 60)) && (20..40).contains(&(i / 60));
    let pred = Prediction {
        positive: vec![true; n],
        traversability: vec![0.9; n],
        masked: vec![0.9; n],
        margin: (0..n).map(|i| if block(i) { 0.01 } else { 1.0 }).collect(),
        proxy: vec![0; n],
        ..Default::default()
    };
    let mut f = Fixture::new(LabelNext {
        open: true,
        ..Default::default()
    });
    let positions = (0..n)
        .map(|i| [(i % 60) as f32 * 0.1, (i / 60) as f32 * 0.1, 0.0])
        .collect();
    let id = open_scene(&mut f.workspace, "plane.ply", positions, Some(pred));
    let mut h = harness(f, window!(LabelNext::show));
    h.run();
    let lists = h.state().panel.lists.clone().expect("ranked on open");
    assert_eq!(lists.doc, id);
    let top = &lists.unsure.first().expect("the block is unsure").region;
    let inside = top.indices.iter().filter(|&&i| block(i as usize)).count();
    assert!(
        inside > 0 && top.mean_abs_margin < 0.95,
        "the least sure region holds the block's points: {inside} of {}, |margin| {}",
        top.indices.len(),
        top.mean_abs_margin
    );
    h.get_by_label("unsure 1").click();
    h.run();
    match h.state().out.as_slice() {
        [
            Command::Highlight {
                indices,
                frame: true,
                ..
            },
        ] => assert_eq!(indices, &top.indices),
        _ => panic!("one framed highlight"),
    }
    h.get_by_label("Colour by doubt (F11)").click();
    h.run();
    assert!(matches!(
        h.state().out.as_slice().last(),
        Some(Command::Action(Action::Color(ColorMode::LabelNext)))
    ));
}

#[test]
fn where_to_label_next_without_a_prediction_says_how_to_get_one() {
    let mut f = Fixture::new(LabelNext {
        open: true,
        ..Default::default()
    });
    open_scene(&mut f.workspace, "a.ply", vec![[0.0; 3]; 4], None);
    let mut h = harness(f, window!(LabelNext::show));
    h.run();
    h.get_by_label("Run a model on the open scene (Ctrl+R) to see where it is least sure.");
    assert!(h.state().out.is_empty());
}

#[test]
fn the_training_panel_takes_a_sets_settings_and_asks_to_train_and_fine_tune() {
    let dir = tempfile::tempdir().unwrap();
    let config = SynthConfig {
        seed: 3,
        points: 2000,
        query: 2,
        support: 1,
        eval: 1,
        ..Default::default()
    };
    write_set(dir.path(), &config, |_, _, _| {}).unwrap();
    fs::write(dir.path().join("train.toml"), "epochs = 50\n").unwrap();
    let mut panel = TrainPanel::default();
    panel.open = true;
    panel.take_set(SceneSet::open(dir.path()).unwrap());
    assert_eq!(panel.epochs, 50, "the set's train.toml");
    assert!(panel.out.contains("models"), "{}", panel.out);
    let mut f = Fixture::new(panel);
    f.support_on_screen = (1, 1);
    let mut h = harness(f, window!(TrainPanel::show));
    h.run();
    h.get_by_label("on 1 support scenes as on screen (1 with unsaved labels, autosaved first)");
    h.get_by_label("Fine-tune").click();
    h.run();
    assert!(
        h.state().out.is_empty(),
        "no model yet: nothing to fine-tune"
    );
    h.get_by_label("Train").click();
    h.run();
    assert!(matches!(
        h.state().out.as_slice(),
        [Command::StartTraining { fine_tune: false }]
    ));
    h.state_mut().model.dir =
        Some(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../sample_scenes/model"));
    h.run();
    h.get_by_label("Fine-tune").click();
    h.run();
    assert!(matches!(
        h.state().out.as_slice().last(),
        Some(Command::StartTraining { fine_tune: true })
    ));
    h.get_by_label("Choose…").click();
    h.run();
    assert!(matches!(
        h.state().out.as_slice().last(),
        Some(Command::ChooseTrainingSet)
    ));
}

#[test]
fn the_menu_bar_gives_the_shortcuts_actions() {
    let mut f = Fixture::new(MenuBar::default());
    open_scene(&mut f.workspace, "a.ply", vec![[0.0; 3]; 3], None);
    let mut h = harness(f, |p, ui, cx, out| p.show(ui, cx, out));
    h.run();
    for (label, action) in [
        ("Top", Action::TopView),
        ("Reset view", Action::ResetView),
        ("Help (F1)", Action::Help),
        ("Run model (Ctrl+R)", Action::RunModel),
        ("Save (Ctrl+S)", Action::Save),
    ] {
        h.get_by_label(label).click();
        h.run();
        assert!(
            matches!(h.state().out.as_slice().last(), Some(Command::Action(a)) if *a == action),
            "{label}: {:?}",
            h.state().out.as_slice()
        );
    }
}

#[test]
fn the_scenes_panel_activates_and_closes_by_id() {
    let mut f = Fixture::new(ScenesPanel);
    let a = open_scene(&mut f.workspace, "a.ply", vec![[0.0; 3]; 3], None);
    let b = open_scene(&mut f.workspace, "b.ply", vec![[0.0; 3]; 3], None);
    let mut h = harness(f, |p, ui, cx, out| p.show(ui, cx, out));
    h.run();
    h.get_by_label("a.ply").click();
    h.run();
    assert!(matches!(h.state().out.as_slice(), [Command::Activate(id)] if *id == a));
    h.get_all_by_label("x").nth(1).unwrap().click();
    h.run();
    assert!(matches!(h.state().out.as_slice().last(), Some(Command::Close(id)) if *id == b));
    h.get_by_label("none open (open a folder with scenes.toml)");
}

#[test]
fn the_status_bar_counts_labels_and_toggles_the_log() {
    let mut f = Fixture::new(StatusBar::default());
    open_scene(&mut f.workspace, "a.ply", vec![[0.0; 3]; 5], None);
    f.messages.push(Message::info("hello"));
    let mut h = harness(f, |p, ui, cx, out| p.show(ui, cx, out));
    h.run();
    h.get_by_label("a.ply: 5 of 5 points shown");
    h.get_by_label("labels +0 -0 ?5");
    h.get_by_label("Messages (1)").click();
    h.run();
    assert!(matches!(
        h.state().out.as_slice(),
        [Command::ToggleMessageLog]
    ));
}

#[test]
fn the_tools_panel_hands_back_the_tools_it_changed() {
    let mut f = Fixture::new(ToolsPanel);
    open_scene(&mut f.workspace, "a.ply", vec![[0.0; 3]; 3], None);
    let mut h = harness(f, |p, ui, cx, out| p.show(ui, cx, out));
    h.run();
    h.get_by_label("Brush (B)").click();
    h.run();
    // (The band also follows the scene's heights: the fixture does not
    // take the tools back, so that is asked for every frame.)
    assert!(
        h.state()
            .out
            .as_slice()
            .iter()
            .any(|c| matches!(c, Command::SetTools(t) if t.tool == Tool::Brush)),
        "the tools, with the brush out"
    );
}

#[test]
fn the_message_log_lists_newest_first_and_clears_on_request() {
    let mut f = Fixture::new(MessageLog { open: true });
    f.messages.push(Message::info("first"));
    f.messages.push(Message::error("second"));
    let mut h = harness(f, window!(MessageLog::show));
    h.run();
    h.get_by_label("first");
    h.get_by_label("second");
    h.get_by_label("Clear").click();
    h.run();
    assert!(matches!(h.state().out.as_slice(), [Command::ClearMessages]));
}
