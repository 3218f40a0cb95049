//! Quantities in commands: numbers in digits or words ("30", "0.5", "two", "twenty-five",
//! "half", "one and a half") with units, converted to metres, degrees, scale factors or percent.
//!
//! Works on the parser's word list, where the tokenizer already split "30cm" into "30" "cm",
//! "90°" into "90" "°", and turned "½" into "0.5" and "1,5" into "1.5".

/// A quantity with its unit resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// Metres.
    Length(f32),
    /// Degrees.
    Angle(f32),
    /// A multiplier: "twice", "1.5 times", "x2".
    Factor(f32),
    /// "10%", "ten percent".
    Percent(f32),
    /// A proportion written as a fraction with no unit: "a quarter", "half", "two thirds",
    /// "1/3". Sized by what surrounds it: "a quarter larger" is ×1.25, "half as big" ×0.5.
    Fraction(f32),
    /// A number with no unit.
    Bare(f32),
}

/// Metres per unit for length unit words.
fn length_unit(w: &str, next: &str) -> Option<f64> {
    Some(match w {
        "m" | "meter" | "meters" | "metre" | "metres" | "mtr" | "mtrs" | "mt" => 1.0,
        "cm" | "cms" | "centimeter" | "centimeters" | "centimetre" | "centimetres" | "centi" => 0.01,
        "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => 0.001,
        "dm" | "decimeter" | "decimeters" | "decimetre" | "decimetres" => 0.1,
        "ft" | "foot" | "feet" | "'" => 0.3048,
        "inch" | "inches" | "\"" | "ins" => 0.0254,
        // "in" is an inch only when it does not start a phrase ("2 in front of").
        "in" if !matches!(next, "front" | "the" | "a" | "its" | "place" | "back") => 0.0254,
        "yd" | "yard" | "yards" => 0.9144,
        "km" => return None,
        _ => return None,
    })
}

fn angle_unit(w: &str) -> Option<f64> {
    Some(match w {
        "°" | "º" | "deg" | "degs" | "degree" | "degrees" => 1.0,
        "rad" | "rads" | "radian" | "radians" => 180.0 / std::f64::consts::PI,
        "turn" | "turns" | "revolution" | "revolutions" | "rotation" | "rotations" => 360.0,
        _ => return None,
    })
}

fn small_number(w: &str) -> Option<f64> {
    Some(match w {
        "zero" | "nil" => 0.0,
        "one" => 1.0,
        "two" => 2.0,
        "three" => 3.0,
        "four" => 4.0,
        "five" => 5.0,
        "six" => 6.0,
        "seven" => 7.0,
        "eight" => 8.0,
        "nine" => 9.0,
        "ten" => 10.0,
        "eleven" => 11.0,
        "twelve" => 12.0,
        "thirteen" => 13.0,
        "fourteen" => 14.0,
        "fifteen" => 15.0,
        "sixteen" => 16.0,
        "seventeen" => 17.0,
        "eighteen" => 18.0,
        "nineteen" => 19.0,
        _ => return None,
    })
}

fn tens(w: &str) -> Option<f64> {
    Some(match w {
        "twenty" => 20.0,
        "thirty" => 30.0,
        "forty" | "fourty" => 40.0,
        "fifty" => 50.0,
        "sixty" => 60.0,
        "seventy" => 70.0,
        "eighty" => 80.0,
        "ninety" => 90.0,
        _ => return None,
    })
}

fn fraction_word(w: &str) -> Option<f64> {
    Some(match w {
        "half" => 0.5,
        "quarter" => 0.25,
        "quarters" => 0.25,
        "third" | "thirds" => 1.0 / 3.0,
        _ => return None,
    })
}

