/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainCloudFunctions::decompositionWeights

Description
    Fibre-weighted decomposition: writes, at every write time, the cell
    field
        <field> = cellCost + segmentCost * n
    with n the segment centres in the cell, averaged over every step since
    startTime (a moving bed: a drum's bed is where it is on average; before
    startTime, or with no step yet, the present chains), that decomposePar
    reads as cell weights with METIS or scotch
    (decomposeParDict: weightField <field>;), so that a dense bed is shared
    evenly between the processors instead of the cells. The costs are
    relative: for a pure DEM run (chainDEMFoam) a cell costs almost nothing
    against a segment; for a coupled run a cell's gas solution counts.
    \verbatim
    weights
    {
        type        decompositionWeights;
        field       chainWeight;    // default
        cellCost    1;              // default
        segmentCost 20;             // default
        startTime   0.6;            // average from (default: the start)
    }
    \endverbatim
    Usage (the rotary drum's Allrun): run a while in parallel with a plain
    decomposition, reconstructPar -latestTime, then decomposePar
    -latestTime -force with weightField chainWeight and go on (rebalancing
    at a restart).

\*---------------------------------------------------------------------------*/

#ifndef chainCloudFunctions_decompositionWeights_H
#define chainCloudFunctions_decompositionWeights_H

#include "chainCloudFunction.H"
#include "scalarField.H"

namespace Foam
{
namespace chainCloudFunctions
{

class decompositionWeights
:
    public chainCloudFunction
{
    word field_;
    scalar cellCost_, segmentCost_, startTime_;
    scalarField sum_;
    label nSamples_;

    //- Segment centres per cell now
    scalarField count() const;

public:

    TypeName("decompositionWeights");

    decompositionWeights(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void postEvolve();
    virtual void write();
};

} // End namespace chainCloudFunctions
} // End namespace Foam

#endif
