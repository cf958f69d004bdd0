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
//! Under both [`Wiring`]s:
//!
//! | system | its list (in order) | payload bits |
//! |---|---|---|
//! | `CHASE` | detectors: object bearing, emergency (or all 16 bits) | 4 (16) |
//! | `ESCAPE` | detectors: lair bearing (or all 16 bits) | 3 (16) |
//! | `SELECT` | `CHASE`'s move, `ESCAPE`'s move, detectors: emergency, lost | 4 |
//!
//! Under [`Wiring::Raw`] (the default) every entry is a verbatim slice of
//! the detector message ([`Percept::to_message`]) or a verbatim post, and
//! `AVOID`'s action is the move it posts (4 bits, world directions):
//!
//! | system | its list (in order) | payload bits |
//! |---|---|---|
//! | `AVOID` | detectors: the obstacle ring, bits 6-13 (or all 16 bits); `SELECT`'s move | 8 (16) |
//! | `FINAL` | `SELECT`'s move, `AVOID`'s move, detectors: the obstacle ring, bits 6-13 | 8 |
//!
//! A 4-bit move fills the first 4 bits of an 8-bit payload (the rest 0).
//!
//! Under [`Wiring::Engineered`] (the ablation):
//!
//! | system | its list (in order) | payload bits |
//! |---|---|---|
//! | `AVOID` | detectors: the obstacle ring facing `SELECT`'s move (or all 16 bits facing it) | 8 (16) |
//! | `FINAL` | `SELECT`'s move, `AVOID`'s move, detectors: the intended direction blocked | 4 |
//!
//! Under [`Params::memory`](crate::Params::memory) (either wiring) the
//! coordinators' lists, `SELECT`'s and `FINAL`'s, end with a fourth entry:
//! the move the coordinator posted itself the cycle before (the zero move
//! at an episode's start), tagged as its own ([`remembering`]).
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

use super::controller::{Inputs, Wiring};
use super::direction::Direction;
use super::node::{Node, NodeMap};
use super::percept::{field, number, Move, Percept, MOVE_BITS, PERCEPT_BITS};
use crate::classifier::Shape;
use crate::error::Error;
use crate::message::{Message, MessageList};

/// Bits of a tag.
pub const TAG_BITS: u8 = 3;

/// The widest condition or action of any system, under either inputs and
/// either wiring: `AVOID` reading all of the percept, tagged, beside
/// `SELECT`'s move (raw wiring).
pub const WIDEST_BITS: u8 = PERCEPT_BITS + TAG_BITS;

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

/// Payload width of `FINAL`'s list under the raw wiring: the obstacle ring
/// (a move fills its first 4 bits).
pub const RAW_FINAL_PAYLOAD: u8 = 8;

/// Payload width of `AVOID`'s list under the raw wiring: its detector
/// slice (a move fills its first 4 bits).
pub const fn raw_avoid_payload(inputs: Inputs) -> u8 {
    match inputs {
        Inputs::Needed => 8,
        Inputs::Full => PERCEPT_BITS,
    }
}

/// The five systems' shapes for `inputs` and `wiring`.
///
/// # Errors
///
/// None in practice: every width is a constant within range; the `Result`
/// passes on [`Shape::new`]'s check.
pub fn shapes(inputs: Inputs, wiring: Wiring) -> Result<NodeMap<Shape>, Error> {
    let coordinator = Shape::forwarding(2, COORDINATOR_PAYLOAD + TAG_BITS, MOVE_BITS)?;
    let [chase, escape, avoid] = match inputs {
        Inputs::Needed => [4, 3, 8],
        Inputs::Full => [PERCEPT_BITS; 3],
    };
    let (avoid, last) = match wiring {
        Wiring::Engineered => (Shape::new(avoid, TURN_BITS)?, coordinator),
        Wiring::Raw => (
            Shape::with_conditions(2, raw_avoid_payload(inputs) + TAG_BITS, MOVE_BITS)?,
            Shape::forwarding(2, RAW_FINAL_PAYLOAD + TAG_BITS, MOVE_BITS)?,
        ),
    };
    Ok(NodeMap::new([
        Shape::new(chase, MOVE_BITS)?,
        Shape::new(escape, MOVE_BITS)?,
        avoid,
        coordinator,
        last,
    ]))
}

/// Whether `node`'s shape is `shape` when level 1 reads `inputs` under `wiring`.
pub fn fits(inputs: Inputs, wiring: Wiring, node: Node, shape: Shape) -> bool {
    shapes(inputs, wiring).is_ok_and(|s| s[node] == shape)
}

/// Every (inputs, wiring) a hierarchy can be built for, in the order
/// [`inputs_for`] and [`wiring_for`] prefer them.
pub const LAYOUTS: [(Inputs, Wiring); 4] = [
    (Inputs::Needed, Wiring::Raw),
    (Inputs::Needed, Wiring::Engineered),
    (Inputs::Full, Wiring::Raw),
    (Inputs::Full, Wiring::Engineered),
];

