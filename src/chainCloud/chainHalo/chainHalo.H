/*---------------------------------------------------------------------------*\
  chainFoam: chainHalo

Class
    Foam::chainHalo

Description
    The halo of a parallel run: each processor holds, besides the chains it
    owns (one parcel = one whole chain), ghost copies of the chains of its
    neighbour processors that lie near their common boundary, so that
    contacts between chains owned by different processors are found and
    resolved by both.

    Which chains: a chain goes to neighbour q when one of its segment end
    points or centres lies within its reach of a face of this processor's
    patches towards q (processor and processorCyclic patches, seen from
    this side), or of one of q's own processor faces (q's region seen from
    outside: a processor meeting this one only at a corner): a chain of q
    that can touch it has its mass centre in q's cells, and its segments
    within its extent (largest distance of a segment end from the mass
    centre) of it. A chain k goes when it lies within
        reach = base + (v_k + v_q) dt,
    base = the largest extent + two largest radii (the caller's), v_k its
    fastest point's speed and v_q the fastest of q's chains that could meet
    one of this processor's: those within base + (v + V) dt of the
    boundary, V the fastest chain of all (any chain of q that can meet one
    of ours within the step is among them), which each processor sends its
    neighbours first. A bound as safe as V's, and tighter where the fastest
    chains are away from the boundary (fibres thrown off a drum's flights).

    When: exchange() once per carrier step sends the whole chains (the
    chain core's pack: structure, state, accelerations, loads) and returns
    the ghosts; refresh() before each chain-core step sends again only the
    motion of the same chains (positions, orientations, speeds and
    accelerations: the loads change only where the owners set them for the
    step, and then go too; the contact forces of a spring-dashpot model are
    found anew in the sub-step), so each ghost starts every step from its
    owner's state and loads, bit for bit. Between refreshes each processor advances
    its ghosts with its own contacts; their results are discarded.

    Lending (balance(), chainDynamics lendChains): the processors compare
    their chain cores' work after each step, and the busier of two
    neighbours lends the other its chains whose mass centres lie nearest
    their boundary for the next step. The borrower advances them (ghosts
    there, with the ghosts' reach shifted by the depth lent); the lender
    keeps those it can still meet as ghosts refreshed from the borrower,
    sets the others aside, and takes every lent chain's state back at the
    end of the step: the boundary between the chains each advances moves,
    the parcels (cells, ledger, output) stay. With each contact resolved
    once (the speed exchange, sumChanges), a processor stands for the
    chains it advances (roles()), and the copies paired in the exchange
    are those in both chain cores (a chain set aside has none).

    What this gives: chains apart from the processor boundary, and pairs
    that meet across it with no third body in contact, move exactly as in
    a serial run; in a dense bed each side resolves a contact network that
    is cut at the halo's edge, so contacts across the boundary agree with
    serial to the solver's tolerance, not to round-off.

SourceFiles
    chainHalo.C

\*---------------------------------------------------------------------------*/

#ifndef chainHalo_H
#define chainHalo_H

#include "chainCore.H"
#include "fvMesh.H"
#include "boundBox.H"

