//! Freeing reference cycles: the backup collector of the `Rc` heap.
//!
//! Lists, maps, closures and the cells of captured variables are
//! reference-counted, so a value that refers to itself (`push(l, l)`, a
//! nested function that calls itself through the variable it is stored in)
//! is never freed by counting alone. As in CPython, every such container
//! is registered when it is made ([`track`]), and when enough have been
//! made since the last pass — or the heap has grown much, or an
//! allocation would pass `--max-memory` — a pass finds the containers that
//! only other registered containers refer to, and frees them.
//!
//! The pass is trial deletion: a container's strong count less the
//! references other registered containers hold is what the rest of the
//! program (registers, globals, the natives' locals, unregistered values)
//! holds; the containers with some, and everything they reach, are live.
//! The others can be reached by nothing else: they are emptied, which
//! breaks their cycles, and counting frees them. A container borrowed at
//! the time of a pass counts as held from outside, so a pass is safe at
//! any allocation; it never runs program code (dropping a value does not).
//!
//! The registry holds [`Weak`] references, so it keeps no value alive;
//! dead entries are dropped at each pass. A pass costs about one step per
//! registered container and per item in them, and the next pass waits for
//! at least as many new registrations, so the collector's cost per
//! allocation is bounded whatever the heap holds.

use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::{Rc, Weak};

use super::{Closure, MapData, Value};

/// The cell of a captured variable.
pub type Cell = Rc<RefCell<Value>>;

/// Registrations that always pass between two passes.
const MIN_GAP: usize = 10_000;
/// Heap growth (bytes, counted by [`crate::limits::heap_in_use`]) since
/// the last pass that starts a pass at the next registration, at least.
const MIN_HEAP_GROWTH: usize = 32 << 20;

/// A registered container.
enum Tracked {
    List(Weak<RefCell<Vec<Value>>>),
    Map(Weak<RefCell<MapData>>),
    Func(Weak<Closure>),
    Cell(Weak<RefCell<Value>>),
}

/// A registered container held for a pass.
enum Held {
    List(Rc<RefCell<Vec<Value>>>),
    Map(Rc<RefCell<MapData>>),
    Func(Rc<Closure>),
    Cell(Cell),
}

struct Heap {
    objs: Vec<Tracked>,
    /// A pass starts when `objs` is this long.
    threshold: usize,
    /// … or when the heap is bigger than this.
    heap_mark: usize,
    /// Entries that survived the last pass.
    survivors: usize,
}

thread_local! {
    static HEAP: RefCell<Heap> = const {
        RefCell::new(Heap {
            objs: Vec::new(),
            threshold: MIN_GAP,
            heap_mark: MIN_HEAP_GROWTH,
            survivors: 0,
        })
    };
}

/// What one pass found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Pass {
    /// Registered containers alive before the pass.
    pub live: usize,
    /// Of those, the ones freed (only cycles referred to them).
    pub freed: usize,
}

/// A new list, registered.
pub fn new_list(items: Vec<Value>) -> Rc<RefCell<Vec<Value>>> {
    let l = Rc::new(RefCell::new(items));
    track(Tracked::List(Rc::downgrade(&l)));
    l
}

/// A new map, registered.
pub fn new_map(entries: MapData) -> Rc<RefCell<MapData>> {
    let m = Rc::new(RefCell::new(entries));
    track(Tracked::Map(Rc::downgrade(&m)));
    m
}

/// A new closure, registered.
pub fn new_closure(c: Closure) -> Rc<Closure> {
    let f = Rc::new(c);
    track(Tracked::Func(Rc::downgrade(&f)));
    f
}

/// A new cell of a captured variable, registered.
pub fn new_cell(v: Value) -> Cell {
    let c = Rc::new(RefCell::new(v));
    track(Tracked::Cell(Rc::downgrade(&c)));
    c
}

#[inline]
fn track(t: Tracked) {
    let due = HEAP.with(|h| match h.try_borrow_mut() {
        Ok(mut h) => {
            h.objs.push(t);
            h.objs.len() >= h.threshold || crate::limits::heap_in_use() > h.heap_mark
        }
        Err(_) => false,
    });
    if due {
        collect();
    }
}

/// Runs a pass if anything was registered since the last one (for an
/// allocation that would pass `--max-memory`); true when it freed some.
pub fn reclaim() -> bool {
    let fresh = HEAP.with(|h| h.try_borrow().is_ok_and(|h| h.objs.len() > h.survivors));
    fresh && collect().freed > 0
}

