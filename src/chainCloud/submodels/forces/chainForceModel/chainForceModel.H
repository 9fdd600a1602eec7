/*---------------------------------------------------------------------------*\
  chainFoam

Class
    Foam::chainForceModel

Description
    Base of the run-time selectable forces on segments (listed under
    forceModels in <cloud>Properties). Each adds a force and a torque about
    the segment centre to every segment; the cloud evaluates them at the
    start of each carrier step and holds them over the chain core's
    sub-steps (the external loads of chainCore::Chain). Gravity and
    contacts are the chain core's own.

    Per carrier step the cloud calls prepare(chains) once (a model samples
    the gas it needs at the segments then), then addForces at the start
    of the step and before every later sub-step of the chain core (the
    loads follow the segments' velocities), and transfer(h) for every
    sub-step of duration h: a coupled model adds h times the reaction on
    the gas of the forces its last addForces gave (kept by it) to the
    cloud's momentum transfer (chainCloud::addMomentumTransfer). The
    first sub-step takes the forces of the step's start as they are,
    found at the same state. The cloud caps the sub-step at half the
    shortest relaxationTime() of all models, so the explicit loads stay
    stable.

SourceFiles
    chainForceModel.C

\*---------------------------------------------------------------------------*/

#ifndef chainForceModel_H
#define chainForceModel_H

#include "chainCore.H"
#include "dictionary.H"
#include "runTimeSelectionTables.H"
#include "autoPtr.H"

namespace Foam
{

class chainCloud;

class chainForceModel
{
protected:

    chainCloud& owner_;
    const word name_;
    const dictionary dict_;

public:

    TypeName("chainForceModel");

    declareRunTimeSelectionTable
    (
        autoPtr,
        chainForceModel,
        dictionary,
        (
            const dictionary& dict,
            chainCloud& owner,
            const word& name
        ),
        (dict, owner, name)
    );

    chainForceModel(const dictionary& dict, chainCloud& owner, const word& name);

    static autoPtr<chainForceModel> New
    (
        const dictionary& dict,
        chainCloud& owner,
        const word& name
    );

    virtual ~chainForceModel() = default;

    const word& name() const { return name_; }

    //- Once per carrier step, before the sub-steps: sample what the model
    //  needs (gas fields at the segments) for the chains in the core's
    //  order: the first chainCloud::nOwned() (in parallel, ghosts follow
    //  and take their owners' loads)
    virtual void prepare(const std::vector<chainCore::Chain>& chains) {}

    //- Add this model's force and torque on every segment of chain
    //  chaini (index in the chain core) at the chain's state
    virtual void addForces
    (
        const label chaini,
        const chainCore::Chain& c,
        std::vector<chainCore::Vec3>& F,
        std::vector<chainCore::Vec3>& T
    ) = 0;

    //- A coupled model: h times the reaction on the gas of the forces
    //  the last addForces gave chain chaini, into the cloud's momentum
    //  transfer (a sub-step of duration h)
    virtual void transfer(const label chaini, const scalar h) {}

    //- Shortest velocity relaxation time m|w|/|F| this model gave a
    //  segment since the last prepare [s]
    virtual scalar relaxationTime() const { return GREAT; }
};

} // End namespace Foam

#endif
