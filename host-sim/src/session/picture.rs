//! The episode `train`'s `path.svg` shows: the longest of the first frozen
//! evaluation episodes, recorded.

use super::error::RobotError;
use super::robot::Robot;
use crate::env::world::{Event, Map, WorldConfig};
use crate::report::plot::WorldPicture;
use crate::train::robot::evaluate_cycles;
use lcs_nostd::Strength;

/// One frozen evaluation episode, as the picture shows it.
#[derive(Clone, Debug, Default)]
struct Episode {
    /// The robot's cell at the start and after every cycle.
    robot: Vec<(usize, usize)>,
    /// The object's cell at the start and after every cycle but the last.
    object: Vec<(usize, usize)>,
    /// Cycles whose move was correct.
    correct: usize,
    /// Whether the object got lost before the last cycle.
    lost: bool,
    /// How the last cycle ended the episode.
    ending: Option<Event>,
}

impl Episode {
    /// A new episode with the robot and the object at `start`.
    fn starting(start: ((usize, usize), (usize, usize))) -> Self {
        Episode {
            robot: vec![start.0],
            object: vec![start.1],
            ..Episode::default()
        }
    }

    /// Cycles run.
    fn steps(&self) -> usize {
        self.robot.len().saturating_sub(1)
    }

    /// How the episode ended and how many of its moves were correct.
    fn outcome(&self) -> String {
        let steps = self.steps();
        let ending = match (self.ending, self.lost) {
            (Some(Event::Caught), false) => format!("caught the object at step {steps}"),
            (Some(Event::Caught), true) => {
                format!("caught the object at step {steps}, after it was lost")
            }
            (Some(Event::Escaped), _) => {
                format!("object lost, robot reached the lair at step {steps}")
            }
            (_, true) => format!("object lost, lair not reached in {steps} steps"),
            (_, false) => format!("object neither caught nor lost in {steps} steps"),
        };
        let ratio = self.correct as f64 / steps.max(1) as f64;
        format!(
            "{ending}; {} of {steps} moves correct ({ratio:.4})",
            self.correct
        )
    }
}

/// Records a frozen evaluation episode for the picture.
pub(crate) fn picture<S: Strength, R: Robot<S>>(
    robot: &R,
    map: &Map,
    world: &WorldConfig,
    seed: u64,
) -> Result<WorldPicture, RobotError> {
    // The longest of the first episodes shows the most behaviour.
    const EPISODES: usize = 20;
    let mut frozen = robot.clone();
    let (mut best, mut current) = (Episode::default(), Episode::default());
    let mut episodes = 0;
    let at = |p: crate::env::woods::Position| (p.x, p.y);
    // Stops after its episodes; each lasts at most `episode_limit` cycles,
    // which WorldConfig bounds, so the paths are bounded too.
    evaluate_cycles(
        &mut frozen,
        map,
        world,
        seed,
        EPISODES as u64 * world.episode_limit as u64,
        |w, cycle| {
            let Some(cycle) = cycle else {
                current = Episode::starting((at(w.robot()), at(w.object())));
                return true;
            };
            current.robot.push(at(w.robot()));
            current.correct += cycle.judgement.whole as usize;
            if cycle.event == Event::Continue {
                current.object.push(at(w.object()));
                current.lost |= w.lost();
                return true;
            }
            // A new object has already appeared: the old one was last seen a cycle ago.
            current.ending = Some(cycle.event);
            episodes += 1;
            let next = Episode::starting((at(w.robot()), at(w.object())));
            let ended = std::mem::replace(&mut current, next);
            if ended.steps() > best.steps() {
                best = ended;
            }
            episodes < EPISODES
        },
    )?;
    Ok(WorldPicture {
        cells: map.cells(),
        outcome: best.outcome(),
        robot_path: best.robot,
        object_path: best.object,
        title: format!("longest of {EPISODES} frozen evaluation episodes"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_episode_tells_how_it_ended_and_how_many_moves_were_right() {
        let mut episode = Episode::starting(((0, 0), (5, 5)));
        episode.robot.extend([(1, 1), (2, 2), (3, 3), (4, 4)]);
        episode.correct = 3;
        let told = |ending, lost| {
            Episode {
                ending,
                lost,
                ..episode.clone()
            }
            .outcome()
        };
        assert_eq!(
            told(Some(Event::Caught), false),
            "caught the object at step 4; 3 of 4 moves correct (0.7500)"
        );
        assert!(told(Some(Event::Caught), true).contains("after it was lost"));
        assert!(told(Some(Event::Escaped), true)
            .starts_with("object lost, robot reached the lair at step 4"));
        assert!(told(Some(Event::Timeout), true)
            .starts_with("object lost, lair not reached in 4 steps"));
        assert!(told(Some(Event::Timeout), false)
            .starts_with("object neither caught nor lost in 4 steps"));
        // No cycle at all: no division by zero.
        assert!(Episode::default()
            .outcome()
            .ends_with("0 of 0 moves correct (0.0000)"));
    }
}
