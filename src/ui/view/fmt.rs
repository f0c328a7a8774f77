//! Numbers as the operator reads them: fixed decimals, and a dash for a value that is not
//! a number (a bad sensor sample) rather than "NaN".

/// `v` with `decimals` decimals; "—" for NaN, "∞"/"-∞" for infinities.
pub fn num(v: f64, decimals: usize) -> String {
    if v.is_nan() {
        "—".into()
    } else if v.is_infinite() {
        if v > 0.0 { "∞" } else { "-∞" }.into()
    } else {
        format!("{v:.decimals$}")
    }
}

/// Like `num` with an explicit sign.
pub fn signed(v: f64, decimals: usize) -> String {
    if v.is_finite() {
        format!("{v:+.decimals$}")
    } else {
        num(v, decimals)
    }
}

/// An optional figure, "—" when absent.
pub fn opt(v: Option<f64>, decimals: usize) -> String {
    v.map_or_else(|| "—".into(), |v| num(v, decimals))
}

/// A file size: B, kB, MB, GB (powers of 1000).
pub fn bytes(n: u64) -> String {
    let v = n as f64;
    if n < 1000 {
        format!("{n} B")
    } else if v < 1e6 {
        format!("{:.1} kB", v / 1e3)
    } else if v < 1e9 {
        format!("{:.1} MB", v / 1e6)
    } else {
        format!("{:.2} GB", v / 1e9)
    }
}

/// Microseconds, or milliseconds past 10 ms.
pub fn micros(us: f64) -> String {
    if !us.is_finite() {
        num(us, 0)
    } else if us < 10_000.0 {
        format!("{us:.0} µs")
    } else {
        format!("{:.1} ms", us / 1e3)
    }
}

/// `s` padded with spaces to `width` columns as drawn (a combining accent, as in k̂,
/// takes no column).
pub fn pad(s: &str, width: usize) -> String {
    let w = ratatui::text::Span::raw(s).width();
    format!("{s}{}", " ".repeat(width.saturating_sub(w)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats() {
        assert_eq!(num(1.234_56, 2), "1.23");
        assert_eq!(num(f64::NAN, 2), "—");
        assert_eq!(num(f64::NEG_INFINITY, 2), "-∞");
        assert_eq!(signed(0.5, 1), "+0.5");
        assert_eq!(opt(None, 1), "—");
        assert_eq!(bytes(999), "999 B");
        assert_eq!(bytes(1_234_567), "1.2 MB");
        assert_eq!(micros(85.4), "85 µs");
        assert_eq!(micros(70_000.0), "70.0 ms");
        assert_eq!(pad("k̂_e", 5), "k̂_e  ");
        assert_eq!(pad("ε", 3), "ε  ");
    }
}
