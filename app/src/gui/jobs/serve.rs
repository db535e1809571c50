//! The worker's table of jobs (a browser's worker hands it the page's
//! messages through the platform's `worker_message`).

use std::sync::Arc;

use super::decode_work::DecodeWork;
use super::predict_work::PredictWork;
use super::train_work::TrainWork;
use super::work::{Work, run};
use crate::gui::platform::{Control, FromWorker, Post};

/// The worker's table: begins the job `kind` names and drives it to its
/// end, then posts [`FromWorker::End`].
pub fn serve(kind: &str, request: &[u8], post: Post, control: Arc<Control>) {
    match kind {
        PredictWork::KIND => run::<PredictWork>(request, post, control),
        TrainWork::KIND => run::<TrainWork>(request, post, control),
        DecodeWork::KIND => run::<DecodeWork>(request, post, control),
        _ => post(FromWorker::End),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::jobs::predict_work::{PredictEvent, Predicted};
    use crate::gui::jobs::train_work::TrainEvent;
    use crate::gui::platform::{decode, encode};
    use travlab_core::infer::Prediction;
    use travlab_core::train::StepReport;

    #[test]
    fn events_cross_the_wire_whole() {
        // A report leaves out its unset fields; the wire must not mind.
        let step = TrainEvent::Step {
            report: Box::new(StepReport {
                step: 3,
                loss: 0.5,
                ..Default::default()
            }),
            seconds: 1.25,
        };
        let back: TrainEvent = decode(&encode(&step)).unwrap();
        assert!(matches!(back, TrainEvent::Step { report, seconds }
            if report.step == 3 && report.loss == 0.5 && seconds == 1.25));
        let predicted: PredictEvent = Ok(Some(Predicted {
            prediction: Prediction {
                positive: vec![true, false],
                traversability: vec![0.25, f32::NAN],
                proxy: vec![-1, 7],
                embedding: vec![-127, 0, 127, 5],
                ..Default::default()
            },
            secs: 1.5,
            bank: None,
        }));
        let back: PredictEvent = decode(&encode(&predicted)).unwrap();
        let p = back.unwrap().unwrap().prediction;
        assert_eq!(p.proxy, [-1, 7]);
        assert_eq!(p.embedding, [-127, 0, 127, 5]);
        assert!(p.traversability[1].is_nan());
        assert!(decode::<TrainEvent>(b"not cbor").is_none());
    }

    #[test]
    fn a_job_of_no_known_kind_ends_at_once() {
        let ended = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let seen = ended.clone();
        serve(
            "no such job",
            &[],
            Arc::new(move |m| {
                if matches!(m, FromWorker::End) {
                    seen.store(true, std::sync::atomic::Ordering::Relaxed);
                }
            }),
            Arc::default(),
        );
        assert!(ended.load(std::sync::atomic::Ordering::Relaxed));
    }
}
