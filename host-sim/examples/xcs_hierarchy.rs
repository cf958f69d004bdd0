//! The robot's hierarchy on the raw wiring with Wilson's XCS at some nodes
//! (`Hierarchy::use_xcs`), trained on the default command's schedule
//! (modular shaping, 300,000 cycles, I16F16, the paper's map): the frozen
//! exploit ratio, each node's frozen ratio and when it froze, and the catch
//! rate against the teacher's in the same evaluation world.
//!
//! ```sh
//! cargo run --release -p host-sim --example xcs_hierarchy -- [nodes] [population] [seeds] [steps]
//! ```
//!
//! `nodes` is a comma-separated list (`final,avoid`; `none` for the
//! strength-based hierarchy as the default command trains it), `population`
//! XCS's `N` in micro-classifiers (at most 2,000), `seeds` runs seeds 1 to
//! that; `threshold` replaces the shaping threshold (1: a node freezes
//! only after a window without a wrong answer, or at its phase's cap).

use host_sim::train::baseline::Baselines;
use host_sim::train::robot::{evaluation_seed, robot_params, train, TrainConfig, TrainMode};
use lcs_nostd::robot::{Hierarchy, Inputs, Node, NodeSet, Wiring};
use lcs_nostd::xcs::XcsParams;
use lcs_nostd::I16F16;

/// Macro-classifier slots of each XCS node.
const SLOTS: usize = 2000;

type Robot = Hierarchy<I16F16, 32, SLOTS, 2>;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let nodes: NodeSet = match args.first().map(String::as_str) {
        None => NodeSet::of(&[Node::Final]),
        Some("none") => NodeSet::EMPTY,
        Some(list) => list
            .split(',')
            .map(|name| {
                Node::ALL
                    .into_iter()
                    .find(|n| n.name().eq_ignore_ascii_case(name))
                    .unwrap_or_else(|| panic!("no node {name}"))
            })
            .collect(),
    };
    let population: u32 = args.get(1).map_or(800, |a| a.parse().unwrap());
    let seeds: u64 = args.get(2).map_or(3, |a| a.parse().unwrap());
    let steps: u64 = args.get(3).map_or(300_000, |a| a.parse().unwrap());
    let threshold: Option<f64> = args.get(4).map(|a| a.parse().unwrap());
    assert!(population as usize <= SLOTS);
    let names: Vec<_> = nodes.iter().map(Node::name).collect();
    println!(
        "XCS at {names:?}, N = {population}, {steps} cycles, shaping threshold {}, raw wiring, I16F16",
        threshold.map_or("as the default command's".to_string(), |t| t.to_string())
    );
    let mut sum = 0.0;
    for seed in 1..=seeds {
        let mut config = TrainConfig::new(TrainMode::Modular, steps, seed);
        if let Some(threshold) = threshold {
            config.shaping.threshold = threshold;
        }
        let mut robot: Box<Robot> =
            Box::new(Hierarchy::new(robot_params(), seed, Inputs::Needed, Wiring::Raw).unwrap());
        let params = XcsParams {
            max_population: population,
            ..XcsParams::DEFAULT
        };
        robot.use_xcs(nodes, params, seed).unwrap();
        let reports = train(&mut *robot, &config, |_| {}).unwrap();
        let last = reports.last().unwrap();
        let baselines = Baselines::measure(
            &config.map,
            &config.world,
            evaluation_seed(seed),
            config.eval_steps,
        )
        .unwrap();
        let task = last.evaluation.task;
        let rate = task.catches as f64 / baselines.teacher.catches.max(1) as f64;
        let frozen_at: Vec<String> = reports
            .iter()
            .flat_map(|r| {
                Node::ALL
                    .into_iter()
                    .filter_map(move |n| r.frozen_at.0[n].map(|at| format!("{} {at}", n.name())))
            })
            .collect();
        let node_ratios: Vec<String> = Node::ALL
            .into_iter()
            .map(|n| {
                let tally = last.evaluation.nodes[n];
                format!("{} {:.3}", n.name(), tally.ratio().unwrap_or(f64::NAN))
            })
            .collect();
        let macros: Vec<String> = robot
            .xcs_nodes()
            .iter()
            .map(|x| format!("{} {}", x.node().name(), x.learner().classifiers().len()))
            .collect();
        println!(
            "seed {seed}: frozen {:.4}; catches {} (teacher {}, rate {rate:.3}); nodes [{}]; froze at [{}]; macro-classifiers [{}]",
            last.exploit_ratio,
            task.catches,
            baselines.teacher.catches,
            node_ratios.join(", "),
            frozen_at.join(", "),
            macros.join(", "),
        );
        sum += last.exploit_ratio;
    }
    println!("mean frozen {:.4}", sum / seeds as f64);
}
