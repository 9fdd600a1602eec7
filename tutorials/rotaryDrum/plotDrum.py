#!/usr/bin/python3
"""rotaryDrum: plots, pictures and self-checks after a run.

  mixingIndex.png       Lacey index against time and revolutions, with the
                        fitted M(t) = 1 - (1 - M0) exp(-k (t - t0))
  images/bed_<t>.png    the coloured bed at the written times closest to
                        0, 1, 2, ... revolutions after the drum starts
  checks                the ledger balances; the bed mixes (Lacey index
                        rises from below 0.3 to above 0.5); Fr < 1
Exit status 1 if a check fails.
"""
import os
import re
import sys
import numpy as np
sys.path.insert(0, os.path.join(os.environ.get('CHAINFOAM_PROJECT_DIR',
                                os.path.join(os.path.dirname(__file__), '..', '..')),
                                'etc', 'python'))
import chainFoamIO as io
import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt
from matplotlib.collections import LineCollection

case = sys.argv[1] if len(sys.argv) > 1 else '.'
props = open(os.path.join(case, 'constant', 'chainCloudProperties')).read()


def entry(key, text=props):
    m = re.search(r'^\s*' + key + r'\s+([-+0-9.eE]+)\s*;', text, re.M)
    return float(m.group(1)) if m else None


rpm = entry('rpm')
t0 = entry('startTime')
flights = re.search(r'flights\s*\{([^}]*)\}', props)
nFlights = int(entry('number', flights.group(1))) if flights else 0
hFlight = entry('height', flights.group(1)) if flights else 0.0
R = entry('R', open(os.path.join(case, 'system', 'blockMeshDict')).read())
omega = rpm*2*np.pi/60
period = 60.0/rpm
Fr = omega**2*R/9.81
failures = []

# ---- mixing index ----------------------------------------------------------
pp = os.path.join(case, 'postProcessing', 'lagrangian', 'chainCloud')
mixDir = os.path.join(pp, 'mixing')
lacey = None
for sub in sorted(os.listdir(mixDir)) if os.path.isdir(mixDir) else []:
    f = os.path.join(mixDir, sub, 'lacey.dat')
    if os.path.exists(f):
        tab = io.read_table(f)
        lacey = tab if lacey is None else np.vstack([lacey, tab])
if lacey is None or len(lacey) == 0:
    print('plotDrum: no Lacey index series found')
    sys.exit(1)
t, M = lacey[:, 0], lacey[:, 1]
turning = t >= t0 - 1e-9
tt, MM = t[turning], M[turning]

# fit on M < 0.9, as the cloud function does
fit = MM < 0.9
k, M0 = 0.0, MM[0] if len(MM) else 0
if fit.sum() >= 2:
    A = np.vstack([np.ones(fit.sum()), tt[fit] - tt[0]]).T
    coef, *_ = np.linalg.lstsq(A, np.log(np.maximum(1 - MM[fit], 1e-12)), rcond=None)
    k, M0 = -coef[1], 1 - np.exp(coef[0])
revs = (tt - t0)/period

fig, ax = plt.subplots(figsize=(7, 4.5))
ax.plot(revs, MM, 'k.-', lw=1, ms=3, label='Lacey index (segments, %s)' % 'cells 0.015 m')
for c, col in enumerate(['r', 'g', 'b']):
    if lacey.shape[1] > 2 + c:
        ax.plot(revs, lacey[turning, 2 + c], col + '-', lw=0.8, alpha=0.6,
                label=['red', 'green', 'blue'][c] + ' vs rest')
if k > 0:
    ax.plot(revs, 1 - (1 - M0)*np.exp(-k*(tt - tt[0])), 'm--',
            label='fit k = %.3f 1/s = %.3f per rev' % (k, k*period))
ax.set_xlabel('revolutions')
ax.set_ylabel('Lacey mixing index M')
ax.set_ylim(-0.1, 1.1)
ax.grid(alpha=0.3)
ax.set_title('Rotary drum: %d chains, %g rpm (Fr = %.3f), %d flights of %g m'
             % (0, rpm, Fr, nFlights, hFlight), fontsize=9)
ax.legend(fontsize=8, loc='lower right')

