// Contacts resolved once across processors (ChainSystem::setExchange, the
// cloud's parallelContacts once): a settled dense bed is cut in two at
// x = 0, each half owned by one "processor" (a thread) that holds the
// other's chains as ghosts; each contact is resolved by one side and the
// shared chains' speeds are exchanged after every sweep, with the mass of
// a chain in contact on both sides split between them (Tonge et al. 2012).
// The split bed must rest as the whole bed does in one system: no sinking,
// no jitter, overlaps a small fraction of a diameter, the same heights as
// the serial bed. (Summing both sides' corrections at full mass instead, a
// Jacobi iteration between the sides, blew a drum bed up.)

#include "TestHelpers.H"
#include <condition_variable>
#include <mutex>
#include <random>
#include <thread>

using namespace testing_chain;

namespace
{

class Barrier
{
    std::mutex m_;
    std::condition_variable cv_;
    int n_, count_ = 0;
    long generation_ = 0;
public:
    explicit Barrier(int n) : n_(n) {}
    void wait()
    {
        std::unique_lock<std::mutex> lock(m_);
        const long g = generation_;
        if (++count_ == n_)
        {
            count_ = 0;
            ++generation_;
            cv_.notify_all();
        }
        else
        {
            cv_.wait(lock, [&] { return g != generation_; });
        }
    }
};

// Two sides that both hold every chain (an owned chain is the other's
// ghost): a change is summed with the other side's change of the chain
struct TwoSides
{
    Barrier barrier{2};
    std::vector<double> slot[2];
    double x[2] = {0, 0};
};

class ThreadExchange : public ChainSystem::Exchange
{
protected:
    TwoSides& t_;
    const int me_;
    const std::vector<long>& key_;
    const int nDofs_;
private:
    long calls_ = 0;
public:
    ThreadExchange(TwoSides& t, int me, const std::vector<long>& key, int nDofs)
    : t_(t), me_(me), key_(key), nDofs_(nDofs) {}
    long calls() const { return calls_; }

    void sumChanges
    (
        const std::vector<Chain>& chains,
        const std::function<double*(int)>& delta
    ) override
    {
        ++calls_;
        std::vector<double>& mine = t_.slot[me_];
        mine.assign(chains.size()*size_t(nDofs_), 0.0);
        for (size_t k = 0; k < chains.size(); ++k)
        {
            const double* d = delta(int(k));
            std::copy(d, d + nDofs_, mine.data() + size_t(key_[k])*nDofs_);
        }
        t_.barrier.wait();
        const std::vector<double>& theirs = t_.slot[1 - me_];
        for (size_t k = 0; k < chains.size(); ++k)
        {
            double* d = delta(int(k));
            std::copy
            (
                theirs.data() + size_t(key_[k])*nDofs_,
                theirs.data() + size_t(key_[k] + 1)*nDofs_, d
            );
        }
        t_.barrier.wait();
    }

    double maxOver(double x) override
    {
        t_.x[me_] = x;
        t_.barrier.wait();
        const double m = std::max(t_.x[0], t_.x[1]);
        t_.barrier.wait();
        return m;
    }
};

SystemParameters pileParameters()
{
    SystemParameters p = params2D();
    p.contact.restitution = 0.4;
    p.contact.friction = 0.5;
    p.maxStep = 1e-4;
    p.maxIterations = 30;
    p.exactImpactTiming = false;    // as in the cloud: every side takes the same sub-steps
    return p;
}

void addWalls(ChainSystem& sys, double W)
{
    sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    sys.addWall(Wall::plane(Vec3(-W/2, 0, 0), Vec3::UnitX()));
    sys.addWall(Wall::plane(Vec3(W/2, 0, 0), -Vec3::UnitX()));
}

// A bed of 4 chains a row, settled for t in one system: its chains and
// contact memory
std::vector<Chain> settledBed
(
    const SystemParameters& p, double W, const SegmentProperties& s,
    int rows, unsigned seed, double t, ChainSystem::ContactMemory& memory
)
{
    ChainSystem settle(p);
    addWalls(settle, W);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int row = 0; row < rows; ++row)
    {
        for (int col = 0; col < 4; ++col)
        {
            Chain c = Chain::uniform(Dimension::two, 3, s);
            const Vec3 start(-W/2 + 0.002 + col*0.0145, 0.003 + row*0.004, 0);
            c.setAxes(start, {Vec3(1, 0.1*U(rng), 0), Vec3(1, 0.1*U(rng), 0), Vec3(1, 0.1*U(rng), 0)});
            c.setAllJoints({1e-6, 1e-9});
            settle.addChain(c);
        }
    }
    settle.advance(t);
    memory = settle.contactMemory();
    return settle.chains();
}