/// Runs a pass now.
pub fn collect() -> Pass {
    // The registry is taken out for the pass, so that nothing it calls
    // (drops) can find it borrowed.
    let Some(objs) = HEAP.with(|h| h.try_borrow_mut().ok().map(|mut h| std::mem::take(&mut h.objs))) else {
        return Pass::default();
    };
    let mut held: Vec<Held> = Vec::with_capacity(objs.len());
    let mut index: HashMap<usize, usize, foldhash::fast::FixedState> =
        HashMap::with_capacity_and_hasher(objs.len(), foldhash::fast::FixedState::default());
    for t in objs {
        if let Some(h) = t.upgrade() {
            if let std::collections::hash_map::Entry::Vacant(e) = index.entry(h.addr()) {
                e.insert(held.len());
                held.push(h);
            }
        }
    }
    // What the rest of the program holds of each: its count, less the
    // pass's own reference, less the references registered containers
    // hold. A container that cannot be read now counts as held outside,
    // and what it refers to too (those references are not subtracted).
    let mut outside: Vec<isize> = held.iter().map(|h| h.strong_count() as isize - 1).collect();
    let mut sizes: Vec<usize> = Vec::with_capacity(held.len());
    let mut unread: Vec<usize> = Vec::new();
    for (i, h) in held.iter().enumerate() {
        let read = h.each_child(&mut |addr| {
            if let Some(n) = index.get(&addr).and_then(|&j| outside.get_mut(j)) {
                *n -= 1;
            }
        });
        if read.is_none() {
            unread.push(i);
        }
        sizes.push(read.unwrap_or(0));
    }
    for i in unread {
        if let Some(n) = outside.get_mut(i) {
            *n = n.saturating_add(1);
        }
    }
    let mut live: Vec<bool> = outside.iter().map(|&n| n > 0).collect();
    let mut todo: Vec<usize> = (0..held.len()).filter(|&i| live.get(i) == Some(&true)).collect();
    while let Some(i) = todo.pop() {
        if let Some(h) = held.get(i) {
            h.each_child(&mut |addr| {
                if let Some(&j) = index.get(&addr) {
                    if let Some(l) = live.get_mut(j).filter(|l| !**l) {
                        *l = true;
                        todo.push(j);
                    }
                }
            });
        }
    }
    // The rest only cycles refer to: emptied, their contents dropped once
    // nothing is borrowed, then the containers themselves.
    let mut junk: Vec<Value> = Vec::new();
    let mut survivors: Vec<Tracked> = Vec::with_capacity(held.len());
    let before = held.len();
    let mut freed = 0;
    // What the next pass will look at again, at least.
    let mut work = 0usize;
    for ((h, alive), size) in held.iter().zip(&live).zip(&sizes) {
        if *alive {
            work = work.saturating_add(1 + size);
            survivors.push(h.downgrade());
        } else {
            freed += 1;
            h.empty_into(&mut junk);
        }
    }
    let kept = survivors.len();
    HEAP.with(|h| {
        if let Ok(mut h) = h.try_borrow_mut() {
            // Registrations made during the pass (none are) stay.
            survivors.append(&mut h.objs);
            h.objs = survivors;
            h.survivors = kept;
            h.threshold = kept + work.max(MIN_GAP);
            let heap = crate::limits::heap_in_use();
            h.heap_mark = heap.saturating_add(heap.max(MIN_HEAP_GROWTH));
        }
    });
    drop(junk);
    drop(held);
    Pass { live: before, freed }
}

impl Tracked {
    fn upgrade(&self) -> Option<Held> {
        Some(match self {
            Tracked::List(w) => Held::List(w.upgrade()?),
            Tracked::Map(w) => Held::Map(w.upgrade()?),
            Tracked::Func(w) => Held::Func(w.upgrade()?),
            Tracked::Cell(w) => Held::Cell(w.upgrade()?),
        })
    }
}

/// The address that names a container (its allocation).
fn addr_of(v: &Value) -> Option<usize> {
    match v {
        Value::List(l) => Some(Rc::as_ptr(l) as *const () as usize),
        Value::Map(m) => Some(Rc::as_ptr(m) as *const () as usize),
        Value::Func(f) => Some(Rc::as_ptr(f) as *const () as usize),
        _ => None,
    }
}

impl Held {
    fn addr(&self) -> usize {
        match self {
            Held::List(l) => Rc::as_ptr(l) as *const () as usize,
            Held::Map(m) => Rc::as_ptr(m) as *const () as usize,
            Held::Func(f) => Rc::as_ptr(f) as *const () as usize,
            Held::Cell(c) => Rc::as_ptr(c) as *const () as usize,
        }
    }

    fn strong_count(&self) -> usize {
        match self {
            Held::List(l) => Rc::strong_count(l),
            Held::Map(m) => Rc::strong_count(m),
            Held::Func(f) => Rc::strong_count(f),
            Held::Cell(c) => Rc::strong_count(c),
        }
    }

    fn downgrade(&self) -> Tracked {
        match self {
            Held::List(l) => Tracked::List(Rc::downgrade(l)),
            Held::Map(m) => Tracked::Map(Rc::downgrade(m)),
            Held::Func(f) => Tracked::Func(Rc::downgrade(f)),
            Held::Cell(c) => Tracked::Cell(Rc::downgrade(c)),
        }
    }

