//! The node's parameters: every configuration field under its dotted name, with its type,
//! value, description and allowed range, and the rules for a change while the node runs. Pure:
//! the DDS services ([`super::services`]) answer from it.
//!
//! A change is validated as a whole configuration, with the same field-named range errors as
//! a TOML file; a refused change leaves everything as it was. Live fields
//! ([`crate::live::LIVE_PARAMETERS`](crate::live::LIVE_PARAMETERS)) are taken by the running controller; structural ones are
//! refused with a reason.

use ros2_client::ParameterValue;
use ros2_client::parameters::raw;

use super::docs::describe;
use super::values::{field_of, flatten, to_field};
use crate::config::NodeConfig;
use crate::live::{LiveSettings, is_live};

/// One parameter: its value and how it is described.
#[derive(Debug, Clone)]
struct Entry {
    name: String,
    value: ParameterValue,
    descriptor: raw::ParameterDescriptor,
}

/// The parameters of a running node.
#[derive(Debug, Clone)]
pub struct ParamStore {
    config: NodeConfig,
    tree: toml::Value,
    /// Sorted by name.
    entries: Vec<Entry>,
}

/// What a change did: the parameters changed, and the settings the control loop must take.
#[derive(Debug, Clone, PartialEq)]
pub struct Change {
    /// The parameters changed, with their new values.
    pub changed: Vec<(String, ParameterValue)>,
    /// The live settings after the change.
    pub live: LiveSettings,
}

impl ParamStore {
    /// The parameters of `config` (validated here), each described.
    pub fn new(config: &NodeConfig) -> Result<Self, lqri_core::ConfigError> {
        config.validate()?;
        let tree = toml::Value::try_from(config).map_err(|e| {
            lqri_core::ConfigError::new("configuration", e.to_string(), "a configuration that writes as TOML")
        })?;
        let entries = flatten(&tree)
            .into_iter()
            .map(|(name, value)| {
                let descriptor = descriptor_of(&tree, &name, &value);
                Entry { name, value, descriptor }
            })
            .collect();
        Ok(Self { config: config.clone(), tree, entries })
    }

    /// The configuration as it stands.
    pub fn config(&self) -> &NodeConfig {
        &self.config
    }

    fn entry(&self, name: &str) -> Option<&Entry> {
        self.entries.binary_search_by(|e| e.name.as_str().cmp(name)).ok().and_then(|i| self.entries.get(i))
    }

    /// Every parameter's name, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.entries.iter().map(|e| e.name.as_str())
    }

    /// The value of `name` (`NotSet` for a name the node does not have, as rclcpp answers).
    pub fn get(&self, name: &str) -> ParameterValue {
        self.entry(name).map_or(ParameterValue::NotSet, |e| e.value.clone())
    }

    /// How `name` is described (type 0, `NOT_SET`, for a name the node does not have).
    pub fn describe(&self, name: &str) -> raw::ParameterDescriptor {
        self.entry(name).map_or_else(|| unknown(name), |e| e.descriptor.clone())
    }

    /// `rcl_interfaces/srv/ListParameters` as rclcpp answers it: with no prefix, the names
    /// with fewer than `depth` dots (0: any); else the names equal to a prefix or under
    /// `prefix.` within `depth` more levels. With the distinct prefixes of the names listed.
    pub fn list(&self, prefixes: &[String], depth: u64) -> (Vec<String>, Vec<String>) {
        let dots = |s: &str| s.matches('.').count() as u64;
        let within = |s: &str| depth == 0 || dots(s) < depth;
        let (mut names, mut found) = (Vec::new(), Vec::<String>::new());
        for name in self.names() {
            let listed = if prefixes.is_empty() {
                within(name)
            } else {
                prefixes.iter().any(|p| {
                    name == p
                        || name
                            .strip_prefix(p.as_str())
                            .and_then(|rest| rest.strip_prefix('.'))
                            .is_some_and(|rest| depth == 0 || dots(rest) < depth)
                })
            };
            if listed {
                names.push(name.to_owned());
                if let Some((prefix, _)) = name.rsplit_once('.')
                    && !found.iter().any(|f| f == prefix)
                {
                    found.push(prefix.to_owned());
                }
            }
        }
        (names, found)
    }

    /// Sets `changes` all or none: each must be a parameter of this node, live, of its type,
    /// and the configuration with all of them must validate. On success the store holds them.
    pub fn set(&mut self, changes: &[(String, ParameterValue)]) -> Result<Change, String> {
        let mut tree = self.tree.clone();
        let mut notes = Vec::new();
        for (name, value) in changes {
            if self.entry(name).is_none() {
                return Err(format!("{name}: no such parameter (`ros2 param list` lists this node's)"));
            }
            if !is_live(name) {
                return Err(format!(
                    "{name}: read-only while running: restart the node with -p {name}:=VALUE \
                     (live: the regulator's, the command limits, the watchdog's and limit mode's)"
                ));
            }
            let current = field_value(&self.tree, name).ok_or_else(|| format!("{name}: no such field"))?;
            let new = to_field(name, value, current)?;
            crate::params::set(&mut tree, field_of(name), new, &mut notes).map_err(|e| e.to_string())?;
        }
        let config: NodeConfig =
            tree.clone().try_into().map_err(|e: toml::de::Error| e.message().to_owned())?;
        // A refusal that names another field than the one set (V0 against V_lim) says which
        // setting it refuses.
        let valid = config.validate().map_err(|e| match changes.first() {
            Some((name, value)) if !changes.iter().any(|(n, _)| field_of(n) == e.field) => {
                format!("{name} = {} refused: {e}", super::values::shown(value))
            }
            _ => e.to_string(),
        })?;
        let live = LiveSettings::of(&config, &valid);
        let mut changed = Vec::new();
        for (name, value) in flatten(&tree) {
            if let Ok(i) = self.entries.binary_search_by(|e| e.name.as_str().cmp(&name))
                && let Some(entry) = self.entries.get_mut(i)
                && entry.value != value
            {
                entry.value = value.clone();
                changed.push((name, value));
            }
        }
        (self.config, self.tree) = (config, tree);
        Ok(Change { changed, live })
    }
}

