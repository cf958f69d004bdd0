//! Can the robot learn its task from episode outcomes alone, with no
//! teacher at any node (issue 27's "reward from consequences")? Four
//! learners on the training world of `host-sim train` (the paper's map,
//! goal and lair moved and generated maps mixed in), each always driving,
//! paid only at the events that decide an episode: a catch of an object
//! not lost 1000, the lair reached after a loss 500, nothing else (a
//! timeout or a catch of a lost object ends the episode unpaid). Then
//! frozen for 20,000 cycles in the evaluation world of `train --seed S`,
//! its catches per 1000 beside the teacher's in the same world:
//!
//! - `xcs`: one XCS learner (N = 2000, multi-step) on the 16-bit percept,
//!   16 moves, exploring on a share of its decisions (exploit decisions
//!   update too);
//! - `zcs`: one strength-based classifier system of 2000 rules on the
//!   percept, with the implicit bucket brigade (`ClassifierSystem::step`,
//!   the parameters of `host-sim maze --learner strength`);
//! - `q`: tabular Q-learning on the percept (65,536 states), epsilon-greedy;
//! - `team`: five XCS learners wired as the hierarchy's raw lists
//!   (`CHASE`, `ESCAPE`, `SELECT` forwarding a proposal, `AVOID`, `FINAL`
//!   forwarding one of two moves), each paid the same outcome.
//!
//! Every cycle may also cost `cost` (a negative reward; 0 by default),
//! which `host-sim train --reward-at episode-end --cycle-cost` allows too.
//!
//! ```sh
//! cargo run --release -p host-sim --example consequences -- <xcs|zcs|q|team> \
//!     [seed 1] [cycles 300000] [explore 0.1] [gamma 0.9] [cost 0]
//! ```
//!
//! docs/architecture.md ("What is not built") has what they reach.

use host_sim::env::world::{Event, Map, Variation, World, WorldConfig};
use host_sim::train::baseline::Baselines;
use host_sim::train::robot::evaluation_seed;
use host_sim::train::task::TaskRecorder;
use host_sim::train::trials::maze_params;
use lcs_nostd::robot::{wiring, Inputs, Move, Percept};
use lcs_nostd::xcs::{Xcs, XcsParams};
use lcs_nostd::{ClassifierSystem, Message, Mode, Shape, Xoshiro128};

/// What a catch of an object not yet lost pays.
const CATCH: f32 = 1000.0;
/// What the lair reached after a loss pays.
const ESCAPE: f32 = 500.0;
/// Frozen cycles of the evaluation.
const EVAL_CYCLES: u64 = 20_000;
/// Rules (XCS: micro-classifiers) of each learner.
const RULES: usize = 2000;

type Learner = Xcs<f32, RULES>;

/// A learner that drives the robot: a move for a percept, then the
/// outcome of the cycle (`reward`, and whether the episode ended).
trait Driver {
    fn act(&mut self, percept: &Percept, learning: bool) -> Move;
    fn outcome(&mut self, reward: f32, ended: bool);
}

/// The move of effector message `action` (direction and speed).
fn as_move(action: u32) -> Move {
    Move::from_message(Message::new(action, 4).expect("4 bits")).expect("a move")
}

/// A list's entries' payloads (each `tag` bits shorter than its entry),
/// one after another: an XCS learner's input, as `XcsNode` builds it.
fn packed(list: &[Message], tag: u8) -> Message {
    let (mut bits, mut width) = (0u32, 0u8);
    for entry in list {
        let payload = entry.len() - tag;
        bits |= (entry.bits() & ((1 << payload) - 1)) << width;
        width += payload;
    }
    Message::new(bits, width).expect("at most 32 bits")
}

/// An XCS decision: exploring on `explore` of the learning decisions.
fn decide(learner: &mut Learner, input: Message, explore: bool) -> u8 {
    learner
        .decide(input, explore)
        .expect("the input's width")
        .action
}

struct OneXcs {
    learner: Box<Learner>,
    rng: Xoshiro128,
    explore: f32,
}

impl Driver for OneXcs {
    fn act(&mut self, percept: &Percept, learning: bool) -> Move {
        let input = percept.to_message();
        let action = if learning {
            let explore = self.rng.chance(self.explore);
            decide(&mut self.learner, input, explore)
        } else {
            self.learner.answer(input).expect("16 bits").action
        };
        as_move(action.into())
    }
    fn outcome(&mut self, reward: f32, ended: bool) {
        self.learner
            .reward(reward, ended)
            .expect("a decision awaits");
    }
}