# ---- the bed ---------------------------------------------------------------
times = io.time_dirs(case)
times = [x for x in times if os.path.isdir(io.cloud_dir(case, x))]
chosen = []
for n in range(0, 100):
    target = t0 + n*period
    if not times or target > float(times[-1]) + 1e-9:
        break
    best = min(times, key=lambda x: abs(float(x) - target))
    if best not in chosen:
        chosen.append(best)
os.makedirs(os.path.join(case, 'images'), exist_ok=True)
nChains = 0
filling = float('nan')
for tn in chosen:
    ch = io.read_chains(case, tn)
    nChains = len(ch['typeId'])
    a, b, col = io.segments(ch)
    if tn == chosen[0]:
        # filling degree: the share of the section covered by the bed when
        # the drum starts, counted on 6 mm cells holding a segment centre
        h = 0.006
        cen = 0.5*(a + b)[:, :2]
        ij = set(map(tuple, np.floor(cen/h).astype(int)))
        filling = len(ij)*h*h/(np.pi*R*R)
    fig2, ax2 = plt.subplots(figsize=(6, 6))
    colours = np.array(['#d62728', '#2ca02c', '#1f77b4'])[np.clip(col, 0, 2)]
    ax2.add_collection(LineCollection(np.stack([a[:, :2], b[:, :2]], axis=1),
                                      colors=colours, linewidths=1.2))
    th = np.linspace(0, 2*np.pi, 361)
    ax2.plot(R*np.cos(th), R*np.sin(th), 'k-', lw=1)
    turned = omega*max(float(tn) - t0, 0)
    for j in range(nFlights):
        ang = 2*np.pi*j/nFlights + turned
        e = np.array([np.cos(ang), np.sin(ang)])
        p0, p1 = R*e, (R - hFlight)*e
        ax2.plot([p0[0], p1[0]], [p0[1], p1[1]], 'k-', lw=2.5)
    ax2.set_aspect('equal')
    ax2.set_xlim(-1.05*R, 1.05*R)
    ax2.set_ylim(-1.05*R, 1.05*R)
    ax2.set_axis_off()
    ax2.set_title('t = %s s, %.2f revolutions' % (tn, (float(tn) - t0)/period))
    fig2.savefig(os.path.join(case, 'images', 'bed_%s.png' % tn), dpi=110)
    plt.close(fig2)
ax.set_title(ax.get_title().replace('0 chains', '%d chains' % nChains), fontsize=9)
fig.tight_layout()
fig.savefig(os.path.join(case, 'mixingIndex.png'), dpi=120)

# ---- checks ----------------------------------------------------------------
ledgerDir = os.path.join(pp, 'ledger')
for sub in sorted(os.listdir(ledgerDir)):
    L = io.read_table(os.path.join(ledgerDir, sub, 'ledger.dat'))
    # columns: time, (n,m) initial, (n,m) per injector..., (n,m) inDomain, ...
    if np.any(np.abs(L[:, -1]) > 1e-12*np.maximum(L[:, 4], 1e-30) + 1e-15):
        failures.append('ledger mass imbalance %g kg' % np.abs(L[:, -1]).max())
print('Drum: %d chains, %g rpm, Fr = %.3f, %d flights of %g m, R = %g m, filling degree %.3f'
      % (nChains, rpm, Fr, nFlights, hFlight, R, filling))
print('Lacey index: %.3f at the start of rotation, %.3f after %.2f revolutions'
      % (MM[0], MM[-1], revs[-1]))
print('Mixing rate k = %.4f 1/s = %.4f per revolution (fit on M < 0.9, %d points)'
      % (k, k*period, fit.sum()))
with open(os.path.join(case, 'mixingSummary.dat'), 'w') as f:
    f.write('# rpm Fr nFlights flightHeight nChains fillingDegree M_start M_end revolutions k[1/s] k[1/rev]\n')
    f.write('%g %g %d %g %d %g %g %g %g %g %g\n'
            % (rpm, Fr, nFlights, hFlight, nChains, filling, MM[0], MM[-1], revs[-1], k, k*period))
if Fr >= 1:
    failures.append('Froude number %.2f >= 1: the bed would centrifuge' % Fr)
if revs[-1] >= 1 and not (MM[0] < 0.3 and MM[-1] > 0.5):
    failures.append('the bed did not mix: M from %.3f to %.3f' % (MM[0], MM[-1]))
for f in failures:
    print('FAIL: ' + f)
if not failures:
    print('Drum checks passed')
sys.exit(1 if failures else 0)
