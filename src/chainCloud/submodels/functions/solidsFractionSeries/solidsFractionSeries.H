/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainCloudFunctions::solidsFractionSeries

Description
    Time series of the solids (segment) volume fraction of every cell, for
    the statistics that need the whole history of the field (cluster
    detection against the local time mean plus n standard deviations,
    profiles): postProcessing/lagrangian/<cloud>/<name>/<startTime>/
        cells.dat   the cell centres (x y z), in the order of the columns
        alpha.dat   one row per sample: time, then the fraction per cell
    Coupled runs only (the fraction is the coupling's, spread along the
    segments). In parallel the master gathers the processors' cells.
    \verbatim
    series { type solidsFractionSeries; interval 0.01; startTime 1; }
    \endverbatim

\*---------------------------------------------------------------------------*/

#ifndef chainCloudFunctions_solidsFractionSeries_H
#define chainCloudFunctions_solidsFractionSeries_H

#include "chainCloudFunction.H"
#include "OFstream.H"

namespace Foam
{
namespace chainCloudFunctions
{

class solidsFractionSeries
:
    public chainCloudFunction
{
    scalar interval_, startTime_, next_;
    autoPtr<OFstream> file_;

public:

    TypeName("solidsFractionSeries");

    solidsFractionSeries(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void postEvolve();
};

} // End namespace chainCloudFunctions
} // End namespace Foam

#endif
