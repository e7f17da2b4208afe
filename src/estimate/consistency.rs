//! χ² confidence bands for the filter's consistency checks (Bar-Shalom,
//! Li & Kirubarajan 2001, *Estimation with Applications to Tracking and
//! Navigation*, §5.4.2): over N independent runs the sum of N NEES values
//! of an n-state consistent filter is χ² with N·n degrees of freedom, so
//! their mean lies in [χ²_{Nn}(p/2), χ²_{Nn}(1 − p/2)] / N with
//! probability 1 − p; likewise NIS with the measurement dimension.

/// The standard normal quantile of 0.975: a two-sided 95 % band.
pub const Z_95: f64 = 1.959_963_985;

/// The χ² quantile with `dof` degrees of freedom at the standard normal
/// quantile `z`, by Wilson & Hilferty's (1931) cube-root approximation
/// χ²_k ≈ k (1 − 2/(9k) + z √(2/(9k)))³; its relative error is below
/// 1e-4 at k = 80 (against the tables) and a few % at k = 5.
pub fn chi2_quantile(dof: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * dof);
    dof * (1.0 - a + z * a.sqrt()).powi(3)
}

/// The two-sided 95 % band of the mean of `runs` independent χ²_`dof`
/// values (the ensemble-mean NEES or NIS of a consistent filter).
pub fn mean_band_95(dof: f64, runs: usize) -> (f64, f64) {
    let k = dof * runs as f64;
    let n = runs as f64;
    (chi2_quantile(k, -Z_95) / n, chi2_quantile(k, Z_95) / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the printed tables (Abramowitz & Stegun, Table 26.8):
    /// χ²₈₀ at 0.025 and 0.975 is 57.153 and 106.629. Wilson–Hilferty
    /// gives 57.147 and 106.631; the bound is 10× the larger gap.
    #[test]
    fn wilson_hilferty_matches_the_chi2_table_at_80_dof() {
        assert!((chi2_quantile(80.0, -Z_95) - 57.153).abs() < 0.06);
        assert!((chi2_quantile(80.0, Z_95) - 106.629).abs() < 0.06);
        let (lo, hi) = mean_band_95(5.0, 16);
        assert!((lo - 57.153 / 16.0).abs() < 0.004 && (hi - 106.629 / 16.0).abs() < 0.004);
    }
}
