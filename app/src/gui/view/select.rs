//! Which points lie under a brush or a lasso on screen.
//!
//! A brush event must not touch all 4M points. While the view holds still,
//! every point is projected once into a [`ScreenIndex`]: screen tiles the
//! size of a drawn point, each holding its points nearest first. A brush
//! event then reads only the tiles under it, and "only visible points"
//! takes just the front of each tile: the points that nothing drawn in
//! front of them covers.

use eframe::egui::{Pos2, Rect, Vec2};
use rayon::prelude::*;

use crate::gui::view::camera::{Mat4, Projector};
use crate::gui::view::region::Cover;
pub use crate::gui::view::region::ScreenRegion;
use crate::gui::workspace::DocId;

/// The brush's screen index of the scene on screen, rebuilt when the
/// document, the view, the height band or the point size changed.
#[derive(Default)]
pub struct ScreenCache(Option<(DocId, ScreenIndex)>);

impl ScreenCache {
    pub fn index(
        &mut self,
        doc: DocId,
        positions: &[[f32; 3]],
        projector: &Projector,
        filter: &Filter,
    ) -> &ScreenIndex {
        let fresh = self
            .0
            .take()
            .filter(|(d, s)| *d == doc && s.is_for(projector, filter));
        let (_, index) = self
            .0
            .insert(fresh.unwrap_or_else(|| (doc, ScreenIndex::new(positions, projector, filter))));
        index
    }
}

/// The scene as seen from one view: its points binned by screen tile and
/// sorted by depth within each. Valid for the view, band and point size it
/// was built for ([`ScreenIndex::is_for`]).
#[derive(Clone, Debug)]
pub struct ScreenIndex {
    key: ViewKey,
    tiles: Tiles,
    /// Start of each tile's entries in `entries`; one more than tiles.
    starts: Vec<u32>,
    entries: Vec<Entry>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct ViewKey {
    clip_from_local: Mat4,
    rect: Rect,
    band: Option<(f32, f32)>,
    splat_px: f32,
}

#[derive(Clone, Copy, Debug, Default)]
struct Entry {
    index: u32,
    depth: f32,
    screen: Pos2,
}

impl ScreenIndex {
    /// Projects every point of `positions` (inside `filter`'s height band)
    /// through `projector`.
    pub fn new(positions: &[[f32; 3]], projector: &Projector, filter: &Filter) -> ScreenIndex {
        let key = key(projector, filter);
        let tiles = Tiles::new(projector.rect, filter.splat_px);
        let rect = projector.rect;
        let band = filter.height_band_m;
        let projected: Vec<(u32, Entry)> = positions
            .par_iter()
            .enumerate()
            .with_min_len(1 << 14)
            .map(|(i, &p)| {
                let outside = (u32::MAX, Entry::default());
                if let Some((lo, hi)) = band
                    && !(lo..=hi).contains(&p[2])
                {
                    return outside;
                }
                match projector.project(p) {
                    Some((screen, depth)) if rect.contains(screen) => (
                        tiles.at(screen),
                        Entry {
                            index: i as u32,
                            depth,
                            screen,
                        },
                    ),
                    _ => outside,
                }
            })
            .collect();
        // Counting sort by tile.
        let mut starts = vec![0u32; tiles.len() + 1];
        for &(t, _) in &projected {
            if t != u32::MAX {
                starts[t as usize + 1] += 1;
            }
        }
        for t in 0..tiles.len() {
            starts[t + 1] += starts[t];
        }
        let mut fill = starts.clone();
        let mut entries = vec![Entry::default(); starts[tiles.len()] as usize];
        for (t, e) in projected {
            if t != u32::MAX {
                let at = &mut fill[t as usize];
                entries[*at as usize] = e;
                *at += 1;
            }
        }
        // Nearest first within each tile, a row of tiles per task.
        let mut rows: Vec<(&[u32], &mut [Entry])> = Vec::with_capacity(tiles.rows);
        let mut rest = entries.as_mut_slice();
        for r in 0..tiles.rows {
            let bounds = &starts[r * tiles.cols..=(r + 1) * tiles.cols];
            let (row, tail) = rest.split_at_mut((bounds[tiles.cols] - bounds[0]) as usize);
            rows.push((bounds, row));
            rest = tail;
        }
        rows.into_par_iter().for_each(|(bounds, row)| {
            let base = bounds[0];
            for w in bounds.windows(2) {
                row[(w[0] - base) as usize..(w[1] - base) as usize]
                    .sort_unstable_by(|a, b| a.depth.total_cmp(&b.depth));
            }
        });
        ScreenIndex {
            key,
            tiles,
            starts,
            entries,
        }
    }

