//! Per-slot scratch memory that the passes of a step share in turn.
//!
//! Several passes need working arrays as long as the store, but only while they run: the
//! rates' packed sides, APD's pair sums, VXSPH's layer, the Shepard filter's densities, the
//! re-sort's keys, the lanes' cluster build. A request that grows with the flow (VXSPH's,
//! with the layer) can grow the buffer in a later step. Held in each pass's own resource they add up (about 150 bytes per
//! particle); taken from one shared buffer they cost the largest of them, about 56
//! (docs/notes/performance-journal.md, "Memory: the passes share one scratch").
//!
//! A system takes typed slices with [`SlotScratch::parts`]. They borrow the resource, so
//! none outlives the system run that took it: what a pass must keep for a later system
//! stays in a resource of its own (APD's shift factors, the predictor's step-start state).
//! The slices hold whatever the last pass left there (any bit pattern is a value of a
//! [`Pod`] type): a pass writes every element before it reads one.

use bevy_ecs::prelude::*;
use bytemuck::Pod;

/// The shared scratch: 8-byte words, grown to the largest request and never shrunk, so
/// that the step allocates nothing once every pass has run once.
#[derive(Resource, Debug, Default)]
pub struct SlotScratch {
    words: Vec<u64>,
}

impl SlotScratch {
    /// Slices of the element types of `P` (a tuple of [`Pod`] types, alignment at most 8),
    /// one per type, of the lengths `lens`, side by side in the scratch.
    ///
    /// ```
    /// # use slosh_ecs::particles::SlotScratch;
    /// let mut scratch = SlotScratch::default();
    /// let (keys, weights) = scratch.parts::<(u32, f64)>((3, 2));
    /// keys.copy_from_slice(&[2, 0, 1]);
    /// weights.fill(0.5);
    /// assert_eq!((keys.len(), weights.len()), (3, 2));
    /// ```
    pub fn parts<P: ScratchParts>(&mut self, lens: P::Lens) -> P::Slices<'_> {
        let words = P::words(lens);
        if self.words.len() < words {
            self.words.resize(words, 0);
        }
        P::cut(&mut self.words, lens)
    }

    /// One slice of `len` elements of `T`.
    pub fn slice<T: Pod>(&mut self, len: usize) -> &mut [T] {
        self.parts::<(T,)>((len,)).0
    }

    /// Bytes the scratch holds: the largest set of parts taken so far.
    pub fn bytes(&self) -> usize {
        self.words.len() * size_of::<u64>()
    }
}

/// A tuple of element types taken from the scratch at once (implemented for tuples of one
/// to four [`Pod`] types).
pub trait ScratchParts {
    /// One length per element type.
    type Lens: Copy;
    /// One mutable slice per element type.
    type Slices<'a>;
    /// Words that the parts take together.
    fn words(lens: Self::Lens) -> usize;
    /// Cuts `words` (at least [`ScratchParts::words`] long) into the parts, front to back.
    fn cut(words: &mut [u64], lens: Self::Lens) -> Self::Slices<'_>;
}

/// Words that `len` elements of `T` take (each part starts on a word).
fn words_of<T>(len: usize) -> usize {
    (len * size_of::<T>()).div_ceil(size_of::<u64>())
}

/// Cuts `len` elements of `T` off the front of `rest`.
fn cut_front<'a, T: Pod>(rest: &mut &'a mut [u64], len: usize) -> &'a mut [T] {
    const { assert!(align_of::<T>() <= align_of::<u64>()) };
    let (head, tail) = std::mem::take(rest).split_at_mut(words_of::<T>(len));
    *rest = tail;
    let bytes: &mut [u8] = bytemuck::cast_slice_mut(head);
    bytemuck::cast_slice_mut(&mut bytes[..len * size_of::<T>()])
}

/// `usize`, once per element type of a tuple.
macro_rules! len_of {
    ($t:ident) => {
        usize
    };
}

/// [`ScratchParts`] for the tuple of the given types, each with the name of its length.
macro_rules! scratch_parts {
    ($($t:ident $len:ident),+) => {
        impl<$($t: Pod),+> ScratchParts for ($($t,)+) {
            type Lens = ($(len_of!($t),)+);
            type Slices<'a> = ($(&'a mut [$t],)+);
            fn words(($($len,)+): Self::Lens) -> usize {
                0 $(+ words_of::<$t>($len))+
            }
            fn cut(mut words: &mut [u64], ($($len,)+): Self::Lens) -> Self::Slices<'_> {
                ($(cut_front::<$t>(&mut words, $len),)+)
            }
        }
    };
}

scratch_parts!(A a);
scratch_parts!(A a, B b);
scratch_parts!(A a, B b, C c);
scratch_parts!(A a, B b, C c, D d);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_are_disjoint_word_aligned_and_of_the_asked_lengths() {
        let mut scratch = SlotScratch::default();
        let (a, b, c) = scratch.parts::<([f32; 3], u8, f64)>((5, 3, 2));
        assert_eq!((a.len(), b.len(), c.len()), (5, 3, 2));
        a.fill([1.0; 3]);
        b.fill(7);
        c.fill(-2.5);
        // 60 bytes → 8 words, 3 → 1, 16 → 2.
        assert_eq!(scratch.bytes(), 11 * 8);
        // Taken again, the parts hold what was written: none overlaps another.
        let (a, b, c) = scratch.parts::<([f32; 3], u8, f64)>((5, 3, 2));
        assert_eq!(c.as_ptr() as usize % 8, 0);
        assert_eq!(
            (&*a, &*b, &*c),
            (&[[1.0; 3]; 5][..], &[7; 3][..], &[-2.5; 2][..])
        );
    }

    #[test]
    fn the_scratch_holds_the_largest_request_not_the_sum() {
        let mut scratch = SlotScratch::default();
        scratch.slice::<f64>(100).fill(1.0);
        scratch.parts::<(u32, u32)>((50, 60));
        scratch.slice::<[f64; 2]>(10);
        assert_eq!(scratch.bytes(), 800);
        scratch.slice::<u8>(801);
        assert_eq!(scratch.bytes(), 808);
    }
}
