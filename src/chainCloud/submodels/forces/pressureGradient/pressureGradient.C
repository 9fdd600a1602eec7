/*---------------------------------------------------------------------------*\
  chainFoam: pressureGradient
\*---------------------------------------------------------------------------*/

#include "pressureGradient.H"
#include "chainCloud.H"
#include "fvcGrad.H"
#include "addToRunTimeSelectionTable.H"

namespace Foam
{
namespace chainForceModels
{
    defineTypeNameAndDebug(pressureGradient, 0);
    addToRunTimeSelectionTable(chainForceModel, pressureGradient, dictionary);
}
}

using namespace chainCore;


Foam::chainForceModels::pressureGradient::pressureGradient
(
    const dictionary& dict,
    chainCloud& owner,
    const word& name
)
:
    chainForceModel(dict, owner, name),
    coupled_(owner.coupled()),
    rho_(coupled_ ? 0 : dict.getCheck<scalar>("rhoGas", scalarMinMax::ge(0)))
{}


void Foam::chainForceModels::pressureGradient::prepare
(
    const std::vector<Chain>& chains
)
{
    // the cloud's own chains (ghosts take their owners' loads)
    const size_t nOwn = std::min(chains.size(), size_t(owner_.nOwned()));
    gradAt_.resize(nOwn);
    if (coupled_)
    {
        const chainCloud::carrierFields& gas = owner_.carrier();
        // the undisturbed flow's pressure gradient rho (g - DU/Dt), with
        // the convective acceleration only: the chains move at the start
        // of the gas step, before the gas's new velocity is known (and a
        // restart has no old-time gas velocity to difference)
        const dimensionedVector g("g", dimAcceleration, owner_.g());
        gradp_.reset
        (
            new volVectorField
            (
                "gradpUndisturbed",
                gas.rho*(g - (gas.U & fvc::grad(gas.U)))
            )
        );
    }
    const vector g0 = rho_*owner_.g();
    for (size_t ci = 0; ci < nOwn; ++ci)
    {
        const Chain& c = chains[ci];
        gradAt_[ci].resize(c.nSegments());
        label last = -1;    // the cell of the centre before (the next's hint)
        for (int i = 0; i < c.nSegments(); ++i)
        {
            vector gp = g0;
            if (coupled_)
            {
                last = owner_.findCell(c.centre(i), label(ci), last);
                gp = gradp_()[last];
            }
            if (owner_.twoD()) gp.z() = 0;
            gradAt_[ci][i] = Vec3(gp.x(), gp.y(), gp.z());
        }
    }
}


void Foam::chainForceModels::pressureGradient::addForces
(
    const label chaini,
    const Chain& c,
    std::vector<Vec3>& F,
    std::vector<Vec3>&
)
{
    for (int i = 0; i < c.nSegments(); ++i)
    {
        F[i] -= c.segment(i).volume()*gradAt_[chaini][i];
    }
}

// ************************************************************************* //
