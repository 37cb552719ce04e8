//! The parallel loops over a mesh's elements, in chunks that follow [`super::Chunks`]'s
//! protocol: each chunk checks for cancellation before it starts and reports when it ends.

use rayon::prelude::*;

use super::{Cancelled, Chunks, Progress, Stage, CHUNK};
use crate::topology::ElementData;

/// [`par_map`] over the elements of one kind (faces, vertices, half-edges), `f` given each
/// element's id; the values come back as that kind's [`ElementData`].
pub fn par_map_ids<I, T, F>(
    n: usize,
    fill: T,
    stage: Stage,
    progress: &dyn Progress,
    f: F,
) -> Result<ElementData<I, T>, Cancelled>
where
    I: From<u32>,
    T: Send + Sync + Copy,
    F: Fn(I) -> T + Sync,
{
    par_map(n, fill, stage, progress, |i| f(I::from(i as u32))).map(ElementData::from_vec)
}

/// `(0..n).map(f)` in parallel, reporting progress of `stage` per chunk and stopping
/// early when cancelled. `fill` is the value slots hold before they are computed.
pub fn par_map<T, F>(
    n: usize,
    fill: T,
    stage: Stage,
    progress: &dyn Progress,
    f: F,
) -> Result<Vec<T>, Cancelled>
where
    T: Send + Sync + Copy,
    F: Fn(usize) -> T + Sync,
{
    par_fill(n, fill, stage, progress, |start, chunk| {
        for (i, slot) in chunk.iter_mut().enumerate() {
            *slot = f(start + i);
        }
    })
}

/// As [`par_map`], `f` filling each chunk of slots at once, given the index of its first
/// (for loops that do several elements together). The chunks' lengths are multiples of
/// 8 but for the last.
pub fn par_fill<T, F>(
    n: usize,
    fill: T,
    stage: Stage,
    progress: &dyn Progress,
    f: F,
) -> Result<Vec<T>, Cancelled>
where
    T: Send + Sync + Copy,
    F: Fn(usize, &mut [T]) + Sync,
{
    use std::mem::MaybeUninit;
    // Each chunk is filled where it is computed, in parallel: no serial pass over the
    // whole output first (on a million faces that pass, and its page faults, cost as much
    // as some stages).
    let mut out: Vec<T> = Vec::with_capacity(n);
    let chunks = Chunks::new(n, stage, progress);
    out.spare_capacity_mut()[..n]
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| {
            chunks.run(|| {
                for slot in chunk.iter_mut() {
                    slot.write(fill);
                }
                // SAFETY: every slot of the chunk was just written, and MaybeUninit<T> has
                // T's layout.
                let chunk = unsafe { &mut *(chunk as *mut [MaybeUninit<T>] as *mut [T]) };
                f(c * CHUNK, chunk);
            })
        });
    chunks.finished()?;
    // SAFETY: no chunk was skipped, so all n slots were written (T is Copy: nothing to
    // drop on the way).
    unsafe { out.set_len(n) };
    Ok(out)
}

/// `f(i, &mut values[i])` for every element, in parallel, reporting progress of `stage`
/// per chunk and stopping early when cancelled (some elements are then left as they were).
pub fn par_update<T, F>(
    values: &mut [T],
    stage: Stage,
    progress: &dyn Progress,
    f: F,
) -> Result<(), Cancelled>
where
    T: Send,
    F: Fn(usize, &mut T) + Sync,
{
    let chunks = Chunks::new(values.len(), stage, progress);
    values
        .par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| {
            chunks.run(|| {
                for (i, value) in chunk.iter_mut().enumerate() {
                    f(c * CHUNK + i, value);
                }
            })
        });
    chunks.finished()
}

/// Three columns of values, one per element each.
pub type Columns3<A, B, C> = (Vec<A>, Vec<B>, Vec<C>);

/// As [`par_map`], `f` giving three values per element, each kind in its own column: the
/// columns are written where they are computed, with no array of triples first and no
/// passes splitting one up.
pub fn par_map3<A, B, C, F>(
    n: usize,
    stage: Stage,
    progress: &dyn Progress,
    f: F,
) -> Result<Columns3<A, B, C>, Cancelled>
where
    A: Send + Copy,
    B: Send + Copy,
    C: Send + Copy,
    F: Fn(usize) -> (A, B, C) + Sync,
{
    let (mut a, mut b, mut c) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let chunks = Chunks::new(n, stage, progress);
    a.spare_capacity_mut()[..n]
        .par_chunks_mut(CHUNK)
        .zip(b.spare_capacity_mut()[..n].par_chunks_mut(CHUNK))
        .zip(c.spare_capacity_mut()[..n].par_chunks_mut(CHUNK))
        .enumerate()
        .for_each(|(k, ((ca, cb), cc))| {
            chunks.run(|| {
                for (i, ((sa, sb), sc)) in ca.iter_mut().zip(cb).zip(cc).enumerate() {
                    let (x, y, z) = f(k * CHUNK + i);
                    sa.write(x);
                    sb.write(y);
                    sc.write(z);
                }
            })
        });
    chunks.finished()?;
    // SAFETY: no chunk was skipped, so all n slots of each column were written (the types
    // are Copy: nothing to drop on the way).
    unsafe {
        a.set_len(n);
        b.set_len(n);
        c.set_len(n);
    }
    Ok((a, b, c))
}

