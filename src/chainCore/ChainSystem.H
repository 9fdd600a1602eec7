/*---------------------------------------------------------------------------*\
  chainCore

Class
    chainCore::ChainSystem

Description
    Chains, walls, gravity and one contact model, advanced in time.

    Time integration (one step of size h)
        The velocity Verlet (kick-drift-kick) scheme in the generalized
        speeds of every chain, which is exact for free flight under
        constant forces and second order with bounded energy error for
        pendula and springs:
            u+ = u + h/2 a(q, u)        kick
            [impulse model: speculative contact impulses on u+, so that no
             contact closes further than its gap during the drift]
            q' = q (+) h u+             drift (exponential map for rotations)
            u' = u+ + h/2 a(q', u+)     kick
            [impulse model: impacts at q' with Poisson restitution]
        Impacts happen by default at the end of the step in which they
        close (Moreau time stepping: restitution from the exact pre-impact
        velocity, the small overlap removed by the split impulse). With
        exactImpactTiming, a step is shortened to end at the first
        time an approaching contact closes (the root of
        gap + v_n s + a_n s^2/2), so impacts happen at the right time and
        the free-flight segments before and after are exact: bounce heights
        follow e^(2n) h0 to round-off. At most maxImpactCuts shortened
        steps per nominal step keep a dense bed from crawling; impacts
        beyond that are resolved at the end of the step.

    Contact detection (impulse model)
        A pair is a contact of the step when its gap is within what its
        two chains can close in it, (v_a + v_b) h + g h^2 + d_min/10 (v:
        a chain's fastest point, a wall's speed for a wall), found among
        the broad phase's candidates (a Verlet list searched again when
        the segments have moved through its margin). The end of a step
        finds the contacts at the new configuration within the gaps the
        next step will need (its chains a twentieth and g h faster) and
        builds their rows; the next step takes them if nothing has changed
        the chains or walls since and no chain has outgrown its gap, else
        it finds them again. One search and one set of rows per step
        instead of two. The contacts taken are those of a search within
        the larger gaps: the same, but for the rare contact whose gap is
        not its distance (a segment behind a one-sided face, measured
        along the face's normal), which a search within the smaller gaps
        may leave out for a step.

    Time step criterion (stableTimeStep)
        h = min( maxStep,
                 motionFraction * d_min / v_max,       (no tunnelling)
                 springFraction / max(sqrt(k/I), c/I), (joint springs)
                 softFraction * t_contact )            (soft models)
        The impulse model has no contact stiffness, hence no contact limit.
        Speculative contacts keep fast segments from tunnelling for any
        motionFraction up to 4 (the broad-phase cells widen with it); a
        pair that would close deeper than d/8 within one step is stopped at
        contact, and the end of the step sends it apart at e times its
        approach speed (a separation target of the restitution re-solve:
        its compression impulse is split between the two passes and may be
        shared with the chains behind it, so Poisson's e P_c of the last
        pass alone would lose it), so a fast impact rebounds at e v
        whatever the step
        (Bounce.SpeculativeImpactRestitutes: e 0, 0.4, 0.9 within 2 % at
        0.2 and 1 ms steps, 2 m/s onto a floor).

    Sub-stepping inside a fluid step
        advance(Dt) takes as many stable steps as needed to reach t + Dt
        exactly, with the chains' external forces (the fluid's) held fixed.

\*---------------------------------------------------------------------------*/
#ifndef chainCore_ChainSystem_H
#define chainCore_ChainSystem_H

#include "BroadPhase.H"
#include "Chain.H"
#include "ContactModel.H"
#include "KeyCache.H"
#include "Wall.H"
#include <algorithm>
#include <functional>
#include <memory>
#include <unordered_map>
#include <vector>

namespace chainCore
{

struct SystemParameters
{
    Dimension dim = Dimension::two;
    Vec3 gravity = Vec3(0, -9.81, 0);
    std::string contactModel = "impulse";
    ContactParameters contact;

    // impulse solver: projected Gauss-Seidel ("pgs"), or its sweeps with
    // the nonsmooth nonlinear conjugate gradient step of Silcowitz,
    // Niebe and Erleben (2010) after each ("nncg")
    std::string solver = "pgs";
    //- The solver names, in the order input errors list them
    static const std::vector<std::string>& solvers();
    int maxIterations = 50;
    double tolerance = 1e-6;            // [m/s] on velocity changes
    bool exactImpactTiming = false;     // true: split steps at impact times
    int maxImpactCuts = 8;

    // time step criterion
    double maxStep = 1e-4;              // [s]
    double motionFraction = 0.25;
    double springFraction = 0.2;
    double softFraction = 0.05;

    bool selfContact = true;            // non-adjacent segments of one chain

    // the search's margin may widen up to this many times its base where
    // the lists last only a few sub-steps among few candidates (a dilute
    // cloud: ChainSystem::findCandidates); 1: never. The contacts are the
    // same either way
    double searchMarginMax = 3;

