//! A scan cut into azimuth sectors around its centre: one half (every
//! other sector) for the annotator, the other scored.

use std::f32::consts::TAU;

/// The point the sectors turn around: the sensor (the local origin) when
/// it lies inside the scan's footprint, as in a LiDAR frame, else the
/// footprint's centre (a tile cut out of a larger map).
pub fn centre_xy(positions: &[[f32; 3]]) -> [f32; 2] {
    let Some((lo, hi)) = crate::scene::bounds(positions) else {
        return [0.0, 0.0];
    };
    let inside = (0..2).all(|a| lo[a] < 0.0 && hi[a] > 0.0);
    if inside {
        [0.0, 0.0]
    } else {
        [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])]
    }
}

/// The sector (of `sectors` equal angles, counter-clockwise from +x) that
/// `p` lies in around `centre`.
pub fn sector_of(p: &[f32; 3], centre: [f32; 2], sectors: usize) -> usize {
    let a = (p[1] - centre[1]).atan2(p[0] - centre[0]).rem_euclid(TAU);
    ((a / TAU * sectors as f32) as usize).min(sectors.max(1) - 1)
}

/// Which points the annotator may brush: those in the sectors of parity
/// `fold` (0: the even sectors); the rest are held out and scored.
pub fn work_part(positions: &[[f32; 3]], sectors: usize, fold: usize) -> Vec<bool> {
    let centre = centre_xy(positions);
    positions
        .iter()
        .map(|p| sector_of(p, centre, sectors) % 2 == fold % 2)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sectors_alternate_around_the_sensor() {
        // Four points at 22.5, 67.5, 112.5 and 202.5 degrees, 8 sectors.
        let at = |deg: f32| {
            let r = deg.to_radians();
            [r.cos() * 10.0, r.sin() * 10.0, 0.0]
        };
        let p = vec![at(22.5), at(67.5), at(112.5), at(202.5)];
        assert_eq!(centre_xy(&p), [0.0, 0.0]);
        assert_eq!(
            p.iter()
                .map(|q| sector_of(q, [0.0, 0.0], 8))
                .collect::<Vec<_>>(),
            [0, 1, 2, 4]
        );
        assert_eq!(work_part(&p, 8, 0), [true, false, true, true]);
        assert_eq!(work_part(&p, 8, 1), [false, true, false, false]);
    }

    #[test]
    fn a_tile_away_from_the_origin_turns_around_its_centre() {
        let p = vec![
            [100.0, 100.0, 0.0],
            [110.0, 110.0, 0.0],
            [101.0, 109.0, 0.0],
        ];
        assert_eq!(centre_xy(&p), [105.0, 105.0]);
    }
}
