#!/usr/bin/env python3
"""The correctness corpus of bezoutian: systems as files, with Singular's counts beside them.

Usage (from the repository root):

    python3 crates/bezoutian/peers/corpus.py generate   # (re)writes the generated systems
    python3 crates/bezoutian/peers/corpus.py counts     # runs Singular, writes counts.json
    python3 crates/bezoutian/peers/corpus.py fresh      # other seeds: Singular vs bezoutian

`generate` writes crates/bezoutian/tests/corpus/NAME.txt for every system defined below (the
hand-written ones and the seeded families: random linear systems, dense quadrics and cubics,
Katsura, cyclic, cbms, 6R inverse kinematics, Wilkinson's polynomials, ...). `counts` runs
Singular (Debian package `singular`) on every file and writes
crates/bezoutian/tests/corpus/counts.json: for each system its status ("isolated",
"none" or "positive_dimensional") and, for its isolated solutions, the number with
multiplicity, the number of distinct points, the number of distinct real points and the
number of real points with multiplicity. CI does not need Singular: the test
`tests/corpus.rs` solves every file with default options and compares with the stored counts
(and checks every returned root by its residual).

How Singular counts (exact arithmetic over Q, the decimals of the files read exactly):
`std(i)` = 1 means no solution; `dim(std(i))` = 0: `vdim(std(i))` roots with multiplicity,
and the points with their multiplicities from `solve.lib` (`solve(std(i), 30, 1)`, 30
digits; a point is real when |Im| <= 1e-10 max(1, |x|)). When that does not add up (solve.lib
fails on some multiple roots) or the dimension is positive: the isolated points are the
0-dimensional primary components `Q` of `primdecGTZ` whose prime `P` contains no other
associated prime, every point of `P` (solved without multiplicities) of multiplicity
`vdim(Q) / vdim(P)`. The script checks that the multiplicities add up to `vdim`, and, up to
27 roots, that the number of distinct real points equals `nrRootsDeterm`'s (rootsmr.lib:
Hermite's quadratic form, exact).
"""

import json
import os
import random
import subprocess
import sys
import tempfile
from fractions import Fraction

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from peers import parse_system, singular_output  # noqa: E402

CORPUS = os.path.abspath(os.path.join(HERE, "..", "tests", "corpus"))


def fmt_coef(c, first):
    """A rational coefficient as text the parsers read (exact decimal or n/d)."""
    c = Fraction(c)
    sign = "-" if c < 0 else ("" if first else "+")
    a = abs(c)
    s = str(a.numerator) if a.denominator == 1 else f"{a.numerator}/{a.denominator}"
    return sign, s


def poly_text(terms, names):
    """terms: list of (coefficient, exponent tuple)."""
    out = []
    for c, e in terms:
        if c == 0:
            continue
        sign, s = fmt_coef(c, not out)
        mon = "*".join(f"{names[i]}^{k}" if k > 1 else names[i] for i, k in enumerate(e) if k > 0)
        if mon:
            body = mon if s == "1" else f"{s}*{mon}"
        else:
            body = s
        out.append(f"{sign}{body}" if not out else f" {sign} {body}")
    return "".join(out) or "0"


def monomials(n, d):
    if n == 0:
        yield ()
        return
    for k in range(d, -1, -1):
        for rest in monomials(n - 1, d - k):
            yield (k,) + rest


def det_frac(m):
    m = [row[:] for row in m]
    n = len(m)
    d = Fraction(1)
    for c in range(n):
        p = next((r for r in range(c, n) if m[r][c] != 0), None)
        if p is None:
            return Fraction(0)
        if p != c:
            m[c], m[p] = m[p], m[c]
            d = -d
        d *= m[c][c]
        for r in range(c + 1, n):
            f = m[r][c] / m[c][c]
            for k in range(c, n):
                m[r][k] -= f * m[c][k]
    return d


def linear(n, seed):
    rng = random.Random(1000 * n + seed)
    names = [f"x{i + 1}" for i in range(n)]
    while True:
        a = [[Fraction(rng.randint(-9, 9)) for _ in range(n)] for _ in range(n)]
        if det_frac(a) != 0:
            break
    b = [Fraction(rng.randint(-9, 9)) for _ in range(n)]
    lines = []
    for i in range(n):
        t = [(a[i][j], tuple(1 if k == j else 0 for k in range(n))) for j in range(n)]
        t.append((b[i], (0,) * n))
        lines.append(poly_text(t, names))
    return f"random linear system, {n} variables, seed {seed}, integer coefficients in -9..9 (one real solution)", lines