    void check() const;
};


struct StepStatistics
{
    // of the last step (summed over its sub-steps)
    int nContacts = 0;          // touching contacts at the end of the step
    int nImpacts = 0;           // contacts that restituted
    int iterations = 0;         // PGS sweeps, all phases
    // the impulse solver's convergence: the islands solved (each solve
    // sweeps every island of chains in contact to its own convergence),
    // those stopped at maxIterations while their last sweep still changed
    // a contact's relative velocity by tolerance or more, and the largest
    // such change [m/s]: of the solves for the velocities, and of those
    // for the split impulse's pseudo-velocities that remove overlaps
    int solves = 0;
    int cappedSolves = 0;
    double maxLastChange = 0;
    int recoverySolves = 0;
    int cappedRecoverySolves = 0;
    double maxRecoveryChange = 0;
    //- The solves' counts of s added to these (of the largest changes the
    //  larger): a caller's sum over steps
    void addSolves(const StepStatistics& s)
    {
        solves += s.solves;
        cappedSolves += s.cappedSolves;
        maxLastChange = std::max(maxLastChange, s.maxLastChange);
        recoverySolves += s.recoverySolves;
        cappedRecoverySolves += s.cappedRecoverySolves;
        maxRecoveryChange = std::max(maxRecoveryChange, s.maxRecoveryChange);
    }
    long contactSweeps = 0;     // contact updates: contacts times sweeps
    int nSubsteps = 0;          // sub-steps (> 1: split at impact times)
    double maxOverlap = 0;      // deepest overlap at the end of the step [m]
    double h = 0;               // last sub-step
    bool shortened = false;     // a sub-step ended at an impact time

    // totals
    long totalSteps = 0;
    long totalSearches = 0;     // the candidates searched for anew
    long totalImpacts = 0;
    double lastImpactTime = -1;
};


class ChainSystem
{
public:

    explicit ChainSystem(const SystemParameters& p);

    int addChain(const Chain& c);
    int addWall(const Wall& w);

    //- Replace wall k (a flight set to its position at a new time)
    void setWall(int k, const Wall& w) { walls_[k] = w; facesDirty_ = true; candValid_ = false; }

    //- Replace the state of chain k by c (the same segments): keeps the
    //  contact memory, so warm starts and tangential springs carry on
    void setChain(int k, const Chain& c)
    {
        setChainWith(k, [&c](Chain& x) { x = c; });
    }

    //- The same, chain k set in place by set(chain), which makes it
    //  anew in the storage it holds (Chain::remake) instead of copying a
    //  chain made apart: a cloud setting every chain from its parcel every
    //  carrier step
    template<class Set>
    void setChainWith(int k, Set&& set)
    {
        Chain& c = chains_[k];
        const int nSeg = c.nSegments(), nDofs = c.nDofs();
        set(c);
        // (another number of segments or speeds: the segments indexed anew)
        if (c.nSegments() != nSeg || c.nDofs() != nDofs) indexDirty_ = true;
        dirty_ = true;
        scanValid_ = false;
    }

    //- Warm-start impulses and tangential springs, keyed by the global
    //  segment indices (chains in the order they were added); for restarts
    struct ContactMemory
    {
        std::vector<std::pair<uint64_t, Vec3>> speculative, impact, history;
    };
    ContactMemory contactMemory() const;
    //- The same entries, visited in place without a copy: f(kind, entry)
    //  for kind 0 (speculative), 1 (impact), 2 (history), each kind's
    //  entries in key order
    template<class F>
    void forEachContactMemory(F&& f) const
    {
        const KeyCache* caches[3] = {&specCache_, &impactCache_, &history_};
        for (int kind = 0; kind < 3; ++kind)
        {
            for (const KeyCache::Entry& e : *caches[kind]) f(kind, e);
        }
    }
    void setContactMemory(const ContactMemory& m);
    //- Add the entries of m that the memory lacks (the memory of contacts
    //  that another processor resolved until now and this one resolves
    //  from now on, sent by it: setExchange); its own entries stay. The
    //  chains whose owner changed then keep their contacts' memory: a
    //  contact of theirs without memory is a new one, restituted as in
    //  serial. Returns the number of entries taken (those it lacked)
    size_t mergeContactMemory(const ContactMemory& m);

    //- The key of a contact in the memory: global segment indices a < b
    //  (b = nSegments() + the wall's index for a wall contact), the
    //  geometric feature (0-15) and the periodic shift code of b's image
    //  (0 none, +-(p+1) along periodic direction p)
    static uint64_t contactKey(uint64_t a, uint64_t b, int feature, int shift)
    {
        const uint64_t k = (a << 36) | (b << 4) | uint64_t(feature & 15);
        return shift == 0 ? k : k ^ (uint64_t(shift + 64)*0x9E3779B97F4A7C15ULL);
    }

    //- Keys from here up are not in the order of their contacts' segments
    //  (the periodic pairs' hashed keys but for one in nSegments/2^28):
    //  the contact memory sets them aside when it sorts
    uint64_t strayKeys() const
    {
        const uint64_t n = uint64_t(indexedSegments());
        return n < (uint64_t(1) << 28) ? n << 36 : uint64_t(-1);
    }

