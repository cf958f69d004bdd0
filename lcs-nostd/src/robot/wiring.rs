//! The hierarchy's wiring: which messages each system's list holds, and how
//! they are laid out.
//!
//! Every system posts a *move message*: direction (3 bits, most significant
//! first) and speed (1 bit, set for two steps), as the effectors read it. On a
//! list that holds messages of several sources, each message is its payload
//! followed by a 3-bit *tag* naming the poster ([`Source`]: 0 for the
//! detectors, a system's [`Node`] index plus one), so a condition
//! can ask for a source and a winner's bid can be paid to it. Payloads come
//! first so that a pass-through `#` in an action copies payload bits.
//!
//! | system | its list (in order) | payload bits |
//! |---|---|---|
//! | `CHASE` | detectors: object bearing, emergency (or all 16 bits) | 4 (16) |
//! | `ESCAPE` | detectors: lair bearing (or all 16 bits) | 3 (16) |
//! | `SELECT` | `CHASE`'s move, `ESCAPE`'s move, detectors: emergency, lost | 4 |
//! | `AVOID` | detectors: the obstacle ring facing `SELECT`'s move (or all 16 bits facing it) | 8 (16) |
//! | `FINAL` | `SELECT`'s move, `AVOID`'s move, detectors: the intended direction blocked | 4 |
//!
//! "Facing it": `AVOID`'s detector message is taken in the frame of the
//! intended move `SELECT` posted (bearings and ring rotated so that 0 is
//! straight ahead), and its action is a turn (3 bits, clockwise in 45-degree
//! steps) of that move: its output interface posts the intended move turned,
//! at the intended speed. So one rule ("half right free: turn half right")
//! serves every heading. The detector message is the only one on its list,
//! so it needs no tag.
//!
//! ```
//! use lcs_nostd::robot::{Direction, Move, Node, Source, tagged, source_of};
//!
//! let chase = Move { direction: Direction::E, speed: 2 }.to_message();
//! let on_list = tagged(chase.bits(), 4, Source::System(Node::Chase));
//! assert_eq!(on_list.to_string(), "0101001");
//! assert_eq!(source_of(on_list, 4), Some(Source::System(Node::Chase)));
//! ```

use super::controller::Inputs;
use super::direction::Direction;
use super::node::{Node, NodeMap};
use super::percept::{field, number, Move, Percept, MOVE_BITS, PERCEPT_BITS};
use crate::classifier::Shape;
use crate::error::Error;
use crate::message::{Message, MessageList};

/// Bits of a tag.
pub const TAG_BITS: u8 = 3;

/// The widest condition or action of any system, under either inputs:
/// level 1 reading all of the percept.
pub const WIDEST_BITS: u8 = PERCEPT_BITS;

/// Who posted a message, as its tag names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Source {
    /// The detectors (tag 0): an environment message, which has no supplier.
    Detectors,
    /// A system (tag: its node index plus one), the supplier its consumer
    /// pays. `CHASE`, `ESCAPE`, `AVOID` and `SELECT` post on lists; `FINAL`
    /// posts to the effectors only.
    System(Node),
}

impl Source {
    /// The source's tag.
    fn tag(self) -> u32 {
        match self {
            Source::Detectors => 0,
            Source::System(node) => node as u32 + 1,
        }
    }
}

/// A payload of `payload_bits` bits followed by `source`'s tag.
pub fn tagged(payload: u32, payload_bits: u8, source: Source) -> Message {
    let tag = number(source.tag(), TAG_BITS).bits();
    let width = payload_bits + TAG_BITS;
    let payload = payload & crate::message::mask(payload_bits);
    Message::raw(payload | tag << payload_bits, width)
}

/// The source a tagged message names; `None` for a tag no source has (6 and 7).
pub fn source_of(message: Message, payload_bits: u8) -> Option<Source> {
    match field(message, payload_bits, TAG_BITS) {
        0 => Some(Source::Detectors),
        tag => Node::from_index(usize::from(tag) - 1).map(Source::System),
    }
}

/// Payload width of the coordinators' lists: one move.
pub(crate) const COORDINATOR_PAYLOAD: u8 = MOVE_BITS;

/// Bits of `AVOID`'s action: a turn.
pub const TURN_BITS: u8 = 3;

