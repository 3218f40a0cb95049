//! A Java `.properties` reader (the format of `PluginFurnitureCatalog.properties`): `key=value`
//! or `key: value` lines, `#`/`!` comments, backslash line continuations and `\uXXXX` escapes.
//! The file is ISO-8859-1 by the Java rules; UTF-8 is accepted too.

use std::collections::HashMap;

/// Parses properties text into a map (later keys win, as in Java).
pub fn parse(bytes: &[u8]) -> HashMap<String, String> {
    let text = match std::str::from_utf8(bytes) {
        Ok(s) => s.to_string(),
        Err(_) => bytes.iter().map(|&b| b as char).collect(),
    };
    let mut out = HashMap::new();
    let mut logical = String::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        let mut l = line.trim_start().to_string();
        if logical.is_empty() && (l.starts_with('#') || l.starts_with('!') || l.is_empty()) {
            continue;
        }
        // A line ending in an odd number of backslashes continues on the next line.
        loop {
            let trailing = l.chars().rev().take_while(|&c| c == '\\').count();
            if trailing % 2 == 1 {
                l.pop();
                logical.push_str(&l);
                match lines.next() {
                    Some(next) => l = next.trim_start().to_string(),
                    None => {
                        l.clear();
                        break;
                    }
                }
            } else {
                break;
            }
        }
        logical.push_str(&l);
        let (k, v) = split_key_value(&logical);
        out.insert(unescape(&k), unescape(&v));
        logical.clear();
    }
    out
}

fn split_key_value(line: &str) -> (String, String) {
    let chars: Vec<char> = line.chars().collect();
    let mut i = 0;
    let mut key = String::new();
    while i < chars.len() {
        let c = chars[i];
        if c == '\\' && i + 1 < chars.len() {
            key.push(c);
            key.push(chars[i + 1]);
            i += 2;
            continue;
        }
        if c == '=' || c == ':' || c.is_whitespace() {
            break;
        }
        key.push(c);
        i += 1;
    }
    // Skip whitespace, at most one separator, then whitespace.
    while i < chars.len() && chars[i].is_whitespace() {
        i += 1;
    }
    if i < chars.len() && (chars[i] == '=' || chars[i] == ':') {
        i += 1;
    }
    while i < chars.len() && chars[i].is_whitespace() {
        i += 1;
    }
    (key, chars[i..].iter().collect())
}

fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut it = s.chars().peekable();
    while let Some(c) = it.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match it.next() {
            Some('t') => out.push('\t'),
            Some('n') => out.push('\n'),
            Some('r') => out.push('\r'),
            Some('f') => out.push('\u{c}'),
            Some('u') => {
                let hex: String = (0..4).filter_map(|_| it.next()).collect();
                match u32::from_str_radix(&hex, 16).ok().and_then(char::from_u32) {
                    Some(ch) => out.push(ch),
                    None => out.push_str(&hex),
                }
            }
            Some(other) => out.push(other),
            None => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_java_properties() {
        let text = b"# comment\nid=Lib\nname#1 = Bed \\u00e9\nlong = a \\\n   b\nkey\\=x:y\n! other\nlatin=\xe9\n";
        let p = parse(text);
        assert_eq!(p["id"], "Lib");
        assert_eq!(p["name#1"], "Bed \u{e9}");
        assert_eq!(p["long"], "a b");
        assert_eq!(p["key=x"], "y");
        assert_eq!(p["latin"], "\u{e9}");
        assert_eq!(p.len(), 5);
    }
}
