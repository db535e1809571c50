//! Percentile bootstrap intervals over a crossed design: results of two
//! methods on the same seeds and the same eval scenes. A resample draws
//! seeds and scenes with replacement, independently, and keeps every
//! (seed, scene) pair they make, so that an interval carries both the
//! spread between training runs and the spread between scenes.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A two-sided interval and the statistic on the data as they are.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    pub estimate: f64,
    pub low: f64,
    pub high: f64,
}

impl Interval {
    /// Whether the whole interval lies on one side of zero.
    pub fn excludes_zero(&self) -> bool {
        self.low > 0.0 || self.high < 0.0
    }
}

/// The `level` (e.g. 0.95) percentile interval of `statistic` over
/// `resamples` crossed resamples of `seeds` seeds and `scenes` scenes.
/// `statistic` takes the seed indices and the scene indices of one
/// resample (repeats allowed) and returns the statistic on their pairs.
pub fn crossed_interval(
    seeds: usize,
    scenes: usize,
    resamples: usize,
    level: f64,
    rng_seed: u64,
    statistic: impl Fn(&[usize], &[usize]) -> f64,
) -> Interval {
    let all_seeds: Vec<usize> = (0..seeds).collect();
    let all_scenes: Vec<usize> = (0..scenes).collect();
    let estimate = statistic(&all_seeds, &all_scenes);
    if seeds == 0 || scenes == 0 || resamples == 0 {
        return Interval {
            estimate,
            low: estimate,
            high: estimate,
        };
    }
    let mut rng = ChaCha8Rng::seed_from_u64(rng_seed);
    let mut values: Vec<f64> = (0..resamples)
        .map(|_| {
            let s: Vec<usize> = (0..seeds).map(|_| rng.random_range(0..seeds)).collect();
            let e: Vec<usize> = (0..scenes).map(|_| rng.random_range(0..scenes)).collect();
            statistic(&s, &e)
        })
        .collect();
    values.sort_by(f64::total_cmp);
    let tail = (1.0 - level) / 2.0;
    Interval {
        estimate,
        low: quantile(&values, tail),
        high: quantile(&values, 1.0 - tail),
    }
}

/// Linear interpolation between order statistics of sorted `values`.
fn quantile(values: &[f64], q: f64) -> f64 {
    let pos = q.clamp(0.0, 1.0) * (values.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    values[lo] + (values[hi] - values[lo]) * (pos - lo as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean of `cells[seed][scene]` over a resample's pairs.
    fn mean_of_pairs(cells: &[Vec<f64>], seeds: &[usize], scenes: &[usize]) -> f64 {
        let mut sum = 0.0;
        for &s in seeds {
            for &e in scenes {
                sum += cells[s][e];
            }
        }
        sum / (seeds.len() * scenes.len()) as f64
    }

    fn interval_of_mean(cells: &[Vec<f64>]) -> Interval {
        crossed_interval(cells.len(), cells[0].len(), 2000, 0.95, 1, |s, e| {
            mean_of_pairs(cells, s, e)
        })
    }

    #[test]
    fn a_constant_difference_has_no_width() {
        let cells = vec![vec![0.1; 17]; 5];
        let i = interval_of_mean(&cells);
        assert!((i.estimate - 0.1).abs() < 1e-12);
        assert!(
            (i.low - 0.1).abs() < 1e-12 && (i.high - 0.1).abs() < 1e-12,
            "{i:?}"
        );
        assert!(i.excludes_zero());
    }

    #[test]
    fn scene_noise_gives_the_normal_interval() {
        // One seed, 400 scenes of +1 and -1 around 0.2: the mean's standard
        // error is sd / sqrt(n) with sd = 1, so the interval is about
        // 0.2 +- 1.96 / 20 = [0.102, 0.298].
        let row: Vec<f64> = (0..400)
            .map(|i| if i % 2 == 0 { 1.2 } else { -0.8 })
            .collect();
        let i = interval_of_mean(&[row]);
        assert!((i.estimate - 0.2).abs() < 1e-12);
        assert!(
            (i.low - 0.102).abs() < 0.02 && (i.high - 0.298).abs() < 0.02,
            "{i:?}"
        );
        assert!(i.excludes_zero());
    }

    #[test]
    fn a_seed_that_decides_it_widens_the_interval() {
        // Four seeds level, one far ahead: over scenes alone the lead looks
        // sure; with seeds resampled the interval reaches zero.
        let mut cells = vec![vec![0.0; 17]; 5];
        cells[4] = vec![0.5; 17];
        let i = interval_of_mean(&cells);
        assert!((i.estimate - 0.1).abs() < 1e-12);
        assert!(i.low <= 1e-12 && i.high >= 0.29, "{i:?}");
        assert!(!i.excludes_zero());
    }

    #[test]
    fn quantiles_interpolate() {
        let v = [0.0, 1.0, 2.0, 3.0, 4.0];
        assert_eq!(quantile(&v, 0.0), 0.0);
        assert_eq!(quantile(&v, 0.5), 2.0);
        assert_eq!(quantile(&v, 0.125), 0.5);
        assert_eq!(quantile(&v, 1.0), 4.0);
    }
}
