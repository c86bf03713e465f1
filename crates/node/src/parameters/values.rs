//! The configuration as ROS 2 parameter values, and back. A ROS 2 parameter is a scalar or a
//! flat array of one type (rcl_interfaces/msg/ParameterValue), so the configuration's nested
//! fields are written flat:
//!
//! - a matrix (`controller.lqr.q`, 3 × 3) and the waypoints (pairs) as a `double[]`, row after
//!   row: `[5, 0, 0, 0, 5, 0, 0, 0, 0.5]`, `[x0, y0, x1, y1]`;
//! - a list of tables (`controller.imu.signals`) as a `string[]` of inline TOML tables:
//!   `['{ axis = "z", weight = 1.0 }']`.
//!
//! A parameter file or `-p` may give either form; `ros2 param dump`'s output loads back.

use ros2_client::ParameterValue;

/// Rows of a flat list whose field has none yet (an empty waypoint list): pairs.
const DEFAULT_ROW: usize = 2;

/// The parameter `use_sim_time` is ROS 2's name for the field `ros.use_sim_time`.
pub const USE_SIM_TIME: &str = "use_sim_time";

/// The field a parameter name stands for.
pub fn field_of(name: &str) -> &str {
    if name == USE_SIM_TIME { "ros.use_sim_time" } else { name }
}

/// The parameter name of a field.
fn name_of(field: String) -> String {
    if field == "ros.use_sim_time" { USE_SIM_TIME.to_owned() } else { field }
}

/// Every field of the configuration tree as (parameter name, value), sorted by name.
pub fn flatten(tree: &toml::Value) -> Vec<(String, ParameterValue)> {
    let mut out = Vec::new();
    walk(tree, "", &mut out);
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn walk(value: &toml::Value, prefix: &str, out: &mut Vec<(String, ParameterValue)>) {
    match value {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                walk(v, &name, out);
            }
        }
        leaf => out.push((name_of(prefix.to_owned()), parameter_value(leaf))),
    }
}

/// One field's value as a parameter value.
fn parameter_value(value: &toml::Value) -> ParameterValue {
    match value {
        toml::Value::Float(f) => ParameterValue::Double(*f),
        toml::Value::Integer(i) => ParameterValue::Integer(*i),
        toml::Value::Boolean(b) => ParameterValue::Boolean(*b),
        toml::Value::String(s) => ParameterValue::String(s.clone()),
        toml::Value::Datetime(d) => ParameterValue::String(d.to_string()),
        toml::Value::Array(items) if items.iter().any(toml::Value::is_table) => ParameterValue::StringArray(
            items.iter().map(|t| inline_table(t).unwrap_or_else(|| t.to_string())).collect(),
        ),
        toml::Value::Array(items) => {
            let mut flat = Vec::new();
            flatten_numbers(items, &mut flat);
            ParameterValue::DoubleArray(flat)
        }
        toml::Value::Table(_) => ParameterValue::NotSet,
    }
}

fn flatten_numbers(items: &[toml::Value], out: &mut Vec<f64>) {
    for item in items {
        match item {
            toml::Value::Array(inner) => flatten_numbers(inner, out),
            toml::Value::Float(f) => out.push(*f),
            toml::Value::Integer(i) => out.push(*i as f64),
            _ => {}
        }
    }
}

/// A table as one line of inline TOML.
fn inline_table(value: &toml::Value) -> Option<String> {
    let toml::Value::Table(t) = value else { return None };
    let fields: Vec<String> = t.iter().map(|(k, v)| format!("{k} = {v}")).collect();
    Some(format!("{{ {} }}", fields.join(", ")))
}

/// A value as `ros2 param get` shows it.
pub fn shown(v: &ParameterValue) -> String {
    match v {
        ParameterValue::Double(d) => d.to_string(),
        ParameterValue::Integer(i) => i.to_string(),
        ParameterValue::Boolean(b) => b.to_string(),
        ParameterValue::String(s) => s.clone(),
        ParameterValue::DoubleArray(a) => format!("{a:?}"),
        ParameterValue::StringArray(a) => format!("{a:?}"),
        other => format!("{other:?}"),
    }
}

