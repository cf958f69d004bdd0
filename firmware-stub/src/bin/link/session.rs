//! What the link program logs about a session: a `Hello` opening it, the
//! rules saved or restored on request, and refused requests with their [`ProtocolError`], rate-limited so that a
//! stream of garbage does not flood the console.

use lcs_nostd::protocol::{Envelope, Response};

/// Refusals logged one by one; after these, only the 2^k-th.
const REFUSALS_IN_FULL: u32 = 8;

/// The session log.
pub struct Log {
    refusals: u32,
}

impl Log {
    /// A log with no refusal counted yet.
    pub fn new() -> Self {
        Self { refusals: 0 }
    }

    /// Looks at one reply of the device and logs what is worth it.
    pub fn reply(&mut self, reply: &Envelope<Response>) {
        match &reply.body {
            Response::Hello(info) => {
                let (used, size) = firmware_stub::stack::high_water();
                defmt::info!(
                    "session open: seq {=u16}, protocol v{=u16}; stack used so far {=usize} of {=usize} bytes",
                    reply.seq,
                    info.version,
                    used,
                    size
                )
            }
            Response::Saved => defmt::info!("seq {=u16}: rules saved", reply.seq),
            Response::Loaded { found } => {
                defmt::info!(
                    "seq {=u16}: saved rules restored: {=bool}",
                    reply.seq,
                    found
                )
            }
            Response::Error(error) => {
                self.refusals = self.refusals.saturating_add(1);
                if worth_logging(self.refusals) {
                    defmt::warn!(
                        "refused seq {=u16}: {} (refusal {=u32} since boot)",
                        reply.seq,
                        error,
                        self.refusals
                    );
                }
            }
            _ => {}
        }
    }
}

/// Whether the `count`-th refusal is logged.
fn worth_logging(count: u32) -> bool {
    count <= REFUSALS_IN_FULL || count.is_power_of_two()
}
