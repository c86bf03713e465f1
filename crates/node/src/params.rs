//! ROS 2's command-line arguments and parameter files, applied to a [`NodeConfig`]:
//! `--ros-args -r __ns:=/NS -r __node:=NAME -r FROM:=TO -p NAME:=VALUE --params-file FILE`,
//! as rcl reads them (`ros2 run`, `ros2 launch` and a launch file's `parameters=[…]` pass the
//! same). A parameter's name is its configuration field's dotted path (`ros.mode`,
//! `controller.regulator.r0`), plus ROS 2's own `use_sim_time`; its value is YAML, as in rcl.
//!
//! Order, as in rcl: the parameter files in the order given, then each `-p`, later ones
//! overriding earlier; then the remappings.

use std::path::{Path, PathBuf};

use thiserror::Error;
use yaml_rust2::Yaml;

use crate::config::{NodeConfig, TOPICS, resolve_name};

/// What is wrong with the ROS arguments or a parameter.
#[derive(Debug, Error, PartialEq)]
pub enum ParamError {
    /// An argument after `--ros-args` that rcl would not take either.
    #[error("--ros-args: {0}")]
    Args(String),
    /// A parameter file that cannot be read (the reader's message names the file).
    #[error("{0}")]
    Read(String),
    /// A parameter file that is not a ROS 2 parameter file.
    #[error("{file}: {message}")]
    File {
        /// The file.
        file: String,
        /// What is wrong, with the line where the YAML reader says.
        message: String,
    },
    /// A parameter the node does not have, or a value its field cannot take.
    #[error("parameter {name}: {message}")]
    Param {
        /// The parameter's name.
        name: String,
        /// What is wrong.
        message: String,
    },
}

/// `--ros-args … [--]` as parsed, not yet applied.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    /// `-r [node:]FROM:=TO`, in order; `__ns`, `__node` and `__name` among them.
    pub remaps: Vec<(Option<String>, String, String)>,
    /// Parameters from `-p NAME:=VALUE` (value still YAML text), in order.
    pub params: Vec<(String, String)>,
    /// `--params-file FILE`, in order.
    pub params_files: Vec<PathBuf>,
    /// Arguments taken but without effect here, to be told.
    pub ignored: Vec<String>,
    /// `--log-level [NAME:=]LEVEL`, in order.
    pub log_levels: Vec<(Option<String>, String)>,
    /// `--enable-stdout-logs` / `--disable-stdout-logs`, the last one given.
    pub stdout_logs: Option<bool>,
    /// `--enable-rosout-logs` / `--disable-rosout-logs`, the last one given.
    pub rosout_logs: Option<bool>,
}

/// rcl's logging flags that mean nothing here (the node writes no log file of rcl's).
const LOG_FLAGS: [&str; 2] = ["--enable-external-lib-logs", "--disable-external-lib-logs"];

/// Parameters a launch file may set on any node, which mean nothing here: told, not refused.
const FOREIGN_PARAMS: [&str; 2] = ["start_type_description_service", "qos_overrides."];

