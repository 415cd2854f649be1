//! A section of a generated page that one command writes and the others keep
//! (docs/benchmarks.md: `bench-peers`' and `bench-fmu`'s sections inside the page of
//! `benchmarks`): from its `## ` heading to the next one.

use std::path::Path;

/// The section of `page` under `heading` (to the next `## ` heading), if it has one.
pub fn extract(page: &str, heading: &str) -> Option<String> {
    let start = page.find(&format!("{heading}\n"))?;
    let rest = &page[start + heading.len()..];
    let end = rest
        .find("\n## ")
        .map_or(page.len(), |i| start + heading.len() + i + 1);
    Some(page[start..end].to_string())
}

/// The page with its section under `heading` replaced by `section`, or `section` put
/// before the criterion baselines' section (or at the end) when it has none.
pub fn splice(page: &str, heading: &str, section: &str) -> String {
    if let Some(old) = extract(page, heading) {
        return page.replacen(&old, section, 1);
    }
    match page.find("## Comparing with earlier code") {
        Some(i) => format!("{}{section}{}", &page[..i], &page[i..]),
        None => format!("{page}\n{section}"),
    }
}

/// The last section a command rendered into its folder (`<folder>/section.md`), if any.
pub fn last(folder: &Path) -> Option<String> {
    std::fs::read_to_string(folder.join("section.md")).ok()
}
