//! The layer map in `lib.rs` ([`toonface::LAYERS`]) holds: every path a
//! file in `src/` names (in `use` statements and in code) points only at its
//! own layer or at one its layer may use, and no pure layer names GPU,
//! window, terminal, socket, serial, signal or thread code.

use std::path::{Path, PathBuf};

use toonface::{IMPURE, LAYERS, Layer};

/// One import the map does not allow.
#[derive(Debug, Clone, PartialEq)]
struct Violation {
    file: String,
    line: usize,
    message: String,
}

/// The module path of a source file: `src/face/tfo.rs` is `face::tfo`,
/// `src/console/mod.rs` is `console`; the crate roots have none.
fn module_of(rel: &str) -> Option<Vec<String>> {
    let rel = rel.strip_prefix("src/")?.strip_suffix(".rs")?;
    let mut parts: Vec<String> = rel.split('/').map(String::from).collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts == ["lib"] || parts == ["main"] || parts.is_empty() {
        return None;
    }
    Some(parts)
}

/// The most specific layer a module path belongs to.
fn layer_of(path: &[String]) -> Option<&'static Layer> {
    LAYERS
        .iter()
        .filter(|l| {
            let segs: Vec<&str> = l.module.split("::").collect();
            segs.len() <= path.len() && segs.iter().zip(path).all(|(a, b)| *a == b)
        })
        .max_by_key(|l| l.module.len())
}

