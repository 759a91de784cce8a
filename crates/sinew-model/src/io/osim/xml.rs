//! Property access on OpenSim XML elements, with errors that carry the element's line.
//!
//! OpenSim writes a property as a child element named after the property. A
//! one-object property appears either wrapped (`<function><SimmSpline/></function>`)
//! or as the object element carrying the property name (`<SimmSpline name="function"/>`);
//! [`object_prop`] handles both.

use roxmltree::Node;

/// An error located at an XML element (converted to [`crate::Error::Model`] by the loader).
#[derive(Debug, Clone)]
pub struct XmlErr {
    /// 1-based line of the element.
    pub line: u32,
    /// Element description, e.g. `<Body name="r_humerus">`.
    pub element: String,
    /// What is wrong.
    pub message: String,
}

/// Result of property access.
pub type XResult<T> = std::result::Result<T, XmlErr>;

/// What [`legalize_tag_names`] writes for the `::` of a scoped OpenSim tag name.
pub const SCOPE_SEPARATOR: &str = "__";

/// OpenSim writes nested class names as element names with `::`
/// (`<HuntCrossleyForce::ContactParametersSet>`), which XML parsers reject as a name token.
/// Rewrites `::` inside tag names to [`SCOPE_SEPARATOR`] (same length, so line and column
/// numbers of every element stay those of the file); text, attributes and comments are kept.
pub fn legalize_tag_names(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains("::") {
        return std::borrow::Cow::Borrowed(text);
    }
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let b = bytes[i];
        out.push(b);
        i += 1;
        if b != b'<' {
            continue;
        }
        // Comments, CDATA and declarations are copied verbatim.
        if text[i..].starts_with("!--") {
            let end = text[i..].find("-->").map_or(bytes.len(), |e| i + e + 3);
            out.extend_from_slice(&bytes[i..end]);
            i = end;
            continue;
        }
        if bytes.get(i) == Some(&b'/') {
            out.push(b'/');
            i += 1;
        }
        while i < bytes.len() && !matches!(bytes[i], b' ' | b'\t' | b'\r' | b'\n' | b'>' | b'/') {
            if bytes[i] == b':' && bytes.get(i + 1) == Some(&b':') {
                out.extend_from_slice(SCOPE_SEPARATOR.as_bytes());
                i += 2;
            } else {
                out.push(bytes[i]);
                i += 1;
            }
        }
    }
    // Only ASCII bytes were replaced by ASCII bytes.
    std::borrow::Cow::Owned(String::from_utf8(out).expect("still UTF-8"))
}

/// The tag name as written in the file (`::` restored, see [`legalize_tag_names`]).
pub fn tag_name(node: Node) -> String {
    node.tag_name().name().replace(SCOPE_SEPARATOR, "::")
}

/// `<tag name="...">` description of an element.
pub fn describe(node: Node) -> String {
    match node.attribute("name") {
        Some(n) if !n.is_empty() => format!("<{} name=\"{}\">", tag_name(node), n),
        _ => format!("<{}>", tag_name(node)),
    }
}

/// True if the element holds no text and no child element (`<stiffness/>`, `<x> </x>`):
/// OpenSim then keeps the property's default value.
pub fn is_empty_element(node: Node) -> bool {
    node.children().all(|c| c.is_comment() || (c.is_text() && c.text().unwrap_or("").trim().is_empty()))
}

/// A property element that holds a value: present and not empty.
fn value_child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    child(node, tag).filter(|c| !is_empty_element(*c))
}

/// An error at `node`.
pub fn err(node: Node, message: impl Into<String>) -> XmlErr {
    let pos = node.document().text_pos_at(node.range().start);
    XmlErr { line: pos.row, element: describe(node), message: message.into() }
}

/// The `name` attribute (empty if absent).
pub fn name<'a>(node: Node<'a, '_>) -> &'a str {
    node.attribute("name").unwrap_or("")
}

/// Element children of `node`.
pub fn elements<'a, 'i>(node: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children().filter(|c| c.is_element())
}

