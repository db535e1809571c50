//! The per-point properties travlab reads and writes, one table for every
//! format: their names, and the aliases other writers give them in PLY
//! and PCD headers. (LAS has fixed fields: its reader maps them itself.)

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Known {
    X,
    Y,
    Z,
    Intensity,
    Label,
    Class,
    Traversability,
}

impl Known {
    /// The property a header's field stands for: travlab's own names and
    /// the aliases of other writers (PCL's `i`, CloudCompare's
    /// `scalar_intensity`, SemanticKITTI's `remission`).
    pub(crate) fn from_name(name: &str) -> Option<Known> {
        Some(match name {
            "x" => Known::X,
            "y" => Known::Y,
            "z" => Known::Z,
            "intensity" | "i" | "scalar_intensity" | "remission" => Known::Intensity,
            "label" => Known::Label,
            "class" => Known::Class,
            "traversability" => Known::Traversability,
            _ => return None,
        })
    }

    /// The name travlab writes.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Known::X => "x",
            Known::Y => "y",
            Known::Z => "z",
            Known::Intensity => "intensity",
            Known::Label => "label",
            Known::Class => "class",
            Known::Traversability => "traversability",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_property_reads_back_by_its_own_name_and_aliases_mean_intensity() {
        use Known::*;
        for p in [X, Y, Z, Intensity, Label, Class, Traversability] {
            assert_eq!(Known::from_name(p.name()), Some(p));
        }
        for alias in ["i", "scalar_intensity", "remission"] {
            assert_eq!(Known::from_name(alias), Some(Intensity));
        }
        assert_eq!(Known::from_name("rgb"), None);
    }
}
