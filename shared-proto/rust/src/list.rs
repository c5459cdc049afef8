//! [`List`]: a sequence inside a message that is either the sender's slice or a lazily parsed,
//! already validated stretch of the received bytes. Decoding therefore allocates nothing, and
//! the same message type serves encoding (from slices) and decoding (from the wire).

use core::fmt;

use crate::bits::BitReader;
use crate::error::DecodeError;

/// Parses one item; the `i64` is the previous id (or slot) of the section, −1 at its start.
pub(crate) type ReadFn<'a, T> = fn(&mut BitReader<'a>, &mut i64) -> Result<T, DecodeError>;

/// Parse and validate `count` items, returning the lazy list over them.
pub(crate) fn read_list<'a, T: ListItem<'a>>(
    r: &mut BitReader<'a>,
    count: usize,
    read: ReadFn<'a, T>,
) -> Result<List<'a, T>, DecodeError> {
    let start = *r;
    let mut prev = -1;
    for _ in 0..count {
        read(r, &mut prev)?;
    }
    Ok(List::wire(start, count))
}

/// An item type of a wire [`List`]: how to parse one from already validated bytes. Implemented
/// by this crate for every list item of the protocol; the method is an implementation detail.
pub trait ListItem<'a>: Copy + Sized {
    /// Parse one item (the `i64` is the previous id or slot, −1 at the start).
    #[doc(hidden)]
    fn read_item(r: &mut BitReader<'a>, prev: &mut i64) -> Result<Self, DecodeError>;
}

/// A list of `T` in a message. Build one with [`List::from_slice`] to encode; a decoded message
/// holds wire lists whose items are parsed on iteration (the decoder validated them all once,
/// so iteration cannot fail). Two lists are equal when their items are, whatever their origin.
pub struct List<'a, T> {
    repr: Repr<'a, T>,
}

enum Repr<'a, T> {
    Slice(&'a [T]),
    Wire { reader: BitReader<'a>, len: usize },
}

impl<T> Clone for Repr<'_, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Repr<'_, T> {}
impl<T> Clone for List<'_, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for List<'_, T> {}

impl<'a, T> List<'a, T> {
    /// A list of the items of `items`, in order.
    #[inline]
    #[must_use]
    pub const fn from_slice(items: &'a [T]) -> Self {
        Self {
            repr: Repr::Slice(items),
        }
    }

    /// A list of `len` items at `reader`, already validated by the decoder.
    #[inline]
    pub(crate) const fn wire(reader: BitReader<'a>, len: usize) -> Self {
        Self {
            repr: Repr::Wire { reader, len },
        }
    }

    /// The number of items.
    #[inline]
    #[must_use]
    pub const fn len(&self) -> usize {
        match &self.repr {
            Repr::Slice(s) => s.len(),
            Repr::Wire { len, .. } => *len,
        }
    }

    /// Whether there are no items.
    #[inline]
    #[must_use]
    pub const fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The sender's slice, if this list was built from one.
    #[inline]
    #[must_use]
    pub const fn as_slice(&self) -> Option<&'a [T]> {
        match &self.repr {
            Repr::Slice(s) => Some(s),
            Repr::Wire { .. } => None,
        }
    }
}

impl<'a, T: ListItem<'a>> List<'a, T> {
    /// The items, in order.
    #[inline]
    #[must_use]
    pub fn iter(&self) -> ListIter<'a, T> {
        ListIter {
            repr: match self.repr {
                Repr::Slice(s) => IterRepr::Slice(s.iter()),
                Repr::Wire { reader, len } => IterRepr::Wire {
                    reader,
                    remaining: len,
                    prev: -1,
                },
            },
        }
    }
}

/// The iterator of a [`List`]; yields items by value.
pub struct ListIter<'a, T> {
    repr: IterRepr<'a, T>,
}

enum IterRepr<'a, T> {
    Slice(core::slice::Iter<'a, T>),
    Wire {
        reader: BitReader<'a>,
        remaining: usize,
        prev: i64,
    },
}

impl<'a, T: ListItem<'a>> Iterator for ListIter<'a, T> {
    type Item = T;

    #[inline]
    fn next(&mut self) -> Option<T> {
        match &mut self.repr {
            IterRepr::Slice(it) => it.next().copied(),
            IterRepr::Wire {
                reader,
                remaining,
                prev,
            } => {
                if *remaining == 0 {
                    return None;
                }
                if let Ok(item) = T::read_item(reader, prev) {
                    *remaining -= 1;
                    Some(item)
                } else {
                    // Unreachable: the decoder parsed these bytes successfully with the same
                    // function. Stop rather than panic.
                    *remaining = 0;
                    None
                }
            }
        }
    }

    #[inline]
    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = match &self.repr {
            IterRepr::Slice(it) => it.len(),
            IterRepr::Wire { remaining, .. } => *remaining,
        };
        (n, Some(n))
    }
}

impl<'a, T: ListItem<'a>> ExactSizeIterator for ListIter<'a, T> {}

impl<'a, T: ListItem<'a>> IntoIterator for List<'a, T> {
    type Item = T;
    type IntoIter = ListIter<'a, T>;
    fn into_iter(self) -> ListIter<'a, T> {
        self.iter()
    }
}

impl<'a, T: ListItem<'a>> IntoIterator for &List<'a, T> {
    type Item = T;
    type IntoIter = ListIter<'a, T>;
    fn into_iter(self) -> ListIter<'a, T> {
        self.iter()
    }
}

impl<'a, T: ListItem<'a> + PartialEq> PartialEq for List<'a, T> {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}

impl<'a, T: ListItem<'a> + fmt::Debug> fmt::Debug for List<'a, T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl<T> Default for List<'_, T> {
    fn default() -> Self {
        Self::from_slice(&[])
    }
}