/// The level-1 inputs under which `node`'s shape is `shape` under some
/// wiring (`Needed` first, for a node whose shape both give).
pub fn inputs_for(node: Node, shape: Shape) -> Option<Inputs> {
    LAYOUTS
        .into_iter()
        .find(|&(inputs, wiring)| fits(inputs, wiring, node, shape))
        .map(|(inputs, _)| inputs)
}

/// The wiring under which `node`'s shape is `shape` for some inputs (`Raw`
/// first, for a node whose shape both give: `AVOID`'s and `FINAL`'s tell
/// the wirings apart).
pub fn wiring_for(node: Node, shape: Shape) -> Option<Wiring> {
    Wiring::ALL.into_iter().find(|&wiring| {
        [Inputs::Needed, Inputs::Full]
            .into_iter()
            .any(|inputs| fits(inputs, wiring, node, shape))
    })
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
/// The reverse of [`CYCLE_ORDER`], so it holds for either wiring (under the
/// raw one `AVOID` consumes `SELECT`'s move).
pub const SETTLE_ORDER: [Node; 5] = [
    Node::Final,
    Node::Avoid,
    Node::Select,
    Node::Escape,
    Node::Chase,
];

/// The most messages on one system's list: a coordinator's three, and its
/// own previous post with [`Params::memory`](crate::Params::memory).
pub const MAX_LIST: usize = 4;

/// Whether `node` is a coordinator, whose list holds its own previous post
/// under [`Params::memory`](crate::Params::memory) (`SELECT` and `FINAL`).
pub const fn remembers(node: Node) -> bool {
    matches!(node, Node::Select | Node::Final)
}

/// `listed` with `node`'s own `previous` post appended, tagged as
/// `node`'s, in the payload width of the list's entries (internal state:
/// the move it posted the cycle before, the zero move at an episode's
/// start). Its supplier is `node` itself, the cycle before, whom the
/// brigade pays across the cycle. A list already full, or untagged, is
/// returned as it is.
pub fn remembering(
    (mut list, mut suppliers): (MessageList<MAX_LIST>, Suppliers),
    node: Node,
    previous: Message,
) -> (MessageList<MAX_LIST>, Suppliers) {
    let at = list.len();
    let payload_bits = list
        .as_slice()
        .first()
        .and_then(|entry| entry.len().checked_sub(TAG_BITS));
    if let Some(payload_bits) = payload_bits.filter(|_| at < MAX_LIST) {
        let source = Source::System(node);
        if list
            .post(tagged(previous.bits(), payload_bits, source))
            .is_ok()
        {
            suppliers.0[at] = source.tag() as u8;
        }
    }
    (list, suppliers)
}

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

/// The systems whose moves `node`'s list holds under `wiring`, in list
/// order (the detector entries aside); none for `CHASE` and `ESCAPE`, and
/// for `AVOID` under the engineered wiring.
pub const fn suppliers_of(node: Node, wiring: Wiring) -> &'static [Node] {
    match (node, wiring) {
        (Node::Select, _) => &[Node::Chase, Node::Escape],
        (Node::Final, _) => &[Node::Select, Node::Avoid],
        (Node::Avoid, Wiring::Raw) => &[Node::Select],
        (Node::Chase | Node::Escape, _) | (Node::Avoid, Wiring::Engineered) => &[],
    }
}

