//! Arbitrary bytes as a map file (`host_sim::env::world::Map::parse`).
//!
//! The bytes are parsed as text when they are UTF-8 (as the CLI reads a map
//! file); an error is formatted, as the CLI reports it, and a map that
//! parses is put in a world that runs a few cycles. Checked: nothing panics.

#![no_main]

use host_sim::env::world::{Map, World, WorldConfig};
use lcs_nostd::robot::{Direction, Move};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let map = match Map::parse(text) {
        Ok(map) => map,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let Ok(mut world) = World::new(map, WorldConfig::default(), 1) else {
        return;
    };
    for turn in 0..16u8 {
        let _ = world.percept();
        world.apply(Move {
            direction: Direction::N.clockwise(turn),
            speed: 1 + turn % 2,
        });
    }
});
