/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainForceModels::pressureGradient

Description
    Pressure-gradient (and buoyancy) force on each segment,
        F = -V_seg grad(p_gas),
    with the torque about the segment centre zero (uniform gradient over
    the segment). With the coupled solver grad p is the gas's (rho times
    the gradient of the kinematic pressure, which includes the hydrostatic
    part) sampled in the cell of the segment centre; in a pure DEM run the
    gas is still and grad p = rhoGas g, which is Archimedes' buoyancy.
    Its reaction is not sent to the gas: the gas momentum equation (as in
    DPMFoam) already carries the whole pressure gradient.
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
        std::vector<chainCore::Vec3>& T,
        const scalar h
    );
};

} // End namespace chainForceModels
} // End namespace Foam

#endif
