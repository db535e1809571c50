//! Where the simulated annotator puts its strokes.

/// How a round chooses its strokes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// Evident points drawn at random, the classes in turn.
    Random,
    /// The top regions of where to label next (least sure first, then
    /// where `t` and `s` disagree), random points where they run out.
    LabelNext,
    /// [`Strategy::LabelNext`], each stroke grown by embedding as the grow
    /// brush grows it, the grown points taken as the annotator would take
    /// the brush's preview.
    LabelNextGrow,
    /// The model's confident predictions accepted first (above the app's
    /// default margin threshold, labelled points kept), then strokes where
    /// to label next on the rest.
    Accept,
}

impl Strategy {
    pub const ALL: [Strategy; 4] = [
        Strategy::Random,
        Strategy::LabelNext,
        Strategy::LabelNextGrow,
        Strategy::Accept,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Strategy::Random => "random",
            Strategy::LabelNext => "label-next",
            Strategy::LabelNextGrow => "label-next+grow",
            Strategy::Accept => "accept",
        }
    }

    pub fn from_name(name: &str) -> Option<Strategy> {
        Strategy::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Whether the strategy needs the model's prediction of the scan.
    pub fn needs_prediction(self) -> bool {
        self != Strategy::Random
    }

    /// The strategy's strokes without its acceptance: for strokes added to
    /// a round after its predictions were accepted.
    pub fn strokes_only(self) -> Strategy {
        match self {
            Strategy::Accept => Strategy::LabelNext,
            s => s,
        }
    }

    /// Whether it grows strokes, and so needs the model's embeddings.
    pub fn needs_embeddings(self) -> bool {
        self == Strategy::LabelNextGrow
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for s in Strategy::ALL {
            assert_eq!(Strategy::from_name(s.name()), Some(s));
        }
        assert_eq!(Strategy::from_name("label_next"), None);
    }
}
