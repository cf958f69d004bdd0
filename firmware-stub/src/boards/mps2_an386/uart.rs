//! CMSDK APB UART0 of `mps2-an386` (ARM DDI 0479, "APB UART"): a one-byte
//! transmit holding register and a one-byte receive buffer, polled.
//!
//! QEMU's model (`cmsdk-apb-uart`) moves a transmitted byte to the chardev at
//! once and only accepts the next received byte once `DATA` has been read, so
//! under QEMU nothing is lost as long as the guest keeps reading; on hardware
//! a byte that arrives while the buffer is full sets the RX overrun flag
//! ([`Uart0::take_rx_overrun`]).

use core::convert::Infallible;
use core::ptr;

/// Base address of UART0 on `mps2-an386`.
const BASE: usize = 0x4000_4000;
/// Data register: write to send a byte, read to take the received byte.
const DATA: usize = 0x00;
/// Status: bit 0 TX buffer full, bit 1 RX buffer full, bit 2 TX overrun,
/// bit 3 RX overrun (the overrun bits are cleared by writing 1).
const STATE: usize = 0x04;
/// Control: bit 0 TX enable, bit 1 RX enable (bits 2..6 interrupt enables).
const CTRL: usize = 0x08;
/// Interrupt status (write 1 to clear); unused while the driver polls.
const INTSTATUS: usize = 0x0C;
/// Baud divider: SYSCLK / baud rate, at least 16.
const BAUDDIV: usize = 0x10;

const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const STATE_RX_OVERRUN: u32 = 1 << 3;
const CTRL_TX_ENABLE: u32 = 1 << 0;
const CTRL_RX_ENABLE: u32 = 1 << 1;

/// The peripheral clock of the APB UARTs on `mps2-an386`.
pub const SYSCLK_HZ: u32 = super::CORE_CLOCK_HZ;
/// The line rate [`Uart0`] is set up for. QEMU ignores the divider.
pub const BAUD: u32 = 115_200;

/// UART0, polled: 8 data bits, no parity, one stop bit (fixed in the CMSDK
/// UART), [`BAUD`] baud. Implements the `embedded-io` traits:
///
/// - [`Read::read`](embedded_io::Read::read) blocks until one byte has
///   arrived, then adds whatever else is already waiting, without blocking
///   again;
/// - [`Write::write`](embedded_io::Write::write) blocks until the first byte
///   is queued, then queues more while the transmitter has room;
/// - [`Write::flush`](embedded_io::Write::flush) waits until the transmit
///   holding register is empty (the CMSDK UART shows no "shift register
///   empty" status, so the last byte may still be on the wire).
///
/// None of them fails: the error type is [`Infallible`].
#[derive(Debug)]
pub struct Uart0 {
    /// Only [`Board::take`](super::Board::take) makes one, so there is one
    /// owner of the registers.
    _owned: (),
}

impl Uart0 {
    /// Sets the divider for [`BAUD`], clears stale status and enables the
    /// transmitter and the receiver, interrupts off.
    pub(super) fn new() -> Self {
        let mut uart = Uart0 { _owned: () };
        uart.write_reg(CTRL, 0);
        uart.write_reg(BAUDDIV, SYSCLK_HZ / BAUD);
        uart.write_reg(STATE, 0b1100); // clear both overrun flags
        uart.write_reg(INTSTATUS, 0xF);
        uart.write_reg(CTRL, CTRL_TX_ENABLE | CTRL_RX_ENABLE);
        uart
    }

    /// The received byte, if one is waiting; never blocks.
    pub fn try_read_byte(&mut self) -> Option<u8> {
        if self.read_reg(STATE) & STATE_RX_FULL == 0 {
            return None;
        }
        Some(self.read_reg(DATA) as u8)
    }

    /// Waits for a byte and returns it.
    pub fn read_byte(&mut self) -> u8 {
        loop {
            if let Some(byte) = self.try_read_byte() {
                return byte;
            }
            core::hint::spin_loop();
        }
    }

    /// Queues `byte` if the transmitter has room; `false` if it was full.
    pub fn try_write_byte(&mut self, byte: u8) -> bool {
        if self.read_reg(STATE) & STATE_TX_FULL != 0 {
            return false;
        }
        self.write_reg(DATA, u32::from(byte));
        true
    }

    /// Waits until the transmitter has room, then queues `byte`.
    pub fn write_byte(&mut self, byte: u8) {
        while !self.try_write_byte(byte) {
            core::hint::spin_loop();
        }
    }

    /// Whether a received byte was lost since the last call (the buffer was
    /// still full when the next one arrived); clears the flag.
    pub fn take_rx_overrun(&mut self) -> bool {
        let overrun = self.read_reg(STATE) & STATE_RX_OVERRUN != 0;
        if overrun {
            self.write_reg(STATE, STATE_RX_OVERRUN);
        }
        overrun
    }

    fn read_reg(&self, offset: usize) -> u32 {
        // SAFETY: BASE + offset is one of UART0's word-aligned registers on
        // mps2-an386 (device memory, always mapped); reading it has no effect
        // on Rust-visible memory, and `self` is the only owner of the block.
        unsafe { ptr::read_volatile((BASE + offset) as *const u32) }
    }

    fn write_reg(&mut self, offset: usize, value: u32) {
        // SAFETY: as in `read_reg`; writing a UART register changes only the
        // peripheral, and `&mut self` makes this the only access in flight.
        unsafe { ptr::write_volatile((BASE + offset) as *mut u32, value) }
    }
}

impl embedded_io::ErrorType for Uart0 {
    type Error = Infallible;
}

impl embedded_io::Read for Uart0 {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Infallible> {
        let Some((first, rest)) = buf.split_first_mut() else {
            return Ok(0);
        };
        *first = self.read_byte();
        let mut count = 1;
        for slot in rest {
            let Some(byte) = self.try_read_byte() else {
                break;
            };
            *slot = byte;
            count += 1;
        }
        Ok(count)
    }
}

impl embedded_io::ReadReady for Uart0 {
    fn read_ready(&mut self) -> Result<bool, Infallible> {
        Ok(self.read_reg(STATE) & STATE_RX_FULL != 0)
    }
}

impl embedded_io::Write for Uart0 {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        let Some((&first, rest)) = buf.split_first() else {
            return Ok(0);
        };
        self.write_byte(first);
        let mut count = 1;
        for &byte in rest {
            if !self.try_write_byte(byte) {
                break;
            }
            count += 1;
        }
        Ok(count)
    }

    fn flush(&mut self) -> Result<(), Infallible> {
        while self.read_reg(STATE) & STATE_TX_FULL != 0 {
            core::hint::spin_loop();
        }
        Ok(())
    }
}

impl embedded_io::WriteReady for Uart0 {
    fn write_ready(&mut self) -> Result<bool, Infallible> {
        Ok(self.read_reg(STATE) & STATE_TX_FULL == 0)
    }
}