/// Why a command's numbers cannot be read exactly, quoting the words: a control character (an
/// ANSI escape would otherwise leave "31" behind as a number), a number in scientific notation,
/// a number word past what rooms need ("thousand"), or a unit too large for a room ("km").
/// `None` when every number can be read as written.
pub fn unreadable(command: &str) -> Option<String> {
    if let Some(c) = command.chars().find(|c| c.is_control() && !matches!(c, '\n' | '\t')) {
        return Some(format!("the command holds the control character U+{:04X}; type it again without it", c as u32));
    }
    let words: Vec<&str> = command.split_whitespace().collect();
    for (i, w) in words.iter().enumerate() {
        let bare = w.trim_matches(|c: char| !c.is_alphanumeric() && c != '.' && c != '-' && c != '+');
        let lower = bare.to_lowercase();
        let next = words.get(i + 1).map(|n| n.trim_matches(|c: char| !c.is_alphanumeric()).to_lowercase()).unwrap_or_default();
        if scientific(&lower) {
            let plain = lower.parse::<f64>().map(|v| format!(" ({v})")).unwrap_or_default();
            return Some(format!("“{}”: write the number in plain digits{plain}", phrase(&words, i, &next)));
        }
        if let Some(e) = bad_numeral(&words, i, bare, &next) {
            return Some(e);
        }
        if matches!(lower.as_str(), "thousand" | "thousands" | "million" | "millions" | "billion" | "billions") {
            let start = (0..i).rev().take_while(|&k| number_word(&words[k].to_lowercase())).last().unwrap_or(i);
            return Some(format!("“{}” is out of range for a room", words[start..=(i + usize::from(unit_word(&next))).min(words.len() - 1)].join(" ")));
        }
        let km = matches!(lower.as_str(), "km" | "kms" | "kilometre" | "kilometres" | "kilometer" | "kilometers" | "mile" | "miles");
        if km && i > 0 && (digits(&words[i - 1].to_lowercase()).is_some() || number_word(&words[i - 1].to_lowercase())) {
            return Some(format!("“{} {w}”: give room distances in m, cm, mm, ft or inches", words[i - 1]));
        }
        let glued_km = ["km", "kms"].iter().find_map(|u| lower.strip_suffix(u)).filter(|n| digits(n).is_some());
        if glued_km.is_some() {
            return Some(format!("“{w}”: give room distances in m, cm, mm, ft or inches"));
        }
    }
    None
}

/// Whole-number digits a numeral may have: 7, up to 9,999,999. Nothing in a room comes near
/// (10,000,000 mm is 10 km, 10,000,000° is 27,778 turns), and past 2^24 the op JSON's f32
/// numbers no longer hold whole numbers exactly; a 41-digit number does not fit one at all.
pub const MAX_WHOLE_DIGITS: usize = 7;

/// The longest numeral [`digits`] reads, in characters ("0.333…" with more digits is refused,
/// not read as no number).
pub const MAX_NUMERAL_CHARS: usize = 24;

/// A numeral quoted in a message: as typed, or its start and end around "…" when it is long.
fn quoted_numeral(q: &str) -> String {
    const KEEP: usize = 48;
    if q.chars().count() <= KEEP {
        return q.to_string();
    }
    let head: String = q.chars().take(KEEP - 8).collect();
    let tail: String = q.chars().rev().take(4).collect::<Vec<_>>().into_iter().rev().collect();
    format!("{head}…{tail}")
}