// A system holding the bed, its walls and contact memory (the whole bed,
// or one side of the split one)
std::unique_ptr<ChainSystem> bedSystem
(
    const SystemParameters& p, double W, const std::vector<Chain>& bed,
    const ChainSystem::ContactMemory& memory
)
{
    std::unique_ptr<ChainSystem> sys(new ChainSystem(p));
    addWalls(*sys, W);
    for (const Chain& c : bed) sys->addChain(c);
    sys->setContactMemory(memory);
    return sys;
}

// The bed cut at x = 0: each chain's key and which side owns it
void cutAtZero
(
    const std::vector<Chain>& bed, std::vector<long>& key, std::vector<char> owned[2]
)
{
    key.resize(bed.size());
    for (int q = 0; q < 2; ++q) owned[q].clear();
    for (size_t k = 0; k < bed.size(); ++k)
    {
        key[k] = long(k);
        const int side = bed[k].massCentre().x() < 0 ? 0 : 1;
        for (int q = 0; q < 2; ++q) owned[q].push_back(q == side);
    }
}

// Each ghost of me as its owner left it (the halo's refresh), both sides
// having finished the last step
void refreshGhosts
(
    ChainSystem& me, const ChainSystem& other, const std::vector<char>& owned,
    Barrier& barrier
)
{
    std::vector<Chain> ghosts;
    for (size_t c = 0; c < owned.size(); ++c)
    {
        if (!owned[c]) ghosts.push_back(other.chains()[c]);
    }
    barrier.wait();
    size_t g = 0;
    for (size_t c = 0; c < owned.size(); ++c)
    {
        if (!owned[c]) me.setChain(int(c), ghosts[g++]);
    }
}

} // End namespace


