//! The names and paths a case file supplies, which become names and paths on the machine that
//! runs it. A case file is untrusted input (it may come from anyone), so it must not choose where
//! files are written: the types here hold only values that are safe to join to a directory, and
//! they are checked when the case is parsed, so the key and its line reach the user.
//!
//! - [`CaseName`] (`simulation.name`) becomes a directory name (`out/<name>`) and a file name
//!   (`<name>.xdmf`): it is one path component of letters, digits, `-`, `_` and `.`, not starting
//!   with `.`, at most [`CaseName::MAX_LEN`] bytes.
//! - [`RelativePath`] (`output.directory`) is a relative path without `..`, resolved under a base
//!   directory (the current directory for the output). A directory elsewhere is the user's choice
//!   on the command line (`sph run --output DIR`), never the case file's.
//!
//! Files a case reads (particle or mesh files, not yet in the schema) go through
//! [`RelativePath`] too, resolved under the case file's directory with [`RelativePath::under`]: a
//! case can then read only what lies beside it or below it. Nothing else in a case names a file.

use std::fmt;
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The name of a case: one path component of a conservative character set (see the module
/// documentation), so that `out/<name>` and `<name>.xdmf` stay inside the output tree.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Deserialize, Serialize)]
#[serde(try_from = "String", into = "String")]
pub struct CaseName(String);

impl CaseName {
    /// The longest name, in bytes (every character of a name is one byte).
    pub const MAX_LEN: usize = 64;

    /// The name of a case that neither names itself nor comes from a file.
    pub const DEFAULT: &'static str = "run";

    /// Checks `name`; the error says what to change.
    pub fn new(name: &str) -> Result<Self, String> {
        if name.is_empty() {
            return Err("must not be empty: it names the output directory".into());
        }
        if name.len() > Self::MAX_LEN {
            return Err(format!(
                "is {} bytes long; a case name is at most {} (it names the output directory)",
                name.len(),
                Self::MAX_LEN
            ));
        }
        if let Some(bad) = name.chars().find(|&c| !Self::allowed(c)) {
            let rule = "a case name is one file name of letters, digits, `-`, `_` and `.`";
            return Err(if bad == '/' || bad == '\\' {
                format!(
                    "`{}` contains `{bad}`: {rule}, and a case file cannot choose where its output \
                     goes (pass `--output DIR` on the command line for that)",
                    name.escape_debug()
                )
            } else {
                format!("`{}` contains the character {bad:?}: {rule}", name.escape_debug())
            });
        }
        if name.starts_with('.') {
            return Err(format!(
                "`{name}` starts with `.`: a case name is one file name of letters, digits, `-`, `_` \
                 and `.`, not starting with `.`"
            ));
        }
        Ok(Self(name.to_string()))
    }

    /// A valid name made from a file's stem, for a case that does not set `simulation.name`:
    /// every character outside the set becomes `_`, a leading `.` too, and the name is cut to
    /// [`CaseName::MAX_LEN`]; an empty stem gives [`CaseName::DEFAULT`]. So `my case.toml` is
    /// named `my_case`, and a user's own file name never makes an unrunnable case.
    pub fn from_stem(path: &Path) -> Self {
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let mut name: String = stem.chars().map(|c| if Self::allowed(c) { c } else { '_' }).collect();
        if name.starts_with('.') {
            name.replace_range(..1, "_");
        }
        name.truncate(Self::MAX_LEN);
        if name.is_empty() {
            name = Self::DEFAULT.to_string();
        }
        Self(name)
    }

    /// The name.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    fn allowed(c: char) -> bool {
        c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')
    }
}

impl TryFrom<String> for CaseName {
    type Error = String;
    fn try_from(name: String) -> Result<Self, String> {
        Self::new(&name)
    }
}

impl From<CaseName> for String {
    fn from(name: CaseName) -> Self {
        name.0
    }
}

impl std::ops::Deref for CaseName {
    type Target = str;
    fn deref(&self) -> &str {
        &self.0
    }
}

impl AsRef<Path> for CaseName {
    fn as_ref(&self) -> &Path {
        Path::new(&self.0)
    }
}

impl fmt::Display for CaseName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

/// A relative path without `..`, `/` at the start or control characters, from a case file: it
/// can only name something under the directory it is resolved against ([`RelativePath::under`]).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(try_from = "String", into = "String")]
pub struct RelativePath(String);

impl RelativePath {
    /// The longest path, in bytes.
    pub const MAX_LEN: usize = 1024;

    /// Checks `path`; the error says what to change.
    pub fn new(path: &str) -> Result<Self, String> {
        let elsewhere = "a case file cannot choose where on the machine files go: give a relative \
                         path, or pass `--output DIR` on the command line";
        if path.is_empty() {
            return Err("must not be empty".into());
        }
        if path.len() > Self::MAX_LEN {
            return Err(format!("is {} bytes long; at most {} are allowed", path.len(), Self::MAX_LEN));
        }
        if path.chars().any(char::is_control) {
            return Err(format!("`{}` contains a control character", path.escape_debug()));
        }
        // Windows reads `\` and `C:` as separators and drives; refuse them everywhere, so that a
        // case means the same on every machine.
        if path.contains('\\') || path.contains(':') {
            return Err(format!("`{path}` contains `\\` or `:`; separate directories with `/`"));
        }
        let mut depth = 0;
        for component in Path::new(path).components() {
            match component {
                Component::Normal(_) => depth += 1,
                Component::CurDir => {}
                Component::ParentDir => {
                    return Err(format!("`{path}` contains `..`; {elsewhere}"));
                }
                Component::RootDir | Component::Prefix(_) => {
                    return Err(format!("`{path}` is an absolute path; {elsewhere}"));
                }
            }
        }
        if depth == 0 {
            return Err(format!("`{path}` names no directory below the current one"));
        }
        Ok(Self(path.to_string()))
    }

    /// The path under `base` (the current directory for `output.directory`; the case file's
    /// directory for files a case reads).
    pub fn under(&self, base: &Path) -> PathBuf {
        base.join(&self.0)
    }

    /// The path as written.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl TryFrom<String> for RelativePath {
    type Error = String;
    fn try_from(path: String) -> Result<Self, String> {
        Self::new(&path)
    }
}

impl From<RelativePath> for String {
    fn from(path: RelativePath) -> Self {
        path.0
    }
}

impl AsRef<Path> for RelativePath {
    fn as_ref(&self) -> &Path {
        Path::new(&self.0)
    }
}

impl fmt::Display for RelativePath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}
