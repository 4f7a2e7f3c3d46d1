//! Reads XML text into a small element tree with source positions (quick-xml).
//!
//! Only elements, attributes and text matter to the scene format; comments, processing
//! instructions and the declaration are skipped. quick-xml expands only the five
//! predefined entities and character references, so a document cannot blow up by entity
//! expansion. The tree is built with an explicit stack and dropped iteratively, so deep
//! nesting (up to [`MAX_NESTING`] levels) never recurses.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// The deepest element nesting accepted.
pub const MAX_NESTING: usize = 100_000;

/// An element: its name as written, attributes, concatenated text and children.
#[derive(Debug, PartialEq, Default)]
pub struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub text: String,
    pub children: Vec<Element>,
    /// Byte offset of the `<` in the source ([`position`] turns it into line and column).
    pub offset: usize,
}

impl Drop for Element {
    /// Drops the subtree with an explicit stack instead of recursion.
    fn drop(&mut self) {
        let mut pending = std::mem::take(&mut self.children);
        while let Some(mut e) = pending.pop() {
            pending.append(&mut e.children);
        }
    }
}

impl Element {
    /// The value of attribute `name` (case-insensitive).
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
}

/// The 1-based (line, column) of byte `offset` in `src`, columns counted in characters.
/// Called only to report an error, so the linear scan costs nothing in normal runs.
pub fn position(src: &str, offset: usize) -> (u32, u32) {
    let mut offset = offset.min(src.len());
    while !src.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line as u32, before[start..].chars().count() as u32 + 1)
}

/// A syntax error: position and message.
pub type SyntaxError = ((u32, u32), String);

fn element(start: &BytesStart, offset: usize) -> Result<Element, String> {
    let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in start.attributes() {
        let a = a.map_err(|e| format!("bad attribute in <{name}>: {e}"))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a.unescape_value().map_err(|e| format!("bad attribute value in <{name}>: {e}"))?;
        attrs.push((key, value.into_owned()));
    }
    Ok(Element { name, attrs, text: String::new(), children: Vec::new(), offset })
}

/// Parses a whole document and returns its root element.
pub fn parse(src: &str) -> Result<Element, SyntaxError> {
    let at = |offset: usize| position(src, offset);
    let mut reader = Reader::from_str(src);
    reader.config_mut().trim_text(false);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader
            .read_event()
            .map_err(|e| (at(reader.error_position() as usize), format!("malformed XML: {e}")))?;
        let here = before;
        match event {
            Event::Start(_) | Event::Empty(_) if root.is_some() => {
                return Err((at(here), "more than one root element".to_string()));
            }
            Event::Start(_) if stack.len() >= MAX_NESTING => {
                return Err((at(here), format!("elements nested deeper than {MAX_NESTING} levels")));
            }
            Event::Start(s) => stack.push(element(&s, here).map_err(|m| (at(here), m))?),
            Event::Empty(s) => {
                let e = element(&s, here).map_err(|m| (at(here), m))?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(e),
                    None => root = Some(e),
                }
            }
            Event::End(_) => {
                let done = stack.pop().expect("quick-xml checks end tags against start tags");
                match stack.last_mut() {
                    Some(parent) => parent.children.push(done),
                    None => root = Some(done),
                }
            }
            Event::Text(t) => {
                let text = t.unescape().map_err(|e| (at(here), format!("malformed XML: {e}")))?;
                match stack.last_mut() {
                    Some(e) => e.text.push_str(&text),
                    None if text.trim().is_empty() => {}
                    None => return Err((at(here), "text outside the root element".to_string())),
                }
            }
            Event::CData(t) => match stack.last_mut() {
                Some(e) => e.text.push_str(&String::from_utf8_lossy(&t)),
                None => return Err((at(here), "text outside the root element".to_string())),
            },
            Event::Eof => break,
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    if let Some(open) = stack.last() {
        let end = at(src.len());
        return Err((end, format!("unexpected end of file: <{}> is not closed", open.name)));
    }
    root.ok_or_else(|| (at(src.len()), "no root element (empty document?)".to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_tree_with_positions() {
        let src = "<scene>\n  <a x=\"1\">t</a>\n  <b/>\n</scene>";
        let root = parse(src).unwrap();
        assert_eq!(root.name, "scene");
        assert_eq!(root.children.len(), 2);
        assert_eq!(position(src, root.children[0].offset), (2, 3));
        assert_eq!(root.children[0].attr("X"), Some("1"));
        assert_eq!(root.children[0].text, "t");
        assert_eq!(position(src, root.children[1].offset), (3, 3));
    }

    #[test]
    fn reports_unclosed_and_mismatched() {
        assert!(parse("<scene><a></scene>").unwrap_err().1.contains("malformed"));
        let (pos, msg) = parse("<scene>\n<a>").unwrap_err();
        assert!(msg.contains("not closed"), "{msg}");
        assert_eq!(pos.0, 2);
        assert!(parse("").unwrap_err().1.contains("no root"));
        assert!(parse("<a/><b/>").unwrap_err().1.contains("more than one root"));
    }
}
