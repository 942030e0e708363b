//! The ranges every numeric setting of the project's files is checked
//! against, and the one way a value outside its range is reported.
//!
//! A range says what makes physical sense for a setting (a control cycle of
//! at least a millisecond, a terrain within a world of [`WORLD`] metres, a
//! gain a discrete loop can run with), not only "finite and positive": a
//! finite but absurd value (a gain of 1e308, a mount 1e308 m away) passes a
//! finiteness check and turns into an infinity or a NaN cycles later, far
//! from the key that caused it.

use std::fmt;

/// How far from the origin anything of a scenario may be \[m\]: the terrain's
/// points, the robot's start, a sensor's mount. Past it, products of two
/// coordinates lose the millimetres the bars are judged on.
pub const WORLD: f64 = 1000.0;

/// An interval of allowed values of a real setting, with its unit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
    /// The bounds themselves excluded.
    pub lo_open: bool,
    pub hi_open: bool,
    /// The unit as the file's documentation writes it (`"s"`, `"m"`, `"1/s"`,
    /// `""` for a pure number).
    pub unit: &'static str,
}

impl Range {
    /// `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64, unit: &'static str) -> Range {
        Range {
            lo,
            hi,
            lo_open: false,
            hi_open: false,
            unit,
        }
    }

    /// `(lo, hi]`: positive settings, `lo = 0`.
    pub const fn above(lo: f64, hi: f64, unit: &'static str) -> Range {
        Range {
            lo,
            hi,
            lo_open: true,
            hi_open: false,
            unit,
        }
    }

    /// `[lo, hi)`.
    pub const fn below(lo: f64, hi: f64, unit: &'static str) -> Range {
        Range {
            lo,
            hi,
            lo_open: false,
            hi_open: true,
            unit,
        }
    }

    /// `(lo, hi)`.
    pub const fn open(lo: f64, hi: f64, unit: &'static str) -> Range {
        Range {
            lo,
            hi,
            lo_open: true,
            hi_open: true,
            unit,
        }
    }

    /// Whether `v` lies in the range (never for NaN).
    pub fn contains(&self, v: f64) -> bool {
        let above = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        let below = if self.hi_open {
            v < self.hi
        } else {
            v <= self.hi
        };
        above && below
    }

    /// `v` if it lies in the range, else the reason, as a file's error says it.
    pub fn check(&self, v: f64) -> Result<f64, String> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(format!("must be in {self}, found {}", Shown(v)))
        }
    }

    /// Every entry of `v` in the range, else the first outside it, with
    /// its index counted from 1 as the file's reader counts.
    pub fn check_each(&self, v: &[f64]) -> Result<(), String> {
        match v.iter().position(|x| !self.contains(*x)) {
            None => Ok(()),
            Some(i) if v.len() == 1 => self.check(v[i]).map(|_| ()),
            Some(i) => Err(format!(
                "entry {} must be in {self}, found {}",
                i + 1,
                Shown(v[i])
            )),
        }
    }
}

impl fmt::Display for Range {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let open = if self.lo_open { '(' } else { '[' };
        let close = if self.hi_open { ')' } else { ']' };
        write!(f, "{open}{}, {}{close}", Shown(self.lo), Shown(self.hi))?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// An interval of allowed counts (wheels, rays, runs), both bounds included.
/// A count bounds an allocation, so it is checked before anything is allocated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Count {
    pub lo: usize,
    pub hi: usize,
}

impl Count {
    pub const fn new(lo: usize, hi: usize) -> Count {
        Count { lo, hi }
    }

    /// `v` if it lies in the range, else the reason.
    pub fn check(&self, v: usize) -> Result<usize, String> {
        if (self.lo..=self.hi).contains(&v) {
            Ok(v)
        } else {
            Err(format!(
                "must be from {} to {}, found {v}",
                self.lo, self.hi
            ))
        }
    }
}

/// A number as an error message shows it: short, whatever its size (a
/// 1e308 printed in full is 309 digits), `NaN` said in words.
#[derive(Clone, Copy, Debug)]
pub struct Shown(pub f64);

impl fmt::Display for Shown {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if v.is_nan() {
            write!(f, "NaN (not a number)")
        } else if v.is_infinite() {
            write!(f, "{}infinity", if v < 0.0 { "-" } else { "" })
        } else if v != 0.0 && !(1e-4..1e7).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// A measured figure as a message shows it: three decimals, or the
/// short form of [`Shown`] beyond a million (a head 1e308 m off its plane
/// is not printed as 309 digits).
#[derive(Clone, Copy, Debug)]
pub struct Rounded(pub f64);

impl fmt::Display for Rounded {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_finite() && self.0.abs() < 1e6 {
            write!(f, "{:.3}", self.0)
        } else {
            write!(f, "{:.3e}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_range_says_its_bounds_its_unit_and_the_value_found() {
        let r = Range::above(0.0, 100.0, "1/s");
        assert_eq!(r.check(1.0), Ok(1.0));
        assert_eq!(
            r.check(1.7e308).unwrap_err(),
            "must be in (0, 100] 1/s, found 1.7e308"
        );
        assert_eq!(
            r.check(0.0).unwrap_err(),
            "must be in (0, 100] 1/s, found 0"
        );
        assert_eq!(
            r.check(f64::NAN).unwrap_err(),
            "must be in (0, 100] 1/s, found NaN (not a number)"
        );
        assert!(r.contains(100.0) && !r.contains(100.000_001));
        assert!(!Range::open(-1.0, 1.0, "").contains(1.0));
        assert!(Range::below(0.0, 1.0, "").contains(0.0));
    }

    #[test]
    fn each_entry_is_named_from_one() {
        let r = Range::closed(-1.0, 1.0, "m");
        assert_eq!(r.check_each(&[0.0, 0.5]), Ok(()));
        assert_eq!(
            r.check_each(&[0.0, 2.0]).unwrap_err(),
            "entry 2 must be in [-1, 1] m, found 2"
        );
    }

    #[test]
    fn a_count_is_checked_with_both_bounds() {
        let c = Count::new(2, 4096);
        assert_eq!(c.check(2), Ok(2));
        assert_eq!(
            c.check(1 << 63).unwrap_err(),
            format!("must be from 2 to 4096, found {}", 1usize << 63)
        );
    }
}
