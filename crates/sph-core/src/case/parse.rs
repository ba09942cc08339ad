//! Reading a case's text: the TOML parser's and serde's errors with the key and the line, in
//! plain words (a number, a whole number) and with the key meant where one was misspelt; the
//! line of the key that a check after parsing names; and the `--set key=value` overrides
//! (dotted keys, array elements by index), whose errors name the `--set` argument.

use super::{Case, CaseError};

/// The 1-based line of byte `offset` in `text`.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

pub(super) fn deserialize_text(text: &str) -> Result<Case, CaseError> {
    let de = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        let line = inner.span().map(|s| line_of(text, s.start));
        let message = plain(&path, &parse_message(inner.message(), text, inner.span()));
        CaseError { key: (path != ".").then_some(path), line, message, set: None }
    })
}

pub(super) fn deserialize_value(value: toml::Value) -> Result<Case, CaseError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let message = plain(&path, e.into_inner().message());
        CaseError { key: (path != ".").then_some(path), line: None, message, set: None }
    })
}

pub(super) fn toml_error(e: &toml::de::Error, text: &str) -> CaseError {
    let line = e.span().map(|s| line_of(text, s.start));
    CaseError { key: None, line, message: parse_message(e.message(), text, e.span()), set: None }
}

/// One step of a key's path: a table's key or an array's index.
#[derive(Clone, Debug, PartialEq)]
enum Step {
    Key(String),
    Index(usize),
}

/// The steps of a key as errors name it (`bodies[0].shape.max`) or as `--set` spells it
/// (`bodies.0.shape.max`).
fn steps(key: &str) -> Vec<Step> {
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        if !name.is_empty() {
            out.push(match name.parse::<usize>() {
                Ok(i) => Step::Index(i),
                Err(_) => Step::Key(name.to_string()),
            });
        }
        while let Some((index, after)) = rest.split_once(']') {
            if let Ok(i) = index.parse() {
                out.push(Step::Index(i));
            }
            rest = after.strip_prefix('[').unwrap_or(after);
        }
    }
    out
}

/// The 1-based line of `key` in the case's text, or of the deepest table above it that the text
/// has (a key left at its default has no line, its table has one).
fn line_of_key(text: &str, key: &str) -> Option<usize> {
    use toml_edit::{Item, Value};
    let doc = toml_edit::ImDocument::parse(text).ok()?;
    let mut found: Option<std::ops::Range<usize>> = None;
    let mut item: Option<&Item> = None;
    for step in steps(key) {
        let (next, span) = match (item, &step) {
            (None, Step::Key(k)) => (doc.as_table().get(k), doc.as_table().key(k).and_then(|k| k.span())),
            (None, Step::Index(_)) => break,
            (Some(it), Step::Key(k)) => {
                let span = match it {
                    Item::Table(t) => t.key(k).and_then(|k| k.span()),
                    Item::Value(Value::InlineTable(t)) => t.key(k).and_then(|k| k.span()),
                    _ => None,
                };
                (it.get(k.as_str()), span)
            }
            (Some(it), Step::Index(i)) => (it.get(*i), None),
        };
        let Some(next) = next else { break };
        found = span.or_else(|| next.span()).or(found);
        item = Some(next);
    }
    found.map(|s| line_of(text, s.start))
}

/// `error` with where it comes from: the `--set` argument whose key it names (or a key inside
/// it, or a table it sits in), else the line of its key in the case's `text`.
pub fn locate(mut error: CaseError, text: &str, overrides: &[String]) -> CaseError {
    if error.set.is_some() {
        return error;
    }
    let Some(key) = error.key.clone() else { return error };
    let named = steps(&key);
    let related = |o: &&String| {
        let set = steps(o.split_once('=').map_or(o.as_str(), |(k, _)| k.trim()));
        let n = set.len().min(named.len());
        n > 0 && set[..n] == named[..n]
    };
    if let Some(o) = overrides.iter().rev().find(related) {
        error.set = Some(Box::new(o.clone()));
        error.line = None;
    } else if error.line.is_none() {
        error.line = line_of_key(text, &key);
    }
    error
}

