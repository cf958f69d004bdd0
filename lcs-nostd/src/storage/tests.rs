//! The store against [`RamFlash`]: power cut at every step of a save, many
//! saves around the region, corrupted bytes, and copies it must refuse.
//! The rules are five byte strings ([`Blobs`]), so that every length and
//! every part count comes up; the device's own rules are tested over the
//! link (tests/tests/storage.rs).

use super::format::{commit_key, part_key, Commit, Found, NodeRecord, STORE_FORMAT};
use super::*;
use crate::robot::{Node, NodeMap, NODES};
use crate::I16F16;
use std::vec::Vec;

/// The sweeps' flash: 6 pages of 1 KiB (the nRF51's page), so a copy
/// takes several items and pages, and a few saves wrap the region.
type Small = RamFlash<{ 6 * 1024 }, 1024>;
const SMALL: core::ops::Range<u32> = 0..6 * 1024;
type Store = RuleStore<Small>;
/// The device's buffer: one node's bytes.
const BUF: usize = 1024;

/// The first byte of every node a [`Blobs`] checks as valid.
const VALID: u8 = 0xA5;

/// Five nodes' bytes, and what a load did to them.
#[derive(Clone, Debug, Default, PartialEq)]
struct Blobs {
    nodes: NodeMap<Vec<u8>>,
    layout: Option<Layout>,
    /// Nodes checked, then restored, in the order it happened.
    checked: Vec<Node>,
    restored: Vec<Node>,
}

impl NodeRules for Blobs {
    fn layout(&self) -> Layout {
        self.layout
            .unwrap_or(Layout::of::<I16F16>(NodeMap::splat(32)))
    }

    fn snapshot(&self, node: Node, buf: &mut [u8]) -> Result<usize, StoreError> {
        let bytes = &self.nodes[node];
        buf.get_mut(..bytes.len())
            .ok_or(StoreError::TooLarge)?
            .copy_from_slice(bytes);
        Ok(bytes.len())
    }

    fn check(&mut self, node: Node, bytes: &[u8]) -> Result<(), StoreError> {
        self.checked.push(node);
        match bytes.first() {
            Some(&VALID) => Ok(()),
            _ => Err(StoreError::Decode),
        }
    }

    fn restore(&mut self, node: Node, bytes: &[u8]) -> Result<(), StoreError> {
        assert_eq!(
            self.checked.len(),
            NODES,
            "restored before all were checked"
        );
        self.restored.push(node);
        self.nodes[node] = bytes.to_vec();
        Ok(())
    }
}

/// Copy number `i`: each node its own bytes and length, 1 or 2 parts.
fn blobs(i: u64) -> Blobs {
    let mut out = Blobs::default();
    for (node, bytes) in out.nodes.iter_mut() {
        let k = node.index();
        let len = 20 + (i as usize * 37 + k * 53) % (PART_BYTES + 60);
        *bytes = (0..len)
            .map(|j| (i as usize * 31 + k * 7 + j * 13) as u8)
            .collect();
        bytes[0] = VALID;
    }
    out
}

/// What a load into fresh [`Blobs`] gives: the nodes, or `None`.
fn load(store: &mut Store) -> Result<Option<NodeMap<Vec<u8>>>, StoreError> {
    let mut into = Blobs::default();
    let found = store.load(&mut into, &mut [0; BUF])?;
    if found {
        assert_eq!(into.restored, Node::ALL);
    } else {
        assert!(into.restored.is_empty());
    }
    Ok(found.then_some(into.nodes))
}

fn save(store: &mut Store, rules: &Blobs) -> Result<(), StoreError> {
    store.save(rules, &mut [0; BUF])
}

fn store(flash: Small) -> Store {
    RuleStore::new(flash, SMALL).unwrap()
}

/// The flash after saving copies `0..count` in one session.
fn after_saves(count: u64) -> Small {
    let mut store = store(Small::new());
    for i in 0..count {
        save(&mut store, &blobs(i)).unwrap();
    }
    store.into_flash()
}

