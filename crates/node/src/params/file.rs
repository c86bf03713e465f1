//! ROS 2 parameter files: the sections for this node, as rcl selects them, flattened to
//! dotted names.

use yaml_rust2::Yaml;

use super::set::to_toml;

/// Whether a parameter file's node key (`/**`, `lqri`, `/ns/lqri`, `/**/lqri`, `/*/lqri`)
/// selects the node `fqn`, as rcl matches them: a key without a leading `/` is taken from
/// the root, `*` is one name segment, `**` any number of them.
pub fn key_matches(key: &str, fqn: &str) -> bool {
    let key = key.trim_start_matches('/');
    let pattern: Vec<&str> = key.split('/').filter(|s| !s.is_empty()).collect();
    let name: Vec<&str> = fqn.split('/').filter(|s| !s.is_empty()).collect();
    segments_match(&pattern, &name)
}

fn segments_match(pattern: &[&str], name: &[&str]) -> bool {
    match (pattern.split_first(), name.split_first()) {
        (None, None) => true,
        (Some((&"**", rest)), _) => {
            segments_match(rest, name) || name.split_first().is_some_and(|(_, n)| segments_match(pattern, n))
        }
        (Some((p, rest)), Some((n, name_rest))) => (*p == "*" || p == n) && segments_match(rest, name_rest),
        _ => false,
    }
}

/// Parameters as (dotted name, value), in the order given.
type Params = Vec<(String, toml::Value)>;

/// The parameters a ROS 2 parameter file gives the node `fqn`, as (dotted name, value), or
/// `None` when no section of it is for this node; and the names a section gives twice, told.
pub(super) fn file_params(text: &str, fqn: &str) -> Result<(Option<Params>, Vec<String>), String> {
    let docs = lqri_files::yaml::load_plain(text).map_err(|e| format!("not YAML: {e}"))?;
    if docs.len() > 1 {
        return Err(format!("{} YAML documents: a parameter file is one", docs.len()));
    }
    let Some(Yaml::Hash(top)) = docs.first() else {
        return Err("not a ROS 2 parameter file: a map of node names, each over `ros__parameters:`".into());
    };
    let mut found: Option<Vec<(String, toml::Value)>> = None;
    let mut sections = Vec::new();
    collect_sections(top, "", &mut sections)?;
    if sections.is_empty() {
        return Err("no `ros__parameters:` under any node name".into());
    }
    let mut twice = Vec::new();
    for (key, params) in sections {
        if key_matches(&key, fqn) {
            let mut section = Vec::new();
            flatten(params, "", &mut section).map_err(|e| format!("{key}: {e}"))?;
            // A dotted key and a nested map that name one parameter: the later wins, as in
            // rcl (checked with rclpy), but it is seldom meant.
            for (i, (name, _)) in section.iter().enumerate() {
                if section.iter().take(i).any(|(n, _)| n == name) && !twice.iter().any(|t: &String| t == name)
                {
                    twice.push(name.clone());
                }
            }
            found.get_or_insert_with(Vec::new).extend(section);
        }
    }
    Ok((found, twice))
}

/// Each `ros__parameters` map with the node key above it (nested keys joined by `/`).
fn collect_sections<'a>(
    map: &'a yaml_rust2::yaml::Hash,
    prefix: &str,
    out: &mut Vec<(String, &'a Yaml)>,
) -> Result<(), String> {
    for (k, v) in map {
        let key = key_text(k)?;
        let path =
            if prefix.is_empty() { key.clone() } else { format!("{prefix}/{}", key.trim_start_matches('/')) };
        let Yaml::Hash(inner) = v else {
            return Err(format!("{path}: a node name over `ros__parameters:` was expected, not a value"));
        };
        match inner.get(&Yaml::String("ros__parameters".into())) {
            Some(params) => out.push((path, params)),
            None => collect_sections(inner, &path, out)?,
        }
    }
    Ok(())
}

fn key_text(k: &Yaml) -> Result<String, String> {
    match k {
        Yaml::String(s) => Ok(s.clone()),
        Yaml::Integer(i) => Ok(i.to_string()),
        other => Err(format!("a key that is not a name: {other:?}")),
    }
}

/// Nested maps as dotted names, as rcl flattens them.
fn flatten(node: &Yaml, prefix: &str, out: &mut Vec<(String, toml::Value)>) -> Result<(), String> {
    let Yaml::Hash(map) = node else {
        return Err("`ros__parameters:` must be a map of parameters".into());
    };
    for (k, v) in map {
        let key = key_text(k)?;
        let name = if prefix.is_empty() { key } else { format!("{prefix}.{key}") };
        match v {
            Yaml::Hash(_) => flatten(v, &name, out)?,
            value => out.push((name.clone(), to_toml(value).map_err(|e| format!("{name}: {e}"))?)),
        }
    }
    Ok(())
}
