//! Names for class ids in the tables of `travlab eval` and `travlab
//! experiment`, given only where the ids say whose they are.

use travlab_core::classmap::semantic_kitti_name;
use travlab_core::synth::{Material, class_name};

/// Whose ids a table's are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ids {
    /// The synthetic generator's materials.
    Synthetic,
    /// SemanticKITTI's classes.
    SemanticKitti,
    /// Anyone's (a set's own class map, a converted RELLIS-3D scan): no names.
    Unknown,
}

impl Ids {
    /// From the ids seen: SemanticKITTI's where the scenes are its scans
    /// read without a set's class map; the generator's where every id is
    /// one of its materials (a SemanticKITTI scan converted to PLY keeps
    /// ids of 40 and more, a RELLIS-3D one up to 34).
    pub fn guess(ids: impl IntoIterator<Item = u16>, kitti_scans: bool) -> Ids {
        if kitti_scans {
            return Ids::SemanticKitti;
        }
        let last = Material::ALL.iter().map(|m| *m as u16).max().unwrap_or(0);
        let mut any = false;
        for id in ids {
            if id > last {
                return Ids::Unknown;
            }
            any = true;
        }
        if any { Ids::Synthetic } else { Ids::Unknown }
    }

    pub fn name(self, id: u16) -> Option<&'static str> {
        match self {
            Ids::Synthetic => class_name(id),
            Ids::SemanticKitti => semantic_kitti_name(id),
            Ids::Unknown => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_only_where_the_ids_are_known() {
        let synth = Ids::guess([0, 2, 8], false);
        assert_eq!(synth, Ids::Synthetic);
        assert_eq!(synth.name(2), Some("tall-grass"));
        assert_eq!(Ids::guess([0, 1, 40, 48], false), Ids::Unknown);
        assert_eq!(Ids::guess([], false), Ids::Unknown);
        let kitti = Ids::guess([0, 40], true);
        assert_eq!(kitti.name(40), Some("road"));
        assert_eq!(Ids::Unknown.name(2), None);
    }
}
