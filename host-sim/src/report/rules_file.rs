//! Saved rule bases: `LCSR`, a postcard header, a postcard body and a CRC-32.
//!
//! The header says which numeric type and controller the body holds, so a
//! reader picks the body's type before decoding it, and the parameters the
//! rules were trained with, so they are evaluated under the same ones. Any corruption is caught
//! by the checksum before anything is decoded.
//!
//! ```
//! use host_sim::report::rules_file::{decode, decode_body, encode, Header};
//! use host_sim::train::robot::{robot_params, TrainMode};
//! use lcs_nostd::robot::Inputs;
//!
//! let header = Header::new("f32", TrainMode::Modular, Inputs::Needed, 1, 1000, robot_params());
//! let bytes = encode(&header, &vec![1u8, 2, 3]);
//! let (read, body) = decode(&bytes).unwrap();
//! assert_eq!(read, header);
//! assert_eq!(decode_body::<Vec<u8>>(&read, body).unwrap(), vec![1, 2, 3]);
//! ```

use crate::train::robot::{TrainMode, XcsNodes};
use lcs_nostd::robot::Inputs;
use lcs_nostd::Params;
use serde::{de::DeserializeOwned, Deserialize, Serialize};

/// First bytes of every rules file.
pub const MAGIC: [u8; 4] = *b"LCSR";
/// The most bytes a rules file may have (the largest rule base, the
/// monolithic baseline's 160 rules, takes under 11 KB).
pub const MAX_BYTES: u64 = 1 << 20;

/// The longest strength type name a header may hold (the names are at
/// most 6 bytes): an error quoting a name stays one short line.
pub const MAX_NUMERIC_NAME: usize = 16;

/// The format version this build writes and reads (10: the XCS nodes'
/// setting holds a `P#` per node, `XcsNodes::p_hash_at`; 9: an XCS node that
/// posts a move may hold [`lcs_nostd::robot::PassThrough`]'s actions,
/// 16-26, and `AVOID`'s rules were learnt judged on their whole move; 8: an XCS node's
/// parameters and classifiers hold the self-adaptive mutation's setting
/// and rates, `XcsParams::mutation`, `XcsParams::error_first` and
/// `XcsClassifier::mutation`; 7: the parameters hold the brigade's rule and
/// internal state, `Params::brigade` and `Params::memory`; 6: the nodes on
/// XCS in the header, their populations in the body; 5: 32 rules per
/// system, `lcs_nostd::robot::RULES_PER_SYSTEM`; 4 held 48, 3 held 64).
pub const VERSION: u16 = 10;

/// What a rules file holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Format version.
    pub version: u16,
    /// Strength type name (`lcs_nostd::Strength::NAME`).
    pub numeric: String,
    /// The controller: hierarchy (modular, holistic) or monolithic.
    pub mode: TrainMode,
    /// What the hierarchy's level 1 reads.
    pub inputs: Inputs,
    /// Seed of the training run.
    pub seed: u64,
    /// Learning cycles of the training run.
    pub steps: u64,
    /// The classifier systems' parameters (bid factors, noise: they shape
    /// frozen decisions too).
    pub params: Params,
    /// The hierarchy's nodes on XCS, and XCS's parameters; with any, the
    /// body holds their populations beside the five rule bases.
    pub xcs: XcsNodes,
}

impl Header {
    /// A header of the current version.
    pub fn new(
        numeric: &str,
        mode: TrainMode,
        inputs: Inputs,
        seed: u64,
        steps: u64,
        params: Params,
    ) -> Self {
        Self {
            version: VERSION,
            numeric: numeric.to_string(),
            mode,
            inputs,
            seed,
            steps,
            params,
            xcs: XcsNodes::NONE,
        }
    }

    /// The header with `xcs` for its nodes on XCS.
    pub fn with_xcs(self, xcs: XcsNodes) -> Self {
        Self { xcs, ..self }
    }
}