namespace Foam
{

class chainHalo
:
    public chainCore::ChainSystem::Exchange
{
    const fvMesh& mesh_;

    //- The other processors; this side's faces towards each (processor and
    //  processorCyclic patches), and each one's own processor faces (a
    //  processor that touches this one only at a corner has none of the
    //  first)
    labelList procs_;
    List<labelList> faces_;
    List<List<pointField>> theirFaces_;
    List<boundBox> bounds_;

        //- The faces towards each neighbour (ours, and those of its own not among
        //  ours: a face of ours towards it is one of its own, reversed), as the
        //  triangles face::nearestPoint uses (a triangle as it is, a larger
        //  face fanned about its centre), each face with the sphere about
        //  its centre that holds it: a point farther from a face than the
        //  nearest found so far skips its triangles
        struct faceTriangles
        {
            point centre;
            scalar radius;
            label first, n;     // its triangles in tris_[q]
        };
        List<List<faceTriangles>> faceTris_;
        List<List<FixedList<point, 3>>> tris_;

        //- The faces towards each neighbour binned by their centres in a
        //  uniform grid of cubes of side h over their bounds, so that a
        //  point's nearest face is sought ring by ring outwards from its
        //  bin, up to the nearest found and the largest face's radius rMax
        struct faceGrid
        {
            point origin = Zero;
            scalar h = 1;
            scalar rMax = 0;
            FixedList<label, 3> n{{0, 0, 0}};
            labelListList bins;
        };
        List<faceGrid> grids_;

        //- Bin the faces towards the neighbour q
        void binFaces(label q);

    //- Owned chains sent to each neighbour in the last exchange
    List<labelList> send_;

    //- Ghosts received from each neighbour: first system index and count
    labelList recvStart_, recvCount_;

    //- The ghosts from each neighbour that it holds in its chain core too
    //  (all but the chains it lent here and set aside), in its order of
    //  send_: the copies whose speed changes the exchange pairs
    List<labelList> pairedIn_;

        //- Lending (balance()): per neighbour, the owned chains lent to it
        //  (it advances them; they are ghosts here) and the system indices
        //  of those it lent to this processor (advanced here, ghosts there)
        List<labelList> lentOut_, lentIn_;
        //- What refresh() of the state sends to and overwrites from each
        //  neighbour: the chains advanced here that it holds, and those it
        //  advances that this processor holds
        List<labelList> stateOut_, stateIn_;
        //- Signed number of chains lent across each pair of neighbours,
        //  from the lower-numbered processor to the higher (the same value
        //  on both: balance() computes it from the same gathered work)
        scalarList lend_;
        //- Gain of balance() (0: no lending)
        scalar lendGain_ = 0;
        //- haloReach chains (setChainReach): the gap added to the two
        //  chains' travel within which a chain goes to a neighbour whose
        //  chains it can meet (negative: haloReach boundary), and the
        //  periodic shifts the pairs are tried across
        scalar chainGap_ = -1;
        std::vector<chainCore::Vec3> shifts_;
        //- The owned chains kept in the chain core (all but those lent
        //  farther from the chains advanced here than they can reach), and
        //  the others, set aside: copies kept up to date by refresh() (a
        //  negative index -1 - j in stateIn_ names aside_[j])
        labelList keptOwned_, asideOwned_;
        //- The chain core's indices of the chains lent out and kept
        labelList lentOutCore_;
        mutable std::vector<chainCore::Chain> aside_;

        //- The speed exchange (sumChanges): per owned chain sent, where
        //  its copies' changes come in (neighbour, offset in recv_[q]);
        //  buffers kept with their capacity
        std::vector<std::vector<std::pair<label, size_t>>> sentTo_;
        List<std::vector<double>> out_, recv_, back_;
        //- refresh()'s messages, kept with their capacity
        mutable List<std::vector<double>> refreshOut_, refreshIn_;
        mutable std::vector<int> refreshed_;     // (refresh: the chains it set)
        //- Their lengths, agreed with each neighbour by exchange(): of the
        //  motion and of the loads, to it and from it (checked by refresh())
        List<FixedList<label, 4>> refreshSize_;
        //- Every chain sent has one copy at most (on every processor): one
        //  round of messages does, each side's change to the other
        bool singleRound_ = false;
        //- beginSum's messages: the first request, the next to test, and
        //  x; whether the halves apply (else the base class's; set by
        //  exchange(), the same on every processor)
        label sumStart_ = -1, sumNext_ = -1;
        double sumX_ = 0;
        bool halves_ = false;
        //- The speed exchanges since resetExchangeTime(), and the wall time
        //  in them (the wait for the neighbours included)
        label nExchanges_ = 0;
        double exchangeTime_ = 0;


    // Private member functions

        //- The lengths of refresh()'s messages to and from each
        //  neighbour, from this side's copies (the chain core's: kept
        //  owned chains, then the ghosts from firstGhost less those set
        //  aside), compared with the neighbour's (exchange() calls it;
        //  FatalError when they differ)
        void agreeRefreshSizes
        (
            const std::vector<chainCore::Chain>& owned,
            const std::vector<chainCore::Chain>& ghosts,
            const label firstGhost
        );
        //- Send out[q] to and receive in[q] from each neighbour q (sizes
        //  known to both sides), non-blocking
        void transfer
        (
            const List<std::vector<double>>& out,
            List<std::vector<double>>& in
        ) const;
        //- The single round's messages (singleRound_): out_ to each
        //  neighbour the changes here of its ghosts here, then of the
        //  chains sent to it (and x, if given); recv_ sized alike
        void packSingle
        (
            const std::vector<chainCore::Chain>& chains,
            const std::function<double*(int)>& delta,
            const double* x
        );
        //- delta from recv_ (the changes of the other copies); returns,
        //  per neighbour, where recv_ goes on after them (x, if sent)
        const std::vector<const double*>& unpackSingle
        (
            const std::vector<chainCore::Chain>& chains,
            const std::function<double*(int)>& delta
        );
        std::vector<const double*> recvRest_;
        //- The same, without waiting: returns the first of its requests
        //  (UPstream's), to wait for from there on
        label post
        (
            const List<std::vector<double>>& out,
            List<std::vector<double>>& in
        ) const;

    //- The bounds of the faces towards neighbour q, far wider
    boundBox reachBox(label q, scalar far) const;

    //- Lower d to the distance of p from the faces towards neighbour q
    //  where nearer (faces whose spheres are not nearer skipped); true as
    //  soon as d < enough
    bool nearestFace(const point& p, label q, scalar& d, scalar enough) const;

    //- Visit the faces towards neighbour q whose spheres may come within d
    //  of p (d read as the search goes), nearest bins first, until visit
    //  returns true (then true)
    template<class Visit>
    bool forFacesNear(const point& p, label q, const scalar& d, const Visit& visit) const;

    //- The distance of a point from the faces towards neighbour q, GREAT
    //  if it is farther than far
    scalar pointDistance(const point& p, label q, scalar far) const;

    //- The smallest distance of the chain's segment ends and centres from
    //  the faces towards neighbour q, GREAT if none is within far; the
    //  first found within enough (< far) is returned at once (one search
    //  of the faces about its mass centre for all its points)
    scalar distance
    (
        const chainCore::Chain& c,
        label q,
        scalar far,
        scalar enough
    ) const;

public:

    explicit chainHalo(const fvMesh& mesh);

    //- Rebuild the boundary geometry (after the mesh moved)
    void build();

    //- Number of neighbour processors
    label nNeighbours() const { return procs_.size(); }

    //- Lend chains to balance the work (chainDynamics lendChains): gain of
    //  the balance, 0 for none
    void setLending(scalar gain) { lendGain_ = gain; }
    bool lending() const { return lendGain_ > 0; }

    //- haloReach chains: of the chains within reach of the boundary, send
    //  a neighbour only those whose capsules come within
    //      (v_k + v_j) dt + gap
    //  of one of the chains j it advances there (the chains within reach
    //  of this side, whose capsules and speeds each processor sends its
    //  neighbours first, and the chains lent to it), tried across every
    //  combination of the periodic shifts (-1, 0 or +1 times each); gap
    //  < 0: every chain within reach (haloReach boundary)
    void setChainReach(scalar gap, const std::vector<chainCore::Vec3>& shifts)
    {
        chainGap_ = gap;
        shifts_ = shifts;
    }
    bool chainReach() const { return chainGap_ >= 0; }

    //- After a step: update the chains each processor lends its
    //  neighbours for the next (exchange()) from each processor's work in
    //  the step and its chains (owned, less those lent, plus those lent to
    //  it): each pair moves gain x half the difference of their works,
    //  counted in chains at the pair's mean work per chain. The same on
    //  every processor (one gather of two numbers each)
    void balance(scalar work, scalar nChains);

    //- The owned chains (indices into exchange()'s owned) that the chain
    //  core holds, in its order (the ghosts follow them), and those set
    //  aside (lent beyond the reach of the chains advanced here) with
    //  their states as their borrowers last sent them (refresh())
    const labelList& keptOwned() const { return keptOwned_; }
    const labelList& asideOwned() const { return asideOwned_; }
    const std::vector<chainCore::Chain>& aside() const { return aside_; }

    //- The neighbours and the signed numbers of chains to lend across each
    //  pair in the next exchange (written with the contact memory, so a
    //  restart lends as the run it continues); setLend takes them back,
    //  for the neighbours found here
    const labelList& neighbours() const { return procs_; }
    const scalarList& lend() const { return lend_; }
    void setLend(const labelList& procs, const scalarList& lend);

    //- The roles of the chain core's nCore chains after exchange()
    //  (firstGhost owned chains first): advanced[k] whether this processor
    //  advances chain k (its own but those lent out, and those lent to it),
    //  shared[k] whether another processor's chain core holds a copy of it
    void roles
    (
        label nCore,
        label firstGhost,
        std::vector<char>& advanced,
        std::vector<char>& shared
    ) const;

    //- Chains lent to neighbours and lent by them in the last exchange
    label nLentOut() const;
    label nLentIn() const;

    //- The owned chains lent to each neighbour in the last exchange
    //  (indices into exchange()'s owned)
    const List<labelList>& lentOut() const { return lentOut_; }

    //- Per-segment numbers of the chains lent out, from the borrowers that
    //  advanced them (what only they know: a lent chain's contacts and
    //  the solver's work on it). values(k, data) appends those of the
    //  chain core's chain k on this processor, per segment. Returns, per
    //  neighbour q, the values of lentOut()[q]'s chains in its order.
    //  Collective
    List<List<scalarList>> returnLent
    (
        const std::function<void(label, DynamicList<scalar>&)>& values
    ) const;

    //- Send the owned chains near each neighbour (speeds of their fastest
    //  points, base reach and step as in the description); receive theirs.
    //  Ghosts are appended to ghosts (and their ids to ghostIds) in the
    //  order in which refresh() will update them, from system index
    //  firstGhost on. Returns the number of chains sent.
    //  With lending, the chains to lend to q are those of this processor
    //  whose mass centres are nearest the boundary with q (none within
    //  reach of a third processor's); with D the distance from the
    //  boundary of the first mass centre beyond those lent, q advances
    //  chains up to D into this side: the chains sent are those within
    //  reach + D of it. With Dg the distance of the nearest mass centre of
    //  a chain advanced here (D, or a chain nearer that was not lent, near
    //  a third processor), q sends those within reach - Dg. A chain lent
    //  beyond reach of the chains advanced here (Dg) is left out of the
    //  chain core (keptOwned(), asideOwned()), and firstGhost counts the
    //  owned chains before that.
    label exchange
    (
        const std::vector<chainCore::Chain>& owned,
        const labelList& ownedIds,
        const scalarList& speed,
        scalar base,
        scalar dt,
        label firstGhost,
        std::vector<chainCore::Chain>& ghosts,
        DynamicList<label>& ghostIds
    );

    //- What refresh() sends
    //- The owned chains sent to each neighbour as ghosts at the last
        //  exchange (chain core indices)
        const List<labelList>& sent() const { return send_; }

        //- The ghosts from each neighbour that it holds in its chain core
        //  too (chain core indices)
        const List<labelList>& pairedIn() const { return pairedIn_; }

        //- The ghosts received from neighbour q (chain core indices from
        //  start, count of them)
        label ghostStart(label q) const { return recvStart_[q]; }
        label ghostCount(label q) const { return recvCount_[q]; }

        //- ChainSystem::Exchange: each ghost's change of speeds goes to its
        //  owner, which sums its copies' changes and sends each holder of
        //  a copy the sum of the others' (exact when one copy alone
        //  changed); two rounds of messages to the neighbours, or one
        //  where no chain has more than one copy (two processors, or no
        //  chain near a corner of three): then each side sends the other
        //  its changes of the chains they share, and the results are the
        //  same to the bit
        virtual void sumChanges
        (
            const std::vector<chainCore::Chain>& chains,
            const std::function<double*(int)>& delta
        );

        //- ChainSystem::Exchange: the largest of x over the processors
        virtual double maxOver(double x);

        //- ChainSystem::Exchange: sumChanges in halves, x with the changes
        //  (where one round of messages does, singleRound, and every
        //  other processor is a neighbour: then the neighbours' x and this
        //  one's are all there are; else sumChanges and maxOver)
        virtual void beginSum
        (
            const std::vector<chainCore::Chain>& chains,
            const std::function<double*(int)>& delta,
            double x
        );
        virtual bool ready();
        virtual double endSum
        (
            const std::vector<chainCore::Chain>& chains,
            const std::function<double*(int)>& delta
        );

    //- Speed exchanges (sumChanges) and their wall time since the last
    //  reset
    label nExchanges() const { return nExchanges_; }
    double exchangeTime() const { return exchangeTime_; }
    void resetExchangeTime() { nExchanges_ = 0; exchangeTime_ = 0; }

    enum class part { state, loads };


    //- Send the motion (or only the external loads) of the same chains and
    //  overwrite the ghosts' with their owners'. The state goes from the
    //  processor that advances a chain (a lent chain's borrower) to those
    //  that hold it as a ghost; the loads (the gas's, sampled in the
    //  parcel's cells) from the owner to every other holder
    void refresh(chainCore::ChainSystem& sys, part what = part::state) const;
};

} // End namespace Foam

#endif