/// Writes `rules`' parts into `slot` by hand, of `generation`, and returns
/// their commit for rules encoding `encoding`, not yet written.
fn put_parts(s: &mut Store, slot: u8, generation: u32, rules: &Blobs) -> impl Fn(u16) -> Commit {
    let mut nodes = NodeMap::splat(NodeRecord::default());
    for (node, record) in nodes.iter_mut() {
        let bytes = &rules.nodes[node];
        *record = NodeRecord {
            len: bytes.len() as u16,
            crc: crate::checksum::crc32(bytes),
        };
        for (index, chunk) in bytes.chunks(PART_BYTES).enumerate() {
            let mut part = generation.to_le_bytes().to_vec();
            part.extend_from_slice(chunk);
            s.put_raw(part_key(slot, node, index), &part).unwrap();
        }
    }
    let layout = rules.layout();
    move |encoding| Commit {
        generation,
        encoding,
        layout,
        nodes,
    }
}

#[test]
fn saves_go_on_past_generation_u32_max() {
    let mut s = store(Small::new());
    // A copy of the last generation before the wrap, as 2^32 saves leave it.
    let commit = put_parts(&mut s, 0, u32::MAX, &blobs(1));
    let commit = commit(RULES_ENCODING).encode();
    s.put_raw(commit_key(0), &commit).unwrap();
    assert_eq!(load(&mut s), Ok(Some(blobs(1).nodes)));
    // Generations 0, 1, 2 follow it, each the newest in turn, and a reboot
    // finds each.
    for i in 2..5 {
        save(&mut s, &blobs(i)).unwrap();
        assert_eq!(load(&mut s), Ok(Some(blobs(i).nodes)), "copy {i}");
        let mut rebooted = store(s.into_flash());
        assert_eq!(load(&mut rebooted), Ok(Some(blobs(i).nodes)), "copy {i}");
        s = rebooted;
    }
}

/// Cuts the power at every step (word written, page erased) of the save of
/// copy `saved` over `base`, `how`; after each cut, a reboot must load the
/// previous copy or the new one, byte for byte, and a further save must
/// work. Returns the number of steps the save takes (each one a cut point).
fn sweep(base: &Small, saved: u64, how: Cut) -> u32 {
    let next = blobs(saved).nodes;
    let previous = saved.checked_sub(1).map(|i| blobs(i).nodes);
    let mut whole = store(base.clone());
    save(&mut whole, &blobs(saved)).unwrap();
    let steps = whole.into_flash().steps() - base.steps();
    assert!(steps > 0);
    let after = blobs(saved + 1);
    for cut in 0..steps {
        let mut flash = base.clone();
        flash.cut_after(cut, how);
        let mut cut_short = store(flash);
        assert_eq!(
            save(&mut cut_short, &blobs(saved)),
            Err(StoreError::Flash),
            "cut {cut}"
        );
        let mut flash = cut_short.into_flash();
        assert!(flash.is_off());
        flash.power_on();
        // The reboot.
        let mut rebooted = store(flash);
        let loaded = load(&mut rebooted);
        let ok = loaded == Ok(previous.clone()) || loaded == Ok(Some(next.clone()));
        assert!(ok, "{how:?} cut at step {cut} of {steps}: {loaded:?}");
        save(&mut rebooted, &after).unwrap();
        assert_eq!(
            load(&mut rebooted),
            Ok(Some(after.nodes.clone())),
            "cut {cut}"
        );
    }
    steps
}

/// The steps of the save of copy `saved` over `base` that erase a page.
fn erase_steps(base: &Small, saved: u64) -> Vec<u32> {
    let mut steps = Vec::new();
    let mut erased = base.erases();
    for cut in 0.. {
        let mut flash = base.clone();
        flash.cut_after(cut, Cut::Before);
        let mut s = store(flash);
        let done = save(&mut s, &blobs(saved)).is_ok();
        let flash = s.into_flash();
        if flash.erases() > erased {
            steps.push(cut);
            erased = flash.erases();
        }
        if done {
            return steps;
        }
    }
    unreachable!()
}

