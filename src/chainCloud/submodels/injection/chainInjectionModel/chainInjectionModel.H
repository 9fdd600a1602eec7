/*---------------------------------------------------------------------------*\
  chainFoam: flexible filamentous particles for OpenFOAM

Class
    Foam::chainInjectionModel

Description
    Base of the run-time selectable chain injection models. Every model
    reads, in its own sub-dictionary of injectionModels:
    \verbatim
    type        fillRegion;     // fillRegion | explicitChains | patchFlowRate
    typeId      0;              // colour / tag of the chains it makes
    SOI         0;              // start of injection [s]
    seed        1;              // random numbers (reproducible, restart-safe)
    chain
    {
        nSegments       3;
        segmentLength   4e-3;   // [m]
        diameter        9e-4;   // [m]
        density         1100;   // [kg/m^3]
        jointStiffness  0;      // [N m/rad] bending, per joint
        jointDamping    0;      // [N m s/rad]
        maxJointAngle   0;      // [deg] random initial bend at each joint
    }
    \endverbatim
    A chain that cannot be placed is never dropped in silence: models
    retry, defer (counted) or stop with an error saying what to change.

    Injection is collective: all processors draw the same random numbers
    and the processor owning a chain's mass centre keeps it.

SourceFiles
    chainInjectionModel.C

\*---------------------------------------------------------------------------*/

#ifndef chainInjectionModel_H
#define chainInjectionModel_H

#include "chainCore.H"
#include "dictionary.H"
#include "point.H"
#include "runTimeSelectionTables.H"
#include "autoPtr.H"
#include "vector.H"
#include "List.H"
#include <random>
#include <unordered_map>

namespace Foam
{

class chainCloud;

class chainInjectionModel
{
protected:

    chainCloud& owner_;
    const word name_;
    const dictionary dict_;

    label typeId_;
    scalar SOI_;
    label seed_;

    // Chain specification
    label nSegments_;
    scalar length_, diameter_, density_, stiffness_, damping_;
    scalar maxJointAngle_;

    std::mt19937_64 rng_;

    //- Seed the generator for the current time step (restart-safe)
    void reseed(label stream = 0);
    scalar uniform01();

    //- Random unit axes of a chain: a random direction (in the plane in
    //  2D), then each joint bent by up to maxJointAngle
    std::vector<chainCore::Vec3> randomAxes();

    //- A chain of this model's segments with the given axes whose mass
    //  centre is at x
    chainCore::Chain makeChain
    (
        const vector& x,
        const std::vector<chainCore::Vec3>& axes
    ) const;

    //- The first segment with an end or its centre (x) outside the mesh
    //  on every processor, or -1 (collective)
    label pointOutside(const chainCore::Chain& c, point& x) const;

    //- Whole chain inside the mesh and at least clearance off every wall
    //  and flight (collective)
    bool fits(const chainCore::Chain& c, scalar clearance) const;

    //- Hash of placed segments to keep new chains apart
    class segmentHash
    {
        scalar h_;
        std::unordered_map<long long, std::vector<std::array<chainCore::Vec3, 2>>> cells_;
        scalar r_;
        long long key(long long i, long long j, long long k) const;
    public:
        segmentHash(scalar cellSize, scalar radius) : h_(cellSize), r_(radius) {}
        void add(const chainCore::Chain& c);
        bool overlaps(const chainCore::Chain& c, scalar clearance) const;
    };

    //- Add the existing chains of the cloud to a hash (all processors)
    void addExisting(segmentHash& h) const;

    //- Hand a chain to the cloud
    bool add(const chainCore::Chain& c);

    //- Read an entry, FatalIOError naming it if missing or out of range
    template<class T>
    T getPositive(const dictionary& d, const word& key) const;


public:

    //- Runtime type information
    TypeName("chainInjectionModel");

    declareRunTimeSelectionTable
    (
        autoPtr,
        chainInjectionModel,
        dictionary,
        (
            const dictionary& dict,
            chainCloud& owner,
            const word& modelName
        ),
        (dict, owner, modelName)
    );

    chainInjectionModel
    (
        const dictionary& dict,
        chainCloud& owner,
        const word& modelName
    );

    static autoPtr<chainInjectionModel> New
    (
        const dictionary& dict,
        chainCloud& owner,
        const word& modelName
    );

    virtual ~chainInjectionModel() = default;

    const word& name() const { return name_; }

    //- Mass of one chain of this model
    scalar chainMass() const;

    //- Inject the chains due in [t0, t1]
    virtual void inject(scalar t0, scalar t1) = 0;

    //- Restart state (written in the cloud's uniform ledger dictionary)
    virtual void writeState(dictionary&) const {}
    virtual void readState(const dictionary&) {}
};

} // End namespace Foam

#endif
