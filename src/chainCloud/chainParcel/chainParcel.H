/*---------------------------------------------------------------------------*\
  chainFoam: flexible filamentous particles for OpenFOAM

Class
    Foam::chainParcel

Description
    One parcel = one whole fibre: a chain of rigid slender segments joined
    by ball-and-socket joints (chainCore::Chain). The parcel's tracked
    position is the chain's mass centre, which fixes the cell and the
    processor that own the chain, so a fibre never splits across
    processors.

    The exact mechanical state is kept as the chain core holds it: the first
    end of the chain, one unit quaternion per segment (w x y z) and the
    generalized speeds (mass-centre velocity, then segment angular
    velocities: 2 + N components in 2D, 3 + 3N in 3D). Written with enough
    digits (writePrecision 17 or binary), a restart continues bit for bit.

    Written at every write time in <time>/lagrangian/<cloud>/:
      the exact state, read on restart, as plain label/scalar/vector
      fields (one per segment or joint index k up to the longest chain;
      shorter chains repeat their last values), which decomposePar,
      reconstructPar, foamToVTK and ParaView all carry:
        chainId typeId birthTime nSegments chainStart
        U                                   mass-centre velocity
        segment<k>Length Diameter Density   [m] [m] [kg/m^3]
        segment<k>Qw, segment<k>Qxyz        orientation quaternion
        segment<k>Omega                     angular velocity [rad/s]
        joint<k>Stiffness Damping           bending spring and damper
      for viewing:
        d (largest segment diameter), node0 .. nodeN (segment end points)

SourceFiles
    chainParcel.C
    chainParcelIO.C

\*---------------------------------------------------------------------------*/

#ifndef chainParcel_H
#define chainParcel_H

#include "chainCore.H"
#include "particle.H"
#include "IOstream.H"
#include "autoPtr.H"

namespace Foam
{

class chainCloud;
class chainParcel;

Ostream& operator<<(Ostream&, const chainParcel&);

/*---------------------------------------------------------------------------*\
                         Class chainParcel Declaration
\*---------------------------------------------------------------------------*/

class chainParcel
:
    public particle
{
    // Private data

        //- Global, persistent chain number (0, 1, ... in order of creation)
        label chainId_;

        //- Colour or injector tag (drum layers: 0 red, 1 green, 2 blue)
        label typeId_;

        //- Time the chain entered the domain (injection or start)
        scalar birthTime_;

        //- First end of the chain
        vector start_;

        //- Displacement of the mass centre still to be tracked this step
        vector displacement_;

        //- Per segment: length, diameter, density
        scalarField length_;
        scalarField diameter_;
        scalarField density_;

        //- Per joint (N - 1): bending stiffness [N m/rad], damping [N m s/rad]
        scalarField stiffness_;
        scalarField damping_;

        //- 4 N quaternion components (w x y z per segment)
        scalarField quaternions_;

        //- Generalized speeds
        scalarField speeds_;


    // Private Member Functions

        //- The segments' length, diameter and density into s (nSegments)
        void segmentProperties(chainCore::SegmentProperties* s) const;

        //- The joints, configuration and speeds of this parcel's state
        //  given to c, a chain of its segments (both makeChain)
        void setChainState(chainCore::Chain& c) const;


public:

    friend class Cloud<chainParcel>;

    //- Tracking data: the base one (switchProcessor, keepParticle)
    typedef particle::trackingData trackingData;


    // Static data

        //- Runtime type information
        TypeName("chainParcel");

        //- String representation of properties
        AddToPropertyList
        (
            particle,
            " chainId typeId birthTime start displacement"
            " (length) (diameter) (density) (stiffness) (damping)"
            " (quaternions) (speeds)"
        );


    // Constructors

        //- Construct at a position in a cell, with an empty chain
        chainParcel
        (
            const polyMesh& mesh,
            const vector& position,
            const label celli = -1
        );

        //- Construct from barycentric coordinates
        chainParcel
        (
            const polyMesh& mesh,
            const barycentric& coordinates,
            const label celli,
            const label tetFacei,
            const label tetPti
        );

        //- Construct from Istream
        chainParcel
        (
            const polyMesh& mesh,
            Istream& is,
            bool readFields = true,
            bool newFormat = true
        );

        //- Construct and return a clone
        virtual autoPtr<particle> clone() const
        {
            return autoPtr<particle>(new chainParcel(*this));
        }

        //- Factory class to read-construct particles used for parallel
        //  transfer
        class iNew
        {
            const polyMesh& mesh_;

        public:

            iNew(const polyMesh& mesh)
            :
                mesh_(mesh)
            {}

            autoPtr<chainParcel> operator()(Istream& is) const
            {
                return autoPtr<chainParcel>::New(mesh_, is, true);
            }
        };


    // Member Functions

        // Access

            label chainId() const { return chainId_; }
            label& chainId() { return chainId_; }
            label typeId() const { return typeId_; }
            label& typeId() { return typeId_; }
            scalar birthTime() const { return birthTime_; }
            scalar& birthTime() { return birthTime_; }
            label nSegments() const { return length_.size(); }
            const scalarField& segmentLength() const { return length_; }
            const scalarField& segmentDiameter() const { return diameter_; }
            const scalarField& segmentDensity() const { return density_; }
            const vector& start() const { return start_; }
            const scalarField& speeds() const { return speeds_; }
            vector& displacement() { return displacement_; }

            //- Mass [kg]
            scalar mass() const;

            //- Largest segment diameter
            scalar maxDiameter() const;


        // Chain state

            //- Build the chain core's chain from this parcel's state
            chainCore::Chain makeChain(chainCore::Dimension dim) const;

            //- The same chain made in c, in the storage c holds (no
            //  allocation when it had as many segments: Chain::remake)
            void makeChain(chainCore::Dimension dim, chainCore::Chain& c) const;

            //- Take segments, joints and state from the chain core
            void storeChain(const chainCore::Chain& c);

            //- Mass centre of the stored chain
            vector massCentre(chainCore::Dimension dim) const;


        // Tracking

            //- Track the mass centre through the mesh by displacement_
            bool move(chainCloud&, trackingData&, const scalar trackTime);

            //- Non-wall, non-coupled patches are exits, counted per patch
            bool hitPatch(chainCloud&, trackingData&);

            //- Processor patch: hand over
            void hitProcessorPatch(chainCloud&, trackingData&);

            //- Wall patch: the chain core keeps the segments off the wall;
            //  a mass centre that reaches one (a bent fibre hugging a
            //  concave wall) stops there for this step and is counted
            void hitWallPatch(chainCloud&, trackingData&);

            //- Transform the chain state (cyclic and processorCyclic)
            virtual void transformProperties(const tensor& T);
            virtual void transformProperties(const vector& separation);


        // I-O

            static void readFields(Cloud<chainParcel>& c);
            static void writeFields(const Cloud<chainParcel>& c);

            friend Ostream& operator<<(Ostream&, const chainParcel&);
};


} // End namespace Foam

#endif