    /// Calls `f` with the address of every container this one refers to;
    /// returns the items looked at, or `None` for one that is borrowed
    /// now (it is not read).
    fn each_child(&self, f: &mut dyn FnMut(usize)) -> Option<usize> {
        match self {
            Held::List(l) => match l.try_borrow() {
                Ok(items) => {
                    items.iter().filter_map(addr_of).for_each(&mut *f);
                    Some(items.len())
                }
                Err(_) => None,
            },
            Held::Map(m) => match m.try_borrow() {
                Ok(entries) => {
                    entries.values().filter_map(addr_of).for_each(&mut *f);
                    Some(entries.len())
                }
                Err(_) => None,
            },
            Held::Func(c) => {
                for cell in c.upvals.iter() {
                    f(Rc::as_ptr(cell) as *const () as usize);
                }
                Some(c.upvals.len())
            }
            Held::Cell(c) => match c.try_borrow() {
                Ok(v) => {
                    if let Some(a) = addr_of(&v) {
                        f(a);
                    }
                    Some(1)
                }
                Err(_) => None,
            },
        }
    }

    /// Moves what this container holds into `junk` (a closure's cells are
    /// emptied as cells of their own).
    fn empty_into(&self, junk: &mut Vec<Value>) {
        match self {
            Held::List(l) => {
                if let Ok(mut items) = l.try_borrow_mut() {
                    junk.append(&mut items);
                }
            }
            Held::Map(m) => {
                if let Ok(mut entries) = m.try_borrow_mut() {
                    junk.extend(std::mem::take(&mut *entries).into_values());
                }
            }
            Held::Func(_) => {}
            Held::Cell(c) => {
                if let Ok(mut v) = c.try_borrow_mut() {
                    junk.push(std::mem::take(&mut *v));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::value::{Key, Text};

    fn list_rc(v: &Value) -> Rc<RefCell<Vec<Value>>> {
        match v {
            Value::List(l) => l.clone(),
            _ => Rc::new(RefCell::new(Vec::new())),
        }
    }

    /// A list that holds itself, and the weak reference that tells
    /// whether it is freed.
    fn self_list() -> (Value, Weak<RefCell<Vec<Value>>>) {
        let l = Value::list(vec![Value::Int(1)]);
        let rc = list_rc(&l);
        rc.borrow_mut().push(l.clone());
        (l, Rc::downgrade(&rc))
    }

    #[test]
    fn a_list_that_holds_itself_is_freed_once_nothing_else_does() {
        let (l, weak) = self_list();
        collect();
        // Still held from outside: kept, contents and all.
        assert_eq!(weak.upgrade().map(|l| l.borrow().len()), Some(2));
        drop(l);
        assert_eq!(weak.strong_count(), 1, "counting alone cannot free it");
        let pass = collect();
        assert!(pass.freed >= 1, "{pass:?}");
        assert_eq!(weak.strong_count(), 0);
    }

    #[test]
    fn a_function_that_captures_itself_is_freed() {
        // `func g() … g … end`: the closure holds the cell that holds it.
        let cell = new_cell(Value::Nil);
        let f = Value::closure(Closure {
            name: Text::from("g"),
            func: 0,
            upvals: Box::new([cell.clone()]),
        });
        *cell.borrow_mut() = f.clone();
        let weak = match &f {
            Value::Func(c) => Rc::downgrade(c),
            _ => Weak::new(),
        };
        let weak_cell = Rc::downgrade(&cell);
        drop((f, cell));
        assert_eq!(weak.strong_count(), 1);
        collect();
        assert_eq!(weak.strong_count(), 0);
        assert_eq!(weak_cell.strong_count(), 0);
    }

    #[test]
    fn what_a_dead_cycle_refers_to_from_outside_stays_intact() {
        // A map in a cycle with a list that also holds a live list.
        let live = Value::list(vec![Value::Int(7)]);
        let mut entries = MapData::default();
        entries.insert(Key::str("live"), live.clone());
        let m = Value::map_data(entries);
        let l = Value::list(vec![m.clone()]);
        if let Value::Map(rc) = &m {
            rc.borrow_mut().insert(Key::str("l"), l.clone());
        }
        let weak = match &m {
            Value::Map(rc) => Rc::downgrade(rc),
            _ => Weak::new(),
        };
        drop((m, l));
        collect();
        assert_eq!(weak.strong_count(), 0);
        assert_eq!(list_rc(&live).borrow().len(), 1);
        assert!(matches!(list_rc(&live).borrow().first(), Some(Value::Int(7))));
    }

    #[test]
    fn what_a_borrowed_container_holds_is_kept() {
        // `outer` holds a cycle; while `outer` is borrowed a pass cannot
        // read it, so what it holds must count as held.
        let (inner, weak) = self_list();
        let outer = Value::list(vec![inner]);
        let rc = list_rc(&outer);
        {
            let _writing = rc.borrow_mut();
            collect();
            assert_eq!(weak.strong_count(), 2);
        }
        collect();
        assert_eq!(weak.strong_count(), 2);
        drop((outer, rc));
        collect();
        assert_eq!(weak.strong_count(), 0);
    }

    #[test]
    fn passes_start_by_themselves_and_keep_the_registry_small() {
        for _ in 0..(MIN_GAP * 5) {
            let (l, _) = self_list();
            drop(l);
        }
        let left = HEAP.with(|h| h.borrow().objs.len());
        assert!(left <= MIN_GAP * 2, "{left} entries left");
    }
}
