//! Block-triangular structure of a square system: a perfect matching of equations to
//! unknowns, then the strongly connected components of "equation `i` uses the unknown matched
//! to equation `j`" (the Dulmage–Mendelsohn fine decomposition). Solved in order, each block is
//! a square system in its own unknowns once the earlier ones are substituted: the 6R
//! inverse-kinematics system falls apart into one 2x2 block and univariate ones.

use crate::multi::MultiPoly;

/// One block: its equations and unknowns (indices into the system).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Block {
    pub(crate) eqs: Vec<usize>,
    pub(crate) vars: Vec<usize>,
}

/// The blocks in solving order (each uses only unknowns of itself and earlier blocks), or
/// `None` when no perfect matching exists (structurally singular: some equations use fewer
/// unknowns than their number).
pub(crate) fn blocks<T: crate::Coeff>(polys: &[MultiPoly<T>]) -> Option<Vec<Block>> {
    let n = polys.len();
    let uses: Vec<Vec<usize>> = polys
        .iter()
        .map(|p| {
            (0..p.nvars())
                .filter(|&v| p.degree_in(v).unwrap_or(0) > 0)
                .collect()
        })
        .collect();
    // maximum matching by augmenting paths (Kuhn): var_of[eq], eq_of[var]
    let mut eq_of: Vec<Option<usize>> = vec![None; n];
    fn augment(
        e: usize,
        uses: &[Vec<usize>],
        seen: &mut [bool],
        eq_of: &mut [Option<usize>],
    ) -> bool {
        for &v in &uses[e] {
            if seen[v] {
                continue;
            }
            seen[v] = true;
            if eq_of[v].is_none_or(|e2| augment(e2, uses, seen, eq_of)) {
                eq_of[v] = Some(e);
                return true;
            }
        }
        false
    }
    for e in 0..n {
        let mut seen = vec![false; n];
        if !augment(e, &uses, &mut seen, &mut eq_of) {
            return None;
        }
    }
    let mut var_of = vec![0; n];
    for (v, e) in eq_of.iter().enumerate() {
        var_of[e.unwrap_or(0)] = v;
    }
    // edges e -> eq_of[v] for each unknown v that e uses; Tarjan's SCCs come out with every
    // component after the components it points to: the solving order
    let succ: Vec<Vec<usize>> = uses
        .iter()
        .map(|u| u.iter().filter_map(|&v| eq_of[v]).collect())
        .collect();
    let comps = tarjan(&succ);
    Some(
        comps
            .into_iter()
            .map(|mut eqs| {
                eqs.sort_unstable();
                let mut vars: Vec<usize> = eqs.iter().map(|&e| var_of[e]).collect();
                vars.sort_unstable();
                Block { eqs, vars }
            })
            .collect(),
    )
}

/// Strongly connected components (iterative Tarjan), in reverse topological order of the
/// condensation: a component is emitted after every component reachable from it.
fn tarjan(succ: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let n = succ.len();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut out = Vec::new();
    let mut counter = 0;
    for root in 0..n {
        if index[root] != usize::MAX {
            continue;
        }
        // call stack of (node, next successor position)
        let mut calls = vec![(root, 0usize)];
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (v, ref mut pos)) = calls.last_mut() {
            if *pos < succ[v].len() {
                let w = succ[v][*pos];
                *pos += 1;
                if index[w] == usize::MAX {
                    index[w] = counter;
                    low[w] = counter;
                    counter += 1;
                    stack.push(w);
                    on_stack[w] = true;
                    calls.push((w, 0));
                } else if on_stack[w] {
                    low[v] = low[v].min(index[w]);
                }
            } else {
                calls.pop();
                if let Some(&(parent, _)) = calls.last() {
                    low[parent] = low[parent].min(low[v]);
                }
                if low[v] == index[v] {
                    let mut comp = Vec::new();
                    while let Some(w) = stack.pop() {
                        on_stack[w] = false;
                        comp.push(w);
                        if w == v {
                            break;
                        }
                    }
                    out.push(comp);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    fn p(n: usize, vars: &[usize]) -> MultiPoly<f64> {
        let mut e = vec![0; n];
        for &v in vars {
            e[v] += 1;
        }
        MultiPoly::from_terms(n, vec![(e, 1.0), (vec![0; n], -1.0)]).unwrap()
    }
    #[test]
    fn triangular_structure_is_found_in_solving_order() {
        // f0(x0, x1), f1(x0, x1), f2(x0, x2), f3(x2, x3): blocks {0,1}, {2}, {3}
        let s = [
            p(4, &[0, 1]),
            p(4, &[0, 1, 1]),
            p(4, &[0, 2]),
            p(4, &[2, 3]),
        ];
        let b = blocks(&s).unwrap();
        assert_eq!(b.len(), 3);
        assert_eq!(
            b[0],
            Block {
                eqs: vec![0, 1],
                vars: vec![0, 1]
            }
        );
        assert_eq!(
            b[1],
            Block {
                eqs: vec![2],
                vars: vec![2]
            }
        );
        assert_eq!(
            b[2],
            Block {
                eqs: vec![3],
                vars: vec![3]
            }
        );
        // a dense system is one block
        let d = [p(2, &[0, 1]), p(2, &[0, 0, 1])];
        assert_eq!(blocks(&d).unwrap().len(), 1);
        // two equations in x0 only: no perfect matching
        let s = [p(2, &[0]), p(2, &[0, 0])];
        assert!(blocks(&s).is_none());
    }
}