TEST(SplitPile, RestsAsTheWholeBedWithContactsResolvedOnce)
{
    const SystemParameters p = pileParameters();
    const double W = 0.06;
    const SegmentProperties s = rod(0.004, 8e-4);

    // a bed of 48 chains, settled in one system
    ChainSystem::ContactMemory memory;
    const std::vector<Chain> bed = settledBed(p, W, s, 12, 2, 0.3, memory);
    const size_t n = bed.size();
    const int nDofs = bed[0].nDofs();

    // the reference: the same bed in one system, with the settled bed's
    // contact memory (warm starts), as each side below
    std::unique_ptr<ChainSystem> wholeBed = bedSystem(p, W, bed, memory);
    ChainSystem& whole = *wholeBed;

    // the two sides: side 0 owns the chains whose mass centre has x < 0
    TwoSides t;
    std::vector<long> key;
    std::vector<char> owned[2], shared(n, 1);
    cutAtZero(bed, key, owned);
    ASSERT_GT(std::count(owned[0].begin(), owned[0].end(), 1), 10);
    ASSERT_GT(std::count(owned[1].begin(), owned[1].end(), 1), 10);
    std::unique_ptr<ChainSystem> side[2];
    std::unique_ptr<ThreadExchange> ex[2];
    for (int q = 0; q < 2; ++q)
    {
        side[q] = bedSystem(p, W, bed, memory);
        ex[q].reset(new ThreadExchange(t, q, key, nDofs));
        side[q]->setExchange(ex[q].get(), key, owned[q], shared);
        EXPECT_TRUE(side[q]->exchanging());
    }

    const double h = 1e-4;
    const int steps = 500;
    double wholeKE = 0;
    for (int k = 0; k < steps; ++k)
    {
        whole.step(h);
        wholeKE = std::max(wholeKE, whole.kineticEnergy());
    }

    double worstKE[2] = {0, 0}, worstOverlap[2] = {0, 0};
    int contacts[2] = {0, 0};
    auto run = [&](int q)
    {
        ChainSystem& me = *side[q];
        const ChainSystem& other = *side[1 - q];
        for (int k = 0; k < steps; ++k)
        {
            t.barrier.wait();
            refreshGhosts(me, other, owned[q], t.barrier);
            me.step(h);
            double ke = 0;
            for (size_t c = 0; c < n; ++c)
            {
                if (owned[q][c]) ke += me.chains()[c].kineticEnergy();
            }
            worstKE[q] = std::max(worstKE[q], ke);
            worstOverlap[q] = std::max(worstOverlap[q], me.statistics().maxOverlap);
            contacts[q] = me.statistics().nContacts;
        }
    };
    std::thread a(run, 0), b(run, 1);
    a.join();
    b.join();

    // each contact once: the two sides' contacts are the whole bed's
    EXPECT_GT(contacts[0], 0);
    EXPECT_GT(contacts[1], 0);
    EXPECT_NEAR(double(contacts[0] + contacts[1]), double(whole.statistics().nContacts),
        0.05*whole.statistics().nContacts);
    EXPECT_GT(ex[0]->calls(), steps) << "the speeds are exchanged within the solves";

    double mass = 0;
    for (const Chain& c : bed) mass += c.mass();
    const double restKE = 1e-6*mass*9.81*s.diameter;   // as DenseBedRests
    double worstDy = 0, sinking = 0;
    for (size_t c = 0; c < n; ++c)
    {
        const int q = owned[0][c] ? 0 : 1;
        const Chain& mine = side[q]->chains()[c];
        ASSERT_TRUE(mine.speeds().allFinite());
        for (int i = 0; i < mine.nSegments(); ++i)
        {
            worstDy = std::max(worstDy, std::abs(mine.centre(i).y() - whole.chains()[c].centre(i).y()));
            sinking = std::max(sinking, std::abs(mine.centre(i).y() - bed[c].centre(i).y()));
        }
    }
    for (int q = 0; q < 2; ++q)
    {
        EXPECT_LT(worstKE[q], restKE) << "side " << q << " jitters (the whole bed: " << wholeKE << ")";
        EXPECT_LT(worstOverlap[q], 0.05*s.diameter) << "side " << q;
    }
    EXPECT_LT(sinking, 0.01*s.diameter) << "the split bed sinks or rises";
    EXPECT_LT(worstDy, 0.01*s.diameter) << "the split bed differs from the whole";
}


namespace
{

// The exchange in halves (Exchange::beginSum, ready, endSum), as the
// cloud's halo does it on two processors: x travels with the changes, and
// ready() says "not yet" twice per exchange, so the solver sweeps its
// islands of unshared chains in between
class HalvesExchange : public ThreadExchange
{
    int notYet_ = 0;
public:
    long polls = 0, begun = 0;
    using ThreadExchange::ThreadExchange;

    void beginSum
    (
        const std::vector<Chain>& chains,
        const std::function<double*(int)>& delta,
        double x
    ) override
    {
        ++begun;
        std::vector<double>& mine = t_.slot[me_];
        mine.assign(chains.size()*size_t(nDofs_) + 1, 0.0);
        for (size_t k = 0; k < chains.size(); ++k)
        {
            const double* d = delta(int(k));
            std::copy(d, d + nDofs_, mine.data() + size_t(key_[k])*nDofs_);
        }
        mine.back() = x;
        notYet_ = 2;
    }
    bool ready() override { ++polls; return notYet_-- <= 0; }
    double endSum
    (
        const std::vector<Chain>& chains,
        const std::function<double*(int)>& delta
    ) override
    {
        t_.barrier.wait();
        const std::vector<double>& theirs = t_.slot[1 - me_];
        for (size_t k = 0; k < chains.size(); ++k)
        {
            double* d = delta(int(k));
            std::copy
            (
                theirs.data() + size_t(key_[k])*nDofs_,
                theirs.data() + size_t(key_[k] + 1)*nDofs_, d
            );
        }
        const double m = std::max(t_.slot[0].back(), t_.slot[1].back());
        t_.barrier.wait();
        return m;
    }
};

} // End namespace


