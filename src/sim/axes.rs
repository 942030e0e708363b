//! What every plot of a run shares: its result type and its tick labels.

pub type Res = Result<(), Box<dyn std::error::Error>>;

/// A tick label with as many decimals as ticks `span` apart need (about
/// five over the axis), and no `-0`: ticks of +-1e-5 read `0.000010`, not
/// `0.0` and `-0.0`.
pub fn tick_label(v: f64, span: f64) -> String {
    let step = span / 5.0;
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 12.0) as usize
    } else {
        0
    };
    let text = format!("{v:.decimals$}");
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_string()
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    /// Issue 40.13: ticks of +-1e-5 read as numbers, not `0.0` and `-0.0`.
    #[test]
    fn small_ticks_keep_their_digits_and_zero_has_no_sign() {
        assert_eq!(tick_label(1e-5, 4e-5), "0.000010");
        assert_eq!(tick_label(-1e-5, 4e-5), "-0.000010");
        assert_eq!(tick_label(-0.0, 4e-5), "0.000000");
        assert_eq!(tick_label(-1e-9, 1.0), "0.0");
        assert_eq!(tick_label(250.0, 300.0), "250");
    }
}
