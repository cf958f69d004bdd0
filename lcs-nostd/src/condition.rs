//! Ternary conditions over {0, 1, #}, stored as two bit masks.
//!
//! Bit `i` of a condition is position `i` counted from the left of its
//! printed form, as for messages, so `"01#"` has bit 0 = `0`, bit 1 = `1`.
//!
//! ```
//! use lcs_nostd::{Condition, Message};
//!
//! let condition: Condition = "1#0".parse().unwrap();
//! assert!(condition.matches(Message::from_str_bits("100").unwrap()));
//! assert!(condition.matches(Message::from_str_bits("110").unwrap()));
//! assert!(!condition.matches(Message::from_str_bits("101").unwrap()));
//! assert_eq!(condition.to_string(), "1#0");
//! ```

use crate::error::Error;
use crate::message::{mask, Message, MAX_BITS};
use core::fmt;
use core::str::FromStr;

/// A ternary string's two masks without its width: how a classifier stores
/// its conditions and its action, the width being the system's
/// [`Shape`](crate::Shape)'s. Bit `i` is position `i`; `care` bit clear is `#`.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Ternary {
    /// Positions that hold `0` or `1` (clear: `#`).
    pub care: u32,
    /// The bits at the cared-for positions (zero elsewhere).
    pub value: u32,
}

impl Ternary {
    /// The masks of `len` positions, cleared outside `len` and outside `care`.
    pub(crate) fn new(care: u32, value: u32, len: u8) -> Self {
        let care = care & mask(len);
        Self {
            care,
            value: value & care,
        }
    }

    /// Whether `bits` agree with every cared-for position.
    #[inline]
    pub fn matches_bits(&self, bits: u32) -> bool {
        (bits ^ self.value) & self.care == 0
    }

    /// As an action: the cared-for bits, and at `#` (Holland's pass-through)
    /// the bit of `source`, the message the classifier's first condition matched.
    #[inline]
    pub fn resolve(&self, source: u32, len: u8) -> u32 {
        (self.value | (source & !self.care)) & mask(len)
    }

    /// With its width: a [`Condition`] to print, parse or inspect.
    pub fn with_len(self, len: u8) -> Condition {
        Condition::raw(self.care, self.value, len)
    }
}

/// A ternary condition: it matches message `m` iff `(m ^ value) & care == 0`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Condition {
    care: u32,
    value: u32,
    len: u8,
}

impl Condition {
    /// Builds a condition from its masks; bits outside `len` or outside `care`
    /// are cleared so equal conditions compare equal.
    ///
    /// # Errors
    ///
    /// [`Error::Width`] when `len` is 0 or above [`MAX_BITS`].
    pub fn new(care: u32, value: u32, len: u8) -> Result<Self, Error> {
        if len == 0 || len as u32 > MAX_BITS {
            return Err(Error::Width);
        }
        Ok(Self::raw(care, value, len))
    }

    /// A condition of a width the caller has already checked.
    pub(crate) fn raw(care: u32, value: u32, len: u8) -> Self {
        let Ternary { care, value } = Ternary::new(care, value, len);
        Self { care, value, len }
    }

    /// The masks without the width, as a classifier stores them.
    pub fn ternary(&self) -> Ternary {
        Ternary {
            care: self.care,
            value: self.value,
        }
    }

    /// The condition that matches exactly `message`.
    pub fn exact(message: Message) -> Self {
        let care = mask(message.len());
        Self {
            care,
            value: message.bits(),
            len: message.len(),
        }
    }

    /// Whether the condition matches `message`. Messages of another length never match.
    #[inline]
    pub fn matches(&self, message: Message) -> bool {
        message.len() == self.len && (message.bits() ^ self.value) & self.care == 0
    }

    /// Positions that must match (1 = `0` or `1`, 0 = `#`).
    pub fn care(&self) -> u32 {
        self.care
    }

    /// Required values at the cared-for positions.
    pub fn value(&self) -> u32 {
        self.value
    }

    /// Number of positions.
    pub fn len(&self) -> u8 {
        self.len
    }

    /// Always `false`: conditions have at least one position. Provided for API symmetry.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of non-`#` positions.
    pub fn specific_count(&self) -> u32 {
        self.care.count_ones()
    }

