//! Binary messages and the bounded message list.
//!
//! A message is a fixed-length bit string of at most [`MAX_BITS`] bits, bit 0
//! being the leftmost symbol of its printed form. Actions are messages too:
//! the winner of an auction posts its action on the next message list.
//!
//! ```
//! use lcs_nostd::{Message, MessageList};
//!
//! let mut list: MessageList<2> = MessageList::new();
//! list.post(Message::from_str_bits("0110").unwrap()).unwrap();
//! list.post(Message::from_str_bits("1111").unwrap()).unwrap();
//! assert!(list.post(Message::from_str_bits("0000").unwrap()).is_err());
//! assert_eq!(list.iter().next().unwrap().to_string(), "0110");
//! ```

use crate::error::Error;
use core::fmt;

/// The widest message, condition or action the engine handles.
pub const MAX_BITS: u32 = 32;

/// The low `len` bits set.
pub(crate) fn mask(len: u8) -> u32 {
    if len as u32 >= MAX_BITS {
        u32::MAX
    } else {
        (1u32 << len) - 1
    }
}

/// A binary string of `len` bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Message {
    bits: u32,
    len: u8,
}

impl Message {
    /// A message of `len` bits (1 to 32); bits above `len` are cleared.
    ///
    /// # Errors
    ///
    /// [`Error::Width`] when `len` is 0 or above [`MAX_BITS`].
    pub fn new(bits: u32, len: u8) -> Result<Self, Error> {
        if len == 0 || len as u32 > MAX_BITS {
            return Err(Error::Width);
        }
        Ok(Self {
            bits: bits & mask(len),
            len,
        })
    }

    /// A message of a width the caller has already checked.
    pub(crate) fn raw(bits: u32, len: u8) -> Self {
        Self {
            bits: bits & mask(len),
            len,
        }
    }

    /// Parses a string of `0` and `1`, bit 0 first.
    ///
    /// # Errors
    ///
    /// [`Error::Width`] for an empty string or one longer than [`MAX_BITS`],
    /// [`Error::Symbol`] for a character other than `0` and `1`.
    pub fn from_str_bits(text: &str) -> Result<Self, Error> {
        if text.is_empty() || text.len() > MAX_BITS as usize {
            return Err(Error::Width);
        }
        let mut bits = 0u32;
        for (position, c) in text.bytes().enumerate() {
            match c {
                b'0' => {}
                b'1' => bits |= 1 << position,
                _ => return Err(Error::Symbol),
            }
        }
        Self::new(bits, text.len() as u8)
    }

    /// The bits, position `i` in bit `i`.
    pub fn bits(&self) -> u32 {
        self.bits
    }

    /// Number of bits.
    pub fn len(&self) -> u8 {
        self.len
    }

    /// Always `false`: messages have at least one bit. Provided for API symmetry.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The bit at `position`.
    pub fn bit(&self, position: u8) -> bool {
        position < self.len && self.bits & (1 << position) != 0
    }
}

impl fmt::Display for Message {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for position in 0..self.len {
            fmt::Write::write_char(f, if self.bit(position) { '1' } else { '0' })?;
        }
        Ok(())
    }
}

/// A bounded list of messages: detector messages and posted actions.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MessageList<const M: usize> {
    messages: heapless::Vec<Message, M>,
}

impl<const M: usize> MessageList<M> {
    /// An empty list.
    pub const fn new() -> Self {
        Self {
            messages: heapless::Vec::new(),
        }
    }

    /// A list holding one message.
    pub fn single(message: Message) -> Self {
        let mut list = Self::new();
        // A list of capacity zero simply stays empty.
        let _ = list.messages.push(message);
        list
    }

    /// Appends a message.
    ///
    /// # Errors
    ///
    /// The message itself, given back, when the list is full.
    pub fn post(&mut self, message: Message) -> Result<(), Message> {
        self.messages.push(message)
    }

    /// Removes every message.
    pub fn clear(&mut self) {
        self.messages.clear();
    }

    /// The messages in posting order.
    pub fn iter(&self) -> impl Iterator<Item = &Message> {
        self.messages.iter()
    }

    /// The messages as a slice.
    pub fn as_slice(&self) -> &[Message] {
        &self.messages
    }

    /// Number of messages.
    pub fn len(&self) -> usize {
        self.messages.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.messages.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn width_is_checked() {
        assert_eq!(Message::new(0, 0), Err(Error::Width));
        assert_eq!(Message::new(0, 33), Err(Error::Width));
        assert_eq!(Message::new(0xFF, 4).unwrap().bits(), 0xF);
        assert_eq!(Message::new(u32::MAX, 32).unwrap().bits(), u32::MAX);
    }

    #[test]
    fn parse_and_print_agree() {
        let m = Message::from_str_bits("1011").unwrap();
        assert_eq!(m.bits(), 0b1101);
        assert_eq!(m.to_string(), "1011");
        assert_eq!(Message::from_str_bits("10a"), Err(Error::Symbol));
    }
}
