//! The raw XML of a URDF: well-formedness with line numbers, locating elements
//! for error messages, and the Gazebo-classic extensions urdf-rs drops.

use crate::error::Error;
use std::collections::HashMap;

/// A URDF's XML, kept for locating elements and reading `<gazebo>` blocks.
pub struct UrdfXml<'a> {
    doc: roxmltree::Document<'a>,
    file: String,
}

/// A `<gazebo reference="JOINT"><springStiffness>…` block.
pub struct GazeboSpring {
    /// The joint it refers to.
    pub reference: String,
    /// `springStiffness`.
    pub stiffness: f64,
    /// `springReference` (0 when absent, as in Gazebo).
    pub reference_position: f64,
    /// Line of the `<gazebo>` element.
    pub line: Option<u32>,
}

/// What the loader takes from `<gazebo>` elements.
#[derive(Default)]
pub struct Gazebo {
    /// Joint springs.
    pub springs: Vec<GazeboSpring>,
    /// Friction `mu1` per link name.
    pub mu: HashMap<String, f64>,
    /// Gazebo tags read but not simulated.
    pub ignored: Vec<String>,
}

/// The largest URDF the loader reads \[bytes\] (16 times that with
/// `allow_large`), and the deepest element nesting (a URDF is 2–4 deep; parsers
/// recurse on nesting, so 20,000 levels overflowed the stack: no flag lifts it).
const MAX_URDF_BYTES: usize = 64 << 20;
const MAX_XML_DEPTH: usize = 64;

/// The most attributes an element may have: roxmltree checks each new one
/// against all before it, so 40,000 on one tag took 4 s and 200,000 minutes;
/// a URDF element has at most 6.
const MAX_ATTRIBUTES: usize = 256;

/// The URDF text at `path`, refused before it is read when it is not a regular
/// file or is over [`MAX_URDF_BYTES`] (16 times that with `allow_large`).
pub fn read_urdf(path: &std::path::Path, allow_large: bool) -> Result<String, Error> {
    let cap = MAX_URDF_BYTES as u64 * if allow_large { 16 } else { 1 };
    crate::input::read_text_capped(path, cap).map_err(|e| Error::io(path, e))
}