    //- Back from a key of this system: false when no shift code of its
    //  periodic directions gives segments a < nSegments() and b below
    //  nSegments() + the number of walls
    bool decodeContactKey
    (
        uint64_t key, uint64_t& a, uint64_t& b, int& feature, int& shift
    ) const;

    //- The same with the system's segment count given (nSegments(), which
    //  sums over the chains while the segment index is out of date: a
    //  caller decoding many keys counts once)
    bool decodeContactKey
    (
        uint64_t key, uint64_t nSeg, uint64_t& a, uint64_t& b, int& feature,
        int& shift
    ) const;

    //- A periodic direction (a pair of translational cyclic patches): the
    //  domain repeats with translation shift, its first plane passing
    //  through point. The caller keeps the chains' mass centres inside;
    //  segments on either side see each other and the walls through
    //  periodic images, so a chain crossing keeps its contacts.
    void addPeriodic(const Vec3& shift, const Vec3& point);
    int nPeriodic() const { return int(periodic_.size()); }
    //- The shifts of the periodic directions (addPeriodic's)
    std::vector<Vec3> periodicShifts() const
    {
        std::vector<Vec3> s;
        for (const Periodic& q : periodic_) s.push_back(q.shift);
        return s;
    }

    //- A point taken back into the periodic domain (unchanged without
    //  periodic directions)
    Vec3 wrap(Vec3 x) const;

    //- Largest finite speed of a point of a chain, |v| + |omega| L/2 over
    //  its segments, and the chain having it (-1 without chains); finite is
    //  false when some chain's speed is not finite, chain is then the first
    double fastestChain(int& chain, bool& finite) const;

    //- Remove every chain (walls stay); the contact memory goes with them
    void clearChains();
        //- Replace the chains by others, keeping the contact memory (warm
        //  starts, tangential history) of every pair whose chains are kept:
        //  oldIndex[k] is the present index of new chain k, or -1 for a
        //  chain that is new. Pairs that change order, and contacts through
        //  periodic images, start afresh.
        void replaceChains(std::vector<Chain> chains, const std::vector<int>& oldIndex);

    //- Forget warm-start impulses and tangential springs
    void clearContactMemory();

    //- The chains (the non-const access counts as a change of their state)
    std::vector<Chain>& chains() { scanValid_ = false; return chains_; }
    //- A change of the motion of some chains only (not their number or
    //  structure: a parallel run's ghosts set to their owners' state):
    //  f(chains) changes them and returns the indices of those it changed
    //  (a std::vector<int>), whose speeds and displacements are then
    //  scanned again; those scanned for the others stay (the last
    //  sub-step's contacts are not taken for the next one: they were found
    //  with the old states). std::out_of_range for an index not a chain's
    template<class F>
    void changeChains(F&& f) { changed(f(chains_)); }
    const std::vector<Chain>& chains() const { return chains_; }
    std::vector<Wall>& walls() { candValid_ = false; return walls_; }
    const SystemParameters& parameters() const { return p_; }
    const ContactModel& contactModel() const { return *model_; }
    int nSegments() const
    {
        int n = 0;
        for (const Chain& c : chains_) n += c.nSegments();
        return n;
    }

    //- nSegments(), the indexed count while the index holds (nSegments()
    //  sums over the chains: at 100,000 chains a pass over every chain, a
    //  miss in the cache each, which the contact memory made twice a call)
    int indexedSegments() const
    {
        return indexDirty_ ? nSegments() : int(owner_.size());
    }

    double time() const { return t_; }
    void setTime(double t) { t_ = t; }

    //- One step of exactly h (internally split at up to maxImpactCuts
    //  impact times)
    void step(double h);

    //- One sub-step of at most h that ends at the first impact time if
    //  one comes sooner; returns the time advanced (single-impact studies)
    double stepToImpact(double h);

    //- Evaluate mass matrices and accelerations at the current state
    //  (done by step and advance; call it to read energies before)
    void update();

    //- Advance exactly by dt with stable sub-steps
    void advance(double dt);

    //- Documented stable step at the current state
    double stableTimeStep();

    //- What sets the stable step: the criterion, the chain it comes from
    //  (-1 for maxStep and the contact model's) and the step it allows
    struct StepLimit
    {
        enum class Kind { maxStep, motion, jointSpring, contactStiffness };
        Kind kind = Kind::maxStep;
        int chain = -1;
        double h = 0;
        const char* name() const
        {
            switch (kind)
            {
                case Kind::motion: return "motion (motionFraction d_min/v_max)";
                case Kind::jointSpring: return "joint stiffness or damping (springFraction/rate)";
                case Kind::contactStiffness: return "contact stiffness (softFraction t_contact)";
                default: return "maxStep";
            }
        }
    };

    //- The stable step and the criterion that sets it
    StepLimit stableTimeStepLimit();

    //- Change the impulse solver's iteration limit and tolerance
    void setSolver(int maxIterations, double tolerance)
    {
        p_.maxIterations = maxIterations;
        p_.tolerance = tolerance;
        p_.check();
    }