#[test]
fn a_save_cut_at_any_step_leaves_the_previous_copy_or_the_new_one() {
    let (mut cut_points, mut erase_points) = (0, 0);
    // Every state of the region over laps of it: empty, one copy, both
    // slots, then saves that erase pages and migrate items.
    for saves in 0..=9 {
        let base = after_saves(saves);
        for how in [Cut::Before, Cut::Torn] {
            cut_points += sweep(&base, saves, how);
        }
        erase_points += 2 * erase_steps(&base, saves).len();
    }
    assert!(cut_points > 3000, "{cut_points} cut points");
    assert!(erase_points > 10, "{erase_points} erase cut points");
    std::println!("{cut_points} cut points, {erase_points} of them at an erase");
}

/// `base` after the save of copy `saved` lost power halfway through its
/// step `step` (an erase), powered on again.
fn torn_erase(base: &Small, saved: u64, step: u32) -> Small {
    let mut flash = base.clone();
    flash.cut_after(step, Cut::Torn);
    let mut s = store(flash);
    assert!(save(&mut s, &blobs(saved)).is_err());
    let mut torn = s.into_flash();
    torn.power_on();
    torn
}

#[test]
fn a_cut_while_rebooting_after_a_torn_erase_loses_nothing() {
    // A torn erase leaves a page the map repairs at the next load (it
    // erases it again, or redoes a migration): cut that repair too, at
    // every step, and boot once more.
    let (mut repairs, mut cuts) = (0, 0);
    for saves in 3..=9 {
        let base = after_saves(saves);
        let previous = Some(blobs(saves - 1).nodes);
        for first in erase_steps(&base, saves) {
            let torn = torn_erase(&base, saves, first);
            let mut probe = store(torn.clone());
            assert_eq!(load(&mut probe), Ok(previous.clone()));
            let repair_steps = probe.into_flash().steps() - torn.steps();
            repairs += u32::from(repair_steps > 0);
            for second in 0..repair_steps {
                let mut flash = torn.clone();
                flash.cut_after(second, Cut::Torn);
                let mut s = store(flash);
                assert!(load(&mut s).is_err());
                let mut flash = s.into_flash();
                flash.power_on();
                let loaded = load(&mut store(flash));
                assert_eq!(loaded, Ok(previous.clone()), "{saves} {first} {second}");
                cuts += 1;
            }
        }
    }
    assert!(repairs > 0);
    std::println!("{repairs} loads repaired a torn erase; {cuts} cuts during those repairs");
}

#[test]
fn a_save_after_a_torn_erase_cut_at_any_step_loses_nothing() {
    // The boot after a torn erase loads the previous copy (repairing what
    // it must); the next save then writes over what the tear left: cut it
    // at every step, both ways, and boot again.
    let mut cut_points = 0;
    // Every other count of copies before, as the region fills and wraps.
    for saves in (3..=9).step_by(2) {
        let base = after_saves(saves);
        for first in erase_steps(&base, saves) {
            let mut booted = store(torn_erase(&base, saves, first));
            assert_eq!(load(&mut booted), Ok(Some(blobs(saves - 1).nodes)));
            let after_boot = booted.into_flash();
            for how in [Cut::Before, Cut::Torn] {
                cut_points += sweep(&after_boot, saves, how);
            }
        }
    }
    assert!(cut_points > 1000, "{cut_points} cut points");
    std::println!("{cut_points} cut points in saves after a torn erase");
}

#[test]
fn many_saves_wrap_the_region_and_the_newest_is_always_returned() {
    let mut store = store(Small::new());
    for i in 0..100 {
        save(&mut store, &blobs(i)).unwrap();
        assert_eq!(load(&mut store), Ok(Some(blobs(i).nodes)), "save {i}");
        if i % 10 == 9 {
            // A reboot: a store that knows nothing but the flash.
            store = RuleStore::new(store.into_flash(), SMALL).unwrap();
            assert_eq!(
                load(&mut store),
                Ok(Some(blobs(i).nodes)),
                "reboot after {i}"
            );
        }
    }
    let flash = store.into_flash();
    // 6 pages, erased over and over: the map wrapped many times.
    assert!(flash.erases() > 6 * 10, "{} erases", flash.erases());
}

