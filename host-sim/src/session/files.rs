//! A session's files: the world read (map, world parameters) and rules
//! files decoded, each refused past its size, and the files `train` writes.

use super::error::RobotError;
use super::outcome::TrainOutcome;
use crate::env::world::{Map, WorldConfig, MAX_MAP_BYTES};
use crate::numeric::Numeric;
use crate::report::plot::{self, LearningCurve, PhaseCurve};
use crate::report::rules_file::{self, Header, RulesError};
use crate::train::robot::{schedule, Feedback, TrainMode, PAPER_MAP_NAME};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Where a world comes from: a map file (or the built-in paper map), a TOML
/// file of world parameters, and single parameters overriding the file's.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WorldSource {
    /// Map file; `None`: the built-in paper map.
    pub map: Option<PathBuf>,
    /// TOML file of world parameters.
    pub config: Option<PathBuf>,
    /// Emergency radius.
    pub emergency_radius: Option<u32>,
    /// Lost radius.
    pub lost_radius: Option<u32>,
    /// The object steps once every this many cycles.
    pub object_period: Option<u32>,
    /// Cycles per episode at most.
    pub episode_limit: Option<u32>,
}

/// The most bytes a world configuration file may have.
const MAX_CONFIG_BYTES: u64 = 64 * 1024;

/// The bytes of the file at `path`, refused if there are more than `limit`
/// (before they are all read: `/dev/zero` is refused, not read).
pub(crate) fn read_at_most(path: &Path, limit: u64) -> Result<Vec<u8>, RobotError> {
    use std::io::Read;
    let io = |source| RobotError::Read {
        path: path.to_owned(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(RobotError::TooLarge {
            path: path.to_owned(),
            limit,
        });
    }
    Ok(bytes)
}

/// A rules file's bytes and the path its errors name: read from a file
/// ([`RulesFile::read`]), or held in memory under a name of one's own.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RulesFile {
    /// Where the bytes came from, for errors.
    pub path: PathBuf,
    /// The file's bytes.
    pub bytes: Vec<u8>,
}

impl RulesFile {
    /// The rules file at `path` (at most [`rules_file::MAX_BYTES`]).
    pub fn read(path: &Path) -> Result<Self, RobotError> {
        Ok(Self {
            path: path.to_owned(),
            bytes: read_at_most(path, rules_file::MAX_BYTES)?,
        })
    }
}

fn write(path: &Path, bytes: impl AsRef<[u8]>) -> Result<(), RobotError> {
    crate::output::write_atomic(path, bytes.as_ref())
        .map_err(crate::output::write_error(path))
        .map_err(RobotError::from)
}

/// The map in the file at `path` (at most [`MAX_MAP_BYTES`]).
pub fn load_map(path: &Path) -> Result<Map, RobotError> {
    let text = String::from_utf8_lossy(&read_at_most(path, MAX_MAP_BYTES)?).into_owned();
    Map::parse(&text).map_err(|source| RobotError::Map {
        path: path.to_owned(),
        source,
    })
}

impl WorldSource {
    /// The map's name in reports: its file, or the built-in paper map.
    pub fn map_name(&self) -> String {
        self.map
            .as_ref()
            .map_or_else(|| PAPER_MAP_NAME.into(), |path| path.display().to_string())
    }

    /// The map and configuration these options name.
    pub fn load(&self) -> Result<(Map, WorldConfig), RobotError> {
        let map = match &self.map {
            None => Map::paper(),
            Some(path) => load_map(path)?,
        };
        let mut config = match &self.config {
            None => WorldConfig::default(),
            Some(path) => {
                let text =
                    String::from_utf8_lossy(&read_at_most(path, MAX_CONFIG_BYTES)?).into_owned();
                WorldConfig::from_toml(&text).map_err(|source| RobotError::Config {
                    path: path.clone(),
                    source,
                })?
            }
        };
        let set = |target: &mut u32, value: Option<u32>| *target = value.unwrap_or(*target);
        set(&mut config.emergency_radius, self.emergency_radius);
        set(&mut config.lost_radius, self.lost_radius);
        set(&mut config.object_period, self.object_period);
        set(&mut config.episode_limit, self.episode_limit);
        config.validate().map_err(|source| RobotError::Config {
            path: "flags".into(),
            source,
        })?;
        Ok((map, config))
    }
}

/// The files `train` writes into its output directory.
pub const TRAIN_FILES: [&str; 5] = [
    "curve.csv",
    "curve.svg",
    "rules.lcsr",
    "rules.txt",
    "path.svg",
];

