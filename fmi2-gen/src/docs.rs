//! The documentation: `documentation.html` (shipped in the FMU) and `variables.md` (the compact
//! table, repeated groups written once as patterns).

use crate::xml::xml_escape;
use crate::Model;
use std::fmt::Write as _;

impl Model {
    pub(crate) fn documentation(&self) -> String {
        let d = &self.description;
        let mut note = d.documentation_note.clone().unwrap_or_default();
        for v in &self.variables {
            if let Some(max) = &v.max {
                note = note.replace(&format!("{{max:{}}}", v.name), max);
            }
        }
        let mut h = format!(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>{0}</title></head><body>\n<h1>{0} (FMI 2.0 Co-Simulation)</h1>\n<p>{1}</p>\n<p>guid {2}. Value references are unique across all types. {note}</p>\n",
            d.model_name,
            xml_escape(&d.description),
            self.guid
        );
        h.push_str("<table border=\"1\">\n<tr><th>vr</th><th>name</th><th>type</th><th>causality</th><th>unit</th><th>start</th><th>description</th></tr>\n");
        for (i, v) in self.variables.iter().enumerate() {
            let cell = |o: &Option<String>| o.as_deref().map(xml_escape).unwrap_or_default();
            writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                i + 1,
                xml_escape(&v.name),
                v.declared_type.as_deref().unwrap_or(&v.r#type),
                v.causality,
                cell(&v.unit),
                cell(&v.start),
                xml_escape(&v.description)
            )
            .unwrap();
        }
        h.push_str("</table>\n");
        for e in &d.enumerations {
            writeln!(h, "<h2>{}</h2>\n<ol>", e.name).unwrap();
            for item in &e.items {
                writeln!(
                    h,
                    "<li><code>{}</code>: {}</li>",
                    item.name,
                    xml_escape(&item.description)
                )
                .unwrap();
            }
            h.push_str("</ol>\n");
        }
        for v in &self.variables {
            if let Some(codes) = &v.codes {
                writeln!(h, "<h2>Codes of <code>{}</code></h2>\n<ul>", xml_escape(&v.name)).unwrap();
                for c in codes {
                    writeln!(h, "<li>{}: {}</li>", c.code, xml_escape(&c.name)).unwrap();
                }
                h.push_str("</ul>\n");
            }
        }
        h.push_str("</body></html>\n");
        h
    }

    /// Parameters one row each, inputs and outputs as patterns.
    pub(crate) fn markdown(&self) -> String {
        let d = &self.description;
        let vars = &self.patterns;
        let mut m = String::from("Parameters (settable before `fmi2ExitInitializationMode`):\n\n");
        m.push_str("| name | type | unit | start | description |\n| --- | --- | --- | --- | --- |\n");
        for v in vars.iter().filter(|v| v.causality == "parameter") {
            let r#type = match &v.declared_type {
                Some(name) => {
                    let e = d
                        .enumerations
                        .iter()
                        .find(|e| &e.name == name)
                        .unwrap_or_else(|| panic!("{}: no enumeration {name}", v.name));
                    let items: Vec<String> = e
                        .items
                        .iter()
                        .enumerate()
                        .map(|(i, item)| format!("{} `{}`", i + 1, item.name))
                        .collect();
                    format!("{name}: {}", items.join(", "))
                }
                None => v.r#type.clone(),
            };
            let (unit, start) = (v.unit.as_deref().unwrap_or(""), v.start.as_deref().unwrap_or(""));
            writeln!(
                m,
                "| `{}` | {} | {} | {} | {} |",
                v.name,
                md(&r#type),
                md(unit),
                md(start),
                md(&v.description)
            )
            .unwrap();
        }
        writeln!(
            m,
            "\nInputs (settable before, during and after initialization; held over a communication step):\n"
        )
        .unwrap();
        m.push_str("| name | for | unit | start | description |\n| --- | --- | --- | --- | --- |\n");
        for v in vars.iter().filter(|v| v.causality == "input") {
            let (unit, start) = (v.unit.as_deref().unwrap_or(""), v.start.as_deref().unwrap_or(""));
            writeln!(
                m,
                "| `{}` | {} | {} | {} | {} |",
                v.name,
                v.indices.join(", "),
                md(unit),
                md(start),
                md(&v.description)
            )
            .unwrap();
        }
        writeln!(
            m,
            "\nOutputs (those of vehicles beyond `vehicles` and of probes beyond `probes` stay 0, contact false):\n"
        )
        .unwrap();
        m.push_str("| name | for | type | unit | description |\n| --- | --- | --- | --- | --- |\n");
        for v in vars.iter().filter(|v| v.causality == "output") {
            let unit = v.unit.as_deref().unwrap_or("");
            writeln!(
                m,
                "| `{}` | {} | {} | {} | {} |",
                v.name,
                v.indices.join(", "),
                v.r#type,
                md(unit),
                md(&v.description)
            )
            .unwrap();
        }
        m
    }
}

/// A Markdown table cell: inline text, so '|' must not end the cell.
fn md(s: &str) -> String {
    s.replace('|', "\\|")
}
