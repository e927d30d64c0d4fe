//! A document's elements as a small tree, namespaces resolved, read with
//! quick-xml; and where a document being received ends.

use quick_xml::NsReader;
use quick_xml::errors::{Error, SyntaxError};
use quick_xml::events::{BytesStart, Event};
use quick_xml::name::ResolveResult;

/// One element.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Element {
    /// Its namespace (None: none declared).
    pub ns: Option<String>,
    pub name: String,
    /// (namespace, local name, value); `xmlns` declarations left out.
    pub attrs: Vec<(Option<String>, String, String)>,
    pub children: Vec<Node>,
    /// Byte offset of its `<` in the document.
    pub at: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Node {
    Element(Element),
    Text(String),
}

impl Element {
    /// An attribute in no namespace (BML's own are unqualified).
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(ns, n, _)| ns.is_none() && n == name)
            .map(|(_, _, v)| v.as_str())
    }

    /// An attribute in namespace `ns`.
    pub fn attr_in(&self, ns: &str, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(n, local, _)| n.as_deref() == Some(ns) && local == name)
            .map(|(_, _, v)| v.as_str())
    }

    pub fn elements(&self) -> impl Iterator<Item = &Element> {
        self.children.iter().filter_map(|n| match n {
            Node::Element(e) => Some(e),
            Node::Text(_) => None,
        })
    }
}

/// Where a document being received stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum End {
    /// Its root has not closed yet: more lines to come.
    Open,
    /// It ends at this byte (its root closed there, or it is broken there
    /// and the parser will say how).
    At(usize),
}

/// Where the document at the start of `text` ends, if it has.
pub(super) fn end_of_root(text: &str) -> End {
    let mut reader = NsReader::from_str(text);
    let mut depth = 0usize;
    loop {
        let event = reader.read_resolved_event().map(|(_, e)| e);
        let here = reader.buffer_position() as usize;
        match event {
            Ok(Event::Start(_)) => depth += 1,
            Ok(Event::End(_)) => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return End::At(here);
                }
            }
            Ok(Event::Empty(_)) if depth == 0 => return End::At(here),
            Ok(Event::Eof) => return End::Open,
            Ok(_) => {}
            Err(e) if unfinished(&e) => return End::Open,
            Err(_) => return End::At(text.len()),
        }
    }
}

/// An error that only means the text stops early.
fn unfinished(e: &Error) -> bool {
    matches!(
        e,
        Error::Syntax(
            SyntaxError::UnclosedComment
                | SyntaxError::UnclosedCData
                | SyntaxError::UnclosedDoctype
                | SyntaxError::UnclosedPI
                | SyntaxError::UnclosedXmlDecl
                | SyntaxError::UnclosedTag
                | SyntaxError::UnclosedSingleQuotedAttributeValue
                | SyntaxError::UnclosedDoubleQuotedAttributeValue
        )
    )
}

/// The document's root element, or what is wrong with it (and where: a
/// line and column in the document).
pub(super) fn read(text: &str) -> Result<Element, String> {
    let mut reader = NsReader::from_str(text);
    let mut stack: Vec<Element> = Vec::new();
    let where_ = |at: usize| {
        let before = &text[..at.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        format!("line {line} col {col}")
    };
    loop {
        let start = reader.buffer_position() as usize;
        let event = match reader.read_resolved_event() {
            Ok((ns, e)) => (namespace(ns), e),
            Err(e) => {
                return Err(format!(
                    "{} at {}",
                    e,
                    where_(reader.error_position() as usize)
                ));
            }
        };
        match event {
            (ns, Event::Start(e)) => stack.push(element(&reader, ns, &e, start)?),
            (ns, Event::Empty(e)) => {
                let el = element(&reader, ns, &e, start)?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(Node::Element(el)),
                    None => return Ok(el),
                }
            }
            (_, Event::End(_)) => {
                let Some(done) = stack.pop() else {
                    return Err(format!(
                        "a closing tag with no element at {}",
                        where_(start)
                    ));
                };
                match stack.last_mut() {
                    Some(parent) => parent.children.push(Node::Element(done)),
                    None => return Ok(done),
                }
            }
            (_, Event::Text(t)) => {
                let s = t.xml10_content().map_err(|e| e.to_string())?;
                text_into(&mut stack, &s, start, &where_)?;
            }
            (_, Event::CData(t)) => {
                let s = String::from_utf8_lossy(&t).into_owned();
                text_into(&mut stack, &s, start, &where_)?;
            }
            (_, Event::GeneralRef(r)) => {
                let c = match r.resolve_char_ref().map_err(|e| e.to_string())? {
                    Some(c) => c.to_string(),
                    None => match r.decode().map_err(|e| e.to_string())?.as_ref() {
                        "amp" => "&".into(),
                        "lt" => "<".into(),
                        "gt" => ">".into(),
                        "quot" => "\"".into(),
                        "apos" => "'".into(),
                        other => {
                            return Err(format!("unknown entity &{other}; at {}", where_(start)));
                        }
                    },
                };
                text_into(&mut stack, &c, start, &where_)?;
            }
            (_, Event::Eof) => {
                return Err(match stack.last() {
                    Some(e) => format!("<{}> is not closed at the end of the document", e.name),
                    None => "no element in the document".to_string(),
                });
            }
            (_, Event::DocType(_)) => {
                return Err(format!("a DOCTYPE is not taken at {}", where_(start)));
            }
            (_, Event::Decl(_) | Event::PI(_) | Event::Comment(_)) => {}
        }
    }
}