/// The field `name` stands for, in the configuration tree.
fn field_value<'a>(tree: &'a toml::Value, name: &str) -> Option<&'a toml::Value> {
    field_of(name).split('.').try_fold(tree, |t, part| t.get(part))
}

fn unknown(name: &str) -> raw::ParameterDescriptor {
    raw::ParameterDescriptor {
        name: name.to_owned(),
        r#type: 0,
        description: String::new(),
        additional_constraints: String::new(),
        read_only: false,
        dynamic_typing: false,
        floating_point_range: Vec::new(),
        integer_range: Vec::new(),
    }
}

/// The descriptor of `name`: its description, what validation allows (found by asking the
/// validator about a value it must refuse, so the text is the validator's own) and, where
/// that is a closed interval, the same as a numeric range; structural fields are read-only.
fn descriptor_of(tree: &toml::Value, name: &str, value: &ParameterValue) -> raw::ParameterDescriptor {
    let allowed = allowed_of(tree, name).unwrap_or_default();
    let range = closed_range(&allowed);
    let live = is_live(name);
    let mut constraints = allowed;
    if !live {
        constraints =
            format!("{constraints}{}read-only while running", if constraints.is_empty() { "" } else { "; " });
    }
    let (floating_point_range, integer_range) = match (value, range) {
        (ParameterValue::Double(_), Some((lo, hi))) => {
            (vec![raw::FloatingPointRange { from_value: lo, to_value: hi, step: 0.0 }], Vec::new())
        }
        (ParameterValue::Integer(_), Some((lo, hi))) if lo.fract() == 0.0 && hi.fract() == 0.0 => {
            (Vec::new(), vec![raw::IntegerRange { from_value: lo as i64, to_value: hi as i64, step: 0 }])
        }
        _ => (Vec::new(), Vec::new()),
    };
    raw::ParameterDescriptor {
        name: name.to_owned(),
        r#type: ParameterValue::to_parameter_type_raw(value),
        description: describe(name),
        additional_constraints: constraints,
        read_only: !live,
        dynamic_typing: false,
        floating_point_range,
        integer_range,
    }
}

/// What the validator allows for `name`, from its refusal of a value no field takes: NaN for
/// a number, −1 for a count, an unprintable text for a name or a choice.
fn allowed_of(tree: &toml::Value, name: &str) -> Option<String> {
    let probe = match field_value(tree, name)? {
        toml::Value::Float(_) => toml::Value::Float(f64::NAN),
        toml::Value::Integer(_) => toml::Value::Integer(-1),
        toml::Value::String(_) => toml::Value::String("\u{1}".into()),
        _ => return None,
    };
    let mut probed = tree.clone();
    let field = field_of(name);
    let mut notes = Vec::new();
    // Refused as it was read: a choice among names (serde lists them).
    if let Err(e) = crate::params::set(&mut probed, field, probe, &mut notes) {
        let text = e.to_string();
        return text.split_once("expected ").map(|(_, list)| list.replace('`', "").trim().to_owned());
    }
    let config: NodeConfig = probed.try_into().ok()?;
    match config.validate() {
        Err(e) if e.field == field => Some(e.allowed),
        _ => None,
    }
}

/// `[lo, hi]` at the start of an allowed range, when both ends are numbers.
fn closed_range(allowed: &str) -> Option<(f64, f64)> {
    let inner = allowed.strip_prefix('[')?;
    let (body, _) = inner.split_once(']')?;
    let (lo, hi) = body.split_once(',')?;
    let (lo, hi) = (lo.trim().parse::<f64>().ok()?, hi.trim().parse::<f64>().ok()?);
    (lo.is_finite() && hi.is_finite() && lo <= hi).then_some((lo, hi))
}
