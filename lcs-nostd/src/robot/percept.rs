//! Detectors and effectors: the robot's percept as a 16-bit message, and an
//! output message as a move.
//!
//! Bearings and moves are [`Direction`]s, numbered clockwise from north (0
//! N, 1 NE, ... 7 NW) with `y` growing to the south. The detector message,
//! leftmost bit first:
//!
//! | bits | field |
//! |---|---|
//! | 0-2 | object bearing (sector, most significant bit first) |
//! | 3-5 | lair bearing |
//! | 6-13 | obstacle ring: bit `6 + d` set when direction `d` is blocked |
//! | 14 | emergency heard |
//! | 15 | object lost |
//!
//! ```
//! use lcs_nostd::robot::{Direction, Move, Percept};
//!
//! let percept = Percept {
//!     object: Direction::E,
//!     lair: Direction::SW,
//!     obstacles: Direction::N.bit(),
//!     emergency: true,
//!     lost: false,
//! };
//! let message = percept.to_message();
//! assert_eq!(message.to_string(), "0101011000000010");
//! assert_eq!(Percept::from_message(message), Some(percept));
//! assert!(percept.blocked(Direction::N) && !percept.blocked(Direction::E));
//! let step = Move { direction: Direction::SE, speed: 2 };
//! assert_eq!(Move::from_message(step.to_message()), Some(step));
//! ```

use super::direction::Direction;
use crate::message::Message;

/// Width of the detector message.
pub const PERCEPT_BITS: u8 = 16;

/// Width of an effector message: direction (3 bits) and speed (1 bit).
pub const MOVE_BITS: u8 = 4;

/// What the robot's detectors report in one cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Percept {
    /// Bearing (sector) in which the moving object lies.
    pub object: Direction,
    /// Bearing (sector) in which the lair lies.
    pub lair: Direction,
    /// Bit `d` ([`Direction::bit`]) set when the neighbour in direction `d`
    /// is an obstacle or outside the world.
    pub obstacles: u8,
    /// The object is within the emergency radius of the goal.
    pub emergency: bool,
    /// The object is within the lost radius of the goal.
    pub lost: bool,
}

/// What the effectors do: a direction and one or two steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Move {
    /// Direction, clockwise from north.
    pub direction: Direction,
    /// Steps per cycle, 1 or 2.
    pub speed: u8,
}

impl Default for Move {
    /// One step north: what the effectors do for a message they cannot read.
    fn default() -> Self {
        Self {
            direction: Direction::N,
            speed: 1,
        }
    }
}

/// The low `width` bits of `value` (at most 32) in reverse order (one
/// instruction on a Cortex-M3 and up).
fn reversed(value: u32, width: u8) -> u32 {
    value
        .reverse_bits()
        .checked_shr(32u32.saturating_sub(u32::from(width)))
        .unwrap_or(0)
}

/// `value` as `width` bits, most significant first, starting at `position`.
fn put(bits: &mut u32, position: u8, width: u8, value: u32) {
    *bits |= reversed(value, width) << position;
}

/// The `width`-bit field (at most 8) at `position`, most significant bit
/// first; positions past the message read 0.
pub(crate) fn field(message: Message, position: u8, width: u8) -> u8 {
    let low = message.bits().checked_shr(u32::from(position)).unwrap_or(0);
    reversed(low, width) as u8
}

/// A message of `width` bits holding `value`, most significant bit first.
pub(crate) fn number(value: u32, width: u8) -> Message {
    let mut bits = 0;
    put(&mut bits, 0, width, value);
    Message::raw(bits, width)
}

impl Percept {
    /// The detector message.
    pub fn to_message(&self) -> Message {
        let mut bits = 0u32;
        put(&mut bits, 0, 3, self.object.index() as u32);
        put(&mut bits, 3, 3, self.lair.index() as u32);
        for d in Direction::ALL {
            if self.blocked(d) {
                bits |= 1 << (6 + d.index());
            }
        }
        put(&mut bits, 14, 1, self.emergency as u32);
        put(&mut bits, 15, 1, self.lost as u32);
        Message::raw(bits, PERCEPT_BITS)
    }

    /// Reads a detector message; `None` for another width.
    pub fn from_message(message: Message) -> Option<Self> {
        (message.len() == PERCEPT_BITS).then(|| Self {
            object: Direction::wrapping(field(message, 0, 3)),
            lair: Direction::wrapping(field(message, 3, 3)),
            obstacles: Direction::ALL
                .iter()
                .filter(|d| message.bit(6 + d.index()))
                .fold(0, |ring, d| ring | d.bit()),
            emergency: message.bit(14),
            lost: message.bit(15),
        })
    }

