//! A training run's settings as a person names them, [`TrainOptions`]:
//! what `train`'s flags set and the Python package's keywords name the
//! same way, made into a checked [`TrainConfig`] in one place so that both
//! run the same training for the same settings.

use super::error::RobotError;
use super::files::{load_map, WorldSource};
use crate::train::robot::{
    defaults, Feedback, TrainConfig, TrainConfigError, TrainError, TrainMode, XcsNodes,
};
use lcs_nostd::robot::{Inputs, Node, NodeMap, Wiring};
use lcs_nostd::Params;
use std::path::PathBuf;

/// A way the training world varies while a system learns.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Vary {
    /// The goal and the lair move to random free cells.
    Relocate,
    /// Every other episode on a generated map.
    RandomMaps,
    /// No variation.
    None,
}

/// Every setting of a training run but its seed, each named as `train`'s
/// flag with `_` for `-`; the default of each is the flag's. In JSON (serde)
/// the world's and the engine's parameters sit beside the others, as the
/// flags do, and the hierarchy's enums are their flag values (`raw`, `avoid`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrainOptions {
    /// How to train.
    pub mode: TrainMode,
    /// Cycles of a run, in all phases together.
    pub steps: u64,
    /// Frozen cycles in each exploit evaluation.
    pub eval_steps: u64,
    /// Reward for a correct output.
    pub reward: f32,
    /// Penalty (a negative reward) for a wrong output.
    pub penalty: f32,
    /// Where the rewards come from.
    pub reward_at: Feedback,
    /// With [`Feedback::EpisodeEnd`]: what every cycle costs.
    pub cycle_cost: f32,
    /// What the hierarchy's level-1 systems read.
    #[serde(with = "by_name")]
    pub inputs: Inputs,
    /// How the hierarchy's lists are wired.
    #[serde(with = "by_name")]
    pub wiring: Wiring,
    /// Modular shaping: the own ratio at which a system freezes.
    pub shaping_threshold: f64,
    /// Modular shaping: cycles in a system's own window.
    pub shaping_window: u64,
    /// Modular shaping: a phase's cycles at most (default: a quarter of `steps`).
    pub shaping_cap: Option<u64>,
    /// No `#` in new conditions and no pass-through in actions.
    pub exact_rules: bool,
    /// Eq. 1 as the paper writes it: a specificity weight of 1.
    pub paper: bool,
    /// More training maps, taken in turn with the world's own.
    pub maps: Vec<PathBuf>,
    /// How the training world varies (default: relocate and random maps).
    pub vary: Option<Vec<Vary>>,
    /// While the trainer drives, the probability of a random move.
    pub trainer_random: f32,
    /// Hierarchy nodes on Wilson's XCS.
    #[serde(
        serialize_with = "by_name::serialize_list",
        deserialize_with = "by_name::deserialize_list"
    )]
    pub xcs_nodes: Vec<Node>,
    /// XCS's population bound at each XCS node.
    pub xcs_population: u32,
    /// Pass-through by field at an XCS node that posts a move.
    pub xcs_pass_through: bool,
    /// Action-set subsumption at the XCS nodes.
    pub xcs_as_subsumption: bool,
    /// `P#` at the XCS nodes that have one of their own (the others take
    /// XCS's default).
    pub xcs_p_hash: XcsPHash,
    /// The world: its map, configuration file and parameters.
    #[serde(flatten)]
    pub world: WorldSource,
    /// The classifier systems' parameters.
    #[serde(flatten)]
    pub params: Params,
}

impl Default for TrainOptions {
    /// [`TrainOptions::for_mode`] of modular shaping.
    fn default() -> Self {
        Self::for_mode(TrainMode::Modular)
    }
}

