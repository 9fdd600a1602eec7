#!/usr/bin/python3
"""Report of tests/benchmarks/run: reads its JSON lines ({"kind", "row"}) and
writes report.json and report.md (markdown) beside it."""
import datetime
import json
import os
import subprocess
import sys

src, out = sys.argv[1], sys.argv[2]
quick = '--quick' in sys.argv
here = os.path.dirname(os.path.abspath(out))
items = [json.loads(l) for l in open(src) if l.strip()]
core = []
flat = []
for x in items:
    if x['kind'] != 'core':
        continue
    r = x['row']
    if r.get('case') == 'flatness':
        flat.append(r)
        continue
    # a case timed in more than one round: the fastest counts, every
    # round's figure kept with it (and how the first round's bed settled)
    same = [c for c in core if all(c.get(k) == r.get(k) for k in ('case', 'dim', 'model', 'chains'))]
    if not same:
        r['rounds'] = [r['nsPerSegmentStep']]
        core.append(r)
        continue
    c = same[0]
    rounds = c['rounds'] + [r['nsPerSegmentStep']]
    if r['nsPerSegmentStep'] < c['nsPerSegmentStep']:
        for k in ('settleSteps', 'settled', 'bedFromFile'):
            if k in c:
                r[k] = c[k]
        core[core.index(c)] = r
        c = r
    c['rounds'] = rounds
tool = {x['row'].get('tool'): x['row'] for x in items if x['kind'] in ('liggghts', 'yade', 'dpmfoam')}
cpu = subprocess.run(['sh', '-c', "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"],
                     capture_output=True, text=True).stdout.strip()
targets = {'coreDense': 1e6, 'coreDilute': 3e6, 'flatWithin': 0.15, 'cheaperThanDPMFoam': 10,
           'cheaperThanYade': 3, 'withinOfLIGGGHTS': 4, 'couplingFractionMax': 0.15}


def find(case, dim, chains=None, model='impulse'):
    r = [x for x in core if x['case'] == case and x['dim'] == dim and x.get('model', 'impulse') == model
         and (chains is None or x['chains'] == chains)]
    return r[0] if r else None


def scaling(case, model='impulse'):
    r = sorted([x for x in core if x['case'] == case and x['dim'] == 2 and x.get('model', 'impulse') == model],
               key=lambda x: x['chains'])
    if len(r) < 2:
        return None
    ns = [x['nsPerSegmentStep'] for x in r]
    return {'chains': [x['chains'] for x in r], 'nsPerSegmentStep': ns, 'spread': max(ns)/min(ns) - 1}


rep = {'date': datetime.datetime.utcnow().isoformat() + 'Z', 'cpu': cpu, 'cores': 1, 'quick': quick,
       'targets': targets, 'core': core, 'others': tool}
rep['scaling'] = {'dilute': scaling('dilute'), 'dense': scaling('dense'),
                  'dense hertzMindlin': scaling('dense', 'hertzMindlin')}
# the sizes timed in turn in one process (chainCoreBenchmark flatness)
rep['flatness'] = {}
for m in sorted({r['model'] for r in flat}):
    r = sorted([x for x in flat if x['model'] == m], key=lambda x: x['chains'])
    med = [x['nsMedian'] for x in r]
    rep['flatness'][m] = {'chains': [x['chains'] for x in r], 'nsMedian': med,
                          'nsMin': [x['nsMin'] for x in r], 'nsPerRound': [x['nsPerRound'] for x in r],
                          'sweepsPerStep': [x['meanIterations'] for x in r],
                          'rounds': r[0]['rounds'], 'spreadMedian': max(med)/min(med) - 1}

# memory per chain: peak resident memory between the dilute 10,000 and 100,000 runs
m1, m2 = find('dilute', 2, 10000), find('dilute', 2, 100000)
if m1 and m2 and m1.get('peakMemoryKB', -1) > 0:
    rep['memoryPerChainKB'] = (m2['peakMemoryKB'] - m1['peakMemoryKB'])/(m2['chains'] - m1['chains'])

ratios = {}
ours3 = {m: find('dense', 3, 1000, m) for m in ('impulse', 'hertzMindlin')}
if 'yade' in tool:
    for m, r in ours3.items():
        if r:
            ratios['yade/' + m] = tool['yade']['nsPerSegmentStep']/r['nsPerSegmentStep']
if 'liggghts' in tool:
    for m, r in ours3.items():
        if r:
            ratios['liggghts/' + m] = r['nsPerSegmentStep']/tool['liggghts']['nsPerBodyStep']
if 'DPMFoam' in tool and 'chainPimpleFoam' in tool:
    ratios['DPMFoam'] = tool['DPMFoam']['nsPerBodyStep']/tool['chainPimpleFoam']['nsPerBodyStep']