    //- Call after changing chains, walls or loads from outside
    void markDirty() { dirty_ = true; scanValid_ = false; }
    //- The next step's broad phase searches as if the fastest point moved
    //  at least at v (a parallel run gives every processor the speed of
    //  the fastest chain of all); reset after the step. The contacts found
    //  do not depend on it: each pair's gap comes from its own chains'
    //  speeds
    void setDetectionSpeed(double v) { vDetect_ = v; }

    double kineticEnergy() const;
    double potentialEnergy() const;
    Vec3 linearMomentum() const;
    double maxJointError() const;

    const StepStatistics& statistics() const { return stats_; }

    //- Contacts of the last step per segment: counts[chain][segment], a
    //  pair counted for both segments, a wall contact for its segment
    //  (touching contacts of the impulse model, overlapping ones of the
    //  soft models). The work of a step grows with them: what a
    //  fibre-weighted decomposition balances
    std::vector<std::vector<int>> contactCounts() const;

    //- The impulse solver's work per segment since resetContactWork()
    //  (or since the chains were added or replaced): work[chain][segment]
    //  = the sweeps of every contact of the segment, summed over the steps
    //  and the solver's passes (a pair counted for both segments). A
    //  contact costs one update per sweep of its island, and an island
    //  sweeps until it converges: a dense bed's contacts cost many times a
    //  loose cluster's. What a work-weighted decomposition balances
    std::vector<std::vector<double>> contactWork() const;
    void resetContactWork() { std::fill(segWork_.begin(), segWork_.end(), 0.0); }

    //- Parallel runs, impulse model: the processors' exchange of the
    //  speeds of the chains that more than one of them holds (a chain and
    //  its ghost copies). With it each contact is resolved once, by one
    //  processor, and the copies' speed changes are summed after every
    //  sweep of the solver (the processors sweep in step)
    class Exchange
    {
    public:
        virtual ~Exchange() = default;
        //- delta(k) points at chain k's change of speeds on this processor
        //  since the last exchange (chains[k].nDofs() values), for every
        //  chain marked shared; replace it by the sum of the changes of
        //  the chain's other copies
        virtual void sumChanges
        (
            const std::vector<Chain>& chains,
            const std::function<double*(int)>& delta
        ) = 0;
        //- The largest of x over the processors
        virtual double maxOver(double x) = 0;

        //- sumChanges in two halves, so that a processor does other work
        //  while the messages travel: beginSum sends this processor's
        //  changes and x, ready() tells whether endSum would not wait,
        //  endSum replaces the changes by the sums (as sumChanges) and
        //  returns the largest x of all processors (maxOver). delta's
        //  values must stay as they are in between. By default the whole
        //  exchange in beginSum and the all-reduce in endSum
        virtual void beginSum
        (
            const std::vector<Chain>& chains,
            const std::function<double*(int)>& delta,
            double x
        )
        {
            sumChanges(chains, delta);
            x_ = x;
        }
        virtual bool ready() { return true; }
        virtual double endSum
        (
            const std::vector<Chain>& /*chains*/,
            const std::function<double*(int)>& /*delta*/
        )
        {
            return maxOver(x_);
        }

    private:
        double x_ = 0;
    };

    //- Resolve each contact once across processors (see Exchange): key[k]
    //  chain k's global id, owned[k] whether this processor owns it,
    //  shared[k] whether another processor holds a copy of it (a ghost,
    //  or an owned chain sent as one). A contact between two chains is
    //  resolved by the owner of one of them, chosen by a hash of the two
    //  keys, against a wall by the chain's owner; the others are not even
    //  searched for here.
    //  Called after the chains are set; nullptr: every contact found is
    //  resolved here (serial runs)
    void setExchange
    (
        Exchange* ex,
        const std::vector<long>& key,
        const std::vector<char>& owned,
        const std::vector<char>& shared
    );
    bool exchanging() const { return exchange_ != nullptr; }


private:

    // global segment ids; shift: 0, or +-(p+1) for b (the segment, for a
    // wall) displaced by +- periodic_[p].shift
    struct Candidate { uint32_t a, b; int shift = 0; };
    struct WallCandidate { uint32_t seg, wall; int shift = 0; };
    struct Periodic { Vec3 shift, n; double lo, hi; };

