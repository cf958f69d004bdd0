//! The robot's eight directions: a compass index that is always in range.
//!
//! Directions are numbered clockwise from north, with `y` growing to the
//! south: 0 [`N`](Direction::N), 1 [`NE`](Direction::NE), 2
//! [`E`](Direction::E), 3 [`SE`](Direction::SE), 4 [`S`](Direction::S), 5
//! [`SW`](Direction::SW), 6 [`W`](Direction::W), 7 [`NW`](Direction::NW).
//! Every turn wraps around the compass, so no caller does modular
//! arithmetic. A [`Direction`] travels on the link as its index, one byte;
//! decoding an index above 7 is an error, never a silent wrap.
//!
//! ```
//! use lcs_nostd::robot::Direction;
//!
//! assert_eq!(Direction::new(2), Some(Direction::E));
//! assert_eq!(Direction::new(8), None);
//! assert_eq!(Direction::wrapping(9), Direction::NE);
//! assert_eq!(Direction::NW.clockwise(1), Direction::N);
//! assert_eq!(Direction::N.counter_clockwise(3), Direction::SW);
//! // From W to N is two steps clockwise, from N to W six; either way the
//! // angle between them is two steps of 45 degrees.
//! assert_eq!(Direction::N.clockwise_from(Direction::W), 2);
//! assert_eq!(Direction::W.clockwise_from(Direction::N), 6);
//! assert_eq!(Direction::W.steps_from(Direction::N), 2);
//! // Bit `d` of an obstacle ring, the unit step, and the bearing of an offset.
//! assert_eq!(Direction::E.bit(), 0b0000_0100);
//! assert_eq!(Direction::lowest_in(0b0110_0000), Some(Direction::SW));
//! assert_eq!(Direction::SE.step(), (1, 1));
//! assert_eq!(Direction::toward(5, -4), Direction::NE);
//! assert_eq!(Direction::ALL.map(Direction::index), [0, 1, 2, 3, 4, 5, 6, 7]);
//! assert_eq!(Direction::SW.name(), "SW");
//! ```

use core::fmt;

/// One of the eight directions, clockwise from north; its index is 0 to 7.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(try_from = "u8", into = "u8")]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Direction(u8);

/// An index that names no direction (above 7): what decoding one refuses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct InvalidDirection(pub u8);

impl fmt::Display for InvalidDirection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "direction {} is not 0 to 7", self.0)
    }
}

impl Direction {
    /// Number of directions.
    pub const COUNT: u8 = 8;

    /// North, index 0 (`y` decreasing).
    pub const N: Direction = Direction(0);
    /// North-east, index 1.
    pub const NE: Direction = Direction(1);
    /// East, index 2 (`x` increasing).
    pub const E: Direction = Direction(2);
    /// South-east, index 3.
    pub const SE: Direction = Direction(3);
    /// South, index 4 (`y` increasing).
    pub const S: Direction = Direction(4);
    /// South-west, index 5.
    pub const SW: Direction = Direction(5);
    /// West, index 6.
    pub const W: Direction = Direction(6);
    /// North-west, index 7.
    pub const NW: Direction = Direction(7);

    /// Every direction, in index order (clockwise from north).
    pub const ALL: [Direction; 8] = [
        Self::N,
        Self::NE,
        Self::E,
        Self::SE,
        Self::S,
        Self::SW,
        Self::W,
        Self::NW,
    ];

    /// The direction with index `index`; `None` above 7.
    pub const fn new(index: u8) -> Option<Direction> {
        if index < Self::COUNT {
            Some(Direction(index))
        } else {
            None
        }
    }

    /// The direction with index `index` modulo 8: the three low bits of
    /// `index`, as an effector reads a 3-bit field.
    pub const fn wrapping(index: u8) -> Direction {
        Direction(index % Self::COUNT)
    }

    /// The index, 0 to 7.
    pub const fn index(self) -> u8 {
        self.0
    }

