//! The baseline policies' task figures, measured in the frozen evaluation's
//! world (same map, same seed, so the same first object and the same draws
//! of later ones, and as many cycles) with each policy driving the robot.

use crate::env::policy::{Policy, Pursuer, RandomPolicy, TeacherPolicy, Toward};
use crate::env::world::{Map, World, WorldConfig, WorldError};
use crate::train::task::{TaskFigures, TaskRecorder};
use lcs_nostd::Xoshiro128;

/// Runs `policy` for `steps` cycles in a world on `map` seeded `seed`.
pub fn measure(
    policy: &mut dyn Policy,
    map: &Map,
    config: &WorldConfig,
    seed: u64,
    steps: u64,
) -> Result<TaskFigures, WorldError> {
    let mut world = World::new(map.clone(), *config, seed)?;
    let mut task = TaskRecorder::default();
    for _ in 0..steps {
        let percept = world.percept();
        let mv = policy.act(&world, &percept);
        let event = world.apply(mv);
        task.observe(&world, event);
    }
    Ok(task.figures())
}

/// Each baseline policy's figures in one evaluation world.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Baselines {
    /// [`TeacherPolicy`].
    pub teacher: TaskFigures,
    /// [`Toward`].
    pub toward: TaskFigures,
    /// [`Pursuer`].
    pub pursuer: TaskFigures,
    /// [`RandomPolicy`].
    pub random: TaskFigures,
}

impl Baselines {
    /// Every baseline policy on `map` in the world seeded `seed`, for
    /// `steps` cycles each.
    pub fn measure(
        map: &Map,
        config: &WorldConfig,
        seed: u64,
        steps: u64,
    ) -> Result<Baselines, WorldError> {
        let run = |policy: &mut dyn Policy| measure(policy, map, config, seed, steps);
        Ok(Baselines {
            teacher: run(&mut TeacherPolicy)?,
            toward: run(&mut Toward)?,
            pursuer: run(&mut Pursuer)?,
            random: run(&mut RandomPolicy(Xoshiro128::from_u64(random_seed(seed))))?,
        })
    }