/// Why a rules file was refused.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum RulesError {
    /// Shorter than the smallest possible file.
    #[error("not a rules file: {0} bytes is too short")]
    TooShort(usize),
    /// Does not start with `LCSR`.
    #[error("not a rules file: it does not start with LCSR")]
    Magic,
    /// The checksum does not match: the file is corrupt.
    #[error("corrupt rules file: CRC-32 {found:08x}, expected {expected:08x}")]
    Checksum {
        /// Computed over the file.
        found: u32,
        /// Stored in the file.
        expected: u32,
    },
    /// Written by another format version.
    #[error("rules file version {0}, this build reads version {VERSION}")]
    Version(u16),
    /// The header or body did not decode.
    #[error("corrupt rules file: {0}")]
    Decode(String),
    /// The header and the body name different strength types.
    #[error("corrupt rules file: the header says {header} strengths, the rules are {body}")]
    Numeric {
        /// The header's type.
        header: String,
        /// The body's type.
        body: String,
    },
    /// Decoded, but the engine refused the rules.
    #[error("invalid rules: {0}")]
    Invalid(lcs_nostd::Error),
    /// The header's nodes on XCS are not the ones whose populations the
    /// body holds, or more than a hierarchy takes.
    #[error(
        "corrupt rules file: the header puts [{header}] on XCS, the body holds populations of [{body}] (at most {} nodes)",
        crate::train::robot::XCS_NODES
    )]
    XcsNodes {
        /// The header's nodes.
        header: String,
        /// The body's.
        body: String,
    },
    /// The rules were trained with another wiring than the one asked for.
    #[error(
        "rules trained with the {} wiring, not the {} one asked for (--wiring {})",
        trained.name(),
        asked.name(),
        asked.name()
    )]
    Wiring {
        /// The wiring the rules' shapes tell.
        trained: lcs_nostd::robot::Wiring,
        /// The wiring asked for.
        asked: lcs_nostd::robot::Wiring,
    },
}

/// The bytes of a rules file holding `body`. The body starts with the
/// strength type's name again, so that a header edited to name another type
/// (`I20F12` and `I16F16` strengths take the same bytes) is refused.
pub fn encode<B: Serialize>(header: &Header, body: &B) -> Vec<u8> {
    let mut bytes = MAGIC.to_vec();
    // Serialising plain data into a Vec cannot fail.
    bytes.extend(postcard::to_stdvec(header).expect("a header serialises"));
    bytes.extend(postcard::to_stdvec(&(header.numeric.as_str(), body)).expect("rules serialise"));
    let crc = lcs_nostd::protocol::crc32(&bytes);
    bytes.extend(crc.to_le_bytes());
    bytes
}

/// Checks magic, checksum and version, and returns the header and the body's bytes.
pub fn decode(bytes: &[u8]) -> Result<(Header, &[u8]), RulesError> {
    if bytes.len() < MAGIC.len() + 4 {
        return Err(RulesError::TooShort(bytes.len()));
    }
    if bytes[..4] != MAGIC {
        return Err(RulesError::Magic);
    }
    let (content, tail) = bytes.split_at(bytes.len() - 4);
    let expected = u32::from_le_bytes([tail[0], tail[1], tail[2], tail[3]]);
    let found = lcs_nostd::protocol::crc32(content);
    if found != expected {
        return Err(RulesError::Checksum { found, expected });
    }
    // The version comes first, so a file of another version is named as such
    // even when its header has another layout.
    let decode_error = |e: postcard::Error| RulesError::Decode(e.to_string());
    let (version, _): (u16, &[u8]) =
        postcard::take_from_bytes(&content[4..]).map_err(decode_error)?;
    if version != VERSION {
        return Err(RulesError::Version(version));
    }
    let (header, body): (Header, &[u8]) =
        postcard::take_from_bytes(&content[4..]).map_err(decode_error)?;
    if header.numeric.len() > MAX_NUMERIC_NAME {
        return Err(RulesError::Decode(format!(
            "a strength type name of {} bytes, at most {MAX_NUMERIC_NAME}",
            header.numeric.len()
        )));
    }
    Ok((header, body))
}

/// Decodes the body of a file whose header is `header`: its strength type
/// must be the header's, and trailing bytes are refused.
pub fn decode_body<B: DeserializeOwned>(header: &Header, body: &[u8]) -> Result<B, RulesError> {
    match postcard::take_from_bytes::<(String, B)>(body) {
        Ok(((numeric, _), _)) if numeric != header.numeric => Err(RulesError::Numeric {
            header: header.numeric.clone(),
            body: excerpt(&numeric),
        }),
        Ok(((_, value), [])) => Ok(value),
        Ok((_, rest)) => Err(RulesError::Decode(format!(
            "{} bytes after the rules",
            rest.len()
        ))),
        Err(e) => Err(RulesError::Decode(e.to_string())),
    }
}

