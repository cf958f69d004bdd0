//! A classifier: conditions, action and strength, and the rule base that holds them.
//!
//! A classifier has one or two conditions (the paper's `IF <condition1> &
//! <condition2> THEN <action>`, Holland's classic form): it matches a message
//! list when each condition matches some message on it. Its action is a
//! ternary string: a `0` or `1` is posted as it is, a `#` copies the bit of the
//! message the first condition matched (Holland's pass-through), so one rule
//! can forward or transform a whole field.
//!
//! A classifier stores only the masks ([`Ternary`]); the widths are its
//! system's [`Shape`], which is what prints it and checks it.
//!
//! ```
//! use lcs_nostd::{Classifier, Message, Shape};
//!
//! let shape = Shape::new(6, 3).unwrap();
//! let rule = Classifier::parse("01#1#0 : 1#1", 12.5f32).unwrap();
//! assert!(shape.fits(&rule));
//! assert_eq!(rule.display(shape).to_string(), "01#1#0 : 1#1  S=12.5");
//! // The `#` copies bit 1 of the matched message.
//! let matched = Message::from_str_bits("011100").unwrap();
//! assert_eq!(rule.post(matched.bits(), shape).to_string(), "111");
//!
//! let two = Shape::with_conditions(2, 4, 4).unwrap();
//! let coordinator = Classifier::parse("##01 & 1### : ####", 1.0f32).unwrap();
//! assert!(two.fits(&coordinator));
//! assert_eq!(coordinator.display(two).to_string(), "##01 & 1### : ####  S=1");
//! ```

use crate::condition::{Condition, Ternary};
use crate::error::Error;
use crate::message::{mask, Message, MAX_BITS};
use crate::strength::Strength;
use core::fmt;

/// The most conditions a classifier has.
pub const MAX_CONDITIONS: usize = 2;

/// One rule of a classifier system.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[serde(bound = "S: Strength")]
pub struct Classifier<S> {
    /// The conditions; those past the shape's count are empty.
    pub conditions: [Ternary; MAX_CONDITIONS],
    /// The action: `#` positions pass the first matched message's bit through.
    pub action: Ternary,
    /// The strength that sets its bid and its chance to reproduce.
    pub strength: S,
}

impl<S: Strength> Classifier<S> {
    /// Parses `c1 : a` or `c1 & c2 : a` (`0`, `1`, `#`; spaces around the
    /// separators are optional).
    ///
    /// # Errors
    ///
    /// [`Error::Symbol`] for text without `:`, with more than
    /// [`MAX_CONDITIONS`] conditions, or with a symbol other than `0`, `1`
    /// and `#`; [`Error::Width`] for an empty condition or action or one
    /// longer than [`MAX_BITS`].
    pub fn parse(text: &str, strength: S) -> Result<Self, Error> {
        let (conditions, action) = text.split_once(':').ok_or(Error::Symbol)?;
        let mut parsed = [Ternary::default(); MAX_CONDITIONS];
        for (k, part) in conditions.split('&').enumerate() {
            let slot = parsed.get_mut(k).ok_or(Error::Symbol)?;
            *slot = part.trim().parse::<Condition>()?.ternary();
        }
        Ok(Self {
            conditions: parsed,
            action: action.trim().parse::<Condition>()?.ternary(),
            strength,
        })
    }

    /// Specificity `sigma` of eq. 1: non-`#` positions over all condition positions.
    pub fn specificity(&self, shape: Shape) -> S {
        let specific: u32 = self.conditions[..shape.conditions() as usize]
            .iter()
            .map(|c| c.care.count_ones())
            .sum();
        S::from_ratio(specific, shape.condition_positions())
    }

    /// The message this classifier posts when its first condition matched `source`.
    pub fn post(&self, source: u32, shape: Shape) -> Message {
        Message::raw(
            self.action.resolve(source, shape.action_bits()),
            shape.action_bits(),
        )
    }

    /// Whether the action copies any bit of the matched message.
    pub fn passes_through(&self, shape: Shape) -> bool {
        self.action.care != mask(shape.action_bits())
    }

