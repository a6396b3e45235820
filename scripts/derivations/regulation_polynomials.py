#!/usr/bin/env python3
"""Piovan-Byl eqs (10) and (13) as polynomials in z = sqrt(alphadot_TO) (issue 6).

The paper's printed eq (10) polynomial is garbled and eq (13)'s is not printed. With the
closed-form stance (NOTES.md)
    w = alphadot = A s + c1,   s = sin(alpha),  z = sqrt(w)
    l    = g/(A w) + c2/sqrt(w)
    ldot = -g cos(alpha)/w - A c2 cos(alpha)/(2 sqrt(w))
the take-off velocity (body = foot + l (-cos a, sin a)) is
    vx = -ldot cos a + l w sin a,   vy = ldot sin a + l w cos a.
Both, and the eq (13) apex height l s + vy^2/(2g), depend on alpha only through s, so
substituting s = (z^2 - c1)/A gives rational functions of z. This script checks the
compact forms used in regulation/src/regulation.cpp and prints the polynomial
coefficients (ascending powers of z) that the C++ implements.

Run: python3 scripts/derivations/regulation_polynomials.py
"""
import sympy as sp

g, A, c1, c2, z, vd, dyd, a = sp.symbols('g A c1 c2 z v_d dy_d alpha', real=True)
s = sp.sin(a)
w = A * s + c1
l = g / (A * w) + c2 / sp.sqrt(w)
ldot = -g * sp.cos(a) / w - A * c2 * sp.cos(a) / (2 * sp.sqrt(w))

# ldot is dl/dt with alphadot = w: check it.
assert sp.simplify(sp.diff(l, a) * w - ldot) == 0

vx = -ldot * sp.cos(a) + l * w * sp.sin(a)
vy = ldot * sp.sin(a) + l * w * sp.cos(a)

# Substitute s -> (z^2 - c1)/A, cos^2 -> 1 - s^2 (vx is even in cos, vy odd).
S = (z**2 - c1) / A
def in_z(expr):
    e = expr.subs(sp.cos(a)**2, 1 - sp.sin(a)**2)
    e = e.subs(sp.sqrt(A * sp.sin(a) + c1), z).subs(A * sp.sin(a) + c1, z**2)
    return sp.simplify(e.subs(sp.sin(a), S))

c4sq = A**2 - c1**2
vx_z = in_z(sp.expand(vx))
vx_compact = (g * c1 + g * c4sq / z**2 + A * c2 / 2 * (c4sq / z + z**3)) / A**2
assert sp.simplify(vx_z - vx_compact) == 0, 'vx compact form'

# vy / cos(alpha)
f = sp.simplify(vy / sp.cos(a))
f_z = in_z(f)
f_compact = (A * c2 * z**3 + A * c1 * c2 * z + 2 * g * c1) / (2 * A * z**2)
assert sp.simplify(f_z - f_compact) == 0, 'vy compact form'

# Eq (10): vx = v_d, times 2 A^2 z^2.
p10 = sp.Poly(sp.expand((vx_compact - vd) * 2 * A**2 * z**2), z)
print('eq (10) polynomial, ascending powers of z:')
for k, coef in enumerate(reversed(p10.all_coeffs())):
    print(f'  z^{k}: {sp.factor(coef)}')

# Eq (13): l s + (1 - s^2) f^2 / (2 g) = dy_d.
l_z = g / (A * z**2) + c2 / z
dy = l_z * S + (1 - S**2) * f_compact**2 / (2 * g)
# common denominator: 8 g A^4 z^4 (f^2 has 4 A^2 z^4, (1-S^2) has A^2)
num = sp.expand(sp.simplify((dy - dyd) * 8 * g * A**4 * z**4))
p13 = sp.Poly(num, z)
print('eq (13) polynomial, ascending powers of z (degree %d):' % p13.degree())
for k, coef in enumerate(reversed(p13.all_coeffs())):
    print(f'  z^{k}: {sp.expand(coef)}')

# Numeric spot check against the alpha form.
vals = {g: 9.81, A: -3.7, c1: 9.2, c2: 0.31, a: 2.1}
zz = sp.sqrt((A * sp.sin(a) + c1).subs(vals))
num_vx = vx.subs(vals).evalf()
num_dy = (l * s + vy**2 / (2 * g)).subs(vals).evalf()
assert abs(vx_compact.subs(vals).subs(z, zz).evalf() - num_vx) < 1e-12
assert abs(dy.subs(vals).subs(z, zz).evalf() - num_dy) < 1e-12
print('checks passed')