/// serde's message in plain words: types named as a person reads them, and for a misspelt key
/// or value the one meant (within a few edits) instead of every possible one. `path` is the
/// key at fault.
fn plain(path: &str, message: &str) -> String {
    if let Some(rest) = message.strip_prefix("unknown field ") {
        return unknown("key", path, rest);
    }
    if let Some(rest) = message.strip_prefix("unknown variant ") {
        return unknown("value", path, rest);
    }
    for prefix in ["invalid type: ", "invalid value: "] {
        if let Some((found, expected)) =
            message.strip_prefix(prefix).and_then(|r| r.rsplit_once(", expected "))
        {
            return format!("must be {}, not {}", type_words(expected), found_words(found));
        }
    }
    if let Some(field) = message.strip_prefix("missing field ") {
        return format!("missing field {field}: add the key (docs/cases.md has each)");
    }
    message.to_string()
}

/// `` `x`, expected one of `a`, `b` `` as the one meant, or the list where none is near.
fn unknown(what: &str, path: &str, rest: &str) -> String {
    let (given, choices) = rest.split_once(", expected ").unwrap_or((rest, ""));
    let given = given.trim_matches('`');
    let choices: Vec<&str> = choices
        .trim_start_matches("one of ")
        .split(", ")
        .map(|c| c.trim_matches('`'))
        .filter(|c| !c.is_empty())
        .collect();
    let all = format!("`{}`", choices.join("`, `"));
    let near = nearest(given, &choices);
    if !near.is_empty() {
        // A value's choices are few: they follow the one meant.
        let list = if what == "value" { format!(" (one of {all})") } else { String::new() };
        return format!("unknown {what} `{given}`: did you mean {}?{list}", either(&near));
    }
    // A key of a section given at the top (`spacing` for `simulation.spacing`).
    let top = !path.contains('.') && !path.contains('[');
    if what == "key" && top {
        for section in &choices {
            let keys = section_keys(section);
            let keys: Vec<&str> = keys.iter().map(String::as_str).collect();
            let near: Vec<String> = nearest(given, &keys).iter().map(|k| format!("{section}.{k}")).collect();
            if !near.is_empty() {
                return format!("unknown key `{given}`: did you mean {}?", either(&near));
            }
        }
    }
    match choices.as_slice() {
        [] => format!("unknown {what} `{given}`"),
        [one] => format!("unknown {what} `{given}`: the only one here is `{one}`"),
        _ => format!("unknown {what} `{given}`: one of {all} (docs/cases.md has each)"),
    }
}

/// The choices nearest `given` in edits (all of them where several are as near), if within a
/// third of the longer length (at least one edit; a case difference counts as none).
fn nearest(given: &str, choices: &[&str]) -> Vec<String> {
    let lower = given.to_lowercase();
    let near: Vec<(usize, &str)> = choices
        .iter()
        .map(|c| (strsim::levenshtein(&lower, &c.to_lowercase()), *c))
        .filter(|(d, c)| *d <= (c.chars().count().max(given.chars().count()) / 3).max(1))
        .collect();
    let best = near.iter().map(|(d, _)| *d).min().unwrap_or(0);
    near.iter().filter(|(d, _)| *d == best).map(|(_, c)| c.to_string()).collect()
}

/// `` `a` `` or `` `a` or `b` ``.
fn either(names: &[String]) -> String {
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(" or ")
}

/// The keys of a top-level section of the case (`simulation`: `dimension`, `spacing`, ...), as
/// serde's own error for a key it does not know lists them: the schema is the one source.
fn section_keys(section: &str) -> Vec<String> {
    let probe = "\u{1}";
    let table = |inner: toml::Value| {
        let mut t = toml::Table::new();
        t.insert(section.to_string(), inner);
        toml::Value::Table(t)
    };
    let mut entry = toml::Table::new();
    entry.insert(probe.to_string(), toml::Value::Integer(0));
    for value in [
        table(toml::Value::Table(entry.clone())),
        table(toml::Value::Array(vec![toml::Value::Table(entry.clone())])),
    ] {
        let Err(e) = serde_path_to_error::deserialize::<_, Case>(value) else { continue };
        let message = e.into_inner().message().to_string();
        if let Some(list) = message.strip_prefix(&format!("unknown field `{probe}`, expected ")) {
            return list
                .trim_start_matches("one of ")
                .split(", ")
                .map(|c| c.trim_matches('`').to_string())
                .collect();
        }
    }
    Vec::new()
}