/// The columns [`par_scatter3`] writes, shared by its threads.
struct Columns<A, B, C> {
    pointers: (*mut A, *mut B, *mut C),
    n: usize,
}

// SAFETY: the columns are written through these pointers only at distinct slots (the
// contract of `par_scatter3`), so sharing them between threads races on nothing.
unsafe impl<A: Send, B: Send, C: Send> Sync for Columns<A, B, C> {}

/// Where [`par_scatter3`]'s work stores elements' values (one per chunk of items: it
/// counts what it stores).
pub struct Scatter3<'a, A, B, C> {
    columns: &'a Columns<A, B, C>,
    puts: std::cell::Cell<usize>,
}

impl<A, B, C> Scatter3<'_, A, B, C> {
    /// Element `i`'s values.
    ///
    /// # Safety
    /// No other call, on any thread, puts element `i` during the same [`par_scatter3`].
    #[inline]
    pub unsafe fn put(&self, i: usize, (a, b, c): (A, B, C)) {
        let Columns { pointers, n } = self.columns;
        assert!(i < *n, "element {i} of {n}");
        // SAFETY: in bounds (just checked) of columns with room for n values, a slot no
        // one else writes or reads meanwhile (the caller's promise); what it held, if
        // anything, is Copy (nothing to drop).
        unsafe {
            pointers.0.add(i).write(a);
            pointers.1.add(i).write(b);
            pointers.2.add(i).write(c);
        }
        self.puts.set(self.puts.get() + 1);
    }
}

