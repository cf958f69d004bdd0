//! Fixed policies that drive the robot themselves: the baselines the
//! learned controller's task figures stand beside
//! ([`crate::train::baseline`]).
//!
//! - [`TeacherPolicy`]: the teacher's correct move (the lowest correct
//!   direction), what the ratio rewards;
//! - [`Toward`]: one step toward the object's bearing, whatever else the
//!   detectors say;
//! - [`Pursuer`]: the teacher's target and speed, but the move that ends
//!   nearest the target along shortest paths on the map instead of the
//!   bearing: it sees the whole map, which the robot does not;
//! - [`RandomPolicy`]: a random direction and speed, seeded.

use crate::env::teacher;
use crate::env::world::World;
use lcs_nostd::robot::{Direction, Move, Percept};
use lcs_nostd::Xoshiro128;

/// Something that moves the robot, one cycle at a time.
pub trait Policy {
    /// The move for this cycle; `percept` is `world.percept()`.
    fn act(&mut self, world: &World, percept: &Percept) -> Move;
}

/// The teacher's correct move, its lowest correct direction.
#[derive(Clone, Copy, Debug, Default)]
pub struct TeacherPolicy;

impl Policy for TeacherPolicy {
    fn act(&mut self, _: &World, percept: &Percept) -> Move {
        teacher::correct_move(percept).first()
    }
}

/// One step toward the object's bearing, ignoring obstacles, the emergency
/// and a lost object.
#[derive(Clone, Copy, Debug, Default)]
pub struct Toward;

impl Policy for Toward {
    fn act(&mut self, _: &World, percept: &Percept) -> Move {
        Move {
            direction: percept.object,
            speed: 1,
        }
    }
}

/// The teacher's intention (the lair once the object is lost, the object
/// otherwise; two steps while the emergency is heard, one otherwise),
/// reached along shortest 8-neighbour paths on the map
/// ([`crate::env::world::Map::path_move`]: the move that ends nearest the
/// target by path, ties to the teacher's direction) instead of the bearing.
#[derive(Clone, Copy, Debug, Default)]
pub struct Pursuer;

impl Policy for Pursuer {
    fn act(&mut self, world: &World, percept: &Percept) -> Move {
        let intended = teacher::intended(percept);
        let target = match percept.lost {
            true => world.lair(),
            false => world.object(),
        };
        Move {
            direction: world
                .map()
                .path_move(world.robot(), target, intended.speed, intended.direction)
                .unwrap_or(intended.direction),
            speed: intended.speed,
        }
    }
}

/// A random move: any direction, one or two steps, uniformly.
#[derive(Clone, Debug)]
pub struct RandomPolicy(pub Xoshiro128);

impl Policy for RandomPolicy {
    fn act(&mut self, _: &World, _: &Percept) -> Move {
        random_move(&mut self.0)
    }
}

/// A direction and a speed of 1 or 2, uniformly from `rng` (the direction
/// drawn first): the random policy's move, and the trainer's random one.
pub fn random_move(rng: &mut Xoshiro128) -> Move {
    let direction = Direction::wrapping(rng.below(Direction::COUNT.into()) as u8);
    Move {
        direction,
        speed: 1 + rng.below(2) as u8,
    }
}
