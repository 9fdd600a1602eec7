/*---------------------------------------------------------------------------*\
  chainFoam: flexible filamentous particles for OpenFOAM

Class
    Foam::chainCloud

Description
    A Lagrangian cloud of chainParcels (whole fibres) whose mechanics is the
    chain core's (chainCore::ChainSystem): reduced-coordinate chains,
    impulse or spring-dashpot contacts between segments, with the faces of
    the mesh's wall patches and with flights.

    Each evolve() (one carrier time step Dt):
      1. injection models add chains (every one counted in the ledger);
      2. the chains are handed to the chain core with their external loads
         (the coupling's forces; none in a pure DEM run), which advances
         them by Dt in stable sub-steps;
      3. the mass centres are tracked through the mesh (cell and processor
         ownership); a centre that leaves through a non-wall patch takes
         its chain out, counted per patch;
      4. the ledger is checked and written, then the cloud functions run.

    Settings: constant/<cloud>Properties
    \verbatim
    chainDynamics
    {
        contactModel    impulse;   // impulse | linearSpringDashpot | hertzMindlin
        restitution     0.4;
        friction        0.5;
        ...                         // see chainCloud.C, readParameters
    }
    walls                           // optional: motion of wall patches
    {
        drum { type rotating; origin (0 0 0); axis (0 0 1); rpm 10; startTime 0.5; }
    }
    flights { wall drum; number 6; height 0.04; }   // optional
    reboundPatches  (inlet);        // optional: non-wall patches the chains
                                    // bounce off (a gas distributor)
    forceModels     { ... }         // chainForceModel (e.g. slenderBodyDrag)
    coupling                        // with a gas solver only
    {
        voidFractionFloor   0.3;    // lowest gas fraction, in (0, 1)
        maxClippedFraction  0.01;   // clipped / total segment volume
        smoothingLength     0;      // [m] diffusion of the solids fraction
                                    // and of the momentum exchange
    }
    injectionModels { ... }         // chainInjectionModel
    cloudFunctions  { ... }         // chainCloudFunction
    \endverbatim

SourceFiles
    chainCloud.C

\*---------------------------------------------------------------------------*/

#ifndef chainCloud_H
#define chainCloud_H

#include "Cloud.H"
#include "chainParcel.H"
#include "chainLedger.H"
#include "chainHalo.H"
#include "IOdictionary.H"
#include <memory>
#include "fvMesh.H"
#include "PtrList.H"
#include "clockTime.H"
#include "volFields.H"
#include "OFstream.H"
#include "fvMatricesFwd.H"

