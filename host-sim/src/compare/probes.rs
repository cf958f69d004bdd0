//! What a frozen controller learned, compared with the reference's: its
//! moves on probe percepts and its rules' (condition, action) pairs.

use crate::env::teacher;
use crate::env::world::{Map, World, WorldConfig, WorldError};
use crate::report::rules_file::{self, RulesError};
use crate::session::load;
use crate::train::robot::{evaluation_seed, RobotHierarchy, RobotMonolithic, TrainMode};
use lcs_nostd::robot::{Controller, Move, Percept, Plan};
use lcs_nostd::{RuleBase, Strength, Ternary, MAX_CONDITIONS};
use std::collections::HashSet;

/// The probe percepts of `seed`: the distinct percepts, in order of first
/// sight, of `steps` cycles in the seed's evaluation world with the robot
/// driven by the teacher's correct move. They depend on the world alone, so
/// every type's controller answers the same probes.
pub fn probe_percepts(
    map: &Map,
    world: &WorldConfig,
    seed: u64,
    steps: u64,
) -> Result<Vec<Percept>, WorldError> {
    let mut world = World::new(map.clone(), *world, evaluation_seed(seed))?;
    let (mut seen, mut probes) = (HashSet::new(), Vec::new());
    for _ in 0..steps {
        let percept = world.percept();
        if seen.insert(percept) {
            probes.push(percept);
        }
        world.apply(teacher::correct_move(&percept).first());
    }
    Ok(probes)
}

/// The Jaccard index of two sets (1 for two empty sets).
pub fn jaccard<T: Eq + std::hash::Hash>(a: &HashSet<T>, b: &HashSet<T>) -> f64 {
    let union = a.union(b).count();
    if union == 0 {
        1.0
    } else {
        a.intersection(b).count() as f64 / union as f64
    }
}

/// What the comparison reads of a trained controller.
pub(crate) struct Learned {
    /// The frozen controller's move on each probe percept.
    pub(crate) moves: Vec<Move>,
    /// Per node, its (conditions, action) pairs.
    pub(crate) rules: Vec<HashSet<Rule>>,
}

/// A classifier without its strength.
type Rule = ([Ternary; MAX_CONDITIONS], Ternary);

pub(crate) fn pairs<S: Strength, const N: usize>(rules: &RuleBase<S, N>) -> HashSet<Rule> {
    rules
        .classifiers
        .iter()
        .map(|c| (c.conditions, c.action))
        .collect()
}

pub(crate) fn probe<S: Strength>(
    robot: &mut impl Controller<S>,
    probes: &[Percept],
) -> Result<Vec<Move>, RulesError> {
    probes
        .iter()
        .map(|p| {
            Ok(robot
                .decide(p, &Plan::FROZEN)
                .map_err(RulesError::Invalid)?
                .action)
        })
        .collect()
}

/// Decodes a run's rules file (`TrainOutcome::rules`) into its frozen
/// controller, with the parameters it was trained with, and reads it.
pub(crate) fn learned<S: Strength>(
    mode: TrainMode,
    file: &[u8],
    probes: &[Percept],
) -> Result<Learned, RulesError> {
    let (header, body) = rules_file::decode(file)?;
    match mode {
        TrainMode::Monolithic => {
            let mut robot: RobotMonolithic<S> = load(&header, body)?;
            Ok(Learned {
                rules: vec![pairs(&robot.rules())],
                moves: probe(&mut robot, probes)?,
            })
        }
        TrainMode::Modular | TrainMode::Holistic => {
            let mut robot: RobotHierarchy<S> = load(&header, body)?;
            let rules = robot.rules();
            Ok(Learned {
                moves: probe(&mut robot, probes)?,
                rules: rules.values().iter().map(pairs).collect(),
            })
        }
    }
}