    //- A contact of the impulse solver and its rows
    //  (104 bytes, the fields every pass reads in its first 48: a dense
    //  bed's passes over a million contacts stream them from memory; the
    //  friction directions, the solver's W and the rows' offsets, which
    //  made it 352 bytes, are derived or kept in the arena, as is the
    //  wall's velocity; its points and normal, which only the sort by
    //  height and the rows read, are in points_, and made it 192 bytes;
    //  the feature and the soft models' weight are in its key and in
    //  PointContact)
    struct Contact
    {
        int ca = 0, sa = 0, cb = -1, sb = 0;   // chain/segment; cb = -1: wall sb
        int nA = 0, nB = 0;     // speed lengths of the rows' chains (nB 0: a wall or ca itself)
        // the rows in the arena from here, column major: J_A (nr x nA), K_A
        // = M_A^-1 J_A^T (nA x nr), J_B and K_B (nB), W = J M^-1 J^T (nr x
        // nr), then the wall's velocity in the local frame (n, t1, t2; nr)
        size_t off = 0;
        uint64_t key = 0;
        double gap = 0;
        Vec3 lambda = Vec3::Zero();     // accumulated impulse, local frame
        double target = 0;      // normal velocity target
        double lo = 0;          // lower bound of the normal impulse
        double vn0 = 0;         // normal velocity before impulses
        uint32_t geo = 0;       // its points and normal: points_[geo]
    };
    //- A contact's points on its segments (or wall) and its normal, from
    //  b to a, as the last narrow phase found them (points_ holds those of
    //  its contacts, in its order before the sort by height: Contact::geo)
    struct ContactPoints { Vec3 pA, pB, n; };
    mutable std::vector<ContactPoints> points_;
    //- Where a contact's rows start in the arena (nr rows: 2 in 2D, 3 in 3D)
    //  (the layout from the rows' start, for nr rows and speed lengths nA,
    //  nB: the contacts' offsets, the solver rows' and the rows' length)
    static constexpr int rowsKA(int nr, int nA) { return nr*nA; }
    static constexpr int rowsJB(int nr, int nA) { return 2*nr*nA; }
    static constexpr int rowsKB(int nr, int nA, int nB) { return 2*nr*nA + nr*nB; }
    static constexpr int rowsW(int nr, int nA, int nB) { return 2*nr*(nA + nB); }
    static constexpr int rowsVWall(int nr, int nA, int nB) { return 2*nr*(nA + nB) + nr*nr; }
    static constexpr int rowsLength(int nr, int nA, int nB) { return 2*nr*(nA + nB) + nr*nr + nr; }
    static size_t offKA(const Contact& c, int nr) { return c.off + size_t(rowsKA(nr, c.nA)); }
    static size_t offJB(const Contact& c, int nr) { return c.off + size_t(rowsJB(nr, c.nA)); }
    static size_t offKB(const Contact& c, int nr) { return c.off + size_t(rowsKB(nr, c.nA, c.nB)); }
    static size_t offW(const Contact& c, int nr) { return c.off + size_t(rowsW(nr, c.nA, c.nB)); }
    static size_t offVWall(const Contact& c, int nr) { return c.off + size_t(rowsVWall(nr, c.nA, c.nB)); }
    //- Throws when the rows' arena (its length n) outgrows the solver
    //  rows' 32-bit places
    static void checkRowPlaces(size_t n);
    int nRows() const { return (p_.dim == Dimension::two) ? 2 : 3; }

    //- One sub-step of at most hMax, shortened at an impact; returns h taken
    double substep(double hMax);
    //- The step's statistics zeroed (step, stepToImpact), the totals kept
    void beginStepStatistics();

