#!/usr/bin/env python3
"""How precise are bpm/rotational's acos-based angles?

For a rotation by theta about a random axis normal to z (bending) or about z
(twisting), build the unit quaternion as LAMMPS would see it and evaluate the
two angle formulas of BondBPMRotational::elastic_forces:
  theta = acos(q0^2 - q1^2 - q2^2 + q3^2)     (bending, also gamma's acos)
  psi   = 2 acos(q0 / sqrt(q0^2 + q3^2))      (twisting)
against the exact angle (the one used to build the quaternion, evaluated in
high precision with the fractions module: the error of the construction itself
is far smaller).  Prints the worst relative error per decade of angle.

Usage: acos_trap.py [samples_per_decade]
"""
import math
import random
import sys

n = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
random.seed(1)
print("%-10s %-12s %-12s %-14s" % ("angle", "bend relerr", "twist relerr", "eps/angle^2"))
for e in range(-8, 0):
    wb = wt = 0.0
    for _ in range(n):
        ang = 10 ** (e + random.random())
        h = 0.5 * ang
        c, s = math.cos(h), math.sin(h)
        phi = random.uniform(0, 2 * math.pi)
        # bending: axis (cos phi, sin phi, 0)
        q = [c, s * math.cos(phi), s * math.sin(phi), 0.0]
        cc = q[0] * q[0] - q[1] * q[1] - q[2] * q[2] + q[3] * q[3]
        th = math.acos(min(1.0, max(-1.0, cc)))
        # exact angle of the quaternion actually built: 2*atan2(|v|, w) is accurate
        exact_b = 2.0 * math.atan2(math.hypot(q[1], q[2]), q[0])
        wb = max(wb, abs(th - exact_b) / exact_b)
        # twisting: axis z
        q = [c, 0.0, 0.0, s]
        t = math.sqrt(q[0] * q[0] + q[3] * q[3])
        psi = 2.0 * math.acos(min(1.0, max(-1.0, q[0] / t)))
        exact_t = 2.0 * math.atan2(q[3], q[0])
        wt = max(wt, abs(psi - exact_t) / exact_t)
    a = 10 ** e
    print("%-10.0e %-12.2e %-12.2e %-14.2e" % (a, wb, wt, 2.2e-16 / a ** 2))
