//! Reading a `/saac/cycle` message: the text `CycleEncoder` writes, read by hand, and
//! anything else through serde_json.
//!
//! serde_json spends most of an hour's read matching 40 keys and walking its visitors;
//! the encoder's text has every key in one order with values in a few shapes, so a
//! reader that expects exactly that text decodes it several times faster. It accepts
//! nothing else: a key out of order, a space, an integer in a real's place (serde reads
//! `-0` as +0.0), any other shape gives `None`, and serde_json reads the message as it
//! always did. Tests check the two agree bit for bit.

use super::encode::with_cycle_fields;
use super::schema::{all_modes, all_phases, all_tasks};
use saac_core::cycle::{ControllerKind, Cycle, Faults, Mode, Phase, TaskState};

/// The message's cycle, by the fast reader when it can, else by serde_json.
pub fn decode(bytes: &[u8]) -> Result<Cycle, serde_json::Error> {
    match fast(bytes) {
        Some(c) => Ok(c),
        None => serde_json::from_slice(bytes),
    }
}

struct Text<'a> {
    b: &'a [u8],
    i: usize,
}

impl<'a> Text<'a> {
    fn key(&mut self, key: &str) -> Option<()> {
        let k = key.as_bytes();
        let end = self.i.checked_add(k.len())?;
        (self.b.get(self.i..end)? == k).then(|| self.i = end)
    }

    /// The value's text, up to the next `,` or `}` (no value of the encoder holds one).
    fn value(&mut self) -> &'a [u8] {
        let rest = &self.b[self.i.min(self.b.len())..];
        let n = rest
            .iter()
            .position(|&c| c == b',' || c == b'}')
            .unwrap_or(rest.len());
        self.i += n;
        &rest[..n]
    }

    fn real(&mut self) -> Option<f64> {
        let v = self.value();
        match v {
            b"\"NaN\"" => Some(f64::NAN),
            b"\"inf\"" => Some(f64::INFINITY),
            b"\"-inf\"" => Some(f64::NEG_INFINITY),
            _ if is_json_float(v) => std::str::from_utf8(v).ok()?.parse().ok(),
            _ => None,
        }
    }

    fn count<T: TryFrom<u64>>(&mut self) -> Option<T> {
        let v = self.value();
        // JSON has no leading zeros; one digit `0` is the only number starting with one.
        if v.is_empty() || (v.len() > 1 && v[0] == b'0') || !v.iter().all(u8::is_ascii_digit) {
            return None;
        }
        T::try_from(std::str::from_utf8(v).ok()?.parse::<u64>().ok()?).ok()
    }

    fn name<T: Named>(&mut self) -> Option<T> {
        let v = self.value();
        T::named(v.strip_prefix(b"\"")?.strip_suffix(b"\"")?)
    }
}

/// A string field's value by its name, from the schema's lists of variants.
trait Named: Sized {
    fn named(name: &[u8]) -> Option<Self>;
}

macro_rules! named {
    ($($t:ty => $all:expr),*) => {$(
        impl Named for $t {
            fn named(name: &[u8]) -> Option<Self> {
                $all.into_iter().find(|v| v.name().as_bytes() == name)
            }
        }
    )*};
}

named!(
    Phase => all_phases(),
    Mode => all_modes(),
    ControllerKind => ControllerKind::ALL,
    TaskState => all_tasks()
);

/// A JSON number with a fraction or an exponent: `-?(0|[1-9]d*)(.d+)?([eE][+-]?d+)?`.
fn is_json_float(v: &[u8]) -> bool {
    let mut i = usize::from(v.first() == Some(&b'-'));
    let digits = |i: &mut usize| {
        let start = *i;
        while v.get(*i).is_some_and(u8::is_ascii_digit) {
            *i += 1;
        }
        *i - start
    };
    let int_start = i;
    let int_len = digits(&mut i);
    if int_len == 0 || (int_len > 1 && v[int_start] == b'0') {
        return false;
    }
    let mut fraction_or_exponent = false;
    if v.get(i) == Some(&b'.') {
        i += 1;
        if digits(&mut i) == 0 {
            return false;
        }
        fraction_or_exponent = true;
    }
    if matches!(v.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(v.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return false;
        }
        fraction_or_exponent = true;
    }
    fraction_or_exponent && i == v.len()
}

/// Reads the fields `with_cycle_fields` lists, in its order (the encoder's).
macro_rules! read_fields {
    ($t:expr; $first:ident: $first_how:ident, $($name:ident: $how:ident,)*) => {{
        $t.key(concat!("{\"", stringify!($first), "\":"))?;
        let $first = read_fields!(@value $t, $first_how);
        $(
            $t.key(concat!(",\"", stringify!($name), "\":"))?;
            let $name = read_fields!(@value $t, $how);
        )*
        $t.key("}")?;
        ($t.i == $t.b.len()).then_some(Cycle { $first, $($name,)* })
    }};
    (@value $t:expr, real) => { $t.real()? };
    (@value $t:expr, count) => { $t.count()? };
    (@value $t:expr, bits) => { Faults($t.count()?) };
    (@value $t:expr, name) => { $t.name()? };
}