namespace Foam
{

class chainInjectionModel;
class chainCloudFunction;
class chainForceModel;

class chainCloud
:
    public Cloud<chainParcel>
{
public:

    //- The gas of a coupled solver (kinematic pressure p)
    struct carrierFields
    {
        const volVectorField& U;
        const volScalarField& rho;
        const volScalarField& mu;
        const volScalarField& alpha;
        const volScalarField& p;
    };

    //- Motion of a wall patch (rigid velocity field)
    struct wallMotion
    {
        word type = "fixed";        // fixed | rotating | translating
        vector origin = Zero;
        vector axis = vector(0, 0, 1);
        scalar omega = 0;           // [rad/s]
        vector U = Zero;            // translating
        scalar startTime = 0;       // motion starts at this time
    };

private:

    const fvMesh& mesh_;
    IOdictionary dict_;
    vector g_;
    chainCore::Dimension dim_;
    scalar zMid_;

    chainCore::SystemParameters params_;
    chainCore::ChainSystem system_;

    //- Wall patches, their motions, and the chain core's walls of each
    HashTable<wallMotion> motions_;
    labelList wallPatches_;
    List<DynamicList<label>> patchWalls_;
    List<DynamicList<label>> patchWallFaces_;
    std::vector<chainCore::Wall> localWalls_;   // until placed (shareWalls)
    List<DynamicList<label>> remoteWalls_;      // others' faces (parallel)

    //- Flights: chain core wall indices, base angles, the motion they follow
    DynamicList<label> flightWalls_;
    List<scalar> flightAngle_;
    scalar flightRadius_, flightHeight_, flightZmin_, flightZmax_;
    word flightWall_;

    PtrList<chainInjectionModel> injectors_;
    PtrList<chainCloudFunction> functions_;
    PtrList<chainForceModel> forces_;
    scalar tauForces_;

    //- Non-wall patches the chains bounce off
    boolList rebound_;

    // Coupling with a gas (null in a pure DEM run)
    autoPtr<carrierFields> carrier_;
    scalar alphacMin_, maxClippedFraction_, smoothingLength_;
    autoPtr<volScalarField> alphap_;
    vectorField UTrans_;            // momentum given to the gas [kg m/s]
    scalarField UCoeff_;            // its linearisation [kg]
    scalar clippedVolume_, segmentVolume_;

    //- Cell of each chain's mass centre, core order (search hints)
    labelList chainCells_;

    //- Chain ids in the chain core's order at the last evolve: while they
    //  stay the same the contact memory (warm starts, tangential springs)
    //  carries over, and it is written for restarts
    labelList systemIds_;

        //- Parallel runs: ghost copies of the neighbours' chains near the
        //  processor boundaries follow the owned chains in the chain core
        autoPtr<chainHalo> halo_;
        //- parallelContacts once: each contact resolved by one processor,
        //  the shared chains' speeds summed after every sweep (impulse
        //  model); bothSides: resolved by both (each side's ghosts' results
        //  discarded)
        bool contactsOnce_ = false;
        //- Parallel runs: the ids of the chains of each neighbour held here
        //  in the last step (sharedMemory)
        List<labelList> ghostsFrom_;
        //- lendChains: what the halo balances by lending chains (none,
        //  work: the chain core's counted work, coreTime: its time), and
        //  the gain
        word lendBy_ = "none";
        scalar lendGain_ = 0.5;
        //- haloReach chains: a neighbour gets as ghosts only the chains
        //  near the boundary that can meet one it advances there
        //  (chainHalo::setChainReach); boundary: every chain within reach
        //  of the boundary
        bool haloChains_ = false;
        //- The chain core's contacts summed over the step's sub-steps
        scalar contactSteps_ = 0;
        label nOwned_;
        //- The chain core's index of each parcel's chain (in the order of
        //  buildSystem's parcels; -1 - j: lent and set aside, the halo's
        //  aside()[j]) and the owned chains in the core (before the ghosts)
        labelList coreOf_;
        //- Each parcel's place in buildSystem's parcels by its chain's id,
        //  from its chain's store at the end of evolve (advancedChain)
        Map<label> storedAt_;
        label nCoreOwned_ = 0;
        label nGhosts_;
        //- Parallel runs: the contact memory entries sent to the
        //  neighbours in this step (sharedMemory), those taken from theirs
        //  (the ones this processor lacked), and the neighbours' chains
        //  held in the last step whose memory went with them (ghostsFrom_,
        //  read back on a restart)
        label memorySent_ = 0, memoryTaken_ = 0, memoryHeld_ = 0;
        //- The chain core's contact memory after the hand-over: its entries
        //  and two sums of 20-bit hashes of them (memoryChecksum), each
        //  entry named by its chains' ids, not by the processor's numbering
        //  (with the debug switch chainCloud only: a pass over the whole
        //  memory each step, for restart checks)
        scalar memoryEntries_ = 0;
        FixedList<scalar, 2> memoryHash_{0, 0};
        //- memoryEntries_ and memoryHash_ of the chain core's memory
        void memoryChecksum();
        //- The owned chains' ids in the order of buildSystem's parcels
        labelList ownedIds_;

    chainLedger ledger_;

    //- Chains that left this step (id, patch, residence time, mass) and
    //  their file (master)
    DynamicList<scalar> exits_;
    autoPtr<OFstream> exitsFile_;
    label nextChainId_;
    label nCentresAtWall_;

    // Step statistics (last evolve)
    label nSubsteps_, nIterations_, nContacts_;
    //- Sub-steps per step at most (chainDynamics maxSubSteps)
    label maxSubSteps_;
    //- Segment length at most this many cell sizes (coupling)
    scalar maxSegmentCells_;
    scalar maxOverlap_, maxJointError_, cpuTime_, coreTime_;
    //- Wall time of the step in buildSystem (the halo's exchange in
    //  parallel) and between the chain core's sub-steps (the halo's
    //  refreshes, the sub-step's choice and the processors' agreement)
    scalar buildTime_ = 0, syncTime_ = 0;
    //- Contact updates of the impulse solver (contacts times sweeps)
    scalar contactSweeps_;
    //- The impulse solver's solves over the step (their counts in
    //  StepStatistics, summed by addSolves)
    chainCore::StepStatistics solves_;

    //- Per-segment numbers of the chain core's chains (chain, segment)
    //  for the owned chains, by chain id
    template<class Type, class Value>
    Map<List<Type>> bySegment(const std::vector<std::vector<Value>>& perSegment) const;

    void readParameters();
    void readCoupling();
    void writeExits();
    //- The force models' loads on the owned chains at their state
    void applyForces();
    //- Their reaction on the gas over a sub-step of h (coupled models)
    void transferMomentum(scalar h);
    void stepTooLarge(scalar h, scalar left, const labelList& ids);
    void depositVolume();
    template<class Type>
    void smooth(GeometricField<Type, fvPatchField, volMesh>& f) const;
    void buildWalls();
    void buildPeriodic();
    bool faceWall
    (
        const polyPatch& pp,
        const label facei,
        const pointField& pts,
        chainCore::Wall& w
    ) const;
    void moveWalls(scalar dt);
    void shareWalls(bool first);
    void buildSystem(const DynamicList<chainParcel*>& parcels, scalar dt);
    //- Parallel runs: per neighbour, the chain core's memory of
    //  the contacts of the chains it holds too (ids: the chain core's new
    //  chains), by chain id; and the neighbours' taken into the memory
    //  (collective), so that a contact resolved by another processor until
    //  now keeps its warm start and is not taken for a new impact
    List<scalarList> sharedMemory(const labelList& ids) const;
    void mergeSharedMemory(const List<scalarList>& out);
    void buildFlights();
    void updateWalls(scalar t);
    wordList exitPatchNames() const;
    IOobject ledgerIO(IOobject::readOption r) const;
    IOobject memoryIO(IOobject::readOption r) const;
    labelList parcelIds() const;
    void readContactMemory();
    void writeContactMemory() const;


public:

    //- Runtime type information
    TypeName("chainCloud");

    //- Keep freed memory in the process (glibc: no trimming of the heap
    //  below 1 GB, blocks up to 32 MB from the heap, not mapped afresh).
    //  A chain cloud frees and takes again buffers of the same sizes every
    //  step (the chains rebuilt from the parcels, a parallel run's ghosts,
    //  the contact lists): given back to the kernel, their pages are
    //  faulted in anew each time. The solvers call this first. Measured on
    //  the drum on 2 ranks (2.6 -> 2.7 s, 5 runs each alternating): 4.65 to
    //  5.40 s against 5.41 to 6.00 s, identical results
    static void keepFreedMemory();

    //- Construct from mesh, reading <name>Properties and any chains
    //  present at the start time
    chainCloud
    (
        const word& cloudName,
        const fvMesh& mesh,
        const vector& g,
        const carrierFields* carrier = nullptr
    );

    //- No copy
    chainCloud(const chainCloud&) = delete;

    virtual ~chainCloud();


    // Access

        const fvMesh& mesh() const { return mesh_; }
        const IOdictionary& dict() const { return dict_; }
        const vector& g() const { return g_; }
        chainCore::Dimension dimension() const { return dim_; }
        bool twoD() const { return dim_ == chainCore::Dimension::two; }

        //- The plane of 2D chains (z)
        scalar zMid() const { return zMid_; }
        chainCore::ChainSystem& system() { return system_; }
        const chainCore::ChainSystem& system() const { return system_; }

        //- The chain of the last evolve as stored into its parcel (the
        //  chain core's, or lent and set aside the halo's), by the chain's
        //  id: what the parcel's makeChain would build, without building
        //  it (the cloud functions' samples of every chain each step);
        //  nullptr for a chain not stored here since (injected, or come
        //  from another processor)
        const chainCore::Chain* advancedChain(label chainId) const;

        //- Parcel p's chain: advancedChain, or else built from the parcel
        //  into made (which holds it while the caller uses it)
        const chainCore::Chain& chainOf
        (
            const chainParcel& p,
            std::unique_ptr<chainCore::Chain>& made
        ) const;

        //- Contacts of the last chain-core step per segment of each owned
        //  chain, by chain id (chainCore::ChainSystem::contactCounts); a
        //  chain lent out (lendChains) has those of its borrower, which
        //  advanced it. Collective in a parallel run with lending
        Map<labelList> segmentContacts() const;

        //- The impulse solver's work of the last evolve per segment of
        //  each owned chain (contacts times the sweeps of their islands),
        //  by chain id (chainCore::ChainSystem::contactWork); as
        //  segmentContacts for the chains lent out
        Map<scalarList> segmentWork() const;
        chainLedger& ledger() { return ledger_; }
        const chainLedger& ledger() const { return ledger_; }

        //- Wall-clock time of the last evolve [s], and the part of it
        //  spent in the chain core's steps (the rest: sampling the gas,
        //  forces, the halo, spreading the volume and the sources)
        scalar evolveTime() const { return cpuTime_; }
        scalar coreTime() const { return coreTime_; }

        //- Coupled with a gas solver?
        bool coupled() const { return carrier_.valid(); }
        //- The chain core's first nOwned() chains are this processor's
        //  parcels, in order; ghosts (parallel) follow
        label nOwned() const { return nOwned_; }
        const carrierFields& carrier() const { return *carrier_; }

        //- Is patchi a wall for the chains (a wall patch or a rebound one)?
        bool isWall(const label patchi) const;

        //- Cell holding x, searched from the cell of chain chaini's mass
        //  centre (core order); that cell if x is outside the mesh
        label findCell(const chainCore::Vec3& x, const label chaini) const;
        //- The same, x first tested in cell nearby (>= 0: the cell found
        //  for a point close to x, the one before along a chain) and its
        //  face neighbours, which hold most such points
        label findCell
        (
            const chainCore::Vec3& x,
            const label chaini,
            const label nearby
        ) const;
        //- The same from a given cell (the hint), e.g. a parcel's own cell
        label findCellNear(const chainCore::Vec3& x, const label hintCell) const;
        //- x as a mesh point (2D: in the slab's mid-plane; periodic: back
        //  into the domain)
        point meshPoint(const chainCore::Vec3& x) const;
        //- Cell of chain chaini's mass centre (core order; -1: none)
        label chainCell(const label chaini) const;
        //- celli if it holds x, else the first of its face neighbours
        //  that does, else -1
        label inCellOrNeighbours(const point& x, const label celli) const;
        //- findCellNear for a mesh point
        label findCellAt(const point& x, const label hint) const;

        //- Size of a cell: edge of the cube of its volume, in 2D of the
        //  square of its volume over the slab depth
        scalar cellSize(const label celli) const;

        //- Momentum dI [kg m/s] given to the gas in celli, with the
        //  implicit coefficient dK [kg] (d dI/d U_gas = -dK)
        void addMomentumTransfer(const label celli, const vector& dI, scalar dK)
        {
            UTrans_[celli] += dI;
            UCoeff_[celli] += dK;
        }

        //- Motion of a wall patch (fixed if not listed)
        wallMotion motion(const word& patchName) const;

        //- Velocity of wall patch at x at time t
        vector wallVelocity(const wallMotion& m, const vector& x, scalar t) const;

        //- Mass and number of chains in the domain (global)
        chainLedger::entry inDomain() const;

        //- This processor's part of inDomain (not reduced)
        chainLedger::entry localInDomain() const;

        //- Output directory of cloud functions and the ledger
        fileName outputDir(const word& name) const;


    // Chains

        //- Add a chain made by an injector. Collective: every processor
        //  calls it with the same chain; the one that owns the mass
        //  centre's cell takes it. Returns false (on all processors) if
        //  no cell holds the mass centre.
        bool addChain
        (
            const chainCore::Chain& c,
            const label typeId,
            const word& injector
        );

        //- Called by a parcel leaving through patch patchi
        void exitThroughPatch(const chainParcel& p, const label patchi);

        //- Called by a parcel whose centre reached a wall face
        void centreAtWall() { ++nCentresAtWall_; }


    // Evolution

        //- Advance by the carrier's time step
        void evolve();

        //- Solids (segment) volume fraction, spread along the segments
        const volScalarField& theta() const { return *alphap_; }

        //- Floor of the gas fraction
        scalar alphacMin() const { return alphacMin_; }

        //- Semi-implicit momentum source on the gas of the last evolve
        //  [N/m^3]: UTrans/(V Dt) - UCoeff/(V Dt) (U - U_old)
        tmp<fvVectorMatrix> SU(volVectorField& U) const;

        //- Print a summary to Info
        void info() const;

        //- Write the chains, the ledger state and the cloud functions
        virtual void writeFields() const;
};

} // End namespace Foam

#endif
