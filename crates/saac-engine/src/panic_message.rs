//! The message of a caught panic. `panic!` with a literal carries a `&str`, with a
//! format a `String`; anything else (`panic_any`) has no text.

use std::any::Any;

/// The panic's message, if it carries one.
pub fn of(payload: &(dyn Any + Send)) -> Option<&str> {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
}

#[cfg(test)]
mod tests {
    use super::of;

    #[test]
    fn literal_formatted_and_other_payloads() {
        // What `panic!("stuck")`, `panic!("{n} periods")` and `panic_any(7u8)` carry.
        let literal: Box<dyn std::any::Any + Send> = Box::new("stuck");
        let formatted: Box<dyn std::any::Any + Send> = Box::new(format!("{} periods", 3));
        let other: Box<dyn std::any::Any + Send> = Box::new(7_u8);
        assert_eq!(of(&*literal), Some("stuck"));
        assert_eq!(of(&*formatted), Some("3 periods"));
        assert_eq!(of(&*other), None);
    }
}
