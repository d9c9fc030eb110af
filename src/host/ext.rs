//! Extension slots: one value per type, where a standard module keeps the
//! state it needs across calls (the messaging connection, ...), so the host
//! need not know the module.

use std::any::{Any, TypeId};
use std::collections::HashMap;

#[derive(Default)]
pub struct Extensions {
    slots: HashMap<TypeId, Box<dyn Any>>,
}

impl Extensions {
    /// The slot of type `T`, if it was ever made.
    pub fn get<T: 'static>(&self) -> Option<&T> {
        self.slots.get(&TypeId::of::<T>())?.downcast_ref()
    }

    /// The slot of type `T`, if it was ever made.
    pub fn get_mut<T: 'static>(&mut self) -> Option<&mut T> {
        self.slots.get_mut(&TypeId::of::<T>())?.downcast_mut()
    }

    /// The slot of type `T`, made with its default on first use.
    pub fn slot<T: Default + 'static>(&mut self) -> &mut T {
        let entry = self
            .slots
            .entry(TypeId::of::<T>())
            .or_insert_with(|| Box::new(T::default()));
        match entry.downcast_mut() {
            Some(t) => t,
            // The entry under `TypeId::of::<T>()` is only ever a `T`.
            None => unreachable!("extension slot holds another type"),
        }
    }

    /// Replaces the slot of type `T`.
    pub fn insert<T: 'static>(&mut self, value: T) {
        self.slots.insert(TypeId::of::<T>(), Box::new(value));
    }

    /// Takes the slot of type `T` out.
    pub fn remove<T: 'static>(&mut self) -> Option<T> {
        let b = self.slots.remove(&TypeId::of::<T>())?;
        b.downcast().ok().map(|b| *b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default, Debug, PartialEq)]
    struct Counter(u32);

    #[test]
    fn slots_are_per_type_and_made_on_first_use() {
        let mut ext = Extensions::default();
        assert!(ext.get::<Counter>().is_none());
        ext.slot::<Counter>().0 += 2;
        ext.slot::<Counter>().0 += 1;
        assert_eq!(ext.get::<Counter>(), Some(&Counter(3)));
        ext.insert(5u8);
        assert_eq!(ext.remove::<u8>(), Some(5));
        assert_eq!(ext.remove::<Counter>(), Some(Counter(3)));
        assert!(ext.get::<Counter>().is_none());
    }
}
