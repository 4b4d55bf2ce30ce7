//! HUGIN 6-DOF simulator library.
