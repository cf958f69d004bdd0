//! UARTE0 of the nRF52833 (nRF52833 Product Specification, "UARTE"),
//! through `nrf52833-hal`'s blocking [`Uarte`]: 8 data bits, no parity, one
//! stop bit, no flow control, [`BAUD`].
//!
//! The UARTE moves bytes by EasyDMA only, to and from RAM: a read is a
//! one-byte transfer into the caller's buffer (on the stack: RAM), and a
//! write copies the bytes into a RAM chunk first, since the caller's may
//! be in flash. Between two reads the receiver stays on; what arrives in the
//! meantime waits in its small RX FIFO for the next transfer, and what does
//! not fit there is lost as an overrun ([`Uarte0::take_rx_overrun`]). The
//! link's host sends a request and then waits for the answer, so the
//! firmware reads a frame byte by byte as it arrives. Not checked on a
//! board: none is attached where this is built (docs/target.md).

use core::convert::Infallible;
use nrf52833_hal::gpio::{Floating, Input, Output, Pin, PushPull};
use nrf52833_hal::pac::UARTE0;
use nrf52833_hal::uarte::{Baudrate, Parity, Pins, Uarte};

/// The line rate [`Uarte0`] is set up for.
pub const BAUD: Baudrate = Baudrate::BAUD115200;

/// Bytes sent by one EasyDMA transfer of [`embedded_io::Write::write`] (a
/// buffer on the stack; the link's frames take a few).
const CHUNK: usize = 64;

/// UARTE0, blocking. Implements the `embedded-io` traits:
///
/// - [`Read::read`](embedded_io::Read::read) blocks until one byte has
///   arrived and returns it (a read is a one-byte transfer);
/// - [`Write::write`](embedded_io::Write::write) sends up to 64 bytes and
///   returns once the transmitter has stopped after them;
/// - [`Write::flush`](embedded_io::Write::flush) has nothing left to wait for.
///
/// None of them fails: the error type is [`Infallible`], as on the QEMU board.
pub struct Uarte0 {
    uarte: Uarte<UARTE0>,
}

impl Uarte0 {
    /// Connects TXD and RXD, sets [`BAUD`] and enables UARTE0, interrupts off.
    pub(super) fn new(
        uarte: UARTE0,
        txd: Pin<Output<PushPull>>,
        rxd: Pin<Input<Floating>>,
    ) -> Self {
        let pins = Pins {
            rxd,
            txd,
            cts: None,
            rts: None,
        };
        let mut uart = Uarte0 {
            uarte: Uarte::new(uarte, pins, Parity::EXCLUDED, BAUD),
        };
        uart.take_rx_overrun();
        uart
    }

    /// Waits for a byte and returns it.
    pub fn read_byte(&mut self) -> u8 {
        let mut byte = [0u8];
        // A one-byte buffer is never too small or too long for EasyDMA, and
        // its transfer ends (ENDRX) with that byte unless the receiver is
        // stopped, which nothing here does: should one end without it,
        // the next one waits for the byte.
        while self.uarte.read(&mut byte).is_err() {}
        byte[0]
    }

    /// Sends `bytes` (at most [`CHUNK`]: more is cut off) through a RAM
    /// buffer and waits until the transmitter has stopped after them.
    fn write_chunk(&mut self, bytes: &[u8]) -> usize {
        let count = bytes.len().min(CHUNK);
        let mut chunk = [0u8; CHUNK];
        chunk[..count].copy_from_slice(&bytes[..count]);
        // The HAL refuses only an empty buffer, one longer than EasyDMA's
        // 255 bytes, or one outside RAM; this one is neither.
        let sent = self.uarte.write(&chunk[..count]);
        debug_assert!(sent.is_ok(), "UARTE0 refused a RAM chunk: {sent:?}");
        count
    }

    /// Whether a received byte was lost since the last call (it arrived
    /// while the RX FIFO was full); clears the flag.
    pub fn take_rx_overrun(&mut self) -> bool {
        // SAFETY: ERRORSRC of UARTE0 (always mapped), read and cleared by
        // writing 1 to the bit: it affects no Rust-visible memory, and this
        // driver, which owns UARTE0, is the only code touching it.
        let uarte = unsafe { &*UARTE0::ptr() };
        let overrun = uarte.errorsrc.read().overrun().is_present();
        if overrun {
            uarte.errorsrc.write(|w| w.overrun().present());
        }
        overrun
    }
}

impl embedded_io::ErrorType for Uarte0 {
    type Error = Infallible;
}

impl embedded_io::Read for Uarte0 {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Infallible> {
        let Some(first) = buf.first_mut() else {
            return Ok(0);
        };
        *first = self.read_byte();
        Ok(1)
    }
}

impl embedded_io::Write for Uarte0 {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        if buf.is_empty() {
            return Ok(0);
        }
        Ok(self.write_chunk(buf))
    }

    fn flush(&mut self) -> Result<(), Infallible> {
        // `write` returns only once its bytes are out.
        Ok(())
    }
}
