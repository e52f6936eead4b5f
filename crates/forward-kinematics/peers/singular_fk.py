#!/usr/bin/env python3
"""Writes the Study system of Dietmaier's platform (exact rationals) as a Singular script.

The formulation is the crate's (src/study.rs): q = (1, x1, x2, x3) (the affine chart q0 = 1, so
the spurious component q = 0 at infinity is not counted), h = (h0..h3), and seven quadrics

    h.h - L1^2 q.q,   h.q,   v.v + 2 h.v - (Li^2 - L1^2) q.q  (v = q Bi - Ai q, i = 2..6),

with A1 = B1 = 0 (Dietmaier's data already has them at the origin). `std` then `vdim` gives the
number of complex solutions with multiplicity (40). Usage: python3 singular_fk.py > fk.sing
"""
from fractions import Fraction as F

X = ["0 0 0", "1.107915 0 0", "0.549094 0.756063 0", "0.735077 -0.223935 0.525991",
     "0.514188 -0.526063 -0.368418", "0.590473 0.094733 -0.205018"]
x = ["0 0 0", "0.542805 0 0", "0.956919 -0.528915 0", "0.665885 -0.353482 1.402538",
     "0.478359 1.158742 0.107672", "-0.137087 -0.235121 0.353913"]
L = ["1", "0.645275", "1.086284", "1.503439", "1.281933", "0.771071"]


def rat(s):
    f = F(s)
    return f"({f.numerator}/{f.denominator})" if f.denominator != 1 else f"({f.numerator})"


def qmul(p, q):
    a0, a1, a2, a3 = p
    b0, b1, b2, b3 = q
    m = lambda u, v: f"({u})*({v})"
    return [f"{m(a0,b0)}-{m(a1,b1)}-{m(a2,b2)}-{m(a3,b3)}",
            f"{m(a0,b1)}+{m(a1,b0)}+{m(a2,b3)}-{m(a3,b2)}",
            f"{m(a0,b2)}-{m(a1,b3)}+{m(a2,b0)}+{m(a3,b1)}",
            f"{m(a0,b3)}+{m(a1,b2)}-{m(a2,b1)}+{m(a3,b0)}"]


def dot(p, q):
    return "+".join(f"({u})*({v})" for u, v in zip(p, q))


q = ["1", "x1", "x2", "x3"]
h = ["h0", "h1", "h2", "h3"]
l2 = [F(s) ** 2 for s in L]
eqs = [f"{dot(h, h)}-({l2[0].numerator}/{l2[0].denominator})*({dot(q, q)})", dot(h, q)]
for i in range(1, 6):
    a = ["0"] + [rat(c) for c in X[i].split()]
    b = ["0"] + [rat(c) for c in x[i].split()]
    qb, aq = qmul(q, b), qmul(a, q)
    v = [f"({u})-({w})" for u, w in zip(qb, aq)]
    d = l2[i] - l2[0]
    eqs.append(f"{dot(v, v)}+2*({dot(h, v)})-({d.numerator}/{d.denominator})*({dot(q, q)})")

print("ring r = 0, (x1,x2,x3,h0,h1,h2,h3), dp;")
print("system(\"--ticks-per-sec\", 1000);")
print("ideal I =")
print(",\n".join(f"  {e}" for e in eqs) + ";")
print("int t0 = rtimer;")
print("ideal G = std(I);")
print("int t1 = rtimer;")
print('print("vdim: " + string(vdim(G)));')
print('print("std wall time (ms): " + string(t1 - t0));')
print("quit;")
