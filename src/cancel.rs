//! Cooperative cancellation of long calls.
//!
//! A [`Cancel`] is a flag that one thread raises and the call in progress looks at where
//! its work divides (every scored piece of a GA generation, every simulation step), so
//! that it ends within milliseconds with [`Error::Interrupted`]. The Python face runs
//! each long call on a worker thread and raises the flag when Ctrl-C arrives.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::{Error, Result};

/// A shared flag asking a call to stop. Clones share the flag; the default is never
/// raised unless someone calls [`Cancel::cancel`].
#[derive(Debug, Clone, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    /// A flag not yet raised.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every call holding this flag (or a clone) to stop.
    pub fn cancel(&self) {
        // Relaxed: the flag orders nothing else; a call that sees it a step late is fine.
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether the flag was raised.
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// `Err(Error::Interrupted)` once the flag was raised.
    pub fn check(&self) -> Result<()> {
        if self.is_cancelled() {
            Err(Error::Interrupted)
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_share_the_flag() {
        let a = Cancel::new();
        let b = a.clone();
        assert!(a.check().is_ok());
        b.cancel();
        assert!(a.is_cancelled());
        assert!(matches!(a.check(), Err(Error::Interrupted)));
    }
}