/// Three columns of `n` values each, filled by visiting `items` things in order rather
/// than the elements themselves: `f(item, out)` for every item, in parallel chunks
/// (progress and cancellation as [`par_fill`]), puts the values of the elements it
/// reaches ([`Scatter3::put`]); an element never put holds `fill`. (The topology's
/// per-vertex work goes through the faces so — `Topology::par_vertex_map3` — each vertex
/// done from one face, its ring's faces read near those just read however the vertices
/// are numbered.) With `reaches_all` the caller expects every element to be put: the
/// columns are then not filled first, unless fewer than `n` puts are counted (then they
/// are, and `f` runs again).
///
/// # Safety
/// `f` puts each element at most once over all items: no two items, and no item twice.
pub unsafe fn par_scatter3<A, B, C, F>(
    n: usize,
    fill: (A, B, C),
    reaches_all: bool,
    items: usize,
    stage: Stage,
    progress: &dyn Progress,
    f: F,
) -> Result<Columns3<A, B, C>, Cancelled>
where
    A: Send + Sync + Copy,
    B: Send + Sync + Copy,
    C: Send + Sync + Copy,
    F: Fn(usize, &Scatter3<'_, A, B, C>) + Sync,
{
    let (mut a, mut b, mut c): Columns3<A, B, C> = if reaches_all {
        (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        )
    } else {
        // Filled in parallel (a serial fill would fault in every page on one thread).
        (
            (0..n).into_par_iter().map(|_| fill.0).collect(),
            (0..n).into_par_iter().map(|_| fill.1).collect(),
            (0..n).into_par_iter().map(|_| fill.2).collect(),
        )
    };
    let columns = Columns {
        pointers: (a.as_mut_ptr(), b.as_mut_ptr(), c.as_mut_ptr()),
        n,
    };
    let chunks = Chunks::new(items, stage, progress);
    let puts: usize = (0..items.div_ceil(CHUNK))
        .into_par_iter()
        .map(|k| {
            let out = Scatter3 {
                columns: &columns,
                puts: std::cell::Cell::new(0),
            };
            chunks.run(|| {
                for item in k * CHUNK..((k + 1) * CHUNK).min(items) {
                    f(item, &out);
                }
            });
            out.puts.get()
        })
        .sum();
    chunks.finished()?;
    if reaches_all {
        if puts != n {
            // Some element was not reached after all: fill, and put again.
            debug_assert!(puts < n, "{puts} puts into {n} elements");
            // SAFETY: as the caller promised.
            return unsafe { par_scatter3(n, fill, false, items, stage, progress, f) };
        }
        // SAFETY: n puts at distinct elements (the caller's promise) of n: every slot was
        // written (the values are Copy: nothing to drop on the way).
        unsafe {
            a.set_len(n);
            b.set_len(n);
            c.set_len(n);
        }
    }
    Ok((a, b, c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// Cancels once `after` chunks have reported.
    struct CancelAfter {
        after: usize,
        reports: AtomicUsize,
    }
    impl Progress for CancelAfter {
        fn report(&self, _: Stage, _: f64) {
            self.reports.fetch_add(1, Ordering::Relaxed);
        }
        fn cancelled(&self) -> bool {
            self.reports.load(Ordering::Relaxed) >= self.after
        }
    }

    /// Every element is updated once with its own index; a cancelled update says so.
    #[test]
    fn updates_reach_every_element_once() {
        let n = 3 * CHUNK + 7;
        let mut values: Vec<u64> = (0..n as u64).collect();
        par_update(&mut values, Stage::Torsion, &Silent, |i, v| {
            *v = *v * 3 + i as u64
        })
        .unwrap();
        assert!(values.iter().enumerate().all(|(i, &v)| v == 4 * i as u64));
        let cancel = CancelAfter {
            after: 1,
            reports: AtomicUsize::new(0),
        };
        assert_eq!(
            par_update(&mut values, Stage::Torsion, &cancel, |_, v| *v += 1),
            Err(Cancelled)
        );
    }

    /// Every element put by the item that reaches it, the rest left as filled, over
    /// several chunks of items; a cancelled run gives nothing back.
    #[test]
    fn scatters_reach_their_elements() {
        let items = 2 * CHUNK + 5;
        let n = 3 * items;
        // Item i puts elements 3i + 2 and 3i + 1 (each once: the contract).
        let put = |i: usize, out: &Scatter3<'_, f64, u32, bool>| {
            for e in [3 * i + 2, 3 * i + 1] {
                // SAFETY: element e is put by item e / 3 only, once.
                unsafe { out.put(e, (e as f64, e as u32 ^ 5, true)) };
            }
        };
        let fill = (f64::NAN, 7, false);
        // Told, or not, that every element is reached (it is not): the same columns.
        for reaches_all in [false, true] {
            // SAFETY: `put` puts each element at most once.
            let (a, b, c) = unsafe {
                par_scatter3(n, fill, reaches_all, items, Stage::Curvature, &Silent, put)
            }
            .unwrap();
            for e in 0..n {
                if e % 3 == 0 {
                    assert!(a[e].is_nan() && b[e] == 7 && !c[e]);
                } else {
                    assert_eq!((a[e], b[e], c[e]), (e as f64, e as u32 ^ 5, true));
                }
            }
        }
        // Every element reached: no fill needed.
        let all = |i: usize, out: &Scatter3<'_, f64, u32, bool>| {
            for e in [3 * i + 2, 3 * i + 1, 3 * i] {
                // SAFETY: element e is put by item e / 3 only, once.
                unsafe { out.put(e, (e as f64, 0, true)) };
            }
        };
        // SAFETY: `all` puts each element once.
        let (a, _, c) =
            unsafe { par_scatter3(n, fill, true, items, Stage::Curvature, &Silent, all) }.unwrap();
        assert!((0..n).all(|e| a[e] == e as f64 && c[e]));
        let cancel = CancelAfter {
            after: 1,
            reports: AtomicUsize::new(0),
        };
        // SAFETY: as above.
        let cancelled =
            unsafe { par_scatter3(n, fill, false, items, Stage::Curvature, &cancel, put) };
        assert_eq!(cancelled.unwrap_err(), Cancelled);
    }

    /// The three columns are the serial map's, over several chunks and a partial last
    /// one; a cancelled map gives nothing back.
    #[test]
    fn three_columns_are_the_serial_maps() {
        let n = 5 * CHUNK + 123;
        let f = |i: usize| (i as f64 * 0.5, i as u32 ^ 0x5555, i.is_multiple_of(3));
        let (a, b, c) = par_map3(n, Stage::Curvature, &Silent, f).unwrap();
        let (sa, sb, sc): (Vec<_>, Vec<_>, Vec<_>) = (0..n).map(f).fold(
            (vec![], vec![], vec![]),
            |(mut a, mut b, mut c), (x, y, z)| {
                a.push(x);
                b.push(y);
                c.push(z);
                (a, b, c)
            },
        );
        assert_eq!((a, b, c), (sa, sb, sc));
        let (a, ..) = par_map3(0, Stage::Curvature, &Silent, f).unwrap();
        assert!(a.is_empty());
        let cancel = CancelAfter {
            after: 2,
            reports: AtomicUsize::new(0),
        };
        assert_eq!(
            par_map3(n, Stage::Curvature, &cancel, f).unwrap_err(),
            Cancelled
        );
    }
}
