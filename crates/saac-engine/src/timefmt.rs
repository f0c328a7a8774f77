//! UTC timestamps for file names and reports, by the `jiff` date library.

use jiff::Timestamp;

/// `epoch_ns` as a timestamp; every u64 of ns (up to the year 2554) is in jiff's range.
fn timestamp(epoch_ns: u64) -> Timestamp {
    Timestamp::from_nanosecond(i128::from(epoch_ns)).unwrap_or(Timestamp::UNIX_EPOCH)
}

/// `20261212T170501Z` for a time in ns since the Unix epoch.
pub fn compact_utc(epoch_ns: u64) -> String {
    timestamp(epoch_ns).strftime("%Y%m%dT%H%M%SZ").to_string()
}

/// `2026-12-12 17:05:01Z`.
pub fn readable_utc(epoch_ns: u64) -> String {
    timestamp(epoch_ns).strftime("%Y-%m-%d %H:%M:%SZ").to_string()
}

/// Now, in ns since the Unix epoch (0 if the clock is before 1970).
pub fn now_epoch_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_dates() {
        // `date -u -d @0` and `date -u -d @1781283901` (2026-06-12 17:05:01 UTC).
        assert_eq!(compact_utc(0), "19700101T000000Z");
        assert_eq!(compact_utc(1_781_283_901 * 1_000_000_000), "20260612T170501Z");
        // A leap day: 2024-02-29 12:00:00 UTC = 1709208000.
        assert_eq!(
            readable_utc(1_709_208_000 * 1_000_000_000),
            "2024-02-29 12:00:00Z"
        );
        // The last second of u64 ns: `date -u -d @18446744073` = 2554-07-21 23:34:33 UTC.
        assert_eq!(readable_utc(u64::MAX), "2554-07-21 23:34:33Z");
    }
}
