/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainCloudFunctions::colourLayers

Description
    At a given time, colours the chains by height into nLayers layers of
    equal numbers: typeId 0 at the bottom (red), 1 next (green), 2 on top
    (blue), as the drum study starts. Height is measured against gravity;
    each chain's mass centre decides its layer. Runs once; a restart after
    that time keeps the written colours.
    \verbatim
    layers { type colourLayers; time 0.5; nLayers 3; }
    \endverbatim

\*---------------------------------------------------------------------------*/

#ifndef chainCloudFunctions_colourLayers_H
#define chainCloudFunctions_colourLayers_H

#include "chainCloudFunction.H"

namespace Foam
{
namespace chainCloudFunctions
{

class colourLayers
:
    public chainCloudFunction
{
    scalar time_;
    label nLayers_;
    bool done_;

public:

    TypeName("colourLayers");

    colourLayers(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void postEvolve();
};

} // End namespace chainCloudFunctions
} // End namespace Foam

#endif