/// Blanks comments and string literals (keeping line breaks), so that only
/// code is read.
fn code_only(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let blank = |c: char| if c == '\n' { '\n' } else { ' ' };
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            while i < b.len() && !(b[i] == '*' && b.get(i + 1) == Some(&'/')) {
                out.push(blank(b[i]));
                i += 1;
            }
            out.push_str("  ");
            i += 2;
        } else if c == 'r'
            && (next == Some('#') || next == Some('"'))
            && !ident(b.get(i.wrapping_sub(1)))
        {
            // A raw string: r"..." or r#"..."#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            let close: Vec<char> = std::iter::once('"')
                .chain(std::iter::repeat_n('#', hashes))
                .collect();
            j += 1;
            while j < b.len() && b[j..].iter().take(close.len()).ne(close.iter()) {
                j += 1;
            }
            j = (j + close.len()).min(b.len());
            for &ch in &b[i..j] {
                out.push(blank(ch));
            }
            i = j;
        } else if c == '"' {
            out.push(' ');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(blank(b[i]));
                    i += 1;
                }
            }
            out.push(' ');
            i += 1;
        } else if c == '\'' && b.get(i + 2) == Some(&'\'') {
            // A char literal such as '{' (lifetimes have no closing quote).
            out.push_str("   ");
            i += 3;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident(c: Option<&char>) -> bool {
    c.is_some_and(|c| c.is_alphanumeric() || *c == '_')
}

/// Expands a `use` tree (`a::{b, c::{d, self}}`) into its paths.
fn expand(tree: &str) -> Vec<String> {
    let tree: String = tree.chars().filter(|c| !c.is_whitespace()).collect();
    let Some(open) = tree.find('{') else {
        let path = tree.split(" as ").next().unwrap_or("").to_string();
        return vec![path.split("as").next().unwrap_or("").to_string()];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.len().saturating_sub(1)];
    let mut parts = Vec::new();
    let (mut depth, mut start) = (0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.is_empty())
        .flat_map(expand)
        .map(|p| {
            if p == "self" {
                prefix.trim_end_matches("::").to_string()
            } else {
                format!("{prefix}{p}")
            }
        })
        .collect()
}

/// Every path the code names, with its line: `use` trees expanded, and
/// `crate::`/`super::`/impure-crate paths written in code.
fn paths(code: &str) -> Vec<(usize, String)> {
    let line_at = |pos: usize| code[..pos].matches('\n').count() + 1;
    let mut found = Vec::new();
    let bytes = code.as_bytes();
    let mut i = 0;
    while let Some(off) = code[i..].find("use ") {
        let at = i + off;
        i = at + 4;
        let before = code[..at].trim_end().chars().last();
        let starts_statement = matches!(before, None | Some(';' | '{' | '}' | ')' | ']'))
            || code[..at].trim_end().ends_with("pub");
        if ident(code[..at].chars().last().as_ref()) || !starts_statement {
            continue;
        }
        let Some(end) = code[at..].find(';') else {
            break;
        };
        for p in expand(&code[at + 4..at + end]) {
            found.push((line_at(at), p));
        }
        i = at + end;
    }
    // Paths written in code (including `use` ones again, which is harmless).
    let roots: Vec<&str> = ["crate", "super"]
        .into_iter()
        .chain(IMPURE.iter().map(|p| p.split("::").next().unwrap_or(p)))
        .collect();
    for root in roots {
        let pat = format!("{root}::");
        let mut j = 0;
        while let Some(off) = code[j..].find(&pat) {
            let at = j + off;
            j = at + pat.len();
            let prev = code[..at].chars().last();
            if ident(prev.as_ref()) || (at >= 2 && &bytes[at - 2..at] == b"::") {
                continue;
            }
            let len = code[at..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .unwrap_or(code.len() - at);
            let p = code[at..at + len].trim_end_matches(':').to_string();
            found.push((line_at(at), p));
        }
    }
    found
}

/// Checks one source file's text against the map.
fn check(rel: &str, text: &str) -> Vec<Violation> {
    let Some(module) = module_of(rel) else {
        return Vec::new();
    };
    let Some(own) = layer_of(&module) else {
        return vec![Violation {
            file: rel.into(),
            line: 1,
            message: format!("module {} is in no layer of the map", module.join("::")),
        }];
    };
    let code = code_only(text);
    let tests_from = code
        .find("#[cfg(test)]")
        .map(|p| code[..p].matches('\n').count() + 1);
    let children: Vec<String> = code
        .lines()
        .filter_map(|l| {
            let l = l.trim().strip_prefix("pub ").unwrap_or(l.trim());
            l.strip_prefix("mod ")?
                .strip_suffix(';')
                .map(|m| m.trim().to_string())
        })
        .collect();
    let mut out = Vec::new();
    for (line, path) in paths(&code) {
        let segs: Vec<String> = path.split("::").map(String::from).collect();
        let resolved = resolve(
            &module,
            &children,
            &segs,
            tests_from.is_some_and(|t| line >= t),
        );
        let message = match resolved {
            Resolved::Crate(target) => match layer_of(&target) {
                Some(l) if l.module == own.module || own.uses.contains(&l.module) => continue,
                Some(l) => format!(
                    "{} (layer {}) uses {} (layer {}), which the layer map does not allow",
                    module.join("::"),
                    own.module,
                    target.join("::"),
                    l.module
                ),
                None if target.len() <= 1 => continue,
                None => format!(
                    "{} uses {}, which is in no layer",
                    module.join("::"),
                    target.join("::")
                ),
            },
            Resolved::External(p) if own.pure => match IMPURE
                .iter()
                .find(|i| p == **i || p.starts_with(&format!("{i}::")))
            {
                Some(i) => format!(
                    "{} is a pure layer ({}) but uses {p} ({i})",
                    module.join("::"),
                    own.module
                ),
                None => continue,
            },
            Resolved::External(_) => continue,
        };
        out.push(Violation {
            file: rel.into(),
            line,
            message,
        });
    }
    // Paths in `use` lines are seen twice (as trees and as code).
    out.sort_by(|a, b| (a.line, &a.message).cmp(&(b.line, &b.message)));
    out.dedup();
    out
}

enum Resolved {
    /// A path inside the crate, from its root.
    Crate(Vec<String>),
    External(String),
}

fn resolve(module: &[String], children: &[String], segs: &[String], in_tests: bool) -> Resolved {
    let first = segs.first().map(String::as_str).unwrap_or("");
    match first {
        "crate" => Resolved::Crate(segs[1..].to_vec()),
        "super" => {
            // Inside the file's inline `mod tests`, `super` is the file.
            let mut base = module.to_vec();
            if !in_tests {
                base.pop();
            }
            let mut rest = &segs[1..];
            while rest.first().is_some_and(|s| s == "super") {
                base.pop();
                rest = &rest[1..];
            }
            base.extend(rest.iter().cloned());
            Resolved::Crate(base)
        }
        "self" => {
            let mut base = module.to_vec();
            base.extend(segs[1..].iter().cloned());
            Resolved::Crate(base)
        }
        c if children.iter().any(|m| m == c) => {
            let mut base = module.to_vec();
            base.extend(segs.iter().cloned());
            Resolved::Crate(base)
        }
        _ => Resolved::External(segs.join("::")),
    }
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_source_follows_the_layer_map() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    sources(&root.join("src"), &mut files);
    files.sort();
    assert!(files.len() > 30, "found the sources: {files:?}");
    let mut all = Vec::new();
    for f in &files {
        let rel = f
            .strip_prefix(root)
            .expect("under the root")
            .to_string_lossy()
            .replace('\\', "/");
        let text = std::fs::read_to_string(f).expect("readable");
        all.extend(check(&rel, &text));
    }
    let report: Vec<String> = all
        .iter()
        .map(|v| format!("{}:{}: {}", v.file, v.line, v.message))
        .collect();
    assert!(
        report.is_empty(),
        "imports against the layer map:\n{}",
        report.join("\n")
    );
}

#[test]
fn an_upward_or_sideways_import_is_caught() {
    let face = "//! A face.\nuse glam::Vec2;\nuse crate::window::FrameSource;\n";
    let v = check("src/face/mod.rs", face);
    assert_eq!(v.len(), 1, "{v:?}");
    assert_eq!(v[0].line, 3);
    assert!(
        v[0].message
            .contains("face (layer face) uses window::FrameSource (layer window)"),
        "{v:?}"
    );
    // In braces, through super, and as a path in code.
    let nested = "use crate::{face::Motor, engine::Engine};\nfn f() { let _ = super::super::app::run::run; }\n";
    let v = check("src/speech/plan.rs", nested);
    let lines: Vec<usize> = v.iter().map(|v| v.line).collect();
    assert_eq!(lines, [1, 2], "{v:?}");
    assert!(
        v[0].message.contains("uses engine::Engine (layer engine)"),
        "{v:?}"
    );
    // A sibling sub-module with rules of its own: the console's state may
    // not reach up into its terminal code.
    let v = check("src/console/app.rs", "use super::ui::draw;\n");
    assert_eq!(v.len(), 1, "{v:?}");
    // Comments and strings do not count; allowed arrows pass.
    let fine = "// use crate::window;\nconst S: &str = \"crate::app\";\nuse crate::face::Motor;\nuse super::face::Unit;\n";
    assert_eq!(check("src/geometry/mod.rs", fine), []);
}

#[test]
fn a_pure_layer_importing_sockets_threads_or_the_gpu_is_caught() {
    let v = check(
        "src/speech/mod.rs",
        "use std::net::TcpStream;\nuse std::sync::{Arc, mpsc::channel};\nfn f() { ash::vk::Result::SUCCESS; }\n",
    );
    let lines: Vec<usize> = v.iter().map(|v| v.line).collect();
    assert_eq!(lines, [1, 2, 3], "{v:?}");
    // The same imports are fine where the map says the layer is not pure.
    assert_eq!(
        check(
            "src/app/server.rs",
            "use std::net::TcpStream;\nuse std::sync::mpsc::channel;\n"
        ),
        []
    );
}

#[test]
fn the_docs_map_lists_the_layers_in_order() {
    let lib = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs"))
        .expect("lib.rs");
    let rows: Vec<(String, bool)> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("//! | "))
        .filter_map(|row| {
            let cells: Vec<&str> = row.split(" | ").collect();
            let name = cells
                .first()?
                .trim_matches(|c| c == '[' || c == ']' || c == '`')
                .to_string();
            let pure = match *cells.get(1)? {
                "yes" => true,
                "no" => false,
                _ => return None,
            };
            Some((name, pure))
        })
        .collect();
    let layers: Vec<(String, bool)> = LAYERS
        .iter()
        .map(|l| (l.module.to_string(), l.pure))
        .collect();
    assert_eq!(rows, layers, "the table in lib.rs's docs and LAYERS differ");
    // Each layer uses only layers below it.
    for (i, l) in LAYERS.iter().enumerate() {
        for u in l.uses {
            let j = LAYERS.iter().position(|x| x.module == *u);
            assert!(
                j.is_some_and(|j| j < i),
                "{} uses {u}, which is not below it",
                l.module
            );
        }
    }
}
