#!/usr/bin/env python3
"""Homotopy peer: Bertini 2 (PyPI package `bertini`, its C++ core) on Dietmaier's platform.

Same Study system as singular_fk.py (chart q0 = 1, 7 quadrics, expanded into monomials here),
homogenized and solved by Bertini's zero-dimensional total-degree algorithm in double precision
with the Cauchy endgame (2^7 = 128 paths). (The adaptive-precision variant stopped with
"CauchyEG Run time and point must be of matching precision" in bertini 2.0.0 (it reports __version__ 1.0.0).) Prints the wall time, the number of solutions returned, how many are
finite with q != 0, and how many of those are real.
Usage: python3 bertini_peer.py
"""
import time

import bertini as pb

C = pb.multiprec.Complex
X = [[0, 0, 0], [1.107915, 0, 0], [0.549094, 0.756063, 0], [0.735077, -0.223935, 0.525991],
     [0.514188, -0.526063, -0.368418], [0.590473, 0.094733, -0.205018]]
x = [[0, 0, 0], [0.542805, 0, 0], [0.956919, -0.528915, 0], [0.665885, -0.353482, 1.402538],
     [0.478359, 1.158742, 0.107672], [-0.137087, -0.235121, 0.353913]]
L = [1, 0.645275, 1.086284, 1.503439, 1.281933, 0.771071]

names = ["x1", "x2", "x3", "h0", "h1", "h2", "h3"]
v = [pb.Variable(n) for n in names]


def k(c):
    return C(float(c))


def qmul(p, q):
    a0, a1, a2, a3 = p
    b0, b1, b2, b3 = q
    return [a0 * b0 - a1 * b1 - a2 * b2 - a3 * b3, a0 * b1 + a1 * b0 + a2 * b3 - a3 * b2,
            a0 * b2 - a1 * b3 + a2 * b0 + a3 * b1, a0 * b3 + a1 * b2 - a2 * b1 + a3 * b0]


# polynomials as {exponent tuple: coefficient} over (x1, x2, x3, h0..h3), expanded here so that
# Bertini sees plain monomials
def var(i):
    e = [0] * 7
    e[i] = 1
    return {tuple(e): 1.0}


def const(c):
    return {(0,) * 7: float(c)} if c else {}


def add(p, q, s=1.0):
    r = dict(p)
    for e, c in q.items():
        r[e] = r.get(e, 0.0) + s * c
    return r


def mul(p, q):
    r = {}
    for e1, c1 in p.items():
        for e2, c2 in q.items():
            e = tuple(a + b for a, b in zip(e1, e2))
            r[e] = r.get(e, 0.0) + c1 * c2
    return r


class P:
    def __init__(self, d):
        self.d = d

    def __add__(self, o):
        return P(add(self.d, o.d))

    def __sub__(self, o):
        return P(add(self.d, o.d, -1.0))

    def __mul__(self, o):
        return P(mul(self.d, o.d))


def dot(p, q):
    s = p[0] * q[0]
    for a, b in zip(p[1:], q[1:]):
        s = s + a * b
    return s


def to_bertini(p):
    f = None
    for e, c in p.d.items():
        if abs(c) < 1e-300:
            continue
        t = k(c)
        for i, n in enumerate(e):
            for _ in range(n):
                t = t * v[i]
        f = t if f is None else f + t
    return f


q = [P(const(1)), P(var(0)), P(var(1)), P(var(2))]
h = [P(var(3)), P(var(4)), P(var(5)), P(var(6))]
system = pb.System()
eqs = [dot(h, h) - P(const(L[0] ** 2)) * dot(q, q), dot(h, q)]
for i in range(1, 6):
    a = [P(const(0))] + [P(const(c)) for c in X[i]]
    b = [P(const(0))] + [P(const(c)) for c in x[i]]
    qb, aq = qmul(q, b), qmul(a, q)
    w = [s - t for s, t in zip(qb, aq)]
    eqs.append(dot(w, w) + P(const(2)) * dot(h, w) - P(const(L[i] ** 2 - L[0] ** 2)) * dot(q, q))
for e in eqs:
    system.add_function(to_bertini(e))
system.add_variable_group(pb.VariableGroup(v))
system.homogenize()
system.auto_patch()
t0 = time.time()
solver = pb.nag_algorithm.ZeroDimCauchyDoublePrecisionTotalDegree(system)
solver.solve()
t1 = time.time()
sols = [system.dehomogenize_point(p) for p in solver.solutions()]
finite, real = [], []
for s in sols:
    z = [complex(float(c.real), float(c.imag)) for c in s]
    if all(abs(c) < 1e6 for c in z):
        finite.append(z)
        if all(abs(c.imag) < 1e-8 for c in z):
            real.append(z)
# distinct finite solutions
distinct = []
for z in finite:
    if all(max(abs(a - b) for a, b in zip(z, d)) > 1e-6 for d in distinct):
        distinct.append(z)
print(f"bertini (Bertini 2): {len(sols)} endpoints, "
      f"{len(distinct)} distinct finite, {len([z for z in real if z in distinct])} real, "
      f"wall time {t1 - t0:.2f} s")
