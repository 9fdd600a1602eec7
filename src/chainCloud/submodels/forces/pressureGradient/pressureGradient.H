/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainForceModels::pressureGradient

Description
    Pressure-gradient (and buoyancy) force on each segment: the force of
    the undisturbed gas's pressure field on the segment's volume,
        F = -V_seg grad(p_u),   grad(p_u) = rho (g - DU/Dt),
    with DU/Dt the gas's material acceleration in the cell of the segment
    centre, taken as its convective part (U . grad)U (the chains move at the
    start of the gas step, before the new gas velocity is known; a
    quasi-steady gas) (Maxey & Riley 1983, Phys. Fluids 26 883; OpenFOAM's
    pressureGradientForce plus the buoyancy of its gravityForce).
    In still gas this is Archimedes' buoyancy -rho V g. The torque about the
    segment centre is zero (uniform over the segment).
    Why not the gas's own grad p: the coupled solver's gas momentum equation
    (DPMFoam's) carries the whole pressure gradient, -grad p, and the drag
    reaction; grad p then includes the drag the gas gives to the fibres, so
    -V grad p on the fibres would count that drag a second time (in a bed
    of gas fraction alpha it would carry a share 1 - alpha of the weight
    and the bed pressure drop would fall short of the bed weight by it).
    Its reaction is not sent to the gas.
    \verbatim
    buoyancy { type pressureGradient; rhoGas 1.2; }   // rhoGas: pure DEM only
    \endverbatim
\*---------------------------------------------------------------------------*/

#ifndef chainForceModels_pressureGradient_H
#define chainForceModels_pressureGradient_H

#include "chainForceModel.H"
#include "volFields.H"

namespace Foam
{
namespace chainForceModels
{

class pressureGradient
:
    public chainForceModel
{
    bool coupled_;
    scalar rho_;
    autoPtr<volVectorField> gradp_;
    std::vector<std::vector<chainCore::Vec3>> gradAt_;

public:

    TypeName("pressureGradient");

    pressureGradient(const dictionary& dict, chainCloud& owner, const word& name);

    virtual void prepare(const std::vector<chainCore::Chain>& chains);

    virtual void addForces
    (
        const label chaini,
        const chainCore::Chain& c,
        std::vector<chainCore::Vec3>& F,
        std::vector<chainCore::Vec3>& T
    );
};

} // End namespace chainForceModels
} // End namespace Foam

#endif