/// The encoder's text, or `None`.
pub fn fast(bytes: &[u8]) -> Option<Cycle> {
    let mut t = Text { b: bytes, i: 0 };
    // The struct literal names every field: a field missing from the list fails to compile.
    with_cycle_fields!(read_fields!(t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::encode::CycleEncoder;
    use saac_core::sim::rng::Rng;

    /// Bit for bit, NaN included (both readers give the one NaN of `f64::NAN`).
    fn bits(c: &Cycle) -> Vec<u64> {
        let v = serde_json::to_value(c).unwrap();
        let mut out = Vec::new();
        for (_, x) in v.as_object().unwrap() {
            out.push(match x {
                serde_json::Value::Number(n) => n.as_f64().unwrap().to_bits(),
                serde_json::Value::String(s) => {
                    s.bytes().fold(7u64, |h, b| h.wrapping_mul(31) ^ u64::from(b))
                }
                other => panic!("{other}"),
            });
        }
        out
    }

    fn random_cycle(r: &mut Rng, k: u64) -> Cycle {
        const SPECIAL: [f64; 12] = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            5e-324,
            f64::MAX,
            f64::MIN,
            1e16,
            9007199254740993.0,
            1e-7,
            -123456.789,
        ];
        let mut real = |i: u64| {
            let u = r.unit();
            match (k + i) % 3 {
                0 => SPECIAL[((u * 12.0) as usize).min(11)],
                1 => f64::from_bits((u * u64::MAX as f64) as u64),
                _ => (u - 0.5) * 10f64.powi(((k + i) % 9) as i32 - 4),
            }
        };
        Cycle {
            n: k * 7919,
            t_s: real(1),
            f_d_n: real(2),
            f_e_n: real(3),
            f_hat_n: real(4),
            e_f_n: real(5),
            x_m: real(6),
            x_c_m: real(7),
            k_hat_n_per_m: real(8),
            x_hat_m: real(9),
            eps_n: real(10),
            period_error_us: real(11),
            true_f_n: real(12),
            b_n_s_per_m: real(13),
            phase: all_phases()[(k % 3) as usize],
            mode: all_modes()[(k % 4) as usize],
            controller: ControllerKind::ALL[(k % 3) as usize],
            task: all_tasks()[(k % 8) as usize],
            faults: Faults((k * 37) as u32),
            limited: Faults((k % 5) as u32),
            sensor_lost: k * 3,
            dropped: k % 2,
            viewer_dropped: u64::MAX - k,
            pass: (k % 4) as u32,
            ..Cycle::default()
        }
    }

    #[test]
    fn the_encoders_text_reads_fast_and_equal_to_serde_json() {
        let mut r = Rng::new(11);
        let mut enc = CycleEncoder::new();
        for k in 0..5000 {
            let c = random_cycle(&mut r, k);
            let mut text = Vec::new();
            enc.encode(&c, &mut text);
            let fast = fast(&text).unwrap_or_else(|| panic!("{}", String::from_utf8_lossy(&text)));
            let slow: Cycle = serde_json::from_slice(&text).unwrap();
            assert_eq!(bits(&fast), bits(&slow), "{}", String::from_utf8_lossy(&text));
        }
    }

    #[test]
    fn any_other_text_goes_to_serde_json_with_the_same_answer() {
        let mut enc = CycleEncoder::new();
        let mut text = Vec::new();
        enc.encode(&Cycle::default(), &mut text);
        let s = String::from_utf8(text).unwrap();
        let variants = [
            s.replacen("\"t_s\":0.0", "\"t_s\":-0", 1),
            s.replacen("\"t_s\":0.0", "\"t_s\": 0.0", 1),
            s.replacen("\"n\":0", "\"n\":00", 1),
            s.replacen("\"n\":0", "\"n\":5", 1) + " ",
            s.replacen("\"phase\":\"free\"", "\"phase\":\"sideways\"", 1),
            s.replacen(",\"dropped\":0,\"viewer_dropped\":0", "", 1),
            s.replacen("\"t_s\":0.0", "\"t_s\":.5", 1),
            s.replacen("\"t_s\":0.0", "\"t_s\":1e", 1),
            s.replacen("{\"n\":0,", "{\"x\":1,\"n\":0,", 1),
        ];
        for v in &variants {
            assert_ne!(v, &s);
            assert!(fast(v.as_bytes()).is_none(), "{v}");
            match (
                decode(v.as_bytes()),
                serde_json::from_slice::<Cycle>(v.as_bytes()),
            ) {
                (Ok(a), Ok(b)) => assert_eq!(bits(&a), bits(&b)),
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                (a, b) => panic!("{v}: {a:?} vs {b:?}"),
            }
        }
    }

    #[test]
    fn json_floats_by_hand() {
        for ok in ["0.0", "-0.0", "1e16", "5e-324", "1.5E+3", "-123.25"] {
            assert!(is_json_float(ok.as_bytes()), "{ok}");
        }
        for bad in ["0", "-0", "01.5", ".5", "1.", "1e", "+1.0", "inf", "1.0x", ""] {
            assert!(!is_json_float(bad.as_bytes()), "{bad}");
        }
    }
}