    /// Whether `direction` is blocked.
    pub fn blocked(&self, direction: Direction) -> bool {
        self.obstacles & direction.bit() != 0
    }
}

impl Move {
    /// The move the effectors make of this one: its direction, speed 1 or 2.
    pub fn normalized(self) -> Self {
        Self {
            direction: self.direction,
            speed: if self.speed >= 2 { 2 } else { 1 },
        }
    }

    /// The effector message: direction (3 bits) then speed (0 = one step, 1 = two).
    pub fn to_message(&self) -> Message {
        let mut bits = 0u32;
        put(&mut bits, 0, 3, self.direction.index() as u32);
        put(&mut bits, 3, 1, (self.speed >= 2) as u32);
        Message::raw(bits, MOVE_BITS)
    }

    /// Reads an effector message; `None` for another width.
    pub fn from_message(message: Message) -> Option<Self> {
        (message.len() == MOVE_BITS).then(|| Self {
            direction: Direction::wrapping(field(message, 0, 3)),
            speed: 1 + message.bit(3) as u8,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_written_and_read_most_significant_bit_first() {
        for width in 0..=8u8 {
            for position in 0..=24u8 {
                for value in 0..=255u32 {
                    let mut naive = 0u32;
                    for i in 0..width {
                        if value >> (width - 1 - i) & 1 == 1 {
                            naive |= 1 << (position + i);
                        }
                    }
                    let mut bits = 0;
                    put(&mut bits, position, width, value);
                    assert_eq!(bits, naive, "put {value} in {width} at {position}");
                    let message = Message::raw(naive | value << 24, 32);
                    let read =
                        (0..width).fold(0u8, |v, i| (v << 1) | message.bit(position + i) as u8);
                    assert_eq!(field(message, position, width), read);
                    let short = Message::raw(naive, position + width / 2);
                    let read =
                        (0..width).fold(0u8, |v, i| (v << 1) | short.bit(position + i) as u8);
                    assert_eq!(field(short, position, width), read, "past the end");
                }
            }
        }
    }

    /// The detector message's layout, pinned: bit `i` of `Message::bits` is
    /// position `i` (leftmost first); object bearing at 0-2 and lair
    /// bearing at 3-5, most significant bit first; the ring at 6-13, bit
    /// `6 + d` for direction `d`; emergency at 14; lost at 15.
    #[test]
    fn the_detector_message_layout_is_pinned() {
        for bits in 0..=u16::MAX as u32 {
            let bit = |i: u32| bits >> i & 1;
            let bearing = |at: u32| bit(at) << 2 | bit(at + 1) << 1 | bit(at + 2);
            let percept = Percept {
                object: Direction::wrapping(bearing(0) as u8),
                lair: Direction::wrapping(bearing(3) as u8),
                obstacles: (bits >> 6 & 0xFF) as u8,
                emergency: bit(14) == 1,
                lost: bit(15) == 1,
            };
            assert_eq!(
                percept.to_message(),
                Message::new(bits, PERCEPT_BITS).unwrap()
            );
        }
        let percept = Percept {
            object: Direction::SE,
            lair: Direction::W,
            obstacles: Direction::N.bit() | Direction::NW.bit(),
            emergency: false,
            lost: true,
        };
        assert_eq!(percept.to_message().to_string(), "0111101000000101");
    }

    #[test]
    fn messages_round_trip() {
        for bits in 0..=u16::MAX as u32 {
            let message = Message::new(bits, PERCEPT_BITS).unwrap();
            assert_eq!(
                Percept::from_message(message).unwrap().to_message(),
                message
            );
        }
        assert_eq!(Percept::from_message(Message::new(0, 15).unwrap()), None);
        assert_eq!(Move::from_message(Message::new(0, 3).unwrap()), None);
    }

    #[test]
    fn the_wire_carries_direction_indices_and_refuses_one_beyond_7() {
        let percept = Percept {
            object: Direction::SE,
            lair: Direction::W,
            obstacles: 0x11,
            emergency: true,
            lost: false,
        };
        // Each bearing is its index, one byte, as when it was a `u8`.
        let bytes = postcard::to_allocvec(&percept).unwrap();
        assert_eq!(bytes, [3, 6, 0x11, 1, 0]);
        assert_eq!(postcard::from_bytes::<Percept>(&bytes), Ok(percept));
        for at in [0, 1] {
            let mut bad = bytes.clone();
            bad[at] = 9;
            assert!(postcard::from_bytes::<Percept>(&bad).is_err(), "{bad:?}");
        }
        let step = Move {
            direction: Direction::NW,
            speed: 2,
        };
        assert_eq!(postcard::to_allocvec(&step).unwrap(), [7, 2]);
        assert!(postcard::from_bytes::<Move>(&[9, 2]).is_err());
    }
}
