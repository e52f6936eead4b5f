//! Flat, allocation-light evaluation of a square system at complex points: values,
//! backward errors and Jacobians for validation and Newton polishing.
//!
//! Values are evaluated in double-double arithmetic (Dekker's error-free sums and
//! products): accurate to about `u²` relative to the terms, so a residual, a Newton step and
//! the α-test's `β` mean something even at an ill-conditioned root, where a double-precision
//! value would be rounding noise (`u = 2^-53`).

use crate::coeff::Coeff;
use crate::lu::Lu;
use crate::multi::MultiPoly;
use num_complex::Complex64;

/// A polynomial system compiled to flat arrays.
#[derive(Clone, Debug)]
pub(crate) struct System {
    n: usize,
    /// Per polynomial: range of terms.
    spans: Vec<(usize, usize)>,
    exps: Vec<u32>,
    coefs: Vec<Complex64>,
    maxdeg: Vec<u32>,
}

impl System {
    pub(crate) fn new<T: Coeff>(polys: &[MultiPoly<T>]) -> Self {
        let n = polys.first().map_or(0, |p| p.nvars());
        let mut spans = Vec::new();
        let mut exps = Vec::new();
        let mut coefs = Vec::new();
        let mut maxdeg = vec![0u32; n];
        for p in polys {
            let s = coefs.len();
            for (e, c) in p.terms() {
                for (m, &k) in maxdeg.iter_mut().zip(e) {
                    *m = (*m).max(k);
                }
                exps.extend_from_slice(e);
                coefs.push(c.to_c64());
            }
            spans.push((s, coefs.len()));
        }
        System {
            n,
            spans,
            exps,
            coefs,
            maxdeg,
        }
    }
    /// Number of variables.
    pub(crate) fn nvars(&self) -> usize {
        self.n
    }
    /// Number of equations.
    pub(crate) fn len(&self) -> usize {
        self.spans.len()
    }
    fn powers(&self, x: &[Complex64]) -> (Vec<Vec<Complex64>>, Vec<Vec<f64>>) {
        let mut p = Vec::with_capacity(self.n);
        let mut a = Vec::with_capacity(self.n);
        for (v, &d) in self.maxdeg.iter().enumerate() {
            let mut pv = vec![Complex64::new(1.0, 0.0); d as usize + 1];
            let mut av = vec![1.0; d as usize + 1];
            let m = x[v].norm().max(1.0);
            for k in 1..=d as usize {
                pv[k] = pv[k - 1] * x[v];
                av[k] = av[k - 1] * m;
            }
            p.push(pv);
            a.push(av);
        }
        (p, a)
    }
    /// Largest backward error `|f_i(x)| / sum_e |c_e| prod max(1, |x_k|)^{e_k}` over the
    /// equations (the scale uses `max(1, |x|)` so that the measure stays meaningful at
    /// roots near the origin, where every term of `f_i` is small); values in double-double.
    pub(crate) fn residual(&self, x: &[Complex64]) -> f64 {
        let (_, a) = self.powers(x);
        let (f, _) = self.values_dd(x);
        let mut worst = 0.0f64;
        for (i, &(s, e)) in self.spans.iter().enumerate() {
            let mut scale = 0.0;
            for t in s..e {
                let ex = &self.exps[t * self.n..(t + 1) * self.n];
                let mut am = self.coefs[t].norm();
                for (k, &d) in ex.iter().enumerate() {
                    if d > 0 {
                        am *= a[k][d as usize];
                    }
                }
                scale += am;
            }
            let v = f[i].norm();
            let r = if scale > 0.0 { v / scale } else { v };
            worst = worst.max(if r.is_finite() { r } else { f64::INFINITY });
        }
        worst
    }
    /// Values `f_i(x)` in double-double arithmetic (rounded to double at the end) and, per
    /// equation, `sum_e |c_e x^e|` and the number of terms.
    fn values_dd(&self, x: &[Complex64]) -> (Vec<Complex64>, Vec<(f64, usize)>) {
        let n = self.n;
        let pw: Vec<Vec<Cdd>> = self
            .maxdeg
            .iter()
            .enumerate()
            .map(|(v, &d)| {
                let xv = Cdd::from(x[v]);
                let mut p = vec![Cdd::from(Complex64::new(1.0, 0.0)); d as usize + 1];
                for k in 1..=d as usize {
                    p[k] = p[k - 1].mul(xv);
                }
                p
            })
            .collect();
        let mut f = Vec::with_capacity(self.len());
        let mut sizes = Vec::with_capacity(self.len());
        for &(s, e) in &self.spans {
            let mut acc = Cdd::default();
            let mut size = 0.0;
            for t in s..e {
                let mut m = Cdd::from(self.coefs[t]);
                for (k, &d) in self.exps[t * n..(t + 1) * n].iter().enumerate() {
                    if d > 0 {
                        m = m.mul(pw[k][d as usize]);
                    }
                }
                size += m.to_c64().norm();
                acc = acc.add(m);
            }
            f.push(acc.to_c64());
            sizes.push((size, e - s));
        }
        (f, sizes)
    }
    /// Values and Jacobian (row-major `len x n`) at `x`.
    pub(crate) fn value_jacobian(&self, x: &[Complex64]) -> (Vec<Complex64>, Vec<Complex64>) {
        let n = self.n;
        let (p, _) = self.powers(x);
        let mut f = vec![Complex64::new(0.0, 0.0); self.len()];
        let mut jac = vec![Complex64::new(0.0, 0.0); self.len() * n];
        for (i, &(s, e)) in self.spans.iter().enumerate() {
            for t in s..e {
                let ex = &self.exps[t * n..(t + 1) * n];
                let mut m = self.coefs[t];
                for (k, &d) in ex.iter().enumerate() {
                    if d > 0 {
                        m *= p[k][d as usize];
                    }
                }
                f[i] += m;
                for (k, &d) in ex.iter().enumerate() {
                    if d == 0 {
                        continue;
                    }
                    let mut g = self.coefs[t] * d as f64;
                    for (l, &dl) in ex.iter().enumerate() {
                        let pw = if l == k { dl - 1 } else { dl };
                        if pw > 0 {
                            g *= p[l][pw as usize];
                        }
                    }
                    jac[i * n + k] += g;
                }
            }
        }
        (f, jac)
    }
    /// Newton's method on a square system; a step is taken only if it lowers the
    /// residual, so a point never gets worse, and none once every value is within its
    /// rounding bound ([`System::values_with_rounding`]): there the steps are noise, and
    /// an ill-conditioned root would drift. Returns the final residual.
    pub(crate) fn newton(&self, x: &mut Vec<Complex64>, iterations: usize) -> f64 {
        let n = self.n;
        let mut res = self.residual(x);
        for _ in 0..iterations {
            let (f, round) = self.values_with_rounding(x);
            if f.iter().zip(&round).all(|(v, r)| v.norm() <= *r) {
                break;
            }
            let (_, jac) = self.value_jacobian(x);
            let Some(dx) = Lu::new(jac, n, 0.0).solve(&f) else {
                break;
            };
            let cand: Vec<Complex64> = x.iter().zip(&dx).map(|(a, b)| a - b).collect();
            if !cand.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
                break;
            }
            let r2 = self.residual(&cand);
            if r2 < res {
                *x = cand;
                res = r2;
            } else {
                break;
            }
        }
        res
    }
    /// Largest total degree of an equation.
    pub(crate) fn max_degree(&self) -> u32 {
        (0..self.coefs.len())
            .map(|t| self.exps[t * self.n..(t + 1) * self.n].iter().sum::<u32>())
            .max()
            .unwrap_or(0)
    }
    /// Values `f_i(x)` (double-double, [`System::residual`]) and, per equation, a bound on
    /// their error: `u |f_i| + 8 (d + T) u² sum_e |c_e x^e|` (`T` terms of degree `<= d`: the
    /// final rounding to double, and the double-double accumulation).
    pub(crate) fn values_with_rounding(&self, x: &[Complex64]) -> (Vec<Complex64>, Vec<f64>) {
        let u = f64::EPSILON / 2.0;
        let d = f64::from(self.max_degree());
        let (f, sizes) = self.values_dd(x);
        let r = f
            .iter()
            .zip(&sizes)
            .map(|(v, &(size, terms))| u * v.norm() + 8.0 * (d + terms as f64) * u * u * size)
            .collect();
        (f, r)
    }
    /// Taylor coefficients at `x` of total order `1..=order`: `f_i(x + v) = f_i(x) + sum_α
    /// t_iα v^α`; returns, per order `k`, the pairs `(α, [t_iα]_i)` (one column over the
    /// equations per multi-index).
    pub(crate) fn taylor(
        &self,
        x: &[Complex64],
        order: u32,
    ) -> Vec<Vec<(Vec<u32>, Vec<Complex64>)>> {
        use std::collections::BTreeMap;
        let n = self.n;
        let m = self.len();
        let mut by_order: Vec<BTreeMap<Vec<u32>, Vec<Complex64>>> =
            (0..=order).map(|_| BTreeMap::new()).collect();
        for (i, &(s, e)) in self.spans.iter().enumerate() {
            for t in s..e {
                let ex = &self.exps[t * n..(t + 1) * n];
                // every α <= e with 1 <= |α| <= order
                let mut alpha = vec![0u32; n];
                loop {
                    // advance α like an odometer bounded by ex
                    let mut k = 0;
                    while k < n {
                        if alpha[k] < ex[k] {
                            alpha[k] += 1;
                            break;
                        }
                        alpha[k] = 0;
                        k += 1;
                    }
                    if k == n {
                        break;
                    }
                    let deg: u32 = alpha.iter().sum();
                    if deg == 0 || deg > order {
                        continue;
                    }
                    let mut c = self.coefs[t];
                    for v in 0..n {
                        if alpha[v] > 0 {
                            c *= binomial(ex[v], alpha[v]);
                        }
                        let rest = ex[v] - alpha[v];
                        if rest > 0 {
                            c *= x[v].powu(rest);
                        }
                    }
                    let col = by_order[deg as usize]
                        .entry(alpha.clone())
                        .or_insert_with(|| vec![Complex64::new(0.0, 0.0); m]);
                    col[i] += c;
                }
            }
        }
        by_order
            .into_iter()
            .map(|b| b.into_iter().collect())
            .collect()
    }
}

