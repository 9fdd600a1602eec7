/*---------------------------------------------------------------------------*\
  chainFoam
Class
    Foam::chainCloudFunctions::vtkChains

Description
    Writes the chains as VTK polylines (legacy ASCII polydata), one
    polyline per chain through its N+1 nodes, for ParaView or any VTK
    reader, with a ParaView time series file:
        postProcessing/lagrangian/<cloud>/<name>/<cloud>_<timeIndex>.vtk
        postProcessing/lagrangian/<cloud>/<name>/<cloud>.vtk.series
    Point data (at the nodes): U (velocity [m/s]), diameter [m] (mean of the
    segments meeting there), jointAngle [deg] (bending angle of the joint,
    0 at the chain's ends), tangent (mean axis of the segments meeting
    there). Cell data (per chain): chainId, colour (typeId: the layer of
    colourLayers), nSegments, speed (mass-centre speed [m/s]).
    Written at every write time, and also every 'interval' if given. In
    parallel every processor's chains go into the master's one file.
    \verbatim
    vtk { type vtkChains; interval 0.1; }      // interval optional [s]
    \endverbatim

\*---------------------------------------------------------------------------*/

#ifndef chainCloudFunctions_vtkChains_H
#define chainCloudFunctions_vtkChains_H

#include "chainCloudFunction.H"
#include "DynamicList.H"
#include "Tuple2.H"

namespace Foam
{
namespace chainCloudFunctions
{

class vtkChains
:
    public chainCloudFunction
{
    scalar interval_;
    scalar nextTime_;
    label lastIndex_;
    DynamicList<Tuple2<scalar, fileName>> series_;

    void writeFile();

public:

    TypeName("vtkChains");

    vtkChains(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void preEvolve();
    virtual void postEvolve();
    virtual void write();
};

} // End namespace chainCloudFunctions
} // End namespace Foam

#endif