TEST(SplitPile, ExchangeInHalvesGivesTheSameBedToTheBit)
{
    // the bed of RestsAsTheWholeBed..., smaller, cut at x = 0; only the
    // chains near the cut are shared, so each side has islands of its own
    // chains alone, swept while the messages travel. The two kinds of
    // exchange must give the same states to the bit (the same sweeps)
    const SystemParameters p = pileParameters();
    const double W = 0.06;
    const SegmentProperties s = rod(0.004, 8e-4);
    ChainSystem::ContactMemory memory;
    const std::vector<Chain> bed = settledBed(p, W, s, 6, 5, 0.1, memory);
    const size_t n = bed.size();
    const int nDofs = bed[0].nDofs();
    std::vector<long> key;
    std::vector<char> owned[2], shared(n, 0);
    cutAtZero(bed, key, owned);
    for (size_t k = 0; k < n; ++k)
    {
        shared[k] = std::abs(bed[k].massCentre().x()) < 0.012;    // a chain's length of the cut
    }

    auto split = [&](bool halves, long& polls, long& begun)
    {
        TwoSides t;
        std::unique_ptr<ChainSystem> side[2];
        std::unique_ptr<ThreadExchange> ex[2];
        for (int q = 0; q < 2; ++q)
        {
            side[q] = bedSystem(p, W, bed, memory);
            if (halves) ex[q].reset(new HalvesExchange(t, q, key, nDofs));
            else ex[q].reset(new ThreadExchange(t, q, key, nDofs));
            side[q]->setExchange(ex[q].get(), key, owned[q], shared);
        }
        auto run = [&](int q)
        {
            ChainSystem& me = *side[q];
            const ChainSystem& other = *side[1 - q];
            for (int k = 0; k < 100; ++k)
            {
                t.barrier.wait();
                refreshGhosts(me, other, owned[q], t.barrier);
                me.step(1e-4);
            }
        };
        std::thread a(run, 0), b(run, 1);
        a.join();
        b.join();
        polls = begun = 0;
        if (halves)
        {
            for (int q = 0; q < 2; ++q)
            {
                polls += static_cast<HalvesExchange&>(*ex[q]).polls;
                begun += static_cast<HalvesExchange&>(*ex[q]).begun;
            }
        }
        std::vector<Chain> out;
        for (size_t c = 0; c < n; ++c) out.push_back(side[owned[0][c] ? 0 : 1]->chains()[c]);
        return out;
    };
    long polls, begun;
    const std::vector<Chain> blocking = split(false, polls, begun);
    const std::vector<Chain> inHalves = split(true, polls, begun);
    EXPECT_GT(begun, 100) << "the speeds are exchanged within the solves";
    // each exchange polls once, and three times when islands of its own
    // were left to sweep while "not yet"
    EXPECT_GT(polls, begun) << "no island was swept while the messages travelled";
    for (size_t c = 0; c < n; ++c)
    {
        ASSERT_TRUE(blocking[c].speeds().allFinite());
        for (int j = 0; j < nDofs; ++j)
        {
            EXPECT_EQ(blocking[c].speeds()[j], inHalves[c].speeds()[j]) << "chain " << c;
        }
        for (int i = 0; i < blocking[c].nSegments(); ++i)
        {
            EXPECT_EQ((blocking[c].centre(i) - inHalves[c].centre(i)).norm(), 0.0) << "chain " << c;
        }
    }
}