    /// The compass name: `N`, `NE`, ... `NW`.
    pub const fn name(self) -> &'static str {
        ["N", "NE", "E", "SE", "S", "SW", "W", "NW"][self.0 as usize]
    }

    /// The direction's bit in a set of directions such as an obstacle
    /// ring: bit `index` of a `u8`.
    pub const fn bit(self) -> u8 {
        1 << self.0
    }

    /// The direction of lowest index whose [`bit`](Direction::bit) is set in
    /// `set`; `None` when `set` is empty.
    pub const fn lowest_in(set: u8) -> Option<Direction> {
        if set == 0 {
            None
        } else {
            Some(Direction(set.trailing_zeros() as u8))
        }
    }

    /// The direction `steps` turns of 45 degrees clockwise from this one.
    pub const fn clockwise(self, steps: u8) -> Direction {
        // 256 is a multiple of 8, so wrapping in `u8` keeps the residue.
        Direction::wrapping(self.0.wrapping_add(steps))
    }

    /// The direction `steps` turns of 45 degrees counter-clockwise from this one.
    pub const fn counter_clockwise(self, steps: u8) -> Direction {
        Direction::wrapping(self.0.wrapping_sub(steps))
    }

    /// How many turns of 45 degrees clockwise lead from `from` to this
    /// direction, 0 to 7: `from.clockwise(self.clockwise_from(from)) == self`.
    pub const fn clockwise_from(self, from: Direction) -> u8 {
        Direction::wrapping(self.0.wrapping_sub(from.0)).0
    }

    /// The angle between this direction and `other` in steps of 45 degrees,
    /// the shorter way round: 0 (the same) to 4 (opposite).
    pub const fn steps_from(self, other: Direction) -> u8 {
        let clockwise = self.clockwise_from(other);
        if clockwise <= Self::COUNT / 2 {
            clockwise
        } else {
            Self::COUNT - clockwise
        }
    }

    /// The unit step `(dx, dy)` of the direction, `y` to the south.
    pub const fn step(self) -> (i32, i32) {
        const STEPS: [(i32, i32); 8] = [
            (0, -1),
            (1, -1),
            (1, 0),
            (1, 1),
            (0, 1),
            (-1, 1),
            (-1, 0),
            (-1, -1),
        ];
        STEPS[self.0 as usize]
    }

    /// The bearing of offset `(dx, dy)` (`y` to the south), by angle in
    /// 45-degree sectors. Stepping in it always shortens the Chebyshev
    /// distance by one, so a bearing names an optimal step. Zero offset is
    /// north.
    pub const fn toward(dx: i32, dy: i32) -> Direction {
        let (ax, ay) = (dx.unsigned_abs() as u64, dy.unsigned_abs() as u64);
        // tan(22.5 deg) ~ 5/12: below it the offset is axis-aligned.
        let horizontal = 12 * ay < 5 * ax;
        let vertical = 12 * ax < 5 * ay;
        match (horizontal, vertical, dx > 0, dy > 0) {
            (true, _, true, _) => Self::E,
            (true, _, false, _) => Self::W,
            (_, true, _, true) => Self::S,
            (_, true, _, false) => Self::N,
            _ if dx == 0 && dy == 0 => Self::N,
            (_, _, true, false) => Self::NE,
            (_, _, true, true) => Self::SE,
            (_, _, false, true) => Self::SW,
            (_, _, false, false) => Self::NW,
        }
    }
}

impl TryFrom<u8> for Direction {
    type Error = InvalidDirection;

    /// [`Direction::new`], with the refused index as the error.
    fn try_from(index: u8) -> Result<Self, Self::Error> {
        Direction::new(index).ok_or(InvalidDirection(index))
    }
}

impl From<Direction> for u8 {
    /// [`Direction::index`].
    fn from(direction: Direction) -> u8 {
        direction.index()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bearings_of_the_compass() {
        let expected = [
            (0, -5, Direction::N),
            (4, -4, Direction::NE),
            (5, 1, Direction::E),
            (3, 3, Direction::SE),
            (-1, 6, Direction::S),
            (-3, 2, Direction::SW),
            (-7, 0, Direction::W),
            (-2, -2, Direction::NW),
            (0, 0, Direction::N),
        ];
        for (dx, dy, d) in expected {
            assert_eq!(Direction::toward(dx, dy), d, "({dx}, {dy})");
        }
    }

    #[test]
    fn a_bearing_step_is_chebyshev_optimal() {
        for dx in -9i32..=9 {
            for dy in -9i32..=9 {
                if dx == 0 && dy == 0 {
                    continue;
                }
                let (sx, sy) = Direction::toward(dx, dy).step();
                let before = dx.abs().max(dy.abs());
                let after = (dx - sx).abs().max((dy - sy).abs());
                assert_eq!(after, before - 1, "({dx}, {dy})");
            }
        }
    }

    #[test]
    fn turns_wrap_around_the_compass() {
        for d in Direction::ALL {
            for steps in 0..=u8::MAX {
                let i = u32::from(d.index());
                let k = u32::from(steps);
                assert_eq!(u32::from(d.clockwise(steps).index()), (i + k) % 8);
                assert_eq!(
                    u32::from(d.counter_clockwise(steps).index()),
                    (i + 8 * 32 - k) % 8
                );
            }
            for from in Direction::ALL {
                let k = d.clockwise_from(from);
                assert!(k < 8);
                assert_eq!(from.clockwise(k), d);
                let angle = d.steps_from(from);
                assert_eq!(angle, k.min(8 - k));
                assert_eq!(angle, from.steps_from(d));
            }
        }
    }

    #[test]
    fn indices_bits_and_sets() {
        for index in 0..=u8::MAX {
            assert_eq!(
                Direction::new(index).map(Direction::index),
                (index < 8).then_some(index)
            );
            assert_eq!(Direction::wrapping(index).index(), index % 8);
            assert_eq!(Direction::try_from(index).ok(), Direction::new(index));
        }
        assert_eq!(Direction::try_from(9), Err(InvalidDirection(9)));
        for set in 0..=u8::MAX {
            let lowest = Direction::ALL.into_iter().find(|d| set & d.bit() != 0);
            assert_eq!(Direction::lowest_in(set), lowest);
        }
        assert_eq!(Direction::ALL.iter().fold(0, |set, d| set | d.bit()), 0xFF);
    }

    #[test]
    fn the_wire_holds_the_index_and_refuses_what_is_beyond() {
        for d in Direction::ALL {
            let bytes = postcard::to_allocvec(&d).unwrap();
            assert_eq!(bytes, [d.index()]);
            assert_eq!(postcard::from_bytes::<Direction>(&bytes), Ok(d));
        }
        for index in 8..=u8::MAX {
            assert!(
                postcard::from_bytes::<Direction>(&[index]).is_err(),
                "{index}"
            );
        }
    }
}
