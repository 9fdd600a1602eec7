/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainCloudFunctions::decompositionWeights

Description
    Fibre-weighted decomposition: writes, at every write time, the cell
    field
        <field> = cellCost + segmentCost * (segment centres in the cell)
    that decomposePar reads as cell weights with METIS or scotch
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
    }
    \endverbatim
    Usage (Allrun-parallel of the tutorials): run to a time with the chains
    in place, then decomposePar -latestTime with weightField chainWeight.

\*---------------------------------------------------------------------------*/

#ifndef chainCloudFunctions_decompositionWeights_H
#define chainCloudFunctions_decompositionWeights_H

#include "chainCloudFunction.H"

namespace Foam
{
namespace chainCloudFunctions
{

class decompositionWeights
:
    public chainCloudFunction
{
    word field_;
    scalar cellCost_, segmentCost_;

public:

    TypeName("decompositionWeights");

    decompositionWeights(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void write();
};

} // End namespace chainCloudFunctions
} // End namespace Foam

#endif