fn namespace(ns: ResolveResult<'_>) -> Option<String> {
    match ns {
        ResolveResult::Bound(n) => Some(String::from_utf8_lossy(n.as_ref()).into_owned()),
        _ => None,
    }
}

/// Text inside the element being read; outside every element only blanks
/// may stand.
fn text_into(
    stack: &mut [Element],
    s: &str,
    at: usize,
    where_: &dyn Fn(usize) -> String,
) -> Result<(), String> {
    match stack.last_mut() {
        Some(parent) => {
            match parent.children.last_mut() {
                Some(Node::Text(t)) => t.push_str(s),
                _ => parent.children.push(Node::Text(s.to_string())),
            }
            Ok(())
        }
        None if s.trim().is_empty() => Ok(()),
        None => Err(format!("text outside the root element at {}", where_(at))),
    }
}

fn element(
    reader: &NsReader<&[u8]>,
    ns: Option<String>,
    e: &BytesStart<'_>,
    at: usize,
) -> Result<Element, String> {
    let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|e| format!("in <{name}>: {e}"))?;
        let key = a.key;
        if key.as_namespace_binding().is_some() {
            continue;
        }
        let (ans, local) = reader.resolver().resolve_attribute(key);
        let value = a
            .decoded_and_normalized_value(quick_xml::XmlVersion::Implicit1_0, reader.decoder())
            .map_err(|e| format!("in <{name}>: {e}"))?
            .into_owned();
        let local = String::from_utf8_lossy(local.as_ref()).into_owned();
        attrs.push((namespace(ans), local, value));
    }
    Ok(Element {
        ns,
        name,
        attrs,
        children: Vec::new(),
        at,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_document_ends_where_its_root_closes() {
        assert_eq!(end_of_root("<bml id=\"a\">"), End::Open);
        assert_eq!(end_of_root("<bml id=\"a>b\" x='"), End::Open);
        assert_eq!(end_of_root("<!-- a <bml> in a comment"), End::Open);
        let doc = "<?xml version=\"1.0\"?><!-- c --><bml id=\"a\"><wait id=\"w\"/></bml>";
        assert_eq!(
            end_of_root(&format!("{doc}  # 3 1 0 0")),
            End::At(doc.len())
        );
        assert_eq!(end_of_root("<bml id=\"a\"/>"), End::At(13));
        // Broken: it ends, and the parser says why.
        assert!(matches!(end_of_root("<bml></wait>"), End::At(_)));
    }

    #[test]
    fn elements_resolve_namespaces_and_entities() {
        let doc = r#"<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" xmlns:x="urn:x" id="b">
  <speech id="s"><text>Tom &amp; <sync id="t1"/>Jerry&#33;</text></speech><x:dance id="d" x:speed="2"/>
</bml>"#;
        let root = read(doc).unwrap();
        assert_eq!(root.name, "bml");
        assert_eq!(root.ns.as_deref(), Some(super::super::NS));
        let kids: Vec<&Element> = root.elements().collect();
        assert_eq!(kids[1].ns.as_deref(), Some("urn:x"));
        assert_eq!(kids[1].attrs[1].0.as_deref(), Some("urn:x"));
        let text = kids[0].elements().next().unwrap();
        assert_eq!(text.children[0], Node::Text("Tom & ".into()));
        assert_eq!(text.children[2], Node::Text("Jerry!".into()));
        let e = read("<bml id=\"b\">\n  <wait id=\"w\">\n</bml>").unwrap_err();
        assert!(e.contains("line 3"), "{e}");
    }
}
