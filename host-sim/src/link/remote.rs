//! The robot hierarchy on a device, trained over a [`Link`].
//!
//! [`Remote`] is a [`Trainee`]: each cycle is a `Step`, each verdict a
//! `Settle`, and a plan is sent only when it changes. Its frozen copy for
//! evaluations is the device's rule bases, downloaded into a local hierarchy
//! seeded with the training seed, so an evaluation depends only on the
//! learned rules: every link (in process, QEMU, a board) that learns the
//! same rules reports the same figures.
//!
//! ```
//! use host_sim::link::{InProcess, Link};
//! use host_sim::link::remote::Remote;
//! use host_sim::train::robot::{robot_params, Trainee};
//! use lcs_nostd::protocol::Device;
//! use lcs_nostd::robot::{Direction, Inputs, NodeSet, Percept, Plan};
//! use lcs_nostd::I16F16;
//!
//! let device: Device<I16F16> = Device::new(robot_params(), 0, "doc").unwrap();
//! let link = Link::new(InProcess::new(device));
//! let mut robot = Remote::<I16F16, _>::open(link, robot_params(), 7, Inputs::Needed).unwrap();
//! let percept = Percept {
//!     object: Direction::E,
//!     lair: Direction::W,
//!     obstacles: 0,
//!     emergency: false,
//!     lost: false,
//! };
//! let trace = robot.decide(&percept, &Plan::FROZEN).unwrap();
//! assert_eq!(trace.learned, NodeSet::EMPTY);
//! ```

use crate::link::qemu::{find_or_build_firmware, Qemu, QemuError};
use crate::link::{InProcess, Link, LinkError, LinkSpec, Serial, Tcp, Transport};
use crate::train::robot::{robot_params, RobotHierarchy, TrainError, Trainee};
use lcs_nostd::protocol::{Device, DeviceInfo, Request, Response};
use lcs_nostd::robot::{Inputs, Node, NodeMap, Percept, Plan, Trace, CAPACITIES};
use lcs_nostd::{Params, Stats, Strength};
use std::marker::PhantomData;
use std::path::Path;
use std::time::Duration;

/// Why a device cannot be trained as the robot.
#[derive(Debug, thiserror::Error)]
pub enum RemoteError {
    /// The link failed.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// The device runs another strength type.
    #[error("the device runs {device} strengths, not {host}")]
    Numeric {
        /// The device's type.
        device: String,
        /// The type asked for.
        host: &'static str,
    },
    /// The device could not be reached.
    #[error("cannot reach the device at {address}: {source}")]
    Connect {
        /// The link as given.
        address: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A firmware ELF to boot, which only a `qemu` link does.
    #[error("a firmware ELF is booted only on the qemu link, not on {0}")]
    FirmwareWithoutQemu(LinkSpec),
    /// The in-process device refused its parameters.
    #[error("classifier system: {0}")]
    Engine(#[from] lcs_nostd::Error),
    /// QEMU could not be started.
    #[error(transparent)]
    Qemu(#[from] QemuError),
    /// The device holds other capacities.
    #[error(
        "the device holds {:?} classifiers per node, the robot needs {:?}",
        .device.values(),
        CAPACITIES.values()
    )]
    Capacity {
        /// The device's capacities.
        device: NodeMap<u16>,
    },
}

/// How long a `tcp:` or `serial:` device may take to accept the connection.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(2);

/// Opens `spec`. An `inproc` device holds strengths `S`; a `qemu` link
/// boots `firmware` or, without it, the `S` build of the link firmware
/// (built if it is missing), and shows its defmt log on stderr.
pub fn connect<S: Strength>(
    spec: &LinkSpec,
    firmware: Option<&Path>,
) -> Result<Box<dyn Transport>, RemoteError> {
    if firmware.is_some() && *spec != LinkSpec::Qemu {
        return Err(RemoteError::FirmwareWithoutQemu(spec.clone()));
    }
    let connect_error = |source| RemoteError::Connect {
        address: spec.to_string(),
        source,
    };
    let transport: Box<dyn Transport> = match spec {
        LinkSpec::InProcess => {
            let device = Device::<S>::new(robot_params(), 0, "host-sim inproc")?;
            Box::new(InProcess::new(device))
        }
        LinkSpec::Qemu => {
            let elf = match firmware {
                Some(path) => path.to_owned(),
                None => find_or_build_firmware(S::NAME)?,
            };
            Box::new(Qemu::start(&elf, Some(Box::new(std::io::stderr())))?)
        }
        LinkSpec::Tcp(address) => {
            Box::new(Tcp::connect(address, CONNECT_TIMEOUT).map_err(connect_error)?)
        }
        LinkSpec::Serial { path, baud } => {
            Box::new(Serial::open(path, *baud).map_err(connect_error)?)
        }
    };
    Ok(transport)
}

/// The hierarchy on the device behind `link`, with strengths `S`.
pub struct Remote<S: Strength, T: Transport> {
    link: Link<T>,
    params: Params,
    seed: u64,
    inputs: Inputs,
    plan: Plan,
    info: DeviceInfo,
    strength: PhantomData<S>,
}

impl<S: Strength, T: Transport> Remote<S, T> {
    /// Opens a session, checks the device's numeric type and capacities, and
    /// starts a fresh controller with `params` and level 1 reading `inputs`,
    /// seeded with `seed`.
    pub fn open(
        mut link: Link<T>,
        params: Params,
        seed: u64,
        inputs: Inputs,
    ) -> Result<Self, RemoteError> {
        let info = link.hello()?;
        if info.numeric.as_str() != S::NAME {
            return Err(RemoteError::Numeric {
                device: info.numeric.to_string(),
                host: S::NAME,
            });
        }
        if info.capacities.map(usize::from) != CAPACITIES {
            return Err(RemoteError::Capacity {
                device: info.capacities,
            });
        }
        Self::expect_done(link.request(Request::Configure {
            seed,
            params,
            inputs,
        })?)?;
        Ok(Self {
            link,
            params,
            seed,
            inputs,
            plan: Plan::FROZEN,
            info,
            strength: PhantomData,
        })
    }