struct Zcs(Box<ClassifierSystem<f32, RULES>>);

impl Driver for Zcs {
    fn act(&mut self, percept: &Percept, learning: bool) -> Move {
        let mode = if learning {
            Mode::Explore
        } else {
            Mode::Exploit
        };
        let decision = self.0.step(&[percept.to_message()], mode).expect("16 bits");
        Move::from_message(decision.action).expect("a move")
    }
    fn outcome(&mut self, reward: f32, ended: bool) {
        if reward > 0.0 {
            self.0.reward(reward);
        }
        if ended {
            self.0.end_episode();
        }
    }
}

struct Tabular {
    q: Vec<[f32; 16]>,
    rng: Xoshiro128,
    explore: f32,
    gamma: f32,
    last: Option<(usize, usize)>,
    pending: Option<(usize, usize, f32)>,
}

impl Tabular {
    const ALPHA: f32 = 0.2;

    fn greedy(&self, state: usize) -> usize {
        (0..16).fold(0, |best, a| {
            if self.q[state][a] > self.q[state][best] {
                a
            } else {
                best
            }
        })
    }
}

impl Driver for Tabular {
    fn act(&mut self, percept: &Percept, learning: bool) -> Move {
        let state = percept.to_message().bits() as usize;
        if let Some((s, a, r)) = self.pending.take() {
            let next = self.q[state].iter().copied().fold(f32::MIN, f32::max);
            self.q[s][a] += Self::ALPHA * (r + self.gamma * next - self.q[s][a]);
        }
        let action = if learning && self.rng.chance(self.explore) {
            self.rng.below(16) as usize
        } else {
            self.greedy(state)
        };
        self.last = learning.then_some((state, action));
        as_move(action as u32)
    }
    fn outcome(&mut self, reward: f32, ended: bool) {
        let Some((s, a)) = self.last.take() else {
            return;
        };
        if ended {
            self.q[s][a] += Self::ALPHA * (reward - self.q[s][a]);
        } else {
            self.pending = Some((s, a, reward));
        }
    }
}

/// `CHASE`, `ESCAPE`, `SELECT`, `AVOID`, `FINAL`, each an XCS learner on
/// its raw list.
struct Team {
    nodes: Vec<Box<Learner>>,
    rng: Xoshiro128,
    explore: f32,
}

impl Team {
    fn new(params: XcsParams, seed: u64, explore: f32) -> Self {
        let zero = Move::default();
        let p = Percept {
            object: lcs_nostd::robot::Direction::N,
            lair: lcs_nostd::robot::Direction::N,
            obstacles: 0,
            emergency: false,
            lost: false,
        };
        let widths = [
            (wiring::chase_view(&p, Inputs::Needed).len(), 16),
            (wiring::escape_view(&p, Inputs::Needed).len(), 16),
            (select_input(&p, zero, zero).len(), 2),
            (avoid_input(&p, zero).len(), 16),
            (final_input(&p, zero, zero).len(), 2),
        ];
        let nodes = widths
            .iter()
            .enumerate()
            .map(|(i, &(width, actions))| {
                let seed = seed.wrapping_mul(8).wrapping_add(i as u64);
                Box::new(Learner::new(params, width, actions, seed).expect("valid"))
            })
            .collect();
        Self {
            nodes,
            rng: Xoshiro128::from_u64(seed ^ 0x7EA4),
            explore,
        }
    }
}

fn select_input(p: &Percept, chase: Move, escape: Move) -> Message {
    packed(
        wiring::select_list(p, chase, escape).0.as_slice(),
        wiring::TAG_BITS,
    )
}

fn avoid_input(p: &Percept, intended: Move) -> Message {
    packed(
        wiring::raw_avoid_list(p, Inputs::Needed, intended)
            .0
            .as_slice(),
        0,
    )
}

fn final_input(p: &Percept, intended: Move, around: Move) -> Message {
    packed(
        wiring::raw_final_list(p, intended, around).0.as_slice(),
        wiring::TAG_BITS,
    )
}

