//! The format of variables.json: the model's attributes and its variables (or groups of them
//! repeated over an index), as serde reads them.

use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Description {
    pub model_name: String,
    pub model_identifier: String,
    pub description: String,
    pub author: String,
    pub version: String,
    /// The modelDescription's generationTool attribute; default "fmi2-gen".
    pub generation_tool: Option<String>,
    /// The `Tool` of the vendor annotation that holds the code tables (`<VendorAnnotations><Tool
    /// name="...">`): the model's own name for its annotations, needed when a variable has codes.
    pub vendor_tool: Option<String>,
    /// An HTML paragraph for the documentation after the guid; `{max:NAME}` is NAME's max.
    pub documentation_note: Option<String>,
    pub default_experiment: BTreeMap<String, String>,
    pub log_categories: Vec<Named>,
    pub units: Vec<Unit>,
    #[serde(default)]
    pub enumerations: Vec<Enumeration>,
    pub(crate) variables: Vec<Entry>,
}

#[derive(Deserialize)]
pub struct Named {
    pub name: String,
    pub description: String,
}

#[derive(Deserialize)]
pub struct Unit {
    pub name: String,
    pub base: BTreeMap<String, i32>,
    #[serde(default)]
    pub display: Vec<DisplayUnit>,
}

#[derive(Deserialize)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: String,
}

#[derive(Deserialize)]
pub struct Enumeration {
    pub name: String,
    pub items: Vec<Named>,
}

/// One code of a coded Integer variable.
#[derive(Deserialize, Clone)]
pub struct Code {
    pub code: i32,
    pub name: String,
    /// The Rust variant; default the name in CamelCase ("two-way Hertz" -> TwoWayHertz).
    pub variant: Option<String>,
}

impl Code {
    pub(crate) fn variant(&self) -> String {
        self.variant.clone().unwrap_or_else(|| camel(&self.name))
    }
}

/// Either one variable or a group repeated over an index (`{i}` 1-based, `{i0}` 0-based).
#[derive(Deserialize)]
#[serde(untagged)]
pub(crate) enum Entry {
    Group {
        r#for: String,
        range: [u32; 2],
        variables: Vec<Entry>,
    },
    Variable(Box<Variable>),
}

#[derive(Deserialize, Clone)]
#[serde(rename_all = "camelCase")]
pub struct Variable {
    pub name: String,
    pub r#type: String,
    pub causality: String,
    pub binding: String,
    pub description: String,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub declared_type: Option<String>,
    pub start: Option<String>,
    pub min: Option<String>,
    pub max: Option<String>,
    /// For a Real whose min is 0, the smallest positive value accepted (0 is, and so is
    /// anything from this up: a damping that may be 0, undamped, but not denormal-small).
    pub smallest_positive: Option<String>,
    #[serde(default)]
    pub dependencies: Vec<String>,
    pub initial_dependencies: Option<Vec<String>>,
    pub codes: Option<Vec<Code>>,
    /// A coded Integer's enum in the model (`crate::model::ContactModel`), whose variants are the
    /// codes' variants: the seam then converts between the two, and the start is its `Default`.
    pub model_type: Option<String>,
    /// The index ranges a pattern stands for, outermost first (`i = 1..16`); empty when expanded.
    #[serde(skip)]
    pub indices: Vec<String>,
}

impl Variable {
    /// Replaces `{index}` by `one` and `{index0}` by `zero`.
    pub(crate) fn substitute(&self, index: &str, one: &str, zero: &str) -> Variable {
        let one_based = format!("{{{index}}}");
        let zero_based = format!("{{{index}0}}");
        let sub = |s: &str| s.replace(&zero_based, zero).replace(&one_based, one);
        Variable {
            name: sub(&self.name),
            start: self.start.as_deref().map(|s| multiples(s, index, one)),
            binding: sub(&self.binding),
            description: sub(&self.description),
            dependencies: self.dependencies.iter().map(|d| sub(d)).collect(),
            initial_dependencies: self
                .initial_dependencies
                .as_ref()
                .map(|ds| ds.iter().map(|d| sub(d)).collect()),
            ..self.clone()
        }
    }

