#![doc = include_str!("../README.md")]
#![cfg_attr(not(test), no_std)]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![deny(missing_docs)]
#![warn(
    missing_debug_implementations,
    clippy::missing_errors_doc,
    clippy::missing_panics_doc
)]
#![forbid(unsafe_code)]

mod auction;
pub mod checksum;
pub mod classifier;
pub mod condition;
mod credit;
mod discovery;
pub mod error;
mod limits;
mod matcher;
pub mod message;
pub mod params;
pub mod protocol;
mod rates;
pub mod rng;
pub mod robot;
pub mod storage;
pub mod strength;
pub mod system;
pub mod xcs;

pub use classifier::{Classifier, RuleBase, Shape, MAX_CONDITIONS};
pub use condition::{Condition, Ternary};
pub use error::{Error, Param, ParamError, Range};
pub use fixed::types::{I16F16, I20F12};
pub use message::{Message, MessageList, MAX_BITS};
pub use params::{Brigade, Credit, Params, Selection};
pub use rng::{EngineRng, Xoshiro128};
pub use strength::{Arith, Strength};
pub use system::{ClassifierSystem, Decision, Mode, Stats, SystemSlot, MAX_LIST};