/// `node`'s message list this cycle and who supplied each entry, from the
/// percept and what the systems before it in [`CYCLE_ORDER`] `posted` (a
/// system not yet run reads as the zero move).
pub fn list(
    node: Node,
    percept: &Percept,
    inputs: Inputs,
    wiring: Wiring,
    posted: &NodeMap<Option<Move>>,
) -> (MessageList<MAX_LIST>, Suppliers) {
    let move_of = |node: Node| posted[node].unwrap_or_default();
    let detectors = |message| (MessageList::single(message), Suppliers::NONE);
    match node {
        Node::Chase => detectors(chase_view(percept, inputs)),
        Node::Escape => detectors(escape_view(percept, inputs)),
        Node::Avoid => avoid_list(percept, inputs, wiring, move_of(Node::Select)),
        Node::Select => select_list(percept, move_of(Node::Chase), move_of(Node::Escape)),
        Node::Final => final_list_for(wiring, percept, move_of(Node::Select), move_of(Node::Avoid)),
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
fn coordinator_list(entries: [(u32, Source); 3]) -> (MessageList<MAX_LIST>, Suppliers) {
    tagged_list(&entries, COORDINATOR_PAYLOAD)
}

/// A list of payloads of `payload_bits` (at most [`MAX_LIST`] of them),
/// each tagged with its poster.
fn tagged_list(entries: &[(u32, Source)], payload_bits: u8) -> (MessageList<MAX_LIST>, Suppliers) {
    let mut list = MessageList::new();
    let mut suppliers = Suppliers::NONE;
    for (i, &(payload, source)) in entries.iter().take(MAX_LIST).enumerate() {
        // At most MAX_LIST messages into a list of MAX_LIST.
        let _ = list.post(tagged(payload, payload_bits, source));
        suppliers.0[i] = source.tag() as u8;
    }
    (list, suppliers)
}

/// `AVOID`'s list under `wiring`: the engineered wiring's one detector
/// message facing the intended move ([`avoid_view`]), or the raw wiring's
/// two tagged entries ([`raw_avoid_list`]).
pub fn avoid_list(
    percept: &Percept,
    inputs: Inputs,
    wiring: Wiring,
    intended: Move,
) -> (MessageList<MAX_LIST>, Suppliers) {
    match wiring {
        Wiring::Engineered => (
            MessageList::single(avoid_view(percept, intended, inputs)),
            Suppliers::NONE,
        ),
        Wiring::Raw => raw_avoid_list(percept, inputs, intended),
    }
}

/// The obstacle ring as the detector message holds it (bits 6-13, bit `d`
/// for direction `d`, world frame): an 8-bit slice of
/// [`Percept::to_message`]. The detector message puts the ring there bit
/// for bit as [`Percept::obstacles`] holds it (`Direction::bit`), so the
/// slice is read from the field, without encoding the whole message
/// (`raw_lists_hold_only_detector_slices_and_posts` checks it against the
/// message).
pub fn raw_ring(percept: &Percept) -> u32 {
    u32::from(percept.obstacles)
}

/// `AVOID`'s list under the raw wiring: the detectors' obstacle ring
/// verbatim (`Inputs::Full`: the whole detector message), then `SELECT`'s
/// move verbatim, each tagged with its poster.
pub fn raw_avoid_list(
    percept: &Percept,
    inputs: Inputs,
    intended: Move,
) -> (MessageList<MAX_LIST>, Suppliers) {
    let detectors = match inputs {
        Inputs::Needed => raw_ring(percept),
        Inputs::Full => percept.to_message().bits(),
    };
    tagged_list(
        &[
            (detectors, Source::Detectors),
            (intended.to_message().bits(), Source::System(Node::Select)),
        ],
        raw_avoid_payload(inputs),
    )
}

/// `FINAL`'s list under `wiring`: [`final_list`] (engineered) or
/// [`raw_final_list`].
pub fn final_list_for(
    wiring: Wiring,
    percept: &Percept,
    intended: Move,
    avoid: Move,
) -> (MessageList<MAX_LIST>, Suppliers) {
    match wiring {
        Wiring::Engineered => final_list(percept, intended, avoid),
        Wiring::Raw => raw_final_list(percept, intended, avoid),
    }
}

/// `FINAL`'s list under the raw wiring: `SELECT`'s move, `AVOID`'s move and
/// the detectors' obstacle ring, each verbatim and tagged, in 8-bit payloads.
pub fn raw_final_list(
    percept: &Percept,
    intended: Move,
    avoid: Move,
) -> (MessageList<MAX_LIST>, Suppliers) {
    tagged_list(
        &[
            (intended.to_message().bits(), Source::System(Node::Select)),
            (avoid.to_message().bits(), Source::System(Node::Avoid)),
            (raw_ring(percept), Source::Detectors),
        ],
        RAW_FINAL_PAYLOAD,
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

/// What `AVOID`'s output interface posts for its action under the
/// engineered wiring, a turn (clockwise in 45-degree steps): the intended
/// move turned, at the intended speed. (Under the raw wiring its action is
/// the move it posts.)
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
        for (inputs, wiring) in LAYOUTS {
            let shapes = shapes(inputs, wiring).unwrap();
            let p = percept();
            let m = Move {
                direction: Direction::NE,
                speed: 2,
            };
            let posted = NodeMap::splat(Some(m));
            for node in Node::ALL {
                let (list, _) = list(node, &p, inputs, wiring, &posted);
                assert!(!list.is_empty(), "{node:?}");
                let bits = shapes[node].condition_bits();
                assert!(list.iter().all(|x| x.len() == bits), "{node:?}");
                let conditions = usize::from(shapes[node].conditions());
                assert!(conditions <= list.len(), "{node:?} {wiring:?}");
            }
        }
    }

    #[test]
    fn each_system_runs_after_and_settles_before_its_suppliers() {
        let place = |order: &[Node; 5], node| order.iter().position(|&n| n == node);
        for (inputs, wiring) in LAYOUTS {
            let shapes = shapes(inputs, wiring).unwrap();
            for node in Node::ALL {
                let (list, suppliers) = list(node, &percept(), inputs, wiring, &NodeMap::default());
                let mut in_order = Vec::new();
                for index in 0..list.len() {
                    let Some(supplier) = suppliers.get(index) else {
                        continue;
                    };
                    in_order.push(supplier);
                    assert!(place(&CYCLE_ORDER, supplier) < place(&CYCLE_ORDER, node));
                    assert!(place(&SETTLE_ORDER, supplier) > place(&SETTLE_ORDER, node));
                    // The tag on the list names the same poster.
                    let payload = shapes[node].condition_bits() - TAG_BITS;
                    let tag = source_of(list.as_slice()[index], payload);
                    assert_eq!(tag, Some(Source::System(supplier)));
                }
                assert_eq!(in_order, suppliers_of(node, wiring), "{node:?} {wiring:?}");
            }
        }
        for order in [CYCLE_ORDER, SETTLE_ORDER] {
            assert!(Node::ALL.iter().all(|&n| place(&order, n).is_some()));
        }
        let mut reversed = CYCLE_ORDER;
        reversed.reverse();
        assert_eq!(SETTLE_ORDER, reversed);
    }

    #[test]
    fn no_shape_is_wider_than_widest_bits() {
        for (inputs, wiring) in LAYOUTS {
            for shape in shapes(inputs, wiring).unwrap().into_values() {
                assert!(shape.condition_bits() <= WIDEST_BITS, "{shape:?}");
                assert!(shape.action_bits() <= WIDEST_BITS, "{shape:?}");
            }
        }
    }

    #[test]
    fn shapes_tell_the_inputs_and_the_wiring() {
        for (inputs, wiring) in LAYOUTS {
            let shapes = shapes(inputs, wiring).unwrap();
            assert_eq!(inputs_for(Node::Chase, shapes[Node::Chase]), Some(inputs));
            assert_eq!(wiring_for(Node::Avoid, shapes[Node::Avoid]), Some(wiring));
            assert_eq!(wiring_for(Node::Final, shapes[Node::Final]), Some(wiring));
        }
    }

    /// Under the raw wiring every entry of every list is a verbatim slice
    /// of the detector message or a verbatim post of another system, with
    /// the tag of its poster: no bit on any list is computed.
    #[test]
    fn raw_lists_hold_only_detector_slices_and_posts() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..2000 {
            let bits = next() as u32 & 0xFFFF;
            let detectors = Message::new(bits, PERCEPT_BITS).unwrap();
            let p = Percept::from_message(detectors).unwrap();
            let message = p.to_message().bits();
            // The slice of the detector message at `start`, `width` bits.
            let slice = |start: u32, width: u8| (message >> start) & crate::message::mask(width);
            let posted = NodeMap::from_fn(|_| {
                Some(
                    Move::from_message(Message::new(next() as u32 & 0xF, MOVE_BITS).unwrap())
                        .unwrap(),
                )
            });
            let post = |node: Node| posted[node].unwrap().to_message().bits();
            assert_eq!(raw_ring(&p), slice(6, 8));
            for inputs in [Inputs::Needed, Inputs::Full] {
                let shapes = shapes(inputs, Wiring::Raw).unwrap();
                for node in Node::ALL {
                    let (list, suppliers) = list(node, &p, inputs, Wiring::Raw, &posted);
                    let width = shapes[node].condition_bits();
                    for (index, entry) in list.iter().enumerate() {
                        assert_eq!(entry.len(), width);
                        let tagged_payload = if node == Node::Chase || node == Node::Escape {
                            width
                        } else {
                            width - TAG_BITS
                        };
                        let payload = entry.bits() & crate::message::mask(tagged_payload);
                        let expected = match (node, suppliers.get(index)) {
                            (_, Some(poster)) => post(poster),
                            (Node::Chase | Node::Escape, None) if inputs == Inputs::Full => message,
                            // Object bearing and emergency: bits 0-2 and 14.
                            (Node::Chase, None) => slice(0, 3) | slice(14, 1) << 3,
                            // Lair bearing: bits 3-5.
                            (Node::Escape, None) => slice(3, 3),
                            // Emergency and lost: bits 14-15.
                            (Node::Select, None) => slice(14, 2),
                            (Node::Avoid, None) if inputs == Inputs::Full => message,
                            // The obstacle ring: bits 6-13.
                            (Node::Avoid | Node::Final, None) => slice(6, 8),
                        };
                        assert_eq!(payload, expected, "{node:?} entry {index}, {p:?}");
                        if tagged_payload < width {
                            let source = suppliers
                                .get(index)
                                .map_or(Source::Detectors, Source::System);
                            assert_eq!(source_of(*entry, tagged_payload), Some(source));
                        }
                    }
                }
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
