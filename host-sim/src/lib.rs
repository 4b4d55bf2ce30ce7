//! HUGIN 6-DOF simulator library.
pub mod actuators;
pub mod environment;
pub mod link;
pub mod plant;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod sensors;
pub mod session;
pub mod vehicle;
