//! The controllers a session runs, with their saved form: the [`Robot`]
//! trait, its impls for the hierarchy and the monolithic baseline, and a
//! rules file's body loaded into one.

use crate::report::rules_file::{self, Header, RulesError};
use crate::report::rules_text::{SystemRules, View};
use crate::train::robot::{RobotHierarchy, RobotMonolithic};
use lcs_nostd::robot::{Controller, HierarchyRules, Inputs, Node, NodeMap};
use lcs_nostd::{Params, RuleBase, Strength};

/// A controller with a saved form.
pub(crate) trait Robot<S: Strength>: Controller<S> + Clone {
    type Rules: serde::Serialize + serde::de::DeserializeOwned;
    fn build(params: Params, seed: u64, inputs: Inputs) -> Result<Self, lcs_nostd::Error>;
    fn rules(&self) -> Self::Rules;
    fn restore(&mut self, rules: &Self::Rules) -> Result<(), lcs_nostd::Error>;
    /// Each system's rules, for [`rules_text`](crate::report::rules_text);
    /// `inputs`: what level 1 reads.
    fn systems(&self, inputs: Inputs) -> Vec<SystemRules>;
    fn specificity(&self) -> NodeMap<Option<f32>>;
}

impl<S: Strength> Robot<S> for RobotHierarchy<S> {
    type Rules = HierarchyRules<S>;
    fn build(params: Params, seed: u64, inputs: Inputs) -> Result<Self, lcs_nostd::Error> {
        Self::new(params, seed, inputs)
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
            .map(|(node, rules)| SystemRules::new(node.name(), View::Node(node, inputs), rules))
            .collect()
    }
}

impl<S: Strength> Robot<S> for RobotMonolithic<S> {
    type Rules = RuleBase<S, { lcs_nostd::robot::TOTAL_RULES }>;
    fn build(params: Params, seed: u64, _: Inputs) -> Result<Self, lcs_nostd::Error> {
        Self::new(params, seed)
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

/// A rules file, decoded into its controller.
pub(crate) fn load<S: Strength, R: Robot<S>>(
    header: &Header,
    body: &[u8],
) -> Result<R, RulesError> {
    let rules: R::Rules = rules_file::decode_body(header, body)?;
    let mut robot =
        R::build(header.params, header.seed, header.inputs).map_err(RulesError::Invalid)?;
    robot.restore(&rules).map_err(RulesError::Invalid)?;
    Ok(robot)
}
