//! The teacher: the correct move of the paper's robot, and of each of the
//! five systems of the hierarchy, as pure functions of the [`Percept`].
//!
//! That the percept alone fixes the correct move is the paper's "Markov
//! environment"; the world's tests check it against the world's geometry.
//! The behaviours, in priority order:
//!
//! | behaviour | when | intended move |
//! |---|---|---|
//! | escaping | `lost` | one step toward the lair |
//! | approaching | `emergency`, not `lost` | two steps toward the object |
//! | chasing | otherwise | one step toward the object |
//!
//! Avoidance then replaces a blocked intended direction by the free
//! directions closest to it in angle (both of them when tied).
//!
//! ```
//! use host_sim::env::teacher::{correct_move, intended};
//! use lcs_nostd::robot::{Direction, Move, Percept};
//!
//! // Emergency: approach the object (east) at speed 2, but east is blocked,
//! // so north-east and south-east (both 45 degrees off) are correct.
//! let (east, north_east, south_east) = (Direction::E, Direction::NE, Direction::SE);
//! let p = Percept {
//!     object: east,
//!     lair: Direction::W,
//!     obstacles: east.bit(),
//!     emergency: true,
//!     lost: false,
//! };
//! assert_eq!(intended(&p), Move { direction: east, speed: 2 });
//! let correct = correct_move(&p);
//! assert_eq!(correct.directions, north_east.bit() | south_east.bit());
//! assert!(correct.accepts(Move { direction: south_east, speed: 2 }));
//! assert!(!correct.accepts(Move { direction: east, speed: 2 }));
//! assert!(!correct.accepts(Move { direction: north_east, speed: 1 }));
//! ```

use lcs_nostd::robot::{Direction, Move, Node, NodeMap, Percept, Trace};

/// The correct move of the whole robot: any direction of a set, at one speed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct CorrectMove {
    /// Bit `d` ([`Direction::bit`]) set when direction `d` is correct (one
    /// bit, or two on a tie).
    pub directions: u8,
    /// The correct speed, 1 or 2.
    pub speed: u8,
}

impl CorrectMove {
    /// The correct move with the lowest direction number: how a trainer
    /// drives (north-west for an empty set, which no percept gives).
    pub fn first(&self) -> Move {
        Move {
            direction: Direction::lowest_in(self.directions).unwrap_or(Direction::NW),
            speed: self.speed,
        }
    }

    /// Whether `mv` is correct: its direction is in the set and its speed
    /// matches (speeds are compared as the effector codes them: 2 or more is
    /// two steps, anything else one).
    pub fn accepts(&self, mv: Move) -> bool {
        self.directions & mv.direction.bit() != 0 && (mv.speed >= 2) == (self.speed >= 2)
    }
}

/// The move the goal behaviours intend, before avoidance: escaping
/// (`lost`: one step toward the lair) beats approaching (`emergency`: two
/// steps toward the object) beats chasing (one step toward the object).
pub fn intended(p: &Percept) -> Move {
    if p.lost {
        Move {
            direction: p.lair,
            speed: 1,
        }
    } else if p.emergency {
        Move {
            direction: p.object,
            speed: 2,
        }
    } else {
        Move {
            direction: p.object,
            speed: 1,
        }
    }
}

/// The correct directions (bit [`Direction::bit`] of each) when the robot
/// intends `intended_direction`: just it when it is free; otherwise the free
/// directions closest to it in angle (offsets 1, 2, 3, then 4 steps of 45
/// degrees, both sides; the first offset with a free direction gives the
/// set, two directions when both sides are free); the intended direction
/// when all eight are blocked.
pub fn avoid_directions(p: &Percept, intended_direction: Direction) -> u8 {
    let d = intended_direction;
    if !p.blocked(d) {
        return d.bit();
    }
    for offset in 1..=Direction::COUNT / 2 {
        let mut set = 0u8;
        for candidate in [d.clockwise(offset), d.counter_clockwise(offset)] {
            if !p.blocked(candidate) {
                set |= candidate.bit();
            }
        }
        if set != 0 {
            return set;
        }
    }
    d.bit()
}

