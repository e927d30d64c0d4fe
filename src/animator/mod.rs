//! The Animator (sections 3.4 and 4.2).
//!
//! | module | owns |
//! | --- | --- |
//! | [`scheduler`] | motor commands as per-loop slices (pure) |
//! | [`protocol`] | bytes to lines to records, the ASCII protocol (pure) |
//! | [`engine`] | the state between loops: scheduler, clients, replies, statistics |
//! | [`server`] | TCP: a thread per client, bounded reply queues |
//! | [`run`] | the main loop on a clock: window, fullscreen or headless |
//! | [`record`] | scripts played on a virtual clock into an APNG |

pub mod engine;
pub mod protocol;
pub mod record;
pub mod run;
pub mod scheduler;
pub mod server;
