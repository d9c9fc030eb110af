//! Growing and shrinking the machine's stacks, within `--max-memory`.
//!
//! A deep recursion makes the value, frame and cell stacks big. They grow
//! by a quarter at a time once big (not by doubling, which would ask for
//! as much again as is in use at once), and only by what is needed when
//! the heap is near its limit, so a recursion stopped by `--max-memory`
//! stops close to it. When an error is caught, what the unwound calls
//! left of the stacks' capacity is given back, so the program can go on.

use crate::limits::{heap_in_use, max_memory};
use crate::value::Value;

use super::Machine;

/// Items below which a stack grows by doubling.
const SMALL: usize = 1 << 16;
/// Free frames and cells kept ahead of a growing stack (the frame stack
/// grows here, not by its push's doubling).
const AHEAD: usize = 64;

/// Makes `v` hold at least `need` items: a quarter more than its capacity
/// once big, exactly `need` when that growth would pass `--max-memory`.
fn reserve<T>(v: &mut Vec<T>, need: usize) {
    let cap = v.capacity();
    if need <= cap {
        return;
    }
    let grown = if cap < SMALL { cap * 2 } else { cap + cap / 4 };
    let want = need.max(grown);
    let item = std::mem::size_of::<T>().max(1);
    let extra = (want - cap).saturating_mul(item);
    let target = if heap_in_use().saturating_add(extra) > max_memory() {
        need
    } else {
        want
    };
    v.reserve_exact(target.saturating_sub(v.len()));
}

/// Gives back the capacity of `v` over `keep` items, when it is more than
/// twice that.
fn give_back<T>(v: &mut Vec<T>, keep: usize) {
    let keep = keep.max(v.len()).max(SMALL / 16);
    if v.capacity() / 2 > keep {
        v.shrink_to(keep);
    }
}

impl Machine {
    /// Makes room for registers up to `end` on the value stack, with
    /// frames and cells to spare.
    pub(super) fn grow_stacks(&mut self, end: usize) {
        reserve(&mut self.stack, end);
        self.stack.resize(end, Value::Nil);
        let (frames, cells) = (self.frames.len(), self.cells.len());
        reserve(&mut self.frames, frames + AHEAD);
        reserve(&mut self.cells, cells + AHEAD);
    }

    /// After an error is caught in the frame on top (whose registers end
    /// at `end`): frees the stacks' room above it, when that is much.
    pub(super) fn shrink_stacks(&mut self, end: usize) {
        if self.stack.capacity() / 2 > end.max(SMALL) {
            self.stack.truncate(end.max(1));
            give_back(&mut self.stack, end + end / 4);
        }
        let frames = self.frames.len();
        give_back(&mut self.frames, frames + frames / 4 + AHEAD);
        let cells = self.cells.len();
        give_back(&mut self.cells, cells + cells / 4 + AHEAD);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn big_stacks_grow_by_a_quarter_and_give_back_room() {
        let mut v: Vec<u64> = vec![0; SMALL * 4];
        reserve(&mut v, SMALL * 4 + 1);
        assert!(
            v.capacity() >= SMALL * 5 && v.capacity() < SMALL * 6,
            "{}",
            v.capacity()
        );
        v.truncate(10);
        give_back(&mut v, 10);
        assert!(v.capacity() < SMALL, "{}", v.capacity());
        // Little room is not worth giving back.
        let mut w: Vec<u64> = Vec::with_capacity(100);
        give_back(&mut w, 0);
        assert_eq!(w.capacity(), 100);
    }
}