def dense(n, d, seed, scale=9):
    rng = random.Random(77 * n + 7 * d + seed)
    names = ["x", "y", "z", "w", "v", "s"][:n] if n <= 6 else [f"x{i + 1}" for i in range(n)]
    lines = []
    for _ in range(n):
        t = [(Fraction(rng.randint(-scale, scale)), e) for e in monomials(n, d)]
        lines.append(poly_text(t, names))
    return f"{n} dense polynomials of degree {d}, integer coefficients in -{scale}..{scale}, seed {seed} (Bezout {d ** n})", lines


def katsura(n):
    names = [f"u{i}" for i in range(n + 1)]
    m = n + 1

    def u(k):
        k = abs(k)
        return k if k <= n else None

    lines = []
    # sum_{l=-n}^{n} u_l - 1
    t = {}
    for l in range(-n, n + 1):
        e = [0] * m
        e[u(l)] += 1
        t[tuple(e)] = t.get(tuple(e), 0) + 1
    t[(0,) * m] = t.get((0,) * m, 0) - 1
    lines.append(poly_text([(c, e) for e, c in sorted(t.items(), reverse=True)], names))
    for mm in range(n):
        t = {}
        for l in range(-n, n + 1):
            a, b = u(l), u(mm - l)
            if a is None or b is None:
                continue
            e = [0] * m
            e[a] += 1
            e[b] += 1
            t[tuple(e)] = t.get(tuple(e), 0) + 1
        e = [0] * m
        e[mm] += 1
        t[tuple(e)] = t.get(tuple(e), 0) - 1
        lines.append(poly_text([(c, e) for e, c in sorted(t.items(), reverse=True)], names))
    return f"Katsura-{n}: {n + 1} variables (2^{n} = {2 ** n} solutions)", lines


def cyclic(n):
    names = [f"z{i}" for i in range(n)]
    lines = []
    for k in range(1, n):
        t = []
        for i in range(n):
            e = [0] * n
            for j in range(k):
                e[(i + j) % n] += 1
            t.append((Fraction(1), tuple(e)))
        lines.append(poly_text(t, names))
    lines.append(poly_text([(Fraction(1), (1,) * n), (Fraction(-1), (0,) * n)], names))
    return f"cyclic-{n} roots", lines


def wilkinson(n):
    c = [Fraction(1)]
    for r in range(1, n + 1):
        nc = [Fraction(0)] * (len(c) + 1)
        for i, a in enumerate(c):
            nc[i + 1] += a
            nc[i] -= a * r
        c = nc
    t = [(c[k], (k,)) for k in range(n, -1, -1)]
    return f"Wilkinson's polynomial (x - 1)(x - 2)...(x - {n}), expanded (all {n} roots real)", [poly_text(t, ["x"])]


def ipp_random(seed):
    """The 6R inverse-position system's monomial structure (ipp) with random coefficients."""
    rng = random.Random(600 + seed)
    r = lambda: Fraction(rng.randint(-9999, 9999), 10000)
    names = [f"x{i}" for i in range(1, 9)]
    v = lambda *ks: tuple(sum(1 for k in ks if k == i) for i in range(1, 9))
    lines = [
        poly_text([(r(), v(1, 3)), (r(), v(2, 3)), (r(), v(1)), (r(), v(2)), (r(), v(4)), (1, v(7)), (r(), v())], names),
        poly_text([(r(), v(1, 3)), (r(), v(2, 3)), (r(), v(1)), (r(), v(2)), (r(), v(4)), (r(), v())], names),
        poly_text([(1, v(6, 8)), (r(), v(1)), (r(), v(2))], names),
        poly_text([(r(), v(1)), (r(), v(2)), (r(), v())], names),
        poly_text([(1, v(1, 1)), (1, v(2, 2)), (-1, v())], names),
        poly_text([(1, v(3, 3)), (1, v(4, 4)), (-1, v())], names),
        poly_text([(1, v(5, 5)), (1, v(6, 6)), (-1, v())], names),
        poly_text([(1, v(7, 7)), (1, v(8, 8)), (-1, v())], names),
    ]
    return f"6R inverse position (ipp) structure, random coefficients, seed {seed}", lines


