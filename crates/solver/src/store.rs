//! The buffers of a simulation, one slot per [`Buffer`]: what the plan
//! allocates and the passes read and write. A pass takes each buffer it
//! needs by name, so a read the plan does not declare is an error
//! ([`Missing`]) when the pass runs on a store that holds only its declared
//! buffers (the plan test in `tests/physics_plan.rs`).
//!
//! Outputs are taken out of the store for the duration of a pass
//! ([`Store::take`]) and put back after it ([`Store::put`]), so that a
//! pass can read inputs from the store while it writes its outputs.

use crate::audit::{AccTerms, RateTerms};
use crate::neighbours::CellSort;
use crate::passes::{Image, Sym, V3};
use crate::plan::{Buffer, Items, Plan};
use crate::types::SolverError;
use crate::walls::Walls;

/// The contents of one buffer.
#[derive(Debug, Clone)]
pub enum Data {
    /// Scalars (f32).
    F32(Vec<f32>),
    /// Scalars (f64): the step size.
    F64(Vec<f64>),
    /// Codes, counts and indices.
    U32(Vec<u32>),
    /// 3-vectors.
    V3(Vec<V3>),
    /// Symmetric 3x3 matrices.
    Sym(Vec<Sym>),
    /// Wall images.
    Image(Vec<Image>),
    /// Energy audit: acceleration terms.
    AccTerms(Vec<AccTerms>),
    /// Energy audit: density-rate terms.
    RateTerms(Vec<RateTerms>),
    /// Cell of each particle and the cell starts.
    Cells(CellSort),
    /// The boundary elements.
    Elements(Walls),
}

impl Data {
    /// Items held.
    pub fn len(&self) -> usize {
        match self {
            Data::F32(v) => v.len(),
            Data::F64(v) => v.len(),
            Data::U32(v) => v.len(),
            Data::V3(v) => v.len(),
            Data::Sym(v) => v.len(),
            Data::Image(v) => v.len(),
            Data::AccTerms(v) => v.len(),
            Data::RateTerms(v) => v.len(),
            Data::Cells(c) => c.cell.len(),
            Data::Elements(w) => w.len(),
        }
    }

    /// Whether it holds no item.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A buffer's item type: how it sits in [`Data`].
pub trait Item: Sized + Copy + Send + Sync + 'static {
    /// The vector in `d`, if `d` holds this type.
    fn of(d: &Data) -> Option<&Vec<Self>>;
    /// The same, mutable.
    fn of_mut(d: &mut Data) -> Option<&mut Vec<Self>>;
    /// `v` as [`Data`].
    fn wrap(v: Vec<Self>) -> Data;
}

macro_rules! item {
    ($t:ty, $var:ident) => {
        impl Item for $t {
            fn of(d: &Data) -> Option<&Vec<Self>> {
                match d {
                    Data::$var(v) => Some(v),
                    _ => None,
                }
            }
            fn of_mut(d: &mut Data) -> Option<&mut Vec<Self>> {
                match d {
                    Data::$var(v) => Some(v),
                    _ => None,
                }
            }
            fn wrap(v: Vec<Self>) -> Data {
                Data::$var(v)
            }
        }
    };
}
item!(f32, F32);
item!(f64, F64);
item!(u32, U32);
item!(V3, V3);
item!(Sym, Sym);
item!(Image, Image);
item!(AccTerms, AccTerms);
item!(RateTerms, RateTerms);

/// A pass asked for a buffer the store does not hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Missing(pub Buffer);

impl From<Missing> for SolverError {
    fn from(m: Missing) -> SolverError {
        SolverError::Plan(format!("buffer {:?} is not in the store", m.0))
    }
}

/// Number of [`Buffer`] variants.
const N: usize = Buffer::ALL.len();

/// One slot per buffer.
#[derive(Debug, Clone, Default)]
pub struct Store {
    slots: [Option<Data>; N],
}

impl Store {
    /// An empty store.
    pub fn new() -> Store {
        Store::default()
    }

    /// The planned buffers for `n` particles, each at its initial value
    /// ([`Buffer::initial`]); `Elements` and `Cells` are put in by the
    /// caller.
    pub fn allocate(plan: &Plan, n: usize) -> Store {
        let mut s = Store::new();
        for spec in &plan.buffers {
            let items = match spec.buffer.items() {
                Items::Particle => n,
                Items::One => 1,
                Items::Element | Items::Grid => continue,
            };
            s.slots[spec.buffer as usize] = Some(spec.buffer.initial(items));
        }
        s
    }

