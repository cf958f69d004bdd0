//! The learning rates in the strength type, converted once from the
//! [`Params`], for the auction and the credit to share.

use crate::params::{Brigade, Params};
use crate::strength::Strength;

/// The learning rates converted to the strength type.
#[derive(Clone, Copy, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub(crate) struct Rates<S> {
    pub bid_coefficient: S,
    pub specificity_weight: S,
    /// `1 - specificity_weight`.
    pub generality_floor: S,
    pub bid_noise: S,
    pub bid_tax: S,
    pub life_tax: S,
    pub discount: S,
    pub cover_threshold: S,
    /// `bid_coefficient`, `specificity_weight` and `generality_floor` lie in
    /// [0, 1] (as validated parameters give): the bid rate cannot saturate.
    pub unit_bid_factors: bool,
    /// [`Brigade::Bid`]: a consumer pays its bid, whatever it earned.
    pub pays_bid: bool,
}

impl<S: Strength> Rates<S> {
    /// All zero: a vacant system's ([`Params::VACANT`]).
    pub(crate) const VACANT: Self = Self {
        bid_coefficient: S::ZERO,
        specificity_weight: S::ZERO,
        generality_floor: S::ZERO,
        bid_noise: S::ZERO,
        bid_tax: S::ZERO,
        life_tax: S::ZERO,
        discount: S::ZERO,
        cover_threshold: S::ZERO,
        unit_bid_factors: false,
        pays_bid: false,
    };

    pub(crate) fn from_params(params: &Params) -> Self {
        let bid_coefficient = S::from_f32(params.bid_coefficient);
        let specificity_weight = S::from_f32(params.specificity_weight);
        let generality_floor = S::from_f32(1.0 - params.specificity_weight);
        let unit = |x: S| x >= S::ZERO && x <= S::from_f32(1.0);
        Self {
            bid_coefficient,
            specificity_weight,
            generality_floor,
            unit_bid_factors: unit(bid_coefficient)
                && unit(specificity_weight)
                && unit(generality_floor),
            bid_noise: S::from_f32(params.bid_noise),
            bid_tax: S::from_f32(params.bid_tax),
            life_tax: S::from_f32(params.life_tax),
            discount: S::from_f32(params.discount),
            cover_threshold: S::from_f32(params.cover_threshold),
            pays_bid: params.brigade == Brigade::Bid,
        }
    }
}