/// Where `needle` first lies in `haystack`.
fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}

#[test]
fn a_corrupted_byte_in_the_newest_copy_falls_back_to_the_previous_one() {
    let (older, newer) = (blobs(6).nodes, blobs(7).nodes);
    let flash = after_saves(8);
    // Node 3 of the newest copy, behind its part's generation.
    let at = find(flash.as_bytes(), &newer[Node::Select][..16]).unwrap();
    for offset in [0, 5, 15] {
        let mut bad = flash.clone();
        bad.as_bytes_mut()[at + offset] ^= 0x10;
        assert_eq!(load(&mut store(bad)), Ok(Some(older.clone())));
    }
    // Every byte of the region, one at a time: the newest copy, the
    // previous one, or nothing (a page the map re-erases); never other
    // bytes and never a refusal.
    let mut outcomes = [0u32; 3];
    for index in 0..flash.as_bytes().len() {
        let mut bad = flash.clone();
        bad.as_bytes_mut()[index] ^= 0x01;
        match load(&mut store(bad)) {
            Ok(Some(r)) if r == newer => outcomes[0] += 1,
            Ok(Some(r)) if r == older => outcomes[1] += 1,
            Ok(None) => outcomes[2] += 1,
            other => panic!("byte {index}: {other:?}"),
        }
    }
    std::println!("newest, previous, none: {outcomes:?}");
    assert!(outcomes[1] > 0);
}

#[test]
fn a_load_checks_every_node_before_it_restores_any() {
    let mut s = store(Small::new());
    save(&mut s, &blobs(1)).unwrap();
    // The newest copy's node 3 is intact but does not check.
    let mut bad = blobs(2);
    bad.nodes[Node::Select][0] = !VALID;
    save(&mut s, &bad).unwrap();
    let mut into = Blobs::default();
    assert_eq!(s.load(&mut into, &mut [0; BUF]), Err(StoreError::Decode));
    assert_eq!(into.checked, Node::ALL[..4]);
    assert!(into.restored.is_empty());
    assert_eq!(into.nodes, Blobs::default().nodes);
    // A node longer than the buffer lent: refused before any restore.
    save(&mut s, &blobs(3)).unwrap();
    let mut into = Blobs::default();
    let longest = blobs(3).nodes.values().iter().map(Vec::len).max().unwrap();
    let mut short = vec![0; longest - 1];
    assert_eq!(s.load(&mut into, &mut short), Err(StoreError::TooLarge));
    assert!(into.restored.is_empty());
    assert_eq!(load(&mut s), Ok(Some(blobs(3).nodes)));
}

