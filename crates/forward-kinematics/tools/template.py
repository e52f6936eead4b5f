"""Finds the elimination templates of src/elimination.rs and writes src/templates/*.rs.

    pip install python-flint                        # 0.9.0 wrote the shipped files
    python3 tools/template.py                       # src/templates/general.rs; ~2-3 min
    python3 tools/template.py --planar-platform     # src/templates/planar_platform.rs
    python3 tools/template.py --planar-both         # src/templates/planar_both.rs
    python3 tools/template.py [--planar-...] OUT    # write OUT instead (to compare)

Run from crates/forward-kinematics (or anywhere: the default output is found from this file).

`--planar-platform` makes the instance's platform points planar (b_i = (x, y, 0)): the common
design, for which the general template's elimination is singular (its products have rank
relations that generic data do not), so it gets a template of its own; `--planar-both` makes
the base planar too (a_i = (x, y, 0)), the most common design, for which the planar-platform
template is singular in turn. (A planar base alone is generic enough for the general template.)

Everything is exact, over the prime field F_p (p = 30011), on a random instance of the FK
equations with a planted root (a generic instance: a template that works for it works for almost
every instance over Q, and numerically for almost every real platform):

    f0 = u² + v² + w² − l1²
    fi = 2 t·(R~ b_i − N a_i) + N (|a_i|² + |b_i|² + l1² − l_i²) − 2 a_i·R~ b_i,   i = 1..5

with R~ = N R the rotation of the quaternion (1, a, b, c) times N = 1 + a² + b² + c², t = (u, v, w).

1. Rows: every product m·f_i whose bidegree (rotation, translation) is at most (4, 3).
2. Basis (action variable a): the fixpoint of Byröd et al. (2009) — start from the permissible
   monomials P (those m with a·m among the columns), eliminate in the order [E | R | P]
   (R = a·P minus P; graded order, highest degree first) and remove from P every m whose a·m is a
   non-pivot column of R, until every column of R is a pivot; the basis B is the set of non-pivot
   columns of P (50 monomials; the affine system has 40 roots, so 10 eigenpairs are spurious).
3. Reduction: with R = a·B minus B fixed, every row whose removal keeps
   rank([M_E | M_R]) − rank(M_E) = |R| is removed (highest multiplier degree first, batches of 16
   with bisection).
4. Columns of E that are combinations of the other E columns (non-pivots of M_E) are listed as
   redundant: the solver drops them, which makes [M_E | M_R] square.

The exact affine root count 40 of this system was checked with Singular over the same field
(std then vdim of the six equations of one instance).
"""

import itertools
import os
import random
import sys
import time

import flint

P = 30011
NV = 6  # a, b, c, u, v, w
KQ, KT, ACTION = 4, 3, 0
BOTH = "--planar-both" in sys.argv
PLANAR = "--planar-platform" in sys.argv or BOTH
FLAG = "--planar-both" if BOTH else "--planar-platform" if PLANAR else ""
ARGS = [a for a in sys.argv[1:] if not a.startswith("--")]
OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src", "templates",
                   {"": "general.rs", "--planar-platform": "planar_platform.rs",
                    "--planar-both": "planar_both.rs"}[FLAG])


def inv(x):
    return pow(int(x) % P, P - 2, P)


def add(p, q, s=1):
    r = dict(p)
    for e, c in q.items():
        r[e] = (r.get(e, 0) + s * c) % P
    return {e: c for e, c in r.items() if c}


def mul(p, q):
    r = {}
    for e1, c1 in p.items():
        for e2, c2 in q.items():
            e = tuple(x + y for x, y in zip(e1, e2))
            r[e] = (r.get(e, 0) + c1 * c2) % P
    return {e: c for e, c in r.items() if c}


def scale(p, s):
    return {e: (c * s) % P for e, c in p.items() if (c * s) % P}


def total(ps):
    r = {}
    for p in ps:
        r = add(r, p)
    return r


def const(c):
    return {(0,) * NV: c % P} if c % P else {}


def var(i):
    return {tuple(int(j == i) for j in range(NV)): 1}


def evaluate(p, x):
    s = 0
    for e, c in p.items():
        t = c
        for xi, ei in zip(x, e):
            t = t * pow(xi, ei, P) % P
        s = (s + t) % P
    return s


