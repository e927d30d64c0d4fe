//! The Animator (sections 3.4 and 4.2): the motor scheduler and the
//! protocol are pure; the server and the main loop put them on a socket and
//! a clock.

pub mod protocol;
pub mod scheduler;
