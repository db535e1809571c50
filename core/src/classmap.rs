//! From dataset class ids to travlab labels.

use serde::{Deserialize, Serialize};

use crate::scene::{Label, Role, Scene};

/// Which dataset class ids are traversable, which are left out, and which
/// count as positive in query scans (the rest of a query scan is unlabeled).
/// Every id not listed as positive or ignored is negative.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClassMap {
    pub positive: Vec<u16>,
    #[serde(default)]
    pub ignore: Vec<u16>,
    /// Positive ids in query scans; `None` means the same as `positive`.
    #[serde(default)]
    pub query_positive: Option<Vec<u16>>,
}

impl Default for ClassMap {
    /// The paper's SemanticKITTI mapping: road (with lane-marking), parking,
    /// sidewalk, other-ground and terrain are traversable; unlabeled and
    /// outlier are ignored; query scans know only road.
    fn default() -> ClassMap {
        ClassMap {
            positive: vec![40, 44, 48, 49, 60, 72],
            ignore: vec![0, 1],
            query_positive: Some(vec![40, 60]),
        }
    }
}

impl ClassMap {
    /// RELLIS-3D's ids (its `rellis.yaml`): the ground a robot drives on is
    /// traversable (dirt, grass, asphalt, concrete, puddle, mud); void is
    /// ignored; query scans know only the paved and dirt surfaces a robot
    /// drives along (dirt, asphalt, concrete), as SemanticKITTI's know road.
    pub fn rellis3d() -> ClassMap {
        ClassMap {
            positive: vec![1, 3, 10, 23, 31, 33],
            ignore: vec![0],
            query_positive: Some(vec![1, 10, 23]),
        }
    }

    /// The label of class `id` in a scene of the given role.
    pub fn label(&self, id: u16, role: Role) -> Label {
        if self.ignore.contains(&id) {
            return Label::Unlabeled;
        }
        let positive = match (role, &self.query_positive) {
            (Role::Query, Some(q)) => q,
            _ => &self.positive,
        };
        match (positive.contains(&id), role) {
            (true, _) => Label::Positive,
            (false, Role::Query) => Label::Unlabeled,
            (false, _) => Label::Negative,
        }
    }

    /// Labels `scene`'s points from its class ids for a scene of `role`
    /// (a scene without class ids keeps its labels).
    pub fn label_scene(&self, scene: &mut Scene, role: Role) {
        if let Some(ids) = &scene.class_ids {
            scene.labels = self.labels(ids, role);
        }
    }

    /// Labels for every class id; a lookup table keeps this linear in points.
    pub fn labels(&self, class_ids: &[u16], role: Role) -> Vec<Label> {
        let mut table = [Label::Unlabeled; 1 << 16];
        let mut filled = [false; 1 << 16];
        class_ids
            .iter()
            .map(|&id| {
                let i = id as usize;
                if !filled[i] {
                    table[i] = self.label(id, role);
                    filled[i] = true;
                }
                table[i]
            })
            .collect()
    }
}

/// SemanticKITTI's semantic class ids and names (`semantic-kitti.yaml`).
pub const SEMANTIC_KITTI_CLASSES: [(u16, &str); 34] = [
    (0, "unlabeled"),
    (1, "outlier"),
    (10, "car"),
    (11, "bicycle"),
    (13, "bus"),
    (15, "motorcycle"),
    (16, "on-rails"),
    (18, "truck"),
    (20, "other-vehicle"),
    (30, "person"),
    (31, "bicyclist"),
    (32, "motorcyclist"),
    (40, "road"),
    (44, "parking"),
    (48, "sidewalk"),
    (49, "other-ground"),
    (50, "building"),
    (51, "fence"),
    (52, "other-structure"),
    (60, "lane-marking"),
    (70, "vegetation"),
    (71, "trunk"),
    (72, "terrain"),
    (80, "pole"),
    (81, "traffic-sign"),
    (99, "other-object"),
    (252, "moving-car"),
    (253, "moving-bicyclist"),
    (254, "moving-person"),
    (255, "moving-motorcyclist"),
    (256, "moving-on-rails"),
    (257, "moving-bus"),
    (258, "moving-truck"),
    (259, "moving-other-vehicle"),
];

/// The SemanticKITTI name of a semantic id, `None` for ids the dataset does not define.
pub fn semantic_kitti_name(id: u16) -> Option<&'static str> {
    SEMANTIC_KITTI_CLASSES
        .iter()
        .find(|(i, _)| *i == id)
        .map(|(_, n)| *n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rellis3d_drives_on_ground_and_queries_know_its_tracks() {
        let m = ClassMap::rellis3d();
        assert_eq!(m.label(3, Role::Eval), Label::Positive, "grass");
        assert_eq!(m.label(4, Role::Eval), Label::Negative, "tree");
        assert_eq!(m.label(0, Role::Eval), Label::Unlabeled, "void");
        assert_eq!(m.label(23, Role::Query), Label::Positive, "concrete");
        assert_eq!(
            m.label(3, Role::Query),
            Label::Unlabeled,
            "grass in a query scan"
        );
        assert_eq!(
            m.label(19, Role::Query),
            Label::Unlabeled,
            "bush in a query scan"
        );
    }

    #[test]
    fn default_map_follows_the_paper() {
        let m = ClassMap::default();
        assert_eq!(m.label(40, Role::Eval), Label::Positive);
        assert_eq!(m.label(72, Role::Support), Label::Positive);
        assert_eq!(m.label(50, Role::Eval), Label::Negative);
        assert_eq!(m.label(0, Role::Eval), Label::Unlabeled);
        assert_eq!(m.label(1, Role::Support), Label::Unlabeled);
        // Query scans know only road.
        assert_eq!(m.label(40, Role::Query), Label::Positive);
        assert_eq!(m.label(60, Role::Query), Label::Positive);
        assert_eq!(m.label(48, Role::Query), Label::Unlabeled);
        assert_eq!(m.label(50, Role::Query), Label::Unlabeled);
    }

    #[test]
    fn table_lookup_matches_label() {
        let m = ClassMap::default();
        let ids = [40, 50, 0, 48, 40];
        let expected: Vec<Label> = ids.iter().map(|&i| m.label(i, Role::Eval)).collect();
        assert_eq!(m.labels(&ids, Role::Eval), expected);
    }

    #[test]
    fn names() {
        assert_eq!(semantic_kitti_name(72), Some("terrain"));
        assert_eq!(semantic_kitti_name(2), None);
    }
}