    /// The symbol at `position`: `Some(bit)` or `None` for `#`.
    pub fn symbol(&self, position: u8) -> Option<bool> {
        let bit = 1u32 << position;
        (self.care & bit != 0).then_some(self.value & bit != 0)
    }

    /// Sets the symbol at `position` (out-of-range positions are ignored).
    pub fn set_symbol(&mut self, position: u8, symbol: Option<bool>) {
        if position >= self.len {
            return;
        }
        let bit = 1u32 << position;
        self.care &= !bit;
        self.value &= !bit;
        if let Some(one) = symbol {
            self.care |= bit;
            if one {
                self.value |= bit;
            }
        }
    }

    /// Whether every message this matches is matched by `self` too.
    pub fn subsumes(&self, other: &Condition) -> bool {
        self.len == other.len
            && self.care & !other.care == 0
            && (self.value ^ other.value) & self.care == 0
    }
}

impl fmt::Display for Condition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for position in 0..self.len {
            let c = match self.symbol(position) {
                None => '#',
                Some(true) => '1',
                Some(false) => '0',
            };
            fmt::Write::write_char(f, c)?;
        }
        Ok(())
    }
}

/// Parses a string of `0`, `1` and `#`, position 0 first.
///
/// # Errors
///
/// [`Error::Width`] for an empty string or one longer than [`MAX_BITS`],
/// [`Error::Symbol`] for any other character.
impl FromStr for Condition {
    type Err = Error;

    fn from_str(text: &str) -> Result<Self, Error> {
        if text.is_empty() || text.len() > MAX_BITS as usize {
            return Err(Error::Width);
        }
        let (mut care, mut value) = (0u32, 0u32);
        for (position, c) in text.bytes().enumerate() {
            let bit = 1u32 << position;
            match c {
                b'#' => {}
                b'0' => care |= bit,
                b'1' => {
                    care |= bit;
                    value |= bit;
                }
                _ => return Err(Error::Symbol),
            }
        }
        Self::new(care, value, text.len() as u8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn naive_matches(condition: &str, message: &str) -> bool {
        condition.len() == message.len()
            && condition
                .bytes()
                .zip(message.bytes())
                .all(|(c, m)| c == b'#' || c == m)
    }

    fn ternary(len: usize) -> impl Strategy<Value = String> {
        proptest::collection::vec(prop_oneof![Just('0'), Just('1'), Just('#')], len)
            .prop_map(|v| v.into_iter().collect())
    }

    fn binary(len: usize) -> impl Strategy<Value = String> {
        proptest::collection::vec(prop_oneof![Just('0'), Just('1')], len)
            .prop_map(|v| v.into_iter().collect())
    }

    proptest! {
        #[test]
        fn mask_matcher_agrees_with_string_matcher(
            (c, m) in (1usize..=32).prop_flat_map(|n| (ternary(n), binary(n)))
        ) {
            let condition: Condition = c.parse().unwrap();
            let message = Message::from_str_bits(&m).unwrap();
            prop_assert_eq!(condition.matches(message), naive_matches(&c, &m));
        }

        #[test]
        fn display_round_trips(c in (1usize..=32).prop_flat_map(ternary)) {
            let condition: Condition = c.parse().unwrap();
            prop_assert_eq!(condition.to_string(), c);
        }

        #[test]
        fn the_exact_condition_matches_only_its_message(
            (a, b) in (1usize..=32).prop_flat_map(|n| (binary(n), binary(n)))
        ) {
            let ma = Message::from_str_bits(&a).unwrap();
            let mb = Message::from_str_bits(&b).unwrap();
            prop_assert_eq!(Condition::exact(ma).matches(mb), a == b);
        }
    }

    #[test]
    fn lengths_must_agree() {
        let condition: Condition = "##".parse().unwrap();
        assert!(!condition.matches(Message::from_str_bits("000").unwrap()));
    }

    #[test]
    fn bad_text_is_rejected() {
        assert_eq!("01x".parse::<Condition>(), Err(Error::Symbol));
        assert_eq!("".parse::<Condition>(), Err(Error::Width));
        assert_eq!("#".repeat(33).parse::<Condition>(), Err(Error::Width));
    }

    #[test]
    fn subsumption_follows_generality() {
        let general: Condition = "1##".parse().unwrap();
        let specific: Condition = "1#0".parse().unwrap();
        assert!(general.subsumes(&specific));
        assert!(!specific.subsumes(&general));
    }
}
