//! Helpers shared by the integration tests in `tests/`: a percept stream, frame
//! building.

use lcs_nostd::protocol::{encode, Envelope, Response, MAX_FRAME};
use lcs_nostd::robot::{Percept, Trace, NODES};
use lcs_nostd::{Strength, Xoshiro128};

/// A reproducible stream of percepts (obstacles sparse, emergencies and losses common).
pub fn percepts(seed: u64) -> impl FnMut() -> Percept {
    let mut rng = Xoshiro128::from_u64(seed);
    move || Percept {
        object: rng.below(8) as u8,
        lair: rng.below(8) as u8,
        obstacles: (rng.next_word() & rng.next_word() & 0xFF) as u8,
        emergency: rng.below(3) == 0,
        lost: rng.below(6) == 0,
    }
}

/// A deterministic teacher for link tests: each node that learned gets 100
/// for a right message and -100 for a wrong one (its own signal).
pub fn rewards_of(trace: &Trace, percept: &Percept) -> [f32; NODES] {
    let own = host_sim::env::teacher::own_correct(percept, trace);
    std::array::from_fn(|n| match (trace.learned[n], own[n]) {
        (true, Some(true)) => 100.0,
        (true, Some(false)) => -100.0,
        _ => 0.0,
    })
}

/// [`rewards_of`] in strength type `S`, as the device converts them.
pub fn rewards_in<S: Strength>(rewards: &[f32; NODES]) -> [S; NODES] {
    rewards.map(S::from_f32)
}

/// The trace in a response; panics on anything else.
pub fn trace_of(response: Response) -> Trace {
    match response {
        Response::Trace(t) => t,
        other => panic!("expected a trace, got {other:?}"),
    }
}

/// The bytes of one frame holding `body` numbered `seq`.
pub fn frame<T: serde::Serialize>(seq: u16, body: T) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME];
    encode(&Envelope { seq, body }, &mut buf).unwrap().to_vec()
}
