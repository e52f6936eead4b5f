#!/usr/bin/env python3
"""Side-by-side comparison of bezoutian with Singular and Bertini 2 on this machine.

Usage (from the repository root):

    python3 crates/bezoutian/peers/peers.py [--repeat N] [--bertini-python PATH] [NAME ...]

For every system in crates/bezoutian/peers/systems/*.txt (one polynomial per line, the
format of bezoutian's `solve` example) it runs

* bezoutian: `target/release/examples/solve FILE --repeat N` (built here with
  `cargo build --release -p bezoutian --example solve`); the time is the median of N warm
  in-process solves;
* Singular (Debian package `singular`): `std` then `solve.lib`'s `solve(j, 12, 1,
  "nodisplay")` (12 digits, with multiplicities), N times in one Singular process after a
  warm-up run; the time is the mean (`rtimer`, microseconds);
* Bertini 2 (PyPI package `bertini2`, in the Python given by --bertini-python, default
  /tmp/peers-venv/bin/python: `python3 -m venv /tmp/peers-venv &&
  /tmp/peers-venv/bin/pip install bertini2`): `bertini.solve` with recording off, N warm
  in-process solves, median time.

Every tool's roots are checked here with one formula, the backward error
max_i |f_i(p)| / sum_e |c_e| prod_k max(1, |p_k|)^{e_k}, and the table counts roots with
multiplicity (distinct roots in parentheses). A tool that is not installed is reported as
such; nothing here is needed by CI.
"""

import argparse
import ast
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from fractions import Fraction

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", "..", ".."))
SYSTEMS = os.path.join(HERE, "systems")


class Poly:
    """Sparse polynomial with exact rational coefficients: {exponent tuple: Fraction}."""

    def __init__(self, n, terms=None):
        self.n = n
        self.t = {k: v for k, v in (terms or {}).items() if v != 0}

    @staticmethod
    def const(n, c):
        return Poly(n, {(0,) * n: Fraction(c)})

    @staticmethod
    def var(n, i):
        e = [0] * n
        e[i] = 1
        return Poly(n, {tuple(e): Fraction(1)})

    def _lift(self, o):
        return o if isinstance(o, Poly) else Poly.const(self.n, o)

    def __add__(self, o):
        o = self._lift(o)
        t = dict(self.t)
        for k, v in o.t.items():
            t[k] = t.get(k, 0) + v
        return Poly(self.n, t)

    __radd__ = __add__

    def __neg__(self):
        return Poly(self.n, {k: -v for k, v in self.t.items()})

    def __sub__(self, o):
        return self + (-self._lift(o))

    def __rsub__(self, o):
        return self._lift(o) - self

    def __mul__(self, o):
        o = self._lift(o)
        t = {}
        for k1, v1 in self.t.items():
            for k2, v2 in o.t.items():
                k = tuple(a + b for a, b in zip(k1, k2))
                t[k] = t.get(k, 0) + v1 * v2
        return Poly(self.n, t)

    __rmul__ = __mul__

    def __truediv__(self, o):
        return self * (Fraction(1) / Fraction(o))

    def __pow__(self, k):
        r = Poly.const(self.n, 1)
        for _ in range(int(k)):
            r = r * self
        return r

    def backward_error(self, p):
        v, s = 0j, 0.0
        for e, c in self.t.items():
            m, a = complex(c), abs(float(c))
            for x, k in zip(p, e):
                m *= x ** k
                a *= max(1.0, abs(x)) ** k
            v += m
            s += a
        return abs(v) / s if s > 0 else abs(v)

    def singular(self, names):
        out = []
        for e, c in sorted(self.t.items(), reverse=True):
            mon = "*".join(f"{names[i]}^{k}" for i, k in enumerate(e) if k > 0) or "1"
            out.append(f"({c.numerator}/{c.denominator})*{mon}")
        return " + ".join(out) or "0"

    def python(self, names):
        out = []
        for e, c in self.t.items():
            mon = "*".join(f"{names[i]}**{k}" for i, k in enumerate(e) if k > 0) or "1"
            out.append(f"C('{c.numerator}/{c.denominator}')*{mon}")
        return " + ".join(out) or "0"


