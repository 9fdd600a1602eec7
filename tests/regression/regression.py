#!/usr/bin/python3
"""chainFoam regression suite: the quantities of each tutorial's test mode
(./Allrun -test), their stored references and the comparison.

  regression.py extract <tutorial> <case>   print the quantities (JSON)
  regression.py compare <tutorial> <case>   compare with references/<tutorial>.json;
                                            exit 1 naming every quantity that differs
  regression.py update  <tutorial> <case>   write references/<tutorial>.json
  regression.py check                       every tutorial has a test mode, a ParaView
                                            picture, an extractor, references and tolerances

Tolerances are in tolerances.json (hand-written; README.md gives where each
comes from), never in the generated references, so regenerating the
references cannot loosen them. A quantity is a number or a series (values
at abscissae); a series passes when every point is within tolerance of the
reference interpolated at its abscissa.
"""
import datetime
import fnmatch
import glob
import json
import os
import re
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, '..', '..'))
sys.path.insert(0, os.path.join(ROOT, 'etc', 'python'))
import chainFoamIO as io  # noqa: E402

REFS = os.path.join(HERE, 'references')


def series(x, y):
    return {'x': [float(a) for a in x], 'y': [float(b) for b in y]}


def ledger_quantities(case):
    """The final row of the ledger (counts and masses), and the largest
    mass imbalance over the run."""
    L = io.read_ledger(case)
    q = {}
    for k, v in L.items():
        if k == 'time':
            continue
        if k == 'massImbalance':
            q['ledger.maxMassImbalance'] = float(np.max(np.abs(v)))
        else:
            q['ledger.' + k] = float(v[-1])
    q['ledger.endTime'] = float(L['time'][-1])
    return q


def summary_table(path):
    """A one-row table with a '# name name ...' header (mixingSummary.dat),
    or 'name value' lines (riserSummary.dat)."""
    lines = [l for l in open(path) if l.strip()]
    data = [l for l in lines if not l.startswith('#')]
    if len(data) == 1:
        names = lines[[i for i, l in enumerate(lines) if l.startswith('#')][-1]].lstrip('#').split()
        return dict(zip(names, (float(v) for v in data[0].split())))
    return {l.split()[0]: float(l.split()[1]) for l in data}


def binned(x, y, nBins, lo, hi):
    """Means of y over nBins equal bins of x in [lo, hi]: noise of single
    cells averaged out, the shape kept."""
    edges = np.linspace(lo, hi, nBins + 1)
    xc, yc = [], []
    for a, b in zip(edges[:-1], edges[1:]):
        m = (x >= a) & (x < b)
        if m.any():
            xc.append(0.5*(a + b))
            yc.append(float(np.mean(y[m])))
    return np.array(xc), np.array(yc)


# ---- one extractor per tutorial ---------------------------------------------

def extract_rotaryDrum(case):
    q = ledger_quantities(case)
    s = summary_table(os.path.join(case, 'mixingSummary.dat'))
    q['mixing.M_start'] = s['M_start']
    q['mixing.M_end'] = s['M_end']
    q['mixing.rate_per_rev'] = s['k[1/rev]']
    q['mixing.revolutions'] = s['revolutions']
    rows = []
    for f in glob.glob(os.path.join(case, 'postProcessing', 'lagrangian', 'chainCloud',
                                    'mixing', '*', 'lacey.dat')):
        rows.append(io.read_table(f))
    tab = np.vstack(rows)
    tab = tab[np.unique(tab[:, 0], return_index=True)[1]]
    props = open(os.path.join(case, 'constant', 'chainCloudProperties')).read()
    t0 = float(re.search(r'^startTime\s+([0-9.eE+-]+);', props, re.M).group(1))
    turning = tab[:, 0] >= t0 - 1e-9
    q['mixing.laceySeries'] = series(tab[turning, 0] - t0, tab[turning, 1])
    return q