namespace
{

// The split bed of RestsAsTheWholeBed..., with the chains near the cut
// handed to the other side every 40 steps (the cloud's lending: the
// processor that advances a chain resolves its contacts); each side takes
// the other's contact memory for the contacts it resolves from then on
// (mergeContactMemory, as the cloud's sharedMemory hands it over).
// Returns the largest height difference from the whole bed and the largest
// kinetic energy of a side, and the whole bed's and the sides' solver
// sweeps
struct HandOver { double dy = 0, ke = 0, wholeKE = 0; long wholeSweeps = 0, sideSweeps = 0; int handed = 0; };

HandOver handOver()
{
    const SystemParameters p = pileParameters();
    const double W = 0.06;
    const SegmentProperties s = rod(0.004, 8e-4);
    ChainSystem::ContactMemory memory;
    const std::vector<Chain> bed = settledBed(p, W, s, 12, 2, 0.3, memory);
    const size_t n = bed.size();
    const int nDofs = bed[0].nDofs();

    std::unique_ptr<ChainSystem> wholeBed = bedSystem(p, W, bed, memory);
    ChainSystem& whole = *wholeBed;

    TwoSides t;
    std::vector<long> key;
    std::vector<char> owned[2], shared(n, 1);
    cutAtZero(bed, key, owned);
    std::unique_ptr<ChainSystem> side[2];
    std::unique_ptr<ThreadExchange> ex[2];
    for (int q = 0; q < 2; ++q)
    {
        side[q] = bedSystem(p, W, bed, memory);
        ex[q].reset(new ThreadExchange(t, q, key, nDofs));
        side[q]->setExchange(ex[q].get(), key, owned[q], shared);
    }

    HandOver r;
    const double h = 1e-4;
    const int steps = 400;
    for (int k = 0; k < steps; ++k)
    {
        whole.step(h);
        r.wholeKE = std::max(r.wholeKE, whole.kineticEnergy());
        r.wholeSweeps += whole.statistics().iterations;
    }
    double ke[2] = {0, 0};
    long sweeps[2] = {0, 0};
    int handed = 0;
    auto run = [&](int q)
    {
        ChainSystem& me = *side[q];
        const ChainSystem& other = *side[1 - q];
        for (int k = 0; k < steps; ++k)
        {
            t.barrier.wait();
            if (k > 0 && k % 40 == 0)
            {
                // the chains within 10 mm of the cut change side
                std::vector<char> mine(n);
                int m = 0;
                for (size_t c = 0; c < n; ++c)
                {
                    const int owner = owned[0][c] ? 0 : 1;
                    const Chain& a = (owner == q ? me : other).chains()[c];
                    const bool flip = std::abs(a.massCentre().x()) < 0.01;
                    mine[c] = flip ? !owned[q][c] : owned[q][c];
                    m += flip;
                }
                const ChainSystem::ContactMemory theirs = other.contactMemory();
                t.barrier.wait();
                owned[q] = mine;
                if (q == 0) handed += m;
                me.setExchange(ex[q].get(), key, owned[q], shared);
                me.mergeContactMemory(theirs);
            }
            refreshGhosts(me, other, owned[q], t.barrier);
            me.step(h);
            sweeps[q] += me.statistics().iterations;
            double e = 0;
            for (size_t c = 0; c < n; ++c)
            {
                if (owned[q][c]) e += me.chains()[c].kineticEnergy();
            }
            ke[q] = std::max(ke[q], e);
        }
    };
    std::thread a(run, 0), b(run, 1);
    a.join();
    b.join();
    r.handed = handed;
    r.ke = std::max(ke[0], ke[1]);
    r.sideSweeps = std::max(sweeps[0], sweeps[1]);
    for (size_t c = 0; c < n; ++c)
    {
        const int q = owned[0][c] ? 0 : 1;
        const Chain& mine = side[q]->chains()[c];
        for (int i = 0; i < mine.nSegments(); ++i)
        {
            r.dy = std::max(r.dy, std::abs(mine.centre(i).y() - whole.chains()[c].centre(i).y()));
        }
    }
    return r;
}

} // End namespace


TEST(SplitPile, HandedOverContactsKeepTheirMemory)
{
    // 216 chains handed over in 9 rounds. With the memory handed over the
    // split bed moves as the whole one, to round-off, and its solver needs
    // the whole bed's sweeps (its warm starts are whole); measured without
    // it (the mergeContactMemory call left out): heights 2.0e-6 m from the
    // whole bed's, kinetic energy 2.3e-11 against 8.4e-20 J, 18 times the
    // sweeps
    const HandOver r = handOver();
    EXPECT_GT(r.handed, 100);
    EXPECT_LT(r.dy, 1e-9) << "the split bed parts from the whole";
    EXPECT_LT(r.ke, 100*r.wholeKE + 1e-18) << "the split bed stirs";
    EXPECT_LE(double(r.sideSweeps), 1.1*double(r.wholeSweeps))
        << "the handed-over contacts lost their warm starts";
}
