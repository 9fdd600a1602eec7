/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainInjectionModels::patchFlowRate

Description
    Continuous injection through a patch at a mass flow rate (the riser's
    feed): chains appear with random orientation just inside random points
    of the patch (area-weighted) with velocity U0.
    \verbatim
    type            patchFlowRate;
    patch           solidsInlet;
    massFlowRate    1e-3;       // [kg/s] of chains
    duration        10;         // [s] from SOI
    U0              (0 1 0);
    clearance       1e-4;       // [m] to other chains and walls
    maxAttempts     50;         // per chain and step
    \endverbatim
    The number due in each step is the exact mass balance (the fraction of
    a chain left over carries to the next step). A chain that finds no room
    within maxAttempts is deferred to the next step and counted (shown in
    the log and the restart state), never dropped.

\*---------------------------------------------------------------------------*/

#ifndef chainInjectionModels_patchFlowRate_H
#define chainInjectionModels_patchFlowRate_H

#include "chainInjectionModel.H"
#include "point.H"
#include "scalarList.H"
#include "FixedList.H"

namespace Foam
{
namespace chainInjectionModels
{

class patchFlowRate
:
    public chainInjectionModel
{
    word patchName_;
    label patchi_;
    scalar massFlowRate_, duration_;
    vector U0_;
    scalar clearance_;
    label maxAttempts_;

    // global patch triangles (all processors hold all)
    List<FixedList<point, 3>> tris_;
    scalarList cumArea_;
    List<vector> triNormal_;       // into the domain

    scalar carry_;          // chains due but not yet placed (fractional)
    label nDeferredTotal_;

public:

    TypeName("patchFlowRate");

    patchFlowRate(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void inject(scalar t0, scalar t1);
    virtual void writeState(dictionary& d) const
    {
        d.add("carry", carry_);
        d.add("nDeferred", nDeferredTotal_);
    }
    virtual void readState(const dictionary& d)
    {
        d.readIfPresent("carry", carry_);
        d.readIfPresent("nDeferred", nDeferredTotal_);
    }
};

} // End namespace chainInjectionModels
} // End namespace Foam

#endif
