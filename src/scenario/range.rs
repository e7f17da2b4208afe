//! The valid range of a physical parameter, as a value: it checks a number
//! and says itself in the message (`[0.1, 50] m`).

use std::fmt;

use super::Violation;

/// A closed range [lo, hi], or half-open (lo, hi] where zero itself is
/// impossible (a mass, a time step), with the unit it is written in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lower bound.
    pub lo: f64,
    /// True if `lo` itself is outside the range.
    pub lo_open: bool,
    /// Upper bound (inclusive).
    pub hi: f64,
    /// Unit as written after the range (" m", " deg"), or "".
    pub unit: &'static str,
}

impl Range {
    /// [lo, hi].
    pub const fn closed(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: false,
            hi,
            unit,
        }
    }

    /// (lo, hi]: above `lo`, up to `hi`.
    pub const fn above(lo: f64, hi: f64, unit: &'static str) -> Self {
        Self {
            lo,
            lo_open: true,
            hi,
            unit,
        }
    }

    /// [−x, x].
    pub const fn symmetric(x: f64, unit: &'static str) -> Self {
        Self::closed(-x, x, unit)
    }

    /// True if `value` is finite and inside.
    pub fn contains(&self, value: f64) -> bool {
        let above_lo = if self.lo_open {
            value > self.lo
        } else {
            value >= self.lo
        };
        value.is_finite() && above_lo && value <= self.hi
    }
}

/// A number as a person writes it in a message: `0.05`, `1000000`, and in
/// exponent form where it is tiny or huge (`1e-5`, `1e-300`, `1e300`
/// rather than runs of zeros).
pub fn readable(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl Range {
    /// The violation of this range by `value` at field `path`, or `None`
    /// when it lies inside: `path = value is outside its valid range
    /// [lo, hi] unit`, followed by `(why)` where the range's origin needs
    /// saying.
    pub fn violation(&self, path: &str, value: f64, why: Option<&str>) -> Option<Violation> {
        if self.contains(value) {
            return None;
        }
        let because = why.map_or_else(String::new, |w| format!(" ({w})"));
        Some(Violation {
            path: path.to_string(),
            message: format!(
                "{path} = {} is outside its valid range {self}{because}",
                readable(value)
            ),
            valid_range: Some(self.to_string()),
        })
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.lo_open { "(" } else { "[" };
        write!(
            f,
            "{open}{}, {}]{}",
            readable(self.lo),
            readable(self.hi),
            self.unit
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_and_text() {
        let r = Range::above(0.0, 2.0, " s");
        assert!(!r.contains(0.0) && r.contains(1e-300) && r.contains(2.0));
        assert!(!r.contains(f64::NAN) && !r.contains(f64::INFINITY));
        assert_eq!(r.to_string(), "(0, 2] s");
        assert!(Range::closed(0.0, 1.0, "").contains(0.0));
        assert_eq!(
            Range::closed(1e-5, 0.05, " s").to_string(),
            "[1e-5, 0.05] s"
        );
    }
}
