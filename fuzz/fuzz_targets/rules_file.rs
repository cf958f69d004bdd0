//! Arbitrary bytes as a rules file (`host_sim::report::rules_file::decode`).
//!
//! The bytes are decoded as they are, and again with their first four
//! bytes replaced by the magic and their last four by a correct CRC-32
//! (which a mutator would hardly ever hit by chance), so that the header
//! and the rules behind it are decoded too. A file that decodes is loaded
//! as `eval` loads it (`host_sim::session::run_frozen`: any controller,
//! XCS nodes among them, built from the header, the rules restored) and
//! makes a few frozen decisions. A rules file written by `train`
//! (`out/rules.lcsr`) is a good seed. Checked: nothing panics.

#![no_main]

use host_sim::report::rules_file::MAGIC;
use host_sim::session::run_frozen;
use libfuzzer_sys::fuzz_target;

fn check(bytes: &[u8]) {
    if let Err(e) = run_frozen(bytes, 8, 1) {
        let _ = e.to_string();
    }
}

fuzz_target!(|data: &[u8]| {
    check(data);
    // The same bytes with the magic and the CRC-32 made right: a real rules
    // file (a good seed) stays as it is, and a mutation of one keeps
    // passing the checksum.
    let content = data.get(MAGIC.len()..data.len().saturating_sub(4));
    let mut file = MAGIC.to_vec();
    file.extend_from_slice(content.unwrap_or_default());
    let crc = lcs_nostd::protocol::crc32(&file);
    file.extend_from_slice(&crc.to_le_bytes());
    check(&file);
});
