//! HUGIN 6-DOF simulator library.
pub mod report;
pub mod actuators;
pub mod environment;
pub mod plant;
pub mod sensors;
pub mod vehicle;
pub mod link;
pub mod runner;
pub mod scenario;
pub mod session;