HAND = {
    "linear_2_basic": ("x + y - 2 = 0, x - y - 1 = 0 (issue 24: 0 roots before)", ["x + y - 2", "x - y - 1"]),
    "linear_3_sparse": ("a sparse linear system (one solution)", ["x - 2*z + 1", "y + 3", "z - x + y"]),
    "linear_inconsistent": ("parallel planes: no solution", ["x + y + z - 1", "x + y + z - 2", "x - y"]),
    "linear_dependent": ("a line of solutions (rank 2 in 3 variables)", ["x + y + z - 1", "2*x + 2*y + 2*z - 2", "x - y"]),
    "lines_parallel": ("parallel lines: no solution (they meet at infinity)", ["x + 2*y - 1", "2*x + 4*y - 3"]),
    "large_roots_1e4": ("circle and ellipse with 4 real roots of size 1e4 (issue 24)",
                        ["(x-10000)^2/100000000 + (y-20000)^2/100000000 - 1", "x^2/400000000 + 2*y^2/100000000 - 9"]),
    "large_roots_1e6": ("roots of size 1e6 with coefficients 1e-12 (issue 24)",
                        ["0.000000000001*x^2 + 0.000000000001*y^2 - 2", "0.000000000001*x^2 + 0.000000000004*y^2 - 5"]),
    "large_roots_parabola": ("a circle of radius 1.4e6 and a parabola",
                             ["0.000000000001*x^2 + 0.000000000001*y^2 - 2", "0.000000000001*x^2 - y + 0.5"]),
    "small_roots_1e-4": ("roots of size 1e-4", ["x^2 + y^2 - 0.00000002", "x^2 + 4*y^2 - 0.00000005"]),
    "mixed_magnitudes": ("roots at x = 1e-4 and x = 1e4 in one system",
                         ["(x - 0.0001)*(x - 10000)", "(y - x)*(y - 3)"]),
    "concentric_circles": ("two concentric circles: no finite solution (issue 24: eigensolver error before)",
                           ["x^2 + y^2 - 1", "x^2 + y^2 - 4"]),
    "hyperbolas_no_solution": ("x y = 1, x y = 2: no solution, both roots at infinity", ["x*y - 1", "x*y - 2"]),
    "spheres_no_solution": ("two concentric spheres and a plane: no solution",
                            ["x^2 + y^2 + z^2 - 1", "x^2 + y^2 + z^2 - 4", "x + y - z"]),
    "cubic_no_solution": ("x y z = 1, x y z = 2, x + y + z = 1: no solution", ["x*y*z - 1", "x*y*z - 2", "x + y + z - 1"]),
    "roots_at_infinity": ("2 finite roots of Bezout 4 (two at infinity)", ["x*y - 1", "x*y + x + y - 5"]),
    "roots_at_infinity_3": ("a system with roots at infinity in 3 variables",
                            ["x*y - z", "x*z - 2*y + 1", "y*z + x - 3"]),
    "close_roots_1e-5": ("two simple roots 1e-5 apart (issue 24: merged before)", ["(x - 1)*(x - 1.00001)", "y - x"]),
    "close_roots_circles": ("two circles nearly tangent: two real roots 2e-5 apart",
                            ["x^2 + y^2 - 1", "(x - 1.9999999999)^2 + y^2 - 1"]),
    "close_roots_1e-6_3d": ("two simple roots 1e-6 apart in 3 variables",
                            ["(x + y - 2)*(x + y - 2.000001)", "y - 2*z", "x*z - 1 + y"]),
    "close_roots_large": ("simple roots 0.01 apart at 1000", ["(x - 1000)*(x - 1000.01)", "(y + x)*(y - 2)"]),
    "double_root_tangent": ("a circle and its tangent: one double root", ["x^2 + y^2 - 2", "x + y - 2"]),
    "double_root_parabola": ("a parabola and its tangent at (1, 1)", ["y - x^2", "y - 2*x + 1"]),
    "triple_root": ("y = x^3 and y = 0 after a rotation: a triple root", ["(x+y) - (x-y)^3", "x + y"]),
    "cusp_cluster": ("a cusp met by a line through it, shifted: a 3-fold root and others",
                     ["(y - 2)^2 - (x - 1)^3", "y - 2 - 2*(x - 1)*(x - 3)"]),
    "fourfold_origin": ("x^2 = 0, y^2 = 0 mixed: the origin 4-fold", ["x^2 + x*y", "y^2 - 2*x*y"]),
    "cbms1": ("cbms1: x^3 = yz, y^3 = xz, z^3 = xy (the origin 11-fold)", ["x^3 - y*z", "y^3 - x*z", "z^3 - x*y"]),
    "cbms2": ("cbms2 (the origin 8-fold)", ["x^3 - 3*x^2*y + 3*x*y^2 - y^3 - z^2",
                                           "z^3 - 3*z^2*x + 3*z*x^2 - x^3 - y^2",
                                           "y^3 - 3*y^2*z + 3*y*z^2 - z^3 - x^2"]),
    "line_plus_point": ("the line x = 0 and the isolated point (1, 2) (issue 24: point lost before)",
                        ["x*(x - 1)", "x*(y - 2)"]),
    "plane_plus_point": ("the plane x = 0 and the isolated point (1, 2, 3)",
                         ["x*(x - 1)", "x*(y - 2)", "x*(z - 3)"]),
    "line_plus_points": ("the line x = y and two isolated points",
                         ["(x - y)*(x^2 - 4)", "(x - y)*(y + x - 1)*(y - 3)"]),
    "curve_plus_point_3d": ("a conic in the plane z = 0 and the isolated point (1, 1, 1)",
                            ["z*(x - 1)", "z*(y - 1)", "z*(z - 1) + (1 - z)*(x^2 + y^2 - 4)"]),
    "ipp": ("the 6R inverse position problem (Tsai-Morgan ipp, 16 solutions)", [
        "0.004731*x1*x3 - 0.3578*x2*x3 - 0.1238*x1 - 0.001637*x2 - 0.9338*x4 + x7 - 0.3571",
        "0.2238*x1*x3 + 0.7623*x2*x3 + 0.2638*x1 - 0.07745*x2 - 0.6734*x4 - 0.6022",
        "x6*x8 + 0.3578*x1 + 0.004731*x2",
        "-0.7623*x1 + 0.2238*x2 + 0.3461",
        "x1^2 + x2^2 - 1",
        "x3^2 + x4^2 - 1",
        "x5^2 + x6^2 - 1",
        "x7^2 + x8^2 - 1"]),
    "conics": ("two conics: x^2 + y^2 = 5, x y = 2 (4 real roots)", ["x^2 + y^2 - 5", "x*y - 2"]),
    "complex_only": ("x^2 + y^2 = -4, x y = 1: four roots, none real", ["x^2 + y^2 + 4", "x*y - 1"]),
    "stage1": ("docs/method.md stage 1: two bidegree-(2,2) curves (the origin 4-fold, cyclic points)", [
        "0.390000*t1^2 - 0.240000*t2^2 - 0.210000*t1^2*t2^2 - 0.360000*t1*t2",
        "1.710000*t1^2 + 0.790400*t2^2 + 0.524400*t1^2*t2^2 - 1.976000*t1*t2"]),
    "univariate_quartic": ("one variable: x^4 - 10 x^2 + 9", ["x^4 - 10*x^2 + 9"]),
}