/// First element child with the given tag.
pub fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    elements(node).find(|c| c.tag_name().name() == tag)
}

/// A socket's value (trimmed, non-empty): 4.x `<socket_NAME>`, or the layout of the 4.0
/// development documents (`<connectors><Connector_T_ name="NAME"><connectee_name>`).
pub fn socket_text<'a>(node: Node<'a, '_>, socket: &str) -> Option<&'a str> {
    let direct = child(node, &format!("socket_{socket}"));
    let value = match direct {
        Some(c) => c.text(),
        None => child(node, "connectors")
            .and_then(|conns| elements(conns).find(|c| c.attribute("name") == Some(socket)))
            .and_then(|c| child(c, "connectee_name"))
            .and_then(|c| c.text()),
    };
    value.map(str::trim).filter(|s| !s.is_empty())
}

/// Trimmed text of a property element, if present.
pub fn prop_text<'a>(node: Node<'a, '_>, tag: &str) -> Option<&'a str> {
    child(node, tag).map(|c| c.text().unwrap_or("").trim())
}

/// Parses whitespace-separated numbers of an element's text.
pub fn numbers(node: Node) -> XResult<Vec<f64>> {
    let text = node.text().unwrap_or("");
    text.split_whitespace().map(|t| parse_f64(t).ok_or_else(|| err(node, format!("'{t}' is not a number")))).collect()
}

/// Parses one number as OpenSim does (accepts `inf`, `-inf`, `Inf`, `NaN` spellings).
pub fn parse_f64(t: &str) -> Option<f64> {
    match t.to_ascii_lowercase().as_str() {
        "inf" | "+inf" | "infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        "nan" => Some(f64::NAN),
        _ => t.parse::<f64>().ok(),
    }
}

/// Optional scalar property; error if present but not one number. An empty element
/// counts as absent (the property keeps its default, as in OpenSim).
pub fn prop_f64(node: Node, tag: &str) -> XResult<Option<f64>> {
    match value_child(node, tag) {
        None => Ok(None),
        Some(c) => {
            let v = numbers(c)?;
            if v.len() != 1 {
                return Err(err(c, format!("expected one number, found {}", v.len())));
            }
            Ok(Some(v[0]))
        }
    }
}

/// Scalar property with a default.
pub fn prop_f64_or(node: Node, tag: &str, default: f64) -> XResult<f64> {
    Ok(prop_f64(node, tag)?.unwrap_or(default))
}

/// Optional list property of exactly `n` numbers (an empty element counts as absent).
pub fn prop_vec(node: Node, tag: &str, n: usize) -> XResult<Option<Vec<f64>>> {
    match value_child(node, tag) {
        None => Ok(None),
        Some(c) => {
            let v = numbers(c)?;
            if v.len() != n {
                return Err(err(c, format!("expected {n} numbers, found {}", v.len())));
            }
            Ok(Some(v))
        }
    }
}

/// Optional Vec3 property (a location, orientation, direction, gravity or size); every
/// component must be finite.
pub fn prop_vec3(node: Node, tag: &str) -> XResult<Option<nalgebra::Vector3<f64>>> {
    let Some(v) = prop_vec(node, tag, 3)? else { return Ok(None) };
    if !v.iter().all(|x| x.is_finite()) {
        return Err(err(child(node, tag).unwrap_or(node), format!("<{tag}> must be three finite numbers, is {} {} {}", v[0], v[1], v[2])));
    }
    Ok(Some(nalgebra::Vector3::new(v[0], v[1], v[2])))
}

/// Optional boolean property (`true`/`false`, also `1`/`0`; an empty element counts as absent).
pub fn prop_bool(node: Node, tag: &str) -> XResult<Option<bool>> {
    match value_child(node, tag) {
        None => Ok(None),
        Some(c) => match c.text().unwrap_or("").trim().to_ascii_lowercase().as_str() {
            "true" | "1" => Ok(Some(true)),
            "false" | "0" => Ok(Some(false)),
            other => Err(err(c, format!("'{other}' is not true or false"))),
        },
    }
}

