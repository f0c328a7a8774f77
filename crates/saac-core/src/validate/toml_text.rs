//! Where in the file, and in what words: the line of a TOML error's span, and the
//! parser's message on one line (it wraps some of them).

/// 1-based line of a byte offset.
pub fn line_of(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
}

/// The words of `s` on one line, single-spaced.
pub fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_words() {
        let text = "a = 1\nb = 2\n";
        assert_eq!(
            (line_of(text, 0), line_of(text, 6), line_of(text, 999)),
            (1, 2, 3)
        );
        assert_eq!(one_line(" expected\n  a   number "), "expected a number");
    }
}