/// Why a numeral in `words[i]` (`bare`: the word without the punctuation around it) cannot be
/// read as the number it says: more whole digits than [`MAX_WHOLE_DIGITS`] ("out of range for a
/// room"), longer than [`MAX_NUMERAL_CHARS`], or two separators in one number ("1,000,000",
/// which the tokenizer would read as "1.000.000", no number at all). Numbers that end an id
/// ("chair-2") are the id's, not the command's.
fn bad_numeral(words: &[&str], i: usize, bare: &str, next: &str) -> Option<String> {
    let chars: Vec<char> = bare.chars().collect();
    let digit = |k: usize| chars.get(k).is_some_and(|c| c.is_ascii_digit());
    let mut k = 0;
    while k < chars.len() {
        if !(digit(k) || (chars[k] == '.' && digit(k + 1))) {
            k += 1;
            continue;
        }
        let start = k;
        while digit(k) || (matches!(chars.get(k), Some('.' | ',' | '/')) && digit(k + 1)) {
            k += 1;
        }
        // What stands before the numeral: a sign, a multiplication sign ("x2"), or a word
        // whose suffix it is ("chair-2", "op3").
        let before = |n: usize| start.checked_sub(n).map(|p| chars[p]);
        let sign = usize::from(matches!(before(1), Some('-' | '+')));
        let times = matches!(before(1 + sign), Some('x' | 'X' | '×')) && !before(2 + sign).is_some_and(|c| c.is_alphanumeric());
        let suffix = if sign == 1 {
            before(2).is_some_and(|c| c.is_alphanumeric() || c == '_')
        } else {
            before(1).is_some_and(|c| c.is_alphanumeric() || c == '_')
        };
        if suffix && !times {
            continue;
        }
        let run: String = chars[start - sign..k].iter().collect();
        let parts: Vec<&str> = run.trim_start_matches(['-', '+']).split('/').collect();
        let whole = |p: &str| p.split(['.', ',']).next().unwrap_or("").trim_start_matches('0').len();
        let what = if parts.iter().any(|p| whole(p) > MAX_WHOLE_DIGITS) {
            "is out of range for a room"
        } else if parts.iter().any(|p| p.matches(['.', ',']).count() > 1) {
            "is not a number; write it in plain digits, e.g. “1.5” or “1000”"
        } else if run.len() > MAX_NUMERAL_CHARS {
            "has more digits than a room needs; round it (at most 24 characters)"
        } else {
            continue;
        };
        let alone = chars.len() == run.chars().count();
        let quote = if alone { phrase(words, i, next) } else { bare.to_string() };
        let digits = run.chars().filter(char::is_ascii_digit).count();
        let count = if run.chars().count() > 48 { format!(" (a number of {digits} digits)") } else { String::new() };
        return Some(format!("“{}” {what}{count}", quote.replace(&run, &quoted_numeral(&run))));
    }
    None
}

/// "1e1", "2.5e-1", "3E+2".
fn scientific(w: &str) -> bool {
    let Some((m, e)) = w.split_once('e') else { return false };
    let e = e.strip_prefix(['+', '-']).unwrap_or(e);
    !m.is_empty() && m.chars().all(|c| c.is_ascii_digit() || c == '.') && m.chars().any(|c| c.is_ascii_digit()) && !e.is_empty() && e.chars().all(|c| c.is_ascii_digit())
}

fn number_word(w: &str) -> bool {
    digits(w).is_some() || small_number(w).is_some() || tens(w).is_some() || matches!(w, "hundred" | "and" | "a")
}

fn unit_word(w: &str) -> bool {
    length_unit(w, "").is_some() || angle_unit(w).is_some()
}

/// The number at `words[i]` with its unit, if the next word is one.
fn phrase(words: &[&str], i: usize, next: &str) -> String {
    if unit_word(next) { format!("{} {}", words[i], words[i + 1]) } else { words[i].to_string() }
}