    void indexSegments();
    void computeAccelerations();
    //- The broad phase's candidate pairs within maxGap: found again only
    //  when the segments or walls have moved too far since the last search
    //  (a Verlet list: the search takes the whole margin of the grid; the
    //  segment centres of the search are kept and compared)
    void findCandidates(double maxGap, double d2 = -1);
    //- Largest squared displacement of a segment centre since the search:
    //  of one chain (k: its first segment's index, advanced past it) and
    //  of all
    double displacement2(const Chain& ch, size_t& k) const;
    double centreDisplacement2() const;
    //- Chain k's fastest point speed and squared centre displacement into
    //  chainSpeed_ and chainD2_
    void scanChain(size_t k);
    //- The fastest finite chain's speed and (candidates valid) the largest
    //  squared centre displacement, from chainSpeed_ and chainD2_
    double scannedMax(double& d2) const;
    void searchCandidates(double maxGap);
    //- The contacts within maxGap, or (grow given) of each pair within the
    //  sum of its segments' grow (global segment index) and of a segment
    //  and a wall within its grow plus wallHalf
    void narrowPhase
    (
        double maxGap, std::vector<Contact>& out,
        const double* grow = nullptr, double wallHalf = 0
    ) const;
    void narrowPhaseUnsorted
    (
        double maxGap, std::vector<Contact>& out,
        const double* grow = nullptr, double wallHalf = 0
    ) const;
    //- A contact of the narrow phase: segments a and b (global; b: the
    //  wall's index for a wall), at pA on a and pB on b
    struct PointContact
    {
        uint32_t a = 0, b = 0;
        bool wall = false;
        int feature = 0;
        uint64_t key = 0;
        Vec3 n, pA, pB;
        double gap = 0, weight = 1;
    };
    //- visit(const PointContact&) for each contact within maxGap of the
    //  candidates, pairs then walls, in the candidates' order
    //  (endsTaken: segEnds_ holds every segment's ends)
    template<class Visit>
    void forEachContact
    (
        double maxGap, Visit&& visit, bool endsTaken = false,
        const double* grow = nullptr, double wallHalf = 0
    ) const;
    struct SegmentEnds { Vec3 a, b; double r; };
    //- A segment's centre, centre velocity, angular velocity and mass (its
    //  radius is in SegmentEnds)
    struct SegmentMotion { Vec3 c, v, w; double m; };
    //- A soft contact's segments (contactCounts)
    struct SoftContact { uint32_t a, b; bool wall; };
    //- The contacts' rows, and their normal relative speeds into vn0
    void buildRows(std::vector<Contact>& cs);
    //- A contact's normal relative speed from the chains' speeds
    //  (negative approaching)
    double normalVelocity(const Contact& c) const;
    void applyImpulse(const Contact& c, const Vec3& dLambda);
    //- The contacts' impulses by projected Gauss-Seidel; warmed: the
    //  impulses warmStart took from the memory are applied first
    //  rowsMode: build the rows, islands and order; build and keep them
    //  for a solve of the same contacts at the same configuration (keep);
    //  take the kept ones (kept: sameAsKept(cs) must hold)
    enum class Rows { build, keep, kept };
    int solve(std::vector<Contact>& cs, bool friction, bool warmed = false, Rows rowsMode = Rows::build);
    //- cs are the contacts whose rows the last solve kept, in its order
    //  (and the arena is theirs still: buildRows drops the kept rows)
    bool sameAsKept(const std::vector<Contact>& cs) const;
    //- A contact's hot data in the impulse solver (NR rows: 2 in 2D, 3 in 3D)
    //  (64 bytes in 2D, a cache line; 96 in 3D: the sweeps stream a row
    //  and its contact's rows in the arena, nothing else)
    template<int NR>
    struct SolverRow
    {
        // the contact's rows in the arena from off on: J_A (NR x nA), K_A
        // (nA x NR), J_B, K_B (nB) and W (NR x NR), column major, then the
        // wall's velocity (NR; with an exchange, a copy after the built
        // rows with the split K and W)
        uint32_t off;
        uint32_t uA, uB;        // the chains' speeds in the gathered array
        int16_t nA, nB;
        double lambda[NR];
        double lo, target;
        // 1/W_nn, and the inverse of the tangential block (2D: 1/W_tt)
        double invWn, iT[NR == 2 ? 1 : 4];
        //- Where each part starts from off on
        int kA() const { return rowsKA(NR, nA); }
        int jB() const { return rowsJB(NR, nA); }
        int kB() const { return rowsKB(NR, nA, nB); }
        int w() const { return rowsW(NR, nA, nB); }
        //- The rows' length from off on, the wall's velocity included
        int size() const { return rowsLength(NR, nA, nB); }
    };
    //- nncg: each row's change in the last sweep and its search direction
    //  (NR each, by row)
    std::vector<double> cgStep_, cgDir_;
    std::vector<SolverRow<2>> rows2_;
    std::vector<SolverRow<3>> rows3_;
    template<int NR> std::vector<SolverRow<NR>>& solverRows();
    template<int NR> int solveT(std::vector<Contact>& cs, bool friction, bool warmed, Rows rowsMode);
    //- The rows the last solve kept (solve's Rows::keep): their contacts'
    //  keys in order and the chains' common speed length (-1: mixed)
    bool keptRows_ = false;
    std::vector<uint64_t> keptKeys_;
    int keptDofs_ = -1;
    //- The solver's chains, islands and order are those of the contacts
    //  keptKeys_ (their rows kept or not): a solve of the same contacts
    //  with rows built anew takes them again (solveT)
    bool keptStructure_ = false;
    //- The impulses of the contacts cs in the memory into their lambda
    //  (the normal one at least lo), which contacts in memoryFound_; the
    //  next solve(cs, friction, true) applies them
    void warmStart(std::vector<Contact>& cs, const KeyCache& cache);
    //- The contacts' impulses into the memory; ordered: keyOrder_ is
    //  still theirs (warmStart(cs) the last to order, cs unchanged since
    //  but for the impulses)
    void store(const std::vector<Contact>& cs, KeyCache& cache, bool ordered = false) const;
    //- The contacts cs in the order of their keys (the memory's), into
    //  keyOrder_ as (key, index in cs) pairs: by a
    //  counting sort on their first segment, then each segment's few by
    //  insertion; keys from strayKeys() up last, by key. O(n), against a
    //  bisection of the memory per contact (the contacts are ordered by
    //  height) and a sort of the memory per pass
    void keyOrder(const std::vector<Contact>& cs) const;
    //- The soft contacts' forces and torques on every segment, into
    //  segForce_ and segTorque_. taken: the caller has taken every chain's
    //  segments (takeSegments), d2 their largest squared displacement
    void softContactForces(bool taken = false, double d2 = -1);
    //- Chain k's segments' ends and motion into segEnds_ and segMotion_,
    //  d2 raised to their centres' squared displacements since the search
    void takeSegments(size_t k, double& d2);
    //- Chain k's contact forces and torques from segForce_, segTorque_
    void handContactForces(size_t k);
    //- The chains of the contacts cs, sorted, each once
    void chainsOf(const std::vector<Contact>& cs, std::vector<int>& out);
    //- The chains marked in chainMark_, in ascending order, into out
    void markedChains(std::vector<int>& out) const;
    //- The speeds and displacements scanned (chainSpeed_, chainD2_) are
    //  those of the chains as they are now
    bool scanCurrent() const { return scanValid_ && !dirty_ && !indexDirty_; }
    //- Chains ks changed (changeChains): their speeds and displacements
    //  scanned again
    void changed(const std::vector<int>& ks);
    double detectionGap(double h, double vMax) const;
    //- Half a pair's detection gap for a chain (or wall) whose fastest
    //  point moves at v, in a step h: factor v h + (g h^2 + d_min/10)/2
    double pairGrowth(double h, double factor, double v) const;
    //- segGrow_ from a chain's half gap for each of its segments
    void growSegments(const std::vector<double>& perChain);
    //- Whether wall contact c of a search within a larger gap stays in a
    //  list for a search within maxGap: all but those behind a face that
    //  such a search would not find (Wall::foundWithin)
    bool wallKept(const Contact& c, double maxGap) const;
    //- Whether this processor resolves a contact of chains a and b (b < 0:
    //  a wall), with an exchange
    bool resolvesHere(int a, int b) const
    {
        if (b < 0 || a == b) return owned_[size_t(a)] != 0;
        // one of the two by a hash of their keys: the keys of neighbours
        // are often in the order of their places (chains filled in from
        // one side), and the smaller key alone would send every pair across
        // a boundary to the same side
        const uint64_t ka = uint64_t(chainKey_[size_t(a)]), kb = uint64_t(chainKey_[size_t(b)]);
        uint64_t h = (std::min(ka, kb) << 32) ^ std::max(ka, kb);
        h ^= h >> 33; h *= 0xff51afd7ed558ccdULL; h ^= h >> 33;
        h *= 0xc4ceb9fe1a85ec53ULL; h ^= h >> 33;
        const bool first = ((h & 1) == 0);
        return owned_[size_t((ka < kb) == first ? a : b)] != 0;
    }
    //- The shared chains' speeds as they are now on every processor
    //  (before this processor's impulses of a solver pass): the base of
    //  the changes the next solve exchanges
    void beginShared();
    //- A collective "any" (the logical or over processors) with an exchange
    bool anywhere(bool b) const { return exchange_ ? exchange_->maxOver(b ? 1.0 : 0.0) > 0 : b; }
    //- Sorted chains joined by the sorted more, each once
    void mergeInto(std::vector<int>& chains, const std::vector<int>& more);
    //- chains joined by the shared chains (ascending)
    void addShared(std::vector<int>& chains) { mergeInto(chains, sharedList_); }
    //- delta_ of the shared chains replaced by the other copies' sums
    void exchangeDeltas();
    //- The same in halves (Exchange::beginSum, endSum), x's largest
    void beginDeltas(double x);
    double endDeltas();
    //- delta_[offset of k] = how many other processors flag shared chain k
    void sumSharedFlags(const std::function<bool(int)>& flag);
    double maxWallSpeed() const;        // fastest point of a moving wall

