//! The SDK's connect sequence, within one deadline: TCP connect, the interface version,
//! the login, the robot's and its axes' names, then the first joint positions and wrench
//! (the layer above checks the start pose with them). Each step's failure is a
//! `ConnectError` naming what was being waited for.

use std::future::Future;

use serde::Serialize;
use serde_json::Value;
use tokio::net::TcpStream;
use tokio::time::{timeout_at, Instant};

use super::error::ConnectError;
use super::wire::{Wire, WireError};
use crate::arcs::codec::{
    self, encode_frame, encode_login, encode_request, f64_6, integer, method, parse_login_reply, parse_reply,
    string_array, FrameError, LoginReply,
};
use crate::arm::kinematics::Joints;
use crate::profile::arcs::ArcsParams;

/// What the cabinet said about itself.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CabinetInfo {
    /// `SystemInfo.getInterfaceVersionCode` (the SDK 0.24 accepted 24).
    pub interface_version: i64,
    /// The robot driven (the first of `getRobotNames`): the prefix of its methods.
    pub robot: String,
    pub axes: Vec<String>,
}

/// The first state read at connect, before any command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    pub q_rad: Joints,
    /// `getTcpForce`: the wrench in the sensor (flange) frame as the sensor measures it.
    pub wrench: [f64; 6],
}

pub(crate) struct Handshake {
    pub wire: Wire,
    pub next_id: u64,
    pub cabinet: CabinetInfo,
    pub initial: InitialState,
}

struct Steps {
    addr: String,
    timeout_s: f64,
    deadline: Instant,
    next_id: u64,
}

impl Steps {
    async fn within<T, F: Future<Output = T>>(&self, stage: &'static str, f: F) -> Result<T, ConnectError> {
        timeout_at(self.deadline, f)
            .await
            .map_err(|_| ConnectError::Timeout {
                addr: self.addr.clone(),
                timeout_s: self.timeout_s,
                stage,
            })
    }

    fn wire_error(&self, stage: &'static str, e: WireError) -> ConnectError {
        let addr = self.addr.clone();
        match e {
            WireError::Closed => ConnectError::Closed { addr, stage },
            WireError::Io(e) => ConnectError::Io {
                addr,
                message: e.to_string(),
            },
            WireError::Frame(FrameError::TooLarge {
                declared_bytes,
                max_bytes,
            }) => ConnectError::TooLarge {
                addr,
                declared_bytes,
                max_bytes,
            },
            WireError::Frame(e @ FrameError::BadMagic { .. }) => ConnectError::WrongProtocol {
                addr,
                detail: e.to_string(),
            },
        }
    }

    async fn send(&self, wire: &mut Wire, stage: &'static str, body: &[u8]) -> Result<(), ConnectError> {
        let mut out = Vec::with_capacity(body.len() + codec::HEADER_LEN);
        encode_frame(body, &mut out);
        self.within(stage, wire.write_all(&out))
            .await?
            .map_err(|e| self.wire_error(stage, e))
    }

    async fn recv(&self, wire: &mut Wire, stage: &'static str) -> Result<Vec<u8>, ConnectError> {
        self.within(stage, wire.recv())
            .await?
            .map_err(|e| self.wire_error(stage, e))
    }

    /// One request and its reply, which must carry the request's id.
    async fn call<P: Serialize>(
        &mut self,
        wire: &mut Wire,
        stage: &'static str,
        method: &str,
        params: Option<&P>,
    ) -> Result<Value, ConnectError> {
        let id = self.next_id.to_string();
        self.next_id += 1;
        self.send(wire, stage, &encode_request(&id, method, params))
            .await?;
        let body = self.recv(wire, stage).await?;
        let reply = parse_reply(&body).map_err(|e| ConnectError::WrongProtocol {
            addr: self.addr.clone(),
            detail: format!("the reply to {method}: {e}"),
        })?;
        if reply.id.as_deref() != Some(id.as_str()) {
            return Err(ConnectError::WrongId {
                addr: self.addr.clone(),
                expected: id,
                got: reply.id.map_or("null".to_owned(), |s| format!("\"{s}\"")),
            });
        }
        reply.outcome.map_err(|error| ConnectError::Cabinet {
            addr: self.addr.clone(),
            method: method.to_owned(),
            error,
        })
    }

    fn bad_result(&self, method: &str, e: codec::TypeError) -> ConnectError {
        ConnectError::WrongProtocol {
            addr: self.addr.clone(),
            detail: format!("{method} answered: {e}"),
        }
    }
}

/// Run the sequence; the whole of it within `p.connect_timeout_s`.
pub(crate) async fn run(p: ArcsParams) -> Result<Handshake, ConnectError> {
    let timeout_s = if p.connect_timeout_s.is_finite() && p.connect_timeout_s > 0.0 {
        p.connect_timeout_s.min(3600.0)
    } else {
        2.0
    };
    let mut s = Steps {
        addr: p.address.clone(),
        timeout_s,
        deadline: Instant::now() + std::time::Duration::from_secs_f64(timeout_s),
        next_id: 1,
    };
    let none: Option<&Value> = None;

    let stream = s
        .within("connecting", TcpStream::connect(p.address.as_str()))
        .await?
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::ConnectionRefused => ConnectError::Refused { addr: s.addr.clone() },
            _ => ConnectError::Io {
                addr: s.addr.clone(),
                message: e.to_string(),
            },
        })?;
    // Small messages each period: no Nagle delay.
    let _ = stream.set_nodelay(true);
    let mut wire = Wire::new(stream, p.max_message_bytes);

    let v = s
        .call(
            &mut wire,
            "waiting for the interface version",
            method::INTERFACE_VERSION,
            none,
        )
        .await?;
    let interface_version = integer(&v).map_err(|e| s.bad_result(method::INTERFACE_VERSION, e))?;

    const LOGIN: &str = "waiting for the login reply";
    s.send(&mut wire, LOGIN, &encode_login(&p.user, &p.password))
        .await?;
    if let LoginReply::Refused(reason) = parse_login_reply(&s.recv(&mut wire, LOGIN).await?) {
        return Err(ConnectError::LoginRefused {
            addr: s.addr.clone(),
            user: p.user.clone(),
            reason,
        });
    }

    let v = s
        .call(
            &mut wire,
            "waiting for the robot's names",
            method::ROBOT_NAMES,
            none,
        )
        .await?;
    let robots = string_array(&v).map_err(|e| s.bad_result(method::ROBOT_NAMES, e))?;
    let robot = robots
        .into_iter()
        .next()
        .ok_or_else(|| ConnectError::NoRobot { addr: s.addr.clone() })?;
    let v = s
        .call(&mut wire, "waiting for the axis names", method::AXIS_NAMES, none)
        .await?;
    let axes = string_array(&v).map_err(|e| s.bad_result(method::AXIS_NAMES, e))?;

    let m = format!("{robot}.{}", method::JOINT_POSITIONS);
    let v = s
        .call(&mut wire, "waiting for the first joint positions", &m, none)
        .await?;
    let q_rad = f64_6(&v).map_err(|e| s.bad_result(&m, e))?;
    let m = format!("{robot}.{}", method::TCP_FORCE);
    let v = s
        .call(&mut wire, "waiting for the first wrench", &m, none)
        .await?;
    let wrench = f64_6(&v).map_err(|e| s.bad_result(&m, e))?;

    Ok(Handshake {
        wire,
        next_id: s.next_id,
        cabinet: CabinetInfo {
            interface_version,
            robot,
            axes,
        },
        initial: InitialState { q_rad, wrench },
    })
}
