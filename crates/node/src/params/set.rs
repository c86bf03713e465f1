//! A parameter's value set into the configuration: YAML read as rcl reads it, coerced to the
//! field's kind, and checked at once so that an error names the parameter.

use yaml_rust2::Yaml;

use super::ParamError;
use crate::config::NodeConfig;

/// Parameters a launch file may set on any node, which mean nothing here: told, not refused.
const FOREIGN_PARAMS: [&str; 2] = ["start_type_description_service", "qos_overrides."];

/// A `-p` value, read as YAML as rcl reads it.
pub(super) fn yaml_value(text: &str) -> Result<toml::Value, String> {
    let docs = lqri_files::yaml::load_plain(text).map_err(|e| format!("not a YAML value: {e}"))?;
    if docs.len() > 1 {
        return Err(format!("{} YAML documents: a value is one", docs.len()));
    }
    match docs.first() {
        Some(Yaml::Hash(_)) => Err("a single value or a list, not a map".into()),
        Some(v) => to_toml(v),
        None => Ok(toml::Value::String(String::new())),
    }
}

pub(super) fn to_toml(v: &Yaml) -> Result<toml::Value, String> {
    Ok(match v {
        Yaml::Integer(i) => toml::Value::Integer(*i),
        Yaml::Real(_) => toml::Value::Float(v.as_f64().ok_or_else(|| format!("{v:?} is not a number"))?),
        Yaml::Boolean(b) => toml::Value::Boolean(*b),
        Yaml::String(s) => toml::Value::String(s.clone()),
        Yaml::Array(items) => toml::Value::Array(items.iter().map(to_toml).collect::<Result<_, _>>()?),
        Yaml::Hash(_) => return Err("a map where a value was expected".into()),
        Yaml::Null => return Err("no value".into()),
        Yaml::Alias(_) | Yaml::BadValue => return Err("not a value".into()),
    })
}

/// Sets the parameter `name` in `values` (the configuration as a TOML tree) and checks that
/// the configuration still reads, so that an error names this parameter.
pub(crate) fn set(
    values: &mut toml::Value,
    name: &str,
    value: toml::Value,
    notes: &mut Vec<String>,
) -> Result<(), ParamError> {
    let bad = |message: String| ParamError::Param { name: name.to_owned(), message };
    if FOREIGN_PARAMS.iter().any(|p| name == *p || (p.ends_with('.') && name.starts_with(p))) {
        notes.push(format!("parameter {name}: taken, without effect here"));
        return Ok(());
    }
    let path = if name == "use_sim_time" { "ros.use_sim_time" } else { name };
    let parts: Vec<&str> = path.split('.').collect();
    let Some((leaf, tables)) = parts.split_last() else {
        return Err(bad("an empty name".into()));
    };
    if !matches!(parts.first(), Some(&"ros" | &"controller")) {
        return Err(bad(
            "not a parameter of this node: the names are the configuration's fields under ros. and \
             controller. (`lqri node --print-config` lists them), and use_sim_time"
                .into(),
        ));
    }
    let mut table = values.as_table_mut().ok_or_else(|| bad("the configuration is not a table".into()))?;
    for part in tables {
        let entry =
            table.entry((*part).to_owned()).or_insert_with(|| toml::Value::Table(toml::map::Map::new()));
        table = entry
            .as_table_mut()
            .ok_or_else(|| bad(format!("{part} is a value, not a group of parameters")))?;
    }
    let value = coerce(name, value, table.get(*leaf)).map_err(bad)?;
    // A value of another kind than the field's, told in the field's terms (serde would say
    // "invalid type: unit variant").
    if let Some(toml::Value::Table(group)) = table.get(*leaf)
        && !matches!(value, toml::Value::Table(_))
    {
        let fields: Vec<String> = group.keys().take(4).map(|k| format!("{path}.{k}")).collect();
        return Err(bad(format!(
            "is a group of parameters: give one of its fields ({}, …)",
            fields.join(", ")
        )));
    }
    if let Some(current) = table.get(*leaf)
        && current.type_str() != value.type_str()
    {
        let example = match current {
            toml::Value::String(s) => format!(" (now \"{s}\")"),
            other => format!(" (now {other})"),
        };
        return Err(bad(format!("expects {}{example}, not {}", kind(current), kind(&value))));
    }
    let before = table.insert((*leaf).to_owned(), value);
    if let Err(e) = values.clone().try_into::<NodeConfig>() {
        let message = e.message().to_owned();
        // Leave the tree as it was, for the next parameter's check.
        let table = lookup(values, tables);
        if let Some(t) = table {
            match before {
                Some(v) => t.insert((*leaf).to_owned(), v),
                None => t.remove(*leaf),
            };
        }
        return Err(bad(message));
    }
    Ok(())
}

/// `value` in the kind of the field's `current` value: YAML's 1 for 1.0, its yes/no words
/// for a boolean, and the flat form `ros2 param dump` writes (a matrix as one list, tables as
/// inline TOML).
fn coerce(name: &str, value: toml::Value, current: Option<&toml::Value>) -> Result<toml::Value, String> {
    let value = match (current, value) {
        // YAML writes 1 for 1.0; rcl would refuse it for a double, which helps nobody.
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (Some(toml::Value::Boolean(_)), toml::Value::String(s)) => match s.as_str() {
            "True" | "TRUE" | "yes" | "Yes" | "on" => toml::Value::Boolean(true),
            "False" | "FALSE" | "no" | "No" | "off" => toml::Value::Boolean(false),
            _ => toml::Value::String(s),
        },
        (_, v) => v,
    };
    match current {
        Some(current) => crate::parameters::values::unflatten(name, value, current),
        None => Ok(value),
    }
}

/// A TOML value's kind in words.
fn kind(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "text",
        toml::Value::Integer(_) => "a whole number",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "true or false",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "a list",
        toml::Value::Table(_) => "a group of parameters",
    }
}

fn lookup<'a>(
    values: &'a mut toml::Value,
    tables: &[&str],
) -> Option<&'a mut toml::map::Map<String, toml::Value>> {
    let mut table = values.as_table_mut()?;
    for part in tables {
        table = table.get_mut(*part)?.as_table_mut()?;
    }
    Some(table)
}