/// `a + b = s + e` exactly (Knuth's two-sum).
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// `a b = p + e` exactly (fused multiply-add).
fn two_prod(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// A double-double number `hi + lo`, `|lo| <= ulp(hi) / 2`.
#[derive(Clone, Copy, Debug, Default)]
struct Dd {
    hi: f64,
    lo: f64,
}

impl Dd {
    fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (h, l) = two_sum(s, e + self.lo + o.lo);
        Dd { hi: h, lo: l }
    }
    fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }
    fn mul(self, o: Dd) -> Dd {
        let (p, e) = two_prod(self.hi, o.hi);
        let (h, l) = two_sum(p, e + (self.hi * o.lo + self.lo * o.hi));
        Dd { hi: h, lo: l }
    }
}

/// A complex double-double number.
#[derive(Clone, Copy, Debug, Default)]
struct Cdd {
    re: Dd,
    im: Dd,
}

impl From<Complex64> for Cdd {
    fn from(z: Complex64) -> Self {
        Cdd {
            re: Dd { hi: z.re, lo: 0.0 },
            im: Dd { hi: z.im, lo: 0.0 },
        }
    }
}

impl Cdd {
    fn add(self, o: Cdd) -> Cdd {
        Cdd {
            re: self.re.add(o.re),
            im: self.im.add(o.im),
        }
    }
    fn mul(self, o: Cdd) -> Cdd {
        Cdd {
            re: self.re.mul(o.re).add(self.im.mul(o.im).neg()),
            im: self.re.mul(o.im).add(self.im.mul(o.re)),
        }
    }
    fn to_c64(self) -> Complex64 {
        Complex64::new(self.re.hi + self.re.lo, self.im.hi + self.im.lo)
    }
}

/// `binom(n, k)` as a float (small arguments).
fn binomial(n: u32, k: u32) -> f64 {
    let k = k.min(n - k);
    (0..k).fold(1.0, |acc, j| acc * f64::from(n - j) / f64::from(j + 1))
}
