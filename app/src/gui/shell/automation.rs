//! What the app holds, published for a script that drives the page
//! (`?automation`; see the platform's `automation`).

use serde_json::json;
use travlab_core::scene::Label;

use crate::gui::platform;
use crate::gui::shell::TravlabApp;

impl TravlabApp {
    /// Publishes the app's state at a frame's end, when automated.
    pub(crate) fn publish_automation(&mut self) {
        if !self.host.automation {
            return;
        }
        // Counted again only when the labels change: a frame stays cheap.
        let key = self
            .workspace
            .active()
            .zip(self.document().map(|d| d.label_rev()));
        if self.host.automation_counts.as_ref().map(|c| c.0) != key {
            let count = |l: Label| {
                self.document()
                    .map_or(0, |d| d.scene.labels.iter().filter(|x| **x == l).count())
            };
            let counts = [count(Label::Positive), count(Label::Negative)];
            self.host.automation_counts = key.map(|k| (k, counts));
        }
        let [positive, negative] = self.host.automation_counts.map_or([0, 0], |c| c.1);
        let doc = self.document();
        let run = self.jobs.training.as_ref();
        let losses: Vec<f64> =
            run.map_or(Vec::new(), |r| r.reports.iter().map(|s| s.loss).collect());
        let state = json!({
            "scenes": self.workspace.len(),
            "scene": doc.map(|d| d.name()),
            "points": doc.map_or(0, |d| d.scene.len()),
            "positive": positive,
            "negative": negative,
            "select_ms": self.view.last_select_ms,
            "stroke_open": self.view.stroke.is_some(),
            "prediction": doc.is_some_and(|d| d.prediction.is_some()),
            "color_mode": format!("{:?}", self.view.color_mode),
            "model": self.jobs.model.source_name(),
            "model_running": self.jobs.model.running(),
            "jobs": self.jobs.running(),
            "model_run_s": self.jobs.model.last_run_s,
            "recovery_offered": self.panels.recovery.pending.is_some(),
            "query_scenes": self.panels.training.page_query.len(),
            "support_scenes": self.panels.training.page_support.len(),
            "scene_set": self.sets.scene_list.as_ref().map(|l| json!({
                "path": l.set.path.display().to_string(),
                "scenes": [l.set.query.len(), l.set.support.len(), l.set.eval.len()],
                "counted": l.counted(),
            })),
            "sequence": self.workspace.sequence.as_ref().map(|s| s.position_text()),
            "suggested": self.view.accept.preview.as_ref().map(|p| p.confident.len()),
            "training": run.map(|r| json!({
                "running": r.running(),
                "status": r.status,
                "steps": r.reports.len(),
                "total_steps": r.total_steps,
                "losses": losses,
                "step_seconds": r.step_seconds,
                "ended": r.ended.as_ref().map(|e| match e { Ok(t) => t.clone(), Err(e) => format!("error: {e}") }),
                "model_files": r.model.is_some(),
            })),
            "errors": self.messages.iter().filter(|m| m.error).map(|m| m.text.clone()).collect::<Vec<_>>(),
            "first_draw_ms": self.host.first_draw_ms,
            "worker_threads": platform::worker_threads(),
            "threads_note": platform::threads_note(),
        });
        platform::publish_state(&state.to_string());
    }
}
