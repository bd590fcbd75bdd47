//! The generator of the FMI layer: one model's `variables.json` (the one source of truth for its
//! variables) expanded, in the model's build.rs, into `OUT_DIR`:
//! - `modelDescription.xml`, with a guid derived from its own content (stable across builds), the
//!   ModelStructure's dependencies as variables.json declares them and the Integer code tables in
//!   a vendor annotation (`<VendorAnnotations><Tool name="..."><codes>`, the Tool named by
//!   `vendorTool`);
//! - `variables.rs`: the typed seam, `include!`-ed by the model: one enum per type and causality
//!   (`RealParameter`, `RealInput`, `RealOutput`, `IntegerParameter`, ...) whose variants carry the
//!   indices of indexed variables, the value-reference table `VARIABLES`, the accessors by type
//!   (`real(vr)`, `integer(vr)`, ...) and one code table per coded Integer (`ContactCode`, ...);
//! - `documentation.html`: the variable table shipped in the FMU;
//! - `variables.md`: the compact table (repeated groups written once as patterns);
//! - `starts.rs`: the parameters' start values as constants, for the model's `Default` impls.
//!
//! Value references are 1-based positions in the expanded list, unique across all types.
//!
//! The format of variables.json: model attributes (`modelName`, `modelIdentifier`, `description`,
//! `author`, `version`, optional `generationTool`, `vendorTool` (needed once a variable has codes)
//! and `documentationNote`, `defaultExperiment`, `logCategories`, `units`, `enumerations`) and
//! `variables`, a list of variables or groups `{ "for": "i", "range": [1, 16], "variables": [...] }`
//! repeated over an index (`{i}` 1-based, `{i0}` 0-based; in a start, `{25*i}` is 25 times the
//! index, for a default that grows with it). A variable has `name`, `type`,
//! `causality`, `binding` (the enum variant, with its indices: `ProbeX({i0})`), `description` and
//! optionally `unit`, `displayUnit`, `declaredType`, `start`, `min`, `max`, `dependencies`
//! (outputs: the names of the inputs it depends on directly, `*` standing for any index; default
//! none), `initialDependencies` (the inputs its initial value depends on; default `dependencies`;
//! parameters are never listed, as FMI 2.0 says) and `codes` (an Integer's code table:
//! `[{ "code": 1, "name": "two-way Hertz" }, ...]`, variant names derived from the names unless
//! given as `variant`) with, optionally, `modelType` (the model's enum with the same variants:
//! `From` both ways and its `Default`, the start, are generated).
//!
//! The modules: [`format`] (what serde reads), [`expand`] (groups into variables), [`xml`],
//! [`rust`], [`docs`] and [`starts`] (one per generated file kind); this file reads, checks and writes.

mod docs;
mod expand;
mod format;
mod ranges;
mod rust;
mod starts;
mod xml;

use expand::{expand, Expansion};
pub use format::{Code, Description, DisplayUnit, Enumeration, Named, Unit, Variable};
use std::collections::BTreeMap;
use std::path::Path;
use xml::guid_of;

/// A model's variables, expanded and checked, and what it generates from them.
pub struct Model {
    pub source: String,
    pub description: Description,
    /// Every variable, in value-reference order (vr = position + 1).
    pub variables: Vec<Variable>,
    /// Groups written once as patterns.
    patterns: Vec<Variable>,
    pub guid: String,
}

impl Model {
    /// Reads and expands `source` (a path relative to the package) and checks it.
    pub fn read(source: &str) -> Model {
        let text = std::fs::read_to_string(source).unwrap_or_else(|e| panic!("cannot read {source}: {e}"));
        let description: Description = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{source}: {e}"));
        let mut variables = Vec::new();
        expand(&description.variables, Expansion::Each, &mut variables);
        let mut patterns = Vec::new();
        expand(&description.variables, Expansion::Pattern, &mut patterns);
        let mut model = Model {
            source: source.into(),
            description,
            variables,
            patterns,
            guid: String::new(),
        };
        model.check();
        model.guid = guid_of(&model.model_description_with("{}"));
        model
    }

