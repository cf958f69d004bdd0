//! Arbitrary bytes as a rules file (`host_sim::report::rules_file::decode`).
//!
//! The bytes are decoded as they are, and again with their first four
//! bytes replaced by the magic and their last four by a correct CRC-32
//! (which a mutator would hardly ever hit by chance), so that the header
//! and the rules behind it are decoded too. A file that decodes is loaded
//! as the CLI loads it (the controller built from the header's parameters,
//! the rules restored) and makes a few frozen decisions. A rules file
//! written by `train` (`out/rules.lcsr`) is a good seed. Checked: nothing
//! panics.

#![no_main]

use host_sim::numeric::Numeric;
use host_sim::report::rules_file::{decode, decode_body, Header, MAGIC};
use host_sim::train::robot::{RobotHierarchy, RobotMonolithic, TrainMode};
use lcs_nostd::robot::{Controller, Direction, HierarchyRules, Percept, Plan};
use lcs_nostd::{RuleBase, Strength};
use libfuzzer_sys::fuzz_target;

/// A few decisions of `controller`, frozen, on percepts drawn from `seed`.
fn decide<S: Strength>(controller: &mut impl Controller<S>, seed: u64) {
    let mut rng = lcs_nostd::Xoshiro128::from_u64(seed);
    for _ in 0..8 {
        let percept = Percept {
            object: Direction::wrapping(rng.below(8) as u8),
            lair: Direction::wrapping(rng.below(8) as u8),
            obstacles: rng.below(256) as u8,
            emergency: rng.below(2) == 0,
            lost: rng.below(2) == 0,
        };
        let _ = controller.decide(&percept, &Plan::FROZEN);
    }
}

/// Loads the body as the CLI does (`session::load`) in strength type `S`.
fn load<S: Strength>(header: &Header, body: &[u8]) {
    match header.mode {
        TrainMode::Monolithic => {
            let Ok(rules) =
                decode_body::<RuleBase<S, { lcs_nostd::robot::TOTAL_RULES }>>(header, body)
            else {
                return;
            };
            let Ok(mut robot) = RobotMonolithic::<S>::new(header.params, header.seed) else {
                return;
            };
            if robot.restore(&rules).is_ok() {
                decide(&mut robot, header.seed);
            }
        }
        TrainMode::Modular | TrainMode::Holistic => {
            let decoded = decode_body::<HierarchyRules<S>>(header, body);
            let Ok(rules) = decoded else {
                return;
            };
            // The wiring the shapes tell; rules of no wiring restore into none.
            let Some(wiring) = rules.wiring() else {
                return;
            };
            let built = RobotHierarchy::<S>::new(header.params, header.seed, header.inputs, wiring);
            let Ok(mut robot) = built else {
                return;
            };
            if robot.restore(&rules).is_ok() {
                decide(&mut robot, header.seed);
            }
        }
    }
}

fn check(bytes: &[u8]) {
    let (header, body) = match decode(bytes) {
        Ok(decoded) => decoded,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    if let Some(numeric) = Numeric::named(&header.numeric) {
        host_sim::with_numeric!(numeric, S => load::<S>(&header, body));
    }
}

fuzz_target!(|data: &[u8]| {
    check(data);
    // The same bytes with the magic and the CRC-32 made right: a real rules
    // file (a good seed) stays as it is, and a mutation of one keeps
    // passing the checksum.
    let content = data.get(MAGIC.len()..data.len().saturating_sub(4));
    let mut file = MAGIC.to_vec();
    file.extend_from_slice(content.unwrap_or_default());
    let crc = lcs_nostd::protocol::crc32(&file);
    file.extend_from_slice(&crc.to_le_bytes());
    check(&file);
});
