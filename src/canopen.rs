//! CANopen (CiA 301) building blocks for joint drives that speak CiA 402: the object
//! dictionary a node serves and the SDO protocol that reads and writes it. Pure: frames'
//! data bytes in, data bytes out; the CAN ids are the caller's (0x600 + node requests,
//! 0x580 + node responses).

pub mod od;
pub mod sdo;
pub mod sdo_server;