    /// The classifier in the paper's form, `01#1#0 : 101  S=12.5`.
    pub fn display(&self, shape: Shape) -> impl fmt::Display + '_ {
        Shown { rule: self, shape }
    }
}

struct Shown<'a, S> {
    rule: &'a Classifier<S>,
    shape: Shape,
}

impl<S: Strength> fmt::Display for Shown<'_, S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let count = self.shape.conditions() as usize;
        for (i, condition) in self.rule.conditions[..count].iter().enumerate() {
            if i > 0 {
                f.write_str(" & ")?;
            }
            write!(f, "{}", condition.with_len(self.shape.condition_bits()))?;
        }
        write!(
            f,
            " : {}  S={}",
            self.rule.action.with_len(self.shape.action_bits()),
            self.rule.strength
        )
    }
}

/// Widths of a system's conditions and actions, and how many conditions each
/// classifier has. Every `Shape` is valid: the constructors check the widths,
/// and so does decoding one.
///
/// ```
/// use lcs_nostd::classifier::Shape;
///
/// const SENSORS: Shape = match Shape::new(16, 4) {
///     Ok(shape) => shape,
///     Err(_) => panic!("16 and 4 bits are within 1 to 32"),
/// };
/// assert_eq!((SENSORS.conditions(), SENSORS.condition_bits(), SENSORS.action_bits()), (1, 16, 4));
/// assert!(Shape::new(0, 4).is_err());
/// assert!(Shape::with_conditions(3, 8, 8).is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[serde(try_from = "WireShape", into = "WireShape")]
pub struct Shape {
    conditions: u8,
    condition_bits: u8,
    action_bits: u8,
    forward: bool,
}

impl Shape {
    /// No conditions, no bits: a vacant system's, replaced before it runs.
    pub(crate) const VACANT: Shape = Shape {
        conditions: 0,
        condition_bits: 0,
        action_bits: 0,
        forward: false,
    };
}

/// A shape as it travels, checked into a [`Shape`] on decode (same fields,
/// so the same bytes).
#[derive(Clone, Copy, serde::Serialize, serde::Deserialize)]
struct WireShape {
    conditions: u8,
    condition_bits: u8,
    action_bits: u8,
    forward: bool,
}

impl TryFrom<WireShape> for Shape {
    type Error = Error;

    fn try_from(wire: WireShape) -> Result<Self, Error> {
        let shape = Self::with_conditions(wire.conditions, wire.condition_bits, wire.action_bits)?;
        Ok(Self {
            forward: wire.forward,
            ..shape
        })
    }
}

impl From<Shape> for WireShape {
    fn from(shape: Shape) -> Self {
        Self {
            conditions: shape.conditions,
            condition_bits: shape.condition_bits,
            action_bits: shape.action_bits,
            forward: shape.forward,
        }
    }
}

impl Shape {
    /// One condition of `condition_bits` and an action of `action_bits`,
    /// both between 1 and 32.
    ///
    /// # Errors
    ///
    /// [`Error::Width`] for a width outside 1 to 32.
    pub const fn new(condition_bits: u8, action_bits: u8) -> Result<Self, Error> {
        Self::with_conditions(1, condition_bits, action_bits)
    }

    /// `conditions` conditions (1 or 2) of `condition_bits` each.
    ///
    /// # Errors
    ///
    /// [`Error::Width`] for a width outside 1 to 32 or a number of
    /// conditions outside 1 to [`MAX_CONDITIONS`].
    pub const fn with_conditions(
        conditions: u8,
        condition_bits: u8,
        action_bits: u8,
    ) -> Result<Self, Error> {
        const fn width(bits: u8) -> bool {
            bits >= 1 && bits as u32 <= MAX_BITS
        }
        if width(condition_bits)
            && width(action_bits)
            && conditions >= 1
            && conditions as usize <= MAX_CONDITIONS
        {
            Ok(Self {
                conditions,
                condition_bits,
                action_bits,
                forward: false,
            })
        } else {
            Err(Error::Width)
        }
    }

