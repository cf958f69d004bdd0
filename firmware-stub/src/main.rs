//! Firmware for the learning-classifier controller on a Cortex-M
//! (QEMU `mps2-an386`). By default it is the device end of the serial link:
//! the robot hierarchy (5 x 64 classifiers) in static memory, answering the
//! host's frames on UART0 (`lcs_nostd::protocol::Device`).
//!
//! Features change what runs:
//! - `self-test`: no link; one 64-classifier system learns to copy the first
//!   bit of a 16-bit percept, then reports its exploit accuracy and a checksum
//!   of its rule base over semihosting, so host and target runs can be compared;
//! - `measure`: after the self-test, time exploit and learning steps of that
//!   system and then cycles of the robot hierarchy with SysTick and print the
//!   ticks (`scripts/qemu-measure`), see [`measure`];
//! - `uart-echo`: echo UART0 until byte 0x04 (`scripts/qemu-uart-echo-check`).
//!
//! The link build logs with `defmt` on the semihosting console (boot, session
//! events, see [`session`]; decode with `host_sim::target_log`); the report
//! builds print text lines there for the scripts. A panic is reported on the
//! console and ends the run with failure ([`board::panic`]).

#![no_std]
#![no_main]

mod board;
mod measure;
mod session;

use board::{Board, Ticks, Uart0};
use core::panic::PanicInfo;
use cortex_m_rt::entry;
use lcs_nostd::{ClassifierSystem, Message, Mode, Params, Shape, Strength, Xoshiro128};

#[cfg(any(
    all(feature = "f32", feature = "f64"),
    all(feature = "f32", feature = "i20f12"),
    all(feature = "f64", feature = "i20f12"),
))]
compile_error!("the numeric features f32, f64 and i20f12 exclude each other: enable at most one");

/// The numeric type of the controller: `I16F16` fixed point unless one of the
/// features `f32`, `f64` or `i20f12` picks another.
#[cfg(not(any(feature = "f32", feature = "f64", feature = "i20f12")))]
type Number = lcs_nostd::I16F16;
#[cfg(feature = "f32")]
type Number = f32;
#[cfg(feature = "f64")]
type Number = f64;
#[cfg(feature = "i20f12")]
type Number = lcs_nostd::I20F12;

const CLASSIFIERS: usize = 64;
const LEARNING_STEPS: u32 = 6000;
/// Mostly-general random rules: only one of the 16 percept bits matters here.
const PARAMS: Params = Params {
    dont_care: 0.8,
    ..Params::DEFAULT
};

#[entry]
fn main() -> ! {
    let Some(board) = Board::take() else {
        board::exit(false)
    };
    if cfg!(feature = "uart-echo") {
        echo(board.uart)
    }
    if cfg!(feature = "self-test") {
        self_test(board.ticks)
    }
    serve(board.uart)
}

/// Identifies this firmware in the link's handshake.
const BUILD: &str = concat!("firmware-stub ", env!("CARGO_PKG_VERSION"));

/// The device end of the link: every frame from UART0 gets its answer.
fn serve(mut uart: Uart0) -> ! {
    use embedded_io::{Read, Write};
    use lcs_nostd::protocol::Device;
    let Ok(device) = Device::<Number, CLASSIFIERS>::new(lcs_nostd::robot::robot_params(), 1, BUILD)
    else {
        defmt::error!("bad configuration");
        board::exit(false)
    };
    let Some(device) = cortex_m::singleton!(: Device<Number, CLASSIFIERS> = device) else {
        board::exit(false)
    };
    defmt::info!(
        "boot: {=str}, {=str}, {=usize} classifiers per node, protocol v{=u16}",
        BUILD,
        Number::NAME,
        CLASSIFIERS,
        lcs_nostd::protocol::PROTOCOL_VERSION
    );
    let mut session = session::Log::new();
    let mut buf = [0u8; 64];
    loop {
        let Ok(count) = uart.read(&mut buf);
        device.receive_observed(
            &buf[..count],
            |reply| {
                let Ok(()) = uart.write_all(reply);
            },
            |reply| session.reply(reply),
        );
    }
}

/// Byte that ends [`echo`] (ASCII EOT); it is not echoed.
const END_OF_ECHO: u8 = 0x04;

/// Sends back every byte UART0 receives until [`END_OF_ECHO`], then prints
/// "echo done" and exits with success.
fn echo(mut uart: Uart0) -> ! {
    use embedded_io::{Read, Write};
    let mut buf = [0u8; 64];
    loop {
        let Ok(count) = uart.read(&mut buf);
        let received = &buf[..count];
        let end = received.iter().position(|&byte| byte == END_OF_ECHO);
        let Ok(()) = uart.write_all(&received[..end.unwrap_or(count)]);
        if end.is_some() {
            let Ok(()) = uart.flush();
            // QEMU holds input back instead of overrunning; real hardware may not.
            let lost = uart.take_rx_overrun();
            board::log(format_args!(
                "echo done{}",
                if lost { ", RX overrun: bytes lost" } else { "" }
            ));
            board::exit(!lost)
        }
    }
}

/// Trains one system on the bit-copy task and reports it (see the crate docs);
/// with the `measure` feature, then times its steps with `ticks`.
fn self_test(mut ticks: Ticks) -> ! {
    let shape = Shape {
        conditions: 1,
        condition_bits: 16,
        action_bits: 4,
        forward: false,
    };
    let Ok(system) = ClassifierSystem::<Number, CLASSIFIERS>::new(shape, PARAMS, 1) else {
        board::log(format_args!("bad configuration"));
        board::exit(false)
    };
    let Some(lcs) = cortex_m::singleton!(: ClassifierSystem<Number, CLASSIFIERS> = system) else {
        board::exit(false)
    };
    let mut env = Xoshiro128::from_u64(2);
    let mut percept = || match Message::new(env.next_word(), 16) {
        Ok(message) => message,
        Err(_) => board::exit(false),
    };
    let reward = Number::from_f32(100.0);
    for _ in 0..LEARNING_STEPS {
        let input = percept();
        if let Ok(decision) = lcs.step(&[input], Mode::Explore) {
            if decision.action.bit(0) == input.bit(0) {
                lcs.reward(reward);
            }
        }
        lcs.end_episode();
    }
    let mut correct = 0;
    for _ in 0..100 {
        let input = percept();
        if let Ok(decision) = lcs.step(&[input], Mode::Exploit) {
            correct += (decision.action.bit(0) == input.bit(0)) as u32;
        }
    }
    let checksum = lcs.classifiers().iter().fold(0u32, |sum, c| {
        let condition = c.conditions[0];
        sum.rotate_left(5) ^ condition.care ^ condition.value ^ c.action.value
    });
    board::log(format_args!(
        "firmware-stub ok: {} {} classifiers, {} learning steps, exploit {}/100, rules {:08x}",
        Number::NAME,
        CLASSIFIERS,
        LEARNING_STEPS,
        correct,
        checksum
    ));
    if cfg!(feature = "measure") {
        measure::report(lcs, &mut percept, reward, &mut ticks);
        #[cfg(not(feature = "microbit"))]
        measure::report_hierarchy(&mut ticks);
        #[cfg(feature = "microbit")]
        board::log(format_args!(
            "hierarchy not measured: building it needs more stack than the micro:bit's RAM has"
        ));
    }
    // Chance is 50/100; a working learner lands at 80 to 100 here.
    board::exit(correct >= 70)
}

#[panic_handler]
fn panic(info: &PanicInfo) -> ! {
    board::panic(info)
}