    /// FMI 2.0: parameters are fixed; non-Real variables must be discrete, Real ones continuous.
    pub(crate) fn variability(&self) -> &'static str {
        match (self.causality.as_str(), self.r#type.as_str()) {
            ("parameter", _) => "fixed",
            (_, "Real") => "continuous",
            _ => "discrete",
        }
    }

    /// The FMI API the variable goes through (Enumerations use the Integer API).
    pub(crate) fn api_type(&self) -> &'static str {
        match self.r#type.as_str() {
            "Real" => "Real",
            "Integer" | "Enumeration" => "Integer",
            "Boolean" => "Boolean",
            "String" => "String",
            other => panic!("{}: unsupported type {other}", self.name),
        }
    }

    pub(crate) fn causality_name(&self) -> &'static str {
        match self.causality.as_str() {
            "parameter" => "Parameter",
            "input" => "Input",
            "output" => "Output",
            other => panic!("{}: unsupported causality {other}", self.name),
        }
    }

    /// The seam enum of the variable: its type and causality (`RealParameter`).
    pub(crate) fn seam_enum(&self) -> String {
        format!("{}{}", self.api_type(), self.causality_name())
    }

    /// The variant's name and its number of indices: `ProbeX(0)` -> ("ProbeX", 1).
    pub(crate) fn variant(&self) -> (&str, usize) {
        match self.binding.split_once('(') {
            None => (self.binding.as_str(), 0),
            Some((name, args)) => (name, args.split(',').count()),
        }
    }

    pub(crate) fn code_type(&self) -> String {
        format!("{}Code", camel(&self.name))
    }

    /// The code whose value is the variable's start, if it has codes and a start.
    pub(crate) fn start_code(&self) -> Option<&Code> {
        let (codes, start) = (self.codes.as_ref()?, self.start.as_deref()?);
        let code = (codes.iter()).find(|c| c.code.to_string() == start);
        Some(code.unwrap_or_else(|| panic!("{}: start {start} is none of its codes", self.name)))
    }
}

/// A start that grows with the index: `{N*index}` -> N times the value (`{25*i}` -> "75" for
/// i = 3), or "N index" in a pattern (`one` the index letter: "25 i").
fn multiples(s: &str, index: &str, one: &str) -> String {
    let close = format!("*{index}}}");
    let (mut out, mut rest) = (String::new(), s);
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let tail = &rest[open + 1..];
        let factor = tail
            .find(&close)
            .and_then(|end| Some((tail[..end].parse::<u64>().ok()?, end)));
        match factor {
            Some((n, end)) => {
                out.push_str(
                    &one.parse::<u64>()
                        .map_or_else(|_| format!("{n} {one}"), |v| (n * v).to_string()),
                );
                rest = &tail[end + close.len()..];
            }
            None => {
                out.push('{');
                rest = tail;
            }
        }
    }
    out + rest
}

/// "two-way Hertz" -> "TwoWayHertz", "track.ends" -> "TrackEnds".
pub(crate) fn camel(s: &str) -> String {
    s.split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(|w| {
            let mut chars = w.chars();
            let first = chars.next().map(|c| c.to_ascii_uppercase());
            first
                .into_iter()
                .chain(chars.map(|c| c.to_ascii_lowercase()))
                .collect::<String>()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_camel_case_variants() {
        assert_eq!(camel("two-way Hertz"), "TwoWayHertz");
        assert_eq!(camel("track.ends"), "TrackEnds");
        assert_eq!(camel("FRA class 1"), "FraClass1");
    }

    #[test]
    fn a_start_may_be_a_multiple_of_the_index() {
        assert_eq!(multiples("{25*i}", "i", "3"), "75");
        assert_eq!(multiples("{25*i}", "i", "i"), "25 i");
        assert_eq!(
            multiples("{25*k}", "i", "3"),
            "{25*k}",
            "another index's multiple waits for it"
        );
        assert_eq!(multiples("{x*i} {2*i}", "i", "4"), "{x*i} 8");
        assert_eq!(multiples("0.5", "i", "4"), "0.5");
    }
}