    /// `conditions` conditions of `condition_bits` each and an action that
    /// forwards the first condition's message ([`Shape::forwards`]).
    ///
    /// # Errors
    ///
    /// As [`Shape::with_conditions`].
    pub const fn forwarding(
        conditions: u8,
        condition_bits: u8,
        action_bits: u8,
    ) -> Result<Self, Error> {
        match Self::with_conditions(conditions, condition_bits, action_bits) {
            Ok(shape) => Ok(Self {
                forward: true,
                ..shape
            }),
            Err(error) => Err(error),
        }
    }

    /// Conditions per classifier, 1 or [`MAX_CONDITIONS`].
    pub const fn conditions(&self) -> u8 {
        self.conditions
    }

    /// Bits of a condition (and of the messages on the system's list).
    pub const fn condition_bits(&self) -> u8 {
        self.condition_bits
    }

    /// Bits of an action (and of the message the system posts).
    pub const fn action_bits(&self) -> u8 {
        self.action_bits
    }

    /// Every action is `#` throughout and stays so: a classifier forwards
    /// the message its first condition matched, and its conditions alone
    /// decide which message goes on and when (a coordinator's choice).
    pub const fn forwards(&self) -> bool {
        self.forward
    }

    /// Condition positions of a classifier, over all its conditions.
    pub const fn condition_positions(&self) -> u32 {
        self.conditions as u32 * self.condition_bits as u32
    }

    /// Whether `classifier` has this shape: its masks lie within the widths,
    /// its values within its masks, and the conditions past the count are empty.
    pub fn fits<S>(&self, classifier: &Classifier<S>) -> bool {
        let within = |t: &Ternary, len: u8| t.care & !mask(len) == 0 && t.value & !t.care == 0;
        let count = self.conditions as usize;
        classifier.conditions[..count]
            .iter()
            .all(|c| within(c, self.condition_bits()))
            && classifier.conditions[count..]
                .iter()
                .all(|c| *c == Ternary::default())
            && within(&classifier.action, self.action_bits())
            && !(self.forward && classifier.action != Ternary::default())
    }
}

/// A snapshot of a system's rules: what is saved, sent and restored.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[serde(bound = "S: Strength")]
pub struct RuleBase<S, const N: usize> {
    /// Widths every classifier must have.
    pub shape: Shape,
    /// The classifiers, at most `N`.
    pub classifiers: heapless::Vec<Classifier<S>, N>,
}

/// A borrowed [`RuleBase`]: the same bytes when serialised, without a copy
/// of the rules (a device sends its rules from where they are).
#[derive(serde::Serialize)]
#[serde(bound = "S: Strength")]
pub(crate) struct RuleBaseView<'a, S> {
    pub shape: Shape,
    pub classifiers: &'a [Classifier<S>],
}

/// What [`RuleBase::validate`] checks, over rules that `rules` lists
/// afresh for each pass (the first failing check names the error).
fn validate<S: Strength, I: Iterator<Item = Classifier<S>>>(
    shape: Shape,
    rules: impl Fn() -> I,
) -> Result<(), Error> {
    if !rules().all(|c| shape.fits(&c)) {
        return Err(Error::ShapeMismatch);
    }
    // NaN compares false both ways; infinities lie beyond MIN and MAX.
    let finite = |s: S| s <= S::MAX && s >= S::MIN;
    if !rules().all(|c| finite(c.strength)) {
        return Err(Error::NotFinite);
    }
    Ok(())
}

/// The postcard bytes of one [`RuleBase`] of at most `N` classifiers,
/// checked, and read in place one classifier at a time: a device restores
/// rules without a copy of them on its stack.
pub(crate) struct EncodedRules<'a, S> {
    shape: Shape,
    count: usize,
    classifiers: &'a [u8],
    strength: core::marker::PhantomData<S>,
}

