//! The storage of the neighbour lists: per block of [`super::LIST_BLOCK`] slots one buffer
//! of entries, 2-byte offsets where they fit, 4-byte slots where they do not.
//!
//! A fluid neighbour j of slot i is stored as j − i (the lists hold only j > i, and the
//! slots are sorted by cell row by row, so j − i is at most about one row of cells' worth
//! of particles), a ghost g as g − the block's ghost base (the first ghost slot of the cell
//! row below the block's first slot: the block's ghosts lie in its rows and the row below).
//! Both fit in 16 bits until a row of cells holds some 65,000 particles (about 15,000
//! particles across the tank at the starting skin); a block whose offsets do not fit keeps
//! plain u32 slots instead. Half the bytes of the lists, which every pair pass streams from
//! memory at 10⁶ particles.

/// An entry of a list buffer: an offset from a base slot.
pub(super) trait ListEntry: Copy + Default + Send + Sync {
    /// The largest offset the entry holds.
    const MAX: usize;
    /// The entry for `offset`, truncated to the entry's width (checked by the caller
    /// against [`Self::MAX`]).
    fn truncated(offset: usize) -> Self;
    /// The offset.
    fn offset(self) -> usize;
}

/// [`ListEntry`] for the unsigned integer types that hold entries.
macro_rules! list_entry_for {
    ($($t:ty),*) => {$(
        impl ListEntry for $t {
            const MAX: usize = <$t>::MAX as usize;
            #[inline(always)]
            fn truncated(offset: usize) -> Self {
                offset as $t
            }
            #[inline(always)]
            fn offset(self) -> usize {
                self as usize
            }
        }
    )*};
}

list_entry_for!(u16, u32);

/// One block's entries, in the narrowest form that holds them.
#[derive(Debug)]
pub(super) enum ListBuffer {
    /// Fluid neighbours as j − i, ghosts as g − [`ListBlock::ghost_base`].
    Offsets(Vec<u16>),
    /// Fluid neighbours and ghosts as their slots (offsets from 0).
    Slots(Vec<u32>),
}

/// The lists of one block of slots.
#[derive(Debug)]
pub(super) struct ListBlock {
    /// The entries of every slot of the block, back to back.
    pub entries: ListBuffer,
    /// The ghost slot the ghost offsets of [`ListBuffer::Offsets`] count from.
    pub ghost_base: u32,
}

impl Default for ListBlock {
    fn default() -> Self {
        Self {
            entries: ListBuffer::Offsets(Vec::new()),
            ghost_base: 0,
        }
    }
}

impl ListBlock {
    /// The bases slot i's fluid and ghost entries count from.
    #[inline(always)]
    pub fn bases(&self, i: usize) -> (usize, usize) {
        match self.entries {
            ListBuffer::Offsets(_) => (i, self.ghost_base as usize),
            ListBuffer::Slots(_) => (0, 0),
        }
    }
}

/// Where slot i's lists lie in its block's buffer: the fluid neighbours above i (its
/// *owned tail*: slots j > i, ascending) `upper..ghost`, the ghosts `ghost..end`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct ListBounds {
    pub upper: u32,
    pub ghost: u32,
    pub end: u32,
}

/// Expands `$body` once for each entry width of `$block` (a [`ListBlock`]), with `$entries`
/// bound to its entries as a slice and `$fluid_base`, `$ghost_base` to the bases slot `$i`'s
/// entries count from: the pair loops are compiled once per width, with no test per entry.
macro_rules! with_list_entries {
    ($block:expr, $i:expr, |$entries:ident, $fluid_base:ident, $ghost_base:ident| $body:block) => {{
        let block = $block;
        let ($fluid_base, $ghost_base) = block.bases($i);
        match &block.entries {
            $crate::neighbours::lists::ListBuffer::Offsets(entries) => {
                let $entries = &entries[..];
                $body
            }
            $crate::neighbours::lists::ListBuffer::Slots(entries) => {
                let $entries = &entries[..];
                $body
            }
        }
    }};
}
