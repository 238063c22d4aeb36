//! The controller's settings and policies (dhp-core `controller`).

pub mod policy;
pub mod settings;