/// The rules files `train --checkpoints` adds, one per phase of `mode`'s
/// schedule under `feedback` in order: `rules-1-level-1.lcsr` ... (the
/// controller as that phase left it; the last phase's is `rules.lcsr`
/// again).
pub fn checkpoint_files(mode: TrainMode, feedback: Feedback) -> Vec<String> {
    schedule(mode, feedback)
        .iter()
        .enumerate()
        .map(|(i, phase)| format!("rules-{}-{}.lcsr", i + 1, phase.name.replace(' ', "-")))
        .collect()
}

/// Every mode's [`checkpoint_files`]: what a run that keeps none replaces
/// of an earlier run's.
pub fn all_checkpoint_files() -> Vec<String> {
    let feedbacks = <Feedback as clap::ValueEnum>::value_variants();
    let mut names: Vec<String> = <TrainMode as clap::ValueEnum>::value_variants()
        .iter()
        .flat_map(|&mode| {
            feedbacks
                .iter()
                .flat_map(move |&f| checkpoint_files(mode, f))
        })
        .collect();
    names.sort();
    names.dedup();
    names
}

/// The files `train` writes: [`TRAIN_FILES`], and with `checkpoints`
/// [`checkpoint_files`].
pub fn train_files(mode: TrainMode, feedback: Feedback, checkpoints: bool) -> Vec<String> {
    let mut files: Vec<String> = TRAIN_FILES.map(String::from).into();
    if checkpoints {
        files.extend(checkpoint_files(mode, feedback));
    }
    files
}

/// Writes the curve (CSV and SVG), the rules (binary and text) and the
/// picture, [`TRAIN_FILES`], and with `checkpoints` each phase's rules
/// ([`checkpoint_files`]), into `dir` (an [`crate::output::OutputSet`]'s
/// staging directory, swapped in whole once they are all written).
pub fn write_outputs(
    dir: &Path,
    (mode, feedback): (TrainMode, Feedback),
    outcome: &TrainOutcome,
    checkpoints: bool,
) -> Result<(), RobotError> {
    let mut csv = String::from("phase,step,cumulative_ratio,window_ratio\n");
    for phase in &outcome.phases {
        for p in &phase.curve {
            let _ = writeln!(
                csv,
                "{},{},{:.6},{:.6}",
                phase.name, p.step, p.cumulative, p.window
            );
        }
    }
    let files = TRAIN_FILES.map(|f| dir.join(f));
    write(&files[0], csv)?;
    let mut end_step = 0;
    let phases = outcome
        .phases
        .iter()
        .map(|p| {
            end_step += p.steps;
            PhaseCurve {
                name: p.name.clone(),
                points: p.curve.clone(),
                end_step,
                exploit_ratio: p.evaluation.moves.ratio(),
            }
        })
        .collect();
    let curve = LearningCurve {
        title: format!("{} training: correct-move ratio", mode.name()),
        phases,
        window: outcome.window,
        exploit_cycles: outcome.evaluation.steps(),
    };
    plot::learning_curve_svg(&files[1], &curve)?;
    write(&files[2], &outcome.rules)?;
    write(&files[3], &outcome.rules_text)?;
    plot::world_svg(&files[4], &outcome.picture)?;
    if checkpoints {
        for (name, rules) in checkpoint_files(mode, feedback)
            .iter()
            .zip(&outcome.checkpoints)
        {
            write(&dir.join(name), rules)?;
        }
    }
    Ok(())
}

fn numeric_of(header: &Header) -> Result<Numeric, RulesError> {
    Numeric::named(&header.numeric)
        .ok_or_else(|| RulesError::Decode(format!("unknown numeric type {:?}", header.numeric)))
}

/// Makes a [`RulesError`] the [`RobotError`] that names the file at `path`.
pub(crate) fn in_file(path: &Path) -> impl Fn(RulesError) -> RobotError + '_ {
    move |source| RobotError::Rules {
        path: path.to_owned(),
        source,
    }
}

/// The header, body and strength type of the rules file `bytes`, read
/// from `path`.
pub(crate) fn decode_file<'a>(
    path: &Path,
    bytes: &'a [u8],
) -> Result<(Header, &'a [u8], Numeric), RobotError> {
    let (header, body) = rules_file::decode(bytes).map_err(in_file(path))?;
    let numeric = numeric_of(&header).map_err(in_file(path))?;
    Ok((header, body, numeric))
}