/// The type's name as `ros2 param` prints it.
pub fn type_name(value: &ParameterValue) -> &'static str {
    match value {
        ParameterValue::NotSet => "not set",
        ParameterValue::Boolean(_) => "boolean",
        ParameterValue::Integer(_) => "integer",
        ParameterValue::Double(_) => "double",
        ParameterValue::String(_) => "string",
        ParameterValue::ByteArray(_) => "byte array",
        ParameterValue::BooleanArray(_) => "boolean array",
        ParameterValue::IntegerArray(_) => "integer array",
        ParameterValue::DoubleArray(_) => "double array",
        ParameterValue::StringArray(_) => "string array",
    }
}

/// A parameter value for the field whose value is now `current`, as the configuration holds
/// it. A whole number is taken for a double (`ros2 param set … 1` means 1.0); any other type
/// than the field's is refused with both types named.
pub fn to_field(name: &str, value: &ParameterValue, current: &toml::Value) -> Result<toml::Value, String> {
    let wrong =
        || format!("{name} is of type {}, not {}", type_name(&parameter_value(current)), type_name(value));
    Ok(match (current, value) {
        (toml::Value::Float(_), ParameterValue::Double(d)) => toml::Value::Float(*d),
        (toml::Value::Float(_), ParameterValue::Integer(i)) => toml::Value::Float(*i as f64),
        (toml::Value::Integer(_), ParameterValue::Integer(i)) => toml::Value::Integer(*i),
        (toml::Value::Boolean(_), ParameterValue::Boolean(b)) => toml::Value::Boolean(*b),
        (toml::Value::String(_), ParameterValue::String(s)) => toml::Value::String(s.clone()),
        (toml::Value::Array(items), ParameterValue::StringArray(texts))
            if items.iter().all(toml::Value::is_table) =>
        {
            toml::Value::Array(texts.iter().map(|t| parse_inline_table(name, t)).collect::<Result<_, _>>()?)
        }
        (toml::Value::Array(items), ParameterValue::DoubleArray(flat)) => regroup(name, items, flat)?,
        (toml::Value::Array(items), ParameterValue::IntegerArray(flat)) => {
            regroup(name, items, &flat.iter().map(|i| *i as f64).collect::<Vec<_>>())?
        }
        _ => return Err(wrong()),
    })
}

/// A value from a parameter file or `-p` in the flat form of [`flatten`] (a matrix or the
/// waypoints as one list of numbers, a list of tables as inline-table strings) laid out as the
/// field `current` holds it; any other value as it came.
pub fn unflatten(name: &str, value: toml::Value, current: &toml::Value) -> Result<toml::Value, String> {
    let (toml::Value::Array(given), toml::Value::Array(now)) = (&value, current) else {
        return Ok(value);
    };
    let numbers = given.iter().all(|v| v.is_float() || v.is_integer());
    let texts = !given.is_empty() && given.iter().all(toml::Value::is_str);
    let nested = now.is_empty() || now.iter().any(toml::Value::is_array);
    if numbers && nested {
        let mut flat = Vec::new();
        flatten_numbers(given, &mut flat);
        regroup(name, now, &flat)
    } else if texts && now.iter().all(toml::Value::is_table) {
        given
            .iter()
            .filter_map(toml::Value::as_str)
            .map(|t| parse_inline_table(name, t))
            .collect::<Result<Vec<_>, _>>()
            .map(toml::Value::Array)
    } else {
        Ok(value)
    }
}

/// A flat list laid out as the field's rows (a matrix's, or pairs), or kept flat.
fn regroup(name: &str, items: &[toml::Value], flat: &[f64]) -> Result<toml::Value, String> {
    let nested = items.is_empty() || items.iter().any(toml::Value::is_array);
    if !nested {
        return Ok(toml::Value::Array(flat.iter().map(|f| toml::Value::Float(*f)).collect()));
    }
    let row = match items.first() {
        Some(toml::Value::Array(first)) => first.len().max(1),
        _ => DEFAULT_ROW,
    };
    if flat.len() % row != 0 {
        return Err(format!(
            "{name} takes rows of {row} numbers, written one after another: {} is not a multiple of {row}",
            flat.len()
        ));
    }
    Ok(toml::Value::Array(
        flat.chunks(row)
            .map(|r| toml::Value::Array(r.iter().map(|f| toml::Value::Float(*f)).collect()))
            .collect(),
    ))
}

