//! The controllers a session runs, with their saved form: the [`Robot`]
//! trait, its impls for the hierarchy and the monolithic baseline, and a
//! rules file's body loaded into one.

use crate::report::rules_file::{self, Header, RulesError};
use crate::report::rules_text::{SystemRules, View};
use crate::train::robot::{RobotHierarchy, RobotMonolithic, RobotXcsHierarchy, XCS_NODES};
use lcs_nostd::robot::{Controller, HierarchyRules, Inputs, Node, NodeMap, NodeSet, Wiring};
use lcs_nostd::xcs::XcsClassifier;
use lcs_nostd::{RuleBase, Strength};

/// A controller with a saved form.
pub(crate) trait Robot<S: Strength>: Controller<S> + Clone {
    type Rules: serde::Serialize + serde::de::DeserializeOwned;
    /// The untrained controller a rules file of `header` restores into,
    /// its lists wired by `wiring`.
    fn build(header: &Header, wiring: Wiring) -> Result<Self, lcs_nostd::Error>;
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
    /// Whether `rules` are what `header` says they are, beyond their
    /// types (which decoding checks).
    fn check(_header: &Header, _rules: &Self::Rules) -> Result<(), RulesError> {
        Ok(())
    }
    /// The XCS nodes' populations, values as `f32` (none without XCS nodes).
    fn xcs_populations(&self) -> Vec<XcsPopulation> {
        Vec::new()
    }
}

impl<S: Strength> Robot<S> for RobotHierarchy<S> {
    type Rules = HierarchyRules<S>;
    fn build(header: &Header, wiring: Wiring) -> Result<Self, lcs_nostd::Error> {
        Self::new(header.params, header.seed, header.inputs, wiring)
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
                let view = view_of(node, inputs, RobotHierarchy::wiring(self), self.params());
                SystemRules::new(node.name(), view, rules)
            })
            .collect()
    }
}

