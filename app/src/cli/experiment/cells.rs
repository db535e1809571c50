//! Which runs make a cell of the tables, and a cell's mean and spread.

use super::plan::Plan;
use super::results::RunResult;

/// Mean and sample standard deviation.
pub fn mean_sd(values: &[f64]) -> Option<(f64, f64)> {
    if values.is_empty() {
        return None;
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let sd = if values.len() > 1 {
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
    } else {
        0.0
    };
    Some((mean, sd))
}

pub fn cell(values: &[f64]) -> String {
    match mean_sd(values) {
        Some((m, sd)) if values.len() > 1 => format!("{m:.3} ± {sd:.3}"),
        Some((m, _)) => format!("{m:.3}"),
        None => "".into(),
    }
}

/// The runs of one cell.
pub fn runs_of<'a>(
    results: &'a [RunResult],
    objective: &str,
    ratio: f64,
    k: Option<usize>,
) -> Vec<&'a RunResult> {
    results
        .iter()
        .filter(|r| r.objective == objective && r.support_ratio == ratio)
        .filter(|r| k.is_none_or(|k| r.proxies_per_class == k || r.objective == "protonet"))
        .collect()
}

/// The runs at the protocol's own epochs (the budget curve's others apart).
pub fn table1_runs(plan: &Plan, results: &[RunResult]) -> Vec<RunResult> {
    results
        .iter()
        .filter(|r| r.epochs == 0 || r.epochs == plan.config.epochs)
        .cloned()
        .collect()
}

/// A score of a run (`None` where it has none).
pub type Metric = fn(&RunResult) -> Option<f64>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_spread_by_hand() {
        let (m, sd) = mean_sd(&[0.7, 0.8, 0.9]).unwrap();
        assert!((m - 0.8).abs() < 1e-12 && (sd - 0.1).abs() < 1e-12);
        assert_eq!(mean_sd(&[0.5]), Some((0.5, 0.0)));
        assert_eq!(mean_sd(&[]), None);
        assert_eq!(cell(&[0.7, 0.8, 0.9]), "0.800 ± 0.100");
    }
}