/// The object held by a one-object property `prop`: either `<prop><Type/></prop>`
/// or `<Type name="prop"/>`. Returns `None` if absent or empty.
pub fn object_prop<'a, 'i>(node: Node<'a, 'i>, prop: &str) -> Option<Node<'a, 'i>> {
    if let Some(wrapper) = child(node, prop) {
        if let Some(obj) = elements(wrapper).next() {
            return Some(obj);
        }
        return None;
    }
    elements(node).find(|c| c.attribute("name") == Some(prop) && c.tag_name().name() != prop)
}

/// Objects of a set property: `<XSet><objects>...</objects></XSet>` (or a bare list).
pub fn set_objects<'a, 'i>(set: Node<'a, 'i>) -> Vec<Node<'a, 'i>> {
    match child(set, "objects") {
        Some(objs) => elements(objs).collect(),
        None => elements(set).filter(|c| c.tag_name().name() != "groups").collect(),
    }
}

/// Deepest element nesting any OpenSim file needs (real files stay below 30 levels); deeper
/// documents are refused before any recursive reader walks them.
pub const MAX_ELEMENT_DEPTH: usize = 256;

/// Why XML text could not be parsed (the caller adds the file).
#[derive(Debug, thiserror::Error)]
pub enum XmlParseError {
    /// Elements nest deeper than [`MAX_ELEMENT_DEPTH`].
    #[error("elements nested deeper than {MAX_ELEMENT_DEPTH} levels at {line}:{column}")]
    TooDeep {
        /// 1-based line of the first element past the limit.
        line: usize,
        /// 1-based column of that element.
        column: usize,
    },
    /// The text is not well-formed XML (roxmltree's message names line and column).
    #[error("{0}")]
    Syntax(roxmltree::Error),
}

/// Parses XML text and refuses documents nested deeper than [`MAX_ELEMENT_DEPTH`] elements,
/// naming the line and column of the first element past the limit. The depth is measured by an
/// iterative scan of the text before roxmltree (whose tokenizer recurses per level) sees it.
pub fn parse_document(text: &str) -> std::result::Result<roxmltree::Document<'_>, XmlParseError> {
    if let Some(at) = first_too_deep(text.as_bytes(), MAX_ELEMENT_DEPTH) {
        let line = text.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
        let col = at - text[..at].rfind('\n').map_or(0, |i| i + 1) + 1;
        return Err(XmlParseError::TooDeep { line, column: col });
    }
    roxmltree::Document::parse(text).map_err(XmlParseError::Syntax)
}

/// Byte offset of the first start tag nested deeper than `limit`, skipping comments, CDATA,
/// processing instructions, declarations and quoted attribute values.
fn first_too_deep(b: &[u8], limit: usize) -> Option<usize> {
    let find = |from: usize, pat: &[u8]| b[from.min(b.len())..].windows(pat.len()).position(|w| w == pat).map(|p| from + p + pat.len());
    let (mut i, mut depth) = (0usize, 0usize);
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &b[i..];
        if rest.starts_with(b"<!--") {
            i = find(i + 4, b"-->")?;
        } else if rest.starts_with(b"<![CDATA[") {
            i = find(i + 9, b"]]>")?;
        } else if rest.starts_with(b"<?") {
            i = find(i + 2, b"?>")?;
        } else if rest.starts_with(b"<!") {
            i = find(i + 2, b">")?;
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = find(i + 2, b">")?;
        } else {
            let start = i;
            let mut quote = None;
            i += 1;
            while i < b.len() {
                match (quote, b[i]) {
                    (Some(q), c) if c == q => quote = None,
                    (None, b'"' | b'\'') => quote = Some(b[i]),
                    (None, b'>') => break,
                    _ => {}
                }
                i += 1;
            }
            if i < b.len() && b[i - 1] != b'/' {
                depth += 1;
                if depth > limit {
                    return Some(start);
                }
            }
            i += 1;
        }
    }
    None
}
