//! Frame files by frame key, bounded in bytes: a frame is drawn only when its key is new (an edit
//! draws again only the frames whose key changed), once however many tabs and prefetches ask for it at
//! the same time, and the files used longest ago are forgotten first.

use inbetween::export::FrameKey;
use std::collections::{HashMap, HashSet};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};

/// The cache, shared by the request threads.
pub struct Frames {
    inner: Mutex<Inner>,
    /// Signalled when a frame being drawn is done (or given up).
    done: Condvar,
    /// The most bytes of files kept.
    limit: usize,
}

#[derive(Default)]
struct Inner {
    files: HashMap<FrameKey, Entry>,
    /// Keys being drawn now, by some thread.
    drawing: HashSet<FrameKey>,
    bytes: usize,
    tick: u64,
    stats: Stats,
}

struct Entry {
    bytes: Arc<Vec<u8>>,
    used: u64,
}

/// What the cache has done, for `/stats.json` and the tests.
#[derive(Debug, Default, Clone, Copy, serde::Serialize)]
pub struct Stats {
    /// Frames drawn (a new key).
    pub drawn: u64,
    /// Frames served from the cache.
    pub hits: u64,
    /// Files kept now, and their bytes.
    pub files: usize,
    pub bytes: usize,
    pub limit: usize,
}

/// Takes a key out of `drawing` when its drawer is done, even if drawing failed or panicked.
struct Drawing<'a> {
    frames: &'a Frames,
    key: FrameKey,
}

impl Drop for Drawing<'_> {
    fn drop(&mut self) {
        self.frames.lock().drawing.remove(&self.key);
        self.frames.done.notify_all();
    }
}

impl Frames {
    pub fn new(limit: usize) -> Frames {
        Frames {
            inner: Mutex::new(Inner::default()),
            done: Condvar::new(),
            limit,
        }
    }

    fn lock(&self) -> MutexGuard<'_, Inner> {
        // A thread that panicked while holding the lock left the maps whole (every change is one call).
        self.inner.lock().unwrap_or_else(PoisonError::into_inner)
    }

    pub fn stats(&self) -> Stats {
        let inner = self.lock();
        Stats {
            files: inner.files.len(),
            bytes: inner.bytes,
            limit: self.limit,
            ..inner.stats
        }
    }

    /// The file of `key`: kept, drawn by another thread now (waited for), or drawn here by `draw`.
    pub fn get(&self, key: FrameKey, draw: impl FnOnce() -> Result<Vec<u8>, String>) -> Result<Arc<Vec<u8>>, String> {
        let mut inner = self.lock();
        loop {
            inner.tick += 1;
            let tick = inner.tick;
            if let Some(entry) = inner.files.get_mut(&key) {
                entry.used = tick;
                let bytes = Arc::clone(&entry.bytes);
                inner.stats.hits += 1;
                return Ok(bytes);
            }
            if !inner.drawing.contains(&key) {
                break;
            }
            inner = self.done.wait(inner).unwrap_or_else(PoisonError::into_inner);
        }
        inner.drawing.insert(key);
        drop(inner);
        let guard = Drawing { frames: self, key };
        let bytes = Arc::new(draw()?);
        let mut inner = self.lock();
        inner.stats.drawn += 1;
        inner.tick += 1;
        let used = inner.tick;
        inner.bytes += bytes.len();
        let entry = Entry {
            bytes: Arc::clone(&bytes),
            used,
        };
        if let Some(old) = inner.files.insert(key, entry) {
            inner.bytes -= old.bytes.len();
        }
        self.forget_beyond_limit(&mut inner, key);
        drop(inner);
        drop(guard);
        Ok(bytes)
    }

    /// Forgets the files used longest ago until the rest fit the limit (never `keep`, just drawn).
    fn forget_beyond_limit(&self, inner: &mut Inner, keep: FrameKey) {
        while inner.bytes > self.limit && inner.files.len() > 1 {
            let oldest = inner
                .files
                .iter()
                .filter(|(k, _)| **k != keep)
                .min_by_key(|(_, e)| e.used)
                .map(|(k, _)| *k);
            let Some(oldest) = oldest else { break };
            if let Some(gone) = inner.files.remove(&oldest) {
                inner.bytes -= gone.bytes.len();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(n: u8) -> FrameKey {
        FrameKey([n; 32])
    }

    #[test]
    fn draws_a_key_once_and_forgets_the_oldest_beyond_the_limit() {
        let frames = Frames::new(250);
        let file = |n: u8| move || Ok(vec![n; 100]);
        assert_eq!(*frames.get(key(1), file(1)).unwrap(), vec![1; 100]);
        assert_eq!(*frames.get(key(1), || Err("drawn twice".into())).unwrap(), vec![1; 100]);
        frames.get(key(2), file(2)).unwrap();
        frames.get(key(1), file(1)).unwrap();
        frames.get(key(3), file(3)).unwrap();
        let stats = frames.stats();
        assert_eq!((stats.drawn, stats.hits, stats.files, stats.bytes), (3, 2, 2, 200));
        // 2 was used longest ago: forgotten, drawn again.
        frames.get(key(2), file(2)).unwrap();
        assert_eq!(frames.stats().drawn, 4);
    }

    #[test]
    fn a_failed_drawing_leaves_nothing_pending() {
        let frames = Frames::new(1000);
        assert!(frames.get(key(9), || Err("no".into())).is_err());
        assert_eq!(*frames.get(key(9), || Ok(vec![7])).unwrap(), vec![7]);
    }

    #[test]
    fn threads_asking_for_one_key_draw_it_once() {
        let frames = Frames::new(1 << 20);
        std::thread::scope(|s| {
            for _ in 0..8 {
                s.spawn(|| {
                    frames
                        .get(key(5), || {
                            std::thread::sleep(std::time::Duration::from_millis(30));
                            Ok(vec![5; 10])
                        })
                        .unwrap()
                });
            }
        });
        assert_eq!(frames.stats().drawn, 1);
    }
}