impl<'a, S: Strength> EncodedRules<'a, S> {
    /// Checks that `bytes` are exactly one rule base of at most `N`
    /// classifiers (what decoding a `RuleBase<S, N>` accepts).
    ///
    /// # Errors
    ///
    /// [`Error::Decode`] otherwise.
    pub(crate) fn parse<const N: usize>(bytes: &'a [u8]) -> Result<Self, Error> {
        use postcard::take_from_bytes;
        let decode = |_| Error::Decode;
        let (shape, rest) = take_from_bytes::<Shape>(bytes).map_err(decode)?;
        // A sequence's length: a varint, as a u32 on 32-bit targets.
        let (count, classifiers) = take_from_bytes::<u32>(rest).map_err(decode)?;
        let count = usize::try_from(count).map_err(|_| Error::Decode)?;
        if count > N {
            return Err(Error::Decode);
        }
        let mut rest = classifiers;
        for _ in 0..count {
            rest = take_from_bytes::<Classifier<S>>(rest).map_err(decode)?.1;
        }
        if !rest.is_empty() {
            return Err(Error::Decode);
        }
        Ok(Self {
            shape,
            count,
            classifiers,
            strength: core::marker::PhantomData,
        })
    }

    /// The shape the rules were saved with.
    pub(crate) fn shape(&self) -> Shape {
        self.shape
    }

    /// The classifiers, in order.
    pub(crate) fn classifiers(&self) -> impl Iterator<Item = Classifier<S>> + 'a {
        let mut rest = self.classifiers;
        (0..self.count).map_while(move |_| {
            // Parsed once already: this cannot fail.
            let (rule, after) = postcard::take_from_bytes::<Classifier<S>>(rest).ok()?;
            rest = after;
            Some(rule)
        })
    }

    /// What [`RuleBase::validate`] checks.
    pub(crate) fn validate(&self) -> Result<(), Error> {
        validate(self.shape, || self.classifiers())
    }
}

impl<S: Strength, const N: usize> RuleBase<S, N> {
    /// Checks that every classifier has the shape, and finite strengths.
    ///
    /// # Errors
    ///
    /// [`Error::ShapeMismatch`] when a classifier does not fit the shape, and
    /// [`Error::NotFinite`] when a strength is NaN or infinite.
    pub fn validate(&self) -> Result<(), Error> {
        validate(self.shape, || self.classifiers.iter().copied())
    }

    /// Mean specificity of the classifiers (0 = all `#`, 1 = none); 0 when empty.
    pub fn mean_specificity(&self) -> f32 {
        let positions = self.shape.condition_positions() as f32;
        let count = self.classifiers.len();
        if count == 0 {
            return 0.0;
        }
        let specific: u32 = self
            .classifiers
            .iter()
            .flat_map(|c| c.conditions[..self.shape.conditions() as usize].iter())
            .map(|t| t.care.count_ones())
            .sum();
        specific as f32 / (positions * count as f32)
    }
}

impl<S: Strength, const N: usize> fmt::Display for RuleBase<S, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for classifier in &self.classifiers {
            writeln!(f, "{}", classifier.display(self.shape))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fixed::types::I16F16;

    #[test]
    fn specificity_counts_cared_positions() {
        let rule = Classifier::parse("1#0# : 1", I16F16::from_f32(1.0)).unwrap();
        assert_eq!(
            rule.specificity(Shape::new(4, 1).unwrap()),
            I16F16::from_f32(0.5)
        );
        let two = Classifier::parse("1#0# & #### : 1", 1.0f32).unwrap();
        assert_eq!(
            two.specificity(Shape::with_conditions(2, 4, 1).unwrap()),
            0.25
        );
    }

    #[test]
    fn pass_through_copies_the_matched_bits() {
        let shape = Shape::new(4, 4).unwrap();
        let rule = Classifier::parse("#### : ##1#", 1.0f32).unwrap();
        assert!(rule.passes_through(shape));
        let source = Message::from_str_bits("1001").unwrap();
        assert_eq!(rule.post(source.bits(), shape).to_string(), "1011");
        let fixed = Classifier::parse("#### : 0110", 1.0f32).unwrap();
        assert!(!fixed.passes_through(shape));
        assert_eq!(fixed.post(source.bits(), shape).to_string(), "0110");
    }