/// `name`, cut after [`MAX_NUMERIC_NAME`] characters.
fn excerpt(name: &str) -> String {
    match name.char_indices().nth(MAX_NUMERIC_NAME) {
        Some((end, _)) => format!("{}... ({} bytes)", &name[..end], name.len()),
        None => name.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::train::robot::robot_params;

    fn sample() -> Vec<u8> {
        encode(
            &Header::new(
                "i16f16",
                TrainMode::Holistic,
                Inputs::Full,
                3,
                10,
                robot_params(),
            ),
            &(7u32, String::from("rules")),
        )
    }

    #[test]
    fn every_flipped_bit_is_caught() {
        let good = sample();
        for i in 0..good.len() * 8 {
            let mut bad = good.clone();
            bad[i / 8] ^= 1 << (i % 8);
            assert!(decode(&bad).is_err(), "bit {i}");
        }
    }

    #[test]
    fn truncation_and_foreign_files_are_refused() {
        let good = sample();
        assert_eq!(decode(&good[..5]), Err(RulesError::TooShort(5)));
        assert!(matches!(
            decode(&good[..good.len() - 1]),
            Err(RulesError::Checksum { .. })
        ));
        assert_eq!(decode(b"PNG\x89\0\0\0\0\0"), Err(RulesError::Magic));
    }

    #[test]
    fn another_version_is_refused() {
        let mut header = Header::new(
            "f32",
            TrainMode::Modular,
            Inputs::Needed,
            1,
            1,
            robot_params(),
        );
        header.version = VERSION + 1;
        assert_eq!(
            decode(&encode(&header, &0u8)),
            Err(RulesError::Version(VERSION + 1))
        );
    }

    #[test]
    fn a_file_of_the_previous_format_is_named_as_such() {
        // Version 2 had no `inputs` in its header: only the version is read.
        let mut bytes = MAGIC.to_vec();
        bytes.extend(postcard::to_stdvec(&2u16).unwrap());
        bytes.extend(b"an older header and body");
        let crc = lcs_nostd::protocol::crc32(&bytes);
        bytes.extend(crc.to_le_bytes());
        let error = decode(&bytes).unwrap_err();
        assert_eq!(error, RulesError::Version(2));
        assert_eq!(
            error.to_string(),
            "rules file version 2, this build reads version 10"
        );
    }

    #[test]
    fn body_must_decode_exactly() {
        let bytes = sample();
        let (header, body) = decode(&bytes).unwrap();
        assert_eq!(
            decode_body::<(u32, String)>(&header, body).unwrap(),
            (7, "rules".to_string())
        );
        assert!(decode_body::<u32>(&header, body).is_err());
    }

    #[test]
    fn a_header_that_names_another_type_is_refused() {
        // The same body under a header edited to say i20f12, its CRC recomputed.
        let good = sample();
        let (mut header, body) = decode(&good).unwrap();
        let body: (u32, String) = decode_body(&header, body).unwrap();
        let mut relabelled = encode(&header, &body);
        header.numeric = "i20f12".into();
        let head = postcard::to_stdvec(&header).unwrap();
        let old_head = postcard::to_stdvec(&decode(&good).unwrap().0).unwrap();
        relabelled.splice(4..4 + old_head.len(), head);
        let n = relabelled.len() - 4;
        let crc = lcs_nostd::protocol::crc32(&relabelled[..n]);
        relabelled[n..].copy_from_slice(&crc.to_le_bytes());
        let (read, body) = decode(&relabelled).unwrap();
        assert_eq!(read.numeric, "i20f12");
        assert_eq!(
            decode_body::<(u32, String)>(&read, body),
            Err(RulesError::Numeric {
                header: "i20f12".into(),
                body: "i16f16".into()
            })
        );
    }

    #[test]
    fn a_long_type_name_is_refused_and_quoted_short() {
        // A crafted file, its CRC right: a 900 KB name in the header, then in the body.
        let long = "x".repeat(900_000);
        let header = Header::new(
            &long,
            TrainMode::Modular,
            Inputs::Needed,
            1,
            1,
            robot_params(),
        );
        let error = decode(&encode(&header, &0u8)).unwrap_err();
        assert_eq!(
            error,
            RulesError::Decode("a strength type name of 900000 bytes, at most 16".into())
        );
        let header = Header::new(
            "f32",
            TrainMode::Modular,
            Inputs::Needed,
            1,
            1,
            robot_params(),
        );
        let mut bytes = MAGIC.to_vec();
        bytes.extend(postcard::to_stdvec(&header).unwrap());
        bytes.extend(postcard::to_stdvec(&(long.as_str(), 0u8)).unwrap());
        let crc = lcs_nostd::protocol::crc32(&bytes);
        bytes.extend(crc.to_le_bytes());
        let (read, body) = decode(&bytes).unwrap();
        let error = decode_body::<u8>(&read, body).unwrap_err().to_string();
        assert!(
            error.len() < 120,
            "{} bytes: {}",
            error.len(),
            &error[..200]
        );
        assert!(
            error.ends_with("xxxxxxxxxxxxxxxx... (900000 bytes)"),
            "{error}"
        );
    }
}
