//! Which points lie under a brush or a lasso on screen.
//!
//! A brush event must not touch all 4M points: the scene is binned once
//! into a coarse grid of cells, cells whose bounding sphere misses the
//! region on screen are skipped, and only the points of the rest are
//! projected. "Only visible points" keeps a point when nothing drawn in
//! front of it covers the same splat of pixels.

use eframe::egui::{Pos2, Rect};
use rayon::prelude::*;

use super::camera::Projector;

/// Points per grid cell the index aims for.
const POINTS_PER_CELL: f32 = 64.0;

/// Below this many points to project, threads cost more than they save.
const PARALLEL_POINTS: usize = 32_768;

/// The scene binned into cubic cells, for culling on screen.
#[derive(Clone, Debug, Default)]
pub struct PickIndex {
    /// Point indices, grouped cell by cell.
    order: Vec<u32>,
    cells: Vec<Cell>,
}

#[derive(Clone, Copy, Debug)]
struct Cell {
    start: u32,
    end: u32,
    center: [f32; 3],
    radius: f32,
}

impl PickIndex {
    pub fn new(positions: &[[f32; 3]]) -> PickIndex {
        let Some((lo, hi)) = travlab_core::scene::bounds(positions) else {
            return PickIndex::default();
        };
        // LiDAR points lie on surfaces: size cells by the ground area.
        let area = ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(1e-6);
        let mut cell_m = (area * POINTS_PER_CELL / positions.len() as f32).sqrt();
        let extent = (0..3).map(|a| hi[a] - lo[a]).fold(0.0f32, f32::max);
        // Keys hold 21 bits per axis.
        cell_m = cell_m.max(extent / 2.0e6).max(1e-4);
        let key = |p: &[f32; 3]| -> u64 {
            let c = |a: usize| (((p[a] - lo[a]) / cell_m) as u64).min((1 << 21) - 1);
            c(0) | c(1) << 21 | c(2) << 42
        };
        let mut keyed: Vec<(u64, u32)> = positions
            .par_iter()
            .enumerate()
            .map(|(i, p)| (key(p), i as u32))
            .collect();
        keyed.par_sort_unstable();
        let mut cells = Vec::new();
        let mut start = 0;
        while start < keyed.len() {
            let k = keyed[start].0;
            let mut end = start;
            while end < keyed.len() && keyed[end].0 == k {
                end += 1;
            }
            let ijk = [k & 0x1f_ffff, (k >> 21) & 0x1f_ffff, k >> 42];
            let center = [0, 1, 2].map(|a| lo[a] + (ijk[a] as f32 + 0.5) * cell_m);
            cells.push(Cell {
                start: start as u32,
                end: end as u32,
                center,
                radius: cell_m * 0.87,
            });
            start = end;
        }
        PickIndex {
            order: keyed.into_iter().map(|(_, i)| i).collect(),
            cells,
        }
    }

    pub fn cells(&self) -> usize {
        self.cells.len()
    }
}

/// A region of the screen.
#[derive(Clone, Debug)]
pub enum Region {
    Circle {
        center: Pos2,
        radius: f32,
    },
    /// A closed polygon (the lasso), in screen points.
    Polygon(Vec<Pos2>),
}

impl Region {
    fn bounding_rect(&self) -> Rect {
        match self {
            Region::Circle { center, radius } => {
                Rect::from_center_size(*center, eframe::egui::Vec2::splat(2.0 * radius.max(0.0)))
            }
            Region::Polygon(points) => Rect::from_points(points),
        }
    }

    #[inline]
    fn contains(&self, p: Pos2) -> bool {
        match self {
            Region::Circle { center, radius } => (p - *center).length_sq() <= radius * radius,
            Region::Polygon(points) => polygon_contains(points, p),
        }
    }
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

/// Indices of the points of `positions` that `region` covers on screen
/// through `projector`, in no particular order.
pub fn select_unsorted(
    index: &PickIndex,
    positions: &[[f32; 3]],
    projector: &Projector,
    region: &Region,
    filter: &Filter,
) -> Vec<u32> {
    let bbox = region.bounding_rect().intersect(projector.rect);
    if !bbox.is_positive() {
        return Vec::new();
    }
    let cells: Vec<&Cell> = index
        .cells
        .iter()
        .filter(|c| cell_may_touch(c, projector, bbox, filter))
        .collect();
    let work: usize = cells.iter().map(|c| (c.end - c.start) as usize).sum();
    let hits_in = |c: &&Cell| -> Vec<(u32, Pos2, f32)> {
        let mut hits = Vec::new();
        for &i in &index.order[c.start as usize..c.end as usize] {
            let p = positions[i as usize];
            if let Some((lo, hi)) = filter.height_band_m
                && !(lo..=hi).contains(&p[2])
            {
                continue;
            }
            if let Some((s, depth)) = projector.project(p)
                && bbox.contains(s)
                && region.contains(s)
            {
                hits.push((i, s, depth));
            }
        }
        hits
    };
    let hits: Vec<(u32, Pos2, f32)> = if work >= PARALLEL_POINTS {
        cells.par_iter().flat_map_iter(hits_in).collect()
    } else {
        cells.iter().flat_map(hits_in).collect()
    };
    if !filter.visible_only {
        return hits.into_iter().map(|(i, _, _)| i).collect();
    }
    keep_visible(hits, bbox, filter.splat_px)
}

fn cell_may_touch(c: &Cell, projector: &Projector, bbox: Rect, filter: &Filter) -> bool {
    if let Some((lo, hi)) = filter.height_band_m
        && (c.center[2] + c.radius < lo || c.center[2] - c.radius > hi)
    {
        return false;
    }
    let m = &projector.clip_from_local;
    let p = c.center;
    let w = m[0][3] * p[0] + m[1][3] * p[1] + m[2][3] * p[2] + m[3][3];
    if w + c.radius < projector.near {
        return false;
    }
    if w - c.radius <= projector.near {
        // Around the eye: no useful bound on screen.
        return true;
    }
    let Some((s, _)) = projector.project(p) else {
        return true;
    };
    let r_px = c.radius * projector.pixels_per_metre(w - c.radius);
    bbox.expand(r_px).contains(s)
}

/// Keeps the hits nearest the eye within each splat-sized tile of `bbox`.
fn keep_visible(hits: Vec<(u32, Pos2, f32)>, bbox: Rect, splat_px: f32) -> Vec<u32> {
    let tile = splat_px.max(1.0);
    let cols = (bbox.width() / tile).ceil() as usize + 1;
    let rows = (bbox.height() / tile).ceil() as usize + 1;
    let at = |s: Pos2| -> usize {
        let c = (((s.x - bbox.left()) / tile) as usize).min(cols - 1);
        let r = (((s.y - bbox.top()) / tile) as usize).min(rows - 1);
        r * cols + c
    };
    let mut nearest = vec![f32::INFINITY; cols * rows];
    for &(_, s, depth) in &hits {
        let t = &mut nearest[at(s)];
        *t = t.min(depth);
    }
    hits.into_iter()
        .filter(|&(_, s, depth)| {
            let front = nearest[at(s)];
            depth <= front + same_surface_m(front)
        })
        .map(|(i, _, _)| i)
        .collect()
}

#[cfg(test)]
mod tests {
    use eframe::egui::Vec2;

