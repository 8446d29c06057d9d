#!/usr/bin/env python3
"""Writes fresnel_mpmath.json: Fresnel C/S and generalised X_k/Y_k at 30 digits (mpmath).

Run once by hand (`python3 make_fresnel_reference.py`); the tests only read the JSON.
"""
import json
import mpmath as mp

mp.mp.dps = 30
xs = [0.0, 1e-8, 0.1, 0.5, 1.0, 1.4999, 1.5, 1.5001, 2.0, 3.3, 5.0, 10.0, 37.5, 100.0, -0.7, -4.2]
cs = []
for x in xs:
    cs.append([x, float(mp.fresnelc(x)), float(mp.fresnels(x))])

abcs = []
for a in [0.0, 1e-9, -1e-4, 0.01, 0.3, -0.99, 0.999999, 1.0, -1.000001, 2.5, -7.0, 30.0, -120.0]:
    for b in [0.0, 1e-7, -0.4, 2.0, -6.5, 15.0, -40.0]:
        for c in [0.0, 1.1]:
            row = [a, b, c]
            for k in range(3):
                f = lambda t: t**k * mp.cos(a * t * t / 2 + b * t + c)
                g = lambda t: t**k * mp.sin(a * t * t / 2 + b * t + c)
                n = max(4, int(abs(a) + abs(b)) // 2)
                pts = mp.linspace(0, 1, n + 1)
                row.append(float(mp.quad(f, pts)))
                row.append(float(mp.quad(g, pts)))
            abcs.append(row)
json.dump({"source": "mpmath 30 digits", "fresnel_cs": cs,
           "generalized_columns": ["a", "b", "c", "X0", "Y0", "X1", "Y1", "X2", "Y2"],
           "generalized": abcs}, open("fresnel_mpmath.json", "w"), indent=0)