    /// What the device reported in the handshake.
    pub fn info(&self) -> &DeviceInfo {
        &self.info
    }

    fn expect_done(response: Response) -> Result<(), LinkError> {
        match response {
            Response::Done => Ok(()),
            other => Err(LinkError::Unexpected(Box::new(other))),
        }
    }
}

impl<S: Strength, T: Transport> Trainee<S> for Remote<S, T> {
    type Frozen = RobotHierarchy<S>;

    fn decide(&mut self, percept: &Percept, plan: &Plan) -> Result<Trace, TrainError> {
        if *plan != self.plan {
            Self::expect_done(self.link.request(Request::SetPlan(*plan))?)?;
            self.plan = *plan;
        }
        match self.link.request(Request::Step(*percept))? {
            Response::Trace(trace) => Ok(trace),
            other => Err(LinkError::Unexpected(Box::new(other)).into()),
        }
    }

    fn settle(&mut self, rewards: &NodeMap<S>) -> Result<(), TrainError> {
        let request = Request::Settle {
            rewards: rewards.map(S::to_f32),
        };
        Ok(Self::expect_done(self.link.request(request)?)?)
    }

    fn end_episode(&mut self) -> Result<(), TrainError> {
        Ok(Self::expect_done(self.link.request(Request::EndEpisode)?)?)
    }

    fn stats(&mut self) -> Result<NodeMap<Stats>, TrainError> {
        match self.link.request(Request::Stats)? {
            Response::Stats { nodes, .. } => Ok(nodes),
            other => Err(LinkError::Unexpected(Box::new(other)).into()),
        }
    }

    fn frozen(&mut self) -> Result<RobotHierarchy<S>, TrainError> {
        let mut robot = RobotHierarchy::new(self.params, self.seed, self.inputs)?;
        for node in Node::ALL {
            robot.restore_node(node, &self.link.download(node)?)?;
        }
        Ok(robot)
    }
}

/// A link failure ends the training like any other trainee failure.
impl From<LinkError> for TrainError {
    fn from(error: LinkError) -> Self {
        TrainError::Trainee(Box::new(error))
    }
}
