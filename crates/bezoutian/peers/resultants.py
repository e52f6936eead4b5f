#!/usr/bin/env python3
"""Exact resultants side by side: bezoutian, Singular and sympy on this machine (issue 24).

Usage (from the repository root):

    python3 crates/bezoutian/peers/resultants.py [--repeat N]

The 16x16 Sylvester resultant of `examples/exact_resultants.rs`: `Res_y(f, g)` with
`f = prod_{i=1..8} (y - i x - i)` and `g = sum_{a, b <= 8} c(a, b) x^a y^b`,
`c(a, b) = ((7 a + 3 b^2 + 5) mod 19) - 9`, over the rationals.

* bezoutian: `target/release/examples/exact_resultants --repeat N` (built here), median of N
  runs in the process; it also times the exact Dixon resultant of three dense quadrics
  (bezoutian only: neither peer has a Dixon resultant);
* Singular (Debian package `singular`): `resultant(f, g, y)`, N runs in one process after a
  warm-up, mean (`rtimer`);
* sympy (`python3 -c "import sympy"`; Debian `python3-sympy` or PyPI): `sympy.resultant(f, g,
  y)`, median of N runs after a warm-up.

The three resultants are compared by their value at `x = 1` (exact integers; the resultant is
unique, no constant factor to normalise) and their degree in `x`.
"""

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
sys.path.insert(0, HERE)
from peers import singular_output  # noqa: E402


def g_text():
    terms = []
    for a in range(9):
        for b in range(9):
            c = (7 * a + 3 * b * b + 5) % 19 - 9
            if c != 0:
                terms.append(f"({c})*x^{a}*y^{b}")
    return " + ".join(terms)


def f_text():
    return "*".join(f"(y - {i}*x - {i})" for i in range(1, 9))


def run_bezoutian(repeat):
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "bezoutian", "--example", "exact_resultants"],
        cwd=ROOT,
        check=True,
    )
    exe = os.path.join(ROOT, "target", "release", "examples", "exact_resultants")
    out = subprocess.run([exe, "--repeat", str(repeat)], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def run_singular(repeat):
    exe = shutil.which("Singular")
    if not exe:
        return {"error": "Singular not installed (apt-get install -y singular)"}
    script = f"""
option(noredefine);
system("--ticks-per-sec", 1000000);
ring r = 0, (x, y), dp;
poly f = {f_text()};
poly g = {g_text()};
poly rs = resultant(f, g, y);
int t0 = rtimer;
int k;
for (k = 1; k <= {repeat}; k++) {{ rs = resultant(f, g, y); }}
int el = rtimer - t0;
print("TIME " + string(el));
print("DEG " + string(deg(rs)));
print("AT1 " + string(subst(rs, x, 1)));
quit;
"""
    out = singular_output(script, timeout=3600)
    d = {}
    for line in out.stdout.splitlines():
        if line.startswith("TIME "):
            d["seconds"] = int(line.split()[1]) / 1e6 / repeat
        elif line.startswith("DEG "):
            d["degree_x"] = int(line.split()[1])
        elif line.startswith("AT1 "):
            d["value_at_x_1"] = line.split()[1]
    if "seconds" not in d or "value_at_x_1" not in d:
        return {"error": (out.stdout + out.stderr).strip()[-300:]}
    return d


def run_sympy(repeat):
    try:
        import sympy
    except ImportError:
        return {"error": "sympy not installed"}
    x, y = sympy.symbols("x y")
    ns = {"x": x, "y": y}
    f = sympy.Poly(sympy.sympify(f_text().replace("^", "**"), locals=ns), y, x)
    g = sympy.Poly(sympy.sympify(g_text().replace("^", "**"), locals=ns), y, x)
    r = sympy.resultant(f, g)
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        r = sympy.resultant(f, g)
        times.append(time.perf_counter() - t)
    r = sympy.Poly(r.as_expr(), x)
    return {
        "seconds": statistics.median(times),
        "degree_x": r.degree(),
        "value_at_x_1": str(r.eval(1)),
        "version": sympy.__version__,
    }


def fmt_time(s):
    if s >= 1:
        return f"{s:.3g} s"
    return f"{s * 1e3:.3g} ms" if s >= 1e-3 else f"{s * 1e6:.3g} µs"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    b = run_bezoutian(args.repeat)
    res = {
        "bezoutian": b["sylvester16"],
        "Singular 4 (resultant)": run_singular(args.repeat),
        "sympy (resultant)": run_sympy(args.repeat),
    }
    want = b["sylvester16"]["value_at_x_1"]
    print("| resultant | tool | degree in x | equals bezoutian's at x = 1 | time |")
    print("|---|---|---|---|---|")
    for tool, r in res.items():
        if "error" in r:
            print(f"| 16x16 Sylvester | {tool} | – | – | {r['error'][:120]} |")
            continue
        same = "yes" if r["value_at_x_1"] == want else f"NO ({r['value_at_x_1'][:40]})"
        print(f"| 16x16 Sylvester | {tool} | {r['degree_x']} | {same} | {fmt_time(r['seconds'])} |")
    d = b["dixon_quadrics3"]
    print(f"| Dixon, 3 dense quadrics | bezoutian | {d['degree']} | – | {fmt_time(d['seconds'])} |")
    if any("error" not in r and r["value_at_x_1"] != want for r in res.values()):
        sys.exit("the resultants differ")


if __name__ == "__main__":
    main()
