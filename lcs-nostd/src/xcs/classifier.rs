//! One XCS macro-classifier.

use super::mutation::MutationRates;
use crate::condition::Ternary;
use crate::strength::Strength;

/// A macro-classifier of XCS: a condition and an action with the
/// statistics of Butz and Wilson's description. It stands for `numerosity`
/// identical micro-classifiers.
///
/// ```
/// use lcs_nostd::xcs::XcsClassifier;
/// use lcs_nostd::Ternary;
///
/// let general = XcsClassifier::new(Ternary { care: 0b001, value: 0b001 }, 1, 10.0f32, 0.0, 0.01, 0);
/// let specific = XcsClassifier::new(Ternary { care: 0b011, value: 0b001 }, 1, 10.0f32, 0.0, 0.01, 0);
/// assert!(general.is_more_general(&specific));
/// assert!(!specific.is_more_general(&general));
/// assert!(!general.is_more_general(&general), "strictly more general only");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct XcsClassifier<S> {
    /// The condition over the input's bits (`care` clear: `#`).
    pub condition: Ternary,
    /// The action, below the learner's number of actions.
    pub action: u8,
    /// `p`, the payoff predicted.
    pub prediction: S,
    /// `eps`, the mean absolute error of the prediction.
    pub error: S,
    /// `F`, the fitness of the macro-classifier, in [0, 1].
    pub fitness: S,
    /// `num`, the micro-classifiers it stands for (at least 1).
    pub numerosity: u16,
    /// `exp`, the updates it has had.
    pub experience: u32,
    /// `as`, the mean size (in micro-classifiers) of its action sets.
    pub action_set_size: S,
    /// `ts`, the explore step of the last GA in one of its action sets.
    pub time_stamp: u32,
    /// Its own mutation rates under [`XcsMutation::SelfAdaptive`];
    /// [`MutationRates::UNUSED`] under a fixed rate (so a population saved
    /// under a fixed rate and restored under self-adaptive mutation starts
    /// at the lowest rates, 0.0005).
    ///
    /// [`XcsMutation::SelfAdaptive`]: crate::xcs::XcsMutation::SelfAdaptive
    pub mutation: MutationRates,
}

impl<S: Strength> XcsClassifier<S> {
    /// The same classifier, its values as `f32` (for reports and
    /// comparisons across strength types).
    pub fn to_f32(&self) -> XcsClassifier<f32> {
        XcsClassifier {
            condition: self.condition,
            action: self.action,
            prediction: self.prediction.to_f32(),
            error: self.error.to_f32(),
            fitness: self.fitness.to_f32(),
            numerosity: self.numerosity,
            experience: self.experience,
            action_set_size: self.action_set_size.to_f32(),
            time_stamp: self.time_stamp,
            mutation: self.mutation,
        }
    }

    /// A new classifier of numerosity 1, experience 0, action-set size 1,
    /// mutation rates unused.
    pub fn new(
        condition: Ternary,
        action: u8,
        prediction: S,
        error: S,
        fitness: S,
        time_stamp: u32,
    ) -> Self {
        Self {
            condition,
            action,
            prediction,
            error,
            fitness,
            numerosity: 1,
            experience: 0,
            action_set_size: S::from_ratio(1, 1),
            time_stamp,
            mutation: MutationRates::UNUSED,
        }
    }

    /// Whether the condition matches `bits`.
    #[inline]
    pub fn matches(&self, bits: u32) -> bool {
        self.condition.matches_bits(bits)
    }

    /// Butz and Wilson's IS MORE GENERAL: `self` has more `#` than `other`
    /// and agrees with it at every position `self` cares for (so it matches
    /// every input `other` matches, and more). Actions are not compared.
    pub fn is_more_general(&self, other: &Self) -> bool {
        let (general, specific) = (self.condition, other.condition);
        general.care.count_ones() < specific.care.count_ones()
            && general.care & !specific.care == 0
            && (general.value ^ specific.value) & general.care == 0
    }

    /// Same condition and action (the test insertion merges on).
    pub fn same_rule(&self, other: &Self) -> bool {
        self.action == other.action && self.condition == other.condition
    }
}