def generated():
    out = {}
    for n in (2, 3, 4, 6, 10, 15):
        for seed in (1, 2, 3):
            out[f"linear_{n}_s{seed}"] = linear(n, seed)
    for n, d, seeds in ((2, 2, (1, 2)), (3, 2, (1, 2)), (4, 2, (1,)), (5, 2, (1,)), (2, 3, (1, 2)), (3, 3, (1,)), (2, 5, (1,))):
        for s in seeds:
            out[f"dense_{n}x{d}_s{s}"] = dense(n, d, s)
    for n in (3, 4, 5):
        out[f"katsura{n}"] = katsura(n)
    for n in (3, 4, 5):
        out[f"cyclic{n}"] = cyclic(n)
    for n in (12, 14, 16, 20):
        out[f"wilkinson{n}"] = wilkinson(n)
    for s in (1, 2):
        out[f"ipp_random_s{s}"] = ipp_random(s)
    return out


def all_systems():
    d = dict(HAND)
    d.update(generated())
    return d


def generate():
    os.makedirs(CORPUS, exist_ok=True)
    for name, (comment, lines) in sorted(all_systems().items()):
        with open(os.path.join(CORPUS, name + ".txt"), "w") as f:
            f.write(f"# {comment}\n")
            for l in lines:
                f.write(l + "\n")
    print(f"wrote {len(all_systems())} systems to {CORPUS}")


