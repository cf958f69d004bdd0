//! The self-test: one 64-classifier system learns to copy the first bit of a
//! 16-bit percept for [`LEARNING_STEPS`] steps, then is tested on 100
//! exploit steps; the report line gives its accuracy and a checksum of its
//! rule base, so host and target runs can be compared.

use crate::console::{self, text};
use crate::{Number, CLASSIFIERS};
use lcs_nostd::{ClassifierSystem, Message, Mode, Params, Shape, Strength, SystemSlot, Xoshiro128};
use static_cell::ConstStaticCell;

/// Learning steps before the test.
pub const LEARNING_STEPS: u32 = 6000;
/// Mostly-general random rules: only one of the 16 percept bits matters here.
const PARAMS: Params = Params {
    dont_care: 0.8,
    ..Params::DEFAULT
};

/// The system the self-test trains.
pub type System = ClassifierSystem<Number, CLASSIFIERS>;

/// A trained system and the environment it learned in.
pub struct SelfTest {
    /// The system, in static memory.
    pub lcs: &'static mut System,
    /// The percepts' generator, where the test left it.
    pub env: Xoshiro128,
    /// Right answers out of the 100 exploit steps.
    pub correct: u32,
}

/// The reward for a right first bit.
pub fn reward() -> Number {
    Number::from_f32(100.0)
}

/// The next percept: 16 random bits (the run ends with failure if the
/// message cannot be made).
pub fn percept(env: &mut Xoshiro128) -> Message {
    match Message::new(env.next_word(), 16) {
        Ok(message) => message,
        Err(_) => console::exit(false),
    }
}

/// The system, built in place in static memory: by value it would take two
/// more copies of it on the stack, which on the micro:bit's 16 KiB the
/// measure program's robot hierarchy leaves no room for. Ends the run with
/// failure on a second call.
fn build() -> &'static mut System {
    // All zero bytes, so in .bss.
    #[unsafe(link_section = ".bss.system")]
    static SLOT: ConstStaticCell<SystemSlot<Number, CLASSIFIERS>> =
        ConstStaticCell::new(SystemSlot::new());
    let Some(slot) = SLOT.try_take() else {
        console::exit(false)
    };
    match Shape::new(16, 4).and_then(|shape| slot.start(shape, PARAMS, 1)) {
        Ok(lcs) => lcs,
        Err(_) => {
            text::log(format_args!("bad configuration"));
            console::exit(false)
        }
    }
}

impl SelfTest {
    /// Trains and tests the system and prints the report line
    /// (`firmware-stub ok: ...`). Ends the run with failure if the system
    /// cannot be built, or on a second call (the system is a singleton).
    pub fn run() -> Self {
        let lcs = build();
        let mut env = Xoshiro128::from_u64(2);
        let reward = reward();
        for _ in 0..LEARNING_STEPS {
            let input = percept(&mut env);
            if let Ok(decision) = lcs.step(&[input], Mode::Explore) {
                if decision.action.bit(0) == input.bit(0) {
                    lcs.reward(reward);
                }
            }
            lcs.end_episode();
        }
        let mut correct = 0;
        for _ in 0..100 {
            let input = percept(&mut env);
            if let Ok(decision) = lcs.step(&[input], Mode::Exploit) {
                correct += (decision.action.bit(0) == input.bit(0)) as u32;
            }
        }
        let checksum = lcs.classifiers().iter().fold(0u32, |sum, c| {
            let condition = c.conditions[0];
            sum.rotate_left(5) ^ condition.care ^ condition.value ^ c.action.value
        });
        text::log(format_args!(
            "firmware-stub ok: {} {} classifiers, {} learning steps, exploit {}/100, rules {:08x}",
            Number::NAME,
            CLASSIFIERS,
            LEARNING_STEPS,
            correct,
            checksum
        ));
        SelfTest { lcs, env, correct }
    }

    /// Whether the system learned: chance is 50/100, a working learner lands
    /// at 80 to 100.
    pub fn passed(&self) -> bool {
        self.correct >= 70
    }
}