    /// Whether the store holds `b`.
    pub fn has(&self, b: Buffer) -> bool {
        self.slots[b as usize].is_some()
    }

    /// The buffers held, in [`Buffer`] order.
    pub fn held(&self) -> Vec<Buffer> {
        Buffer::ALL
            .iter()
            .copied()
            .filter(|b| self.has(*b))
            .collect()
    }

    /// The raw slot of `b`.
    pub fn data(&self, b: Buffer) -> Result<&Data, Missing> {
        self.slots[b as usize].as_ref().ok_or(Missing(b))
    }

    /// The raw slot of `b`, mutable.
    pub fn get_mut_data(&mut self, b: Buffer) -> Result<&mut Data, Missing> {
        self.slots[b as usize].as_mut().ok_or(Missing(b))
    }

    /// Copy the buffers `list` from `src`, reusing this store's allocations
    /// (the backup of the state).
    pub fn copy_from(&mut self, src: &Store, list: &[Buffer]) -> Result<(), Missing> {
        for &b in list {
            let from = src.data(b)?;
            let slot = &mut self.slots[b as usize];
            match (slot.as_mut(), from) {
                (Some(Data::F32(a)), Data::F32(v)) => a.clone_from(v),
                (Some(Data::U32(a)), Data::U32(v)) => a.clone_from(v),
                (Some(Data::V3(a)), Data::V3(v)) => a.clone_from(v),
                (Some(Data::Sym(a)), Data::Sym(v)) => a.clone_from(v),
                (Some(Data::Image(a)), Data::Image(v)) => a.clone_from(v),
                _ => *slot = Some(from.clone()),
            }
        }
        Ok(())
    }

    /// Put raw data into the slot of `b`.
    pub fn set(&mut self, b: Buffer, d: Data) {
        self.slots[b as usize] = Some(d);
    }

    /// Remove `b` from the store.
    pub fn remove(&mut self, b: Buffer) -> Option<Data> {
        self.slots[b as usize].take()
    }

    /// Buffer `b` as a slice of `T`.
    pub fn get<T: Item>(&self, b: Buffer) -> Result<&[T], Missing> {
        self.data(b)
            .ok()
            .and_then(T::of)
            .map(|v| v.as_slice())
            .ok_or(Missing(b))
    }

    /// Buffer `b` as a mutable vector of `T`.
    pub fn get_mut<T: Item>(&mut self, b: Buffer) -> Result<&mut Vec<T>, Missing> {
        self.slots[b as usize]
            .as_mut()
            .and_then(T::of_mut)
            .ok_or(Missing(b))
    }

    /// Take buffer `b` out (to write it while reading others); put it back
    /// with [`Store::put`].
    pub fn take<T: Item>(&mut self, b: Buffer) -> Result<Vec<T>, Missing> {
        Ok(std::mem::take(self.get_mut::<T>(b)?))
    }

    /// Put buffer `b` back.
    pub fn put<T: Item>(&mut self, b: Buffer, v: Vec<T>) {
        self.slots[b as usize] = Some(T::wrap(v));
    }

    /// The boundary elements.
    pub fn walls(&self) -> Result<&Walls, Missing> {
        match self.data(Buffer::Elements)? {
            Data::Elements(w) => Ok(w),
            _ => Err(Missing(Buffer::Elements)),
        }
    }

    /// The cells of the particles.
    pub fn cells(&self) -> Result<&CellSort, Missing> {
        match self.data(Buffer::Cells)? {
            Data::Cells(c) => Ok(c),
            _ => Err(Missing(Buffer::Cells)),
        }
    }

    /// The cells, mutable (the grid sort).
    pub fn cells_mut(&mut self) -> Result<&mut CellSort, Missing> {
        match self.slots[Buffer::Cells as usize].as_mut() {
            Some(Data::Cells(c)) => Ok(c),
            _ => Err(Missing(Buffer::Cells)),
        }
    }

    /// A store with copies of only the buffers `keep` (for the plan test).
    pub fn subset(&self, keep: &[Buffer]) -> Store {
        let mut s = Store::new();
        for &b in keep {
            s.slots[b as usize] = self.slots[b as usize].clone();
        }
        s
    }
}