#[test]
fn copies_of_another_layout_version_or_format_are_refused_with_their_error() {
    let mut s = store(Small::new());
    let saved = blobs(3);
    save(&mut s, &saved).unwrap();
    let refused = |s: &mut Store, layout: Layout| {
        let mut into = Blobs {
            layout: Some(layout),
            ..Blobs::default()
        };
        let result = s.load(&mut into, &mut [0; BUF]);
        assert!(into.checked.is_empty() && into.restored.is_empty());
        result
    };
    assert_eq!(
        refused(&mut s, Layout::of::<f32>(NodeMap::splat(32))),
        Err(StoreError::Numeric)
    );
    assert_eq!(
        refused(
            &mut s,
            Layout::of::<I16F16>(NodeMap::new([32, 32, 32, 32, 48]))
        ),
        Err(StoreError::Capacity)
    );
    assert_eq!(load(&mut s), Ok(Some(saved.nodes.clone())));

    // The slot after the newest (slot 1, generation 2), written by hand.
    let commit = put_parts(&mut s, 1, 2, &saved);
    let old = crate::protocol::PROTOCOL_VERSION;
    s.put_raw(commit_key(1), &commit(old).encode()).unwrap();
    assert_eq!(load(&mut s), Err(StoreError::Version { found: old }));
    // The same copy of this version is fine.
    let current = commit(RULES_ENCODING);
    s.put_raw(commit_key(1), &current.encode()).unwrap();
    assert_eq!(load(&mut s), Ok(Some(saved.nodes.clone())));
    // Another format: the newest commit is refused by its format.
    let mut foreign = current.encode();
    foreign[0..2].copy_from_slice(&(STORE_FORMAT - 1).to_le_bytes());
    foreign[2..6].copy_from_slice(&3u32.to_le_bytes());
    assert_eq!(Commit::parse(&foreign).map(|f| f.generation()), Some(3));
    s.put_raw(commit_key(1), &foreign).unwrap();
    assert_eq!(
        load(&mut s),
        Err(StoreError::Format {
            found: STORE_FORMAT - 1
        })
    );
    // A save after all that becomes the newest (generation 4, slot 0).
    save(&mut s, &blobs(8)).unwrap();
    assert_eq!(load(&mut s), Ok(Some(blobs(8).nodes)));
    assert!(matches!(
        Commit::parse(&current.encode()),
        Some(Found::Commit(_))
    ));
}

#[test]
fn a_node_larger_than_the_buffer_is_refused_and_the_previous_copy_stays() {
    let mut s = store(Small::new());
    save(&mut s, &blobs(1)).unwrap();
    let mut big = blobs(2);
    big.nodes[Node::Final] = vec![VALID; BUF + 1];
    assert_eq!(save(&mut s, &big), Err(StoreError::TooLarge));
    // More parts than a node has, even with a buffer that takes them.
    big.nodes[Node::Final] = vec![VALID; MAX_PARTS * PART_BYTES + 1];
    let mut huge = vec![0; MAX_PARTS * PART_BYTES + 1];
    assert_eq!(s.save(&big, &mut huge), Err(StoreError::TooLarge));
    s.forget();
    assert_eq!(load(&mut s), Ok(Some(blobs(1).nodes)));
}

#[test]
fn a_region_too_small_for_two_copies_fails_the_save_with_full_and_keeps_the_first() {
    // 4 pages of 1 KiB: the map's working page leaves room for one copy
    // of the largest nodes, not two.
    let mut big = blobs(1);
    for (_, node) in big.nodes.iter_mut() {
        node.resize(2 * PART_BYTES, VALID);
    }
    let mut s = RuleStore::new(Small::new(), 0..4 * 1024).unwrap();
    s.save(&big, &mut [0; BUF]).unwrap();
    let mut next = big.clone();
    next.nodes[Node::Chase][1] ^= 1;
    assert_eq!(s.save(&next, &mut [0; BUF]), Err(StoreError::Full));
    s.forget();
    assert_eq!(load(&mut s), Ok(Some(big.nodes)));
}

#[test]
fn a_region_not_of_whole_pages_or_too_small_is_refused() {
    assert!(RuleStore::new(Small::new(), 0..4 * 1024).is_ok());
    let refused = |r| RuleStore::new(Small::new(), r).err();
    assert_eq!(refused(0..3 * 1024), Some(StoreError::Region));
    assert_eq!(refused(0..4000), Some(StoreError::Region));
    assert_eq!(refused(1024..7 * 1024), Some(StoreError::Region));
    // Pages too small for an item.
    let tiny = RamFlash::<4096, 256>::new();
    assert_eq!(
        RuleStore::new(tiny, 0..4096).err(),
        Some(StoreError::Region)
    );
}

#[test]
fn without_a_store_a_save_and_a_load_are_refused() {
    let mut none = NoStorage;
    let mut rules = blobs(1);
    assert_eq!(none.save(&rules, &mut [0; BUF]), Err(StoreError::NoStorage));
    assert_eq!(
        none.load(&mut rules, &mut [0; BUF]),
        Err(StoreError::NoStorage)
    );
}
