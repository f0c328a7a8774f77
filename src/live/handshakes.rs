//! The handshakes under way, counted by the peer's address. One address holds at most
//! `PER_ADDRESS` of them and all together `OVERALL`; a connection over either cap closes
//! the oldest pending handshake of its address (or of all) and takes its place. The newest
//! wins because on loopback, the default, every local client is the same address: a
//! flood of half-open connections from one local program must not shut a viewer out
//! until its handshakes time out, and a viewer's handshake takes well under a ms.

use std::net::IpAddr;
use std::sync::{Arc, Mutex, MutexGuard};

use tokio::sync::oneshot;

/// Pending handshakes one address (an IPv6 /64) may hold.
pub const PER_ADDRESS: usize = 4;
/// Pending handshakes of all addresses together.
pub const OVERALL: usize = 64;

#[derive(Clone, Default)]
pub struct Pending {
    inner: Arc<Mutex<Inner>>,
}

#[derive(Default)]
struct Inner {
    next_id: u64,
    /// In arrival order: the first of an address is its oldest.
    entries: Vec<Entry>,
}

struct Entry {
    id: u64,
    key: IpAddr,
    /// Dropped to close that connection.
    _evict: oneshot::Sender<()>,
}

/// A pending handshake's place; dropping it (the handshake ended) frees it.
pub struct Place {
    id: u64,
    inner: Arc<Mutex<Inner>>,
}

/// Resolves when the connection's place was given to a newer one: close it.
pub type Evicted = oneshot::Receiver<()>;

/// The unit counted: an IPv4 address, or an IPv6 /64 (what one host is usually given).
fn key(ip: IpAddr) -> IpAddr {
    match ip.to_canonical() {
        IpAddr::V6(v6) => IpAddr::V6((u128::from(v6) & !((1u128 << 64) - 1)).into()),
        v4 => v4,
    }
}

impl Pending {
    fn lock(&self) -> MutexGuard<'_, Inner> {
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// A place for a handshake from `ip`, closing the oldest one over a cap.
    pub fn admit(&self, ip: IpAddr) -> (Place, Evicted) {
        let key = key(ip);
        let mut g = self.lock();
        let same = g.entries.iter().filter(|e| e.key == key).count();
        let oldest = if same >= PER_ADDRESS {
            g.entries.iter().position(|e| e.key == key)
        } else if g.entries.len() >= OVERALL {
            Some(0)
        } else {
            None
        };
        if let Some(i) = oldest {
            g.entries.remove(i);
        }
        let id = g.next_id;
        g.next_id += 1;
        let (tx, rx) = oneshot::channel();
        g.entries.push(Entry { id, key, _evict: tx });
        let place = Place {
            id,
            inner: self.inner.clone(),
        };
        (place, rx)
    }

    pub fn len(&self) -> usize {
        self.lock().entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl Drop for Place {
    fn drop(&mut self) {
        let mut g = self.inner.lock().unwrap_or_else(|p| p.into_inner());
        g.entries.retain(|e| e.id != self.id);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tokio::sync::oneshot::error::TryRecvError;

    fn ip(s: &str) -> IpAddr {
        s.parse().unwrap()
    }

    fn evicted(rx: &mut Evicted) -> bool {
        matches!(rx.try_recv(), Err(TryRecvError::Closed))
    }

    #[test]
    fn the_fifth_from_one_address_closes_its_oldest_only() {
        let p = Pending::default();
        let mut a: Vec<_> = (0..4).map(|_| p.admit(ip("10.0.0.1"))).collect();
        let mut other = p.admit(ip("10.0.0.2"));
        assert!(a.iter_mut().all(|(_, rx)| !evicted(rx)));
        let mut fifth = p.admit(ip("10.0.0.1"));
        assert!(evicted(&mut a[0].1));
        assert!(a[1..].iter_mut().all(|(_, rx)| !evicted(rx)));
        assert!(!evicted(&mut other.1) && !evicted(&mut fifth.1));
        assert_eq!(p.len(), 5);
    }

    #[test]
    fn a_place_is_freed_when_its_handshake_ends() {
        let p = Pending::default();
        let mut a: Vec<_> = (0..4).map(|_| p.admit(ip("10.0.0.1"))).collect();
        drop(a.remove(1));
        assert_eq!(p.len(), 3);
        // Under the cap again: nobody is closed.
        let _b = p.admit(ip("10.0.0.1"));
        assert!(a.iter_mut().all(|(_, rx)| !evicted(rx)));
        // An evicted place's own drop removes nothing else.
        let _c = p.admit(ip("10.0.0.1"));
        assert!(evicted(&mut a[0].1));
        drop(a.remove(0));
        assert_eq!(p.len(), 4);
    }

    #[test]
    fn over_the_overall_cap_the_oldest_of_all_goes() {
        let p = Pending::default();
        let mut all: Vec<_> = (0..OVERALL)
            .map(|i| p.admit(IpAddr::V4(std::net::Ipv4Addr::from(0x0a00_0000 + i as u32))))
            .collect();
        let _new = p.admit(ip("192.168.1.1"));
        assert!(evicted(&mut all[0].1));
        assert!(all[1..].iter_mut().all(|(_, rx)| !evicted(rx)));
        assert_eq!(p.len(), OVERALL);
    }

    #[test]
    fn an_ipv6_slash_64_is_one_address_and_v4_mapped_is_v4() {
        let p = Pending::default();
        let mut a: Vec<_> = (1..=4)
            .map(|i| p.admit(ip(&format!("2001:db8:0:1::{i}"))))
            .collect();
        let _other_net = p.admit(ip("2001:db8:0:2::1"));
        assert!(!evicted(&mut a[0].1));
        let _same_net = p.admit(ip("2001:db8:0:1:ffff::9"));
        assert!(evicted(&mut a[0].1));
        assert_eq!(key(ip("::ffff:127.0.0.1")), ip("127.0.0.1"));
    }
}
