"""Readers for chainFoam output (OpenFOAM ASCII lagrangian fields, logs).

Used by the tutorials' plotting and checking scripts; numpy only.
"""
import glob
import os
import re
import numpy as np

_num = r'[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?'


def _body(text):
    """Strip the FoamFile header and comments; return what follows it."""
    text = re.sub(r'/\*.*?\*/', '', text, flags=re.S)
    text = re.sub(r'//[^\n]*', '', text)
    i = text.find('FoamFile')
    if i >= 0:
        j = text.find('}', i)
        text = text[j + 1:]
    return text


def read_field(path):
    """A lagrangian IOField: label/scalar -> 1D array, vector -> (n, 3)."""
    with open(path) as f:
        text = _body(f.read())
    m = re.search(r'(\d+)\s*\{\s*(' + _num + r')\s*\}', text)
    if m:                                   # uniform list: n{value}
        return np.full(int(m.group(1)), float(m.group(2)))
    m = re.search(r'(\d+)\s*\(', text)
    if not m:
        return np.zeros(0)
    n = int(m.group(1))
    inner = text[m.end():text.rfind(')')]
    if '(' in inner:
        vals = np.array(re.findall(_num, inner), dtype=float)
        return vals.reshape(n, -1)
    vals = np.array(inner.split(), dtype=float)
    return vals[:n]


def cloud_dir(case, time, cloud='chainCloud'):
    return os.path.join(case, time, 'lagrangian', cloud)


def read_chains(case, time, cloud='chainCloud'):
    """Dict with typeId, chainId, nSegments and nodes (n, nNodes, 3)."""
    d = cloud_dir(case, time, cloud)
    if not os.path.isdir(d):
        return None
    out = {}
    for k in ('typeId', 'chainId', 'nSegments', 'd'):
        p = os.path.join(d, k)
        if os.path.exists(p):
            out[k] = read_field(p)
    nodes = []
    k = 0
    while os.path.exists(os.path.join(d, 'node%d' % k)):
        nodes.append(read_field(os.path.join(d, 'node%d' % k)))
        k += 1
    out['nodes'] = np.stack(nodes, axis=1) if nodes else np.zeros((0, 0, 3))
    return out


def time_dirs(case):
    """Sorted time directory names (numbers) of a case."""
    ts = []
    for n in os.listdir(case):
        try:
            ts.append((float(n), n))
        except ValueError:
            pass
    return [n for _, n in sorted(ts)]


def read_table(path):
    """Whitespace table with '#' comments -> 2D array."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.startswith('#') or not line.strip():
                continue
            rows.append([float(x) for x in line.split()])
    return np.array(rows)


def segments(ch):
    """All segments as arrays a (m, 3), b (m, 3), colour (m,)."""
    nodes = ch['nodes']
    nseg = ch['nSegments'].astype(int)
    a, b, c = [], [], []
    for i in range(nodes.shape[0]):
        for s in range(nseg[i]):
            a.append(nodes[i, s])
            b.append(nodes[i, s + 1])
            c.append(int(ch['typeId'][i]))
    return np.array(a), np.array(b), np.array(c)


def read_field_field(path):
    """A field of fields (e.g. scalarFieldCompactIOField, ASCII):
    list of 1D arrays."""
    with open(path) as f:
        text = _body(f.read())
    m = re.search(r'(\d+)\s*\(', text)
    if not m:
        return []
    n = int(m.group(1))
    inner = text[m.end():text.rfind(')')]
    out = []
    for mm in re.finditer(r'(\d+)\s*\(([^()]*)\)|(\d+)\s*\{\s*(' + _num + r')\s*\}', inner):
        if mm.group(1) is not None:
            out.append(np.array(mm.group(2).split(), dtype=float))
        else:
            out.append(np.full(int(mm.group(3)), float(mm.group(4))))
    assert len(out) == n, (path, len(out), n)
    return out


def read_vol(path, ncells=None):
    """internalField of a volScalarField/volVectorField: (n,) or (n, 3)."""
    with open(path) as f:
        text = _body(f.read())
    i = text.index('internalField')
    rest = text[i + len('internalField'):]
    m = re.match(r'\s*uniform\s*\(([^)]*)\)', rest)
    if m:
        v = np.array(re.findall(_num, m.group(1)), dtype=float)
        return np.tile(v, (ncells or 1, 1))
    m = re.match(r'\s*uniform\s*(' + _num + ')', rest)
    if m:
        return np.full(ncells or 1, float(m.group(1)))
    m = re.search(r'(\d+)\s*\(', rest)
    n = int(m.group(1))
    j = m.end()
    if rest[j:j + 50].lstrip().startswith('('):
        end = rest.index(')\n)', j) + 1
        vals = np.array(re.findall(_num, rest[j:end]), dtype=float)
        return vals.reshape(n, -1)
    end = rest.index(')', j)
    return np.array(rest[j:end].split(), dtype=float)[:n]


def read_ledger(case='.', cloud='chainCloud'):
    """The ledger time series of a run (all restarts joined, the first row
    of a repeated time kept): a dict of arrays keyed by the header's columns
    (time, n_initial, n_injected_<model>, n_inDomain, m_inDomain,
    n_left_<patch>, n_removed_<reason>, ...)."""
    rows, hdr = [], None
    for f in sorted(glob.glob(os.path.join(case, 'postProcessing', 'lagrangian', cloud,
                                           'ledger', '*', 'ledger.dat')),
                    key=lambda p: float(os.path.basename(os.path.dirname(p)))):
        for l in open(f):
            if l.startswith('# time'):
                hdr = l.split()[1:]
            elif not l.startswith('#') and l.strip():
                rows.append([float(x) for x in l.split()])
    L = np.array(rows)
    L = L[np.unique(L[:, 0], return_index=True)[1]]
    return {k: L[:, i] for i, k in enumerate(hdr)}
