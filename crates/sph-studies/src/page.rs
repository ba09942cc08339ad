//! Generated sections of a documentation page: the text between a pair of HTML-comment markers
//! belongs to one command (`sph convergence`, `sph scaling`), which rewrites it on every run and
//! leaves everything outside its markers, other commands' sections included, as it was.

use std::path::{Path, PathBuf};

/// The output directory of `sph convergence --docs` and `sph scaling --docs`: their data goes
/// into it and their sections into the repository's page beside it, `docs/performance.md`.
pub const DOCS_OUTPUT: &str = "docs/performance";

/// The page of the output directory `output`: `<output>.md` beside it, so that the page's links
/// into the directory are `<name>/<file>`; an error (what to change) when `output` does not end
/// in a directory name.
pub fn page_path(output: &Path) -> Result<PathBuf, String> {
    let name = output.file_name().and_then(|n| n.to_str()).ok_or_else(|| {
        format!("`{}` does not end in a directory name (the page is named after it)", output.display())
    })?;
    Ok(output.with_file_name(format!("{name}.md")))
}

/// Replaces the text between `begin` and `end` in `existing` with `section` (the markers stay, and
/// so does everything outside them); appends a marked section to a page without markers, and
/// makes `new_page(marked section)` when there is no page. Markers out of order, unpaired or
/// repeated are an error: the page is not guessed at.
pub fn splice(
    existing: Option<&str>,
    (begin, end): (&str, &str),
    section: &str,
    new_page: impl FnOnce(&str) -> String,
) -> Result<String, String> {
    let marked = format!("{begin}\n{}{end}", with_newline(section));
    let Some(text) = existing else {
        return Ok(new_page(&marked));
    };
    let count = |m: &str| text.matches(m).count();
    match (text.find(begin), text.find(end)) {
        (None, None) => Ok(format!("{}\n{marked}\n", with_newline(text))),
        (Some(b), Some(e)) if b < e && count(begin) == 1 && count(end) == 1 => {
            Ok(format!("{}{marked}{}", &text[..b], &text[e + end.len()..]))
        }
        _ => Err(format!(
            "the page must hold `{begin}` once, followed by `{end}` once: fix or remove the markers"
        )),
    }
}

/// `text` ending in a newline (unless empty).
fn with_newline(text: &str) -> String {
    if text.is_empty() || text.ends_with('\n') {
        text.to_string()
    } else {
        format!("{text}\n")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const M: (&str, &str) = ("<!-- x:begin -->", "<!-- x:end -->");

    fn fresh(marked: &str) -> String {
        format!("# new\n{marked}\n")
    }

    #[test]
    fn replaces_only_between_the_markers_and_is_idempotent() {
        let (b, e) = M;
        let other = "<!-- y:begin -->\nkept\n<!-- y:end -->\n";
        let page = format!("{other}head\n{b}\nold\n{e}\ntail\n");
        let new = splice(Some(&page), M, "new", fresh).unwrap();
        assert_eq!(new, format!("{other}head\n{b}\nnew\n{e}\ntail\n"));
        assert_eq!(splice(Some(&new), M, "new\n", fresh).unwrap(), new);
    }

    #[test]
    fn appends_to_a_page_without_markers_makes_a_new_page_and_refuses_broken_ones() {
        let (b, e) = M;
        assert_eq!(splice(Some("mine"), M, "s", fresh).unwrap(), format!("mine\n\n{b}\ns\n{e}\n"));
        assert_eq!(splice(None, M, "s", fresh).unwrap(), format!("# new\n{b}\ns\n{e}\n"));
        for broken in [format!("{e}{b}"), format!("{b} only"), format!("{b}{b}{e}"), format!("{b}{e}{e}")] {
            assert!(splice(Some(&broken), M, "s", fresh).is_err(), "{broken}");
        }
    }
}