def parse_system(path):
    lines = [l.strip() for l in open(path) if l.strip() and not l.strip().startswith("#")]
    names = []
    for l in lines:
        for v in re.findall(r"[A-Za-z_][A-Za-z0-9_]*", l):
            if v not in names:
                names.append(v)
    n = len(names)
    polys = []
    for l in lines:
        expr = re.sub(r"(?<![A-Za-z_0-9.])(\d+\.\d*|\.\d+|\d+)", r"F('\1')", l.replace("^", "**"))
        ns = {v: Poly.var(n, i) for i, v in enumerate(names)}
        ns["F"] = Fraction
        tree = ast.parse(expr, mode="eval")
        p = eval(compile(tree, path, "eval"), {"__builtins__": {}}, ns)
        polys.append(p if isinstance(p, Poly) else Poly.const(n, p))
    return names, polys


def worst_error(polys, points):
    if not points:
        return float("nan")
    return max(max(p.backward_error(x) for p in polys) for x in points)


def run_bezoutian(path, repeat):
    exe = os.path.join(ROOT, "target", "release", "examples", "solve")
    out = subprocess.run([exe, path, "--repeat", str(repeat)], capture_output=True, text=True)
    if out.returncode != 0:
        return {"error": out.stderr.strip()}
    d = json.loads(out.stdout)
    pts, mult = [], 0
    for r in d["roots"]:
        pts.append([complex(z["re"], z["im"]) for z in r["coords"]])
        mult += r["multiplicity"]
    return {"points": pts, "count": mult, "seconds": d["seconds"]}


def parse_singular_number(s):
    """Singular prints complex numbers as `1.5`, `(i*2.5)`, `(-i)`, `(-0.5-i*1.25)`, `(1e-05+i*3)`."""
    s = s.strip().replace(" ", "").strip("()")
    if s.endswith("i") and "i*" not in s:
        s = s + "*1"
    if "i*" not in s:
        return complex(float(s), 0.0)
    k = s.index("i*")
    sign = -1.0 if k > 0 and s[k - 1] == "-" else 1.0
    real = s[: k - 1] if k > 0 and s[k - 1] in "+-" else s[:k]
    return complex(float(real) if real else 0.0, sign * float(s[k + 2 :]))


def singular_output(script, timeout=1800):
    """Runs a Singular script (from a temporary file) and returns the finished process."""
    with tempfile.NamedTemporaryFile("w", suffix=".sing", delete=False) as f:
        f.write(script)
        name = f.name
    try:
        return subprocess.run(["Singular", "-q", "--no-warn", name], capture_output=True, text=True, timeout=timeout)
    finally:
        os.unlink(name)


def run_singular(names, polys, repeat):
    exe = shutil.which("Singular")
    if not exe:
        return {"error": "Singular not installed (apt-get install -y singular)"}
    ring = ",".join(names)
    ideal = ",\n  ".join(p.singular(names) for p in polys)
    script = f"""
LIB "solve.lib";
option(noredefine);
system("--ticks-per-sec", 1000000);
ring r = 0, ({ring}), dp;
ideal i =
  {ideal};
ideal j = std(i);
def S = solve(j, 12, 1, "nodisplay");
kill S;
int t0 = rtimer;
int k;
for (k = 1; k <= {repeat}; k++) {{
  setring r;
  j = std(i);
  def S = solve(j, 12, 1, "nodisplay");
  if (k < {repeat}) {{ kill S; }}
}}
int el = rtimer - t0;
print("TIME " + string(el));
setring S;
int a; int b; int c;
for (a = 1; a <= size(SOL); a++) {{
  for (b = 1; b <= size(SOL[a][1]); b++) {{
    string line = "ROOT " + string(SOL[a][2]);
    for (c = 1; c <= size(SOL[a][1][b]); c++) {{ line = line + " ; " + string(SOL[a][1][b][c]); }}
    print(line);
    kill line;
  }}
}}
quit;
"""
    out = singular_output(script)
    pts, count, seconds = [], 0, None
    for line in out.stdout.splitlines():
        if line.startswith("TIME "):
            seconds = int(line.split()[1]) / 1e6 / repeat
        elif line.startswith("ROOT "):
            parts = line[5:].split(";")
            m = int(parts[0])
            pts.append([parse_singular_number(x) for x in parts[1:]])
            count += m
    if seconds is None:
        return {"error": (out.stdout + out.stderr).strip()[-300:]}
    return {"points": pts, "count": count, "seconds": seconds}


