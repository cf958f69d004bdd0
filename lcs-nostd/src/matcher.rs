//! Step 1 of the cycle: which message of the list each condition of a rule
//! matches, prepared once per list so the test per rule is cheap.
//!
//! Three ways, chosen by the list and the shape, all giving the first
//! matching message of the list for each condition:
//!
//! - one message and one condition: the masks alone;
//! - at most four messages of at most eight bits (the robot's coordinators):
//!   the messages packed one per byte of a word, so a condition is tested
//!   against all of them at once (SWAR) and the first match is the lowest
//!   zero byte;
//! - otherwise: each condition against each message in turn.

use crate::classifier::{Classifier, MAX_CONDITIONS};
use crate::condition::Ternary;
use crate::message::Message;
use core::ops::ControlFlow;

/// No list index: a condition past the shape's count.
pub(crate) const NO_SOURCE: u8 = u8::MAX;

/// `1` in every byte: multiplying a byte by it copies it into every lane.
const LANE_ONES: u32 = 0x0101_0101;

/// A message list ready for matching, for a shape of `conditions` conditions.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Matcher<'a> {
    /// One message, one condition.
    Single(u32),
    /// Messages in the bytes of `lanes` (message `i` in byte `i`); `used`
    /// holds the top bit of each byte that holds a message.
    Packed {
        lanes: u32,
        used: u32,
        conditions: usize,
    },
    /// Any other list.
    General(&'a [Message], usize),
}

impl<'a> Matcher<'a> {
    /// Prepares `list` (of messages of the conditions' width, as
    /// [`ClassifierSystem`](crate::ClassifierSystem) checks) for rules of
    /// `conditions` conditions.
    pub(crate) fn new(list: &'a [Message], conditions: usize) -> Self {
        let conditions = conditions.min(MAX_CONDITIONS);
        match list {
            [message] if conditions == 1 => return Matcher::Single(message.bits()),
            _ => {}
        }
        if !list.is_empty() && list.len() <= 4 && list.iter().all(|m| m.len() <= 8) {
            let lanes = list
                .iter()
                .enumerate()
                .fold(0, |lanes, (i, m)| lanes | m.bits() << (8 * i));
            let used = 0x8080_8080 >> (8 * (4 - list.len()));
            return Matcher::Packed {
                lanes,
                used,
                conditions,
            };
        }
        Matcher::General(list, conditions)
    }

    /// The list index of the first message each condition matches, or
    /// `None` when one matches none (`NO_SOURCE` past the conditions).
    #[inline]
    pub(crate) fn sources(
        &self,
        conditions: &[Ternary; MAX_CONDITIONS],
    ) -> Option<[u8; MAX_CONDITIONS]> {
        match *self {
            Matcher::Single(bits) => conditions[0].matches_bits(bits).then_some([0, NO_SOURCE]),
            Matcher::Packed {
                lanes,
                used,
                conditions: count,
            } => {
                let mut sources = [NO_SOURCE; MAX_CONDITIONS];
                for (source, condition) in sources.iter_mut().zip(&conditions[..count]) {
                    *source = first_zero_lane(lanes, used, condition)?;
                }
                Some(sources)
            }
            Matcher::General(list, count) => {
                first_sources(list.iter().map(|m| m.bits()), conditions, count)
            }
        }
    }
}

