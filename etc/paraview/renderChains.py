"""Render the chains of a chainFoam case as tubes, headless, to PNG.

    xvfb-run -a pvbatch $CHAINFOAM_PROJECT_DIR/etc/paraview/renderChains.py \
        [--case .] [--cloud chainCloud] [--times 0.6 10.6 | --all | (latest)]
        [--colour colour|speed|jointAngle] [--field alpha.chainCloud]
        [--out images/chains] [--width 1200] [--height 900] [--tubeScale 1]

The chains come from the VTK polylines of the cloud function vtkChains
(postProcessing/lagrangian/<cloud>/<name>/<cloud>.vtk.series), drawn as tubes
of their own diameter (times --tubeScale); colour: the layers of
colourLayers (red bottom, green middle, blue top), the mass-centre speed or
the joint angle. Behind them, the mesh coloured by a cell field of the case
(read with ParaView's OpenFOAM reader), or grey. One PNG per time:
<out>_<time>.png. 2D cases (one cell thick) are seen along -z.
A case without chains (no vtkChains series) and with --field is drawn as the
field alone (a vector field by its magnitude), at its written times.
"""
import argparse
import glob
import json
import os
import sys

from paraview.simple import (
    CellDatatoPointData, ColorBy, GetActiveViewOrCreate, GetColorTransferFunction,
    LegacyVTKReader, OpenFOAMReader, Render, SaveScreenshot, Show, Tube,
    UpdatePipeline, Hide, GetScalarBar, Transform,
)

ap = argparse.ArgumentParser()
ap.add_argument('--case', default='.')
ap.add_argument('--cloud', default='chainCloud')
ap.add_argument('--times', nargs='*', type=float)
ap.add_argument('--all', action='store_true')
ap.add_argument('--colour', default='colour', choices=['colour', 'speed', 'jointAngle'])
ap.add_argument('--field', default=None)
ap.add_argument('--out', default='images/chains')
ap.add_argument('--width', type=int, default=1200)
ap.add_argument('--height', type=int, default=900)
ap.add_argument('--tubeScale', type=float, default=1.0)
a = ap.parse_args()

case = os.path.abspath(a.case)
series = glob.glob(os.path.join(case, 'postProcessing', 'lagrangian', a.cloud, '*', '*',
                                a.cloud + '.vtk.series'))
fieldOnly = not series
if fieldOnly and not a.field:
    sys.exit('renderChains: no %s.vtk.series under postProcessing/lagrangian/%s '
             '(add a cloud function of type vtkChains, or give --field)' % (a.cloud, a.cloud))
files = []
if fieldOnly:
    fn = os.path.join(case, 'case.foam')
    if not os.path.exists(fn):
        open(fn, 'w').close()
    files = [(t, None) for t in OpenFOAMReader(FileName=fn).TimestepValues if t > 0]
    if not files:
        sys.exit('renderChains: no written time in %s' % case)
for s in sorted(series):
    d = os.path.dirname(s)
    for e in json.load(open(s))['files']:
        files.append((e['time'], os.path.join(d, e['name'])))
files.sort()
if a.all:
    chosen = files
elif a.times:
    chosen = [min(files, key=lambda f: abs(f[0] - t)) for t in a.times]
else:
    chosen = [files[-1]]

view = GetActiveViewOrCreate('RenderView')
view.ViewSize = [a.width, a.height]
view.Background = [1, 1, 1]
try:
    view.UseColorPaletteForBackground = 0
except AttributeError:
    pass
view.OrientationAxesVisibility = 0

fn = os.path.join(case, 'case.foam')
if not os.path.exists(fn):
    open(fn, 'w').close()
foam = OpenFOAMReader(FileName=fn)
foam.MeshRegions = ['internalMesh']
foam.CellArrays = [a.field] if a.field else []

