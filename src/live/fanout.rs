//! The connected clients, their subscriptions and their bounded queues. The drain hands
//! each message to every subscriber with `try_send`: a client whose queue is full (it
//! stopped reading) is dropped then and there, never waited for.

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use tokio::sync::{mpsc, Notify};
use tokio_tungstenite::tungstenite::Message;

use super::protocol::{self, Subscription};

/// A client's queue, in bytes of Message Data: about 4 s of periods at 200 Hz (about 2 s
/// with a CAN run's frames); 8 MiB for 8 clients at most.
pub const CLIENT_QUEUE_BYTES: usize = 1 << 20;
/// And in messages, the channel's own bound (a CAN frame's message is under 100 bytes).
pub const CLIENT_QUEUE_MESSAGES: usize = 16384;

/// What the drain keeps of one client.
struct Entry {
    id: u64,
    addr: SocketAddr,
    tx: mpsc::Sender<Message>,
    /// Told when the client is dropped, so that its task stops even in a blocked send.
    kick: Arc<Notify>,
    /// Bytes in its queue (its task takes them off as it sends).
    queued: Arc<AtomicUsize>,
    /// Channel id → subscription id.
    subs: BTreeMap<u32, u32>,
}

/// A client's end: its queue to drain into its socket, and the kick.
pub struct ClientEnd {
    pub id: u64,
    pub rx: mpsc::Receiver<Message>,
    pub kick: Arc<Notify>,
    queued: Arc<AtomicUsize>,
}

impl ClientEnd {
    /// The next message of the queue, its bytes off the count.
    pub async fn next(&mut self) -> Option<Message> {
        let m = self.rx.recv().await?;
        self.took(&m);
        Some(m)
    }

    /// The next message if one waits (no runtime needed: tests and benches).
    pub fn try_next(&mut self) -> Option<Message> {
        let m = self.rx.try_recv().ok()?;
        self.took(&m);
        Some(m)
    }

    fn took(&self, m: &Message) {
        self.queued.fetch_sub(m.len(), Ordering::Relaxed);
    }
}

/// Why `subscribe` refused a subscription, for a status.
#[derive(Debug, PartialEq, Eq)]
pub enum SubscribeError {
    UnknownChannel(u32),
    IdInUse(u32),
    ChannelTaken(u32),
}

impl std::fmt::Display for SubscribeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SubscribeError::UnknownChannel(c) => write!(f, "no channel {c}"),
            SubscribeError::IdInUse(id) => write!(f, "subscription id {id} is in use"),
            SubscribeError::ChannelTaken(c) => {
                write!(
                    f,
                    "channel {c} is subscribed already (one subscription a channel)"
                )
            }
        }
    }
}

#[derive(Default)]
struct Inner {
    clients: Vec<Entry>,
    next_id: u64,
    /// Client tasks still sending (joined, and not yet past their close).
    serving: usize,
}

/// Shared by the accept loop, the clients' tasks and the drain; each holds the lock for
/// a few map operations, never across an await.
#[derive(Clone)]
pub struct Fanout {
    inner: Arc<Mutex<Inner>>,
    max_clients: usize,
    channels: u32,
    notes: super::Notes,
}

