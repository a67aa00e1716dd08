//! The outline of a set of raster cells along their edges: rings of cell corners, the outer
//! ones counter-clockwise and the holes' clockwise, the largest first, collinear corners
//! dropped.

use std::collections::HashMap;

/// A cell corner (i, j): the lower-left corner of cell (i, j).
type Corner = (usize, usize);

/// The rings around `cells` (indices `i + j·nx` into an `nx` × `ny` raster).
pub(super) fn rings(cells: &[usize], nx: usize, ny: usize) -> Vec<Vec<Corner>> {
    let mut member = vec![false; nx * ny];
    for &c in cells {
        member[c] = true;
    }
    let has = |i: isize, j: isize| {
        i >= 0
            && j >= 0
            && (i as usize) < nx
            && (j as usize) < ny
            && member[i as usize + j as usize * nx]
    };
    // Every boundary edge, directed with the piece on its left.
    let mut from: HashMap<Corner, Vec<Corner>> = HashMap::new();
    let mut edge = |a: Corner, b: Corner| from.entry(a).or_default().push(b);
    for &c in cells {
        let (i, j) = (c % nx, c / nx);
        let (ii, jj) = (i as isize, j as isize);
        if !has(ii, jj - 1) {
            edge((i, j), (i + 1, j));
        }
        if !has(ii + 1, jj) {
            edge((i + 1, j), (i + 1, j + 1));
        }
        if !has(ii, jj + 1) {
            edge((i + 1, j + 1), (i, j + 1));
        }
        if !has(ii - 1, jj) {
            edge((i, j + 1), (i, j));
        }
    }
    let mut starts: Vec<Corner> = from.keys().copied().collect();
    starts.sort_unstable();
    let mut out = Vec::new();
    for start in starts {
        while let Some(next) = from.get_mut(&start).and_then(Vec::pop) {
            let mut ring = vec![start];
            let mut at = next;
            while at != start {
                ring.push(at);
                match from.get_mut(&at).and_then(Vec::pop) {
                    Some(n) => at = n,
                    None => break, // cannot happen: every corner has as many edges in as out
                }
            }
            out.push(simplified(ring));
        }
    }
    out.sort_by_key(|ring| std::cmp::Reverse(area2(ring).abs()));
    out
}

/// The ring without the corners where it runs straight on.
fn simplified(ring: Vec<Corner>) -> Vec<Corner> {
    let n = ring.len();
    (0..n)
        .filter(|&k| {
            let (a, b, c) = (ring[(k + n - 1) % n], ring[k], ring[(k + 1) % n]);
            let (ux, uy) = (b.0 as i64 - a.0 as i64, b.1 as i64 - a.1 as i64);
            let (vx, vy) = (c.0 as i64 - b.0 as i64, c.1 as i64 - b.1 as i64);
            ux * vy - uy * vx != 0
        })
        .map(|k| ring[k])
        .collect()
}

/// Twice the signed area of a ring (in cells; positive counter-clockwise).
pub(super) fn area2(ring: &[Corner]) -> i64 {
    let n = ring.len();
    (0..n)
        .map(|k| {
            let (a, b) = (ring[k], ring[(k + 1) % n]);
            a.0 as i64 * b.1 as i64 - b.0 as i64 * a.1 as i64
        })
        .sum()
}