os.makedirs(os.path.dirname(os.path.abspath(a.out)) or '.', exist_ok=True)
for t, path in chosen:
    shown = []
    if foam is not None:
        UpdatePipeline(time=t, proxy=foam)
        md = Show(foam, view)
        shown.append(foam)
        if a.field and a.field in foam.CellData.keys():
            arr = foam.CellData[a.field]
            ColorBy(md, ('CELLS', a.field, 'Magnitude') if arr.GetNumberOfComponents() > 1
                    else ('CELLS', a.field))
            lut = GetColorTransferFunction(a.field)
            if fieldOnly:
                lut.ApplyPreset('Turbo', True)
            else:
                lut.ApplyPreset('Grayscale', True)
                lut.InvertTransferFunction()
            md.RescaleTransferFunctionToDataRange(False, True)
            md.SetScalarBarVisibility(view, True)
        else:
            md.ColorArrayName = ['POINTS', '']
            md.DiffuseColor = [0.85, 0.85, 0.85]
            md.AmbientColor = [0.85, 0.85, 0.85]
    if fieldOnly:
        r = foam
    else:
        r = LegacyVTKReader(FileNames=[path])
    src = r
    if not fieldOnly and a.colour == 'colour':
        src = CellDatatoPointData(Input=r)
        src.PassCellData = 1
    if not fieldOnly:
        tube = Tube(Input=src)
        tube.Scalars = ['POINTS', 'diameter']
        tube.VaryRadius = 'By Absolute Scalar'
        tube.RadiusFactor = 0.5*a.tubeScale
        tube.NumberofSides = 10
        shown_tube = tube
        if foam is not None:
            # in front of the mesh (a 2D mesh's front face hides its mid-plane)
            UpdatePipeline(time=t, proxy=r)
            zb = foam.GetDataInformation().GetBounds()
            rb = r.GetDataInformation().GetBounds()
            shown_tube = Transform(Input=tube)
            shown_tube.Transform = 'Transform'
            shown_tube.Transform.Translate = [0, 0, zb[5] - 0.5*(rb[4] + rb[5]) + 1e-3*(zb[1] - zb[0])]
        td = Show(shown_tube, view)
        shown.append(shown_tube)
        if a.colour == 'colour':
            ColorBy(td, ('POINTS', 'colour'))
            lut = GetColorTransferFunction('colour')
            lut.InterpretValuesAsCategories = 1
            lut.Annotations = ['0', 'bottom (red)', '1', 'middle (green)', '2', 'top (blue)']
            lut.IndexedColors = [0.85, 0.1, 0.1, 0.1, 0.65, 0.1, 0.1, 0.2, 0.9]
        elif a.colour == 'speed':
            ColorBy(td, ('CELLS', 'speed'))
            GetColorTransferFunction('speed').ApplyPreset('Turbo', True)
            td.SetScalarBarVisibility(view, True)
        else:
            ColorBy(td, ('POINTS', 'jointAngle'))
            GetColorTransferFunction('jointAngle').ApplyPreset('Viridis (matplotlib)', True)
            td.SetScalarBarVisibility(view, True)
    view.ViewTime = t
    view.CameraPosition = [0, 0, 1]
    view.CameraFocalPoint = [0, 0, 0]
    view.CameraViewUp = [0, 1, 0]
    view.CameraParallelProjection = 1
    view.ResetCamera(False)
    b = (foam if foam is not None else r).GetDataInformation().GetBounds()
    cx, cy = 0.5*(b[0] + b[1]), 0.5*(b[2] + b[3])
    view.CameraFocalPoint = [cx, cy, 0.5*(b[4] + b[5])]
    view.CameraPosition = [cx, cy, b[5] + 10*max(b[1] - b[0], b[3] - b[2])]
    # fill the picture with the domain
    view.CameraParallelScale = 0.53*max(b[3] - b[2], (b[1] - b[0])*a.height/a.width)
    Render(view)
    view.CameraParallelScale = 0.53*max(b[3] - b[2], (b[1] - b[0])*a.height/a.width)
    Render(view)
    out = '%s_%g.png' % (a.out, t)
    SaveScreenshot(out, view, ImageResolution=[a.width, a.height])
    print('renderChains: %s (t = %g s, %s)' % (out, t, os.path.basename(path) if path else a.field))
    for s in shown:
        Hide(s, view)