    #[test]
    fn parse_refuses_bad_text() {
        assert_eq!(Classifier::parse("01", 1.0f32), Err(Error::Symbol));
        assert_eq!(
            Classifier::parse("0 & 1 & 0 : 1", 1.0f32),
            Err(Error::Symbol)
        );
        assert_eq!(Classifier::parse("0x : 1", 1.0f32), Err(Error::Symbol));
    }

    #[test]
    fn snapshot_validation_catches_wrong_widths_and_strengths() {
        let mut base: RuleBase<f32, 3> = RuleBase {
            shape: Shape::new(3, 1).unwrap(),
            classifiers: heapless::Vec::new(),
        };
        let good = Classifier::parse("1#0 : 1", 1.0f32).unwrap();
        base.classifiers.push(good).unwrap();
        assert_eq!(base.validate(), Ok(()));
        base.classifiers
            .push(Classifier {
                strength: f32::NAN,
                ..good
            })
            .unwrap();
        assert_eq!(base.validate(), Err(Error::NotFinite));
        base.classifiers.pop();
        base.classifiers
            .push(Classifier {
                strength: f32::NEG_INFINITY,
                ..good
            })
            .unwrap();
        assert_eq!(base.validate(), Err(Error::NotFinite));
        base.classifiers.pop();
        // Four condition positions in a three-bit shape.
        let wide = Classifier::parse("1#01 : 1", 1.0f32).unwrap();
        base.classifiers.push(wide).unwrap();
        assert_eq!(base.validate(), Err(Error::ShapeMismatch));
        base.classifiers.pop();
        // A second condition in a one-condition shape.
        let two = Classifier::parse("1#0 & 111 : 1", 1.0f32).unwrap();
        base.classifiers.push(two).unwrap();
        assert_eq!(base.validate(), Err(Error::ShapeMismatch));
        base.classifiers.pop();
        // A value bit where the condition does not care, and an action bit
        // beyond the action's width: masks no parser makes.
        let mut stray = good;
        stray.conditions[0].value |= 1 << 1;
        base.classifiers.push(stray).unwrap();
        assert_eq!(base.validate(), Err(Error::ShapeMismatch));
        base.classifiers.pop();
        let mut wide_action = good;
        wide_action.action.care |= 1 << 5;
        base.classifiers.push(wide_action).unwrap();
        assert_eq!(base.validate(), Err(Error::ShapeMismatch));
        // A forwarding shape takes no fixed action bit.
        let forward = RuleBase::<f32, 1> {
            shape: Shape::forwarding(1, 3, 1).unwrap(),
            classifiers: heapless::Vec::from_slice(&[good]).unwrap(),
        };
        assert_eq!(forward.validate(), Err(Error::ShapeMismatch));
    }

    #[test]
    fn a_shape_decodes_only_when_valid_and_in_the_same_bytes() {
        let shape = Shape::forwarding(2, 5, 3).unwrap();
        let bytes = postcard::to_allocvec(&shape).unwrap();
        assert_eq!(
            bytes,
            [2, 5, 3, 1],
            "the fields in order, as before they were private"
        );
        assert_eq!(postcard::from_bytes::<Shape>(&bytes), Ok(shape));
        for bad in [
            [0, 5, 3, 0],
            [3, 5, 3, 0],
            [1, 0, 3, 0],
            [1, 33, 3, 0],
            [1, 5, 33, 0],
        ] {
            assert!(
                postcard::from_bytes::<Shape>(&bad).is_err(),
                "{bad:?} decoded"
            );
        }
    }

    #[test]
    fn mean_specificity_of_a_rule_base() {
        let mut base: RuleBase<f32, 2> = RuleBase {
            shape: Shape::new(4, 1).unwrap(),
            classifiers: heapless::Vec::new(),
        };
        assert_eq!(base.mean_specificity(), 0.0);
        base.classifiers
            .push(Classifier::parse("1111 : 1", 1.0).unwrap())
            .unwrap();
        base.classifiers
            .push(Classifier::parse("1### : 1", 1.0).unwrap())
            .unwrap();
        assert!((base.mean_specificity() - 0.625).abs() < 1e-6);
    }
}
