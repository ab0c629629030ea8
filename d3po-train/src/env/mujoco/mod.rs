//! Native MuJoCo environments (cargo feature `mujoco`): MO-Gymnasium 1.3.2's
//! v5 MuJoCo envs on Gymnasium 1.4.0, simulated by MuJoCo 3.17.0 through the
//! `mujoco-rs` crate, with no Python in the loop.
//!
//! * [`sim`]: the model and data of one env and the operations Gymnasium's
//!   `MujocoEnv` performs on them (load, reset, set state, step), shared by
//!   every env here.
//! * [`locomotion`]: what the envs do alike around their own observation and
//!   reward (spec, episode state, action checks, common options).
//! * [`numpy_sum`]: `np.sum` in NumPy's order of additions, for the costs.
//! * [`hopper`]: `mo-hopper-v5`, `mo-hopper-2obj-v5`.
//! * [`ant`]: `mo-ant-v5`, `mo-ant-2obj-v5` (contact forces observed).
//! * [`humanoid`]: `mo-humanoid-v5` (inertia, velocities, actuator and
//!   contact forces observed).
//! * [`swimmer`]: `mo-swimmer-v5` (never terminates).
//!
//! The model XMLs in `assets/` are Gymnasium's own (MIT, `assets/LICENSE-gymnasium`),
//! compiled into the binary. The MuJoCo library is the one of the PyPI wheel
//! `mujoco==3.17.0`, installed by `scripts/setup-mujoco.sh` (see README,
//! *MuJoCo*). Fidelity against the Python envs on that same library:
//! `d3po-train/tests/mujoco_envs.rs`.

pub mod ant;
pub mod hopper;
pub mod humanoid;
mod locomotion;
mod numpy_sum;
mod sim;
pub mod swimmer;

pub use ant::{Ant, AntConfig};
pub use hopper::{Hopper, HopperConfig};
pub use humanoid::{Humanoid, HumanoidConfig};
pub use swimmer::{Swimmer, SwimmerConfig};
