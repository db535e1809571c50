//! A job's news, applied at the frame's end as every command is.

use crate::gui::jobs::registry::JobNews;
use crate::gui::shell::TravlabApp;

impl TravlabApp {
    pub(crate) fn take_job_news(&mut self, news: JobNews) {
        match news {
            JobNews::Read(read) => self.take_read(read),
            JobNews::Counted(path, counts) => {
                if let Some(list) = &mut self.sets.scene_list {
                    list.take_counts(&path, counts);
                }
            }
            JobNews::Predicted(done) => self.take_prediction(done),
            JobNews::Trained(news) => self.take_training_news(news),
        }
    }
}