/// The correct move of the whole robot: the intended move, its direction
/// replaced by avoidance.
pub fn correct_move(p: &Percept) -> CorrectMove {
    let mv = intended(p);
    CorrectMove {
        directions: avoid_directions(p, mv.direction),
        speed: mv.speed,
    }
}

/// The free directions at the least non-zero angle from `heading` (both
/// sides on a tie); `heading` itself when no other direction is free. This
/// is the way around an obstacle ahead, whether or not there is one.
pub fn deviation_directions(p: &Percept, heading: Direction) -> u8 {
    for offset in 1..=Direction::COUNT / 2 {
        let set = [heading.clockwise(offset), heading.counter_clockwise(offset)]
            .into_iter()
            .filter(|&c| !p.blocked(c))
            .fold(0u8, |set, c| set | c.bit());
        if set != 0 {
            return set;
        }
    }
    heading.bit()
}

fn same_speed(a: Move, b: Move) -> bool {
    (a.speed >= 2) == (b.speed >= 2)
}

fn same_move(a: Move, b: Move) -> bool {
    a.direction == b.direction && same_speed(a, b)
}

/// `CHASE`'s signal: toward the object, at speed 2 exactly when the
/// emergency is heard.
pub fn chase_correct(p: &Percept, mv: Move) -> bool {
    mv.direction == p.object && (mv.speed >= 2) == p.emergency
}

/// `ESCAPE`'s signal: one step toward the lair.
pub fn escape_correct(p: &Percept, mv: Move) -> bool {
    mv.direction == p.lair && mv.speed < 2
}

/// `SELECT`'s signal: it posts the proposal of the behaviour the percept
/// calls for, `ESCAPE`'s when the object is lost and `CHASE`'s otherwise.
pub fn select_correct(p: &Percept, chase: Move, escape: Move, intended: Move) -> bool {
    same_move(intended, if p.lost { escape } else { chase })
}

/// `AVOID`'s signal: the move it posted (the move itself under the raw
/// wiring, its turn of the intended move under the engineered one) goes the
/// way around an obstacle ahead ([`deviation_directions`]) at the intended
/// speed. Under the engineered wiring the speed is the intended one by
/// construction; under the raw wiring `AVOID` posts it, and `FINAL`
/// forwards it as it is, so a right `AVOID` must post it right.
pub fn avoid_correct(p: &Percept, intended: Move, around: Move) -> bool {
    deviation_directions(p, intended.direction) & around.direction.bit() != 0
        && same_speed(around, intended)
}

/// `FINAL`'s signal: it posts `AVOID`'s move when the intended direction is
/// blocked and the intended move otherwise.
pub fn final_correct(p: &Percept, intended: Move, around: Move, action: Move) -> bool {
    let wanted = if p.blocked(intended.direction) {
        around
    } else {
        intended
    };
    same_move(action, wanted)
}

/// Each system's own signal on a cycle, judged on what the systems posted:
/// `None` for a system the controller does not have.
pub fn own_correct(p: &Percept, trace: &Trace) -> NodeMap<Option<bool>> {
    signals(p, &trace.posted)
}

/// Each system's own signal on what it would have posted exploiting
/// ([`Trace::greedy`]), the others' messages being what they posted: how
/// well it performs, free of exploration. `None` for a system without a
/// greedy answer, which counts as wrong.
pub fn greedy_correct(p: &Percept, trace: &Trace) -> NodeMap<Option<bool>> {
    NodeMap::from_fn(|node| {
        trace.posted[node]?;
        let mut posted = trace.posted;
        posted[node] = trace.greedy[node];
        Some(posted[node].is_some() && signals(p, &posted)[node] == Some(true))
    })
}

