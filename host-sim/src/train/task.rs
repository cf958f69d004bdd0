//! The task figures: how well the robot does the paper's task (catching
//! objects before they reach the goal), beside the ratio of correct moves,
//! which says how often it agrees with a greedy, local teacher.
//!
//! One place computes them, [`TaskRecorder`], from the stream of cycles a
//! frozen evaluation runs, whoever drives: the controller
//! ([`crate::train::robot::evaluate_cycles`]) or a baseline policy
//! ([`crate::train::baseline::measure`]).

use crate::env::world::{Event, World};
use crate::train::stuck::StuckDetector;

/// What a run did of the task, as counts (so runs on several maps add up).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TaskFigures {
    /// Cycles run.
    pub cycles: u64,
    /// Objects caught before they were lost. The world counts a catch of a
    /// lost object as a catch too; here it is a loss.
    pub catches: u64,
    /// Cycles from each caught object's appearance to its catch, summed
    /// over [`TaskFigures::catches`].
    pub catch_cycles: u64,
    /// Episodes in which the object came within the lost radius of the goal,
    /// however they ended: an escape, a timeout, or a catch of the lost object.
    pub losses: u64,
    /// Episodes ended by an escape: the robot on the lair after a loss.
    pub escapes: u64,
    /// Episodes found stuck ([`crate::train::stuck`]).
    pub stuck_episodes: u64,
}

impl TaskFigures {
    /// Catches per 1000 cycles (0 for no cycles).
    pub fn catches_per_1000(&self) -> f64 {
        match self.cycles {
            0 => 0.0,
            cycles => self.catches as f64 * 1000.0 / cycles as f64,
        }
    }

    /// Mean cycles from an object's appearance to its catch; `None` with no catch.
    pub fn mean_cycles_to_catch(&self) -> Option<f64> {
        (self.catches > 0).then(|| self.catch_cycles as f64 / self.catches as f64)
    }

    /// These catches per 1000 cycles over `reference`'s; `None` when the
    /// reference caught nothing.
    pub fn catch_rate_vs(&self, reference: &TaskFigures) -> Option<f64> {
        let theirs = reference.catches_per_1000();
        (theirs > 0.0).then(|| self.catches_per_1000() / theirs)
    }

    /// This run and `other` counted together.
    pub fn merged(&self, other: &TaskFigures) -> TaskFigures {
        TaskFigures {
            cycles: self.cycles + other.cycles,
            catches: self.catches + other.catches,
            catch_cycles: self.catch_cycles + other.catch_cycles,
            losses: self.losses + other.losses,
            escapes: self.escapes + other.escapes,
            stuck_episodes: self.stuck_episodes + other.stuck_episodes,
        }
    }
}

/// The figures as `--json` holds them: the rates, not the raw counts.
impl serde::Serialize for TaskFigures {
    fn serialize<Ser: serde::Serializer>(&self, serializer: Ser) -> Result<Ser::Ok, Ser::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("TaskFigures", 5)?;
        s.serialize_field("catches_per_1000", &self.catches_per_1000())?;
        s.serialize_field("mean_cycles_to_catch", &self.mean_cycles_to_catch())?;
        s.serialize_field("losses", &self.losses)?;
        s.serialize_field("escapes", &self.escapes)?;
        s.serialize_field("stuck_episodes", &self.stuck_episodes)?;
        s.end()
    }
}

/// Computes [`TaskFigures`] from a run's cycles, one [`TaskRecorder::observe`] each.
#[derive(Clone, Debug, Default)]
pub struct TaskRecorder {
    figures: TaskFigures,
    /// Cycles of the current episode so far.
    episode_cycles: u64,
    stuck: StuckDetector,
}

impl TaskRecorder {
    /// One cycle: `world` as the cycle left it, `event` how the cycle ended.
    pub fn observe(&mut self, world: &World, event: Event) {
        let f = &mut self.figures;
        f.cycles += 1;
        self.episode_cycles += 1;
        let reached = matches!(event, Event::Caught | Event::Escaped);
        if !reached && self.stuck.step(world.robot()) {
            f.stuck_episodes += 1;
        }
        if event == Event::Continue {
            return;
        }
        let lost = world.ended_lost();
        match event {
            Event::Caught if !lost => {
                f.catches += 1;
                f.catch_cycles += self.episode_cycles;
            }
            Event::Escaped => f.escapes += 1,
            _ => {}
        }
        f.losses += u64::from(lost);
        self.episode_cycles = 0;
        self.stuck.new_episode();
    }

    /// The figures so far.
    pub fn figures(&self) -> TaskFigures {
        self.figures
    }
}