/// The five systems' shapes for `inputs`.
///
/// # Errors
///
/// None in practice: every width is a constant within range; the `Result`
/// passes on [`Shape::new`]'s check.
pub fn shapes(inputs: Inputs) -> Result<NodeMap<Shape>, Error> {
    let coordinator = Shape::forwarding(2, COORDINATOR_PAYLOAD + TAG_BITS, MOVE_BITS)?;
    let [chase, escape, avoid] = match inputs {
        Inputs::Needed => [4, 3, 8],
        Inputs::Full => [PERCEPT_BITS; 3],
    };
    Ok(NodeMap::new([
        Shape::new(chase, MOVE_BITS)?,
        Shape::new(escape, MOVE_BITS)?,
        Shape::new(avoid, TURN_BITS)?,
        coordinator,
        coordinator,
    ]))
}

/// Whether `node`'s shape is `shape` when level 1 reads `inputs`.
pub fn fits(inputs: Inputs, node: Node, shape: Shape) -> bool {
    shapes(inputs).is_ok_and(|s| s[node] == shape)
}

/// The level-1 inputs under which `node`'s shape is `shape` (`Needed`
/// first, for a node whose shape both give).
pub fn inputs_for(node: Node, shape: Shape) -> Option<Inputs> {
    [Inputs::Needed, Inputs::Full]
        .into_iter()
        .find(|&inputs| fits(inputs, node, shape))
}

/// The order a cycle runs the systems in: each after the systems whose
/// messages its list holds.
pub const CYCLE_ORDER: [Node; 5] = [
    Node::Chase,
    Node::Escape,
    Node::Select,
    Node::Avoid,
    Node::Final,
];

/// The order the bucket brigade settles a cycle in: every consumer before
/// its suppliers, so what it pays them is in their income when they settle.
pub const SETTLE_ORDER: [Node; 5] = [
    Node::Final,
    Node::Select,
    Node::Avoid,
    Node::Escape,
    Node::Chase,
];

/// The most messages on one system's list (a coordinator's three).
pub const MAX_LIST: usize = 3;

/// Who posted each entry of a list: the systems a winner's bid shares go
/// to. Detector messages have none. Each entry is its poster's tag (0 for
/// the detectors), so a list of no supplier is all zero bytes and a vacant
/// hierarchy stays in `.bss`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Suppliers([u8; MAX_LIST]);

impl Suppliers {
    /// No supplier: a list of detector messages.
    pub const NONE: Suppliers = Suppliers([0; MAX_LIST]);

    /// The supplier of entry `index`.
    pub fn get(&self, index: usize) -> Option<Node> {
        let tag = *self.0.get(index)?;
        Node::from_index(usize::from(tag).checked_sub(1)?)
    }

    /// Bit `i` set when entry `i` has a supplier (a system posted it).
    pub fn mask(&self) -> u32 {
        self.0
            .iter()
            .enumerate()
            .fold(0, |mask, (i, &tag)| mask | ((tag != 0) as u32) << i)
    }
}

/// The systems whose moves `node`'s list holds, in list order (after them
/// come the detector bits); none for a level-1 system.
pub const fn suppliers_of(node: Node) -> &'static [Node] {
    match node {
        Node::Select => &[Node::Chase, Node::Escape],
        Node::Final => &[Node::Select, Node::Avoid],
        Node::Chase | Node::Escape | Node::Avoid => &[],
    }
}

/// `node`'s message list this cycle and who supplied each entry, from the
/// percept and what the systems before it in [`CYCLE_ORDER`] `posted` (a
/// system not yet run reads as the zero move).
pub fn list(
    node: Node,
    percept: &Percept,
    inputs: Inputs,
    posted: &NodeMap<Option<Move>>,
) -> (MessageList<MAX_LIST>, Suppliers) {
    let move_of = |node: Node| posted[node].unwrap_or_default();
    let detectors = |message| (MessageList::single(message), Suppliers::NONE);
    match node {
        Node::Chase => detectors(chase_view(percept, inputs)),
        Node::Escape => detectors(escape_view(percept, inputs)),
        Node::Avoid => detectors(avoid_view(percept, move_of(Node::Select), inputs)),
        Node::Select => select_list(percept, move_of(Node::Chase), move_of(Node::Escape)),
        Node::Final => final_list(percept, move_of(Node::Select), move_of(Node::Avoid)),
    }
}