impl Matcher<'_> {
    /// [`Matcher::sources`] of conditions that match: only for a rule of
    /// the match set. A single list is not tested (its one message is the
    /// source); on another, conditions that match nothing give `NO_SOURCE`
    /// throughout.
    #[inline]
    pub(crate) fn matched_sources(
        &self,
        conditions: &[Ternary; MAX_CONDITIONS],
    ) -> [u8; MAX_CONDITIONS] {
        match self {
            Matcher::Single(_) => [0, NO_SOURCE],
            _ => self
                .sources(conditions)
                .unwrap_or([NO_SOURCE; MAX_CONDITIONS]),
        }
    }

    /// Calls `matched` with the index, the rule and the sources of every
    /// rule of `rules` that matches, in order. The way is chosen once, not
    /// per rule.
    #[inline]
    pub(crate) fn each_match<S>(
        &self,
        rules: &[Classifier<S>],
        mut matched: impl FnMut(usize, &Classifier<S>, [u8; MAX_CONDITIONS]),
    ) {
        let _ = self.try_each_match(rules.iter().enumerate(), |index, rule, sources| {
            matched(index, rule, sources);
            ControlFlow::<()>::Continue(())
        });
    }

    /// The indices of the rules of `rules` (at most `N`) that match, in
    /// order, into `matched` (what it held before is dropped).
    pub(crate) fn collect<S, const N: usize>(
        &self,
        rules: &[Classifier<S>],
        matched: &mut heapless::Vec<u16, N>,
    ) {
        match *self {
            Matcher::Single(bits) => keep_flagged(
                matched,
                rules
                    .iter()
                    .enumerate()
                    .map(|(index, rule)| (index as u16, rule.conditions[0].matches_bits(bits))),
            ),
            Matcher::Packed { .. } | Matcher::General(..) => {
                matched.clear();
                self.each_match(rules, |index, _, _| {
                    // At most N rules, so the match set cannot overflow.
                    let _ = matched.push(index as u16);
                });
            }
        }
    }

    /// The first rule of `order` (indices into `rules`) that matches, and
    /// its sources.
    #[inline]
    pub(crate) fn first_match<S>(
        &self,
        rules: &[Classifier<S>],
        order: &[u16],
    ) -> Option<(u16, [u8; MAX_CONDITIONS])> {
        let candidates = order
            .iter()
            .map(|&index| (index as usize, &rules[index as usize]));
        match self.try_each_match(candidates, |index, _, sources| {
            ControlFlow::Break((index as u16, sources))
        }) {
            ControlFlow::Break(found) => Some(found),
            ControlFlow::Continue(()) => None,
        }
    }

    /// Calls `matched` with each of `candidates` (an index and its rule)
    /// that matches, in order, until it breaks.
    #[inline]
    fn try_each_match<'r, S: 'r, B>(
        &self,
        candidates: impl Iterator<Item = (usize, &'r Classifier<S>)>,
        mut matched: impl FnMut(usize, &'r Classifier<S>, [u8; MAX_CONDITIONS]) -> ControlFlow<B>,
    ) -> ControlFlow<B> {
        match *self {
            Matcher::Single(bits) => {
                for (index, rule) in candidates {
                    if rule.conditions[0].matches_bits(bits) {
                        matched(index, rule, [0, NO_SOURCE])?;
                    }
                }
            }
            Matcher::Packed {
                lanes,
                used,
                conditions: 2,
            } => {
                // The robot's coordinators: two conditions, unrolled.
                for (index, rule) in candidates {
                    let [first, second] = &rule.conditions;
                    let Some(a) = first_zero_lane(lanes, used, first) else {
                        continue;
                    };
                    if let Some(b) = first_zero_lane(lanes, used, second) {
                        matched(index, rule, [a, b])?;
                    }
                }
            }
            Matcher::Packed { .. } | Matcher::General(..) => {
                for (index, rule) in candidates {
                    if let Some(sources) = self.sources(&rule.conditions) {
                        matched(index, rule, sources)?;
                    }
                }
            }
        }
        ControlFlow::Continue(())
    }
}

/// Whether [`keep_flagged`] takes no branch per item: on a host, where a
/// mispredicted branch costs more than the work it skips; not on a
/// bare-metal target (a Cortex-M here), whose short pipeline makes a branch
/// cheap (there writing every item made a 64-rule system's exploit step
/// about a fifth dearer on the M4F). Both give the same set.
const BRANCH_FREE: bool = cfg!(not(target_os = "none"));

/// Sets `into` to the indices of `flagged` (at most `N` items) whose flag
/// is set, in order: a match set, an action set.
#[inline]
pub(crate) fn keep_flagged<const N: usize>(
    into: &mut heapless::Vec<u16, N>,
    flagged: impl ExactSizeIterator<Item = (u16, bool)>,
) {
    keep_tagged(into, flagged.map(|(index, keep)| (index, keep, 0)));
}

/// [`keep_flagged`] for items that carry a tag each, and the OR of the kept
/// items' tags (XCS's match set: the actions it advocates, as bits).
#[inline]
pub(crate) fn keep_tagged<const N: usize>(
    into: &mut heapless::Vec<u16, N>,
    tagged: impl ExactSizeIterator<Item = (u16, bool, u32)>,
) -> u32 {
    keep_tagged_as::<BRANCH_FREE, N>(into, tagged)
}

#[inline]
fn keep_tagged_as<const WITHOUT_BRANCHES: bool, const N: usize>(
    into: &mut heapless::Vec<u16, N>,
    tagged: impl ExactSizeIterator<Item = (u16, bool, u32)>,
) -> u32 {
    // More would make the two ways differ: the first N items against the
    // first N flagged ones.
    debug_assert!(tagged.len() <= N, "more items than the set can hold");
    into.clear();
    let mut tags = 0;
    if WITHOUT_BRANCHES {
        // Each index is written at the end of the set and kept if flagged.
        let _ = into.resize(tagged.len().min(N), 0);
        let mut len = 0;
        for (index, keep, tag) in tagged.take(N) {
            into[len] = index;
            len += usize::from(keep);
            tags |= tag & 0u32.wrapping_sub(u32::from(keep));
        }
        into.truncate(len);
    } else {
        for (index, keep, tag) in tagged {
            if keep {
                // At most N items, so the set cannot overflow.
                let _ = into.push(index);
                tags |= tag;
            }
        }
    }
    tags
}

/// The index of the first message of `list` (as bits) each of the first
/// `count` conditions matches, or `None` when one matches none (`NO_SOURCE`
/// past `count`). Any list, no preparation: for a rule or two.
pub(crate) fn first_sources(
    list: impl Iterator<Item = u32> + Clone,
    conditions: &[Ternary; MAX_CONDITIONS],
    count: usize,
) -> Option<[u8; MAX_CONDITIONS]> {
    let mut sources = [NO_SOURCE; MAX_CONDITIONS];
    for (source, condition) in sources.iter_mut().zip(&conditions[..count]) {
        let at = list.clone().position(|bits| condition.matches_bits(bits))?;
        *source = at as u8;
    }
    Some(sources)
}

/// The first byte of `lanes` (among `used`) that `condition` matches.
/// A byte matches when `(byte ^ value) & care` is zero; `x - 1 & !x` sets
/// the top bit of the lowest zero byte (higher ones may be set by its
/// borrow, which does not change the lowest).
#[inline]
fn first_zero_lane(lanes: u32, used: u32, condition: &Ternary) -> Option<u8> {
    // Conditions of at most eight bits: each mask fills one byte per copy.
    let differ =
        (lanes ^ condition.value.wrapping_mul(LANE_ONES)) & condition.care.wrapping_mul(LANE_ONES);
    let zero = differ.wrapping_sub(LANE_ONES) & !differ & used;
    (zero != 0).then(|| (zero.trailing_zeros() / 8) as u8)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// What the matcher must give: for each condition, the first message it matches.
    fn naive(
        list: &[Message],
        conditions: &[Ternary; MAX_CONDITIONS],
        count: usize,
    ) -> Option<[u8; MAX_CONDITIONS]> {
        let mut sources = [NO_SOURCE; MAX_CONDITIONS];
        for k in 0..count {
            sources[k] = list
                .iter()
                .position(|m| conditions[k].matches_bits(m.bits()))? as u8;
        }
        Some(sources)
    }

    fn case() -> impl Strategy<Value = (u8, Vec<u32>, [(u32, u32); MAX_CONDITIONS], usize)> {
        (1u8..=12, 1usize..=6, 1usize..=MAX_CONDITIONS).prop_flat_map(|(bits, len, count)| {
            let word = 0u32..(1 << bits);
            (
                Just(bits),
                proptest::collection::vec(word.clone(), len),
                [(word.clone(), word.clone()), (word.clone(), word)],
                Just(count),
            )
        })
    }

    proptest! {
        #[test]
        fn every_way_finds_the_first_match((bits, words, masks, count) in case()) {
            let list: Vec<Message> = words.iter().map(|&w| Message::new(w, bits).unwrap()).collect();
            let conditions = masks.map(|(care, value)| Ternary::new(care, value, bits));
            let matcher = Matcher::new(&list, count);
            prop_assert_eq!(matcher.sources(&conditions), naive(&list, &conditions, count));
        }

        #[test]
        fn each_match_and_collect_give_exactly_the_rules_that_match_and_first_match_the_first(
            (bits, words, masks, count) in case(),
            others in proptest::collection::vec(proptest::array::uniform2((0u32..4096, 0u32..4096)), 0..40),
            keys in proptest::collection::vec(any::<u16>(), 41),
        ) {
            let list: Vec<Message> = words.iter().map(|&w| Message::new(w, bits).unwrap()).collect();
            let rule = |masks: [(u32, u32); MAX_CONDITIONS]| Classifier {
                conditions: masks.map(|(care, value)| Ternary::new(care, value, bits)),
                action: Ternary::new(0, 0, 1),
                strength: 0.0f32,
            };
            let rules: Vec<Classifier<f32>> = core::iter::once(rule(masks)).chain(others.into_iter().map(rule)).collect();
            let matcher = Matcher::new(&list, count);
            let mut visited = Vec::new();
            matcher.each_match(&rules, |index, _, sources| visited.push((index, sources)));
            let expected: Vec<(usize, [u8; MAX_CONDITIONS])> = (0..rules.len())
                .filter_map(|i| Some((i, naive(&list, &rules[i].conditions, count)?)))
                .collect();
            prop_assert_eq!(&visited, &expected);
            // The match set, over whatever an earlier list left in it.
            let mut set: heapless::Vec<u16, 41> = (0..7).collect();
            matcher.collect(&rules, &mut set);
            let indices: Vec<u16> = expected.iter().map(|&(i, _)| i as u16).collect();
            prop_assert_eq!(set.as_slice(), indices.as_slice());
            // Both ways of keeping them, each with the OR of the kept tags.
            let tag = |i: usize| 1u32 << (i % 32);
            let flags = || (0..rules.len()).map(|i| (i as u16, expected.iter().any(|&(e, _)| e == i), tag(i)));
            let tags = expected.iter().fold(0, |tags, &(i, _)| tags | tag(i));
            let mut set: heapless::Vec<u16, 41> = (0..7).collect();
            prop_assert_eq!(keep_tagged_as::<false, 41>(&mut set, flags()), tags);
            prop_assert_eq!(set.as_slice(), indices.as_slice());
            let mut set: heapless::Vec<u16, 41> = (0..7).collect();
            prop_assert_eq!(keep_tagged_as::<true, 41>(&mut set, flags()), tags);
            prop_assert_eq!(set.as_slice(), indices.as_slice());
            for &(i, _) in &expected {
                prop_assert_eq!(Some(matcher.matched_sources(&rules[i].conditions)), naive(&list, &rules[i].conditions, count));
            }
            // Any order of the rules: the first of it that matches.
            let mut order: Vec<u16> = (0..rules.len() as u16).collect();
            order.sort_by_key(|&i| keys[i as usize]);
            let first = order
                .iter()
                .find_map(|&i| Some((i, naive(&list, &rules[i as usize].conditions, count)?)));
            prop_assert_eq!(matcher.first_match(&rules, &order), first);
        }
    }

    #[test]
    fn packs_short_lists_of_narrow_messages() {
        let m = |bits: &str| Message::from_str_bits(bits).unwrap();
        let narrow = [m("0110011"), m("1000000"), m("0000000")];
        assert!(matches!(Matcher::new(&narrow, 2), Matcher::Packed { .. }));
        assert!(matches!(Matcher::new(&narrow[..1], 1), Matcher::Single(_)));
        let wide = [m("000000000"), m("000000001")];
        assert!(matches!(Matcher::new(&wide, 2), Matcher::General(..)));
        let long = [m("01"); 5];
        assert!(matches!(Matcher::new(&long, 1), Matcher::General(..)));
        // A zero message in the lowest byte borrows into the next: the
        // lowest match still wins.
        let all = Ternary::new(0x7F, 0, 7);
        let conditions = [all, all];
        assert_eq!(Matcher::new(&narrow, 2).sources(&conditions), Some([2, 2]));
        assert_eq!(Matcher::new(&narrow[..2], 2).sources(&conditions), None);
        let zero = [m("0000000"), m("0000000"), m("1111111")];
        assert_eq!(Matcher::new(&zero, 2).sources(&conditions), Some([0, 0]));
    }
}
