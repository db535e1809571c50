//! A scene's labels as one short line of text, for storage that holds
//! strings (a browser's): a header, then two labels to a hex digit.

use travlab_core::scene::Label;

const MAGIC: &str = "travlab-labels 1";

/// `labels`, written at `modified_s` (seconds since 1970).
pub fn to_text(labels: &[Label], modified_s: f64) -> String {
    let mut text = format!("{MAGIC} {} {modified_s:.0} ", labels.len());
    text.extend(labels.chunks(2).map(|pair| {
        let lo = pair[0] as u32;
        let hi = pair.get(1).map_or(0, |l| *l as u32);
        char::from_digit(lo | (hi << 2), 16).unwrap_or('0')
    }));
    text
}

/// When `text` was written (seconds since 1970), if it is labels text.
pub fn modified_s(text: &str) -> Option<f64> {
    let rest = text.strip_prefix(MAGIC)?;
    rest.split_whitespace().nth(1)?.parse().ok()
}

/// The labels in `text`, which must be of `points` points.
pub fn from_text(text: &str, points: usize) -> Result<Vec<Label>, String> {
    let bad = || "not travlab's labels".to_string();
    let rest = text.strip_prefix(MAGIC).ok_or_else(bad)?;
    let mut parts = rest.split_whitespace();
    let n: usize = parts.next().and_then(|n| n.parse().ok()).ok_or_else(bad)?;
    let _modified = parts.next().ok_or_else(bad)?;
    let digits = parts.next().unwrap_or("");
    if n != points {
        return Err(format!("they are of {n} points, the scan has {points}"));
    }
    if digits.len() != n.div_ceil(2) {
        return Err("they are cut short".into());
    }
    let mut labels = Vec::with_capacity(n);
    for c in digits.chars() {
        let v = c.to_digit(16).ok_or_else(bad)?;
        for bits in [v & 3, v >> 2] {
            labels.push(Label::from_u8(bits as u8).ok_or_else(bad)?);
        }
    }
    labels.truncate(n);
    Ok(labels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_round_trip_through_text() {
        let labels = [
            Label::Positive,
            Label::Negative,
            Label::Unlabeled,
            Label::Negative,
            Label::Positive,
        ];
        let text = to_text(&labels, 1_700_000_000.0);
        // Two labels a digit: 1 | 2<<2 = 9, 0 | 2<<2 = 8, 1.
        assert_eq!(text, "travlab-labels 1 5 1700000000 981");
        assert_eq!(from_text(&text, 5).unwrap(), labels);
        assert_eq!(modified_s(&text), Some(1_700_000_000.0));
        assert!(from_text(&text, 6).unwrap_err().contains("5 points"));
        assert!(from_text("travlab-labels 1 5 0 98", 5).is_err());
        assert!(
            from_text("travlab-labels 1 2 0 f", 2).is_err(),
            "3 is no label"
        );
        assert!(from_text("hello", 5).is_err());
        assert_eq!(from_text(&to_text(&[], 0.0), 0).unwrap(), []);
    }
}
