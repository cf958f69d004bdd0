//! CMSDK APB UART0 of `mps2-an386` (ARM DDI 0479, "APB UART"): a one-byte
//! transmit holding register and a one-byte receive buffer, polled.
//!
//! QEMU's model (`cmsdk-apb-uart`) moves a transmitted byte to the chardev at
//! once and only accepts the next received byte once `DATA` has been read, so
//! under QEMU nothing is lost as long as the guest keeps reading; on hardware
//! a byte that arrives while the buffer is full sets the RX overrun flag
//! ([`Uart0::take_rx_overrun`]).

use crate::boards::polled::{polled_uart_io, PolledUart, Registers};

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
/// UART), [`BAUD`] baud. The `embedded-io` traits are the QEMU boards'
/// polled ones (`boards::polled`); `flush` waits until the transmit holding
/// register is empty (the CMSDK UART shows no "shift register empty"
/// status, so the last byte may still be on the wire).
#[derive(Debug)]
pub struct Uart0 {
    /// Only [`Board::take`](super::Board::take) makes one, so there is one
    /// owner of the registers.
    registers: Registers,
}

impl Uart0 {
    /// Sets the divider for [`BAUD`], clears stale status and enables the
    /// transmitter and the receiver, interrupts off.
    pub(super) fn new() -> Self {
        // SAFETY: UART0's block on mps2-an386, and `Board::take` makes one
        // Uart0 only.
        let mut uart = Uart0 {
            registers: unsafe { Registers::new(BASE) },
        };
        uart.registers.write(CTRL, 0);
        uart.registers.write(BAUDDIV, SYSCLK_HZ / BAUD);
        uart.registers.write(STATE, 0b1100); // clear both overrun flags
        uart.registers.write(INTSTATUS, 0xF);
        uart.registers.write(CTRL, CTRL_TX_ENABLE | CTRL_RX_ENABLE);
        uart
    }

    /// Whether a received byte was lost since the last call (the buffer was
    /// still full when the next one arrived); clears the flag.
    pub fn take_rx_overrun(&mut self) -> bool {
        let overrun = self.registers.read(STATE) & STATE_RX_OVERRUN != 0;
        if overrun {
            self.registers.write(STATE, STATE_RX_OVERRUN);
        }
        overrun
    }
}

impl PolledUart for Uart0 {
    fn try_read_byte(&mut self) -> Option<u8> {
        if !self.rx_ready() {
            return None;
        }
        Some(self.registers.read(DATA) as u8)
    }

    fn try_write_byte(&mut self, byte: u8) -> bool {
        if !self.tx_ready() {
            return false;
        }
        self.registers.write(DATA, u32::from(byte));
        true
    }

    fn rx_ready(&mut self) -> bool {
        self.registers.read(STATE) & STATE_RX_FULL != 0
    }

    /// The transmit holding register is empty (the CMSDK UART shows no
    /// "shift register empty" status, so the last byte may still be on the
    /// wire).
    fn tx_ready(&mut self) -> bool {
        self.registers.read(STATE) & STATE_TX_FULL == 0
    }
}

polled_uart_io!(Uart0);