HEAD = r"""
LIB "primdec.lib";
LIB "rootsmr.lib";
LIB "solve.lib";
option(noredefine);
ring r = 0, ({ring}), dp;
ideal i =
  {ideal};
ideal j = std(i);
if (size(j) == 1 && deg(j[1]) == 0) {{ print("STATUS none"); quit; }}
int d = dim(j);
int k; int a; int b; int c;
"""

# print the points of the 0-dimensional ideal `q` (a standard basis) with multiplicity `m`
# (or the multiplicities solve.lib finds when `m` is 0)
POINTS = r"""
  def S = solve(q, 30, {flag}, "nodisplay");
  setring S;
  if ({flag} == 1) {{
    for (a = 1; a <= size(SOL); a++) {{
      for (b = 1; b <= size(SOL[a][1]); b++) {{
        string line = "ROOT " + string(SOL[a][2]);
        for (c = 1; c <= size(SOL[a][1][b]); c++) {{ line = line + " ; " + string(SOL[a][1][b][c]); }}
        print(line); kill line;
      }}
    }}
  }} else {{
    for (a = 1; a <= size(SOL); a++) {{
      string line = "ROOT " + string(m);
      for (c = 1; c <= size(SOL[a]); c++) {{ line = line + " ; " + string(SOL[a][c]); }}
      print(line); kill line;
    }}
  }}
  setring r;
  kill S;
"""

# fast route: a 0-dimensional ideal solved with multiplicities by solve.lib
FAST = HEAD + r"""
if (d > 0) {{ print("STATUS positive_dimensional " + string(d)); quit; }}
print("STATUS isolated");
ideal q = j;
int m = 0;
print("VDIM " + string(vdim(q)));
if (vdim(q) <= {exact_limit}) {{ print("REAL " + string(nrRootsDeterm(q))); }}
""" + POINTS.replace("{flag}", "1") + r"""
quit;
"""

# robust route: the isolated primary components of primdecGTZ, each prime solved without
# multiplicities (all its conjugate points have multiplicity vdim(Q) / vdim(P))
PRIMARY = HEAD + r"""
if (d == 0) {{ print("STATUS isolated"); }} else {{ print("STATUS positive_dimensional " + string(d)); }}
list P = primdecGTZ(i);
int total = 0;
for (k = 1; k <= size(P); k++) {{
  if (dim(std(P[k][2])) == 0) {{
    int emb = 0; int l;
    for (l = 1; l <= size(P); l++) {{
      if (l != k && dim(std(P[l][2])) > 0) {{
        if (size(reduce(P[l][2], std(P[k][2]))) == 0) {{ emb = 1; }}
      }}
    }}
    if (emb == 0) {{
      ideal q = std(P[k][2]);
      int m = vdim(std(P[k][1])) div vdim(q);
      total = total + vdim(std(P[k][1]));
""" + POINTS.replace("{flag}", "0") + r"""
      kill q; kill m;
    }}
    kill emb; kill l;
  }}
}}
print("VDIM " + string(total));
quit;
"""

# nrRootsDeterm (exact real count) only up to this many roots: beyond, Hermite's form is slow
EXACT_LIMIT = 27


def run_singular_script(template, names, polys):
    script = template.format(
        ring=",".join(names), ideal=",\n  ".join(p.singular(names) for p in polys), exact_limit=EXACT_LIMIT
    )
    out = singular_output(script, timeout=3600)
    return out.stdout + "\n" + out.stderr


def parse_counts(text):
    from peers import parse_singular_number
    res = {}
    pts, mult, real_pts, real_mult, exact = 0, 0, 0, 0, None
    for line in text.splitlines():
        if line.startswith("STATUS "):
            parts = line.split()
            res["status"] = parts[1]
            if len(parts) > 2:
                res["dimension"] = int(parts[2])
        elif line.startswith("VDIM "):
            res["roots"] = int(line.split()[1])
        elif line.startswith("REAL "):
            exact = int(line.split()[1])
        elif line.startswith("ROOT "):
            parts = line[5:].split(";")
            m = int(parts[0])
            pt = [parse_singular_number(x) for x in parts[1:]]
            pts += 1
            mult += m
            if all(abs(z.imag) <= 1e-10 * max(1.0, abs(z)) for z in pt):
                real_mult += m
                real_pts += 1
    if res.get("status") == "none":
        res.update({"roots": 0})
    res.update({"distinct": pts, "real_distinct": real_pts, "real_roots": real_mult})
    ok = "status" in res and "roots" in res and mult == res["roots"] and (exact is None or exact == real_pts)
    return res, ok, exact


