//! UART0 of the nRF51 (nRF51 Series Reference Manual v3.0, chapter 29,
//! "UART"), polled, on the micro:bit's pins to its interface chip: TXD P0.24,
//! RXD P0.25.
//!
//! The peripheral has tasks (write 1 to start) and events (set by the
//! hardware, cleared by writing 0): `RXDRDY` when a byte is in `RXD`,
//! `TXDRDY` when the byte written to `TXD` has gone. Its receive FIFO holds
//! six bytes; a byte that arrives while it is full is lost and flagged in
//! `ERRORSRC` (overrun, [`Uart0::take_rx_overrun`]). QEMU's model
//! (`nrf51_soc.uart`) accepts from its chardev only what the FIFO has room
//! for, so under QEMU nothing is lost as long as the guest keeps reading.

use crate::boards::polled::{polled_uart_io, PolledUart, Registers};

/// Base address of UART0 on the nRF51.
const BASE: usize = 0x4000_2000;
const TASKS_STARTRX: usize = 0x000;
const TASKS_STARTTX: usize = 0x008;
const EVENTS_RXDRDY: usize = 0x108;
const EVENTS_TXDRDY: usize = 0x11C;
const EVENTS_ERROR: usize = 0x124;
/// Bit 0 overrun, bit 1 parity, bit 2 framing, bit 3 break; write 1 to clear.
const ERRORSRC: usize = 0x480;
const ENABLE: usize = 0x500;
const PSELTXD: usize = 0x50C;
const PSELRXD: usize = 0x514;
const RXD: usize = 0x518;
const TXD: usize = 0x51C;
const BAUDRATE: usize = 0x524;
/// Bit 0 hardware flow control, bits 1..3 parity: both off.
const CONFIG: usize = 0x56C;

const ENABLE_UART: u32 = 4;
const ERRORSRC_OVERRUN: u32 = 1 << 0;
/// The micro:bit's UART pins, wired to its interface chip's USB serial port.
const PIN_TXD: u32 = 24;
const PIN_RXD: u32 = 25;
/// `BAUDRATE` for 115200 baud (the Reference Manual's table).
const BAUDRATE_115200: u32 = 0x01D7_E000;

/// UART0, polled: 8 data bits, no parity, one stop bit, 115200 baud (QEMU
/// ignores the rate), no flow control. The `embedded-io` traits are the
/// QEMU boards' polled ones (`boards::polled`); the transmitter holds one
/// byte: `TXD` takes the next only after `TXDRDY`.
#[derive(Debug)]
pub struct Uart0 {
    /// UART0's registers; only [`Board::take`](super::Board::take) makes a
    /// `Uart0`, so they have one owner.
    registers: Registers,
    /// A byte was written to `TXD` and its `TXDRDY` not seen yet.
    sending: bool,
}

impl Uart0 {
    /// Selects the pins, sets 115200 baud, clears stale events and errors, and
    /// starts the receiver and the transmitter.
    pub(super) fn new() -> Self {
        // SAFETY: UART0's block on the nRF51, and `Board::take` makes one
        // Uart0 only.
        let mut uart = Uart0 {
            registers: unsafe { Registers::new(BASE) },
            sending: false,
        };
        uart.registers.write(ENABLE, 0);
        uart.registers.write(PSELTXD, PIN_TXD);
        uart.registers.write(PSELRXD, PIN_RXD);
        uart.registers.write(BAUDRATE, BAUDRATE_115200);
        uart.registers.write(CONFIG, 0);
        uart.registers.write(EVENTS_RXDRDY, 0);
        uart.registers.write(EVENTS_TXDRDY, 0);
        uart.registers.write(EVENTS_ERROR, 0);
        uart.registers.write(ERRORSRC, 0xF);
        uart.registers.write(ENABLE, ENABLE_UART);
        uart.registers.write(TASKS_STARTRX, 1);
        uart.registers.write(TASKS_STARTTX, 1);
        uart
    }

    /// Whether a received byte was lost since the last call (it arrived
    /// while the FIFO was full); clears the flag.
    pub fn take_rx_overrun(&mut self) -> bool {
        let overrun = self.registers.read(ERRORSRC) & ERRORSRC_OVERRUN != 0;
        if overrun {
            self.registers.write(ERRORSRC, ERRORSRC_OVERRUN);
            self.registers.write(EVENTS_ERROR, 0);
        }
        overrun
    }
}

impl PolledUart for Uart0 {
    fn try_read_byte(&mut self) -> Option<u8> {
        if !self.rx_ready() {
            return None;
        }
        // Clear the event before reading RXD: reading it moves the next
        // byte of the FIFO in, which raises the event again.
        self.registers.write(EVENTS_RXDRDY, 0);
        Some(self.registers.read(RXD) as u8)
    }

    fn try_write_byte(&mut self, byte: u8) -> bool {
        if !self.tx_ready() {
            return false;
        }
        self.registers.write(TXD, u32::from(byte));
        self.sending = true;
        true
    }

    fn rx_ready(&mut self) -> bool {
        self.registers.read(EVENTS_RXDRDY) != 0
    }

    /// The last byte written has gone (`TXDRDY`), so `TXD` takes another.
    fn tx_ready(&mut self) -> bool {
        if self.sending && self.registers.read(EVENTS_TXDRDY) != 0 {
            self.registers.write(EVENTS_TXDRDY, 0);
            self.sending = false;
        }
        !self.sending
    }
}

polled_uart_io!(Uart0);