    /// Whether this index still answers for `projector` and `filter`.
    pub fn is_for(&self, projector: &Projector, filter: &Filter) -> bool {
        self.key == key(projector, filter)
    }

    /// Points on screen (inside the band).
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Indices of the points `region` covers, in no particular order: all
    /// of them, or with `visible_only` those at the front of their tile.
    pub fn select_unsorted(&self, region: &ScreenRegion, visible_only: bool) -> Vec<u32> {
        let t = &self.tiles;
        let bbox = region.bounding_rect().intersect(self.key.rect);
        let mut out = Vec::new();
        if !bbox.is_positive() || t.len() == 0 {
            return out;
        }
        let (c0, r0) = t.col_row(bbox.min);
        let (c1, r1) = t.col_row(bbox.max);
        for r in r0..=r1 {
            for c in c0..=c1 {
                let tile = r * t.cols + c;
                let slice =
                    &self.entries[self.starts[tile] as usize..self.starts[tile + 1] as usize];
                let Some(first) = slice.first() else { continue };
                let front = if visible_only {
                    let limit = first.depth + same_surface_m(first.depth);
                    &slice[..slice.partition_point(|e| e.depth <= limit)]
                } else {
                    slice
                };
                match region.covers_rect(t.rect(c, r)) {
                    Cover::All => out.extend(front.iter().map(|e| e.index)),
                    Cover::Some => out.extend(
                        front
                            .iter()
                            .filter(|e| region.contains(e.screen))
                            .map(|e| e.index),
                    ),
                    Cover::None => {}
                }
            }
        }
        out
    }
}

fn key(projector: &Projector, filter: &Filter) -> ViewKey {
    ViewKey {
        clip_from_local: projector.clip_from_local,
        rect: projector.rect,
        band: filter.height_band_m,
        splat_px: filter.splat_px.max(1.0),
    }
}

/// Splat-sized tiles over the viewport.
#[derive(Clone, Copy, Debug)]
struct Tiles {
    origin: Pos2,
    tile_px: f32,
    cols: usize,
    rows: usize,
}

impl Tiles {
    fn new(rect: Rect, splat_px: f32) -> Tiles {
        let tile_px = splat_px.max(1.0);
        Tiles {
            origin: rect.min,
            tile_px,
            cols: (rect.width() / tile_px).ceil().max(1.0) as usize,
            rows: (rect.height() / tile_px).ceil().max(1.0) as usize,
        }
    }

    fn len(&self) -> usize {
        self.cols * self.rows
    }

    #[inline]
    fn col_row(&self, s: Pos2) -> (usize, usize) {
        let c = ((s.x - self.origin.x) / self.tile_px).max(0.0) as usize;
        let r = ((s.y - self.origin.y) / self.tile_px).max(0.0) as usize;
        (c.min(self.cols - 1), r.min(self.rows - 1))
    }

    #[inline]
    fn at(&self, s: Pos2) -> u32 {
        let (c, r) = self.col_row(s);
        (r * self.cols + c) as u32
    }

    fn rect(&self, c: usize, r: usize) -> Rect {
        Rect::from_min_size(
            self.origin + Vec2::new(c as f32, r as f32) * self.tile_px,
            Vec2::splat(self.tile_px),
        )
    }
}

/// Which points a selection may take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Filter {
    /// Only points with z (local frame) in this range, when set.
    pub height_band_m: Option<(f32, f32)>,
    /// Skip points that something nearer covers on screen.
    pub visible_only: bool,
    /// Rendered point diameter in screen points: the size of the splat that
    /// occludes what lies behind it.
    pub splat_px: f32,
}

impl Default for Filter {
    fn default() -> Filter {
        Filter {
            height_band_m: None,
            visible_only: true,
            splat_px: 3.0,
        }
    }
}

/// Depth behind the nearest point of a splat that still counts as the same
/// surface: ground seen at a grazing angle spans metres within a few pixels.
fn same_surface_m(depth: f32) -> f32 {
    0.3f32.max(0.03 * depth)
}