/// `CHASE`'s detector message: object bearing and emergency, or all 16 bits.
pub fn chase_view(percept: &Percept, inputs: Inputs) -> Message {
    match inputs {
        Inputs::Needed => number(
            (percept.object.index() as u32) << 1 | percept.emergency as u32,
            4,
        ),
        Inputs::Full => percept.to_message(),
    }
}

/// `ESCAPE`'s detector message: lair bearing, or all 16 bits.
pub fn escape_view(percept: &Percept, inputs: Inputs) -> Message {
    match inputs {
        Inputs::Needed => number(percept.lair.index() as u32, 3),
        Inputs::Full => percept.to_message(),
    }
}

/// `SELECT`'s list: the two goal behaviours' moves and the emergency and
/// lost detector bits.
pub fn select_list(
    percept: &Percept,
    chase: Move,
    escape: Move,
) -> (MessageList<MAX_LIST>, Suppliers) {
    let flags = number((percept.emergency as u32) << 1 | percept.lost as u32, 2).bits();
    coordinator_list([
        (chase.to_message().bits(), Source::System(Node::Chase)),
        (escape.to_message().bits(), Source::System(Node::Escape)),
        (flags, Source::Detectors),
    ])
}

/// A coordinator's list: three payloads, each tagged with its poster.
fn coordinator_list(entries: [(u32, Source); MAX_LIST]) -> (MessageList<MAX_LIST>, Suppliers) {
    let mut list = MessageList::new();
    for (payload, source) in entries {
        // Three messages into a list of three.
        let _ = list.post(tagged(payload, COORDINATOR_PAYLOAD, source));
    }
    (
        list,
        Suppliers(entries.map(|(_, source)| source.tag() as u8)),
    )
}

/// The obstacle ring seen from `heading`: bit `k` set when direction
/// `heading.clockwise(k)` is blocked, so bit 0 is straight ahead.
pub fn ahead_ring(obstacles: u8, heading: Direction) -> u8 {
    obstacles.rotate_right(heading.index() as u32)
}

/// The percept in the frame of `heading`: bearings and ring rotated so that
/// [`Direction::N`] is `heading`.
pub fn facing(percept: &Percept, heading: Direction) -> Percept {
    let turn = |d: Direction| d.counter_clockwise(heading.index());
    Percept {
        object: turn(percept.object),
        lair: turn(percept.lair),
        obstacles: ahead_ring(percept.obstacles, heading),
        ..*percept
    }
}

/// `AVOID`'s detector message, facing the intended move `SELECT` posted:
/// the ring (position 0 straight ahead, then clockwise), or the whole percept.
pub fn avoid_view(percept: &Percept, intended: Move, inputs: Inputs) -> Message {
    match inputs {
        Inputs::Needed => Message::raw(ahead_ring(percept.obstacles, intended.direction) as u32, 8),
        Inputs::Full => facing(percept, intended.direction).to_message(),
    }
}

/// What `AVOID`'s output interface posts for its action, a turn (clockwise
/// in 45-degree steps): the intended move turned, at the intended speed.
pub fn avoid_move(action: Message, intended: Move) -> Move {
    let turn = field(action, 0, TURN_BITS);
    Move {
        direction: intended.direction.clockwise(turn),
        speed: intended.speed,
    }
}