impl TrainOptions {
    /// Every setting at its default for a run of `mode`: the flags'
    /// defaults, the penalty and the engine's parameters of the mode's own
    /// tuning ([`TrainMode::penalty`], [`TrainMode::params`]).
    pub fn for_mode(mode: TrainMode) -> Self {
        Self {
            mode,
            steps: defaults::STEPS,
            eval_steps: defaults::EVAL_STEPS,
            reward: defaults::REWARD,
            penalty: mode.penalty(),
            reward_at: Feedback::Teacher,
            cycle_cost: 0.0,
            inputs: Inputs::Needed,
            wiring: Wiring::Raw,
            shaping_threshold: TrainMode::shaping_threshold(mode.xcs_nodes()),
            shaping_window: defaults::SHAPING_WINDOW as u64,
            shaping_cap: None,
            exact_rules: false,
            paper: false,
            maps: Vec::new(),
            vary: None,
            trainer_random: defaults::TRAINER_RANDOM,
            xcs_nodes: mode.xcs_nodes().iter().collect(),
            xcs_population: defaults::XCS_POPULATION,
            xcs_pass_through: true,
            xcs_as_subsumption: XcsNodes::NONE.params.as_subsumption,
            xcs_p_hash: XcsPHash::At(XcsNodes::NONE.p_hash_at),
            world: WorldSource::default(),
            params: mode.params(),
        }
    }

    /// The run's configuration for `seed` (its files read) and its
    /// parameters.
    ///
    /// # Errors
    ///
    /// A map or world file refused; a field out of range
    /// ([`TrainConfig::validate`], as [`RobotError::Train`]).
    pub fn config(&self, seed: u64) -> Result<(TrainConfig, Params), RobotError> {
        let (map, world) = self.world.load()?;
        // Each file is read once, however often it is listed.
        let mut read = std::collections::HashMap::new();
        let mut maps = Vec::with_capacity(self.maps.len());
        for path in &self.maps {
            if !read.contains_key(path) {
                read.insert(path, load_map(path)?);
            }
            maps.push(read[path].clone());
        }
        let mut params = self.params;
        if self.exact_rules {
            params.dont_care = 0.0;
            params.pass_through = 0.0;
        }
        if self.paper {
            params.specificity_weight = 1.0;
        }
        let mut config = TrainConfig::new(self.mode, self.steps, seed);
        config.inputs = self.inputs;
        config.wiring = self.wiring;
        config.map = map;
        config.map_name = self.world.map_name();
        config.world = world;
        config.variation.maps = maps;
        if let Some(vary) = &self.vary {
            config.variation.relocate = vary.contains(&Vary::Relocate);
            config.variation.random_maps = vary.contains(&Vary::RandomMaps);
        }
        config.reward = self.reward;
        config.penalty = self.penalty;
        config.reward_at = self.reward_at;
        config.cycle_cost = self.cycle_cost;
        config.shaping.threshold = self.shaping_threshold;
        config.shaping.window = self.shaping_window as usize;
        if let Some(cap) = self.shaping_cap {
            config.shaping.cap = cap;
        }
        config.trainer_random = self.trainer_random;
        config.eval_steps = self.eval_steps;
        config.xcs.nodes = self.xcs_nodes.iter().copied().collect();
        config.xcs.params.max_population = self.xcs_population;
        config.xcs.pass_through = self.xcs_pass_through;
        config.xcs.params.as_subsumption = self.xcs_as_subsumption;
        config.xcs.p_hash_at = self.xcs_p_hash.at(&self.xcs_nodes);
        config.validate()?;
        // One system has no coordinator's list to remember on.
        if params.memory && self.mode == TrainMode::Monolithic {
            return Err(RobotError::Train(TrainError::Config(TrainConfigError {
                field: "memory",
                value: "true".into(),
                range: "false for the monolithic baseline (it has no coordinator's list; \
                        --brigade bid gives it its implicit brigade)",
            })));
        }
        Ok((config, params))
    }
}

/// The hierarchy's enums in JSON by the names their flags take (`needed`,
/// `raw`, `avoid`), any case read.
mod by_name {
    use lcs_nostd::robot::{Inputs, Node, Wiring};
    use serde::{Deserialize, Deserializer, Serializer};

