//! The controllers a session runs, with their saved form: the [`Robot`]
//! trait, its impls for the hierarchy and the monolithic baseline, and a
//! rules file's body loaded into one.

use crate::report::rules_file::{self, Header, RulesError};
use crate::report::rules_text::{SystemRules, View};
use crate::train::robot::{RobotHierarchy, RobotMonolithic};
use lcs_nostd::robot::{Controller, HierarchyRules, Inputs, Node, NodeMap, Wiring};
use lcs_nostd::{Params, RuleBase, Strength};

/// A controller with a saved form.
pub(crate) trait Robot<S: Strength>: Controller<S> + Clone {
    type Rules: serde::Serialize + serde::de::DeserializeOwned;
    fn build(
        params: Params,
        seed: u64,
        inputs: Inputs,
        wiring: Wiring,
    ) -> Result<Self, lcs_nostd::Error>;
    /// The wiring `rules` were trained with, as their shapes tell it
    /// (the default for a controller without one); `None` when the shapes
    /// fit no wiring.
    fn wiring_of(rules: &Self::Rules) -> Option<Wiring>;
    /// How the controller's lists are wired; `None` for one without.
    fn wiring(&self) -> Option<Wiring>;
    fn rules(&self) -> Self::Rules;
    fn restore(&mut self, rules: &Self::Rules) -> Result<(), lcs_nostd::Error>;
    /// Each system's rules, for [`rules_text`](crate::report::rules_text);
    /// `inputs`: what level 1 reads.
    fn systems(&self, inputs: Inputs) -> Vec<SystemRules>;
    fn specificity(&self) -> NodeMap<Option<f32>>;
}

impl<S: Strength> Robot<S> for RobotHierarchy<S> {
    type Rules = HierarchyRules<S>;
    fn build(
        params: Params,
        seed: u64,
        inputs: Inputs,
        wiring: Wiring,
    ) -> Result<Self, lcs_nostd::Error> {
        Self::new(params, seed, inputs, wiring)
    }
    fn wiring_of(rules: &Self::Rules) -> Option<Wiring> {
        rules.wiring()
    }
    fn wiring(&self) -> Option<Wiring> {
        Some(RobotHierarchy::wiring(self))
    }
    fn specificity(&self) -> NodeMap<Option<f32>> {
        RobotHierarchy::rules(self).specificity().map(Some)
    }
    fn rules(&self) -> Self::Rules {
        RobotHierarchy::rules(self)
    }
    fn restore(&mut self, rules: &Self::Rules) -> Result<(), lcs_nostd::Error> {
        RobotHierarchy::restore(self, rules)
    }
    fn systems(&self, inputs: Inputs) -> Vec<SystemRules> {
        let rules = RobotHierarchy::rules(self);
        rules
            .iter()
            .map(|(node, rules)| {
                let view = View::Node(node, inputs, RobotHierarchy::wiring(self));
                SystemRules::new(node.name(), view, rules)
            })
            .collect()
    }
}

impl<S: Strength> Robot<S> for RobotMonolithic<S> {
    type Rules = RuleBase<S, { lcs_nostd::robot::TOTAL_RULES }>;
    fn build(params: Params, seed: u64, _: Inputs, _: Wiring) -> Result<Self, lcs_nostd::Error> {
        Self::new(params, seed)
    }
    fn wiring_of(_: &Self::Rules) -> Option<Wiring> {
        Some(Wiring::default())
    }
    fn wiring(&self) -> Option<Wiring> {
        None
    }
    fn specificity(&self) -> NodeMap<Option<f32>> {
        let mut out = NodeMap::splat(None);
        out[Node::Final] = Some(RobotMonolithic::rules(self).mean_specificity());
        out
    }
    fn rules(&self) -> Self::Rules {
        RobotMonolithic::rules(self)
    }
    fn restore(&mut self, rules: &Self::Rules) -> Result<(), lcs_nostd::Error> {
        RobotMonolithic::restore(self, rules)
    }
    fn systems(&self, _: Inputs) -> Vec<SystemRules> {
        let rules = RobotMonolithic::rules(self);
        vec![SystemRules::new("MONOLITHIC", View::Monolithic, &rules)]
    }
}

/// A rules file, decoded into its controller, wired as its rules' shapes
/// say.
pub(crate) fn load<S: Strength, R: Robot<S>>(
    header: &Header,
    body: &[u8],
) -> Result<R, RulesError> {
    load_wired(header, body, None)
}

/// A rules file, decoded into its controller; with `wiring`, the file's
/// rules must have been trained with it ([`RulesError::Wiring`]
/// otherwise).
pub(crate) fn load_wired<S: Strength, R: Robot<S>>(
    header: &Header,
    body: &[u8],
    wiring: Option<Wiring>,
) -> Result<R, RulesError> {
    let rules: R::Rules = rules_file::decode_body(header, body)?;
    // Shapes that fit no wiring are refused as any other shape mismatch.
    let trained =
        R::wiring_of(&rules).ok_or(RulesError::Invalid(lcs_nostd::Error::ShapeMismatch))?;
    if let Some(asked) = wiring.filter(|&asked| asked != trained) {
        return Err(RulesError::Wiring { trained, asked });
    }
    let mut robot = R::build(header.params, header.seed, header.inputs, trained)
        .map_err(RulesError::Invalid)?;
    robot.restore(&rules).map_err(RulesError::Invalid)?;
    Ok(robot)
}
