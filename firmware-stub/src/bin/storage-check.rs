//! The storage check: the link program's rule store on the board's flash
//! (`firmware_stub::flash`; on QEMU `microbit` the nRF51's NVMC), saving
//! and loading the rules of a device of [`CLASSIFIERS`] classifiers per
//! node (the link's device, smaller, so that the check's own bookkeeping
//! fits next to it) through `Device::save_rules` and `Device::load_rules`,
//! as the link does. It
//!
//! 1. erases the store's region, which must then hold no copy;
//! 2. lets the device learn, saves, resets the device and loads the copy
//!    back: the rules must be the saved ones, byte for byte;
//! 3. does that [`WRAP_SAVES`] times, which wraps the region several times;
//! 4. cuts the power at every step of a save: saves of new rules through a
//!    flash that fails from its `n`-th step on (a word written or a page
//!    erased), `n` = 0, 1, 2, ..., each followed by a reboot of the store
//!    that must load the last rules saved whole, until a save completes.
//!
//! A reboot is [`RuleStore::forget`]: the store then knows nothing but the
//! flash, as a new one would. Rules are compared by a CRC-32 of each
//! node's bytes ([`fingerprint`]), so no copy of them is kept.
//!
//! It prints `storage check ok: ...` and exits with success, or says what
//! failed and exits with failure.

#![no_std]
#![no_main]

use cortex_m_rt::entry;
use embedded_storage_async::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};
use firmware_stub::board::Board;
use firmware_stub::console::{self, text};
use firmware_stub::flash::{self, Flash, REGION};
use firmware_stub::Number;
use lcs_nostd::protocol::{
    encode, next_seq, Device, DeviceSlot, Envelope, ProtocolError, Request, MAX_FRAME,
    PROTOCOL_VERSION, SNAPSHOT_BYTES,
};
use lcs_nostd::robot::{Direction, Node, NodeMap, Percept, Plan};
use lcs_nostd::storage::{RuleStore, StoreError};
use static_cell::ConstStaticCell;

/// Classifiers per node of the checked device.
const CLASSIFIERS: usize = 24;
/// Saves of step 3.
const WRAP_SAVES: u32 = 40;

type Robot = Device<Number, CLASSIFIERS>;
type Store = RuleStore<Cutting>;

/// Ends the run with failure, saying why.
fn fail(what: core::fmt::Arguments<'_>) -> ! {
    text::log(format_args!("storage check failed: {}", what));
    console::exit(false)
}

/// The board's flash, failing from its `left`-th step on when `left` is
/// set: the power cut.
struct Cutting {
    inner: &'static mut Flash,
    left: Option<u32>,
}

impl Cutting {
    fn step(&mut self) -> Result<(), NorFlashErrorKind> {
        match self.left {
            Some(0) => Err(NorFlashErrorKind::Other),
            Some(left) => {
                self.left = Some(left - 1);
                Ok(())
            }
            None => Ok(()),
        }
    }
}

impl ErrorType for Cutting {
    type Error = NorFlashErrorKind;
}

impl ReadNorFlash for Cutting {
    const READ_SIZE: usize = Flash::READ_SIZE;

    async fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Self::Error> {
        self.inner.read(offset, bytes).await.map_err(|e| e.kind())
    }

    fn capacity(&self) -> usize {
        self.inner.capacity()
    }
}

impl NorFlash for Cutting {
    const WRITE_SIZE: usize = Flash::WRITE_SIZE;
    const ERASE_SIZE: usize = Flash::ERASE_SIZE;

    async fn erase(&mut self, from: u32, to: u32) -> Result<(), Self::Error> {
        for page in (from..to).step_by(Self::ERASE_SIZE) {
            self.step()?;
            let end = page + Self::ERASE_SIZE as u32;
            self.inner.erase(page, end).await.map_err(|e| e.kind())?;
        }
        Ok(())
    }

    async fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Self::Error> {
        for (i, word) in bytes.chunks(Self::WRITE_SIZE).enumerate() {
            self.step()?;
            let at = offset + (i * Self::WRITE_SIZE) as u32;
            self.inner.write(at, word).await.map_err(|e| e.kind())?;
        }
        Ok(())
    }
}

/// The device, driven by frames as a host would drive it.
struct Driven {
    device: &'static mut Robot,
    seq: u16,
}

impl Driven {
    /// Sends `body`; the device's answer is not read (a refused request
    /// shows as rules that did not change).
    #[inline(never)]
    fn send(&mut self, body: Request) {
        let mut buf = [0u8; MAX_FRAME];
        let Ok(frame) = encode(
            &Envelope {
                seq: self.seq,
                body,
            },
            &mut buf,
        ) else {
            fail(format_args!("a request does not encode"))
        };
        self.device.receive(frame, |_| {});
        self.seq = next_seq(self.seq);
    }

    /// `cycles` learning cycles of every node on percepts from `seed`.
    fn learn(&mut self, seed: u32, cycles: u32) {
        self.send(Request::SetPlan(Plan::learning(&Node::ALL)));
        for cycle in 0..cycles {
            let n = seed.wrapping_mul(31).wrapping_add(cycle * 7);
            let percept = Percept {
                object: Direction::ALL[(n % 8) as usize],
                lair: Direction::ALL[(n / 8 % 8) as usize],
                obstacles: (n / 64) as u8,
                emergency: n.is_multiple_of(5),
                lost: n.is_multiple_of(7),
            };
            self.send(Request::Step(percept));
            let reward = (n % 3) as f32;
            self.send(Request::Settle {
                rewards: NodeMap::splat(reward),
            });
        }
    }
}