    SystemParameters p_;
    std::unique_ptr<ContactModel> model_;
    std::vector<Chain> chains_;
    std::vector<Wall> walls_;
    std::vector<std::pair<int, int>> owner_;    // global segment -> (chain, seg)
    std::vector<double> segReach_;              // half length + radius
    std::vector<double> segRadius_;
    std::vector<uint32_t> segChain_;            // global segment -> chain
    std::vector<double> segWork_;               // solver work (contactWork)
    std::vector<double> itemReach_;             // segments', then images'
    std::vector<uint32_t> itemTag_;             // (periodic searches)
    std::vector<int> chainFirst_;

    double t_ = 0;
    bool dirty_ = true;
    bool indexDirty_ = true;
    double vMaxStep_ = 0;
    double vDetect_ = 0;
    bool facesDirty_ = true;
    bool candValid_ = false;        // candidates_ were found with gap candGap_
    double candGap_ = 0, wallMoved_ = 0;    // walls' travel since
    int cutsLeft_ = 0;
    // each chain's maxPointSpeed and squared centre displacement at the
    // end of the last sub-step (impulse model), for the next one's scan;
    // valid until the chains are touched from outside
    std::vector<double> chainSpeed_, chainD2_;
    bool scanValid_ = false;
    bool changedSinceScan_ = false;     // changed() since the scan

    BroadPhase grid_;
    double cellSize_ = 0;
    //- The detection gaps' bound (indexSegments), the search's margin in
    //  its units (findCandidates: at least 1) and the sub-step of the last
    //  search
    double baseMargin_ = 0, marginFactor_ = 1;
    long lastSearch_ = 0;
    //- The grid's cell: the largest segment extent and the search's margin
    double searchCell() const { return maxExtent_ + marginFactor_*baseMargin_; }
    double maxExtent_ = 0, minDiameter_ = 0, maxDiameter_ = 0, minMass_ = 0, minRadius_ = 0;
    std::vector<Vec3> centres_;
    //- Each segment's ends at the search (the candidates' displacements
    //  are their ends': the search's box test holds for rotations too)
    std::vector<Vec3> refStart_, refEnd_;
    std::vector<Candidate> candidates_, candScratch_;
    std::vector<Periodic> periodic_;
    std::vector<Vec3> allCentres_;          // segments, then their images
    std::vector<std::pair<uint32_t, int>> images_;   // segment, shift code
    Vec3 shiftOf(int code) const
    {
        if (code == 0) return Vec3::Zero();
        const Vec3& s = periodic_[std::abs(code) - 1].shift;
        return code > 0 ? s : Vec3(-s);
    }
    std::vector<WallCandidate> wallCandidates_;
    std::vector<int> planes_;

