//! Where each field of a RON file stands, so that a range error can name its
//! line and column. serde forgets positions once a value is parsed; this
//! small scanner walks the text once and records the position of every
//! `key:` under its full path (`terrain.patches[2].mu`).

use std::collections::HashMap;

/// Line and column, both 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Position {
    /// Line (1-based).
    pub line: usize,
    /// Column (1-based, in characters).
    pub col: usize,
}

enum Frame {
    Struct { prefix: String, key: Option<String> },
    List { prefix: String, index: usize },
}

impl Frame {
    fn child_prefix(&self) -> String {
        match self {
            Frame::Struct {
                prefix,
                key: Some(k),
            } => join(prefix, k),
            Frame::Struct { prefix, key: None } => prefix.clone(),
            Frame::List { prefix, index } => format!("{prefix}[{index}]"),
        }
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Where a key stands and where its value lies (char offsets, end exclusive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Entry {
    pos: Position,
    value: (usize, usize),
}

/// Positions of the keys of a RON text, by path.
pub struct FieldPositions {
    map: HashMap<String, Entry>,
    /// Offset just after the opening parenthesis of each struct, by path.
    opens: HashMap<String, usize>,
}

/// End (exclusive) of the value starting at `start`: the first `,` or closing
/// bracket at depth 0, or a comment, with trailing whitespace trimmed.
fn value_end(chars: &[char], start: usize) -> usize {
    let (mut i, mut depth) = (start, 0i32);
    while i < chars.len() {
        match chars[i] {
            '"' => {
                i += 1;
                while i < chars.len() && chars[i] != '"' {
                    if chars[i] == '\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            '/' if depth == 0 && matches!(chars.get(i + 1), Some('/') | Some('*')) => break,
            '(' | '[' | '{' => depth += 1,
            ')' | ']' | '}' if depth == 0 => break,
            ')' | ']' | '}' => depth -= 1,
            ',' if depth == 0 => break,
            _ => {}
        }
        i += 1;
    }
    let mut end = i.min(chars.len());
    while end > start && chars[end - 1].is_whitespace() {
        end -= 1;
    }
    end
}

impl FieldPositions {
    /// Scans `text`. Malformed text yields whatever was found before the fault.
    pub fn scan(text: &str) -> Self {
        let chars: Vec<char> = text.chars().collect();
        let mut map: HashMap<String, Entry> = HashMap::new();
        let mut opens: HashMap<String, usize> = HashMap::new();
        let mut stack = vec![Frame::Struct {
            prefix: String::new(),
            key: None,
        }];
        let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
        let advance = |i: &mut usize, line: &mut usize, col: &mut usize, chars: &[char]| {
            if chars[*i] == '\n' {
                *line += 1;
                *col = 1;
            } else {
                *col += 1;
            }
            *i += 1;
        };
        while i < chars.len() {
            let c = chars[i];
            match c {
                '/' if chars.get(i + 1) == Some(&'/') => {
                    while i < chars.len() && chars[i] != '\n' {
                        advance(&mut i, &mut line, &mut col, &chars);
                    }
                }
                '/' if chars.get(i + 1) == Some(&'*') => {
                    while i < chars.len() && !(chars[i] == '*' && chars.get(i + 1) == Some(&'/')) {
                        advance(&mut i, &mut line, &mut col, &chars);
                    }
                    for _ in 0..2 {
                        if i < chars.len() {
                            advance(&mut i, &mut line, &mut col, &chars);
                        }
                    }
                }
                '"' => {
                    advance(&mut i, &mut line, &mut col, &chars);
                    while i < chars.len() && chars[i] != '"' {
                        if chars[i] == '\\' && i + 1 < chars.len() {
                            advance(&mut i, &mut line, &mut col, &chars);
                        }
                        advance(&mut i, &mut line, &mut col, &chars);
                    }
                    if i < chars.len() {
                        advance(&mut i, &mut line, &mut col, &chars);
                    }
                }
                '(' | '{' => {
                    let prefix = stack.last().map(Frame::child_prefix).unwrap_or_default();
                    if let Some(Frame::List { .. }) = stack.last() {
                        map.entry(prefix.clone()).or_insert(Entry {
                            pos: Position { line, col },
                            value: (i, value_end(&chars, i)),
                        });
                    }
                    opens.entry(prefix.clone()).or_insert(i + 1);
                    stack.push(Frame::Struct { prefix, key: None });
                    advance(&mut i, &mut line, &mut col, &chars);
                }
                '[' => {
                    let prefix = stack.last().map(Frame::child_prefix).unwrap_or_default();
                    stack.push(Frame::List { prefix, index: 0 });
                    advance(&mut i, &mut line, &mut col, &chars);
                }
                ')' | '}' | ']' => {
                    if stack.len() > 1 {
                        stack.pop();
                    }
                    advance(&mut i, &mut line, &mut col, &chars);
                }
                ',' => {
                    match stack.last_mut() {
                        Some(Frame::List { index, .. }) => *index += 1,
                        Some(Frame::Struct { key, .. }) => *key = None,
                        None => {}
                    }
                    advance(&mut i, &mut line, &mut col, &chars);
                }
                c if c.is_alphabetic() || c == '_' => {
                    let start = Position { line, col };
                    let mut word = String::new();
                    while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                        word.push(chars[i]);
                        advance(&mut i, &mut line, &mut col, &chars);
                    }
                    let mut j = i;
                    while j < chars.len() && chars[j].is_whitespace() {
                        j += 1;
                    }
                    let is_key = chars.get(j) == Some(&':') && chars.get(j + 1) != Some(&':');
                    if let (true, Some(Frame::Struct { prefix, key })) = (is_key, stack.last_mut())
                    {
                        let mut v = j + 1;
                        while v < chars.len() && chars[v].is_whitespace() {
                            v += 1;
                        }
                        let value = (v, value_end(&chars, v));
                        map.entry(join(prefix, &word))
                            .or_insert(Entry { pos: start, value });
                        *key = Some(word);
                    }
                }
                _ => advance(&mut i, &mut line, &mut col, &chars),
            }
        }
        Self { map, opens }
    }

    /// Position of `path`, or of its nearest recorded ancestor, or 1:1.
    pub fn find(&self, path: &str) -> Position {
        let mut p = path.to_string();
        loop {
            if let Some(e) = self.map.get(&p) {
                return e.pos;
            }
            match p.rfind(['.', '[']) {
                Some(cut) => p.truncate(cut),
                None => return Position { line: 1, col: 1 },
            }
        }
    }

    /// The innermost field whose value holds the character at `line`,
    /// `col` of `text` (1-based): the field a syntax or type error is in.
    pub fn field_at(&self, text: &str, line: usize, col: usize) -> Option<&str> {
        let mut offset = 0;
        for (i, l) in text.split('\n').enumerate() {
            if i + 1 == line {
                offset += col.saturating_sub(1);
                break;
            }
            offset += l.chars().count() + 1;
        }
        self.map
            .iter()
            .filter(|(_, e)| e.value.0 <= offset && offset < e.value.1.max(e.value.0 + 1))
            .min_by_key(|(_, e)| e.value.1 - e.value.0)
            .map(|(k, _)| k.as_str())
    }
}

/// A field path that cannot be set in a scenario text.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct FieldError(pub String);

/// Sets the value of the field at `path` (`vehicle.body.mass_kg`) to the RON
/// text `value`: replaces it where the file gives it, else inserts it into
/// its parent struct (creating missing parents). Paths into lists must exist.
pub fn set_field(text: &str, path: &str, value: &str) -> Result<String, FieldError> {
    let chars: Vec<char> = text.chars().collect();
    let found = FieldPositions::scan(text);
    if let Some(e) = found.map.get(path) {
        let (a, b) = e.value;
        return Ok(chars[..a]
            .iter()
            .chain(value.chars().collect::<Vec<_>>().iter())
            .chain(chars[b..].iter())
            .collect());
    }
    if path.contains('[')
        && !found
            .map
            .contains_key(path.rsplit_once('.').map_or("", |p| p.0))
    {
        return Err(FieldError(format!(
            "field {path} is not in the base scenario"
        )));
    }
    let (parent, key) = path.rsplit_once('.').unwrap_or(("", path));
    if key.is_empty() || !key.chars().all(|c| c.is_alphanumeric() || c == '_') {
        return Err(FieldError(format!("{path:?} is not a field path")));
    }
    match found.opens.get(parent) {
        Some(&at) => Ok(chars[..at].iter().collect::<String>()
            + &format!("{key}: {value}, ")
            + &chars[at..].iter().collect::<String>()),
        None if !parent.is_empty() => set_field(text, parent, &format!("({key}: {value})")),
        None => Err(FieldError(format!(
            "cannot place field {path}: the base scenario has no top-level struct"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_and_listed_fields() {
        let text = "Scenario(\n  name: \"a:b\", // x: 1\n  terrain: (default_mu: 0.8, patches: [\n    (name: \"g\", mu: 0.4),\n    (name: \"m\", mu: 0.2),\n  ]),\n)\n";
        let f = FieldPositions::scan(text);
        assert_eq!(f.find("name"), Position { line: 2, col: 3 });
        assert_eq!(
            f.find("terrain.patches[1].mu"),
            Position { line: 5, col: 17 }
        );
        assert_eq!(
            f.find("terrain.patches[0].mu"),
            Position { line: 4, col: 17 }
        );
        // A field the file leaves to its default points at its parent.
        assert_eq!(
            f.find("terrain.patches[1].angle_deg"),
            Position { line: 5, col: 5 }
        );
        assert_eq!(f.find("nothing.here"), Position { line: 1, col: 1 });
    }

    #[test]
    fn set_field_replaces_inserts_and_creates_parents() {
        let text = "Scenario(name: \"a\", vehicle: (mass_kg: 400.0, // heavy\n tyre: Linear(c: 1.0)), patches: [(mu: 0.4), (mu: 0.2)])";
        let t = set_field(text, "vehicle.mass_kg", "500.0").unwrap();
        assert!(t.contains("mass_kg: 500.0, // heavy"), "{t}");
        let t = set_field(&t, "vehicle.tyre", "Fiala(c: 2.0)").unwrap();
        assert!(t.contains("tyre: Fiala(c: 2.0))"), "{t}");
        let t = set_field(&t, "patches[1].mu", "0.1").unwrap();
        assert!(t.contains("(mu: 0.4), (mu: 0.1)"), "{t}");
        let t = set_field(&t, "analysis.k_alpha", "0.5").unwrap();
        assert!(
            t.starts_with("Scenario(analysis: (k_alpha: 0.5), name"),
            "{t}"
        );
        let t = set_field(&t, "vehicle.cg_height_m", "1.0").unwrap();
        assert!(t.contains("vehicle: (cg_height_m: 1.0, mass_kg"), "{t}");
        assert!(set_field(text, "patches[5].mu", "0.1").is_err());
    }
}
