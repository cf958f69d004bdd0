//! What the polled byte UARTs of the QEMU boards share (the CMSDK UART of
//! `mps2-an386`, the nRF51's UART0): the `embedded-io` traits, written once
//! in terms of the few register operations each driver has.

pub(crate) use super::registers::Registers;

/// A UART driven by polling, one byte at a time.
pub(crate) trait PolledUart {
    /// The received byte, if one is waiting; never blocks.
    fn try_read_byte(&mut self) -> Option<u8>;
    /// Queues `byte` if the transmitter has room; `false` if it had not.
    fn try_write_byte(&mut self, byte: u8) -> bool;
    /// Whether a received byte is waiting.
    fn rx_ready(&mut self) -> bool;
    /// Whether the transmitter takes a byte now (the last one has gone to
    /// the shift register, or out).
    fn tx_ready(&mut self) -> bool;

    /// Waits for a byte and returns it.
    fn read_byte(&mut self) -> u8 {
        loop {
            if let Some(byte) = self.try_read_byte() {
                return byte;
            }
            core::hint::spin_loop();
        }
    }

    /// Waits until the transmitter has room, then queues `byte`.
    fn write_byte(&mut self, byte: u8) {
        while !self.try_write_byte(byte) {
            core::hint::spin_loop();
        }
    }
}

/// The `embedded-io` traits for a [`PolledUart`], none of which fails
/// (`Infallible`):
///
/// - `Read::read` blocks until one byte has arrived, then adds whatever
///   else is already waiting, without blocking again;
/// - `Write::write` blocks until the first byte is queued, then queues more
///   while the transmitter has room;
/// - `Write::flush` waits until the transmitter takes a byte again.
macro_rules! polled_uart_io {
    ($uart:ty) => {
        impl embedded_io::ErrorType for $uart {
            type Error = core::convert::Infallible;
        }

        impl embedded_io::Read for $uart {
            fn read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error> {
                use $crate::boards::polled::PolledUart;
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

        impl embedded_io::ReadReady for $uart {
            fn read_ready(&mut self) -> Result<bool, Self::Error> {
                Ok($crate::boards::polled::PolledUart::rx_ready(self))
            }
        }

        impl embedded_io::Write for $uart {
            fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
                use $crate::boards::polled::PolledUart;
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

            fn flush(&mut self) -> Result<(), Self::Error> {
                use $crate::boards::polled::PolledUart;
                while !self.tx_ready() {
                    core::hint::spin_loop();
                }
                Ok(())
            }
        }

        impl embedded_io::WriteReady for $uart {
            fn write_ready(&mut self) -> Result<bool, Self::Error> {
                Ok($crate::boards::polled::PolledUart::tx_ready(self))
            }
        }
    };
}
pub(crate) use polled_uart_io;