    std::vector<Contact> contacts_;
    // Each pair's detection gap: half of it on each chain (chainGrow_, by
    // segment segGrow_); the halves the last sub-step's end found the
    // contacts in touchScratch_ within (and built their rows), for the
    // next sub-step to take if valid
    std::vector<double> chainGrow_, segGrow_, nextGrow_;
    double nextWallHalf_ = 0;
    bool reuseValid_ = false;
    int unused_ = 0;        // lists in a row the caller's changes made useless
    // the sub-step's contact lists, kept with their capacity
    std::vector<Contact> activeScratch_, penScratch_, touchScratch_;
    bool allTouch_ = false;     // every contact found touched: contacts_ is the list
    //- The last buildRows met a wall contact behind its face (a gap below
    //  minus the segment's radius: one wallKept may drop)
    bool wallBehindFace_ = true;
    std::vector<double> approachScratch_;
    mutable std::vector<Contact> sortScratch_;
    std::vector<char> chainMark_;                // chainsOf's marks
    std::vector<char> kicked_;                   // substep: the chains kicked
    mutable std::vector<std::pair<uint64_t, uint32_t>> heightScratch_, heightScratch2_;
    //- out in the order of order's second members (narrowPhase)
    void gatherSorted
    (
        std::vector<Contact>& out, const std::vector<std::pair<uint64_t, uint32_t>>& order
    ) const;
    mutable std::vector<uint64_t> alongScratch_, bandScratch_, keyOfScratch_;
    mutable std::vector<size_t> radixCount_;
    //- keyOrder's result: (key, contact) by key, and its scratch
    mutable std::vector<std::pair<uint64_t, uint32_t>> keyOrder_, keyScratch_;
    //- The segment count keyOrder_ was found for (keyScratch_ holds its
    //  contacts' keys in their order)
    mutable size_t keyOrderSegments_ = size_t(-1);
    std::vector<const Vec3*> memoryFound_;
    mutable std::vector<Vec3> boxLo_, boxHi_;       // capsule boxes (narrow phase)
    mutable std::vector<SegmentEnds> segEnds_;      // (narrow phase)
    std::vector<SegmentMotion> segMotion_;          // (soft contacts)
    std::vector<Vec3> segForce_, segTorque_, vScratch_, wScratch_;
    std::vector<SoftContact> softContacts_;
    mutable std::vector<Vec3> faceLo_, faceHi_;     // face walls' boxes, by wall
    VecX uHalf_;                    // scratch of the kick
    std::vector<VecX> uSave_;
    std::vector<size_t> speedOffset_;
    std::vector<int> touched_, pseudoChains_;
    std::vector<int> islandOf_, touchedIndex_, islandKey_;
    std::vector<size_t> order_;
    std::vector<size_t> partScratch_;      // (solveT: a shared island's inner contacts)
    std::vector<double> flat_;
    size_t dofsTotal_ = 0;      // the chains' speed lengths summed (indexSegments)
    //- A contact's chains (their places in touched_; lb -1: none) and
    //  segments (global; segB -1: a wall) in solveT
    struct SolvePair { int la, lb, segA, segB; };
    std::vector<SolvePair> solvePairs_;
    std::vector<double> arena_;
    size_t arenaUsed_ = 0;      // its length the last buildRows used
    KeyCache specCache_, impactCache_, history_, historyNew_;
    //- Impacts caught by speculative contacts in this sub-step: their
    //  approach speed -v_n before the speculative pass stopped them
    std::unordered_map<uint64_t, double> specApproach_;

    StepStatistics stats_;

    // parallel runs (setExchange)
    Exchange* exchange_ = nullptr;
    std::vector<long> chainKey_;
    std::vector<char> owned_, shared_;
    std::vector<int> sharedList_;           // the shared chains, ascending
    std::vector<size_t> deltaOffset_;       // chain -> its place in delta_
    std::vector<double> delta_, sharedBase_;
    bool baseTaken_ = false;
    std::vector<char> islandShared_;
    std::vector<std::pair<size_t, size_t>> localIslands_;   // (solveT)
    std::vector<int> pendingOf_, roots_, splitN_, mergeScratch_;
    std::vector<char> handedOver_;
};

template<>
inline std::vector<ChainSystem::SolverRow<2>>& ChainSystem::solverRows<2>()
{
    return rows2_;
}

template<>
inline std::vector<ChainSystem::SolverRow<3>>& ChainSystem::solverRows<3>()
{
    return rows3_;
}

} // namespace chainCore

#endif