/// Refuses, before any parsing, a URDF larger than [`MAX_URDF_BYTES`], nested
/// deeper than [`MAX_XML_DEPTH`] (counted over start and end tags; comments,
/// declarations and processing instructions do not nest) or with an element of
/// more than [`MAX_ATTRIBUTES`] (its `=` outside quotes). One linear pass.
fn check_size_and_depth(text: &str, file: &str, allow_large: bool) -> Result<(), Error> {
    let max_bytes = if allow_large {
        16 * MAX_URDF_BYTES
    } else {
        MAX_URDF_BYTES
    };
    let refuse = |line: usize, message: String| Error::Urdf {
        file: file.to_string(),
        line: u32::try_from(line).ok(),
        element: "XML".into(),
        message,
    };
    if text.len() > max_bytes {
        return Err(refuse(
            1,
            format!(
                "{} bytes; expected a URDF of at most {max_bytes} bytes (--allow-large lifts the cap)",
                text.len()
            ),
        ));
    }
    let bytes = text.as_bytes();
    let (mut depth, mut line) = (0usize, 1usize);
    // Inside a start tag: its attributes so far, and the open quote if any.
    let (mut attributes, mut quote) = (None::<usize>, None::<u8>);
    for (i, &b) in bytes.iter().enumerate() {
        if let Some(count) = attributes.as_mut() {
            match (quote, b) {
                (Some(q), _) if b == q => quote = None,
                (Some(_), _) => {}
                (None, b'"' | b'\'') => quote = Some(b),
                (None, b'=') => {
                    *count += 1;
                    if *count > MAX_ATTRIBUTES {
                        return Err(refuse(
                            line,
                            format!("an element with more than {MAX_ATTRIBUTES} attributes; expected a URDF's few (a joint has 2)"),
                        ));
                    }
                }
                (None, b'>') => attributes = None,
                _ => {}
            }
        }
        match b {
            b'\n' => line += 1,
            b'<' if attributes.is_some() => {}
            b'<' => match bytes.get(i + 1) {
                Some(b'/') => depth = depth.saturating_sub(1),
                Some(b'!' | b'?') | None => {}
                Some(_) => {
                    attributes = Some(0);
                    depth += 1;
                    if depth > MAX_XML_DEPTH {
                        return Err(refuse(
                            line,
                            format!("elements nested more than {MAX_XML_DEPTH} deep; expected a URDF's few levels"),
                        ));
                    }
                }
            },
            b'>' if i > 0 && bytes[i - 1] == b'/' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    Ok(())
}

impl<'a> UrdfXml<'a> {
    /// Parses the XML; a malformed file is an error with its line and column, a
    /// file beyond the size or depth caps one naming the cap.
    pub fn parse(text: &'a str, file: &str, allow_large: bool) -> Result<Self, Error> {
        check_size_and_depth(text, file, allow_large)?;
        let doc = roxmltree::Document::parse(text).map_err(|e| {
            let pos = e.pos();
            Error::Urdf {
                file: file.to_string(),
                line: Some(pos.row),
                element: format!("XML (column {})", pos.col),
                message: format!("malformed XML: {e}"),
            }
        })?;
        // The prefix `xmlns` is bound by definition and must not be declared
        // (Namespaces in XML 1.0, §3); roxmltree accepts `xmlns:xmlns=…`, and
        // urdf-rs's XML writer then panics on the file (found by fuzzing).
        if let Some(node) = doc
            .descendants()
            .find(|n| n.namespaces().any(|ns| ns.name() == Some("xmlns")))
        {
            return Err(Error::Urdf {
                file: file.to_string(),
                line: Some(doc.text_pos_at(node.range().start).row),
                element: format!("<{}>", node.tag_name().name()),
                message: "declares the reserved prefix xmlns (xmlns:xmlns=…); expected well-formed XML namespaces".into(),
            });
        }
        if doc.root_element().tag_name().name() != "robot" {
            return Err(Error::Urdf {
                file: file.to_string(),
                line: Some(1),
                element: format!("<{}>", doc.root_element().tag_name().name()),
                message: "expected <robot> as the root element".into(),
            });
        }
        Ok(Self {
            doc,
            file: file.to_string(),
        })
    }

    /// Refuses a revolute or prismatic joint without `<limit>`: URDF requires
    /// one, and urdf-rs would read its absence as limits of zero.
    pub fn check_limits(&self) -> Result<(), Error> {
        let unlimited = self.doc.root_element().children().find(|n| {
            n.has_tag_name("joint")
                && matches!(n.attribute("type"), Some("revolute" | "prismatic"))
                && !n.children().any(|c| c.has_tag_name("limit"))
        });
        match unlimited {
            None => Ok(()),
            Some(joint) => Err(self.error_at(
                Some(self.doc.text_pos_at(joint.range().start).row),
                "joint",
                joint.attribute("name").unwrap_or_default(),
                format!(
                    "a {} joint without <limit>: expected <limit effort=… velocity=…> (URDF requires it; a continuous joint has none)",
                    joint.attribute("type").unwrap_or_default()
                ),
            )),
        }
    }

    /// The line of `<tag name="name">`, if present.
    pub fn line_of(&self, tag: &str, name: &str) -> Option<u32> {
        self.doc
            .root_element()
            .children()
            .find(|n| n.has_tag_name(tag) && (name.is_empty() || n.attribute("name") == Some(name)))
            .map(|n| self.doc.text_pos_at(n.range().start).row)
    }

    /// An error about `<tag name="name">`, located in the file.
    pub fn error(&self, tag: &str, name: &str, message: String) -> Error {
        self.error_at(self.line_of(tag, name), tag, name, message)
    }

    /// An error about an element at a known line.
    pub fn error_at(&self, line: Option<u32>, tag: &str, name: &str, message: String) -> Error {
        Error::Urdf {
            file: self.file.clone(),
            line,
            element: if name.is_empty() {
                format!("<{tag}>")
            } else {
                format!("<{tag}> {name:?}")
            },
            message,
        }
    }

    /// Reads the `<gazebo reference=…>` blocks.
    pub fn gazebo(&self) -> Result<Gazebo, Error> {
        let mut out = Gazebo::default();
        for g in self
            .doc
            .root_element()
            .children()
            .filter(|n| n.has_tag_name("gazebo"))
        {
            let line = self.doc.text_pos_at(g.range().start).row;
            let reference = g.attribute("reference").unwrap_or("").to_string();
            let number = |tag: &str| -> Result<Option<f64>, Error> {
                let Some(n) = g.children().find(|c| c.has_tag_name(tag)) else {
                    return Ok(None);
                };
                let text = n.text().unwrap_or("").trim();
                match text.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(Some(x)),
                    _ => Err(self.error_at(
                        Some(self.doc.text_pos_at(n.range().start).row),
                        "gazebo",
                        &reference,
                        format!("<{tag}>{text}</{tag}>: expected a finite number"),
                    )),
                }
            };
            let stiffness = number("springStiffness")?;
            let spring_ref = number("springReference")?;
            let mu1 = number("mu1")?;
            if let Some(k) = stiffness {
                if k < 0.0 {
                    return Err(self.error_at(
                        Some(line),
                        "gazebo",
                        &reference,
                        format!("<springStiffness>{k}</springStiffness>: expected a stiffness ≥ 0"),
                    ));
                }
                if reference.is_empty() {
                    return Err(self.error_at(Some(line), "gazebo", "", "<springStiffness> outside a <gazebo reference=\"JOINT\">; expected a joint reference".into()));
                }
                out.springs.push(GazeboSpring {
                    reference: reference.clone(),
                    stiffness: k,
                    reference_position: spring_ref.unwrap_or(0.0),
                    line: Some(line),
                });
            }
            if let Some(mu) = mu1 {
                if mu < 0.0 {
                    return Err(self.error_at(
                        Some(line),
                        "gazebo",
                        &reference,
                        format!("<mu1>{mu}</mu1>: expected a friction coefficient ≥ 0"),
                    ));
                }
                out.mu.insert(reference.clone(), mu);
            }
            for c in g.children().filter(|c| c.is_element()) {
                let tag = c.tag_name().name();
                if !matches!(tag, "springStiffness" | "springReference" | "mu1" | "mu2") {
                    out.ignored.push(format!("gazebo {reference:?}: <{tag}>"));
                }
            }
        }
        Ok(out)
    }
}