BERTINI_DRIVER = r"""
import json, statistics, sys, time
import bertini
bertini.recording(False)
names, exprs, repeat = json.loads(sys.stdin.read())
vs = bertini.variables(names)
ns = dict(zip(names, vs))
ns["C"] = bertini.coefficient
def build():
    s = bertini.System()
    for e in exprs:
        s.add_function(eval(e, {"__builtins__": {}}, ns))
    s.add_variable_group(bertini.VariableGroup(list(vs)))
    return s
res = bertini.solve(build(), seed=1, show_progress=False)
times = []
for k in range(repeat):
    s = build()
    t = time.perf_counter()
    res = bertini.solve(s, seed=k + 2, show_progress=False)
    times.append(time.perf_counter() - t)
solver = res.solver
sols = solver.all_solutions()
pts, count = [], 0
for m in solver.solution_metadata():
    if m.is_finite and m.multiplicity_representative:
        x = sols[int(m.path_index)]
        pts.append([[complex(v).real, complex(v).imag] for v in x])
        count += int(getattr(m, "multiplicity", 1))
print(json.dumps({"points": pts, "count": count, "seconds": statistics.median(times)}))
"""


def run_bertini(names, polys, repeat, python):
    if not (python and os.path.exists(python)):
        return {"error": f"no Python with bertini2 at {python}"}
    exprs = [p.python(names) for p in polys]
    out = subprocess.run(
        [python, "-c", BERTINI_DRIVER],
        input=json.dumps([names, exprs, repeat]),
        capture_output=True,
        text=True,
        timeout=3600,
    )
    if out.returncode != 0:
        return {"error": out.stderr.strip()[-300:]}
    d = json.loads(out.stdout.strip().splitlines()[-1])
    d["points"] = [[complex(a, b) for a, b in p] for p in d["points"]]
    return d


def fmt_time(s):
    return f"{s * 1e3:.3g} ms" if s >= 1e-3 else f"{s * 1e6:.3g} µs"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--bertini-python", default="/tmp/peers-venv/bin/python")
    ap.add_argument("systems", nargs="*", help="names of systems/*.txt to run (default: all)")
    args = ap.parse_args()
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "bezoutian", "--example", "solve"],
        cwd=ROOT,
        check=True,
    )
    order = args.systems or [
        "conics", "quadrics3", "quadrics4", "quadrics5", "ipp", "stage1", "double_root", "complex_only",
    ]
    rows = []
    for name in order:
        path = os.path.join(SYSTEMS, name + ".txt")
        names, polys = parse_system(path)
        res = {
            "bezoutian": run_bezoutian(path, max(args.repeat, 100)),
            "Singular 4 (std + solve.lib)": run_singular(names, polys, args.repeat),
            "Bertini 2 (PyPI bertini2)": run_bertini(names, polys, max(1, args.repeat // 4), args.bertini_python),
        }
        for tool, r in res.items():
            if "error" in r:
                rows.append(f"| {name} | {tool} | – | – | {r['error'][:120]} |")
                continue
            err = worst_error(polys, r["points"])
            rows.append(
                f"| {name} | {tool} | {r['count']} ({len(r['points'])}) | {err:.1e} | {fmt_time(r['seconds'])} |"
            )
        b, s = res["bezoutian"], res["Singular 4 (std + solve.lib)"]
        if "seconds" in b and "seconds" in s:
            rows.append(f"| {name} | Singular / bezoutian | | | {s['seconds'] / b['seconds']:.0f}x |")
        print(rows[-1] if rows else "", file=sys.stderr)
    print("| system | tool | roots with multiplicity (distinct) | worst backward error | time per solve |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(r)


if __name__ == "__main__":
    main()