/// serde's name of an expected type in plain words.
fn type_words(expected: &str) -> String {
    match expected {
        "f64" | "f32" => "a number".into(),
        "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number, 0 or more".into(),
        "i64" | "i32" | "i16" | "i8" => "a whole number".into(),
        "a string" | "a borrowed string" | "string" => "text in quotes".into(),
        "a sequence" | "a sequence of numbers" => "an array, such as [0.0, 1.0]".into(),
        "a boolean" => "true or false".into(),
        other if other.starts_with("struct ") || other == "a map" || other == "map" => {
            "a table, such as { key = value }".into()
        }
        other if other.starts_with("an array of length ") => {
            format!("an array of {} values", other.trim_start_matches("an array of length "))
        }
        other => other.into(),
    }
}

/// serde's description of the value found, in plain words.
fn found_words(found: &str) -> String {
    let quoted = |s: &str| s.trim_matches('`').to_string();
    if let Some(v) = found.strip_prefix("floating point ") {
        return quoted(v);
    }
    if let Some(v) = found.strip_prefix("integer ") {
        return quoted(v);
    }
    if let Some(v) = found.strip_prefix("boolean ") {
        return quoted(v);
    }
    if let Some(v) = found.strip_prefix("string ") {
        return format!("the text {v}");
    }
    match found {
        "sequence" => "an array".into(),
        "map" => "a table".into(),
        other => other.into(),
    }
}

/// The parser's message, or one made from the offending character where the parser gives none
/// (toml 0.8 reports a control character in a comment with an empty message).
fn parse_message(message: &str, text: &str, span: Option<std::ops::Range<usize>>) -> String {
    if !message.is_empty() {
        return message.to_string();
    }
    let found = span.and_then(|s| text.get(s.start..)).and_then(|rest| rest.chars().next());
    match found {
        Some(c) if c.is_control() => {
            format!("the control character U+{:04X} is not allowed here: remove it", c as u32)
        }
        Some(c) => format!("the TOML syntax is not valid at {:?}", c),
        None => "the TOML syntax is not valid (the file may be cut short)".to_string(),
    }
}

/// Sets `key=value` in a TOML table; `value` is parsed as TOML (a number, a string, an array...)
/// and taken as a bare string when it does not parse.
pub(super) fn apply_override(table: &mut toml::Table, assignment: &str) -> Result<(), CaseError> {
    let Some((key, raw)) = assignment.split_once('=') else {
        return Err(CaseError {
            key: None,
            line: None,
            message: "is not of the form key=value (such as simulation.spacing=0.005)".to_string(),
            set: Some(Box::new(assignment.to_string())),
        });
    };
    let key = key.trim();
    let raw = raw.trim();
    let value = toml::from_str::<toml::Table>(&format!("v = {raw}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(raw.to_string()));
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(CaseError::at(key, "is not a dotted key such as `simulation.courant`"));
    }
    let mut root = toml::Value::Table(std::mem::take(table));
    let result = set_path(&mut root, &parts, value, key);
    if let toml::Value::Table(t) = root {
        *table = t;
    }
    result
}

fn set_path(root: &mut toml::Value, parts: &[&str], value: toml::Value, key: &str) -> Result<(), CaseError> {
    let mut node = root;
    for (depth, part) in parts.iter().enumerate() {
        let last = depth + 1 == parts.len();
        node = match node {
            toml::Value::Table(t) => {
                if last {
                    t.insert(part.to_string(), value);
                    return Ok(());
                }
                t.entry(part.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()))
            }
            toml::Value::Array(a) => {
                let index: usize = part
                    .parse()
                    .map_err(|_| CaseError::at(key, format!("`{part}` should be an array index")))?;
                let len = a.len();
                let Some(element) = a.get_mut(index) else {
                    return Err(CaseError::at(
                        key,
                        format!("index {index} is out of range: there are {len} elements"),
                    ));
                };
                if last {
                    *element = value;
                    return Ok(());
                }
                element
            }
            _ => return Err(CaseError::at(key, format!("`{part}` is inside a value that is not a table"))),
        };
    }
    Ok(())
}
