//! Numbers for messages and reports: [`compact`] prints a value short enough to read in an error
//! message (`1e308`, not its 309 digits) and exact for the values people type (`0.4`, `40`,
//! `1e-6`); [`Bounds`] is the accepted range of a setting, checked and printed the same way
//! everywhere; [`quantile_sorted`] is the one quantile of the workspace (the MPC's solve-time
//! median and p99, the ablation's and the study's summaries); [`standard_normal`] is the one
//! Gaussian draw (the sensor models' noise).

/// `x` in at most about a dozen characters: the shortest round-trip form when that is short and
/// the magnitude is ordinary (1e-3 to 1e6), else scientific notation with up to six significant
/// digits (`1e308`, `3.14159e12`, `1e-6`); `NaN`, `inf` and `-inf` as such.
pub fn compact(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "NaN".to_string()
        } else if x > 0.0 {
            "inf".to_string()
        } else {
            "-inf".to_string()
        };
    }
    let plain = format!("{x}");
    let a = x.abs();
    if x == 0.0 || ((1e-3..1e6).contains(&a) && plain.len() <= 12) {
        return plain;
    }
    if (1e-3..1e6).contains(&a) {
        // Six significant digits, trailing zeros dropped.
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{x:.decimals$}");
        return trim_fraction(&s).to_string();
    }
    let s = format!("{x:.5e}");
    match s.split_once('e') {
        Some((mantissa, exponent)) => format!("{}e{exponent}", trim_fraction(mantissa)),
        None => s,
    }
}

/// `s` without trailing zeros after a decimal point (and without the point when nothing is left).
fn trim_fraction(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

/// The `p` quantile (`p` in 0..=1, clamped) of an ascending sample, interpolating linearly
/// between the order statistics at position `p (n - 1)` (numpy's default, "type 7"); NaN for an
/// empty sample.
///
/// The interpolating definition and not the nearest rank: it is the one the ablation's and the
/// study's published medians and quartiles were computed with, and for a sample of one value
/// each it gives that value for every `p`.
pub fn quantile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n <= 1 {
        return sorted.first().copied().unwrap_or(f64::NAN);
    }
    let pos = p.clamp(0.0, 1.0) * (n - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let w = pos - lo as f64;
    sorted[lo] + w * (sorted[hi] - sorted[lo])
}

/// The accepted range of a setting: finite values from `low` (excluded when `low_open`) to `high`
/// (included).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// Lower end.
    pub low: f64,
    /// Whether `low` itself is refused.
    pub low_open: bool,
    /// Upper end (included).
    pub high: f64,
}

impl Bounds {
    /// `[low, high]`.
    pub const fn closed(low: f64, high: f64) -> Self {
        Self {
            low,
            low_open: false,
            high,
        }
    }

    /// `(low, high]`.
    pub const fn above(low: f64, high: f64) -> Self {
        Self {
            low,
            low_open: true,
            high,
        }
    }

    /// Whether `x` is finite and within the range.
    pub fn contains(&self, x: f64) -> bool {
        x.is_finite() && x <= self.high && (x > self.low || (!self.low_open && x == self.low))
    }

    /// The range as written in messages, e.g. `(0, 0.4] m/s`.
    pub fn describe(&self, unit: &str) -> String {
        let open = if self.low_open { '(' } else { '[' };
        let range = format!("{open}{}, {}]", compact(self.low), compact(self.high));
        if unit.is_empty() {
            range
        } else {
            format!("{range} {unit}")
        }
    }

    /// `None` when `x` is in range, else `must be in RANGE UNIT, got X`.
    pub fn check(&self, x: f64, unit: &str) -> Option<String> {
        (!self.contains(x))
            .then(|| format!("must be in {}, got {}", self.describe(unit), compact(x)))
    }
}

/// A standard normal sample from `rng` (Box-Muller, one of the pair), so that every Gaussian
/// draw of the workspace is the same function of the same seeded stream.
pub fn standard_normal<R: rand::Rng + ?Sized>(rng: &mut R) -> f64 {
    let u1: f64 = rng.r#gen::<f64>().max(1e-300);
    let u2: f64 = rng.r#gen();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[cfg(test)]
mod tests {
    use super::{Bounds, compact, quantile_sorted};

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let s = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile_sorted(&s, 0.5), 3.0);
        assert_eq!(quantile_sorted(&s, 0.25), 2.0);
        assert!((quantile_sorted(&s, 0.95) - 4.8).abs() < 1e-12);
        assert_eq!(quantile_sorted(&s, 2.0), 5.0);
        assert_eq!(quantile_sorted(&[1.0, 2.0, 3.0, 4.0], 0.5), 2.5);
        assert_eq!(quantile_sorted(&[7.0], 0.95), 7.0);
        assert!(quantile_sorted(&[], 0.5).is_nan());
    }

    #[test]
    fn bounds_check_ends_and_non_finite_values() {
        let b = Bounds::above(0.0, 0.4);
        assert!(b.contains(0.4) && b.contains(1e-9));
        assert!(!b.contains(0.0) && !b.contains(0.41) && !b.contains(f64::NAN));
        assert!(Bounds::closed(0.0, 1.0).contains(0.0));
        assert_eq!(
            b.check(40.0, "m/s").as_deref(),
            Some("must be in (0, 0.4] m/s, got 40")
        );
        assert_eq!(
            Bounds::closed(0.0, 600.0).check(1e308, "s").as_deref(),
            Some("must be in [0, 600] s, got 1e308")
        );
        assert_eq!(b.check(0.2, "m/s"), None);
    }

    #[test]
    fn typed_values_stay_exact_and_extremes_stay_short() {
        for (x, s) in [
            (0.4, "0.4"),
            (40.0, "40"),
            (-1.5, "-1.5"),
            (0.0, "0"),
            (1e308, "1e308"),
            (-1e308, "-1e308"),
            (1e-6, "1e-6"),
            (3.1e12, "3.1e12"),
            (5e-324, "4.94066e-324"),
            (0.1 + 0.2, "0.3"),
            (123456.789, "123456.789"),
            (1234.567890123, "1234.57"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            assert_eq!(compact(x), s, "{x:?}");
        }
        for x in [f64::MAX, f64::MIN_POSITIVE, 1.0 / 3.0, 2.0f64.sqrt() * 1e5] {
            assert!(compact(x).len() <= 13, "{x:?} -> {}", compact(x));
            let back: f64 = compact(x).parse().unwrap();
            assert!((back - x).abs() <= 1e-5 * x.abs(), "{x:?} -> {back}");
        }
    }
}
