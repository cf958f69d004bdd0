//! How much of the stack a program has used: [`paint`] fills the free RAM
//! between the statics and the stack pointer with a pattern at boot, and
//! [`high_water`] finds the lowest word that no longer holds it. On a
//! Cortex-M0 with 16 KiB of RAM the stack is what is left after the
//! controller, so the link program reports it (its session log).

use core::ptr::{addr_of, read_volatile, write_volatile};

extern "C" {
    // cortex-m-rt's linker script: the end of .bss/.uninit (the lowest
    // address the stack may reach) and the initial stack pointer.
    static _stack_end: u32;
    static _stack_start: u32;
}

/// Stack bytes that must never have been used, else a program's check
/// fails: the stack runs into the statics without a fault.
pub const MIN_HEADROOM: usize = 512;

/// What [`paint`] writes: unlikely as a saved register or a local.
const PAINT: u32 = 0x5AC3_5AC3;
/// Left unpainted below the stack pointer of [`paint`]'s caller: its own frame.
const MARGIN: usize = 64;

fn bounds() -> (usize, usize) {
    // Only the symbols' addresses are taken, never their values.
    (
        addr_of!(_stack_end) as usize,
        addr_of!(_stack_start) as usize,
    )
}

/// Paints the unused stack, from the end of the statics up to just below
/// the current stack pointer. Call once, early (the start of `main`).
pub fn paint() {
    let (bottom, _) = bounds();
    let top = cortex_m::register::msp::read() as usize - MARGIN;
    let mut at = (bottom + 3) & !3;
    while at < top {
        // SAFETY: [bottom, top) is RAM that no static occupies and that lies
        // below every live frame (the stack grows down from above `top`).
        unsafe { write_volatile(at as *mut u32, PAINT) };
        at += 4;
    }
}

/// The most stack used since [`paint`], and the stack's size, in bytes.
pub fn high_water() -> (usize, usize) {
    let (bottom, top) = bounds();
    let mut at = (bottom + 3) & !3;
    // SAFETY: reads of RAM between the statics and the stack's top, which
    // is mapped; the words below the stack pointer belong to no one.
    while at < top && unsafe { read_volatile(at as *const u32) } == PAINT {
        at += 4;
    }
    (top - at, top - bottom)
}