/// `FINAL`'s list: the intended move, `AVOID`'s move, and whether the
/// intended direction is blocked.
pub fn final_list(
    percept: &Percept,
    intended: Move,
    avoid: Move,
) -> (MessageList<MAX_LIST>, Suppliers) {
    let blocked = number(percept.blocked(intended.direction) as u32, 1).bits();
    coordinator_list([
        (intended.to_message().bits(), Source::System(Node::Select)),
        (avoid.to_message().bits(), Source::System(Node::Avoid)),
        (blocked, Source::Detectors),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn percept() -> Percept {
        Percept {
            object: Direction::SE,
            lair: Direction::W,
            obstacles: 0b0000_0110,
            emergency: true,
            lost: false,
        }
    }

    #[test]
    fn every_list_holds_the_shape_of_its_system() {
        for inputs in [Inputs::Needed, Inputs::Full] {
            let shapes = shapes(inputs).unwrap();
            let p = percept();
            let m = Move {
                direction: Direction::NE,
                speed: 2,
            };
            let posted = NodeMap::splat(Some(m));
            for node in Node::ALL {
                let (list, _) = list(node, &p, inputs, &posted);
                assert!(!list.is_empty(), "{node:?}");
                let bits = shapes[node].condition_bits();
                assert!(list.iter().all(|x| x.len() == bits), "{node:?}");
            }
        }
    }

    #[test]
    fn each_system_runs_after_and_settles_before_its_suppliers() {
        let place = |order: &[Node; 5], node| order.iter().position(|&n| n == node);
        for node in Node::ALL {
            let (list, suppliers) = list(node, &percept(), Inputs::Needed, &NodeMap::default());
            for index in 0..list.len() {
                let Some(supplier) = suppliers.get(index) else {
                    continue;
                };
                assert_eq!(suppliers_of(node).get(index), Some(&supplier));
                assert!(place(&CYCLE_ORDER, supplier) < place(&CYCLE_ORDER, node));
                assert!(place(&SETTLE_ORDER, supplier) > place(&SETTLE_ORDER, node));
                // The tag on the list names the same poster.
                let tag = source_of(list.as_slice()[index], COORDINATOR_PAYLOAD);
                assert_eq!(tag, Some(Source::System(supplier)));
            }
            let supplied = (0..list.len()).filter(|&i| suppliers.get(i).is_some());
            assert_eq!(supplied.count(), suppliers_of(node).len(), "{node:?}");
        }
        for order in [CYCLE_ORDER, SETTLE_ORDER] {
            assert!(Node::ALL.iter().all(|&n| place(&order, n).is_some()));
        }
    }

    #[test]
    fn no_shape_is_wider_than_widest_bits() {
        for inputs in [Inputs::Needed, Inputs::Full] {
            for shape in shapes(inputs).unwrap().into_values() {
                assert!(shape.condition_bits() <= WIDEST_BITS, "{shape:?}");
                assert!(shape.action_bits() <= WIDEST_BITS, "{shape:?}");
            }
        }
    }

    #[test]
    fn tags_name_the_poster() {
        let p = percept();
        let m = Move::default();
        let sources: Vec<_> = select_list(&p, m, m)
            .0
            .iter()
            .map(|x| source_of(*x, 4).unwrap())
            .collect();
        let system = Source::System;
        assert_eq!(
            sources,
            [system(Node::Chase), system(Node::Escape), Source::Detectors]
        );
        let sources: Vec<_> = final_list(&p, m, m)
            .0
            .iter()
            .map(|x| source_of(*x, 4).unwrap())
            .collect();
        assert_eq!(
            sources,
            [system(Node::Select), system(Node::Avoid), Source::Detectors]
        );
        for source in [Source::Detectors].into_iter().chain(Node::ALL.map(system)) {
            assert_eq!(source_of(tagged(0b1010, 4, source), 4), Some(source));
        }
        // Tags 6 and 7 (bits 4-6, most significant first) name no source.
        assert_eq!(source_of(Message::new(0b011_0000, 7).unwrap(), 4), None);
        assert_eq!(source_of(Message::new(0b111_0000, 7).unwrap(), 4), None);
    }

    #[test]
    fn avoid_sees_the_ring_facing_the_intended_move() {
        // Blocked: NE (1) and E (2). Heading east: ahead and 45 degrees left.
        let p = percept();
        let east = Move {
            direction: Direction::E,
            speed: 1,
        };
        let ring = avoid_view(&p, east, Inputs::Needed);
        assert_eq!(ring.to_string(), "10000001");
        // A turn of +1 from east is south-east, at the intended speed.
        let turn = Message::from_str_bits("001").unwrap();
        assert_eq!(
            avoid_move(turn, east),
            Move {
                direction: Direction::SE,
                speed: 1
            }
        );
        let faced = facing(&p, Direction::E);
        assert_eq!((faced.object, faced.lair), (Direction::NE, Direction::S));
        assert_eq!(ahead_ring(0b0000_0100, Direction::NW), 0b0000_1000);
    }

    #[test]
    fn final_reads_whether_the_intended_direction_is_blocked() {
        let p = percept();
        let go = |direction| Move {
            direction,
            speed: 1,
        };
        let (east, south_east) = (go(Direction::E), go(Direction::SE));
        assert!(final_list(&p, east, south_east).0.as_slice()[2].bit(0));
        assert!(!final_list(&p, south_east, south_east).0.as_slice()[2].bit(0));
    }
}