    /// The policies by name, as reports list them: `teacher`, `toward`,
    /// `pursuer`, `random`.
    pub fn named(&self) -> [(&'static str, &TaskFigures); 4] {
        [
            ("teacher", &self.teacher),
            ("toward", &self.toward),
            ("pursuer", &self.pursuer),
            ("random", &self.random),
        ]
    }

    /// These runs and `other`'s counted together (evaluations on several maps).
    pub fn merged(&self, other: &Baselines) -> Baselines {
        Baselines {
            teacher: self.teacher.merged(&other.teacher),
            toward: self.toward.merged(&other.toward),
            pursuer: self.pursuer.merged(&other.pursuer),
            random: self.random.merged(&other.random),
        }
    }
}

/// The random policy's seed, apart from the world's own draws.
fn random_seed(seed: u64) -> u64 {
    seed ^ 0x4A4D_0000_0000_0004
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::world::Counters;
    use crate::train::robot::evaluation_seed;
    use lcs_nostd::robot::{Direction, Move, Percept};

    /// Cycles of each run: the default evaluation's.
    const STEPS: u64 = 20_000;

    /// `policy`'s figures and the world's own counters over the same run.
    fn run(policy: &mut dyn Policy) -> (TaskFigures, Counters) {
        let config = WorldConfig::default();
        let mut world = World::new(Map::paper(), config, evaluation_seed(1)).unwrap();
        let mut task = TaskRecorder::default();
        for _ in 0..STEPS {
            let percept = world.percept();
            let event = world.apply(policy.act(&world, &percept));
            task.observe(&world, event);
        }
        (task.figures(), world.counters())
    }

    /// Always north: up to the wall, then against it.
    struct North;
    impl Policy for North {
        fn act(&mut self, _: &World, _: &Percept) -> Move {
            Move {
                direction: Direction::N,
                speed: 1,
            }
        }
    }

    #[test]
    fn the_figures_agree_with_the_worlds_counters() {
        let policies: [&mut dyn Policy; 5] = [
            &mut TeacherPolicy,
            &mut Toward,
            &mut Pursuer,
            &mut RandomPolicy(Xoshiro128::from_u64(5)),
            &mut North,
        ];
        let mut lost_catches = 0;
        for policy in policies {
            let (f, c) = run(policy);
            assert_eq!(f.cycles, STEPS);
            assert_eq!(f.escapes, c.escapes);
            // A catch of a lost object moves from the catches to the losses.
            assert!(f.catches <= c.catches);
            assert_eq!(f.losses - c.losses, c.catches - f.catches);
            assert!(f.stuck_episodes <= c.episodes + 1);
            lost_catches += c.catches - f.catches;
        }
        assert!(lost_catches > 0);
    }

    #[test]
    fn the_baselines_are_repeatable_and_ordered() {
        let (map, config, seed) = (Map::paper(), WorldConfig::default(), evaluation_seed(1));
        let b = Baselines::measure(&map, &config, seed, STEPS).unwrap();
        assert_eq!(b, Baselines::measure(&map, &config, seed, STEPS).unwrap());
        assert_eq!(
            b.random,
            run(&mut RandomPolicy(Xoshiro128::from_u64(random_seed(seed)))).0
        );
        let rate = |f: &TaskFigures| f.catches_per_1000();
        assert!(rate(&b.teacher) > 5.0 * rate(&b.random), "{b:?}");
        assert!(rate(&b.pursuer) >= rate(&b.teacher), "{b:?}");
        assert!(b.teacher.mean_cycles_to_catch().unwrap() > 1.0);
        assert_eq!(b.teacher.catch_rate_vs(&b.teacher), Some(1.0));
        let merged = b.merged(&b);
        assert_eq!(merged.toward.cycles, 2 * STEPS);
        assert_eq!(
            merged.toward.mean_cycles_to_catch(),
            b.toward.mean_cycles_to_catch()
        );
    }

    #[test]
    fn a_robot_against_a_wall_is_stuck_in_every_long_episode() {
        let (f, c) = run(&mut North);
        assert!(f.stuck_episodes > c.episodes / 2, "{f:?} {c:?}");
        assert_eq!(
            f.catches_per_1000() * STEPS as f64 / 1000.0,
            f.catches as f64
        );
    }

    /// The shipped evaluation maps, by name.
    fn shipped(name: &str) -> Map {
        let path = format!("{}/../maps/{name}.txt", env!("CARGO_MANIFEST_DIR"));
        Map::parse(&std::fs::read_to_string(&path).unwrap()).unwrap()
    }

    /// Every shipped evaluation map loads and is playable: the pursuer,
    /// which plans on the map, catches on each; and the trap is one: the
    /// greedy teacher paces in it (stuck episodes), the planner does not,
    /// and catches several times as often.
    #[test]
    fn every_shipped_map_is_playable_and_the_trap_traps_the_greedy_teacher() {
        const CYCLES: u64 = 10_000;
        let config = WorldConfig::default();
        let seed = evaluation_seed(1);
        let names = [
            "corridors",
            "open",
            "rooms",
            "warehouse",
            "trap",
            "clutter-large",
        ];
        for name in names {
            let map = shipped(name);
            let pursuer = measure(&mut Pursuer, &map, &config, seed, CYCLES).unwrap();
            assert!(pursuer.catches_per_1000() > 20.0, "{name}: {pursuer:?}");
        }
        let trap = shipped("trap");
        let teacher = measure(&mut TeacherPolicy, &trap, &config, seed, CYCLES).unwrap();
        let pursuer = measure(&mut Pursuer, &trap, &config, seed, CYCLES).unwrap();
        assert!(teacher.stuck_episodes >= 25, "{teacher:?}");
        assert_eq!(pursuer.stuck_episodes, 0, "{pursuer:?}");
        assert!(pursuer.catches_per_1000() > 3.0 * teacher.catches_per_1000());
        let large = shipped("clutter-large");
        assert!(large.width() > Map::paper().width() && large.height() > Map::paper().height());
    }
}
