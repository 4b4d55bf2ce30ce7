//! HUGIN 6-DOF simulator library.
pub mod actuators;
pub mod environment;
pub mod faults;
pub mod link;
pub mod live;
pub mod mission_stream;
pub mod montecarlo;
pub mod planned_path;
pub mod plant;
pub mod report;
pub mod runner;
pub mod scenario;
pub mod scenario_check;
pub mod seabed;
pub mod sensors;
pub mod survey;
pub mod vehicle;