impl RosArgs {
    /// The arguments between `--ros-args` and a lone `--` (or the end). Several `--ros-args`
    /// blocks may be given, as rcl allows; pass them joined.
    pub fn parse(args: &[String]) -> Result<Self, ParamError> {
        let mut out = Self::default();
        let mut it = args.iter();
        while let Some(arg) = it.next() {
            let mut value = |flag: &str| {
                it.next().cloned().ok_or_else(|| ParamError::Args(format!("{flag} needs a value")))
            };
            match arg.as_str() {
                "--ros-args" | "--" => {}
                "-r" | "--remap" => {
                    let rule = value(arg)?;
                    out.remaps.push(remap_rule(&rule)?);
                }
                "-p" | "--param" => {
                    let rule = value(arg)?;
                    let (name, v) = rule
                        .split_once(":=")
                        .ok_or_else(|| ParamError::Args(format!("-p {rule}: a parameter is NAME:=VALUE")))?;
                    if name.is_empty() {
                        return Err(ParamError::Args(format!("-p {rule}: the name is empty")));
                    }
                    out.params.push((name.to_owned(), v.to_owned()));
                }
                "--params-file" => out.params_files.push(PathBuf::from(value(arg)?)),
                "--log-level" => {
                    let v = value(arg)?;
                    let (name, level) = match v.split_once(":=") {
                        Some((n, l)) => (Some(n.to_owned()), l.to_owned()),
                        None => (None, v.clone()),
                    };
                    if crate::log::Level::parse(&level).is_none() {
                        return Err(ParamError::Args(format!(
                            "--log-level {v}: the level is one of debug, info, warn, error, fatal"
                        )));
                    }
                    out.log_levels.push((name, level));
                }
                "--log-config-file" => {
                    let v = value(arg)?;
                    out.ignored.push(format!("{arg} {v}"));
                }
                "--enable-stdout-logs" => out.stdout_logs = Some(true),
                "--disable-stdout-logs" => out.stdout_logs = Some(false),
                "--enable-rosout-logs" => out.rosout_logs = Some(true),
                "--disable-rosout-logs" => out.rosout_logs = Some(false),
                "-e" | "--enclave" => {
                    return Err(ParamError::Args(format!(
                        "{arg}: this node has no SROS2 security; refused rather than run unsecured"
                    )));
                }
                flag if LOG_FLAGS.contains(&flag) => out.ignored.push(flag.to_owned()),
                other => {
                    return Err(ParamError::Args(format!(
                        "{other:?} is not a ROS argument this node takes (-r FROM:=TO, -p NAME:=VALUE, \
                         --params-file FILE, --log-level LEVEL)"
                    )));
                }
            }
        }
        Ok(out)
    }

    /// Applies the parameter files, the parameters and the remappings to `config`, reading
    /// each file with `read`; returns what the operator should be told (files with no
    /// section for this node, remappings that match no topic, arguments without effect).
    pub fn apply(
        &self,
        config: &mut NodeConfig,
        read: &dyn Fn(&Path) -> Result<String, String>,
    ) -> Result<Vec<String>, ParamError> {
        let mut notes: Vec<String> = self
            .ignored
            .iter()
            .map(|a| format!("{a}: taken, without effect (the node logs to stderr and /rosout)"))
            .collect();
        // The node's name and namespace first: they select the parameter files' sections.
        self.name_remaps(config);
        let mut values = toml::Value::try_from(&*config)
            .map_err(|e| ParamError::Args(format!("the configuration as parameters: {e}")))?;
        for path in &self.params_files {
            let file = path.display().to_string();
            let text = read(path).map_err(ParamError::Read)?;
            let fqn = config.resolve(&config.ros.node_name);
            let (params, twice) = file_params(&text, &fqn)
                .map_err(|message| ParamError::File { file: file.clone(), message })?;
            for name in twice {
                notes.push(format!(
                    "{file}: {name} is given twice in one section (a dotted key and a nested map?): \
                     the later is taken, as rcl takes it"
                ));
            }
            if params.is_none() {
                notes.push(format!(
                    "{file}: no section for {fqn} (a key `/**`, `{}` or `{fqn}` over `ros__parameters`)",
                    config.ros.node_name
                ));
            }
            for (name, value) in params.unwrap_or_default() {
                set(&mut values, &name, value, &mut notes)?;
            }
        }
        for (name, text) in &self.params {
            let value =
                yaml_value(text).map_err(|message| ParamError::Param { name: name.clone(), message })?;
            set(&mut values, name, value, &mut notes)?;
        }
        *config = values.try_into().map_err(|e: toml::de::Error| ParamError::Args(e.to_string()))?;
        // Remappings win over parameters, as in rcl.
        self.name_remaps(config);
        // rcl applies the first rule that matches a name, once.
        let mut remapped = [false; TOPICS];
        for (node, from, to) in &self.remaps {
            if from.starts_with("__") || node.as_deref().is_some_and(|n| n != config.ros.node_name) {
                continue;
            }
            let (from_full, to) = (config.resolve(from), to.clone());
            let mut matched = false;
            let ns = config.ros.namespace.clone();
            for ((_, topic), done) in config.topics_mut().into_iter().zip(remapped.iter_mut()) {
                if !*done && (*topic == *from || resolve_name(&ns, topic) == from_full) {
                    topic.clone_from(&to);
                    (matched, *done) = (true, true);
                }
            }
            if !matched {
                let names: Vec<String> = config.topics().iter().map(|(_, t)| config.resolve(t)).collect();
                notes.push(format!(
                    "-r {from}:={to} matches none of the node's topics ({})",
                    names.join(", ")
                ));
            }
        }
        Ok(notes)
    }
}

