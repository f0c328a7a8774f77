//! One datagram with the time the kernel took it in (SO_TIMESTAMPNS), so that a receive
//! task which wakes once for several records still knows how old each one is.

use std::io;
use std::net::{Ipv4Addr, Ipv6Addr, SocketAddr, SocketAddrV4, SocketAddrV6};
use std::os::fd::RawFd;

/// Ask the kernel to stamp each datagram on `fd` on arrival.
pub fn enable(fd: RawFd) -> io::Result<()> {
    let on: libc::c_int = 1;
    // SAFETY: a valid option value of the option's size, for a socket the caller owns.
    let rc = unsafe {
        libc::setsockopt(
            fd,
            libc::SOL_SOCKET,
            libc::SO_TIMESTAMPNS,
            (&on as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        )
    };
    if rc == 0 {
        Ok(())
    } else {
        Err(io::Error::last_os_error())
    }
}

/// A datagram read into the caller's buffer.
#[derive(Debug, Clone, Copy)]
pub struct Datagram {
    /// Its length on the wire (more than the buffer when it was cut).
    pub len: usize,
    pub from: Option<SocketAddr>,
    /// Arrival, CLOCK_REALTIME ns (the clock SO_TIMESTAMPNS uses), if stamped.
    pub arrival_realtime_ns: Option<u64>,
}

/// Read one datagram without waiting (`WouldBlock` when there is none).
pub fn recv(fd: RawFd, buf: &mut [u8]) -> io::Result<Datagram> {
    // SAFETY: all-zero is a valid value of these plain C structs.
    let mut addr: libc::sockaddr_storage = unsafe { std::mem::zeroed() };
    let mut iov = libc::iovec {
        iov_base: buf.as_mut_ptr().cast(),
        iov_len: buf.len(),
    };
    // Room for one timespec control message, aligned for cmsghdr.
    let mut control = [0u64; 8];
    // SAFETY: as above.
    let mut msg: libc::msghdr = unsafe { std::mem::zeroed() };
    msg.msg_name = (&mut addr as *mut libc::sockaddr_storage).cast();
    msg.msg_namelen = std::mem::size_of::<libc::sockaddr_storage>() as libc::socklen_t;
    msg.msg_iov = &mut iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control.as_mut_ptr().cast();
    msg.msg_controllen = std::mem::size_of_val(&control) as _;
    // SAFETY: every pointer in `msg` points into a live buffer of the stated length.
    let n = unsafe { libc::recvmsg(fd, &mut msg, libc::MSG_DONTWAIT | libc::MSG_TRUNC) };
    if n < 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(Datagram {
        len: n as usize,
        from: socket_addr(&addr),
        arrival_realtime_ns: timestamp(&msg),
    })
}

fn timestamp(msg: &libc::msghdr) -> Option<u64> {
    // SAFETY: the CMSG_* walk stays inside the control buffer the kernel filled, as
    // `msg_controllen` says; the timespec is read unaligned.
    unsafe {
        let mut c = libc::CMSG_FIRSTHDR(msg);
        while !c.is_null() {
            if (*c).cmsg_level == libc::SOL_SOCKET && (*c).cmsg_type == libc::SCM_TIMESTAMPNS {
                let ts: libc::timespec = std::ptr::read_unaligned(libc::CMSG_DATA(c).cast());
                return u64::try_from(ts.tv_sec)
                    .ok()
                    .zip(u64::try_from(ts.tv_nsec).ok())
                    .map(|(s, ns)| s * 1_000_000_000 + ns);
            }
            c = libc::CMSG_NXTHDR(msg, c);
        }
    }
    None
}

fn socket_addr(a: &libc::sockaddr_storage) -> Option<SocketAddr> {
    match libc::c_int::from(a.ss_family) {
        libc::AF_INET => {
            // SAFETY: the family says the storage holds a sockaddr_in.
            let v4: libc::sockaddr_in =
                unsafe { std::ptr::read_unaligned((a as *const libc::sockaddr_storage).cast()) };
            Some(SocketAddr::V4(SocketAddrV4::new(
                Ipv4Addr::from(u32::from_be(v4.sin_addr.s_addr)),
                u16::from_be(v4.sin_port),
            )))
        }
        libc::AF_INET6 => {
            // SAFETY: the family says the storage holds a sockaddr_in6.
            let v6: libc::sockaddr_in6 =
                unsafe { std::ptr::read_unaligned((a as *const libc::sockaddr_storage).cast()) };
            Some(SocketAddr::V6(SocketAddrV6::new(
                Ipv6Addr::from(v6.sin6_addr.s6_addr),
                u16::from_be(v6.sin6_port),
                v6.sin6_flowinfo,
                v6.sin6_scope_id,
            )))
        }
        _ => None,
    }
}

/// CLOCK_REALTIME − CLOCK_MONOTONIC now, ns: turns a kernel stamp into monotonic time.
pub fn realtime_minus_monotonic_ns() -> i128 {
    let read = |clock| {
        // SAFETY: a valid clock id and a timespec to write.
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        unsafe { libc::clock_gettime(clock, &mut ts) };
        i128::from(ts.tv_sec) * 1_000_000_000 + i128::from(ts.tv_nsec)
    };
    let m0 = read(libc::CLOCK_MONOTONIC);
    let r = read(libc::CLOCK_REALTIME);
    let m1 = read(libc::CLOCK_MONOTONIC);
    r - (m0 + m1) / 2
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::fd::AsRawFd;

    #[test]
    fn a_datagram_comes_with_its_sender_and_an_arrival_stamp_before_now() {
        let rx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
        enable(rx.as_raw_fd()).unwrap();
        let tx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
        tx.send_to(&[1, 2, 3], rx.local_addr().unwrap()).unwrap();
        let mut buf = [0u8; 2];
        let mut d = None;
        for _ in 0..100 {
            match recv(rx.as_raw_fd(), &mut buf) {
                Ok(got) => {
                    d = Some(got);
                    break;
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                    std::thread::sleep(std::time::Duration::from_millis(5))
                }
                Err(e) => panic!("{e}"),
            }
        }
        let d = d.expect("the datagram came");
        // Three bytes on the wire, two in the buffer: the length says it was cut.
        assert_eq!(d.len, 3);
        assert_eq!(buf, [1, 2]);
        assert_eq!(d.from, Some(tx.local_addr().unwrap()));
        let now_ns = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos() as u64;
        let stamp = d.arrival_realtime_ns.expect("stamped");
        assert!(
            stamp <= now_ns && now_ns - stamp < 1_000_000_000,
            "{stamp} vs {now_ns}"
        );
        assert!(matches!(
            recv(rx.as_raw_fd(), &mut buf),
            Err(e) if e.kind() == io::ErrorKind::WouldBlock
        ));
    }
}
