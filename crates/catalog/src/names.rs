//! Names made for every assembly of an enumeration (parts, joints, URDF links), built by
//! copying: a sweep names millions of KCs, and `format!`'s machinery cost several times the
//! copying there.

/// The concatenation of `parts`.
pub(crate) fn joined(parts: &[&str]) -> String {
    let mut s = String::with_capacity(parts.iter().map(|p| p.len()).sum());
    for p in parts {
        s.push_str(p);
    }
    s
}

/// `prefix`, the decimal digits of `n`, then the `suffix` parts: `format!("{prefix}{n}…")`.
pub(crate) fn numbered(prefix: &str, n: usize, suffix: &[&str]) -> String {
    let mut digits = [0u8; 20];
    let mut at = digits.len();
    let mut rest = n;
    loop {
        at -= 1;
        // a remainder below 10 is one ASCII digit
        digits[at] = b'0' + (rest % 10) as u8;
        rest /= 10;
        if rest == 0 {
            break;
        }
    }
    let digits = std::str::from_utf8(&digits[at..]).expect("ASCII digits");
    let mut s = String::with_capacity(
        prefix.len() + digits.len() + suffix.iter().map(|p| p.len()).sum::<usize>(),
    );
    s.push_str(prefix);
    s.push_str(digits);
    for p in suffix {
        s.push_str(p);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_formatted_ones() {
        for n in [0, 7, 10, 42, 999, 1000, 123_456_789, usize::MAX] {
            assert_eq!(numbered("p", n, &["_", "rot"]), format!("p{n}_rot"));
            assert_eq!(numbered("j", n, &[]), format!("j{n}"));
        }
        assert_eq!(joined(&["a", "_", "b"]), "a_b");
        assert_eq!(joined(&[]), "");
    }
}
