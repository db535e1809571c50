//! A folder known by the paths of its files, as a browser hands one over
//! (picked or dropped), and what each of its files being read is for: the
//! page reads a file only when the app needs it.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use travlab_core::sceneset::Role;

/// Why a folder's file is being read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Purpose {
    /// To open as a document; `suggest`: a sequence's next scan, whose
    /// model run is shown as suggestions.
    Open { role: Option<Role>, suggest: bool },
    /// A scene of the open scene set: its label counts, and for query and
    /// support scenes what training learns from.
    SetScene(Role),
}

impl Purpose {
    /// The role the file's scene plays, where it has one.
    pub fn role(self) -> Option<Role> {
        match self {
            Purpose::Open { role, .. } => role,
            Purpose::SetScene(role) => Some(role),
        }
    }
}

/// The folder's files being read, each for what it was asked for.
#[derive(Default)]
pub struct Reads(HashMap<PathBuf, Purpose>);

impl Reads {
    /// Asks for `path`; an open supersedes a read for the scene set.
    pub fn ask(&mut self, path: &Path, purpose: Purpose) {
        let keep_open = matches!(self.0.get(path), Some(Purpose::Open { .. }))
            && matches!(purpose, Purpose::SetScene(_));
        if !keep_open {
            self.0.insert(path.to_path_buf(), purpose);
        }
    }

    /// Whether `path` is being read already.
    pub fn is_asked(&self, path: &Path) -> bool {
        self.0.contains_key(path)
    }

    /// What `path` is being read for.
    pub fn purpose_of(&self, path: &Path) -> Option<Purpose> {
        self.0.get(path).copied()
    }

    /// What `path` was read for, once it has arrived.
    pub fn arrived(&mut self, path: &Path) -> Option<Purpose> {
        self.0.remove(path)
    }
}

/// The `.toml` text of `name` at the folder's top (`scenes.toml`,
/// `train.toml`), if the folder has one.
pub fn text_of<'a>(texts: &'a [(PathBuf, String)], root: &Path, name: &str) -> Option<&'a str> {
    let want = root.join(name);
    texts
        .iter()
        .find(|(p, _)| *p == want)
        .map(|(_, t)| t.as_str())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_open_is_not_downgraded_by_the_set_s_read() {
        let mut reads = Reads::default();
        let p = Path::new("set/eval/a.ply");
        let open = Purpose::Open {
            role: Some(Role::Eval),
            suggest: false,
        };
        reads.ask(p, open);
        reads.ask(p, Purpose::SetScene(Role::Eval));
        assert!(reads.is_asked(p));
        assert_eq!(reads.arrived(p), Some(open));
        assert_eq!(reads.arrived(p), None);
    }

    #[test]
    fn a_set_s_read_in_flight_becomes_an_open() {
        let mut reads = Reads::default();
        let p = Path::new("set/query/a.ply");
        reads.ask(p, Purpose::SetScene(Role::Query));
        let open = Purpose::Open {
            role: Some(Role::Query),
            suggest: false,
        };
        reads.ask(p, open);
        assert_eq!(reads.arrived(p), Some(open));
    }

    #[test]
    fn texts_are_found_at_the_folder_s_top() {
        let texts = vec![
            (PathBuf::from("set/scenes.toml"), "eval = []".to_string()),
            (PathBuf::from("set/sub/train.toml"), "x".to_string()),
        ];
        let root = Path::new("set");
        assert_eq!(text_of(&texts, root, "scenes.toml"), Some("eval = []"));
        assert_eq!(text_of(&texts, root, "train.toml"), None);
    }
}