impl Driver for Team {
    fn act(&mut self, p: &Percept, learning: bool) -> Move {
        let (rng, explore) = (&mut self.rng, self.explore);
        let mut run = |node: &mut Learner, input: Message| -> u8 {
            if learning {
                decide(node, input, rng.chance(explore))
            } else {
                node.answer(input).expect("the input's width").action
            }
        };
        let [chase, escape, select, avoid, last] = &mut self.nodes[..] else {
            unreachable!("five nodes")
        };
        let chase = as_move(run(chase, wiring::chase_view(p, Inputs::Needed)).into());
        let escape = as_move(run(escape, wiring::escape_view(p, Inputs::Needed)).into());
        let intended = match run(select, select_input(p, chase, escape)) {
            0 => chase,
            _ => escape,
        };
        let around = as_move(run(avoid, avoid_input(p, intended)).into());
        match run(last, final_input(p, intended, around)) {
            0 => intended,
            _ => around,
        }
    }
    fn outcome(&mut self, reward: f32, ended: bool) {
        for node in &mut self.nodes {
            node.reward(reward, ended).expect("a decision awaits");
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: &str| args.get(i).cloned().unwrap_or(default.into());
    let which = arg(0, "xcs");
    let seed: u64 = arg(1, "1").parse().expect("a seed");
    let cycles: u64 = arg(2, "300000").parse().expect("a cycle count");
    let explore: f32 = arg(3, "0.1").parse().expect("a probability");
    let gamma: f32 = arg(4, "0.9").parse().expect("a discount");
    let cost: f32 = arg(5, "0").parse().expect("a cost per cycle");
    let params = XcsParams {
        max_population: RULES as u32,
        exploit_updates: true,
        gamma,
        ..XcsParams::DEFAULT
    };
    let rng = Xoshiro128::from_u64(seed ^ 0xC0A5);
    let mut driver: Box<dyn Driver> = match which.as_str() {
        "xcs" => Box::new(OneXcs {
            learner: Box::new(Learner::new(params, 16, 16, seed).expect("valid")),
            rng,
            explore,
        }),
        "zcs" => Box::new(Zcs(Box::new(
            ClassifierSystem::new(Shape::new(16, 4).expect("a shape"), maze_params(), seed)
                .expect("valid"),
        ))),
        "q" => Box::new(Tabular {
            q: vec![[0.0; 16]; 1 << 16],
            rng,
            explore,
            gamma,
            last: None,
            pending: None,
        }),
        "team" => Box::new(Team::new(params, seed, explore)),
        other => panic!("{other}: one of xcs, zcs, q, team"),
    };
    let config = WorldConfig::default();
    let variation = Variation {
        maps: Vec::new(),
        relocate: true,
        random_maps: true,
    };
    let mut world = World::varying(Map::paper(), variation, config, seed).expect("a world");
    let mut caught = 0u64;
    for _ in 0..cycles {
        let percept = world.percept();
        let event = world.apply(driver.act(&percept, true));
        let reward = match event {
            Event::Caught if !world.ended_lost() => CATCH,
            Event::Escaped => ESCAPE,
            _ => 0.0,
        };
        caught += u64::from(reward == CATCH);
        let reward = reward - cost;
        driver.outcome(reward, event != Event::Continue);
    }
    let seed_eval = evaluation_seed(seed);
    let mut world = World::new(Map::paper(), config, seed_eval).expect("a world");
    let mut task = TaskRecorder::default();
    for _ in 0..EVAL_CYCLES {
        let percept = world.percept();
        let event = world.apply(driver.act(&percept, false));
        task.observe(&world, event);
    }
    let frozen = task.figures();
    let baselines =
        Baselines::measure(&Map::paper(), &config, seed_eval, EVAL_CYCLES).expect("a world");
    println!(
        "{which} seed {seed}, {cycles} cycles, explore {explore}, gamma {gamma}: {caught} \
         objects caught while learning; frozen: {:.2} catches per 1000 (teacher {:.2}, toward \
         {:.2}, random {:.2}), catch rate vs teacher {:.3}, {} stuck episodes",
        frozen.catches_per_1000(),
        baselines.teacher.catches_per_1000(),
        baselines.toward.catches_per_1000(),
        baselines.random.catches_per_1000(),
        frozen.catch_rate_vs(&baselines.teacher).unwrap_or(0.0),
        frozen.stuck_episodes,
    );
}