/// A number written in digits: "30", "0.5", "-45", "3/4".
pub fn digits(w: &str) -> Option<f64> {
    if w.is_empty() || w.len() > 24 {
        return None;
    }
    let first = w.as_bytes()[0];
    if !(first.is_ascii_digit() || ((first == b'-' || first == b'.') && w.len() > 1)) {
        return None;
    }
    if let Some((a, b)) = w.split_once('/') {
        let (a, b) = (a.parse::<f64>().ok()?, b.parse::<f64>().ok()?);
        return (b != 0.0).then(|| a / b).filter(|v| v.is_finite());
    }
    w.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// A plain number at `words[i]` (digits or words, without units) and how many words it spans.
/// "a"/"an" count as 1 only before "half"/"quarter"/"third" here; `quantity_at` also accepts
/// them before a unit ("a metre").
pub fn number_at(words: &[&str], i: usize) -> Option<(f64, usize)> {
    let w = *words.get(i)?;
    let at = |k: usize| words.get(i + k).copied().unwrap_or("");
    let (mut value, mut n) = if let Some(v) = digits(w) {
        (v, 1)
    } else if let Some(t) = tens(w) {
        match small_number(at(1)) {
            Some(u) if u > 0.0 && u < 10.0 => (t + u, 2),
            _ => (t, 1),
        }
    } else if let Some(v) = small_number(w) {
        (v, 1)
    } else if matches!(w, "a" | "an" | "one") && fraction_word(at(1)).is_some() {
        (fraction_word(at(1))?, 2)
    } else if let Some(f) = fraction_word(w) {
        if w == "quarters" || w == "thirds" {
            return None;
        }
        (f, 1)
    } else if w == "couple" || (w == "a" && at(1) == "couple") {
        let n = if w == "a" { 2 } else { 1 };
        let n = if words.get(i + n) == Some(&"of") { n + 1 } else { n };
        return Some((2.0, n));
    } else if (w == "a" || w == "one") && at(1) == "hundred" {
        (100.0, 2)
    } else {
        return None;
    };
    // "one hundred and twenty", "two hundred".
    if words.get(i + n) == Some(&"hundred") && (1.0..10.0).contains(&value) {
        value *= 100.0;
        n += 1;
        let skip = usize::from(words.get(i + n) == Some(&"and"));
        if let Some((rest, m)) = number_at(words, i + n + skip)
            && (1.0..100.0).contains(&rest)
            && rest.fract() == 0.0
        {
            value += rest;
            n += skip + m;
        }
    }
    // "three quarters", "two thirds".
    if value >= 1.0 && value.fract() == 0.0 && value < 10.0 {
        match words.get(i + n).copied() {
            Some("quarters" | "quarter") => return Some((value * 0.25, n + 1)),
            Some("thirds" | "third") if value < 3.0 => return Some((value / 3.0, n + 1)),
            _ => {}
        }
    }
    // "one and a half", "2 and a quarter".
    if value.fract() == 0.0
        && words.get(i + n) == Some(&"and")
        && matches!(words.get(i + n + 1).copied(), Some("a" | "one"))
        && let Some(f) = words.get(i + n + 2).and_then(|w| fraction_word(w))
    {
        value += f;
        n += 3;
    }
    Some((value, n))
}

/// The quantity at `words[i]`: a number with an optional unit, or a word like "twice" or
/// "a quarter turn". Returns it and how many words it spans.
pub fn quantity_at(words: &[&str], i: usize) -> Option<(Quantity, usize)> {
    if let Some(q) = turn_at(words, i).or_else(|| factor_word_at(words, i)) {
        return Some(q);
    }
    let w = *words.get(i)?;
    let at = |k: usize| words.get(i + k).copied().unwrap_or("");
    // "a metre", "an inch", "a foot and a half".
    let (value, mut n) = match number_at(words, i) {
        Some(v) => v,
        None if matches!(w, "a" | "an") && (length_unit(at(1), at(2)).is_some() || angle_unit(at(1)).is_some()) => {
            (1.0, 1)
        }
        None => return None,
    };
    // "half a metre", "a quarter of a metre".
    if value < 1.0 && fraction_word(words.get(i + n - 1).copied().unwrap_or("")).is_some() {
        if matches!(at(n), "of") && matches!(at(n + 1), "a" | "an") {
            n += 2;
        } else if matches!(at(n), "a" | "an") {
            n += 1;
        }
    }
    if let Some(q) = with_unit(words, i, value, n) {
        return Some(q);
    }
    if value > 0.0 && value < 1.0 && written_as_fraction(&words[i..i + n]) {
        // "half again as big": the fraction is added to the whole.
        if at(n) == "again" {
            return Some((Quantity::Factor((1.0 + value) as f32), n + 1));
        }
        return Some((Quantity::Fraction(value as f32), n));
    }
    // A bare "a"/"one" is an article, not a number.
    if matches!(w, "a" | "an") || (w == "one" && n == 1) {
        return None;
    }
    Some((Quantity::Bare(value as f32), n))
}

fn is_turn(w: &str) -> bool {
    matches!(w, "turn" | "turns" | "rotation" | "revolution" | "spin")
}

/// Turns and right angles: "a quarter turn", "half a turn", "a right angle", "a U-turn".
fn turn_at(words: &[&str], i: usize) -> Option<(Quantity, usize)> {
    let w = *words.get(i)?;
    let at = |k: usize| words.get(i + k).copied().unwrap_or("");
    let turn = |k: usize| is_turn(at(k));
    let (skip, rest) = if matches!(w, "a" | "an" | "one") { (1, at(1)) } else { (0, w) };
    let (a, n) = match rest {
        "quarter" if turn(skip + 1) => (90.0, skip + 2),
        "quarter" if at(skip + 1) == "of" && at(skip + 2) == "a" && turn(skip + 3) => (90.0, skip + 4),
        "half" if turn(skip + 1) => (180.0, skip + 2),
        "half" if at(skip + 1) == "a" && turn(skip + 2) => (180.0, skip + 3),
        "full" | "complete" | "whole" if turn(skip + 1) => (360.0, skip + 2),
        "right" if at(skip + 1) == "angle" => (90.0, skip + 2),
        "u" if turn(skip + 1) => (180.0, skip + 2),
        _ => return None,
    };
    Some((Quantity::Angle(a), n))
}

/// Multipliers said in words: "twice", "triple", "x2", "a factor of 3".
fn factor_word_at(words: &[&str], i: usize) -> Option<(Quantity, usize)> {
    let w = *words.get(i)?;
    let at = |k: usize| words.get(i + k).copied().unwrap_or("");
    match w {
        "twice" => Some((Quantity::Factor(2.0), 1)),
        "thrice" => Some((Quantity::Factor(3.0), 1)),
        "double" if !matches!(at(1), "bed" | "beds") => Some((Quantity::Factor(2.0), 1)),
        "triple" => Some((Quantity::Factor(3.0), 1)),
        "x" | "×" => digits(at(1)).map(|v| (Quantity::Factor(v as f32), 2)),
        "factor" if at(1) == "of" => number_at(words, i + 2).map(|(v, n)| (Quantity::Factor(v as f32), n + 2)),
        _ => None,
    }
}

/// `value` (its number spans `n` words from `i`) with the unit after it: a length, an angle, a
/// percentage or a factor.
fn with_unit(words: &[&str], i: usize, value: f64, n: usize) -> Option<(Quantity, usize)> {
    let at = |k: usize| words.get(i + k).copied().unwrap_or("");
    let unit = at(n);
    if let Some(k) = length_unit(unit, at(n + 1)) {
        return Some(length_from(words, i, value, n, k));
    }
    if let Some(k) = angle_unit(unit) {
        // "90 degree turn": the noun "turn" after a degree count is part of the quantity.
        let m = if k == 1.0 && is_turn(at(n + 1)) { n + 2 } else { n + 1 };
        return Some((Quantity::Angle((value * k) as f32), m));
    }
    match unit {
        "%" | "percent" | "pct" => Some((Quantity::Percent(value as f32), n + 1)),
        "per" if at(n + 1) == "cent" => Some((Quantity::Percent(value as f32), n + 2)),
        "times" | "x" | "×" | "fold" => Some((Quantity::Factor(value as f32), n + 1)),
        _ => None,
    }
}

/// A length of `value` units of `k` metres whose unit word is at `i + n`, with what may follow:
/// "a metre and a half", "2 feet 6 inches", "1 m 20 cm".
fn length_from(words: &[&str], i: usize, value: f64, n: usize, k: f64) -> (Quantity, usize) {
    let at = |k: usize| words.get(i + k).copied().unwrap_or("");
    let mut metres = value * k;
    let mut n = n + 1;
    if at(n) == "and" && matches!(at(n + 1), "a" | "one") && fraction_word(at(n + 2)).is_some() {
        metres += fraction_word(at(n + 2)).unwrap_or(0.0) * k;
        n += 3;
    }
    let skip = usize::from(at(n) == "and");
    if let Some(v2) = digits(at(n + skip)).or_else(|| small_number(at(n + skip)))
        && let Some(k2) = length_unit(at(n + skip + 1), at(n + skip + 2))
        && k2 < k
    {
        metres += v2 * k2;
        n += skip + 2;
    }
    (Quantity::Length(metres as f32), n)
}

/// Whether a number's words name a fraction ("a quarter", "two thirds", "1/3") rather than a
/// decimal ("0.25").
fn written_as_fraction(words: &[&str]) -> bool {
    words.iter().any(|w| fraction_word(w).is_some() || (w.contains('/') && digits(w).is_some()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(s: &str) -> Option<(Quantity, usize)> {
        let words: Vec<&str> = s.split(' ').collect();
        quantity_at(&words, 0)
    }

    fn len(s: &str) -> f32 {
        match q(s) {
            Some((Quantity::Length(m), _)) => m,
            other => panic!("{s}: {other:?}"),
        }
    }

    fn ang(s: &str) -> f32 {
        match q(s) {
            Some((Quantity::Angle(a), _)) => a,
            other => panic!("{s}: {other:?}"),
        }
    }

    #[test]
    fn lengths_in_digits_and_words() {
        let close = |a: f32, b: f32| (a - b).abs() < 1e-4;
        assert!(close(len("half a metre"), 0.5));
        assert!(close(len("30 cm"), 0.3));
        assert!(close(len("two feet"), 0.6096));
        assert!(close(len("a metre"), 1.0));
        assert!(close(len("a metre and a half"), 1.5));
        assert!(close(len("one and a half meters"), 1.5));
        assert!(close(len("0.75 m"), 0.75));
        assert!(close(len("twenty five centimetres"), 0.25));
        assert!(close(len("2 feet 6 inches"), 0.762));
        assert!(close(len("2 ' 6 \""), 0.762));
        assert!(close(len("a quarter of a meter"), 0.25));
        assert!(close(len("3/4 m"), 0.75));
        assert!(close(len("a couple of feet"), 0.6096));
        assert!(close(len("one hundred and twenty cm"), 1.2));
        assert!(close(len("6 inches"), 0.1524));
    }

    #[test]
    fn angles_factors_percent() {
        assert_eq!(ang("a quarter turn"), 90.0);
        assert_eq!(ang("90 °"), 90.0);
        assert_eq!(ang("forty five degrees"), 45.0);
        assert_eq!(ang("half a turn"), 180.0);
        assert_eq!(ang("a right angle"), 90.0);
        assert_eq!(ang("90 degree turn"), 90.0);
        assert_eq!(q("twice"), Some((Quantity::Factor(2.0), 1)));
        assert_eq!(q("1.5 times"), Some((Quantity::Factor(1.5), 2)));
        assert_eq!(q("x 2"), Some((Quantity::Factor(2.0), 2)));
        assert_eq!(q("10 %"), Some((Quantity::Percent(10.0), 2)));
        assert_eq!(q("ten per cent"), Some((Quantity::Percent(10.0), 3)));
        assert_eq!(q("factor of 3"), Some((Quantity::Factor(3.0), 3)));
        assert_eq!(q("45"), Some((Quantity::Bare(45.0), 1)));
        assert_eq!(q("a nightstand"), None);
        assert_eq!(q("one"), None);
        assert_eq!(q("2 in front"), Some((Quantity::Bare(2.0), 1)));
    }

    #[test]
    fn numbers_it_cannot_read_exactly_are_errors_that_quote_the_words() {
        let e = |s: &str| unreadable(s).unwrap_or_else(|| panic!("{s} was accepted"));
        assert_eq!(e("move the bed 1e1 m left"), "“1e1 m”: write the number in plain digits (10)");
        assert_eq!(e("move the bed 2.5e-1 m left"), "“2.5e-1 m”: write the number in plain digits (0.25)");
        assert_eq!(e("move the bed ten thousand metres left"), "“ten thousand metres” is out of range for a room");
        assert_eq!(e("move the bed 3 km left"), "“3 km”: give room distances in m, cm, mm, ft or inches");
        assert_eq!(e("move the bed 3km left"), "“3km”: give room distances in m, cm, mm, ft or inches");
        assert!(e("move the bed \u{1b}[31m left").contains("control character U+001B"));
        for ok in ["move the bed 30 cm left", "rotate the desk 90 degrees", "move the bed one and a half metres left", "add a stool in front of the desk", "make the wardrobe 10% smaller", "move chair-1 0.5 m back", "move the bed two hundred millimetres left"] {
            assert_eq!(unreadable(ok), None, "{ok}");
        }
    }

    #[test]
    fn overlong_and_overflowing_numerals_are_errors_that_quote_the_words() {
        let e = |s: &str| unreadable(s).unwrap_or_else(|| panic!("{s} was accepted"));
        // 41 digits: past f32 (the op JSON's numbers), and past what `digits` reads.
        let big = format!("1{}", "0".repeat(40));
        assert_eq!(digits(&big), None, "the reason it used to read as no number at all");
        assert_eq!(e(&format!("move the bed {big} cm left")), format!("“{big} cm” is out of range for a room"));
        assert_eq!(e(&format!("rotate the bed {big} degrees")), format!("“{big} degrees” is out of range for a room"));
        assert_eq!(e(&format!("scale the bed by {big}")), format!("“{big}” is out of range for a room"));
        assert_eq!(e(&format!("make the bed {big} times bigger")), format!("“{big}” is out of range for a room"));
        assert_eq!(e(&format!("make the bed {big}% bigger")), format!("“{big}%” is out of range for a room"));
        assert_eq!(e(&format!("add {big} chairs")), format!("“{big}” is out of range for a room"));
        // Glued to a unit, after "x", after a comma, negative: the same.
        assert_eq!(e(&format!("move the bed {big}cm left")), format!("“{big}cm” is out of range for a room"));
        assert_eq!(e(&format!("scale the bed x{big}")), format!("“x{big}” is out of range for a room"));
        assert_eq!(e(&format!("move the bed left,{big} cm")), format!("“left,{big}” is out of range for a room"));
        assert_eq!(e(&format!("move the bed -{big} cm left")), format!("“-{big} cm” is out of range for a room"));
        assert_eq!(e(&format!("make it {big}/3 times bigger")), format!("“{big}/3” is out of range for a room"));
        // Eight whole digits is out of range; seven is left to the op's own range check.
        assert_eq!(e("move the bed 10000000 mm left"), "“10000000 mm” is out of range for a room");
        assert_eq!(unreadable("move the bed 9999999 mm left"), None);
        assert_eq!(unreadable("move the bed 0000000000000000000.5 m left"), None);
        // A very long numeral is quoted by its ends and its length.
        let huge = "9".repeat(2000);
        let m = e(&format!("move the bed {huge} cm left"));
        assert_eq!(m, format!("“{}…9999 cm” is out of range for a room (a number of 2000 digits)", "9".repeat(40)));
        // Long decimals and numbers with thousands separators are not read as no number either.
        let long = format!("0.{}", "3".repeat(30));
        assert_eq!(e(&format!("move the bed {long} m left")), format!("“{long} m” has more digits than a room needs; round it (at most 24 characters)"));
        assert_eq!(e("move the bed 1,000,000 mm left"), "“1,000,000 mm” is not a number; write it in plain digits, e.g. “1.5” or “1000”");
        // The number of an id is the id's.
        for ok in [format!("move chair-{big} left"), format!("move op{big} left"), "move the bed 1,5 m left".to_string(), "move the bed 1.25 m left".to_string()] {
            assert_eq!(unreadable(&ok), None, "{ok}");
        }
    }

    #[test]
    fn fractions_of_size() {
        assert_eq!(q("a quarter larger"), Some((Quantity::Fraction(0.25), 2)));
        assert_eq!(q("half as big"), Some((Quantity::Fraction(0.5), 1)));
        assert_eq!(q("a half larger"), Some((Quantity::Fraction(0.5), 2)));
        assert_eq!(q("three quarters"), Some((Quantity::Fraction(0.75), 2)));
        assert_eq!(q("1/4 larger"), Some((Quantity::Fraction(0.25), 1)));
        assert_eq!(q("half again as big"), Some((Quantity::Factor(1.5), 2)));
        assert!(matches!(q("a third smaller"), Some((Quantity::Fraction(f), 2)) if (f - 1.0 / 3.0).abs() < 1e-6));
        // Decimals, whole numbers and fractions with a unit stay what they were.
        assert_eq!(q("0.25 larger"), Some((Quantity::Bare(0.25), 1)));
        assert_eq!(q("one and a half"), Some((Quantity::Bare(1.5), 4)));
        assert_eq!(ang("a quarter turn"), 90.0);
        assert!((len("half a metre") - 0.5).abs() < 1e-6);
    }
}