def singular_counts(path):
    names, polys = parse_system(path)
    res, ok, exact = parse_counts(run_singular_script(FAST, names, polys))
    if res.get("status") == "none":
        return {"variables": names, **res}
    if not ok:
        text = run_singular_script(PRIMARY, names, polys)
        res, ok, _ = parse_counts(text)
        if exact is not None and exact != res.get("real_distinct"):
            ok = False
        if not ok:
            raise RuntimeError(f"{path}: Singular's counts do not add up: {res} {text[-400:]}")
    return {"variables": names, **res}


def counts(only=None):
    path = os.path.join(CORPUS, "counts.json")
    old = json.load(open(path)) if os.path.exists(path) else {}
    files = sorted(f[:-4] for f in os.listdir(CORPUS) if f.endswith(".txt"))
    out = {}
    for name in files:
        if only and name not in only and name in old:
            out[name] = old[name]
            continue
        r = singular_counts(os.path.join(CORPUS, name + ".txt"))
        print(name, r, file=sys.stderr)
        out[name] = r
    with open(path, "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
        f.write("\n")


def fresh_systems():
    """The seeded families with seeds the corpus does not use (the issue's "hidden systems of
    each kind": other coefficients, sizes and seeds). No three dense cubics: with 27 roots
    Singular's exact real count (`nrRootsDeterm`) takes tens of minutes here."""
    out = {}
    for n in (2, 3, 5, 8):
        for seed in (11, 12):
            out[f"linear_{n}_s{seed}"] = linear(n, seed)
    for n, d, seeds in ((2, 2, (11, 12)), (3, 2, (11, 12)), (4, 2, (11,)), (2, 3, (11,)), (2, 4, (11,))):
        for s in seeds:
            out[f"dense_{n}x{d}_s{s}"] = dense(n, d, s)
    for s in (11, 12, 13):
        out[f"ipp_random_s{s}"] = ipp_random(s)
    for n in (13, 18):
        out[f"wilkinson{n}"] = wilkinson(n)
    return out


def solve_counts(path):
    """Status and the four counts of bezoutian's answer (`target/release/examples/solve`),
    every root checked by its backward error."""
    exe = os.path.join(HERE, "..", "..", "..", "target", "release", "examples", "solve")
    out = subprocess.run([exe, path], capture_output=True, text=True)
    if out.returncode != 0:
        return {"error": out.stderr.strip()[-200:]}
    d = json.loads(out.stdout)
    names, polys = parse_system(path)
    roots = d["roots"]
    worst = 0.0
    for r in roots:
        p = [complex(z["re"], z["im"]) for z in r["coords"]]
        worst = max([worst] + [f.backward_error(p) for f in polys])
    return {
        "status": d["status"],
        "roots": sum(r["multiplicity"] for r in roots),
        "distinct": len(roots),
        "real_distinct": sum(1 for r in roots if r["real"]),
        "real_roots": sum(r["multiplicity"] for r in roots if r["real"]),
        "worst_backward_error": worst,
    }


def fresh():
    """Fresh seeds: Singular's counts against bezoutian's, printed as a table; exit 1 on a
    difference or a backward error above 1e-8 (build the example first:
    `cargo build --release -p bezoutian --example solve`)."""
    keys = ("status", "roots", "distinct", "real_distinct", "real_roots")
    bad = 0
    print("| system | Singular (status, roots, distinct, real distinct, real) | bezoutian | worst backward error |")
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, (comment, lines) in sorted(fresh_systems().items()):
            path = os.path.join(tmp, name + ".txt")
            with open(path, "w") as f:
                f.write(f"# {comment}\n" + "\n".join(lines) + "\n")
            want = singular_counts(path)
            got = solve_counts(path)
            w = tuple(want.get(k) for k in keys)
            g = tuple(got.get(k) for k in keys)
            err = got.get("worst_backward_error", float("nan"))
            ok = w == g and err <= 1e-8
            bad += not ok
            print(f"| {name} | {w} | {g if 'error' not in got else got['error']} | {err:.1e} |" + ("" if ok else " **differs**"))
            sys.stdout.flush()
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    cmd = sys.argv[1] if len(sys.argv) > 1 else ""
    if cmd == "generate":
        generate()
    elif cmd == "counts":
        counts(set(sys.argv[2:]) or None)
    elif cmd == "fresh":
        fresh()
    else:
        sys.exit(__doc__)
