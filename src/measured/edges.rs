//! Where a differentiated log's rates count: a log's yaw rate, speed and
//! lateral velocity come from a differentiator that is one-sided, and so
//! biased, within `edge_s` of either end of the log ([`LogSpec::edge_s`]),
//! so they are scored only at samples at least `edge_s` inside both ends.
//! A streamed log's end is known only when it comes: [`InsideEdges`] holds
//! each sample's terms until a sample `edge_s` later shows it is inside, or
//! the end is known, and hands them on in log order.
//!
//! [`LogSpec::edge_s`]: crate::log::LogSpec::edge_s

use std::collections::VecDeque;

/// Items stamped with their log sample's time (s), released once they are
/// known to lie at least `edge_s` inside both ends of the log. The times
/// must be finite and increasing, as the log reader makes them
/// ([`crate::log::for_each_sample`]); out of order, a sample would be
/// released by a later one that an end filter over the whole log would
/// not have kept.
#[derive(Debug, Clone)]
pub(crate) struct InsideEdges<T> {
    edge_s: f64,
    /// Items before this time are inside the log's start by less than `edge_s`.
    from_s: f64,
    /// Items up to this time are inside the log's end by `edge_s` or more.
    until_s: f64,
    ended: bool,
    waiting: VecDeque<(f64, T)>,
}

impl<T> InsideEdges<T> {
    /// For a log whose first sample is at `first_s`.
    pub fn new(first_s: f64, edge_s: f64) -> Self {
        Self {
            edge_s,
            from_s: first_s + edge_s,
            until_s: f64::NEG_INFINITY,
            ended: false,
            waiting: VecDeque::new(),
        }
    }

    /// Whether an item at `t_s` may be inside: not too near the start, not
    /// past a known end (an item that may not is dropped by [`Self::offer`]).
    pub fn may_keep(&self, t_s: f64) -> bool {
        t_s >= self.from_s && !(self.ended && t_s > self.until_s)
    }

    /// Offers the item of the sample at `t_s`, kept if it may be inside;
    /// the items now known to be inside go to `each`.
    pub fn offer(&mut self, t_s: f64, item: T, each: impl FnMut(T)) {
        if self.may_keep(t_s) {
            self.waiting.push_back((t_s, item));
        }
        self.release(each);
    }

    /// The log has a sample at `t_s`: the items `edge_s` or more before it
    /// go to `each`.
    pub fn seen(&mut self, t_s: f64, each: impl FnMut(T)) {
        debug_assert!(t_s.is_finite(), "a log sample's time is finite");
        if !self.ended {
            self.until_s = self.until_s.max(t_s - self.edge_s);
            self.release(each);
        }
    }

    /// The log's last sample is at `last_s`: the items inside go to `each`,
    /// the rest are dropped.
    pub fn end(&mut self, last_s: f64, each: impl FnMut(T)) {
        self.until_s = last_s - self.edge_s;
        self.ended = true;
        self.release(each);
        self.waiting.clear();
    }

    fn release(&mut self, mut each: impl FnMut(T)) {
        while let Some(&(t, _)) = self.waiting.front() {
            if t > self.until_s {
                break;
            }
            let (_, item) = self.waiting.pop_front().expect("a front item");
            each(item);
        }
    }
}

/// The items of a whole log (`(time s, item)` in log order, the times
/// finite and increasing as [`InsideEdges`] needs) that lie at least
/// `edge_s` inside both its ends, to `each` in log order.
pub(crate) fn each_inside<T>(
    items: impl IntoIterator<Item = (f64, T)>,
    edge_s: f64,
    mut each: impl FnMut(T),
) {
    let mut inside = EachInside::new(edge_s);
    for (t, item) in items {
        inside.push(t, item, &mut each);
    }
    inside.finish(each);
}

/// [`each_inside`] pushed one log sample at a time, for a log that
/// streams through a callback: every sample carries an item, the first
/// sets the start, the last the end.
pub(crate) struct EachInside<T> {
    edge_s: f64,
    edges: Option<InsideEdges<T>>,
    last_s: f64,
}

impl<T> EachInside<T> {
    pub fn new(edge_s: f64) -> Self {
        Self {
            edge_s,
            edges: None,
            last_s: f64::NAN,
        }
    }

    /// The log's next sample, at `t_s`, with its item; the items now known
    /// to be inside go to `each`.
    pub fn push(&mut self, t_s: f64, item: T, mut each: impl FnMut(T)) {
        let edge_s = self.edge_s;
        let q = self
            .edges
            .get_or_insert_with(|| InsideEdges::new(t_s, edge_s));
        q.offer(t_s, item, &mut each);
        q.seen(t_s, &mut each);
        self.last_s = t_s;
    }

    /// The log has ended: the items inside go to `each`, the rest are dropped.
    pub fn finish(self, each: impl FnMut(T)) {
        if let Some(mut q) = self.edges {
            q.end(self.last_s, each);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A definition check: 0.1 s steps with an edge of 0.25 s keep the
    /// samples from 0.3 s (≥ 0 + 0.25) to 0.7 s (≤ 1.0 − 0.25).
    #[test]
    fn keeps_the_samples_an_edge_inside_both_ends() {
        let mut kept = Vec::new();
        each_inside((0..=10).map(|i| (f64::from(i) / 10.0, i)), 0.25, |i| {
            kept.push(i)
        });
        assert_eq!(kept, vec![3, 4, 5, 6, 7]);
    }
}