    use super::*;
    use crate::gui::camera::Camera;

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

    fn brute_force(points: &[[f32; 3]], projector: &Projector, region: &Region) -> Vec<u32> {
        (0..points.len() as u32)
            .filter(|&i| {
                projector
                    .project(points[i as usize])
                    .is_some_and(|(s, _)| region.contains(s))
            })
            .collect()
    }

    #[test]
    fn culling_loses_no_point() {
        let (points, _) = ground_and_roof();
        let index = PickIndex::new(&points);
        let camera = Camera::framing(travlab_core::scene::bounds(&points).unwrap());
        let projector = camera.projector(rect());
        let filter = Filter {
            visible_only: false,
            ..Filter::default()
        };
        for (center, radius) in [
            ((200.0, 200.0), 30.0),
            ((90.0, 310.0), 55.0),
            ((5.0, 5.0), 12.0),
        ] {
            let region = Region::Circle {
                center: Pos2::new(center.0, center.1),
                radius,
            };
            let mut got = select_unsorted(&index, &points, &projector, &region, &filter);
            got.sort();
            assert_eq!(got, brute_force(&points, &projector, &region), "{region:?}");
        }
    }

    #[test]
    fn the_brush_does_not_paint_through_the_roof() {
        let (points, ground) = ground_and_roof();
        let index = PickIndex::new(&points);
        let camera = Camera {
            distance_m: 30.0,
            ..Camera::default()
        }
        .top();
        let projector = camera.projector(rect());
        let region = Region::Circle {
            center: rect().center(),
            radius: 10.0,
        };
        let got = select_unsorted(&index, &points, &projector, &region, &Filter::default());
        assert!(!got.is_empty());
        assert!(
            got.iter().all(|&i| i as usize >= ground),
            "ground under the roof was taken: {got:?}"
        );
        // Without the filter, the ground under the roof comes too.
        let all = select_unsorted(
            &index,
            &points,
            &projector,
            &region,
            &Filter {
                visible_only: false,
                ..Filter::default()
            },
        );
        assert!(all.iter().any(|&i| (i as usize) < ground));
        // Hiding the roof with a height band paints the ground instead.
        let band = select_unsorted(
            &index,
            &points,
            &projector,
            &region,
            &Filter {
                height_band_m: Some((-1.0, 1.0)),
                ..Filter::default()
            },
        );
        assert!(!band.is_empty() && band.iter().all(|&i| (i as usize) < ground));
    }

    #[test]
    fn a_lasso_takes_what_it_encloses() {
        let (points, ground) = ground_and_roof();
        let index = PickIndex::new(&points[..ground]);
        let camera = Camera {
            distance_m: 30.0,
            ..Camera::default()
        }
        .top();
        let projector = camera.projector(rect());
        let corner = |x: f32, y: f32| projector.project([x, y, 0.0]).unwrap().0;
        // A triangle that holds the grid points x, y >= 1 with x + y <= 11.
        let region = Region::Polygon(vec![corner(0.5, 0.5), corner(11.0, 0.5), corner(0.5, 11.0)]);
        let got = select_unsorted(
            &index,
            &points[..ground],
            &projector,
            &region,
            &Filter::default(),
        );
        let expected: usize = (1..=10).map(|x| 11 - x).sum();
        assert_eq!(got.len(), expected);
        for &i in &got {
            let p = points[i as usize];
            assert!(p[0] >= 1.0 && p[1] >= 1.0 && p[0] + p[1] <= 11.0, "{p:?}");
        }
    }

    #[test]
    fn polygon_rule() {
        let square = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)].map(|(x, y)| Pos2::new(x, y));
        assert!(polygon_contains(&square, Pos2::new(1.0, 1.0)));
        assert!(!polygon_contains(&square, Pos2::new(3.0, 1.0)));
        assert!(!polygon_contains(&square[..2], Pos2::new(1.0, 0.0)));
    }
}