#[cfg(test)]
mod tests {
    use eframe::egui::Vec2;

    use super::*;
    use crate::gui::view::camera::Camera;

    fn rect() -> Rect {
        Rect::from_min_size(Pos2::ZERO, Vec2::new(400.0, 400.0))
    }

    /// A flat ground of 1 m spacing with a roof of points 5 m above its centre.
    fn ground_and_roof() -> (Vec<[f32; 3]>, usize) {
        let mut points = Vec::new();
        for x in -20..=20 {
            for y in -20..=20 {
                points.push([x as f32, y as f32, 0.0]);
            }
        }
        let ground = points.len();
        for x in -3..=3 {
            for y in -3..=3 {
                points.push([x as f32 * 0.25, y as f32 * 0.25, 5.0]);
            }
        }
        (points, ground)
    }

    fn top_view_from_30_m() -> Projector {
        Camera {
            distance_m: 30.0,
            ..Camera::default()
        }
        .top()
        .projector(rect())
    }

    fn brute_force(points: &[[f32; 3]], projector: &Projector, region: &ScreenRegion) -> Vec<u32> {
        (0..points.len() as u32)
            .filter(|&i| {
                projector
                    .project(points[i as usize])
                    .is_some_and(|(s, _)| region.contains(s))
            })
            .collect()
    }

    #[test]
    fn tiles_lose_no_point() {
        let (points, _) = ground_and_roof();
        let camera = Camera::framing(travlab_core::scene::bounds(&points).unwrap());
        let projector = camera.projector(rect());
        let index = ScreenIndex::new(&points, &projector, &Filter::default());
        assert!(index.is_for(&projector, &Filter::default()));
        for (center, radius) in [
            ((200.0, 200.0), 30.0),
            ((90.0, 310.0), 55.0),
            ((5.0, 5.0), 12.0),
        ] {
            let region = ScreenRegion::Circle {
                center: Pos2::new(center.0, center.1),
                radius,
            };
            let mut got = index.select_unsorted(&region, false);
            got.sort();
            assert_eq!(got, brute_force(&points, &projector, &region), "{region:?}");
        }
    }

    #[test]
    fn the_brush_does_not_paint_through_the_roof() {
        let (points, ground) = ground_and_roof();
        let projector = top_view_from_30_m();
        let region = ScreenRegion::Circle {
            center: rect().center(),
            radius: 10.0,
        };
        let index = ScreenIndex::new(&points, &projector, &Filter::default());
        let got = index.select_unsorted(&region, true);
        assert!(!got.is_empty());
        assert!(
            got.iter().all(|&i| i as usize >= ground),
            "ground under the roof was taken: {got:?}"
        );
        // Without the filter, the ground under the roof comes too.
        let all = index.select_unsorted(&region, false);
        assert!(all.iter().any(|&i| (i as usize) < ground));
        // Hiding the roof with a height band paints the ground instead.
        let banded = Filter {
            height_band_m: Some((-1.0, 1.0)),
            ..Filter::default()
        };
        assert!(!index.is_for(&projector, &banded));
        let band = ScreenIndex::new(&points, &projector, &banded).select_unsorted(&region, true);
        assert!(!band.is_empty() && band.iter().all(|&i| (i as usize) < ground));
    }

    #[test]
    fn a_lasso_takes_what_it_encloses() {
        let (points, ground) = ground_and_roof();
        let projector = top_view_from_30_m();
        let corner = |x: f32, y: f32| projector.project([x, y, 0.0]).unwrap().0;
        // A triangle that holds the grid points x, y >= 1 with x + y <= 11.
        let region =
            ScreenRegion::Polygon(vec![corner(0.5, 0.5), corner(11.0, 0.5), corner(0.5, 11.0)]);
        let index = ScreenIndex::new(&points[..ground], &projector, &Filter::default());
        let got = index.select_unsorted(&region, true);
        let expected: usize = (1..=10).map(|x| 11 - x).sum();
        assert_eq!(got.len(), expected);
        for &i in &got {
            let p = points[i as usize];
            assert!(p[0] >= 1.0 && p[1] >= 1.0 && p[0] + p[1] <= 11.0, "{p:?}");
        }
    }
}