def extract_riser(case):
    q = ledger_quantities(case)
    s = summary_table(os.path.join(case, 'riserSummary.dat'))
    for k in ('chainsInRiser_mean', 'solidsFraction_mean', 'outflow_chains_per_s',
              'residenceTime_mean_s', 'pressureDrop_Pa', 'solidsWeightPerArea_Pa',
              'clustersPerFrame_mean', 'clusterArea_mean_m2', 'lifetime_mean_s'):
        q['riser.' + k] = s[k]
    text = open(os.path.join(case, 'profiles.dat')).read().split('# lateral')
    ax = np.loadtxt(text[0].splitlines(), comments='#')
    lat = np.loadtxt(text[1].splitlines()[1:])
    H = ax[-1, 0] + ax[0, 0]
    W = lat[-1, 0] + lat[0, 0]
    # profiles normalised by their mean (shape), in 10 bins of height and
    # 5 of width; the level is riser.solidsFraction_mean
    x, y = binned(ax[:, 0]/H, ax[:, 1]/np.mean(ax[:, 1]), 10, 0, 1)
    q['riser.axialProfile'] = series(x, y)
    x, y = binned(lat[:, 0]/W, lat[:, 1]/np.mean(lat[:, 1]), 5, 0, 1)
    q['riser.lateralProfile'] = series(x, y)
    return q


def extract_laminarChannel(case):
    err = float(open(os.path.join(case, 'postProcessing', 'profileError.dat')).read().split()[-1])
    return {'channel.profileMaxError': err}


EXTRACTORS = {
    'rotaryDrum': extract_rotaryDrum,
    'riser': extract_riser,
    'laminarChannel': extract_laminarChannel,
}


# ---- comparison -------------------------------------------------------------

def load_tolerances(tutorial):
    tol = json.load(open(os.path.join(HERE, 'tolerances.json')))
    return tol.get(tutorial, {})


def tolerance_for(name, tols):
    for pattern, t in tols.items():
        if pattern.startswith('_'):
            continue
        if fnmatch.fnmatchcase(name, pattern):
            return t
    return None


def within(ref, val, t):
    """(ok, difference, allowed) for numbers; for series the worst point."""
    a, r = t.get('abs', 0.0), t.get('rel', 0.0)
    if isinstance(ref, dict):
        xr, yr = np.array(ref['x']), np.array(ref['y'])
        xv, yv = np.array(val['x']), np.array(val['y'])
        # compare over the common range of abscissae
        m = (xv >= xr.min() - 1e-9) & (xv <= xr.max() + 1e-9)
        if m.sum() < max(2, 0.8*len(xr)):
            return False, float('inf'), 0.0, None
        yi = np.interp(xv[m], xr, yr)
        d = np.abs(yv[m] - yi)
        allow = a + r*np.abs(yi)
        k = int(np.argmax(d - allow))
        return bool(np.all(d <= allow)), float(d[k]), float(allow[k]), float(xv[m][k])
    d = abs(val - ref)
    allow = a + r*abs(ref)
    return d <= allow, d, allow, None


def compare(tutorial, case):
    refPath = os.path.join(REFS, tutorial + '.json')
    if not os.path.exists(refPath):
        print('regression %s: FAIL: no reference %s (make it: tests/regression/run --update %s)'
              % (tutorial, os.path.relpath(refPath, ROOT), tutorial))
        return 1
    ref = json.load(open(refPath))['quantities']
    val = EXTRACTORS[tutorial](case)
    tols = load_tolerances(tutorial)
    fails = 0
    print('regression %s: %d quantities against %s' % (tutorial, len(ref), os.path.relpath(refPath, ROOT)))
    print('  %-34s %14s %14s %12s %12s' % ('quantity', 'reference', 'this run', '|difference|', 'allowed'))
    for name in sorted(set(ref) | set(val)):
        if name not in val:
            print('  %-34s FAIL: not produced by this run' % name)
            fails += 1
            continue
        if name not in ref:
            print('  %-34s FAIL: no reference (regenerate: tests/regression/run --update %s)' % (name, tutorial))
            fails += 1
            continue
        t = tolerance_for(name, tols)
        if t is None:
            print('  %-34s FAIL: no tolerance in tests/regression/tolerances.json' % name)
            fails += 1
            continue
        ok, d, allow, at = within(ref[name], val[name], t)
        if isinstance(ref[name], dict):
            shown = ('series (%d)' % len(ref[name]['y']), 'worst at %.4g' % at if at is not None else 'range differs')
        else:
            shown = ('%.6g' % ref[name], '%.6g' % val[name])
        print('  %-34s %14s %14s %12.4g %12.4g  %s' % (name, shown[0], shown[1], d, allow,
                                                      'ok' if ok else 'FAIL'))
        fails += 0 if ok else 1
    print('regression %s: %s' % (tutorial, 'passed' if fails == 0 else '%d quantities differ: FAILED' % fails))
    return 1 if fails else 0