rep['ratios'] = ratios

par = None
pj = os.path.join(here, 'parallel.json')
if os.path.exists(pj):
    par = json.load(open(pj))
    rep['parallel'] = par
json.dump(rep, open(out, 'w'), indent=1)


def g(x, f='%.3g'):
    return f % x if isinstance(x, (int, float)) else '-'


md = ['# chainFoam benchmarks', '',
      f"{rep['date']}, one core of {cpu}{' (quick sizes)' if quick else ''}. Produced by `tests/benchmarks/run`.", '',
      '## Chain core', '',
      'Segment-steps per second of the chain core alone (3-segment fibres, 5 mm x 0.34 mm). Impulse contacts at',
      'h = 1e-4 s; Hertz-Mindlin (E = 5 MPa, as the LIGGGHTS and Yade inputs) at its stable step. Dense: a bed of',
      'brick layers of straight chains under gravity, 63 layers deep at every size (2D: 1,000 chains 16 across,',
      'periodic along the bed; 10,000 and 100,000 chains are 10 and 100 copies side by side of the 1,000-chain bed',
      'as it came to rest, with its contact memory; 3D: 1,000 chains in a box); dilute: chains in flight at ~1 %',
      'volume fraction. rms speed: the chains\' rms speed over sqrt(g d) (d the diameter) before and after the timed',
      'steps; a bed counts as settled below 0.01 at three checks in a row, 50 steps apart. settled in: steps the',
      '1,000-chain bed took to get there ("not at rest after" the warm-up given when it did not; "file" when read',
      'back from the run\'s 1,000-chain case).',
      'Each case times its steps three times in a row and the fastest stretch counts (this virtual machine\'s',
      'speed varies by up to 50 % from second to second); every stretch is in report.json. The 2D cases run in two',
      'rounds, the sizes in turn (the speed also changes for minutes at a time: sizes timed at different speeds',
      'would show a growth of the cost that is not there); the faster round counts, rounds: ns/segment-step of each.',
      'Impacts: contacts restituted per step (a pile at rest has none).',
      f"Targets: dense >= {targets['coreDense']:.0e}, dilute >= {targets['coreDilute']:.0e}, cost per segment-step flat within 15 % from 1,000 to 100,000 chains.", '',
      '| case | model | dim | chains | segments | h [s] | segment-steps/s | ns/segment-step | segment-seconds simulated per s | contacts | PGS sweeps/step | impacts/step | rms speed before, after | settled in | peak memory [MB] | rounds [ns] |',
      '|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|']
for x in core:
    dense = x['case'] == 'dense'
    rms = f"{x['rmsSpeedBefore']:.2g}, {x['rmsSpeedAfter']:.2g}" if dense and 'rmsSpeedAfter' in x else '-'
    steps = str(x.get('settleSteps', '-'))
    settled = ('file' if x.get('bedFromFile') else steps if x.get('settled', True) else f'not at rest after {steps}') if dense else '-'
    md.append(f"| {x['case']} | {x.get('model', 'impulse')} | {x['dim']}D | {x['chains']} | {x['segments']} | {x.get('h', 1e-4):.2g} | "
              f"{x['segmentStepsPerSecond']:.3g} | {x['nsPerSegmentStep']:.0f} | {x['segmentStepsPerSecond']*x.get('h', 1e-4):.3g} | {x['meanContacts']:.0f} | "
              f"{x['meanIterations']:.0f} | {g(x.get('meanImpacts'), '%.1f')} | {rms} | {settled} | {x.get('peakMemoryKB', 0)/1024:.0f} | {', '.join('%.0f' % r for r in x['rounds'])} |")
md += ['', 'Segment-seconds simulated per second: segment-steps/s times the step, the throughput in simulated time',
       '(the impulse model takes steps 25 times longer than Hertz-Mindlin\'s stable step).']
md += ['', 'Growth of the cost per segment-step with size (2D):', '']
for k, v in rep['scaling'].items():
    if v:
        md.append(f"- {k}: {', '.join(f'{c}: {n:.0f} ns' for c, n in zip(v['chains'], v['nsPerSegmentStep']))} (spread {100*v['spread']:.0f} %)")
