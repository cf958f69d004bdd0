//! The world's parameters: radii, the object's pace, the episode limit;
//! from TOML or flags, each bounded.

use super::MAX_MAP_SIDE;

/// Why a world configuration was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ConfigError {
    /// Not TOML, an unknown key or a value of the wrong type; the message
    /// gives the line and column.
    #[error("world configuration: {0}")]
    Parse(#[source] toml::de::Error),
    /// `lost_radius` not below `emergency_radius`.
    #[error(
        "lost_radius ({lost_radius}) must be smaller than emergency_radius ({emergency_radius})"
    )]
    LostRadius {
        /// The lost radius given.
        lost_radius: u32,
        /// The emergency radius given.
        emergency_radius: u32,
    },
    /// `object_period` of zero.
    #[error("object_period must be at least 1")]
    ObjectPeriod,
    /// `episode_limit` outside 1 to [`MAX_EPISODE_LIMIT`].
    #[error("episode_limit must be between 1 and {MAX_EPISODE_LIMIT} (got {0})")]
    EpisodeLimit(u32),
    /// A radius beyond [`MAX_RADIUS`].
    #[error("emergency_radius and lost_radius must be at most {MAX_RADIUS} (got {0})")]
    Radius(u32),
    /// `object_period` beyond [`MAX_OBJECT_PERIOD`].
    #[error("object_period must be between 1 and {MAX_OBJECT_PERIOD} (got {0})")]
    ObjectPeriodRange(u32),
}

/// The longest episode a configuration may ask for (an evaluation's picture
/// keeps the paths of 20 episodes).
pub const MAX_EPISODE_LIMIT: u32 = 10_000;

/// The largest emergency or lost radius (larger than any map).
pub const MAX_RADIUS: u32 = MAX_MAP_SIDE as u32;

/// The slowest object a configuration may ask for.
pub const MAX_OBJECT_PERIOD: u32 = 1_000;

/// The world's parameters. Distances are Chebyshev, in cells.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldConfig {
    /// The emergency is heard when the object is this close to the goal (6).
    pub emergency_radius: u32,
    /// The object is lost when it is this close to the goal (2).
    pub lost_radius: u32,
    /// The object steps once every this many cycles (2).
    pub object_period: u32,
    /// An episode ends after this many cycles (150).
    pub episode_limit: u32,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            emergency_radius: 6,
            lost_radius: 2,
            object_period: 2,
            episode_limit: 150,
        }
    }
}

impl WorldConfig {
    /// Reads a configuration from TOML; missing keys take their defaults,
    /// unknown keys are refused. The result is validated.
    ///
    /// ```
    /// use host_sim::env::world::WorldConfig;
    ///
    /// let config = WorldConfig::from_toml("emergency_radius = 5\nobject_period = 3\n").unwrap();
    /// assert_eq!((config.emergency_radius, config.lost_radius, config.object_period), (5, 2, 3));
    /// let error = WorldConfig::from_toml("lost_radius = 1\nspeed = 2\n").unwrap_err();
    /// assert!(error.to_string().contains("line 2, column 1"), "{error}");
    /// ```
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let config: Self = toml::from_str(text).map_err(ConfigError::Parse)?;
        config.validate()?;
        Ok(config)
    }

    /// Checks `lost_radius < emergency_radius <= MAX_RADIUS`,
    /// `1 <= object_period <= MAX_OBJECT_PERIOD` and
    /// `1 <= episode_limit <= MAX_EPISODE_LIMIT`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.lost_radius >= self.emergency_radius {
            return Err(ConfigError::LostRadius {
                lost_radius: self.lost_radius,
                emergency_radius: self.emergency_radius,
            });
        }
        if self.object_period == 0 {
            return Err(ConfigError::ObjectPeriod);
        }
        if self.object_period > MAX_OBJECT_PERIOD {
            return Err(ConfigError::ObjectPeriodRange(self.object_period));
        }
        if !(1..=MAX_EPISODE_LIMIT).contains(&self.episode_limit) {
            return Err(ConfigError::EpisodeLimit(self.episode_limit));
        }
        if self.emergency_radius > MAX_RADIUS {
            return Err(ConfigError::Radius(self.emergency_radius));
        }
        Ok(())
    }
}
