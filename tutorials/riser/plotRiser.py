#!/usr/bin/python3
"""Riser post-processing: solids concentration, profiles, residence time,
clusters, pressure drop; plots and riserSummary.dat; checks the ledger.

Run in the case after chainPimpleFoam:  /usr/bin/python3 ./plotRiser.py
Options: --window T0 (start of the statistics window; default the
series' startTime), --n N (cluster threshold: mean + N std; default 2).

Cluster criterion (Sharma et al. 2000, Powder Technol. 111 114, after
Soong et al. 1994; PHYSICS.md 3): in a frame, a cell belongs to a cluster
when its solids fraction exceeds its own time mean plus n standard
deviations (n = 2) and also twice the riser's mean solids fraction (a
floor that keeps the dilute core's noise out); clusters are the
8-connected groups of such cells whose area is at least the square of a
fibre length (15 mm)^2; they are followed from frame to frame by overlap
(a cluster that overlaps one of the previous frame continues it), and
their lifetime is the time between their first and last frame.
"""
import sys, os, glob, argparse, time
sys.path.insert(0, os.path.join(os.environ.get('CHAINFOAM_PROJECT_DIR',
                os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..')), 'etc', 'python'))
import numpy as np
import matplotlib
matplotlib.use('Agg')
import matplotlib.pyplot as plt
import chainFoamIO as io

ap = argparse.ArgumentParser()
ap.add_argument('--window', type=float, default=None)
ap.add_argument('--n', type=float, default=2.0)
ap.add_argument('--fibreLength', type=float, default=0.015)
args = ap.parse_args()
t_start = time.time()
fails = []

def latest(pattern):
    files = sorted(glob.glob(pattern), key=lambda f: float(f.split('/')[-2]))
    if not files:
        sys.exit('plotRiser: no %s (has the solver run?)' % pattern)
    return files

# ---- ledger: chains in the riser, fed and left; balance
def ledger():
    rows, hdr = [], None
    for f in latest('postProcessing/lagrangian/chainCloud/ledger/*/ledger.dat'):
        for l in open(f):
            if l.startswith('# time'): hdr = l.split()[1:]
            elif not l.startswith('#') and l.strip(): rows.append([float(x) for x in l.split()])
    L = np.array(rows)
    L = L[np.unique(L[:, 0], return_index=True)[1]]
    return {k: L[:, i] for i, k in enumerate(hdr)}
led = ledger()
t = led['time']
inj = [k for k in led if k.startswith('n_injected_')]
n_in, m_in = led['n_inDomain'], led['m_inDomain']
n_fed = sum(led[k] for k in inj)
n_out = sum(led[k] for k in led if k.startswith('n_left_'))
n_rm = sum(led[k] for k in led if k.startswith('n_removed_'))
imb = led['n_initial'] + n_fed - n_in - n_out - n_rm
print('ledger: %d chains fed, %d in the riser, %d left, %d removed at t = %g s; '
      'largest count imbalance %d' % (n_fed[-1], n_in[-1], n_out[-1], n_rm[-1], t[-1], np.abs(imb).max()))
if np.abs(imb).max() != 0: fails.append('chain ledger does not balance')

# ---- the solids fraction series
sdir = os.path.dirname(latest('postProcessing/lagrangian/chainCloud/series/*/alpha.dat')[-1])
C = np.loadtxt(os.path.join(sdir, 'cells.dat'))
A = []
for f in latest('postProcessing/lagrangian/chainCloud/series/*/alpha.dat'):
    A.append(np.loadtxt(f, ndmin=2))
A = np.vstack(A)
A = A[np.unique(A[:, 0], return_index=True)[1]]
ts, A = A[:, 0], A[:, 1:]
t0 = args.window if args.window is not None else ts[0]
keep = ts >= t0 - 1e-9
ts, A = ts[keep], A[keep]
if len(ts) < 10:
    sys.exit('plotRiser: only %d frames in the window from %g s' % (len(ts), t0))
x, y = C[:, 0], C[:, 1]
xs, ys = np.unique(x.round(9)), np.unique(y.round(9))
nx, ny = len(xs), len(ys)
ix = np.searchsorted(xs, x.round(9)); iy = np.searchsorted(ys, y.round(9))
dx, dy = xs[1] - xs[0], ys[1] - ys[0]
W, H = xs[-1] + dx/2, ys[-1] + dy/2
frames = np.full((len(ts), ny, nx), np.nan)
frames[:, iy, ix] = A
print('solids fraction series: %d frames, %.3g - %.3g s, %d x %d cells' % (len(ts), ts[0], ts[-1], nx, ny))

mean = frames.mean(axis=0)
std = frames.std(axis=0)
amean = np.nanmean(mean)
axial = mean.mean(axis=1)                       # over the width, per height
mid = (ys > 0.25*H) & (ys < 0.75*H)
lateral = mean[mid].mean(axis=0)                # over the middle half height
np.savetxt('profiles.dat', np.column_stack([ys, axial]), header='axial profile: y [m], time-mean solids fraction averaged over the width (lateral profile below as x, value)')
with open('profiles.dat', 'a') as f:
    f.write('# lateral profile (0.25 H < y < 0.75 H): x [m], time-mean solids fraction\n')
    np.savetxt(f, np.column_stack([xs, lateral]))

# ---- clusters
thr = mean + args.n*std
floor = 2*amean
Amin = args.fibreLength**2
minCells = int(np.ceil(Amin/(dx*dy)))
def components(mask):
    lab = np.zeros(mask.shape, int); n = 0
    for j0, i0 in zip(*np.nonzero(mask)):
        if lab[j0, i0]: continue
        n += 1; stack = [(j0, i0)]; lab[j0, i0] = n
        while stack:
            j, i = stack.pop()
            for dj in (-1, 0, 1):
                for di in (-1, 0, 1):
                    jj, ii = j + dj, i + di
                    if 0 <= jj < mask.shape[0] and 0 <= ii < mask.shape[1] and mask[jj, ii] and not lab[jj, ii]:
                        lab[jj, ii] = n; stack.append((jj, ii))
    return lab, n
tracks = {}            # id -> [first time, last time, sizes, fractions, heights]
prev, prevIds, nextId = None, {}, 0
perFrame, sizes, fracs = [], [], []
for k in range(len(ts)):
    f = frames[k]
    lab, n = components((f > thr) & (f > floor))
    ids = {}
    count = 0
    for c in range(1, n + 1):
        cells = lab == c
        nc = cells.sum()
        if nc < minCells: continue
        count += 1
        sizes.append(nc*dx*dy); fracs.append(f[cells].mean())
        tid = None
        if prev is not None:
            ov = prev[cells]; ov = ov[ov > 0]
            if ov.size:
                tid = prevIds.get(np.bincount(ov).argmax())
        if tid is None:
            tid = nextId; nextId += 1; tracks[tid] = [ts[k], ts[k], [], [], []]
        tracks[tid][1] = ts[k]; tracks[tid][2].append(nc*dx*dy); tracks[tid][3].append(f[cells].mean())
        tracks[tid][4].append((ys[np.nonzero(cells)[0]]).mean())
        ids[c] = tid
    perFrame.append(count)
    prev, prevIds = lab, ids
perFrame = np.array(perFrame)
dt_frame = np.diff(ts).mean()
life = np.array([v[1] - v[0] + dt_frame for v in tracks.values()]) if tracks else np.zeros(0)
cl = {
    'frames': len(ts), 'threshold_n': args.n, 'minArea_m2': Amin,
    'clustersPerFrame_mean': perFrame.mean(), 'timeFraction_withCluster': (perFrame > 0).mean(),
    'clusterArea_mean_m2': np.mean(sizes) if sizes else 0.0,
    'clusterSolidsFraction_mean': np.mean(fracs) if fracs else 0.0,
    'clusters_tracked': len(tracks), 'lifetime_mean_s': life.mean() if life.size else 0.0,
    'lifetime_max_s': life.max() if life.size else 0.0,
    'clusterFrequency_per_s': len(tracks)/max(ts[-1] - ts[0] + dt_frame, 1e-12),
}
with open('clusterStatistics.dat', 'w') as f:
    f.write('# cluster statistics: cell solids fraction > time mean + n std and > 2 x riser mean,\n'
            '# 8-connected, area >= fibre length^2, tracked by overlap between frames\n')
    for k, v in cl.items(): f.write('%s %.6g\n' % (k, v))
print('clusters: %.2f per frame (present in %.0f %% of frames), mean area %.3g m2, solids fraction '
      'inside %.3g (riser mean %.3g), %d tracked, mean lifetime %.3g s' % (
      cl['clustersPerFrame_mean'], 100*cl['timeFraction_withCluster'], cl['clusterArea_mean_m2'],
      cl['clusterSolidsFraction_mean'], amean, cl['clusters_tracked'], cl['lifetime_mean_s']))

# ---- residence time (outlet) and Little's law
E = []
for f in latest('postProcessing/lagrangian/chainCloud/exits/*/exits.dat'):
    for l in open(f):
        if l.startswith('#') or not l.strip(): continue
        a = l.split(); E.append((float(a[0]), a[2], float(a[3])))
res = np.array([e[2] for e in E if e[1] == 'outlet' and e[0] >= t0])
win = t >= t0
flux_out = (n_out[-1] - n_out[win][0])/max(t[-1] - t[win][0], 1e-12)
little = n_in[win].mean()/flux_out if flux_out > 0 else np.inf
print('residence time (outlet, t > %g s): %d chains, mean %.3f s, median %.3f s; '
      'Little\'s law (mean chains in riser / outflow rate) %.3f s' % (
      t0, res.size, res.mean() if res.size else np.nan, np.median(res) if res.size else np.nan, little))

# ---- pressure drop
P = np.vstack([io.read_table(f) for f in latest('postProcessing/pInlet/*/surfaceFieldValue.dat')])
rho = 1.205
pw = P[P[:, 0] >= t0]
dp = rho*pw[:, 1].mean() - rho*9.81*H if len(pw) else np.nan
g = 9.81
import re
depth = float(re.search(r'\bD\s+([0-9.eE+-]+);', open('system/blockMeshDict').read()).group(1))  # slab depth
Wa = m_in[win].mean()*g/(W*depth)
print('pressure drop (inlet - outlet, less the gas head): %.4g Pa; solids weight per area %.4g Pa' % (dp, Wa))

# ---- steady state: chains in the riser over the two halves of the window
half = t[win][len(t[win])//2]
n1, n2 = n_in[win & (t < half)].mean(), n_in[win & (t >= half)].mean()
steady = abs(n2 - n1)/max(n2, 1)
print('statistically steady: chains in the riser %.0f (first half of the window), %.0f (second), change %.1f %%' % (n1, n2, 100*steady))

with open('riserSummary.dat', 'w') as f:
    f.write('# riser summary over the window t >= %g s\n' % t0)
    for k, v in (('chainsInRiser_mean', n_in[win].mean()), ('solidsFraction_mean', amean),
                 ('outflow_chains_per_s', flux_out), ('residenceTime_mean_s', res.mean() if res.size else np.nan),
                 ('residenceTime_little_s', little), ('pressureDrop_Pa', dp),
                 ('solidsWeightPerArea_Pa', Wa),
                 ('steadyChange', steady)) + tuple(cl.items()):
        f.write('%s %.6g\n' % (k, v))

# ---- plots
os.makedirs('images', exist_ok=True)
ext = [0, W, 0, H]
fig, ax = plt.subplots(1, 5, figsize=(11, 7), gridspec_kw={'width_ratios': [1, 1, 1, 1, 2.2]})
vmax = np.nanpercentile(frames, 99.5)
for a, k in zip(ax[:3], (len(ts)//3, 2*len(ts)//3, len(ts) - 1)):
    im = a.imshow(frames[k], origin='lower', extent=ext, cmap='viridis', vmin=0, vmax=vmax, aspect='auto')
    a.set_title('t = %.2f s' % ts[k], fontsize=9); a.set_xticks([0, W])
ax[0].set_ylabel('height [m]')
im = ax[3].imshow(mean, origin='lower', extent=ext, cmap='viridis', vmin=0, vmax=np.nanmax(mean), aspect='auto')
ax[3].set_title('time mean', fontsize=9); ax[3].set_xticks([0, W])
ax[4].plot(axial, ys, 'k-'); ax[4].set_xlabel('solids fraction (width average)'); ax[4].set_title('axial profile', fontsize=9)
ax[4].set_ylim(0, H)
fig.colorbar(im, ax=ax[:4], shrink=0.6, label='solids volume fraction')
fig.savefig('images/solidsConcentration.png', dpi=110); plt.close(fig)

fig, ax = plt.subplots(1, 2, figsize=(10, 4))
ax[0].plot(xs, lateral, 'k-o', ms=3); ax[0].set_xlabel('x [m]'); ax[0].set_ylabel('time-mean solids fraction')
ax[0].set_title('lateral profile, %.2g < y < %.2g m' % (0.25*H, 0.75*H))
ax[1].plot(axial, ys, 'k-'); ax[1].set_xlabel('time-mean solids fraction'); ax[1].set_ylabel('y [m]')
ax[1].set_title('axial profile')
fig.tight_layout(); fig.savefig('profiles.png', dpi=110); plt.close(fig)

fig, ax = plt.subplots(1, 3, figsize=(13, 4))
ax[0].plot(t, n_in, 'k-', label='in the riser'); ax[0].plot(t, n_fed, 'b--', label='fed'); ax[0].plot(t, n_out, 'r--', label='left')
ax[0].axvline(t0, color='grey', lw=0.5); ax[0].set_xlabel('t [s]'); ax[0].set_ylabel('chains'); ax[0].legend()
if res.size: ax[1].hist(res, bins=40, color='grey')
ax[1].set_xlabel('residence time [s]'); ax[1].set_ylabel('chains'); ax[1].set_title('mean %.2f s' % (res.mean() if res.size else np.nan))
if sizes: ax[2].hist(np.array(sizes)*1e4, bins=30, color='grey')
ax[2].set_xlabel('cluster area [cm$^2$]'); ax[2].set_ylabel('clusters x frames')
ax[2].set_title('%.2f clusters per frame, lifetime %.3f s' % (cl['clustersPerFrame_mean'], cl['lifetime_mean_s']))
fig.tight_layout(); fig.savefig('riserStatistics.png', dpi=110); plt.close(fig)

# a frame with its clusters outlined
k = int(np.argmax(perFrame)) if perFrame.max() > 0 else len(ts) - 1
fig, ax = plt.subplots(figsize=(3, 8))
ax.imshow(frames[k], origin='lower', extent=ext, cmap='viridis', vmin=0, vmax=vmax, aspect='auto')
ax.contour(xs, ys, ((frames[k] > thr) & (frames[k] > floor)).astype(float), levels=[0.5], colors='r', linewidths=0.8)
ax.set_title('clusters at t = %.2f s' % ts[k], fontsize=9)
fig.tight_layout(); fig.savefig('images/clusters.png', dpi=110); plt.close(fig)

print('wrote profiles.dat, clusterStatistics.dat, riserSummary.dat, profiles.png, riserStatistics.png, '
      'images/solidsConcentration.png, images/clusters.png (%.1f s)' % (time.time() - t_start))
if res.size == 0: fails.append('no chain left through the outlet in the window')
for x in fails: print('FAIL:', x)
sys.exit(1 if fails else 0)