    /// An enum of the hierarchy with a name for each value.
    pub(super) trait Named: Copy + 'static {
        const ALL: &'static [Self];
        fn name(self) -> &'static str;
    }

    impl Named for Inputs {
        const ALL: &'static [Self] = &[Inputs::Needed, Inputs::Full];
        fn name(self) -> &'static str {
            Inputs::name(self)
        }
    }

    impl Named for Wiring {
        const ALL: &'static [Self] = &Wiring::ALL;
        fn name(self) -> &'static str {
            Wiring::name(self)
        }
    }

    impl Named for Node {
        const ALL: &'static [Self] = &Node::ALL;
        fn name(self) -> &'static str {
            Node::name(self)
        }
    }

    fn lower<T: Named>(value: T) -> String {
        value.name().to_lowercase()
    }

    pub(super) fn parse<T: Named, E: serde::de::Error>(name: &str) -> Result<T, E> {
        T::ALL
            .iter()
            .copied()
            .find(|v| v.name().eq_ignore_ascii_case(name))
            .ok_or_else(|| {
                let names: Vec<String> = T::ALL.iter().map(|&v| lower(v)).collect();
                E::custom(format!("{name:?}: expected one of {}", names.join(", ")))
            })
    }

    pub(super) fn serialize<T: Named, S: Serializer>(value: &T, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&lower(*value))
    }

    pub(super) fn deserialize<'de, T: Named, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
        parse(&String::deserialize(d)?)
    }

    /// A list of them, as `--xcs-nodes avoid,final` takes it.
    pub(super) fn serialize_list<T: Named, S: Serializer>(
        values: &[T],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        s.collect_seq(values.iter().map(|&v| lower(v)))
    }

    /// The list [`serialize_list`] writes.
    pub(super) fn deserialize_list<'de, T: Named, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Vec<T>, D::Error> {
        Vec::<String>::deserialize(d)?
            .iter()
            .map(|name| parse::<T, D::Error>(name))
            .collect()
    }
}

/// `P#` at some XCS nodes ([`TrainOptions::xcs_p_hash`]): in JSON one
/// number for every XCS node, or an object by node name, `{"avoid": 0.8}`
/// (a node not on XCS is refused by the run's check).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum XcsPHash {
    /// The same at every node on XCS.
    Everywhere(f32),
    /// At these nodes.
    At(NodeMap<Option<f32>>),
}

impl XcsPHash {
    /// The value at each node, `xcs` the nodes on XCS.
    pub fn at(&self, xcs: &[Node]) -> NodeMap<Option<f32>> {
        match *self {
            XcsPHash::Everywhere(p) => NodeMap::from_fn(|node| xcs.contains(&node).then_some(p)),
            XcsPHash::At(map) => map,
        }
    }
}

impl serde::Serialize for XcsPHash {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            XcsPHash::Everywhere(p) => s.serialize_f32(*p),
            XcsPHash::At(map) => s.collect_map(
                map.present()
                    .map(|(node, p)| (node.name().to_lowercase(), p)),
            ),
        }
    }
}

