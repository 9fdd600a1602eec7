#!/usr/bin/python3
"""Check the developed outlet profile of the laminar channel against the
analytic plane Poiseuille profile and plot it. Exit 1 if off by > 2 %."""
import os
import re
import sys

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

H, Umean, xProbe = 0.01, 0.01, 0.0805


def latest_time():
    times = [d for d in os.listdir(".") if re.fullmatch(r"[0-9.eE+-]+", d) and d != "0"]
    return max(times, key=float)


def read_internal(path):
    text = open(path).read()
    body = text[text.index("internalField"):]
    n = int(re.search(r"nonuniform\s+List<\w+>\s*(\d+)", body).group(1))
    start = body.index("(", body.index(str(n))) + 1
    vals = re.findall(r"\(([^()]*)\)", body[start - 1:])[:n]
    return np.array([[float(x) for x in v.split()] for v in vals])


t = latest_time()
U = read_internal(os.path.join(t, "U"))
C = read_internal(os.path.join(t, "C"))
dx = 0.1/100
sel = np.abs(C[:, 0] - xProbe) < 0.5*dx
y, ux = C[sel, 1], U[sel, 0]
order = np.argsort(y)
y, ux = y[order], ux[order]
exact = 1.5*Umean*(1 - (2*y/H - 1)**2)
err = np.max(np.abs(ux - exact))/(1.5*Umean)

os.makedirs("postProcessing", exist_ok=True)
yy = np.linspace(0, H, 200)
plt.plot(1.5*Umean*(1 - (2*yy/H - 1)**2)*1e3, yy*1e3, "k-", label="analytic")
plt.plot(ux*1e3, y*1e3, "o", label=f"icoFoam, t = {t} s")
plt.xlabel("u [mm/s]")
plt.ylabel("y [mm]")
plt.title(f"Plane Poiseuille profile at x = {xProbe*1e3:.1f} mm (max error {100*err:.2f} %)")
plt.legend()
plt.savefig("postProcessing/profile.png", dpi=100)
with open("postProcessing/profileError.dat", "w") as f:
    f.write(f"maxRelativeError {err:.6e}\n")
print(f"max |u - u_exact| / u_max = {err:.4e} at t = {t}")
sys.exit(0 if err < 0.02 else 1)
