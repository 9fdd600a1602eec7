/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainCloudFunctions::chainStateWriter

Description
    Writes the state of chosen chains to chainState.dat, one row per
    segment: time chainId segment, centre (x y z), axis (tx ty tz),
    quaternion (qw qx qy qz), centre velocity (vx vy vz), angular velocity
    (wx wy wz).
    \verbatim
    probe
    {
        type        chainStateWriter;
        chains      (0 3);      // chainIds; omit for all chains
        interval    1e-3;       // [s] (0: every step)
    }
    \endverbatim

\*---------------------------------------------------------------------------*/

#ifndef chainCloudFunctions_chainStateWriter_H
#define chainCloudFunctions_chainStateWriter_H

#include "chainCloudFunction.H"
#include "OFstream.H"
#include "HashSet.H"

namespace Foam
{
namespace chainCloudFunctions
{

class chainStateWriter
:
    public chainCloudFunction
{
    bool all_;
    labelHashSet ids_;
    scalar interval_;
    scalar nextTime_;
    autoPtr<OFstream> file_;

    void sample();

public:

    TypeName("chainStateWriter");

    chainStateWriter(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void preEvolve();
    virtual void postEvolve();
};

} // End namespace chainCloudFunctions
} // End namespace Foam

#endif
