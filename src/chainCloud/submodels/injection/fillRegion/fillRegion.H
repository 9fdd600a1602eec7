/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainInjectionModels::fillRegion

Description
    Fills a region once, at SOI, with randomly oriented, non-overlapping
    chains (random sequential addition), e.g. a drum to its filling degree.
    \verbatim
    type            fillRegion;
    nChains         1000;           // or volumeFraction 0.2;
    box             ((-0.2 -0.2 0) (0.2 0 1));   // and/or cellZone name;
    U0              (0 0 0);
    clearance       1e-4;           // [m] gap kept to chains and walls
    maxAttempts     200;            // per chain
    \endverbatim
    volumeFraction is the chains' volume over the region's volume (the
    cells whose centres lie in it); in 2D, their area L d over its area.
    If the region cannot take the chains, it stops with an error saying
    how many fitted: nothing is clipped in silence.

\*---------------------------------------------------------------------------*/

#ifndef chainInjectionModels_fillRegion_H
#define chainInjectionModels_fillRegion_H

#include "chainInjectionModel.H"
#include "boundBox.H"

namespace Foam
{
namespace chainInjectionModels
{

class fillRegion
:
    public chainInjectionModel
{
    label nChains_;
    boundBox box_;
    word zoneName_;
    label zoneID_;
    vector U0_;
    scalar clearance_;
    label maxAttempts_;
    bool done_;

    bool inRegion(const point& x) const;

public:

    TypeName("fillRegion");

    fillRegion(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void inject(scalar t0, scalar t1);
    virtual void writeState(dictionary& d) const { d.add("done", done_); }
    virtual void readState(const dictionary& d)
    {
        d.readIfPresent("done", done_);
    }
};

} // End namespace chainInjectionModels
} // End namespace Foam

#endif
