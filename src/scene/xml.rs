//! Reads XML text into a small element tree with source positions (quick-xml).
//!
//! Only elements, attributes and text matter to the scene format; comments, processing
//! instructions and the declaration are skipped. quick-xml expands only the five
//! predefined entities and character references, so a document cannot blow up by entity
//! expansion. The tree is built with an explicit stack, not recursion.

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

/// An element: its name as written, attributes, concatenated text and children.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub text: String,
    pub children: Vec<Element>,
    /// 1-based line and column of the `<`.
    pub pos: (u32, u32),
}

impl Element {
    /// The value of attribute `name` (case-insensitive).
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k.eq_ignore_ascii_case(name)).map(|(_, v)| v.as_str())
    }
}

/// Maps byte offsets to 1-based (line, column), counting columns in characters.
struct Lines<'a> {
    src: &'a str,
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(src: &'a str) -> Lines<'a> {
        let starts = std::iter::once(0).chain(src.match_indices('\n').map(|(i, _)| i + 1)).collect();
        Lines { src, starts }
    }

    fn pos(&self, offset: usize) -> (u32, u32) {
        let offset = offset.min(self.src.len());
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let start = self.starts[line];
        let col = self.src.get(start..offset).map_or(offset - start, |s| s.chars().count());
        (line as u32 + 1, col as u32 + 1)
    }
}

/// A syntax error: position and message.
pub type SyntaxError = ((u32, u32), String);

fn element(start: &BytesStart, pos: (u32, u32)) -> Result<Element, String> {
    let name = String::from_utf8_lossy(start.name().as_ref()).into_owned();
    let mut attrs = Vec::new();
    for a in start.attributes() {
        let a = a.map_err(|e| format!("bad attribute in <{name}>: {e}"))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a.unescape_value().map_err(|e| format!("bad attribute value in <{name}>: {e}"))?;
        attrs.push((key, value.into_owned()));
    }
    Ok(Element { name, attrs, pos, ..Element::default() })
}

/// Parses a whole document and returns its root element.
pub fn parse(src: &str) -> Result<Element, SyntaxError> {
    let lines = Lines::new(src);
    let mut reader = Reader::from_str(src);
    reader.config_mut().trim_text(false);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader
            .read_event()
            .map_err(|e| (lines.pos(reader.error_position() as usize), format!("malformed XML: {e}")))?;
        let here = lines.pos(before);
        match event {
            Event::Start(_) | Event::Empty(_) if root.is_some() => {
                return Err((here, "more than one root element".to_string()));
            }
            Event::Start(s) => stack.push(element(&s, here).map_err(|m| (here, m))?),
            Event::Empty(s) => {
                let e = element(&s, here).map_err(|m| (here, m))?;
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
                let text = t.unescape().map_err(|e| (here, format!("malformed XML: {e}")))?;
                match stack.last_mut() {
                    Some(e) => e.text.push_str(&text),
                    None if text.trim().is_empty() => {}
                    None => return Err((here, "text outside the root element".to_string())),
                }
            }
            Event::CData(t) => match stack.last_mut() {
                Some(e) => e.text.push_str(&String::from_utf8_lossy(&t)),
                None => return Err((here, "text outside the root element".to_string())),
            },
            Event::Eof => break,
            Event::Comment(_) | Event::Decl(_) | Event::PI(_) | Event::DocType(_) => {}
        }
    }
    if let Some(open) = stack.last() {
        let end = lines.pos(src.len());
        return Err((end, format!("unexpected end of file: <{}> is not closed", open.name)));
    }
    root.ok_or_else(|| (lines.pos(src.len()), "no root element (empty document?)".to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_tree_with_positions() {
        let root = parse("<scene>\n  <a x=\"1\">t</a>\n  <b/>\n</scene>").unwrap();
        assert_eq!(root.name, "scene");
        assert_eq!(root.children.len(), 2);
        assert_eq!(root.children[0].pos, (2, 3));
        assert_eq!(root.children[0].attr("X"), Some("1"));
        assert_eq!(root.children[0].text, "t");
        assert_eq!(root.children[1].pos, (3, 3));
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