/// The signals of [`own_correct`] on the messages `posted`.
fn signals(p: &Percept, posted: &NodeMap<Option<Move>>) -> NodeMap<Option<bool>> {
    let posted = |node: Node| posted[node];
    let mut own = NodeMap::splat(None);
    own[Node::Chase] = posted(Node::Chase).map(|m| chase_correct(p, m));
    own[Node::Escape] = posted(Node::Escape).map(|m| escape_correct(p, m));
    if let (Some(chase), Some(escape), Some(intended)) = (
        posted(Node::Chase),
        posted(Node::Escape),
        posted(Node::Select),
    ) {
        own[Node::Select] = Some(select_correct(p, chase, escape, intended));
    }
    if let (Some(intended), Some(around)) = (posted(Node::Select), posted(Node::Avoid)) {
        own[Node::Avoid] = Some(avoid_correct(p, intended, around));
        own[Node::Final] =
            posted(Node::Final).map(|action| final_correct(p, intended, around, action));
    }
    own
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The direction of index `index`, 0 to 7.
    fn dir(index: u8) -> Direction {
        Direction::new(index).unwrap()
    }

    fn percept(object: u8, lair: u8, obstacles: u8, emergency: bool, lost: bool) -> Percept {
        Percept {
            object: dir(object),
            lair: dir(lair),
            obstacles,
            emergency,
            lost,
        }
    }

    fn only(d: u8) -> u8 {
        dir(d).bit()
    }

    fn go(direction: u8, speed: u8) -> Move {
        Move {
            direction: dir(direction),
            speed,
        }
    }

    #[test]
    fn chasing_is_one_step_toward_the_object() {
        let p = percept(3, 7, 0, false, false);
        assert_eq!(intended(&p), go(3, 1));
        assert_eq!(
            correct_move(&p),
            CorrectMove {
                directions: only(3),
                speed: 1
            }
        );
        assert!(chase_correct(&p, go(3, 1)));
        assert!(!chase_correct(&p, go(3, 2)));
        assert!(!chase_correct(&p, go(4, 1)));
        let (chase, escape) = (go(3, 1), go(7, 1));
        assert!(select_correct(&p, chase, escape, chase));
        assert!(!select_correct(&p, chase, escape, escape));
    }

    #[test]
    fn approaching_is_two_steps_toward_the_object() {
        let p = percept(5, 1, 0, true, false);
        assert_eq!(intended(&p), go(5, 2));
        assert!(correct_move(&p).accepts(go(5, 2)));
        assert!(!correct_move(&p).accepts(go(5, 1)));
        assert!(chase_correct(&p, go(5, 2)));
        assert!(!chase_correct(&p, go(5, 1)));
        assert!(select_correct(&p, go(5, 2), go(1, 1), go(5, 2)));
        assert!(!select_correct(&p, go(5, 2), go(1, 1), go(5, 1)));
    }

    #[test]
    fn escaping_is_one_step_toward_the_lair() {
        let p = percept(5, 1, 0, false, true);
        assert_eq!(intended(&p), go(1, 1));
        assert!(correct_move(&p).accepts(go(1, 1)));
        assert!(!correct_move(&p).accepts(go(5, 1)));
        assert!(escape_correct(&p, go(1, 1)));
        assert!(!escape_correct(&p, go(1, 2)));
        assert!(!escape_correct(&p, go(5, 1)));
        let (chase, escape) = (go(5, 1), go(1, 1));
        assert!(select_correct(&p, chase, escape, escape));
        assert!(!select_correct(&p, chase, escape, chase));
    }

    #[test]
    fn priorities_lost_beats_emergency_beats_chase() {
        // Both flags set (the world never does this, but the priority holds).
        let both = percept(2, 6, 0, true, true);
        assert_eq!(intended(&both), go(6, 1));
        let emergency = percept(2, 6, 0, true, false);
        assert_eq!(intended(&emergency), go(2, 2));
        let neither = percept(2, 6, 0, false, false);
        assert_eq!(intended(&neither), go(2, 1));
    }

    #[test]
    fn a_free_intended_direction_is_the_only_correct_one() {
        // Everything blocked but north.
        let p = percept(0, 4, !only(0), false, false);
        assert_eq!(avoid_directions(&p, dir(0)), only(0));
        // The way around is still defined: every other direction is
        // blocked, so it is straight ahead.
        assert_eq!(deviation_directions(&p, dir(0)), only(0));
        let (north, south) = (go(0, 1), go(4, 1));
        assert!(final_correct(&p, north, south, north));
        assert!(!final_correct(&p, north, south, south));
    }

    #[test]
    fn a_blocked_move_turns_to_the_closest_free_direction() {
        // East blocked, north-east blocked, south-east free: only south-east.
        let p = percept(2, 6, only(2) | only(1), false, false);
        assert_eq!(avoid_directions(&p, dir(2)), only(3));
        assert_eq!(
            correct_move(&p),
            CorrectMove {
                directions: only(3),
                speed: 1
            }
        );
        let east = go(2, 1);
        assert!(avoid_correct(&p, east, go(3, 1)));
        assert!(
            !avoid_correct(&p, east, go(3, 2)),
            "the speed must be the intended one"
        );
        assert!(!avoid_correct(&p, east, go(1, 1)));
        assert!(!avoid_correct(&p, east, go(4, 1)));
        assert!(final_correct(&p, east, go(3, 1), go(3, 1)));
        assert!(!final_correct(&p, east, go(3, 1), east));

        // North blocked along with its neighbours on both sides out to 2:
        // offset 3 gives south-east (3) and south-west (5).
        let walled = percept(
            0,
            4,
            only(0) | only(1) | only(2) | only(6) | only(7),
            true,
            false,
        );
        assert_eq!(avoid_directions(&walled, dir(0)), only(3) | only(5));
        let correct = correct_move(&walled);
        assert_eq!(correct.speed, 2);
        assert!(correct.accepts(go(3, 2)));
        assert!(correct.accepts(go(5, 2)));
        assert!(!correct.accepts(go(4, 2)));

        // Only the opposite direction free: offset 4.
        let dead_end = percept(0, 0, !only(4), false, true);
        assert_eq!(avoid_directions(&dead_end, dir(0)), only(4));
    }

    #[test]
    fn ties_accept_both_directions() {
        // West blocked while escaping west: north-west and south-west both correct.
        let p = percept(2, 6, only(6), false, true);
        let correct = correct_move(&p);
        assert_eq!(correct.directions, only(5) | only(7));
        assert!(correct.accepts(go(5, 1)));
        assert!(correct.accepts(go(7, 1)));
        assert!(avoid_correct(&p, go(6, 1), go(5, 1)) && avoid_correct(&p, go(6, 1), go(7, 1)));
        // Wrapping around north: NW blocked, N and W both 45 degrees off.
        let q = percept(7, 0, only(7), false, false);
        assert_eq!(avoid_directions(&q, dir(7)), only(0) | only(6));
    }

    #[test]
    fn all_blocked_keeps_the_intended_direction() {
        let p = percept(3, 0, 0xFF, true, false);
        assert_eq!(
            correct_move(&p),
            CorrectMove {
                directions: only(3),
                speed: 2
            }
        );
        assert!(avoid_correct(&p, go(3, 2), go(3, 2)));
        assert!(final_correct(&p, go(3, 2), go(3, 2), go(3, 2)));
    }

    #[test]
    fn the_way_around_is_the_closest_free_turn_for_every_ring() {
        for obstacles in 0..=255u8 {
            let p = percept(0, 0, obstacles, false, false);
            for d in Direction::ALL {
                let set = deviation_directions(&p, d);
                let angle = |c: Direction| c.steps_from(d);
                let best = Direction::ALL
                    .into_iter()
                    .filter(|&c| c != d && !p.blocked(c))
                    .map(angle)
                    .min();
                for c in Direction::ALL {
                    let expected = match best {
                        Some(b) => c != d && !p.blocked(c) && angle(c) == b,
                        None => c == d,
                    };
                    assert_eq!(
                        set & c.bit() != 0,
                        expected,
                        "ring {obstacles:08b}, d {d:?}"
                    );
                }
                // When the way ahead is blocked, avoidance and the way around agree.
                if p.blocked(d) {
                    assert_eq!(set, avoid_directions(&p, d));
                }
            }
        }
    }

    #[test]
    fn a_perfect_hierarchy_makes_the_correct_move() {
        // Every system right by its own signal gives the whole correct move.
        for bits in 0..=u16::MAX as u32 {
            let p = Percept::from_message(lcs_nostd::Message::new(bits, 16).unwrap()).unwrap();
            if p.emergency && p.lost {
                continue;
            }
            let chase = Move {
                direction: p.object,
                speed: if p.emergency { 2 } else { 1 },
            };
            let escape = Move {
                direction: p.lair,
                speed: 1,
            };
            let intended = if p.lost { escape } else { chase };
            let around = Move {
                direction: Direction::lowest_in(deviation_directions(&p, intended.direction))
                    .unwrap(),
                speed: intended.speed,
            };
            let action = if p.blocked(intended.direction) {
                around
            } else {
                intended
            };
            let trace = Trace {
                posted: NodeMap::new([
                    Some(chase),
                    Some(escape),
                    Some(around),
                    Some(intended),
                    Some(action),
                ]),
                action,
                ..Trace::default()
            };
            assert_eq!(own_correct(&p, &trace), NodeMap::splat(Some(true)), "{p:?}");
            assert!(correct_move(&p).accepts(action), "{p:?}");
        }
    }

    #[test]
    fn every_move_avoid_is_right_by_is_right_where_final_forwards_it() {
        // Under the raw wiring FINAL forwards AVOID's move as it is when the
        // intended direction is blocked: any move AVOID's signal accepts
        // must then be a correct move of the whole robot, speed included.
        let moves: Vec<Move> = Direction::ALL
            .into_iter()
            .flat_map(|d| [go(d.index(), 1), go(d.index(), 2)])
            .collect();
        for bits in 0..=u16::MAX as u32 {
            let p = Percept::from_message(lcs_nostd::Message::new(bits, 16).unwrap()).unwrap();
            let intended = intended(&p);
            if !p.blocked(intended.direction) {
                continue;
            }
            for &around in &moves {
                if avoid_correct(&p, intended, around) {
                    assert!(correct_move(&p).accepts(around), "{p:?} {around:?}");
                }
            }
        }
    }

    /// FNV-1a over `bytes`.
    fn fnv(hash: u64, bytes: &[u8]) -> u64 {
        bytes.iter().fold(hash, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        })
    }

    /// The teacher's verdicts over all 2^16 detector messages, pinned to
    /// their values before the raw wiring: the correct move, the intended
    /// move and the way around for every heading (what `own_correct`
    /// judges AVOID by). A change of wiring must not change the task.
    #[test]
    fn the_teachers_answers_over_every_percept_are_pinned() {
        let (mut moves, mut parts) = (0xcbf2_9ce4_8422_2325u64, 0xcbf2_9ce4_8422_2325u64);
        for bits in 0..=u16::MAX as u32 {
            let p = Percept::from_message(lcs_nostd::Message::new(bits, 16).unwrap()).unwrap();
            let correct = correct_move(&p);
            moves = fnv(moves, &[correct.directions, correct.speed]);
            let intended = intended(&p);
            parts = fnv(parts, &[intended.direction.index(), intended.speed]);
            for d in Direction::ALL {
                parts = fnv(
                    parts,
                    &[deviation_directions(&p, d), avoid_directions(&p, d)],
                );
            }
        }
        assert_eq!(
            (moves, parts),
            (0x508e_9e51_0eb2_cb65, 0x6e93_9a0f_19f2_f1a5),
            "correct_move {moves:#018x}, the others {parts:#018x}"
        );
    }

    #[test]
    fn avoidance_is_angle_closest_for_every_ring() {
        for obstacles in 0..=255u8 {
            let p = percept(0, 0, obstacles, false, false);
            for d in Direction::ALL {
                let set = avoid_directions(&p, d);
                assert_ne!(set, 0);
                let angle = |c: Direction| c.steps_from(d);
                let best = Direction::ALL
                    .into_iter()
                    .filter(|&c| !p.blocked(c))
                    .map(angle)
                    .min();
                for c in Direction::ALL {
                    let expected = match best {
                        Some(b) => !p.blocked(c) && angle(c) == b,
                        None => c == d,
                    };
                    assert_eq!(
                        set & c.bit() != 0,
                        expected,
                        "ring {obstacles:08b}, d {d:?}"
                    );
                }
            }
        }
    }
}