impl<'de> serde::Deserialize<'de> for XcsPHash {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let number = |value: &serde_json::Value, what: &str| {
            value.as_f64().map(|p| p as f32).ok_or_else(|| {
                D::Error::custom(format!("xcs_p_hash{what}: {value} is not a number"))
            })
        };
        match serde_json::Value::deserialize(d)? {
            serde_json::Value::Object(named) => {
                let mut map = NodeMap::splat(None);
                for (name, value) in &named {
                    let node: Node = by_name::parse(name)?;
                    map[node] = Some(number(value, &format!(" at {name}"))?);
                }
                Ok(XcsPHash::At(map))
            }
            value if value.is_number() => Ok(XcsPHash::Everywhere(number(&value, "")?)),
            other => Err(D::Error::custom(format!(
                "xcs_p_hash: {other} is neither a number nor an object by node name"
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xcs_p_hash_reads_as_one_number_or_by_node_name() {
        let read = |value: serde_json::Value| {
            let mut all = serde_json::to_value(TrainOptions::default()).unwrap();
            assert_eq!(all["xcs_p_hash"], serde_json::json!({}));
            all["xcs_p_hash"] = value;
            serde_json::from_value::<TrainOptions>(all)
        };
        // One number: every XCS node (the default's AVOID and FINAL).
        let every = read(serde_json::json!(0.5)).unwrap();
        assert_eq!(every.xcs_p_hash, XcsPHash::Everywhere(0.5));
        let (config, _) = every.config(1).unwrap();
        let on_xcs = |node| matches!(node, Node::Avoid | Node::Final);
        let want = NodeMap::from_fn(|node| on_xcs(node).then_some(0.5));
        assert_eq!(config.xcs.p_hash_at, want);
        // By name, any case; written back by lower-case name.
        let by_name = read(serde_json::json!({"Avoid": 0.8, "final": 0.25})).unwrap();
        let want = |node| match node {
            Node::Avoid => Some(0.8),
            Node::Final => Some(0.25),
            _ => None,
        };
        assert_eq!(by_name.xcs_p_hash, XcsPHash::At(NodeMap::from_fn(want)));
        let written = serde_json::to_value(&by_name).unwrap();
        let back = serde_json::json!({"avoid": 0.8, "final": 0.25});
        assert_eq!(written["xcs_p_hash"], back);
        let error = |value| read(value).unwrap_err().to_string();
        assert!(error(serde_json::json!({"avod": 0.8})).contains("\"avod\": expected one of"));
        let not_a_number = error(serde_json::json!({"avoid": "x"}));
        assert!(not_a_number.contains("xcs_p_hash at avoid: \"x\" is not a number"));
        let neither = error(serde_json::json!("high"));
        assert!(neither.contains("neither a number nor an object by node name"));
        // Out of range, or at a node not on XCS: the run's check refuses it.
        let refused = |value| read(value).unwrap().config(1).unwrap_err().to_string();
        let high = refused(serde_json::json!({"avoid": 2}));
        assert!(
            high.contains("xcs_p_hash") && high.contains("in [0, 1]"),
            "{high}"
        );
        let chase = refused(serde_json::json!({"chase": 0.5}));
        assert!(chase.contains("at nodes on XCS"), "{chase}");
    }

    #[test]
    fn options_read_from_json_by_their_flag_names() {
        let json = serde_json::json!({
            "steps": 1000, "wiring": "engineered", "xcs_nodes": ["AVOID", "final"],
            "vary": ["relocate"], "bid_tax": 0.2, "lost_radius": 3,
        });
        let mut all = serde_json::to_value(TrainOptions::default()).unwrap();
        for (key, value) in json.as_object().unwrap() {
            assert!(all.get(key).is_some(), "{key} is an option");
            all[key] = value.clone();
        }
        let options: TrainOptions = serde_json::from_value(all).unwrap();
        assert_eq!(options.wiring, Wiring::Engineered);
        assert_eq!(options.xcs_nodes, [Node::Avoid, Node::Final]);
        assert_eq!(options.params.bid_tax, 0.2);
        assert_eq!(options.world.lost_radius, Some(3));
        let (config, _) = options.config(5).unwrap();
        assert_eq!((config.steps, config.seed), (1000, 5));
        assert!(config.variation.relocate && !config.variation.random_maps);
        let wrong = serde_json::json!({"wiring": "cooked"});
        let mut all = serde_json::to_value(TrainOptions::default()).unwrap();
        all["wiring"] = wrong["wiring"].clone();
        let error = serde_json::from_value::<TrainOptions>(all).unwrap_err();
        assert!(
            error
                .to_string()
                .contains("expected one of raw, engineered"),
            "{error}"
        );
    }
}
