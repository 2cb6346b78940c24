//! Readable labels made from the identifiers of variants and data sets, for figures.

/// A readable label from a variant's or data set's name: `.` parts joined by `, `, `-` and `_`
/// as spaces, `+` spaced (`improved.thesis+kuo.hip-travel` -> `improved, thesis + kuo, hip
/// travel`); a grid label's `,` gets a space, and a decimal point stays one.
pub fn default_label(name: &str) -> String {
    let chars: Vec<char> = name.chars().collect();
    let mut out = String::with_capacity(name.len() + 8);
    for (i, &c) in chars.iter().enumerate() {
        let digit = |j: Option<usize>| j.and_then(|j| chars.get(j)).is_some_and(char::is_ascii_digit);
        match c {
            '.' if digit(i.checked_sub(1)) && digit(Some(i + 1)) => out.push('.'),
            '.' | ',' => out.push_str(", "),
            '-' | '_' => out.push(' '),
            '+' => out.push_str(" + "),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_read_as_words() {
        assert_eq!(
            default_label("improved.thesis+kuo.hip-travel"),
            "improved, thesis + kuo, hip travel"
        );
        assert_eq!(default_label("wbds_young_treadmill"), "wbds young treadmill");
        assert_eq!(default_label("knee_friction=0.05,x=1"), "knee friction=0.05, x=1");
    }
}