impl<S: Strength> Robot<S> for RobotMonolithic<S> {
    type Rules = RuleBase<S, { lcs_nostd::robot::TOTAL_RULES }>;
    fn build(header: &Header, _: Wiring) -> Result<Self, lcs_nostd::Error> {
        Self::new(header.params, header.seed)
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

/// One XCS node's population for reports: its input width, its size in
/// micro-classifiers, its macro-classifiers (values as `f32`, the most
/// numerous first).
pub(crate) struct XcsPopulation {
    pub node: Node,
    pub width: u8,
    /// Its actions: [`lcs_nostd::robot::PassThrough::ACTIONS`] for a node
    /// with pass-through.
    pub actions: u8,
    pub micro: u32,
    pub classifiers: Vec<XcsClassifier<f32>>,
}

/// One XCS node's population, as a rules file holds it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct XcsNodeRules<S> {
    /// The node XCS runs.
    pub node: Node,
    /// Its macro-classifiers.
    pub classifiers: Vec<XcsClassifier<S>>,
}

/// The rules of a hierarchy with XCS nodes: the five rule bases (those of
/// the XCS nodes unused) and each XCS node's population, in node order.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(bound = "S: Strength")]
pub(crate) struct XcsHierarchyRules<S: Strength> {
    pub systems: HierarchyRules<S>,
    pub xcs: Vec<XcsNodeRules<S>>,
}

impl<S: Strength> Robot<S> for RobotXcsHierarchy<S> {
    type Rules = XcsHierarchyRules<S>;
    fn build(header: &Header, wiring: Wiring) -> Result<Self, lcs_nostd::Error> {
        Self::new(
            header.params,
            header.seed,
            header.inputs,
            wiring,
            &header.xcs,
        )
    }
    fn wiring_of(rules: &Self::Rules) -> Option<Wiring> {
        rules.systems.wiring()
    }
    fn wiring(&self) -> Option<Wiring> {
        Some(self.0.wiring())
    }
    fn specificity(&self) -> NodeMap<Option<f32>> {
        let mut specificity = self.0.rules().specificity().map(Some);
        for learner in self.0.xcs_nodes() {
            let classifiers = learner.learner().classifiers();
            let width = f32::from(learner.learner().width());
            let (cared, micro) = classifiers.iter().fold((0.0, 0.0), |(cared, micro), c| {
                let n = f32::from(c.numerosity);
                (cared + n * c.condition.care.count_ones() as f32, micro + n)
            });
            specificity[learner.node()] = (micro > 0.0).then(|| cared / (micro * width));
        }
        specificity
    }
    fn rules(&self) -> Self::Rules {
        XcsHierarchyRules {
            systems: self.0.rules(),
            xcs: self
                .0
                .xcs_nodes()
                .map(|learner| XcsNodeRules {
                    node: learner.node(),
                    classifiers: learner.learner().classifiers().to_vec(),
                })
                .collect(),
        }
    }
    fn check(header: &Header, rules: &Self::Rules) -> Result<(), RulesError> {
        let body: NodeSet = rules.xcs.iter().map(|x| x.node).collect();
        let in_order = rules
            .xcs
            .windows(2)
            .all(|w| w[0].node.index() < w[1].node.index());
        let nodes = header.xcs.nodes;
        if nodes != body || !in_order || nodes.iter().count() > XCS_NODES {
            let names = |nodes: &mut dyn Iterator<Item = Node>| {
                nodes.map(Node::name).collect::<Vec<_>>().join(", ")
            };
            return Err(RulesError::XcsNodes {
                header: names(&mut nodes.iter()),
                body: names(&mut rules.xcs.iter().map(|x| x.node)),
            });
        }
        Ok(())
    }
    fn restore(&mut self, rules: &Self::Rules) -> Result<(), lcs_nostd::Error> {
        if rules
            .xcs
            .iter()
            .map(|x| x.node)
            .ne(self.0.xcs_nodes().map(|x| x.node()))
        {
            return Err(lcs_nostd::Error::ShapeMismatch);
        }
        // All or nothing, as the rule bases are restored.
        let mut staged = self.clone();
        staged.0.restore(&rules.systems)?;
        for node in &rules.xcs {
            staged.0.restore_xcs(node.node, &node.classifiers)?;
        }
        *self = staged;
        Ok(())
    }
    fn systems(&self, inputs: Inputs) -> Vec<SystemRules> {
        let on_xcs = self.0.xcs_node_set();
        self.0
            .rules()
            .iter()
            .filter(|&(node, _)| !on_xcs.contains(node))
            .map(|(node, rules)| {
                let view = view_of(node, inputs, self.0.wiring(), self.0.params());
                SystemRules::new(node.name(), view, rules)
            })
            .collect()
    }
    fn xcs_populations(&self) -> Vec<XcsPopulation> {
        self.0
            .xcs_nodes()
            .map(|learner| {
                let xcs = learner.learner();
                let mut classifiers: Vec<_> = xcs
                    .classifiers()
                    .iter()
                    .map(XcsClassifier::to_f32)
                    .collect();
                classifiers.sort_by_key(|c| std::cmp::Reverse(c.numerosity));
                XcsPopulation {
                    node: learner.node(),
                    width: xcs.width(),
                    actions: xcs.actions(),
                    micro: xcs.micro_population(),
                    classifiers,
                }
            })
            .collect()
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
    R::check(header, &rules)?;
    // Shapes that fit no wiring are refused as any other shape mismatch.
    let trained =
        R::wiring_of(&rules).ok_or(RulesError::Invalid(lcs_nostd::Error::ShapeMismatch))?;
    if let Some(asked) = wiring.filter(|&asked| asked != trained) {
        return Err(RulesError::Wiring { trained, asked });
    }
    let mut robot = R::build(header, trained).map_err(RulesError::Invalid)?;
    robot.restore(&rules).map_err(RulesError::Invalid)?;
    Ok(robot)
}

/// How `node`'s rules read: its list under `inputs` and `wiring`, and its
/// own previous post on it under `params.memory`.
fn view_of(node: Node, inputs: Inputs, wiring: Wiring, params: &lcs_nostd::Params) -> View {
    if params.memory {
        View::Remembering(node, inputs, wiring)
    } else {
        View::Node(node, inputs, wiring)
    }
}
