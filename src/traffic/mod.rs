//! The road users other than the robot (docs/method.md §4.6): how a reactive mover
//! chooses its motion from what is around it. Drivers follow the Intelligent Driver Model
//! ([`idm`]) along their paths ([`lane`]); pedestrians the social force model
//! ([`social_force`]). The models are pure functions of the state they are given; the
//! simulation ([`crate::sim`]) steps them.

pub mod idm;
pub mod lane;
pub mod leader;
pub mod social_force;
pub mod stop_check;

pub use idm::{IdmParams, Leader};
pub use lane::MoverPath;
pub use leader::{leader, RoadUser, Role};
pub use social_force::{Other, SocialForceParams};
