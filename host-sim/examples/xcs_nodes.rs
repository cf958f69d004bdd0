//! How Wilson's XCS learns the two raw-wiring jobs the strength-based
//! learner falls short on (docs/architecture.md, "What the raw wiring
//! reaches"), each as a single-step problem on its verbatim inputs, judged
//! by the teacher's own signals (`host_sim::env::teacher`):
//!
//! - `FINAL`: `SELECT`'s move (4 bits) and the obstacle ring (8 bits)
//!   in, two actions (forward `SELECT`'s move or `AVOID`'s): right when it
//!   forwards `AVOID`'s exactly when the intended direction is blocked, the
//!   11-multiplexer's shape (three address bits, eight data bits);
//! - `AVOID`: `SELECT`'s move and the ring in, a move out (16 literal
//!   actions): right when it goes a way around at the intended speed
//!   ([`teacher::avoid_correct`]; docs/architecture.md's figures from this
//!   example were measured while the speed was not judged).
//!
//! Percepts are random: uniform bearings, a sparse ring (the AND of two
//! random bytes), an emergency one time in four.
//!
//! ```sh
//! cargo run --release -p host-sim --example xcs_nodes -- [pairs] [population] [seed]
//! ```

use host_sim::env::teacher;
use lcs_nostd::robot::{Direction, Move, Percept};
use lcs_nostd::xcs::{Xcs, XcsParams};
use lcs_nostd::{Message, Xoshiro128, I16F16};

const REWARD: f32 = 1000.0;
const WINDOW: usize = 1000;
const SLOTS: usize = 4000;

fn percept(rng: &mut Xoshiro128) -> (Percept, Move) {
    let word = rng.next_word();
    let emergency = (word >> 24) & 3 == 0;
    let p = Percept {
        object: Direction::wrapping(word as u8),
        lair: Direction::wrapping((word >> 3) as u8),
        obstacles: (word >> 8) as u8 & (word >> 16) as u8,
        emergency,
        lost: emergency && (word >> 26) & 1 == 1,
    };
    (p, teacher::intended(&p))
}

fn input(p: &Percept, intended: Move) -> Message {
    let mv = intended.to_message().bits();
    Message::new(mv | u32::from(p.obstacles) << 4, 12).unwrap()
}

/// Runs `pairs` explore/exploit pairs of one job; returns the first pair at
/// which the last 1000 exploit answers held 99% (95%) right ones and the
/// share right over the last 1000.
fn run(
    pairs: u32,
    population: u32,
    seed: u64,
    actions: u8,
    right: impl Fn(&Percept, Move, u8) -> bool,
) -> (Option<u32>, Option<u32>, f64, usize) {
    let params = XcsParams {
        max_population: population,
        eps0: REWARD / 100.0,
        ..XcsParams::DEFAULT
    };
    let mut xcs: Box<Xcs<I16F16, SLOTS>> = Box::new(Xcs::new(params, 12, actions, seed).unwrap());
    let mut rng = Xoshiro128::from_u64(seed ^ 0x5eed);
    let mut window = vec![false; WINDOW];
    let (mut to_95, mut to_99) = (None, None);
    for pair in 1..=pairs {
        for explore in [true, false] {
            let (p, intended) = percept(&mut rng);
            let decision = xcs.decide(input(&p, intended), explore).unwrap();
            let ok = right(&p, intended, decision.action);
            let paid = if ok {
                I16F16::from_num(REWARD)
            } else {
                I16F16::ZERO
            };
            xcs.reward(paid, true).unwrap();
            if !explore {
                window[pair as usize % WINDOW] = ok;
            }
        }
        let held = window.iter().filter(|&&r| r).count();
        if pair as usize >= WINDOW {
            if to_95.is_none() && held * 100 >= WINDOW * 95 {
                to_95 = Some(pair);
            }
            if to_99.is_none() && held * 100 >= WINDOW * 99 {
                to_99 = Some(pair);
            }
        }
    }
    let held = window.iter().filter(|&&r| r).count();
    (
        to_95,
        to_99,
        held as f64 / WINDOW as f64,
        xcs.classifiers().len(),
    )
}

fn main() {
    let mut args = std::env::args().skip(1).map(|a| a.parse::<u64>().unwrap());
    let pairs = args.next().unwrap_or(50_000) as u32;
    let population = args.next().unwrap_or(2000) as u32;
    let seed = args.next().unwrap_or(1);
    let final_job = |p: &Percept, intended: Move, action: u8| {
        // AVOID's move stands for any move other than the intended one.
        let around = Move {
            direction: intended.direction.clockwise(1),
            speed: intended.speed,
        };
        let posted = if action == 1 { around } else { intended };
        teacher::final_correct(p, intended, around, posted)
    };
    let avoid_job = |p: &Percept, intended: Move, action: u8| {
        let mv = Move::from_message(Message::new(u32::from(action), 4).unwrap()).unwrap();
        teacher::avoid_correct(p, intended, mv)
    };
    for (name, actions, job) in [
        (
            "FINAL",
            2u8,
            &final_job as &dyn Fn(&Percept, Move, u8) -> bool,
        ),
        ("AVOID", 16, &avoid_job),
    ] {
        let (to_95, to_99, last, macros) = run(pairs, population, seed, actions, job);
        println!(
            "{name}: {pairs} pairs, N={population}, seed {seed}: 95% at {to_95:?}, 99% at {to_99:?}, last 1000 {last:.3}, {macros} macro-classifiers"
        );
    }
}
