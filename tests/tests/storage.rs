//! Rules that survive power loss, in process: the device saves its rules on
//! request and every so many learning settles, restores the newest copy
//! when it boots, and a save cut by a power loss at any step leaves the
//! previous copy. The flash is a `RamFlash` that outlives the device's
//! store, which borrows it: dropping the device and its store is the
//! power-off, a new pair over the same flash the reboot.

use host_sim::link::{InProcess, Link, LinkError};
use host_sim::train::robot::robot_params;
use integration_tests::{lockstep, percepts};
use lcs_nostd::protocol::{Device, ProtocolError, Request};
use lcs_nostd::robot::{Hierarchy, HierarchyRules, Inputs, NodeMap, Plan, Wiring};
use lcs_nostd::storage::{Cut, Persist, RamFlash, RuleStore, StoreError};
use lcs_nostd::I16F16;
use std::ops::Range;

/// The flash of the link firmware on mps2-an386: 16 pages of 1 KiB.
type Flash = RamFlash<{ 16 * 1024 }, 1024>;
const REGION: Range<u32> = 0..16 * 1024;
type Store<'f> = RuleStore<&'f mut Flash>;
type Robot = Device<I16F16>;
type Wire<'f> = Link<InProcess<I16F16, 32, Store<'f>>>;
type Local = Hierarchy<I16F16>;
type Rules = HierarchyRules<I16F16, 32>;

/// A device booted over `flash` as the link firmware boots: fresh rules,
/// then the newest copy restored, and what the load said.
fn boot(flash: &mut Flash) -> (Robot, Store<'_>, Result<bool, ProtocolError>) {
    let mut store = RuleStore::new(flash, REGION).unwrap();
    let mut device = Device::new(robot_params(), 1, "test").unwrap();
    let loaded = device.load_rules(&mut store);
    (device, store, loaded)
}

/// Boots over `flash`, which must restore `rules`.
fn assert_boots_with(flash: &mut Flash, rules: &Rules) {
    let (device, _, loaded) = boot(flash);
    assert_eq!(loaded, Ok(true));
    assert_eq!(&device.controller().rules(), rules);
}