impl Fanout {
    /// `channels`: the ids 1..=channels exist.
    pub fn new(max_clients: usize, channels: u32, notes: super::Notes) -> Self {
        Fanout {
            inner: Arc::default(),
            max_clients,
            channels,
            notes,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // A panic while holding it left plain data: carry on with it.
        self.inner.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// A new client, or `None` when `max_clients` are connected.
    pub fn join(&self, addr: SocketAddr) -> Option<ClientEnd> {
        let mut g = self.lock();
        if g.clients.len() >= self.max_clients {
            return None;
        }
        g.serving += 1;
        let (tx, rx) = mpsc::channel(CLIENT_QUEUE_MESSAGES);
        let kick = Arc::new(Notify::new());
        let queued = Arc::new(AtomicUsize::new(0));
        g.next_id += 1;
        let id = g.next_id;
        g.clients.push(Entry {
            id,
            addr,
            tx,
            kick: kick.clone(),
            queued: queued.clone(),
            subs: BTreeMap::new(),
        });
        Some(ClientEnd { id, rx, kick, queued })
    }

    /// The client went away (or its task ended).
    pub fn leave(&self, id: u64) {
        let mut g = self.lock();
        g.clients.retain(|c| c.id != id);
        g.serving = g.serving.saturating_sub(1);
    }

    pub fn len(&self) -> usize {
        self.lock().clients.len()
    }

    /// Bytes waiting in the clients' queues.
    pub fn queued(&self) -> usize {
        self.lock()
            .clients
            .iter()
            .map(|c| c.queued.load(Ordering::Relaxed))
            .sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn subscribe(&self, id: u64, s: Subscription) -> Result<(), SubscribeError> {
        if s.channel_id == 0 || s.channel_id > self.channels {
            return Err(SubscribeError::UnknownChannel(s.channel_id));
        }
        let mut g = self.lock();
        let Some(c) = g.clients.iter_mut().find(|c| c.id == id) else {
            return Ok(());
        };
        if c.subs.values().any(|&sub| sub == s.id) {
            return Err(SubscribeError::IdInUse(s.id));
        }
        if c.subs.contains_key(&s.channel_id) {
            return Err(SubscribeError::ChannelTaken(s.channel_id));
        }
        c.subs.insert(s.channel_id, s.id);
        Ok(())
    }

    /// Whether the client had that subscription.
    pub fn unsubscribe(&self, id: u64, sub: u32) -> bool {
        let mut g = self.lock();
        let Some(c) = g.clients.iter_mut().find(|c| c.id == id) else {
            return false;
        };
        let before = c.subs.len();
        c.subs.retain(|_, s| *s != sub);
        c.subs.len() != before
    }

    /// Channel ids someone subscribes to, as a bit set (bit `id`).
    pub fn wanted(&self) -> u64 {
        self.lock()
            .clients
            .iter()
            .flat_map(|c| c.subs.keys())
            .fold(0, |m, &ch| m | (1u64 << ch.min(63)))
    }

    /// One message to each subscriber of `channel`; drops each client whose queue is full.
    pub fn send(&self, channel: u32, log_time_ns: u64, payload: &[u8]) {
        let mut g = self.lock();
        let mut dropped = Vec::new();
        for c in &g.clients {
            let Some(&sub) = c.subs.get(&channel) else {
                continue;
            };
            let frame = protocol::message_data(sub, log_time_ns, payload);
            let len = frame.len();
            if c.queued.load(Ordering::Relaxed) + len > CLIENT_QUEUE_BYTES {
                dropped.push((c.id, c.addr, true));
                continue;
            }
            match c.tx.try_send(Message::binary(frame)) {
                Ok(()) => {
                    c.queued.fetch_add(len, Ordering::Relaxed);
                }
                Err(mpsc::error::TrySendError::Full(_)) => dropped.push((c.id, c.addr, true)),
                // Its task ended; `leave` is on its way.
                Err(mpsc::error::TrySendError::Closed(_)) => dropped.push((c.id, c.addr, false)),
            }
        }
        let mut lines = Vec::new();
        for (id, addr, full) in dropped {
            if let Some(i) = g.clients.iter().position(|c| c.id == id) {
                let c = g.clients.swap_remove(i);
                c.kick.notify_one();
                if full {
                    lines.push(format!(
                        "live: dropped client {addr}: its queue is full ({} KiB unsent: it stopped reading)",
                        CLIENT_QUEUE_BYTES / 1024
                    ));
                }
            }
        }
        drop(g);
        for line in lines {
            (self.notes)(line);
        }
    }

    /// The run ended: every client's queue is closed, so that its task sends what is
    /// queued and then closes (a kick would cut a send short and reset the connection).
    pub fn close_all(&self) {
        // Dropping the entries drops the queues' senders.
        self.lock().clients.clear();
    }

    /// Client tasks that have not yet finished (`finish` waits for their close frames).
    pub fn serving(&self) -> usize {
        self.lock().serving
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn take(c: &mut ClientEnd) -> Option<Message> {
        c.try_next()
    }

    fn addr() -> SocketAddr {
        "127.0.0.1:1".parse().unwrap()
    }

    #[test]
    fn a_full_queue_drops_its_client_with_one_note_and_others_go_on() {
        let notes = Arc::new(Mutex::new(Vec::<String>::new()));
        let n = notes.clone();
        let f = Fanout::new(2, 2, Arc::new(move |s| n.lock().unwrap().push(s)));
        let mut stuck = f.join(addr()).unwrap();
        let mut live = f.join(addr()).unwrap();
        assert!(f.join(addr()).is_none(), "the cap");
        f.subscribe(stuck.id, Subscription { id: 5, channel_id: 1 })
            .unwrap();
        f.subscribe(live.id, Subscription { id: 6, channel_id: 1 })
            .unwrap();
        assert_eq!(
            f.subscribe(live.id, Subscription { id: 6, channel_id: 2 }),
            Err(SubscribeError::IdInUse(6))
        );
        assert_eq!(
            f.subscribe(live.id, Subscription { id: 7, channel_id: 3 }),
            Err(SubscribeError::UnknownChannel(3))
        );
        assert_eq!(f.wanted(), 1 << 1);
        // 1 KiB a message: the stuck one's queue is full after 1 MiB of them.
        let payload = vec![b'0'; 1024];
        let frame_len = protocol::MESSAGE_DATA_HEADER_BYTES + payload.len();
        let mut t = 0;
        while f.len() == 2 {
            f.send(1, t, &payload);
            t += 1;
            // The live client reads.
            while take(&mut live).is_some() {}
        }
        assert_eq!(t, (CLIENT_QUEUE_BYTES / frame_len) as u64 + 1);
        let notes = notes.lock().unwrap();
        assert_eq!(notes.len(), 1);
        assert!(notes[0].contains("dropped client 127.0.0.1:1"), "{}", notes[0]);
        // The stuck one holds its full queue, and was kicked.
        assert_eq!(stuck.rx.len(), CLIENT_QUEUE_BYTES / frame_len);
        assert_eq!(
            live.queued.load(Ordering::Relaxed),
            0,
            "what it read is off its count"
        );
        assert!(f.unsubscribe(live.id, 6));
        assert!(!f.unsubscribe(live.id, 6));
        assert_eq!(f.wanted(), 0);
        // A frame carries the subscriber's own id.
        f.subscribe(live.id, Subscription { id: 9, channel_id: 2 })
            .unwrap();
        f.send(2, 3, b"x");
        let Some(Message::Binary(b)) = take(&mut live) else {
            panic!("a binary message");
        };
        assert_eq!(&b[..], &protocol::message_data(9, 3, b"x")[..]);
        drop(stuck.rx.try_recv());
    }
}
