//! A polygon region's passes in zigzag order: a pass line crossing a keep-out has several
//! stretches (passes), and the zigzag can only step between passes of neighbouring columns
//! that it can reach inside the region. The passes of one direction group (in travel
//! order, column by column) are chained: each pass continues the open chain of the column
//! before that steps to it with the longest overlap (of equal ones the chain started last),
//! or starts a chain of its own; every
//! chain becomes a sub-path (its own zigzag, entered by an air move).

/// The chains of `group` (pass indices in travel order; passes of one column have equal
/// `c_of`), in the order they start; `interval_of` a pass's workable interval, `steps_to`
/// whether the zigzag may step from one pass to another.
pub(crate) fn chains(
    group: &[usize],
    c_of: impl Fn(usize) -> f64,
    interval_of: impl Fn(usize) -> Option<(f64, f64)>,
    steps_to: impl Fn(usize, usize) -> bool,
) -> Vec<Vec<usize>> {
    let overlap = |a: usize, b: usize| match (interval_of(a), interval_of(b)) {
        (Some((a0, a1)), Some((b0, b1))) => a1.min(b1) - a0.max(b0),
        _ => f64::NEG_INFINITY,
    };
    let mut chains: Vec<Vec<usize>> = Vec::new();
    // Chains ending in the previous column.
    let mut open: Vec<usize> = Vec::new();
    let mut i = 0;
    while i < group.len() {
        let c = c_of(group[i]);
        let mut column: Vec<usize> = group[i..]
            .iter()
            .copied()
            .take_while(|&k| c_of(k) == c)
            .collect();
        i += column.len();
        // Lowest stretch first, whichever way the group runs.
        column.sort_by(|&a, &b| {
            let lo = |k: usize| interval_of(k).map_or(f64::INFINITY, |v| v.0);
            lo(a).total_cmp(&lo(b))
        });
        let mut next_open = Vec::new();
        for k in column {
            let best = open
                .iter()
                .copied()
                .filter(|&ch| !next_open.contains(&ch))
                .filter(|&ch| chains[ch].last().is_some_and(|&last| steps_to(last, k)))
                .max_by(|&x, &y| {
                    let ov = |ch: usize| {
                        chains[ch]
                            .last()
                            .map_or(f64::NEG_INFINITY, |&l| overlap(l, k))
                    };
                    ov(x).total_cmp(&ov(y))
                });
            match best {
                Some(ch) => {
                    chains[ch].push(k);
                    next_open.push(ch);
                }
                None => {
                    chains.push(vec![k]);
                    next_open.push(chains.len() - 1);
                }
            }
        }
        open = next_open;
    }
    chains
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_window_in_the_middle_makes_two_chains() {
        // Columns 0..5; columns 2 and 3 cross a window: a stretch below and one above.
        // (pass, column, interval)
        let passes: Vec<(f64, (f64, f64))> = vec![
            (0.0, (0.0, 2.0)),
            (1.0, (0.0, 2.0)),
            (2.0, (0.0, 0.5)),
            (2.0, (1.5, 2.0)),
            (3.0, (0.0, 0.5)),
            (3.0, (1.5, 2.0)),
            (4.0, (0.0, 2.0)),
        ];
        let overlaps = |a: usize, b: usize| {
            let ((_, x), (_, y)) = (passes[a], passes[b]);
            x.1.min(y.1) >= x.0.max(y.0)
        };
        let group: Vec<usize> = (0..passes.len()).collect();
        let out = chains(&group, |k| passes[k].0, |k| Some(passes[k].1), overlaps);
        // Column 4 overlaps both stretches equally: the chain started last takes it.
        assert_eq!(out, vec![vec![0, 1, 2, 4], vec![3, 5, 6]]);
        // The other way round (a centre-out group's left half): the same split.
        let back: Vec<usize> = group.iter().rev().copied().collect();
        let out = chains(&back, |k| passes[k].0, |k| Some(passes[k].1), overlaps);
        assert_eq!(out, vec![vec![6, 4, 2], vec![5, 3, 1, 0]]);
    }

    #[test]
    fn one_stretch_per_column_is_one_chain() {
        let group = [0, 1, 2, 3];
        let out = chains(&group, |k| k as f64, |_| Some((0.0, 1.0)), |_, _| true);
        assert_eq!(out, vec![vec![0, 1, 2, 3]]);
    }
}