def system(rng):
    """The six equations of a random instance with a planted root."""
    a, b, c, u, v, w = [var(i) for i in range(NV)]
    one = const(1)

    def prod(*xs):
        r = one
        for x in xs:
            r = mul(r, x)
        return r

    two = lambda p: scale(p, 2)
    rt = [
        [total([one, prod(a, a), scale(prod(b, b), -1), scale(prod(c, c), -1)]),
         two(add(prod(a, b), c, -1)), two(add(prod(a, c), b))],
        [two(add(prod(a, b), c)),
         total([one, scale(prod(a, a), -1), prod(b, b), scale(prod(c, c), -1)]),
         two(add(prod(b, c), a, -1))],
        [two(add(prod(a, c), b, -1)), two(add(prod(b, c), a)),
         total([one, scale(prod(a, a), -1), scale(prod(b, b), -1), prod(c, c)])],
    ]
    n = total([one, prod(a, a), prod(b, b), prod(c, c)])
    base = [[0, 0, 0]] + [[rng.randrange(P) for _ in range(3)] for _ in range(5)]
    plat = [[0, 0, 0]] + [[rng.randrange(P) for _ in range(3)] for _ in range(5)]
    if PLANAR:
        for p_ in plat:
            p_[2] = 0
    if BOTH:
        for p_ in base:
            p_[2] = 0
    root = [rng.randrange(P) for _ in range(NV)]
    ninv = inv(evaluate(n, root))
    rv = [[evaluate(rt[i][j], root) * ninv % P for j in range(3)] for i in range(3)]
    l2 = []
    for i in range(6):
        d = [(sum(rv[r][k] * plat[i][k] for k in range(3)) + root[3 + r] - base[i][r]) % P
             for r in range(3)]
        l2.append(sum(x * x for x in d) % P)
    t = [u, v, w]
    eqs = [add(total([prod(u, u), prod(v, v), prod(w, w)]), const(l2[0]), -1)]
    for i in range(1, 6):
        rb = [total([scale(rt[r][k], plat[i][k]) for k in range(3)]) for r in range(3)]
        lin = total([mul(t[r], add(rb[r], scale(n, base[i][r]), -1)) for r in range(3)])
        c0 = (sum(x * x for x in plat[i]) + sum(x * x for x in base[i]) + l2[0] - l2[i]) % P
        g = add(scale(n, c0), scale(total([scale(rb[r], base[i][r]) for r in range(3)]), 2), -1)
        eqs.append(add(scale(lin, 2), g))
    assert all(evaluate(f, root) == 0 for f in eqs)
    return eqs


def multipliers(kq, kt):
    out = []
    for dq in range(kq + 1):
        for cq in itertools.combinations_with_replacement(range(3), dq):
            for dt in range(kt + 1):
                for ct in itertools.combinations_with_replacement(range(3, 6), dt):
                    e = [0] * NV
                    for i in cq + ct:
                        e[i] += 1
                    out.append(tuple(e))
    return out


def key(m):
    return (-sum(m), m)


def times_action(m):
    return tuple(m[i] + (i == ACTION) for i in range(NV))


def pivots(rows, sel, order):
    idx = {m: i for i, m in enumerate(order)}
    mat = flint.nmod_mat(len(sel), len(order), P)
    for i, j in enumerate(sel):
        for e, c in rows[j].items():
            if e in idx:
                mat[i, idx[e]] = c
    rr, rank = mat.rref()
    found = set()
    for i in range(rank):
        for j in range(len(order)):
            if int(rr[i, j]) != 0:
                found.add(j)
                break
    return found


