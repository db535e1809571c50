//! A brush circle or a lasso polygon on screen, and what it covers.

use eframe::egui::{Pos2, Rect, Vec2};

/// A region of the screen.
#[derive(Clone, Debug)]
pub enum ScreenRegion {
    Circle {
        center: Pos2,
        radius: f32,
    },
    /// A closed polygon (the lasso), in screen points.
    Polygon(Vec<Pos2>),
}

impl ScreenRegion {
    pub(crate) fn bounding_rect(&self) -> Rect {
        match self {
            ScreenRegion::Circle { center, radius } => {
                Rect::from_center_size(*center, eframe::egui::Vec2::splat(2.0 * radius.max(0.0)))
            }
            ScreenRegion::Polygon(points) => Rect::from_points(points),
        }
    }

    /// How much of `rect` the region covers (conservatively: `Some` when unsure).
    pub(crate) fn covers_rect(&self, rect: Rect) -> Cover {
        match self {
            ScreenRegion::Circle { center, radius } => {
                let far = Vec2::new(
                    (center.x - rect.left())
                        .abs()
                        .max((center.x - rect.right()).abs()),
                    (center.y - rect.top())
                        .abs()
                        .max((center.y - rect.bottom()).abs()),
                );
                if far.length_sq() <= radius * radius {
                    return Cover::All;
                }
                let near = Vec2::new(
                    (rect.left() - center.x)
                        .max(center.x - rect.right())
                        .max(0.0),
                    (rect.top() - center.y)
                        .max(center.y - rect.bottom())
                        .max(0.0),
                );
                if near.length_sq() > radius * radius {
                    Cover::None
                } else {
                    Cover::Some
                }
            }
            ScreenRegion::Polygon(_) => Cover::Some,
        }
    }

    #[inline]
    pub(crate) fn contains(&self, p: Pos2) -> bool {
        match self {
            ScreenRegion::Circle { center, radius } => (p - *center).length_sq() <= radius * radius,
            ScreenRegion::Polygon(points) => polygon_contains(points, p),
        }
    }
}

pub(crate) enum Cover {
    All,
    Some,
    None,
}

/// Even-odd rule.
fn polygon_contains(points: &[Pos2], p: Pos2) -> bool {
    let mut inside = false;
    let mut j = points.len().wrapping_sub(1);
    for (i, a) in points.iter().enumerate() {
        let b = points[j];
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            inside = !inside;
        }
        j = i;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygon_rule() {
        let square = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)].map(|(x, y)| Pos2::new(x, y));
        assert!(polygon_contains(&square, Pos2::new(1.0, 1.0)));
        assert!(!polygon_contains(&square, Pos2::new(3.0, 1.0)));
        assert!(!polygon_contains(&square[..2], Pos2::new(1.0, 0.0)));
    }
}
