//! When the host sends an unanswered request again: a retransmission
//! timeout estimated from measured round trips, as RFC 6298 does for TCP
//! (SRTT + 4 RTTVAR), with a floor, doubled on every loss; but the
//! variance term is held to SRTT, so the first wait is at most twice the
//! smoothed round trip. A resend costs the device a replay, a wait the
//! link's time: on a loaded host QEMU's round trips vary widely, and with
//! RFC 6298's full term one run of the lossy HIL test took 4 times the
//! clean one's time (docs/architecture.md).
//!
//! A link to a device in this process answers in microseconds, QEMU's UART
//! in about a millisecond, a board at 115,200 baud in several; one fixed
//! timeout would either stall a fast link on every lost frame or give up
//! on a slow one. Only round trips of requests sent once are measured
//! (Karn's rule): the answer to a resent request may be the first copy's.

use std::time::Duration;

/// The shortest wait: shorter would resend on a scheduler's jitter alone.
/// A spurious resend costs little (the device replays its answer), so the
/// floor is low enough that a lost frame on a fast link costs about as
/// much as a few round trips.
pub(super) const MIN_RTO: Duration = Duration::from_micros(100);

/// The wait before any round trip was measured (RFC 6298's).
pub(super) const INITIAL_RTO: Duration = Duration::from_secs(1);

/// Doublings at most: 2^10 times the estimate.
const MAX_BACKOFF: u32 = 10;

/// The estimate of one link's round trip.
#[derive(Clone, Copy, Debug)]
pub(super) struct RetransmitTimer {
    /// Smoothed round trip; `None` before the first measurement.
    srtt: Option<Duration>,
    /// Its mean deviation.
    rttvar: Duration,
    /// Losses since the last answer.
    backoff: u32,
}

impl RetransmitTimer {
    /// A timer that has measured nothing.
    pub(super) fn new() -> Self {
        Self {
            srtt: None,
            rttvar: Duration::ZERO,
            backoff: 0,
        }
    }

    /// How long to wait for an answer before sending again.
    pub(super) fn timeout(&self) -> Duration {
        let estimate = match self.srtt {
            None => INITIAL_RTO,
            Some(srtt) => (srtt + (4 * self.rttvar).min(srtt)).max(MIN_RTO),
        };
        estimate.saturating_mul(1 << self.backoff)
    }

    /// A round trip of a request sent once.
    pub(super) fn measured(&mut self, rtt: Duration) {
        match self.srtt {
            None => {
                self.srtt = Some(rtt);
                self.rttvar = rtt / 2;
            }
            Some(srtt) => {
                self.rttvar = (3 * self.rttvar + srtt.abs_diff(rtt)) / 4;
                self.srtt = Some((7 * srtt + rtt) / 8);
            }
        }
    }

    /// No answer in time: the next wait is twice as long.
    pub(super) fn lost(&mut self) {
        self.backoff = (self.backoff + 1).min(MAX_BACKOFF);
    }

    /// An answer came: the device is there, the waits are the estimate's
    /// again. (RFC 6298 keeps a doubled wait until a request sent once is
    /// measured; on QEMU under load that made a lost frame cost about five
    /// times as much, 2.18 times the clean run's time at 1% of each fault
    /// against 1.26, to cut a clean run's frames from 13,895 to 10,995: a
    /// resend costs a replay, a wait the link's time; docs/architecture.md.)
    pub(super) fn answered(&mut self) {
        self.backoff = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_timeout_follows_the_round_trips_with_a_floor_and_doubles_on_loss() {
        let mut timer = RetransmitTimer::new();
        assert_eq!(timer.timeout(), INITIAL_RTO);
        let ms = Duration::from_millis;
        timer.measured(ms(10));
        // SRTT 10 ms, RTTVAR 5 ms: 4 RTTVAR is held to SRTT.
        assert_eq!(timer.timeout(), ms(20));
        for _ in 0..50 {
            timer.measured(ms(10));
        }
        assert!(timer.timeout() < ms(11), "{:?}", timer.timeout());
        timer.lost();
        timer.lost();
        assert!(timer.timeout() >= ms(40));
        timer.answered();
        assert!(timer.timeout() < ms(11));
        for _ in 0..100 {
            timer.measured(Duration::from_micros(2));
        }
        assert_eq!(timer.timeout(), MIN_RTO);
        for _ in 0..20 {
            timer.lost();
        }
        assert_eq!(timer.timeout(), MIN_RTO * 1024);
    }
}
