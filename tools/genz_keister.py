#!/usr/bin/env python3
"""Computes the nested Genz-Keister rules (1, 3, 9, 19, 35 nodes) for the standard normal
weight in 120-digit arithmetic and prints each rule's degree of exactness, its nodes and
weights, and the table of uq/src/genz_keister.rs (after the line =====RUST).

Each rule adds p symmetric nodes to the previous n: the roots of the even monic
polynomial q of degree p with E[P(x) q(x) x^(2k+1)] = 0 for k < p/2, P the polynomial of
the previous nodes. The weights make the rule interpolatory.

Needs mpmath (pip install mpmath). Run: python3 tools/genz_keister.py
"""
import mpmath as mp
mp.mp.dps = 120
def mom(k):  # E[x^k], standard normal
    if k % 2: return mp.mpf(0)
    r = mp.mpf(1)
    for j in range(1, k, 2): r *= j
    return r
def polymul(a, b):
    c = [mp.mpf(0)]*(len(a)+len(b)-1)
    for i,x in enumerate(a):
        for j,y in enumerate(b): c[i+j] += x*y
    return c
def E(poly):  # coefficients low->high
    return sum(c*mom(k) for k,c in enumerate(poly))
nodes = [mp.mpf(0)]
seq = [(1,2),(3,6),(9,10),(19,16)]
allrules = [[mp.mpf(0)]]
for n,p in seq:
    P = [mp.mpf(1)]
    for s in nodes: P = polymul(P, [-s, 1])
    m = p//2
    # q = sum_j c_j x^{2j}, c_m = 1 ; conditions E[P q x^{2k+1}] = 0, k<m
    A = mp.matrix(m, m); b = mp.matrix(m, 1)
    for k in range(m):
        for j in range(m+1):
            mono = [0]*(2*j+2*k+1) + [1]
            v = E(polymul(P, mono))
            if j < m: A[k,j] = v
            else: b[k] = -v
    c = mp.lu_solve(A, b)
    # roots of r(t) = sum c_j t^j + t^m
    coeffs = [1] + [c[j] for j in reversed(range(m))]
    ts = mp.polyroots(coeffs, maxsteps=500, extraprec=300)
    new = []
    for t in ts:
        if abs(mp.im(t)) > 1e-30 or mp.re(t) <= 0: print("BAD root", t)
        x = mp.sqrt(mp.re(t)); new += [x, -x]
    nodes = sorted(nodes + new)
    allrules.append(list(nodes))
def weights(r):
    """The interpolatory weights of the nodes r: sum w_i x_i^k = E[Z^k] for k < n."""
    n = len(r)
    V = mp.matrix(n, n); rhs = mp.matrix(n, 1)
    for k in range(n):
        for i, x in enumerate(r): V[k, i] = x**k
        rhs[k] = mom(k)
    return mp.lu_solve(V, rhs)

rule_weights = [weights(r) for r in allrules]
for r, w in zip(allrules, rule_weights):
    n = len(r)
    # degree
    deg = n-1
    while True:
        k = deg+1
        q = sum(w[i]*r[i]**k for i in range(n))
        if abs(q - mom(k)) > mp.mpf(10)**(-40)*max(1,mom(k)): break
        deg = k
    print(n, "degree", deg)
    for x,wi in zip(r,w):
        if x >= 0: print("  ", mp.nstr(x, 20), mp.nstr(wi, 20))

print("=====RUST")
for r, w in zip(allrules, rule_weights):
    pairs = [(x, wi) for x, wi in zip(r, w) if x >= 0]
    print("    &[")
    for x, wi in pairs:
        print("        (%s, %s)," % (mp.nstr(x, 17, min_fixed=-1, max_fixed=1) if x != 0 else "0.0", mp.nstr(wi, 17)))
    print("    ],")
