# Yade 2023.02a: a dense pile of fibres made of chained cylinders (grid
# nodes joined by grid connections, Yade's cylinder chains), the
# segment-step cost chainFoam's chain core is compared with
# (tests/benchmarks/run).
#   yade-batch is not used: yade -n -x yade_fibres.py <nFibres> <settle> <steps>
# Fibres of 3 segments of 5 mm x 0.34 mm (as the chain-core benchmark),
# stacked straight in brick layers in a box, cohesive joints with bending
# moments within a fibre, frictional contacts (Cundall-Strack, friction
# 0.5) between fibres and with the floor and side walls; the time step is
# Yade's P-wave estimate. Prints one JSON line.
import json
import math
import sys
import time

from yade import O, utils
from yade.gridpfacet import gridNode, gridConnection
from yade.wrapper import *  # noqa: F401,F403

nFibres = int(sys.argv[1]) if len(sys.argv) > 1 else 1000
settle = int(sys.argv[2]) if len(sys.argv) > 2 else 200
steps = int(sys.argv[3]) if len(sys.argv) > 3 else 500

Ls, d, nSeg = 5e-3, 3.4e-4, 3
r = 0.5*d
L = nSeg*Ls
# the engines first: gridConnection() creates the joints' interactions
# with the functors given here
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_GridConnection_Aabb()]),
    InteractionLoop(
        [Ig2_GridNode_GridNode_GridNodeGeom6D(), Ig2_GridConnection_GridConnection_GridCoGridCoGeom()],
        [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False),
         Ip2_FrictMat_FrictMat_FrictPhys()],
        [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(), Law2_GridCoGridCoGeom_FrictPhys_CundallStrack()]
    ),
    NewtonIntegrator(gravity=(0, -9.81, 0), damping=0.1),
]
O.materials.append(CohFrictMat(young=5e6, poisson=0.3, density=1000, frictionAngle=math.atan(0.5),
                               normalCohesion=1e40, shearCohesion=1e40, momentRotationLaw=True,
                               label='fibre'))
# the cylinders' own material (contacts between fibres): frictional
O.materials.append(FrictMat(young=5e6, poisson=0.3, density=1000, frictionAngle=math.atan(0.5),
                            label='cylinder'))

perLayer = int(math.ceil(math.sqrt(nFibres/4.0)))
W = (perLayer + 0.5)*L*1.02
n = 0
layer = 0
while n < nFibres:
    y = r + layer*d
    shift = 0.5*L*1.02 if layer % 2 else 0.0
    for i in range(perLayer):
        if n >= nFibres:
            break
        x0 = shift + i*L*1.02 + 0.01*L
        # a tilt of +-1 degree and a gap of 1 % of d: Yade's cylinder-cylinder
        # geometry fails (segmentation fault) on exactly parallel touching
        # cylinders, which the chain core's brick stack has
        a = math.radians(1.0)*(1 if (i + layer) % 2 else -1)
        y0 = y + 0.01*d*layer
        ids = [O.bodies.append(gridNode([x0 + k*Ls*math.cos(a), y0 + k*Ls*math.sin(a) + (Ls*nSeg*math.sin(-a) if a < 0 else 0), 0],
                                        r, material='fibre')) for k in range(nSeg + 1)]
        for a, b in zip(ids[:-1], ids[1:]):
            O.bodies.append(gridConnection(a, b, r, material='cylinder'))
        n += 1
    layer += 1

# floor and side walls: fixed cylinders (grid connections between fixed
# nodes), so every contact is cylinder-cylinder
def fixedCylinder(a, b):
    i = O.bodies.append(gridNode(a, r, fixed=True, material='fibre'))
    j = O.bodies.append(gridNode(b, r, fixed=True, material='fibre'))
    O.bodies.append(gridConnection(i, j, r, material='cylinder'))


H = (layer + 2)*d
fixedCylinder([-0.01*L - r, -r, 0], [W + 0.01*L + r, -r, 0])
fixedCylinder([-0.01*L - r, -r + 1e-9, 0], [-0.01*L - r, H, 0])
fixedCylinder([W + 0.01*L + r, -r + 1e-9, 0], [W + 0.01*L + r, H, 0])

O.dt = 0.5*utils.PWaveTimeStep()
O.run(settle, True)
t0 = time.time()
O.run(steps, True)
wall = time.time() - t0
segSteps = nFibres*nSeg*steps
print(json.dumps({"tool": "yade", "case": "fibre pile", "fibres": nFibres, "segments": nFibres*nSeg,
                  "bodies": nFibres*nSeg, "yadeBodies": len(O.bodies), "steps": steps, "dt": O.dt, "seconds": wall,
                  "segmentStepsPerSecond": segSteps/wall, "nsPerSegmentStep": 1e9*wall/segSteps,
                  "interactions": len(O.interactions)}))
