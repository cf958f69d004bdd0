//! Helpers shared by the integration tests in `tests/`: a percept stream, frame
//! building.

use lcs_nostd::protocol::{encode, Envelope, Response, MAX_FRAME};
use lcs_nostd::robot::{Node, Percept, Trace, NODES};
use lcs_nostd::Xoshiro128;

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

/// A deterministic credit signal for link tests: chasing the right way, selecting right.
pub fn credit_of(trace: &Trace, percept: &Percept) -> [bool; NODES] {
    let mut credit = [false; NODES];
    credit[Node::Chase as usize] = trace.chase.is_some_and(|m| m.direction == percept.object);
    credit[Node::Select as usize] = trace.chose_escape == percept.lost;
    credit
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