def main():
    t0 = time.time()
    eqs = system(random.Random(1))
    rows, tags = [], []
    for fi, f in enumerate(eqs):
        dq = max(sum(e[:3]) for e in f)
        dt = max(sum(e[3:]) for e in f)
        for m in multipliers(KQ - dq, KT - dt):
            rows.append({tuple(x + y for x, y in zip(e, m)): c for e, c in f.items()})
            tags.append((fi, m))
    used = set().union(*rows)
    perm = {m for m in used if times_action(m) in used}
    while True:
        red = sorted({times_action(m) for m in perm} - perm, key=key)
        elim = sorted(used - perm - set(red), key=key)
        plist = sorted(perm, key=key)
        order = elim + red + plist
        piv = pivots(rows, range(len(rows)), order)
        index = {m: i for i, m in enumerate(order)}
        bad = {r for r in red if index[r] not in piv}
        if not bad:
            break
        perm = {m for m in perm if times_action(m) not in bad}
    basis = [m for j, m in enumerate(plist) if len(elim) + len(red) + j not in piv]
    bset = set(basis)
    red = sorted({times_action(b) for b in basis} - bset, key=key)
    rset = set(red)
    print(f"{len(rows)} rows, basis {len(basis)}, reducible {len(red)}", flush=True)

    def reduces(sel):
        cols = set().union(*(rows[j] for j in sel))
        if not rset <= cols:
            return False
        el = sorted(cols - rset - bset)
        ei = {m: i for i, m in enumerate(el)}
        ri = {m: len(el) + i for i, m in enumerate(red)}
        me = flint.nmod_mat(len(sel), len(el), P)
        mer = flint.nmod_mat(len(sel), len(el) + len(red), P)
        for i, j in enumerate(sel):
            for e, c in rows[j].items():
                if e in ei:
                    me[i, ei[e]] = c
                    mer[i, ei[e]] = c
                elif e in ri:
                    mer[i, ri[e]] = c
        return mer.rank() - me.rank() == len(red)

    sel = list(range(len(rows)))
    assert reduces(sel)

    def remove(cands):
        nonlocal sel
        drop = set(cands)
        trial = [j for j in sel if j not in drop]
        if reduces(trial):
            sel = trial
            return
        if len(cands) > 1:
            h = len(cands) // 2
            remove(cands[:h])
            remove(cands[h:])

    order = sorted(sel, key=lambda j: (-sum(tags[j][1]), -tags[j][0], tags[j][1]))
    for i in range(0, len(order), 16):
        remove(order[i:i + 16])
    cols = set().union(*(rows[j] for j in sel))
    elim = sorted(cols - rset - bset, key=key)
    piv = pivots(rows, sel, elim)
    redundant = [elim[j] for j in range(len(elim)) if j not in piv]
    print(f"reduced: {len(sel)} rows, {len(elim)} eliminated ({len(elim) - len(redundant)} kept), "
          f"{len(red)} reducible, {len(basis)} basis; {time.time() - t0:.0f} s", flush=True)

    # supports: the monomials of the equations (a union over instances, in case a coefficient
    # vanished by chance)
    sup = [set() for _ in range(6)]
    for seed in range(100, 105):
        for i, f in enumerate(system(random.Random(seed))):
            sup[i] |= set(f)
    assert all(sup[i] == sup[1] for i in range(1, 6))
    skey = lambda m: (sum(m), tuple(-x for x in m))
    s0, s1 = sorted(sup[0], key=skey), sorted(sup[1], key=skey)
    fmt = lambda m: "[" + ", ".join(str(x) for x in m) + "]"
    kept = sorted((tags[j] for j in sel), key=lambda r: (r[0], sum(r[1]), [-x for x in r[1]]))
    out = [
        "//! The elimination template of `elimination.rs`"
        + (" for planar base and platform (`a_i = (x, y, 0)`, `b_i = (x, y, 0)`)" if BOTH
           else " for a planar platform (`b_i = (x, y, 0)`)" if PLANAR else "")
        + ", written by `tools/template.py`" + (" " + FLAG if FLAG else "")
        + " (do not edit).\n",
        "//! Exponents are of `(a, b, c, u, v, w)`; equation 0 is leg 1, equations 1..5 legs"
        " 2..6.\n\n",
        f"/// Monomials of `f₀ = u² + v² + w² − ℓ₁²`.\n"
        f"pub(crate) const SUPPORT_QUADRIC: [[u8; 6]; {len(s0)}] = "
        f"[{', '.join(fmt(m) for m in s0)}];\n",
        f"/// Monomials of each `fᵢ`, i = 1..5.\npub(crate) const SUPPORT_CUBIC: [[u8; 6]; {len(s1)}]"
        " = [\n" + "".join(f"    {fmt(m)},\n" for m in s1) + "];\n",
        f"/// Products `m·fᵢ` of the template: (i, m).\n"
        f"pub(crate) const ROWS: [(u8, [u8; 6]); {len(kept)}] = [\n"
        + "".join(f"    ({i}, {fmt(m)}),\n" for i, m in kept) + "];\n",
        f"/// Basis of the action matrix.\npub(crate) const BASIS: [[u8; 6]; {len(basis)}] = [\n"
        + "".join(f"    {fmt(m)},\n" for m in basis) + "];\n",
        "/// Eliminated monomials whose columns are combinations of the others (dropped).\n"
        f"pub(crate) const REDUNDANT: [[u8; 6]; {len(redundant)}] = [\n"
        + "".join(f"    {fmt(m)},\n" for m in redundant) + "];\n",
        f"/// Action variable (index into `(a, b, c, u, v, w)`).\n"
        f"pub(crate) const ACTION: usize = {ACTION};\n",
    ]
    target = ARGS[0] if ARGS else OUT
    with open(target, "w") as fh:
        fh.write("".join(out))
    print(f"wrote {target}")


if __name__ == "__main__":
    main()