/// A CRC-32 of each node's bytes, chained: which rules the device holds.
#[inline(never)]
fn fingerprint(device: &Robot) -> u32 {
    let mut buf = [0u8; SNAPSHOT_BYTES];
    let mut digest = lcs_nostd::protocol::Crc32::new();
    for node in Node::ALL {
        let Ok(len) = device.controller().snapshot_node(node, &mut buf) else {
            fail(format_args!("a node does not serialise"))
        };
        digest.update(&buf[..len]);
    }
    digest.finish()
}

/// After a reboot, with the device's rules reset, the newest copy must
/// restore the rules of fingerprint `want`.
#[inline(never)]
fn expect(robot: &mut Driven, store: &mut Store, want: u32, when: core::fmt::Arguments<'_>) {
    store.forget();
    robot.send(Request::Reset { seed: 99 });
    match robot.device.load_rules(store) {
        Ok(true) if fingerprint(robot.device) == want => {}
        Ok(true) => fail(format_args!("{when}: other rules loaded")),
        Ok(false) => fail(format_args!("{when}: no copy")),
        Err(e) => fail(format_args!("{when}: {e:?}")),
    }
}

/// Lets the device learn until its rules differ from `old`'s; their
/// fingerprint.
#[inline(never)]
fn changed(robot: &mut Driven, seed: u32, old: u32) -> u32 {
    robot.learn(seed, 20);
    let new = fingerprint(robot.device);
    if new == old {
        fail(format_args!("learning changed no rule"));
    }
    new
}

/// Steps 1, 2 and 3; the fingerprint of the last copy saved.
#[inline(never)]
fn save_load_and_wrap(robot: &mut Driven, store: &mut Store) -> u32 {
    if let Err(e) = store.erase() {
        fail(format_args!("erase: {e}"));
    }
    if !matches!(robot.device.load_rules(store), Ok(false)) {
        fail(format_args!("an erased region holds a copy"));
    }
    let mut last = fingerprint(robot.device);
    for k in 0..WRAP_SAVES {
        last = changed(robot, k, last);
        if let Err(e) = robot.device.save_rules(store) {
            fail(format_args!("save {k}: {e:?}"));
        }
        expect(robot, store, last, format_args!("after save {k}"));
    }
    last
}

/// Step 4; the number of steps the save that completed took.
#[inline(never)]
fn cut_every_step(robot: &mut Driven, store: &mut Store, last: u32) -> u32 {
    let mut cut = 0u32;
    loop {
        let next = changed(robot, 100 + cut, last);
        store.forget();
        store.flash_mut().left = Some(cut);
        let saved = robot.device.save_rules(store);
        store.flash_mut().left = None;
        match saved {
            Err(ProtocolError::Storage(StoreError::Flash)) => {
                expect(robot, store, last, format_args!("cut at step {cut}"))
            }
            Ok(()) => {
                expect(robot, store, next, format_args!("after the whole save"));
                return cut;
            }
            Err(e) => fail(format_args!("cut at step {cut}: {e:?}")),
        }
        cut += 1;
    }
}

/// The device, in place in its static, on a session.
#[inline(never)]
fn start_device() -> Driven {
    #[unsafe(link_section = ".bss.device")]
    static SLOT: ConstStaticCell<DeviceSlot<Number, CLASSIFIERS>> =
        ConstStaticCell::new(DeviceSlot::new());
    let Some(slot) = SLOT.try_take() else {
        fail(format_args!("the device was started twice"))
    };
    let Ok(device) = slot.start(lcs_nostd::robot::robot_params(), 1, "storage-check") else {
        fail(format_args!("bad configuration"))
    };
    let mut robot = Driven { device, seq: 0 };
    robot.send(Request::Hello {
        version: PROTOCOL_VERSION,
    });
    robot
}

/// The store over the board's flash.
#[inline(never)]
fn open_store(flash: Option<&'static mut Flash>) -> Store {
    let Some(flash) = flash else {
        fail(format_args!(
            "no flash, or the program reaches into the region"
        ))
    };
    let cutting = Cutting {
        inner: flash,
        left: None,
    };
    let Ok(store) = Store::new(cutting, REGION) else {
        fail(format_args!("the region is refused"))
    };
    store
}

#[entry]
fn main() -> ! {
    // Before the paint: a RAM flash (mps2-an386) is built on the stack.
    let flash = flash::take();
    firmware_stub::stack::paint();
    let Some(_board) = Board::take() else {
        console::exit(false)
    };
    let mut robot = start_device();
    let mut store = open_store(flash);
    let last = save_load_and_wrap(&mut robot, &mut store);
    let steps = cut_every_step(&mut robot, &mut store, last);
    let (used, size) = firmware_stub::stack::high_water();
    let headroom = size - used;
    if headroom < firmware_stub::stack::MIN_HEADROOM {
        fail(format_args!(
            "{headroom} bytes of stack never used, want {}",
            firmware_stub::stack::MIN_HEADROOM
        ));
    }
    text::log(format_args!(
        "storage check ok: 5 x {} classifiers saved and loaded back, {} saves around {} pages of {} bytes, \
         power cut at every one of the {} steps of a save; stack {} of {} bytes used",
        CLASSIFIERS,
        WRAP_SAVES,
        (REGION.end - REGION.start) as usize / Flash::ERASE_SIZE,
        Flash::ERASE_SIZE,
        steps,
        used,
        size
    ));
    console::exit(true)
}

firmware_stub::console_handlers!(text);