impl RosArgs {
    /// How the node logs: `--log-level` (a level for all, or `NAME:=LEVEL` for the logger
    /// `logger`, rcl's name of this node), and the stdout and rosout switches.
    pub fn log_settings(&self, logger: &str) -> crate::controller_node::LogSettings {
        let mut settings = crate::controller_node::LogSettings::default();
        for (name, level) in &self.log_levels {
            if name.as_deref().is_none_or(|n| n == logger)
                && let Some(l) = crate::log::Level::parse(level)
            {
                settings.level = l;
            }
        }
        settings.stdout = self.stdout_logs.unwrap_or(true);
        settings.rosout = self.rosout_logs.unwrap_or(true);
        settings
    }

    /// `__ns`, `__node` and `__name` applied to `config`.
    fn name_remaps(&self, config: &mut NodeConfig) {
        for (node, from, to) in &self.remaps {
            if node.as_deref().is_some_and(|n| n != config.ros.node_name) {
                continue;
            }
            match from.as_str() {
                "__ns" => config.ros.namespace = to.trim_end_matches('/').to_owned(),
                "__node" | "__name" => config.ros.node_name = to.clone(),
                _ => {}
            }
        }
    }
}

/// `[node:]FROM:=TO`.
fn remap_rule(rule: &str) -> Result<(Option<String>, String, String), ParamError> {
    let (from, to) = rule
        .split_once(":=")
        .ok_or_else(|| ParamError::Args(format!("-r {rule}: a remapping is FROM:=TO")))?;
    let (node, from) = match from.split_once(':') {
        Some((node, from)) => (Some(node.to_owned()), from),
        None => (None, from),
    };
    if from.is_empty() || to.is_empty() {
        return Err(ParamError::Args(format!("-r {rule}: FROM and TO must both be names")));
    }
    Ok((node, from.to_owned(), to.to_owned()))
}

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
fn file_params(text: &str, fqn: &str) -> Result<(Option<Params>, Vec<String>), String> {
    let docs = lqri_logs::yaml::load_plain(text).map_err(|e| format!("not YAML: {e}"))?;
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

/// A `-p` value, read as YAML as rcl reads it.
fn yaml_value(text: &str) -> Result<toml::Value, String> {
    let docs = lqri_logs::yaml::load_plain(text).map_err(|e| format!("not a YAML value: {e}"))?;
    if docs.len() > 1 {
        return Err(format!("{} YAML documents: a value is one", docs.len()));
    }
    match docs.first() {
        Some(Yaml::Hash(_)) => Err("a single value or a list, not a map".into()),
        Some(v) => to_toml(v),
        None => Ok(toml::Value::String(String::new())),
    }
}

fn to_toml(v: &Yaml) -> Result<toml::Value, String> {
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
    let value = match (table.get(*leaf), value) {
        // YAML writes 1 for 1.0; rcl would refuse it for a double, which helps nobody.
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (Some(toml::Value::Boolean(_)), toml::Value::String(s)) => match s.as_str() {
            "True" | "TRUE" | "yes" | "Yes" | "on" => toml::Value::Boolean(true),
            "False" | "FALSE" | "no" | "No" | "off" => toml::Value::Boolean(false),
            _ => toml::Value::String(s),
        },
        (_, v) => v,
    };
    // The flat form `ros2 param dump` writes (a matrix as one list, tables as inline TOML).
    let value = match table.get(*leaf) {
        Some(current) => crate::parameters::values::unflatten(name, value, current).map_err(bad)?,
        None => value,
    };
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

#[cfg(test)]
mod tests {
    use super::*;

    fn args(text: &str) -> Vec<String> {
        text.split_whitespace().map(str::to_owned).collect()
    }

    fn no_files(_: &Path) -> Result<String, String> {
        Err("no files in this test".into())
    }

    #[test]
    fn node_keys_match_as_rcl_matches_them() {
        for (key, fqn, want) in [
            ("/**", "/lqri", true),
            ("/**", "/j100_0000/lqri", true),
            ("lqri", "/lqri", true),
            ("lqri", "/j100_0000/lqri", false),
            ("/j100_0000/lqri", "/j100_0000/lqri", true),
            ("/**/lqri", "/j100_0000/lqri", true),
            ("/**/lqri", "/lqri", true),
            ("/*/lqri", "/a/lqri", true),
            ("/*/lqri", "/a/b/lqri", false),
            ("/**/other", "/a/lqri", false),
        ] {
            assert_eq!(key_matches(key, fqn), want, "{key} on {fqn}");
        }
    }

    #[test]
    fn remaps_and_parameters_set_the_fields_they_name() {
        let ros = RosArgs::parse(&args(
            "--ros-args -r __ns:=/j100_0001 -r cmd_vel:=lqri/cmd_vel -p ros.mode:=limit \
             -p controller.regulator.r0:=0.05 -p use_sim_time:=true -p ros.tick_hz:=50 --",
        ))
        .unwrap();
        let mut c = NodeConfig::default();
        c.controller.lqr.dt_s = 0.02;
        let notes = ros.apply(&mut c, &no_files).unwrap();
        assert!(notes.is_empty(), "{notes:?}");
        assert_eq!(c.ros.namespace, "/j100_0001");
        assert_eq!(c.resolve(&c.ros.topics.cmd_vel), "/j100_0001/lqri/cmd_vel");
        assert_eq!(c.ros.mode, crate::NodeMode::Limit);
        assert_eq!(c.controller.regulator.r0, 0.05);
        assert_eq!(c.ros.tick_hz, 50.0);
        assert!(c.ros.use_sim_time);
        c.validate().unwrap();
    }

    #[test]
    fn a_params_file_in_the_ros_2_layout() {
        let text = "/**:\n  ros__parameters:\n    use_sim_time: True\n    ros:\n      mode: limit\n\
                    /j100_0002/lqri:\n  ros__parameters:\n    controller.regulator.r0: 0.07\n\
                    other_node:\n  ros__parameters:\n    ros.mode: track\n";
        let ros =
            RosArgs::parse(&args("-r __ns:=/j100_0002 --params-file p.yaml -p controller.regulator.ki:=1"))
                .unwrap();
        let mut c = NodeConfig::default();
        let read = |_: &Path| Ok(text.to_owned());
        ros.apply(&mut c, &read).unwrap();
        assert_eq!(
            (c.ros.mode, c.controller.regulator.r0, c.controller.regulator.ki),
            (crate::NodeMode::Limit, 0.07, 1.0)
        );
        assert!(c.ros.use_sim_time);
        // A file with nothing for this node is told.
        let read = |_: &Path| Ok("someone_else:\n  ros__parameters:\n    x: 1\n".to_owned());
        let notes = RosArgs::parse(&args("--params-file p.yaml")).unwrap().apply(&mut c, &read).unwrap();
        assert!(notes.iter().any(|n| n.contains("no section for /j100_0002/lqri")), "{notes:?}");
    }

    #[test]
    fn errors_name_the_parameter_and_the_line() {
        let mut c = NodeConfig::default();
        let e = RosArgs::parse(&args("-p controller.regulator.rr0:=1"))
            .unwrap()
            .apply(&mut c, &no_files)
            .unwrap_err();
        assert!(
            matches!(&e, ParamError::Param { name, message } if name == "controller.regulator.rr0" && message.contains("rr0")),
            "{e}"
        );
        let e = RosArgs::parse(&args("-p ros.mode:=fast")).unwrap().apply(&mut c, &no_files).unwrap_err();
        assert!(e.to_string().contains("ros.mode") && e.to_string().contains("track"), "{e}");
        let e = RosArgs::parse(&args("-p ros.mode:=1")).unwrap().apply(&mut c, &no_files).unwrap_err();
        assert_eq!(e.to_string(), "parameter ros.mode: expects text (now \"track\"), not a whole number");
        let e = RosArgs::parse(&args("-p ros:=5")).unwrap().apply(&mut c, &no_files).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("parameter ros: is a group of parameters: give one of its fields (ros."),
            "{e}"
        );
        let e = RosArgs::parse(&args("-p ros.tick_hz:=[1")).unwrap().apply(&mut c, &no_files).unwrap_err();
        assert!(e.to_string().starts_with("parameter ros.tick_hz"), "{e}");
        let e = RosArgs::parse(&args("-p lqr.dt_s:=0.1")).unwrap().apply(&mut c, &no_files).unwrap_err();
        assert!(e.to_string().contains("under ros. and controller."), "{e}");
        let read = |_: &Path| Ok("/**:\n  ros__parameters:\n    ros.mode: [\n".to_owned());
        let e = RosArgs::parse(&args("--params-file bad.yaml")).unwrap().apply(&mut c, &read).unwrap_err();
        assert!(e.to_string().starts_with("bad.yaml: not YAML") && e.to_string().contains("line"), "{e}");
        assert!(RosArgs::parse(&args("--frobnicate")).unwrap_err().to_string().contains("--frobnicate"));
        assert!(RosArgs::parse(&args("--enclave /e")).unwrap_err().to_string().contains("SROS2"));
        let laughs = "a: &a [x, x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n";
        let read = |_: &Path| Ok(format!("/**:\n  ros__parameters:\n    {}", laughs.replace('\n', "\n    ")));
        let e = RosArgs::parse(&args("--params-file l.yaml")).unwrap().apply(&mut c, &read).unwrap_err();
        assert!(e.to_string().contains("alias"), "{e}");
        let read = |_: &Path| Ok("/**:\n  ros__parameters:\n    ros.mode: limit\n---\nx: 1\n".to_owned());
        let e = RosArgs::parse(&args("--params-file two.yaml")).unwrap().apply(&mut c, &read).unwrap_err();
        assert!(e.to_string().contains("2 YAML documents"), "{e}");
        assert!(RosArgs::parse(&args("-p")).unwrap_err().to_string().contains("needs a value"));
        assert!(RosArgs::parse(&args("-p novalue")).unwrap_err().to_string().contains("NAME:=VALUE"));
        // The configuration is untouched by a refused parameter.
        assert_eq!(c, NodeConfig::default());
    }

    #[test]
    fn a_parameter_given_twice_in_a_section_takes_the_later_and_is_told() {
        // rclpy (rcl's parser) gives 0.07 for this file, and 0.05 with the two swapped.
        let file = "lqri:\n  ros__parameters:\n    controller.regulator.r0: 0.05\n    controller:\n      regulator:\n        r0: 0.07\n";
        let mut c = NodeConfig::default();
        let notes = RosArgs::parse(&args("--params-file p.yaml"))
            .unwrap()
            .apply(&mut c, &|_| Ok(file.to_owned()))
            .unwrap();
        assert_eq!(c.controller.regulator.r0, 0.07);
        assert!(notes.iter().any(|n| n.contains("controller.regulator.r0 is given twice")), "{notes:?}");
    }

    #[test]
    fn remappings_win_over_parameters_and_apply_once() {
        let mut c = NodeConfig::default();
        let ros = RosArgs::parse(&args("-r __ns:=/x -p ros.namespace:=/y -r cmd_vel:=a -r a:=b")).unwrap();
        let notes = ros.apply(&mut c, &no_files).unwrap();
        assert_eq!(c.ros.namespace, "/x");
        assert_eq!(c.ros.topics.cmd_vel, "a");
        assert!(notes.iter().any(|n| n.contains("-r a:=b matches none")), "{notes:?}");
    }

    #[test]
    fn a_remapping_that_matches_nothing_is_told() {
        let mut c = NodeConfig::default();
        let notes = RosArgs::parse(&args("-r imu:=/imu/data")).unwrap().apply(&mut c, &no_files).unwrap();
        assert!(notes.iter().any(|n| n.contains("matches none")), "{notes:?}");
        // The full name matches too.
        let notes = RosArgs::parse(&args("-r /platform/sensors/imu_0/data:=/imu/data"))
            .unwrap()
            .apply(&mut c, &no_files)
            .unwrap();
        assert!(notes.is_empty() && c.ros.topics.imu == "/imu/data", "{notes:?}");
    }
}