/// A session with `device`, saving every `autosave` learning settles.
fn connect(device: Robot, store: Store<'_>, autosave: u32) -> Wire<'_> {
    let mut link = Link::new(InProcess::with_store(device, store, autosave));
    link.hello().unwrap();
    link
}

/// A booted device on a session, and a local hierarchy that starts as it
/// does.
fn session(flash: &mut Flash) -> (Wire<'_>, Local) {
    let (device, store, _) = boot(flash);
    (
        connect(device, store, 0),
        Local::new(robot_params(), 1, Inputs::Needed, Wiring::Raw).unwrap(),
    )
}

/// A session that learned for `cycles`, saved, and learned as long again:
/// the saved rules and the ones it ends with.
fn saved_then_changed(flash: &mut Flash, cycles: usize) -> (Wire<'_>, Local, Rules) {
    let (mut link, mut local) = session(flash);
    lockstep(&mut link, &mut local, cycles, 9);
    link.save_rules().unwrap();
    let saved = local.rules();
    lockstep(&mut link, &mut local, cycles, 10);
    (link, local, saved)
}

#[test]
fn rules_saved_on_request_run_again_after_a_reboot() {
    let mut flash = Flash::new();
    let (device, store, loaded) = boot(&mut flash);
    assert_eq!(loaded, Ok(false));
    let mut link = connect(device, store, 0);
    // Trained with every detector bit, so the reboot must rebuild for them.
    link.request(Request::Configure {
        seed: 3,
        params: robot_params(),
        inputs: Inputs::Full,
        wiring: Wiring::Raw,
        xcs: lcs_nostd::robot::XcsSetup::NONE,
    })
    .unwrap();
    let mut local = Local::new(robot_params(), 3, Inputs::Full, Wiring::Raw).unwrap();
    lockstep(&mut link, &mut local, 400, 1);
    link.save_rules().unwrap();
    let saved = local.rules();
    assert_eq!(link.transport().device().controller().rules(), saved);
    drop(link);

    let (device, store, loaded) = boot(&mut flash);
    assert_eq!(loaded, Ok(true));
    assert_eq!(device.controller().rules(), saved);
    assert_eq!(device.controller().inputs(), Inputs::Full);
    // And it goes on learning from there, as the local hierarchy does.
    let mut link = connect(device, store, 0);
    link.request(Request::Reseed { seed: 9 }).unwrap();
    local.reseed(9);
    lockstep(&mut link, &mut local, 200, 2);
    assert_eq!(
        link.transport().device().controller().rules(),
        local.rules()
    );
}

#[test]
fn load_rules_restores_the_newest_copy_and_says_when_there_is_none() {
    let mut flash = Flash::new();
    let (mut link, _) = session(&mut flash);
    assert!(!link.load_rules().unwrap());
    drop(link);
    let (mut link, _, saved) = saved_then_changed(&mut flash, 200);
    assert_ne!(link.transport().device().controller().rules(), saved);
    link.request(Request::Reset { seed: 7 }).unwrap();
    assert!(link.load_rules().unwrap());
    assert_eq!(link.transport().device().controller().rules(), saved);
}

#[test]
fn the_device_saves_every_period_learning_settles_and_not_when_frozen() {
    const PERIOD: u32 = 100;
    let mut flash = Flash::new();
    let (device, store, _) = boot(&mut flash);
    let mut link = connect(device, store, PERIOD);
    let mut local = Local::new(robot_params(), 1, Inputs::Needed, Wiring::Raw).unwrap();
    lockstep(&mut link, &mut local, 200, 6);
    let at_200 = local.rules();
    lockstep(&mut link, &mut local, 99, 7);
    assert_eq!(link.transport().device().unsaved(), 99);
    // Frozen cycles change no rule and count for nothing.
    link.request(Request::SetPlan(Plan::FROZEN)).unwrap();
    let mut next = percepts(8);
    for _ in 0..300 {
        link.request(Request::Step(next())).unwrap();
        link.request(Request::Settle {
            rewards: NodeMap::splat(0.0),
        })
        .unwrap();
    }
    assert_eq!(link.transport().device().unsaved(), 99);
    drop(link);
    assert_boots_with(&mut flash, &at_200);
}

#[test]
fn a_save_cut_by_a_power_loss_at_any_step_leaves_the_previous_rules() {
    let mut before = Flash::new();
    let (link, _, old) = saved_then_changed(&mut before, 300);
    let (mut device, _) = link.into_transport().into_parts();
    let new = device.controller().rules();

    // How many steps a whole save of the new rules takes.
    let mut probe = before.clone();
    let start = probe.steps();
    device
        .save_rules(&mut RuleStore::new(&mut probe, REGION).unwrap())
        .unwrap();
    let steps = probe.steps() - start;
    assert!(steps > 300, "{steps} steps");

    let mut restored = [0u32; 2];
    for cut in 0..steps {
        let mut flash = before.clone();
        flash.cut_after(cut, Cut::Torn);
        let saved = device.save_rules(&mut RuleStore::new(&mut flash, REGION).unwrap());
        assert_eq!(saved, Err(ProtocolError::Storage(StoreError::Flash)));
        flash.power_on();
        let (rebooted, _, loaded) = boot(&mut flash);
        assert_eq!(loaded, Ok(true), "cut {cut}");
        let rules = rebooted.controller().rules();
        match () {
            _ if rules == old => restored[0] += 1,
            _ if rules == new => restored[1] += 1,
            _ => panic!("cut at step {cut}: rules that were never saved"),
        }
    }
    assert!(restored[0] > 0);
    println!("{steps} steps; old, new restored: {restored:?}");
}

#[test]
fn a_save_request_cut_by_a_power_loss_is_refused_and_the_reboot_restores_the_old_rules() {
    let mut flash = Flash::new();
    let (link, _, old) = saved_then_changed(&mut flash, 100);
    let (device, mut store) = link.into_transport().into_parts();
    store.flash_mut().cut_after(300, Cut::Before);
    let mut link = connect(device, store, 0);
    assert!(matches!(
        link.save_rules(),
        Err(LinkError::Refused(ProtocolError::Storage(
            StoreError::Flash
        )))
    ));
    drop(link);
    flash.power_on();
    assert_boots_with(&mut flash, &old);
}

#[test]
fn a_copy_of_another_numeric_type_is_refused_at_boot_and_overwritten_by_the_next_save() {
    let mut flash = Flash::new();
    let mut other = Device::<f32>::new(robot_params(), 1, "f32").unwrap();
    other
        .save_rules(&mut RuleStore::new(&mut flash, REGION).unwrap())
        .unwrap();

    let (device, store, loaded) = boot(&mut flash);
    assert_eq!(loaded, Err(ProtocolError::Storage(StoreError::Numeric)));
    let fresh = Local::new(robot_params(), 1, Inputs::Needed, Wiring::Raw)
        .unwrap()
        .rules();
    assert_eq!(device.controller().rules(), fresh);
    let mut link = connect(device, store, 0);
    assert!(matches!(
        link.load_rules(),
        Err(LinkError::Refused(ProtocolError::Storage(
            StoreError::Numeric
        )))
    ));
    link.save_rules().unwrap();
    drop(link);
    assert_boots_with(&mut flash, &fresh);
}

#[test]
fn a_copy_whose_node_does_not_fit_the_hierarchy_is_refused_and_changes_nothing() {
    // A store that hands every node the bytes of the chase node: each
    // passes its CRC but the coordinators' shapes are wrong.
    struct ChaseEverywhere<'f>(Store<'f>, Vec<u8>);
    impl Persist for ChaseEverywhere<'_> {
        fn save(
            &mut self,
            rules: &dyn lcs_nostd::storage::NodeRules,
            buf: &mut [u8],
        ) -> Result<(), StoreError> {
            self.0.save(rules, buf)
        }
        fn load(
            &mut self,
            rules: &mut dyn lcs_nostd::storage::NodeRules,
            _: &mut [u8],
        ) -> Result<bool, StoreError> {
            for node in lcs_nostd::robot::Node::ALL {
                rules.check(node, &self.1)?;
            }
            unreachable!("a coordinator took the chase node's rules")
        }
    }
    let mut flash = Flash::new();
    let (mut link, mut local) = session(&mut flash);
    lockstep(&mut link, &mut local, 100, 4);
    let chase = link.download(lcs_nostd::robot::Node::Chase).unwrap();
    let (mut device, store) = link.into_transport().into_parts();
    let before = device.controller().rules();
    let mut odd = ChaseEverywhere(store, chase);
    assert_eq!(
        device.load_rules(&mut odd),
        Err(ProtocolError::Storage(StoreError::Decode))
    );
    assert_eq!(device.controller().rules(), before);
}

#[test]
fn a_device_without_storage_refuses_to_save_or_load() {
    let device: Robot = Device::new(robot_params(), 1, "test").unwrap();
    let mut link = Link::new(InProcess::new(device));
    link.hello().unwrap();
    let refused = |r| {
        matches!(
            r,
            Err(LinkError::Refused(ProtocolError::Storage(
                StoreError::NoStorage
            )))
        )
    };
    assert!(refused(link.save_rules()));
    assert!(refused(link.load_rules().map(|_| ())));
    // The session goes on.
    link.request(Request::EndEpisode).unwrap();
}