    /// What the FMI rules and the generated Rust need: unique names and variants, dependencies
    /// on inputs that exist, codes within the variable's range.
    fn check(&self) {
        let source = &self.source;
        let mut names = std::collections::BTreeSet::new();
        let mut variants: BTreeMap<(String, String), usize> = BTreeMap::new();
        for v in &self.variables {
            assert!(names.insert(&v.name), "{source}: {} declared twice", v.name);
            let (variant, arity) = v.variant();
            let known = variants.entry((v.seam_enum(), variant.to_string())).or_insert(arity);
            assert_eq!(
                *known, arity,
                "{source}: {}: {variant} with another number of indices",
                v.name
            );
            for d in v.dependencies.iter().chain(v.initial_dependencies.iter().flatten()) {
                let inputs = self.indices_of(d);
                assert!(
                    !inputs.is_empty() && inputs.iter().all(|&i| self.variables[i - 1].causality == "input"),
                    "{source}: {} depends on {d}, which names no input",
                    v.name
                );
            }
            if let Some(codes) = &v.codes {
                assert!(
                    self.description.vendor_tool.as_deref().is_some_and(|t| !t.is_empty()),
                    "{source}: {} has codes, so the model needs a vendorTool to annotate them with",
                    v.name
                );
                assert_eq!(v.r#type, "Integer", "{source}: {} has codes but is no Integer", v.name);
                for c in codes {
                    let bound = |b: &Option<String>| b.as_deref().and_then(|s| s.parse::<i32>().ok());
                    let fits =
                        bound(&v.min).is_none_or(|min| c.code >= min) && bound(&v.max).is_none_or(|max| c.code <= max);
                    assert!(fits, "{source}: {} code {} outside min..max", v.name, c.code);
                }
            }
        }
    }

    /// The Tool name of the vendor annotation with the code tables (checked by `check`).
    pub(crate) fn vendor_tool(&self) -> &str {
        self.description.vendor_tool.as_deref().unwrap_or_default()
    }

    /// The variable `name`, which the model's build.rs needs (a bound, a code table).
    pub fn variable(&self, name: &str) -> &Variable {
        self.variables
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("{}: no variable {name}", self.source))
    }

    /// The `max` (or `min`) attribute of `name`, which the model enforces too.
    pub fn bound(&self, name: &str, which: Bound) -> &str {
        let v = self.variable(name);
        let value = match which {
            Bound::Min => &v.min,
            Bound::Max => &v.max,
        };
        value
            .as_deref()
            .unwrap_or_else(|| panic!("{}: {name} needs a {which:?}", self.source))
    }

    /// The indices of the variables a dependency names: one name, or a pattern in which `*`
    /// stands for any index (`vehicle[*].bogie[*].actuator.F`: every actuator input).
    fn indices_of(&self, pattern: &str) -> Vec<usize> {
        (self.variables.iter().enumerate())
            .filter(|(_, v)| matches_pattern(pattern, &v.name))
            .map(|(i, _)| i + 1)
            .collect()
    }

    /// Writes the six files into `OUT_DIR` and tells cargo when to run the build script again.
    pub fn write(&self) {
        println!("cargo:rerun-if-changed={}", self.source);
        let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
        let out = Path::new(&out);
        let write = |name: &str, content: String| std::fs::write(out.join(name), content).expect("write to OUT_DIR");
        write("modelDescription.xml", self.model_description_with(&self.guid));
        write("variables.rs", self.rust_table());
        write("documentation.html", self.documentation());
        write("variables.md", self.markdown());
        write("starts.rs", self.starts());
        write("ranges.rs", self.ranges());
    }
}

/// Which bound of a variable.
#[derive(Clone, Copy, Debug)]
pub enum Bound {
    Min,
    Max,
}

/// Whether `name` is `pattern` with each `*` standing for one index (one or more decimal digits).
fn matches_pattern(pattern: &str, name: &str) -> bool {
    let mut parts = pattern.split('*');
    let Some(rest) = name.strip_prefix(parts.next().unwrap_or_default()) else {
        return false;
    };
    parts.try_fold(rest, |rest, literal| {
        let digits = rest.len() - rest.trim_start_matches(|c: char| c.is_ascii_digit()).len();
        (digits > 0).then(|| rest[digits..].strip_prefix(literal)).flatten()
    }) == Some("")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_star_in_a_dependency_stands_for_one_index() {
        let pattern = "vehicle[*].bogie[*].actuator.F";
        assert!(matches_pattern(pattern, "vehicle[1].bogie[2].actuator.F"));
        assert!(matches_pattern(pattern, "vehicle[16].bogie[1].actuator.F"));
        assert!(!matches_pattern(pattern, "vehicle[].bogie[1].actuator.F"));
        assert!(!matches_pattern(pattern, "vehicle[1].bogie[x].actuator.F"));
        assert!(!matches_pattern(pattern, "vehicle[1].bogie[1].actuator.F2"));
        assert!(matches_pattern("train.acceleration", "train.acceleration"));
        assert!(!matches_pattern("train.acceleration", "train.acceleration2"));
    }
}