if rep['flatness']:
    md += ['', 'The same, the sizes timed in turn in one process (`chainCoreBenchmark flatness`: the 1,000-chain bed and its',
           '10- and 100-fold tilings held at once and timed round after round, 1,000, 10,000, 100,000, each stretch about',
           'the same number of segment-steps, so that the sizes see the same machine speed within seconds of each other):',
           'median of the rounds (fastest), and the PGS sweeps per step:', '']
    for m, v in rep['flatness'].items():
        md.append(f"- {m}, {v['rounds']} rounds: " + ', '.join(
            f"{c}: {a:.0f} ns ({b:.0f}, {w:.1f} sweeps)" for c, a, b, w in
            zip(v['chains'], v['nsMedian'], v['nsMin'], v['sweepsPerStep'])) +
            f" (spread of the medians {100*v['spreadMedian']:.0f} %)")
if 'memoryPerChainKB' in rep:
    md += ['', f"Memory per chain (chain core, peak resident memory from 10,000 to 100,000 dilute chains): {rep['memoryPerChainKB']:.2f} kB."]

md += ['', '## Against the tools users would pick instead', '',
       'All from Debian 12 packages, on one core of this machine; inputs in `tests/benchmarks/others/`.', '',
       '| tool | case | bodies | time step [s] | body-steps/s | ns/body-step |', '|---|---|---|---|---|---|']
for name, r in tool.items():
    md.append(f"| {name} | {r['case']} | {r['bodies']} | {g(r.get('dt', 2e-5))} | {g(r.get('bodyStepsPerSecond', r.get('segmentStepsPerSecond')))} | "
              f"{g(r.get('nsPerBodyStep', r.get('nsPerSegmentStep')), '%.0f')} |")
md += ['', 'Ratios of cost per body-step (a segment here; a sphere in LIGGGHTS and DPMFoam, a cylinder in Yade):', '']
lab = {'DPMFoam': f"DPMFoam's cost / chainPimpleFoam's on the Goldschmidt case (target >= {targets['cheaperThanDPMFoam']})",
       'yade/impulse': f"Yade's / the chain core's, dense 3D pile, impulse contacts (target >= {targets['cheaperThanYade']})",
       'yade/hertzMindlin': "Yade's / the chain core's, dense 3D pile, Hertz-Mindlin contacts",
       'liggghts/impulse': f"the chain core's (dense 3D, impulse) / LIGGGHTS' (target <= {targets['withinOfLIGGGHTS']})",
       'liggghts/hertzMindlin': "the chain core's (dense 3D, Hertz-Mindlin) / LIGGGHTS'"}
for k, v in ratios.items():
    md.append(f"- {lab.get(k, k)}: **{v:.3g}**")
if 'yade' in tool and ours3.get('impulse'):
    y, o = tool['yade'], ours3['impulse']
    md += ['', 'Per simulated second (each at its own time step): the chain core (impulse, h = '
           f"{o.get('h', 1e-4):.0e} s) {o['nsPerSegmentStep']/o.get('h', 1e-4)*1e-9:.3g} s per segment per simulated second; "
           f"Yade (dt = {y['dt']:.2g} s) {y['nsPerSegmentStep']/y['dt']*1e-9:.3g} s."]
cp = tool.get('chainPimpleFoam')
if cp:
    md += ['', '## Coupled solver: time per step', '',
           f"chainPimpleFoam on the Goldschmidt mesh (2 x 30 x 90 cells, {cp['chains']} chains = {cp['bodies']} segments, deltaT 2e-5 s), "
           f"wall clock per step over {cp['steps']} steps:", '',
           '| gas [s] | chains [s] | coupling [s] | total [s] | coupling fraction |', '|---|---|---|---|---|',
           f"| {cp['gasSecondsPerStep']:.4g} | {cp['chainsSecondsPerStep']:.4g} | {cp['couplingSecondsPerStep']:.4g} | "
           f"{cp['secondsPerStep']:.4g} | {100*cp['couplingFraction']:.1f} % (target <= {100*targets['couplingFractionMax']:.0f} %) |",
           '', "Coupling: the gas sampled at the segments' Gauss points, the drag and pressure forces, the gas fraction spread "
           "along the segments and the momentum source. DPMFoam on the same case: "
           f"{tool['DPMFoam']['secondsPerStep']:.4g} s per step, of which the gas alone {tool['DPMFoam']['gasSecondsPerStep']:.4g} s."
           if 'DPMFoam' in tool else '']
if par:
    md += ['', '## Speedup from 1 to 2 ranks', '',
           f"From `tests/benchmarks/parallelSpeedup` ({par['date']}; parallel.md). Target: 1.7x for the dense drum, fibre-weighted.", '',
           '| case | run | wall [s] | speedup |', '|---|---|---|---|']
    for r in par['runs']:
        md.append(f"| {r['case']} | {r['run']} | {r['wall_s']:.1f} | {r['speedup']:.2f} |")
open(out.replace('.json', '.md'), 'w').write('\n'.join(md) + '\n')
print('\n'.join(md))