fn parse_inline_table(name: &str, text: &str) -> Result<toml::Value, String> {
    let wrapped = format!("x = {text}");
    let shown = lqri_core::error::excerpt(text, lqri_core::error::VALUE_ECHO_CHARS);
    let table: toml::Table = toml::from_str(&wrapped)
        .map_err(|e| format!("{name}: {shown:?} is not an inline table: {}", e.message()))?;
    table
        .get("x")
        .cloned()
        .filter(toml::Value::is_table)
        .ok_or_else(|| format!("{name}: {shown:?} is not an inline table"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::NodeConfig;

    #[test]
    fn nested_fields_are_written_flat_and_read_back() {
        let tree = toml::Value::try_from(NodeConfig::default()).unwrap();
        let flat = flatten(&tree);
        let get = |n: &str| flat.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone()).unwrap();
        assert_eq!(
            get("controller.lqr.q"),
            ParameterValue::DoubleArray(vec![5., 0., 0., 0., 5., 0., 0., 0., 0.5])
        );
        assert_eq!(get("controller.tracking.waypoints"), ParameterValue::DoubleArray(vec![]));
        assert_eq!(get("use_sim_time"), ParameterValue::Boolean(false));
        assert!(!flat.iter().any(|(k, _)| k == "ros.use_sim_time"));
        let ParameterValue::StringArray(signals) = get("controller.imu.signals") else { panic!() };
        assert_eq!(signals, ["{ axis = \"z\", weight = 1.0 }"]);
        // Back: each as the field holds it.
        let t = tree.as_table().unwrap();
        let ctl = t["controller"].as_table().unwrap();
        let q = to_field("q", &get("controller.lqr.q"), &ctl["lqr"]["q"]).unwrap();
        assert_eq!(q, ctl["lqr"]["q"]);
        let s = to_field("s", &ParameterValue::StringArray(signals), &ctl["imu"]["signals"]).unwrap();
        assert_eq!(s, ctl["imu"]["signals"]);
        let w =
            to_field("w", &ParameterValue::DoubleArray(vec![1., 2., 3., 4.]), &ctl["tracking"]["waypoints"]);
        assert_eq!(w.unwrap().to_string(), "[[1.0, 2.0], [3.0, 4.0]]");
        let odd =
            to_field("w", &ParameterValue::DoubleArray(vec![1., 2., 3.]), &ctl["tracking"]["waypoints"]);
        assert!(odd.unwrap_err().contains("rows of 2"));
        // The vector sum's factors: a double[] of three, read back as the field holds them.
        assert_eq!(get("controller.ratio.aw_factors"), ParameterValue::DoubleArray(vec![1., 1., 1.]));
        let k = to_field("k", &ParameterValue::DoubleArray(vec![1.4, 1.4, 1.]), &ctl["ratio"]["aw_factors"]);
        assert_eq!(k.unwrap().to_string(), "[1.4, 1.4, 1.0]");
        assert_eq!(get("controller.ratio.aw_axes"), ParameterValue::String("vertical".into()));
    }

    #[test]
    fn a_value_of_another_type_is_refused_naming_both() {
        let r0 = toml::Value::Float(0.1);
        assert_eq!(to_field("r0", &ParameterValue::Integer(1), &r0).unwrap(), toml::Value::Float(1.0));
        assert_eq!(
            to_field("r0", &ParameterValue::String("x".into()), &r0).unwrap_err(),
            "r0 is of type double, not string"
        );
        let law = toml::Value::String("scale-free".into());
        assert!(to_field("law", &ParameterValue::Double(1.0), &law).unwrap_err().contains("type string"));
    }
}