def update(tutorial, case):
    val = EXTRACTORS[tutorial](case)
    try:
        commit = subprocess.run(['git', '-C', ROOT, 'rev-parse', '--short', 'HEAD'],
                                capture_output=True, text=True).stdout.strip()
    except OSError:
        commit = ''
    os.makedirs(REFS, exist_ok=True)
    out = {'tutorial': tutorial, 'mode': './Allrun -test',
           'generated': datetime.datetime.utcnow().strftime('%Y-%m-%dT%H:%M:%SZ'),
           'commit': commit, 'quantities': val}
    path = os.path.join(REFS, tutorial + '.json')
    json.dump(out, open(path, 'w'), indent=1, sort_keys=True)
    print('regression %s: wrote %s (%d quantities)' % (tutorial, os.path.relpath(path, ROOT), len(val)))
    tols = load_tolerances(tutorial)
    missing = [n for n in val if tolerance_for(n, tols) is None]
    for n in missing:
        print('regression %s: FAIL: no tolerance for %s in tests/regression/tolerances.json' % (tutorial, n))
    return 1 if missing else 0


def tutorials():
    return sorted(os.path.basename(os.path.dirname(p))
                  for p in glob.glob(os.path.join(ROOT, 'tutorials', '*', 'Allrun')))


def check():
    """Every tutorial has a test mode, a ParaView picture in its Allrun (or
    the Allrun.post it runs), an
    extractor, references and a tolerance for each of its quantities."""
    fails = []
    for t in tutorials():
        allrun = open(os.path.join(ROOT, 'tutorials', t, 'Allrun')).read()
        if 'isTest' not in allrun:
            fails.append('%s: its Allrun has no -test mode (isTest "$@")' % t)
        par = os.path.join(ROOT, 'tutorials', t, 'Allrun-parallel')
        if os.path.exists(par) and 'isTest' not in open(par).read():
            fails.append('%s: its Allrun-parallel has no -test mode (isTest "$@")' % t)
        # (the picture in Allrun itself or in the Allrun.post it runs)
        post = os.path.join(ROOT, 'tutorials', t, 'Allrun.post')
        pictures = allrun
        if os.path.exists(post) and re.search(r'^\s*\./Allrun\.post\b', allrun, re.M):
            pictures += open(post).read()
        if 'etc/paraview/' not in pictures:
            fails.append('%s: its Allrun renders no ParaView picture (etc/paraview/renderChains.py; in Allrun or the Allrun.post it runs)' % t)
        if t not in EXTRACTORS:
            fails.append('%s: no extractor in tests/regression/regression.py' % t)
        ref = os.path.join(REFS, t + '.json')
        if not os.path.exists(ref):
            fails.append('%s: no reference tests/regression/references/%s.json' % (t, t))
        else:
            tols = load_tolerances(t)
            for n in json.load(open(ref))['quantities']:
                if tolerance_for(n, tols) is None:
                    fails.append('%s: no tolerance for %s' % (t, n))
    for t in EXTRACTORS:
        if t not in tutorials():
            fails.append('%s: an extractor for a tutorial that does not exist' % t)
    print('regression check: %d tutorials: %s' % (len(tutorials()), ' '.join(tutorials())))
    for f in fails:
        print('FAIL:', f)
    print('regression check: ' + ('every tutorial has a regression test' if not fails else 'FAILED'))
    return 1 if fails else 0


if __name__ == '__main__':
    a = sys.argv[1:]
    if a[:1] == ['check']:
        sys.exit(check())
    if len(a) != 3 or a[0] not in ('extract', 'compare', 'update') or a[1] not in EXTRACTORS:
        print(__doc__)
        print('tutorials with an extractor: ' + ' '.join(sorted(EXTRACTORS)))
        sys.exit(2)
    cmd, tut, case = a
    try:
        EXTRACTORS[tut](case)
    except Exception as e:      # a missing or broken output of the run
        print('regression %s: FAIL: cannot read the outputs of %s: %s: %s'
              % (tut, case, type(e).__name__, e))
        sys.exit(1)
    if cmd == 'extract':
        print(json.dumps(EXTRACTORS[tut](case), indent=1, sort_keys=True))
        sys.exit(0)
    sys.exit(compare(tut, case) if cmd == 'compare' else update(tut, case))
