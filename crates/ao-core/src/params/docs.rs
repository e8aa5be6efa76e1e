//! The docs' table of parameters (`docs/parameters.md`), written from the declarations; a test holds the
//! file to it.

use super::{Field, Kind, Value};
use crate::method::Method;
use crate::params::AoParams;

/// One field's default as presets spell it.
fn default_text(field: Field) -> String {
    match AoParams::default().get(field) {
        Value::Float(v) => format!("{v}"),
        Value::Int(v) => v.to_string(),
        Value::Bool(v) => v.to_string(),
        Value::Choice(name) => format!("`{name}`"),
    }
}

/// What values a field takes, as the table states it.
fn values_text(field: Field) -> String {
    match field.spec().kind {
        Kind::Float(r) => format!("{} to {}{}", r.min, r.max, unit(r.unit)),
        Kind::Int(r) if r.odd => format!("odd, {} to {}{}", r.min, r.max, unit(r.unit)),
        Kind::Int(r) => format!("{} to {}{}", r.min, r.max, unit(r.unit)),
        Kind::Bool => "true, false".to_string(),
        Kind::Choice(choices) => choices.iter().map(|c| format!("`{}`", c.name)).collect::<Vec<_>>().join(", "),
    }
}

fn unit(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// The markdown page of every field: name, default, values, the methods that read it, and its doc.
pub fn markdown() -> String {
    let mut text = String::from(
        "# AO parameters\n\nEvery field of `AoParams`, as presets, `--set`, recipes and the JSON output spell it. This page is written from \
         the fields' declarations in `crates/ao-core/src/params/mod.rs` (a test fails when it is out of date; `AO_WRITE_DOCS=1 cargo test \
         -p ao-core --test docs` rewrites it). Lengths are in scene units (m for glTF).\n\n| field | default | values | read by | what it does |\n|---|---|---|---|---|\n",
    );
    for &field in Field::ALL {
        let methods = field.methods();
        let readers = if field.spec().section == super::Section::Shading {
            "the renderer's lit frame".to_string()
        } else if methods.len() == Method::ALL.len() {
            "every method".to_string()
        } else {
            methods.iter().map(|m| m.title()).collect::<Vec<_>>().join(", ")
        };
        let doc = field.spec().doc.split_whitespace().collect::<Vec<_>>().join(" ").replace('|', "\\|");
        text.push_str(&format!("| `{}` | {} | {} | {readers} | {doc} |\n", field.name(), default_text(field), values_text(field)));
    }
    text
}
