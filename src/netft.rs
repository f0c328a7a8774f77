//! The Ethernet force/torque sensor: RDT over UDP (ATI Net F/T and Axia, OnRobot HEX).
//! `codec` is the wire format, `client` the receive task, `device` the control thread's
//! side (a `ForceDevice`), `emulator` a sensor for tests and `saac emulate`.

pub mod client;
pub mod codec;
pub mod device;
pub mod emulator;
pub mod sim_cell;
