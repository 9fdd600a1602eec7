/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainInjectionModels::explicitChains

Description
    Chains listed one by one, injected at SOI: a single-fibre experiment.
    The list is inline or in a file (relative to constant/):
    \verbatim
    type        explicitChains;
    file        "fibres";           // or: chains ( ... );
    chain { nSegments 3; segmentLength 5e-3; diameter 5e-4; density 1000; }
    \endverbatim
    and each entry
    \verbatim
    {
        start   (0 0.1 0);                      // first end [m]
        axes    ((1 0 0) (0.7 0.7 0) (0 1 0));  // one per segment
        U       (0 0 0);                        // optional, rigid motion
        omega   (0 0 0);                        // optional
        typeId  0;                              // optional
    }
    \endverbatim
    A chain outside the mesh is an error naming it.

\*---------------------------------------------------------------------------*/

#ifndef chainInjectionModels_explicitChains_H
#define chainInjectionModels_explicitChains_H

#include "chainInjectionModel.H"

namespace Foam
{
namespace chainInjectionModels
{

class explicitChains
:
    public chainInjectionModel
{
    List<dictionary> chains_;
    fileName source_;
    bool done_;

public:

    TypeName("explicitChains");

    explicitChains(const dictionary& dict, chainCloud& owner, const word& name);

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
