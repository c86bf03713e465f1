//! The configuration's first layers and its last step: a configuration file laid on the node's
//! defaults, and the settling once every layer is applied. In between come the command line's
//! flags (applied by the `lqri` binary) and `--ros-args` (parameter files, `-p`, remappings:
//! [`crate::params`]), in that order.

use lqri_core::{ConfigError, ValidConfig};

use super::NodeConfig;

/// Whether a configuration file's top-level tables are a node configuration (`[ros]`,
/// `[controller]`) rather than a bare controller configuration (what `lqri config` and
/// `lqri tune` write, which runs with the node's default wiring).
pub fn is_node_file(tables: &toml::Table) -> bool {
    tables.contains_key("ros") || tables.contains_key("controller")
}

impl NodeConfig {
    /// A configuration file's tables laid on the node's defaults: whatever the file leaves
    /// out is the node's default, not the controller library's (a stock J100's track width,
    /// and no waypoint: the robot waits for a goal). A bare controller configuration goes
    /// under `[controller]`.
    pub fn on_defaults(tables: toml::Table) -> Result<NodeConfig, toml::de::Error> {
        let file = if is_node_file(&tables) {
            tables
        } else {
            toml::Table::from_iter([("controller".to_owned(), toml::Value::Table(tables))])
        };
        let defaults = toml::Table::try_from(NodeConfig::default())
            .map_err(|e| <toml::de::Error as serde::de::Error>::custom(e.to_string()))?;
        let mut merged = toml::Value::Table(defaults);
        merge(&mut merged, toml::Value::Table(file));
        merged.try_into()
    }

    /// The last layer's work: the control period taken from the tick rate, then every field
    /// checked.
    pub fn settle(&mut self) -> Result<ValidConfig, ConfigError> {
        self.derive_period()?;
        self.validate()
    }
}

/// `over` laid on `base`, table by table; any other value replaces.
fn merge(base: &mut toml::Value, over: toml::Value) {
    match (base, over) {
        (toml::Value::Table(b), toml::Value::Table(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(bv) => merge(bv, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_sets_what_it_names_and_the_node_defaults_keep_the_rest() {
        let tables: toml::Table = toml::from_str("[regulator]\nr0 = 0.05\n").unwrap();
        assert!(!is_node_file(&tables));
        let config = NodeConfig::on_defaults(tables).unwrap();
        assert_eq!(config.controller.regulator.r0, 0.05);
        // The node's default, not the controller library's 0.4 m.
        assert_eq!(config.controller.vehicle.track_width_m, lqri_core::J100_TRACK_WIDTH_M);
        let tables: toml::Table = toml::from_str("[ros]\nnamespace = \"j100_0042\"\n").unwrap();
        let config = NodeConfig::on_defaults(tables).unwrap();
        assert_eq!(
            (config.ros.namespace.as_str(), config.controller),
            ("j100_0042", NodeConfig::default().controller)
        );
    }
}
