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
//! use lcs_nostd::robot::{Direction, Inputs, NodeSet, Percept, Plan, Wiring};
//! use lcs_nostd::I16F16;
//!
//! let device: Device<I16F16> = Device::new(robot_params(), 0, "doc").unwrap();
//! let link = Link::new(InProcess::new(device));
//! let mut robot = Remote::<I16F16, _>::open(link, robot_params(), 7, Inputs::Needed, Wiring::Raw).unwrap();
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
use crate::train::robot::{
    robot_params, RobotHierarchy, RobotXcsHierarchy, TrainError, Trainee, XCS_SLOTS,
};
use lcs_nostd::protocol::{Device, DeviceInfo, Request, Response};
use lcs_nostd::robot::{
    Controller, Hierarchy, Inputs, Node, NodeMap, Percept, Plan, Trace, Wiring, XcsSetup,
    CAPACITIES, RULES_PER_SYSTEM,
};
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
    /// The device holds fewer XCS nodes, or other slots, than asked.
    #[error(
        "the device holds {device_nodes} XCS nodes of {device_slots} slots; the run needs {nodes} of {XCS_SLOTS} \
         (the link firmware built with the feature xcs, target/thumb/elf/firmware-stub-<numeric>-xcs.elf; \
         or --learner strength, every node on its classifier system)"
    )]
    XcsCapacity {
        /// XCS nodes the device holds.
        device_nodes: u8,
        /// Slots of each.
        device_slots: u16,
        /// XCS nodes asked for.
        nodes: usize,
    },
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

/// Opens `spec`. An `inproc` device holds strengths `S`, and XCS nodes
/// when `xcs`; a `qemu` link boots `firmware` or, without it, the `S` build
/// of the link firmware (with XCS nodes when `xcs`; built if it is
/// missing), and shows its defmt log on stderr.
pub fn connect<S: Strength>(
    spec: &LinkSpec,
    firmware: Option<&Path>,
    xcs: bool,
) -> Result<Box<dyn Transport>, RemoteError> {
    if firmware.is_some() && *spec != LinkSpec::Qemu {
        return Err(RemoteError::FirmwareWithoutQemu(spec.clone()));
    }
    let connect_error = |source| RemoteError::Connect {
        address: spec.to_string(),
        source,
    };
    let transport: Box<dyn Transport> = match spec {
        LinkSpec::InProcess if xcs => {
            Box::new(InProcess::<S, _, _, _, _>::with_xcs(robot_params(), 0)?)
        }
        LinkSpec::InProcess => {
            let device = Device::<S>::new(robot_params(), 0, "host-sim inproc")?;
            Box::new(InProcess::new(device))
        }
        LinkSpec::Qemu => {
            let elf = match firmware {
                Some(path) => path.to_owned(),
                None => find_or_build_firmware(S::NAME, xcs)?,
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

/// A local hierarchy that a device's rules download into: the frozen copy
/// of a [`Remote`].
pub trait Downloaded<S: Strength>: Controller<S> + Clone {
    /// The hierarchy a device running `params`, `inputs`, `wiring` and
    /// `xcs`, seeded `seed`, learnt behind `link`, with its rules.
    fn download<T: Transport>(
        link: &mut Link<T>,
        params: Params,
        seed: u64,
        layout: (Inputs, Wiring, &XcsSetup),
    ) -> Result<Self, TrainError>;
}

/// Restores the device's five rule bases behind `link` into `robot`.
fn restore_rule_bases<S: Strength, T: Transport, const X: usize, const K: usize>(
    robot: &mut Hierarchy<S, RULES_PER_SYSTEM, X, K>,
    link: &mut Link<T>,
) -> Result<(), TrainError> {
    for node in Node::ALL {
        robot.restore_node(node, &link.download(node)?)?;
    }
    Ok(())
}

impl<S: Strength> Downloaded<S> for RobotHierarchy<S> {
    fn download<T: Transport>(
        link: &mut Link<T>,
        params: Params,
        seed: u64,
        (inputs, wiring, _): (Inputs, Wiring, &XcsSetup),
    ) -> Result<Self, TrainError> {
        let mut robot = RobotHierarchy::new(params, seed, inputs, wiring)?;
        restore_rule_bases(&mut robot, link)?;
        Ok(robot)
    }
}

/// The five rule bases, then each XCS node's population.
impl<S: Strength> Downloaded<S> for RobotXcsHierarchy<S> {
    fn download<T: Transport>(
        link: &mut Link<T>,
        params: Params,
        seed: u64,
        (inputs, wiring, xcs): (Inputs, Wiring, &XcsSetup),
    ) -> Result<Self, TrainError> {
        let mut robot = RobotXcsHierarchy::new(params, seed, inputs, wiring, &xcs.into())?;
        restore_rule_bases(&mut robot, link)?;
        for node in xcs.nodes.iter() {
            robot.restore_xcs(node, &link.download_xcs::<S>(node)?)?;
        }
        Ok(robot)
    }
}

/// The hierarchy on the device behind `link`, with strengths `S`, its
/// frozen copies of type `R` (with XCS nodes: [`RobotXcsHierarchy`]).
pub struct Remote<S: Strength, T: Transport, R = RobotHierarchy<S>> {
    link: Link<T>,
    params: Params,
    seed: u64,
    inputs: Inputs,
    wiring: Wiring,
    xcs: XcsSetup,
    plan: Plan,
    info: DeviceInfo,
    robot: PhantomData<(S, R)>,
}

impl<S: Strength, T: Transport> Remote<S, T> {
    /// Opens a session, checks the device's numeric type and capacities, and
    /// starts a fresh controller with `params`, level 1 reading `inputs` and
    /// the lists wired by `wiring`, seeded with `seed`.
    pub fn open(
        link: Link<T>,
        params: Params,
        seed: u64,
        inputs: Inputs,
        wiring: Wiring,
    ) -> Result<Self, RemoteError> {
        Self::open_with(link, params, seed, (inputs, wiring, XcsSetup::NONE))
    }
}

impl<S: Strength, T: Transport, R> Remote<S, T, R> {
    /// [`Remote::open`] with the nodes `xcs` names on Wilson's XCS; the
    /// device must hold them in [`XCS_SLOTS`] slots each, as the host does.
    pub fn open_with(
        mut link: Link<T>,
        params: Params,
        seed: u64,
        (inputs, wiring, xcs): (Inputs, Wiring, XcsSetup),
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
        let nodes = xcs.nodes.iter().count();
        if nodes > 0
            && (usize::from(info.xcs_nodes) < nodes || usize::from(info.xcs_slots) != XCS_SLOTS)
        {
            return Err(RemoteError::XcsCapacity {
                device_nodes: info.xcs_nodes,
                device_slots: info.xcs_slots,
                nodes,
            });
        }
        Self::expect_done(link.request(Request::Configure {
            seed,
            params,
            inputs,
            wiring,
            xcs,
        })?)?;
        Ok(Self {
            link,
            params,
            seed,
            inputs,
            wiring,
            xcs,
            plan: Plan::FROZEN,
            info,
            robot: PhantomData,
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

impl<S: Strength, T: Transport, R: Downloaded<S>> Trainee<S> for Remote<S, T, R> {
    type Frozen = R;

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

    fn frozen(&mut self) -> Result<R, TrainError> {
        let layout = (self.inputs, self.wiring, &self.xcs);
        R::download(&mut self.link, self.params, self.seed, layout)
    }
}

/// A link failure ends the training like any other trainee failure.
impl From<LinkError> for TrainError {
    fn from(error: LinkError) -> Self {
        TrainError::Trainee(Box::new(error))
    }
}
