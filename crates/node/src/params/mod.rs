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

use crate::config::{NodeConfig, TOPICS, resolve_name};

mod file;
mod set;

use file::file_params;
pub use file::key_matches;
pub(crate) use set::set;
use set::yaml_value;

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
