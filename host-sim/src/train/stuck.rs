//! Stuck episodes: a robot that is "correct" move by move can still pace in
//! a dead end, because the teacher is greedy and local. The ratio does not
//! see that; this detector does.
//!
//! **Definition.** An episode is stuck once, for [`STUCK_CYCLES`]
//! consecutive cycles of it, none ending with a catch or an escape, the
//! robot's cells at the ends of those cycles number at most [`STUCK_CELLS`]
//! distinct cells. An episode counts once, however long it stays stuck. The
//! detector holds the last [`STUCK_CYCLES`] cells and nothing else, so its
//! memory and its work per cycle are bounded.

use crate::env::woods::Position;
use std::collections::VecDeque;

/// Cycles a stuck stretch lasts: longer than any detour around the paper's
/// obstacles, far shorter than an episode's limit.
pub const STUCK_CYCLES: usize = 30;

/// The most distinct cells a stuck stretch covers: an oscillation between
/// two cells, or a walk around a 2x2 square, but not a walk that gets
/// anywhere.
pub const STUCK_CELLS: usize = 4;

/// Watches one episode's cells for a stuck stretch.
#[derive(Clone, Debug, Default)]
pub struct StuckDetector {
    /// The robot's cells at the ends of the episode's last cycles, at most
    /// [`STUCK_CYCLES`], oldest first.
    recent: VecDeque<Position>,
    /// The episode has been found stuck already.
    found: bool,
}

impl StuckDetector {
    /// Records the robot's cell at the end of a cycle that did not end with
    /// a catch or an escape; `true` the first time in the episode that the
    /// last [`STUCK_CYCLES`] cells are at most [`STUCK_CELLS`] distinct.
    pub fn step(&mut self, cell: Position) -> bool {
        if self.recent.len() == STUCK_CYCLES {
            self.recent.pop_front();
        }
        self.recent.push_back(cell);
        if self.found || self.recent.len() < STUCK_CYCLES {
            return false;
        }
        self.found = few_cells(&self.recent);
        self.found
    }

    /// Forgets the episode: the next cell starts a new one.
    pub fn new_episode(&mut self) {
        self.recent.clear();
        self.found = false;
    }
}

/// Whether `cells` holds at most [`STUCK_CELLS`] distinct cells.
fn few_cells(cells: &VecDeque<Position>) -> bool {
    let mut seen: Vec<Position> = Vec::with_capacity(STUCK_CELLS + 1);
    for &cell in cells {
        if !seen.contains(&cell) {
            seen.push(cell);
            if seen.len() > STUCK_CELLS {
                return false;
            }
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: usize, y: usize) -> Position {
        Position { x, y }
    }

    /// The cycle (1-based) at which `path` is first found stuck, if ever.
    fn stuck_at(path: &[Position]) -> Option<usize> {
        let mut detector = StuckDetector::default();
        path.iter()
            .position(|&cell| detector.step(cell))
            .map(|i| i + 1)
    }

    #[test]
    fn an_oscillation_between_two_cells_is_stuck() {
        let path: Vec<Position> = (0..100).map(|i| at(5 + i % 2, 3)).collect();
        assert_eq!(stuck_at(&path), Some(STUCK_CYCLES));
        // Counted once: the detector does not fire again in the episode.
        let mut detector = StuckDetector::default();
        let fired = path.iter().filter(|&&cell| detector.step(cell)).count();
        assert_eq!(fired, 1);
        // A new episode starts afresh.
        detector.new_episode();
        assert_eq!(
            path.iter().position(|&cell| detector.step(cell)),
            Some(STUCK_CYCLES - 1)
        );
    }

    #[test]
    fn a_walk_around_a_square_is_stuck_but_five_cells_are_not() {
        let square = [at(0, 0), at(1, 0), at(1, 1), at(0, 1)];
        let path: Vec<Position> = (0..60).map(|i| square[i % 4]).collect();
        assert_eq!(stuck_at(&path), Some(STUCK_CYCLES));
        let pentagon = [at(0, 0), at(1, 0), at(2, 1), at(1, 2), at(0, 1)];
        let path: Vec<Position> = (0..200).map(|i| pentagon[i % 5]).collect();
        assert_eq!(stuck_at(&path), None);
    }

    #[test]
    fn a_straight_walk_is_not_stuck() {
        let path: Vec<Position> = (0..100).map(|x| at(x, 7)).collect();
        assert_eq!(stuck_at(&path), None);
    }

    #[test]
    fn a_long_walk_that_revisits_after_progress_is_not_stuck() {
        // Twenty cells east, twenty back west, and again: every cell is
        // visited many times, but any 30 cycles cover far more than 4 cells.
        let there: Vec<Position> = (0..20).map(|x| at(x, 2)).collect();
        let back: Vec<Position> = there.iter().rev().copied().collect();
        let path: Vec<Position> = there
            .iter()
            .chain(&back)
            .cycle()
            .take(200)
            .copied()
            .collect();
        assert_eq!(stuck_at(&path), None);
    }

    #[test]
    fn a_pause_that_ends_in_time_is_not_stuck() {
        // Waiting on one cell, then walking on: the first 30 cycles cover
        // the cell and 4 more, so no stretch of 30 is stuck.
        let pause = STUCK_CYCLES - STUCK_CELLS;
        let mut path = vec![at(3, 3); pause];
        path.extend((4..40).map(|x| at(x, 3)));
        assert_eq!(stuck_at(&path), None);
        // One more cycle of waiting, and the first 30 cover 4 cells.
        path.insert(0, at(3, 3));
        assert_eq!(stuck_at(&path), Some(STUCK_CYCLES));
    }
}
