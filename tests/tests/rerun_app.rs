//! The app's "Send to Rerun" link, on the app's own document: positions go
//! once, a stroke re-sends the labels' class ids only, a model's run sends
//! its views; read back by the Rerun SDK.

use travlab_app::gui::platform::RerunLink;
use travlab_app::gui::workspace::document::Document;
use travlab_app::gui::workspace::history::Stroke;
use travlab_app::recording::SinkArgs;
use travlab_core::infer::predict;
use travlab_core::io::read_scene;
use travlab_core::train::Model;
use travlab_core::{Label, Role};
use travlab_tests::{repo_root, rrd_dump};

#[test]
fn send_to_rerun_follows_strokes_and_predictions() {
    let dir = tempfile::tempdir().unwrap();
    let path = repo_root().join("sample_scenes/support/support_000.ply");
    let scene = read_scene(&path).unwrap().scene;
    let n = scene.len();
    let original: Vec<u64> = scene.labels.iter().map(|&l| l as u64).collect();
    let mut doc = Document::new(path, scene, Some(Role::Support));
    let rrd = dir.path().join("app.rrd");
    let sinks = SinkArgs {
        rrd: Some(rrd.clone()),
        ..Default::default()
    };
    let mut link = RerunLink::with_sinks(&sinks, &doc).unwrap();
    link.sync(&doc, None).unwrap();
    // Nothing changed: nothing is sent again.
    link.sync(&doc, None).unwrap();
    // A stroke: ten points turn negative.
    let mut stroke = Stroke::default();
    let indices: Vec<u32> = (0..10).collect();
    stroke.paint(&mut doc.scene.labels, &indices, Label::Negative, |_| true);
    doc.commit(stroke);
    link.sync(&doc, None).unwrap();
    // A model ran.
    let model = Model::load(&repo_root().join("sample_scenes/model")).unwrap();
    let s = &doc.scene;
    doc.prediction = Some(predict(&model, &s.positions_m, s.intensity.as_deref()).unwrap());
    doc.prediction_rev += 1;
    let bank = travlab_app::recording::BankView::of(&model).unwrap();
    link.sync(&doc, bank.as_ref()).unwrap();
    drop(link);

    let d = rrd_dump(&rrd);
    let chunks = |entity: &str, component: &str| -> Vec<serde_json::Value> {
        d["recordings"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["entity"] == entity)
            .filter_map(|c| c["components"][component].as_array().map(|r| r[0].clone()))
            .collect()
    };
    let e = "/scene/support_000/labels";
    assert_eq!(chunks(e, "Points3D:positions").len(), 1, "positions once");
    assert_eq!(
        chunks(e, "Points3D:positions")[0].as_array().unwrap().len(),
        n
    );
    let ids = chunks(e, "Points3D:class_ids");
    assert_eq!(ids.len(), 2, "the labels, then the stroke's");
    // Static rows: the reader need not keep their order.
    let rows: Vec<Vec<u64>> = ids
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64().unwrap())
                .collect()
        })
        .collect();
    let now: Vec<u64> = doc.scene.labels.iter().map(|&l| l as u64).collect();
    let mut before = now.clone();
    before[..10].copy_from_slice(&original[..10]);
    assert_ne!(now, before, "the stroke changed labels");
    assert!(
        rows.contains(&now) && rows.contains(&before),
        "the labels before and after the stroke"
    );
    let s_ids = chunks("/scene/support_000/s", "Points3D:class_ids");
    assert_eq!(s_ids.len(), 1);
    assert_eq!(s_ids[0].as_array().unwrap().len(), n);
    assert_eq!(chunks("/bank/proxies", "Points3D:positions").len(), 1);
    assert_eq!(
        chunks("/scene/support_000/proxy", "Points3D:class_ids").len(),
        1
    );
}
