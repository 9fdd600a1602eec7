// chainCore benchmark: segment-steps per second on one core for
//   dilute  a cloud of chains in flight (volume fraction ~1 %), no gravity
//   dense   a bed settled under gravity: brick layers of straight chains
//           (2D: periodic along the bed, on a floor; 3D: in a box) left to
//           come to rest under the solver being timed
// at several sizes. Prints one JSON object per case on stdout.
//
//   chainCoreBenchmark <dilute|dense> <nChains> <steps> [2d|3d] [warmup] [model] [repeats] [bed]
// model: impulse (default, h = 1e-4 s) or a soft model (hertzMindlin,
// linearSpringDashpot: E = 5e6 Pa as the LIGGGHTS and Yade inputs of
// tests/benchmarks/others, h = the documented stable step); repeats: the
// timed steps run this many times in a row (default 3), the fastest counts.
//
// The dense bed has the same depth at every size: 1,000 chains (16 across,
// 63 layers in 2D), and a larger bed (a multiple of 1,000 chains, 2D) is that
// many copies of the settled 1,000-chain bed side by side, periodic along
// the bed, so every size starts from the same settled state and the cost
// per segment-step compares like with like. (A brick stack 100 times wider
// than deep, or 632 layers deep, would take far longer to come to rest than
// a benchmark runs.) warmup: the most steps the 1,000-chain bed may take to
// settle (it stops earlier once the chains' rms speed is below 1 % of
// sqrt(g d), checked every 50 steps; a soft model's bed has its speeds
// damped as well, over all but the last 5,000 of those steps, and is
// checked only after that); bed: a file that keeps the settled
// 1,000-chain bed for the next run of the same model (read when present).
// The copies move exactly as the bed they copy, so runs of one model at
// every size that time the same number of steps time the same motion.

#include "chainCore.H"
#include <algorithm>
#include <chrono>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

using namespace chainCore;

// peak resident memory of this process [kB] (VmHWM), -1 if unknown
static long peakMemoryKB()
{
    std::ifstream f("/proc/self/status");
    std::string key;
    while (f >> key)
    {
        if (key == "VmHWM:") { long v; f >> v; return v; }
        std::getline(f, key);
    }
    return -1;
}

// chain c moved by d, its shape and speeds kept
static void translate(Chain& c, const Vec3& d)
{
    std::vector<Quat> q;
    for (int i = 0; i < c.nSegments(); ++i) q.push_back(c.orientation(i));
    const VecX u = c.speeds();
    c.setConfiguration(c.start() + d, q);
    c.setSpeeds(u);
}

static std::string finiteOrNull(double x)
{
    if (!std::isfinite(x)) return "null";
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", x);
    return b;
}

// flatness: the bed and its tilings timed in turn (see main)
template<class Tiled, class Wrap>
int timeSizesInTurn
(
    ChainSystem& base, Tiled&& tiled, const double W, const long nBase,
    const long nLargest, const double h, const std::string& model, const int dim,
    const long rounds, const long perStretch, const bool fromFile, Wrap&& wrapIn
)
{
    std::vector<ChainSystem*> systems{&base};
    std::vector<long> copies{1};
    for (long c = 10; c*nBase <= nLargest; c *= 10)
    {
        systems.push_back(tiled(c));
        copies.push_back(c);
    }
    const size_t n = systems.size();
    // first contacts and warm-start caches of each
    for (size_t i = 0; i < n; ++i)
    {
        for (int k = 0; k < 20; ++k)
        {
            systems[i]->step(h);
            wrapIn(*systems[i], copies[i]*W);
        }
    }
    std::vector<std::vector<double>> ns(n);
    std::vector<long> steps(n);
    std::vector<double> sweeps(n, 0);
    for (size_t i = 0; i < n; ++i)
    {
        steps[i] = std::max(1L, perStretch/long(systems[i]->nSegments()));
    }
    for (long r = 0; r < rounds; ++r)
    {
        for (size_t i = 0; i < n; ++i)
        {
            ChainSystem& S = *systems[i];
            const auto t0 = std::chrono::steady_clock::now();
            for (long k = 0; k < steps[i]; ++k)
            {
                S.step(h);
                wrapIn(S, copies[i]*W);
                sweeps[i] += S.statistics().iterations;
            }
            const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            ns[i].push_back(1e9*t/(double(S.nSegments())*steps[i]));
        }
    }
    auto median = [](std::vector<double> v)
    {
        std::sort(v.begin(), v.end());
        const size_t m = v.size()/2;
        return (v.size() % 2) ? v[m] : 0.5*(v[m - 1] + v[m]);
    };
    for (size_t i = 0; i < n; ++i)
    {
        std::string list;
        for (const double x : ns[i])
        {
            char b[32];
            std::snprintf(b, sizeof b, "%s%.1f", list.empty() ? "" : ", ", x);
            list += b;
        }
        std::printf
        (
            "{\"case\": \"flatness\", \"model\": \"%s\", \"h\": %.3e, \"dim\": %d, \"chains\": %ld, "
            "\"segments\": %d, \"stepsPerStretch\": %ld, \"rounds\": %ld, \"nsMedian\": %.2f, "
            "\"nsMin\": %.2f, \"nsPerRound\": [%s], \"meanIterations\": %.2f, \"kineticEnergy\": %.4e, "
            "\"bedFromFile\": %s, \"peakMemoryKB\": %ld}\n",
            model.c_str(), h, dim, long(systems[i]->chains().size()), systems[i]->nSegments(),
            steps[i], rounds, median(ns[i]), *std::min_element(ns[i].begin(), ns[i].end()), list.c_str(),
            sweeps[i]/double(steps[i]*rounds), systems[i]->kineticEnergy(), fromFile ? "true" : "false",
            peakMemoryKB()
        );
    }
    for (size_t i = 1; i < n; ++i) delete systems[i];
    return 0;
}


int main(int argc, char** argv)
{
    if (argc < 4)
    {
        std::fprintf(stderr, "usage: %s <dilute|dense> <nChains> <steps> [2d|3d] [warmup] [model] [repeats] [bed]\n"
                             "       %s flatness <largest nChains> <rounds> 2d <warmup> <model> <segment-steps per stretch> <bed>\n",
                     argv[0], argv[0]);
        return 2;
    }
    // flatness: the dense 2D bed of 1,000 chains and its tilings to 10,000,
    // 100,000 (up to nChains), all held at once and timed in turn, round
    // after round, each stretch about the same number of segment-steps:
    // the sizes see the same machine speed (which changes for minutes at a
    // time on this virtual machine) within seconds of each other
    const bool flatness = std::string(argv[1]) == "flatness";
    const std::string kind = flatness ? std::string("dense") : std::string(argv[1]);
    const long nChains = std::atol(argv[2]);
    const long nSteps = std::atol(argv[3]);
    const bool threeD = (argc > 4 && std::string(argv[4]) == "3d");
    const Dimension dim = threeD ? Dimension::three : Dimension::two;

    // cut tobacco-like fibre: 3 segments of 5 mm x 0.34 mm
    SegmentProperties s;
    s.length = 5e-3;
    s.diameter = 3.4e-4;
    s.density = 1000;
    const double L = 3*s.length;

    SystemParameters p;
    p.dim = dim;
    p.contact.restitution = 0.4;
    p.contact.friction = 0.5;
    p.maxStep = 1e-4;
    p.maxIterations = 20;
    p.tolerance = 1e-5;
    const std::string model = (argc > 6) ? argv[6] : "impulse";
    p.contactModel = model;
    p.contact.youngsModulus = 5e6;
    p.contact.stiffness = 50;

    std::mt19937 rng(42);
    std::uniform_real_distribution<double> U(-1, 1);

    ChainSystem* sys = nullptr;
    if (kind == "dilute")
    {
        p.gravity.setZero();
        sys = new ChainSystem(p);
        // lattice spacing for ~1 % area (2D) / volume (3D) fraction of segments
        const double spacing = threeD ? 2.2*L : 1.6*L;
        const long side = threeD ? long(std::ceil(std::cbrt(double(nChains))))
                                 : long(std::ceil(std::sqrt(double(nChains))));
        const double B = side*spacing;
        for (int k = 0; k < int(dim); ++k)
        {
            Vec3 n = Vec3::Zero();
            n(k) = 1;
            sys->addWall(Wall::plane(Vec3::Zero(), n));
            sys->addWall(Wall::plane(B*n, -n));
        }
        long n = 0;
        for (long i = 0; i < side && n < nChains; ++i)
        for (long j = 0; j < side && n < nChains; ++j)
        for (long k = 0; k < (threeD ? side : 1) && n < nChains; ++k, ++n)
        {
            Chain c = Chain::uniform(dim, 3, s);
            const Vec3 centre((i + 0.5)*spacing, (j + 0.5)*spacing, threeD ? (k + 0.5)*spacing : 0);
            Vec3 a(U(rng), U(rng), threeD ? U(rng) : 0);
            a.normalize();
            c.setStraight(centre - 0.5*L*a, a);
            c.setRigidVelocity(Vec3(U(rng), U(rng), threeD ? U(rng) : 0)*0.5, Vec3(0, 0, 50*U(rng)));
            c.setAllJoints({2e-6, 1e-9});
            sys->addChain(c);
        }
    }
    else if (kind == "dense")
    {
        sys = new ChainSystem(p);
    }
    else
    {
        std::fprintf(stderr, "unknown case %s (valid: dilute dense flatness)\n", kind.c_str());
        return 2;
    }
    if (flatness && threeD)
    {
        std::fprintf(stderr, "flatness: 2D beds only (tiled along their period)\n");
        return 2;
    }

    // (a soft model's stable step once the chains are in)
    double h = p.maxStep;
    if (model != "impulse" && !sys->chains().empty()) h = std::min(h, sys->stableTimeStep());
    const long warmup = (argc > 5) ? std::atol(argv[5]) : 20;
    const double g = 9.81;
    const double vScale = std::sqrt(g*s.diameter);
    auto rmsSpeed = [&](const ChainSystem& S)
    {
        double m = 0;
        for (const Chain& c : S.chains()) m += c.mass();
        return (m > 0) ? std::sqrt(2*S.kineticEnergy()/m) : 0.0;
    };
    // 2D dense: chains whose mass centre left the period are moved back by
    // it (the caller's part, as chainCloud does for cyclic patches)
    double period = 0;
    auto wrapIn = [&](ChainSystem& S, const double period)
    {
        if (period <= 0) return;
        const std::vector<Chain>& cs = static_cast<const ChainSystem&>(S).chains();
        for (size_t k = 0; k < cs.size(); ++k)
        {
            const double x = cs[k].massCentre()(0);
            if (x >= 0 && x < period) continue;
            translate(S.chains()[k], -std::floor(x/period)*period*Vec3::UnitX());
        }
    };
    auto advance = [&](ChainSystem& S)
    {
        S.step(h);
        wrapIn(S, period);
    };
    long settleSteps = 0, copies = 1;
    bool settled = false;           // at rest when the warm-up ended
    bool fromFile = false;
    if (kind == "dense")
    {
        const long nBase = (nChains > 1000) ? 1000 : nChains;
        copies = flatness ? 1 : nChains/nBase;
        if ((!flatness && copies*nBase != nChains) || (threeD && copies > 1))
        {
            std::fprintf(stderr, "dense: %ld chains: a larger bed is a whole number of 1,000-chain beds, in 2D only\n", nChains);
            return 2;
        }
        // the 1,000-chain bed: brick layers, each chain resting on two of
        // the layer below from the first step
        const long perLayer = threeD ? long(std::ceil(std::sqrt(nBase/10.0)))
                                     : long(std::ceil(std::sqrt(nBase/4.0)));
        // (the ends' caps half a diameter apart: chains of a layer do not
        // touch, so a periodic layer is not a ring pressed end to end)
        const double pitch = L + 1.5*s.diameter;
        const double W = threeD ? (perLayer + 0.5)*pitch : perLayer*pitch;
        const double depth = threeD ? perLayer*s.diameter : 0;
        auto walls = [&](ChainSystem& S, long n)
        {
            S.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
            if (threeD)
            {
                S.addWall(Wall::plane(Vec3(-0.01*L, 0, 0), Vec3::UnitX()));
                S.addWall(Wall::plane(Vec3(W + 0.01*L, 0, 0), -Vec3::UnitX()));
                S.addWall(Wall::plane(Vec3(0, 0, -0.5*s.diameter), Vec3::UnitZ()));
                S.addWall(Wall::plane(Vec3(0, 0, depth), -Vec3::UnitZ()));
            }
            else
            {
                S.addPeriodic(Vec3(n*W, 0, 0), Vec3::Zero());
            }
        };
        walls(*sys, 1);
        if (!threeD) period = W;
        // the bed file: the chains packed, then the contact memory
        const char* bed = (argc > 8) ? argv[8] : nullptr;
        std::vector<double> packed;
        ChainSystem::ContactMemory memory;
        auto lists = [](ChainSystem::ContactMemory& M)
        {
            return std::vector<std::vector<std::pair<uint64_t, Vec3>>*>{&M.speculative, &M.impact, &M.history};
        };
        if (bed)
        {
            std::ifstream f(bed, std::ios::binary);
            long nc = 0, n = 0;
            if
            (
                f.read(reinterpret_cast<char*>(&nc), sizeof nc)
             && f.read(reinterpret_cast<char*>(&n), sizeof n) && nc == nBase && n > 0
            )
            {
                packed.resize(size_t(n));
                fromFile = bool(f.read(reinterpret_cast<char*>(packed.data()), n*sizeof(double)));
                for (auto* l : lists(memory))
                {
                    long nl = 0;
                    fromFile = fromFile && f.read(reinterpret_cast<char*>(&nl), sizeof nl) && nl >= 0;
                    for (long k = 0; fromFile && k < nl; ++k)
                    {
                        uint64_t key;
                        double v[3];
                        fromFile = f.read(reinterpret_cast<char*>(&key), sizeof key)
                                && f.read(reinterpret_cast<char*>(v), sizeof v);
                        l->emplace_back(key, Vec3(v[0], v[1], v[2]));
                    }
                }
            }
        }
        auto stableStep = [&]()
        {
            if (model != "impulse") h = std::min(p.maxStep, sys->stableTimeStep());
        };
        if (fromFile)
        {
            const double* q = packed.data();
            for (long k = 0; k < nBase; ++k) sys->addChain(Chain::unpack(q));
            sys->setContactMemory(memory);
            stableStep();
        }
        else
        {
            const long rows = threeD ? perLayer : 1;
            long n = 0;
            for (long layer = 0; n < nBase; ++layer)
            {
                const double y = s.radius() + layer*s.diameter;
                const double shift = (layer % 2) ? 0.5*pitch : 0.0;
                for (long r = 0; r < rows && n < nBase; ++r)
                {
                    const double z = threeD ? r*s.diameter : 0;
                    for (long i = 0; i < perLayer && n < nBase; ++i, ++n)
                    {
                        Chain c = Chain::uniform(dim, 3, s);
                        // (2D: every mass centre inside the period)
                        const double x0 = shift + i*pitch + 0.01*L - (threeD ? 0.0 : 0.25*pitch);
                        c.setStraight(Vec3(x0, y, z), Vec3::UnitX());
                        c.setAllJoints({2e-6, 1e-9});
                        sys->addChain(c);
                    }
                }
            }
            stableStep();
            // settle with a converged solver (200 sweeps a pass: a stack
            // settled by fewer compresses while it does)
            sys->setSolver(200, p.tolerance);
            // a spring-dashpot bed rings on for long (its dashpots damp
            // the slow rocking of a layer on its springs little): the
            // chains' speeds are damped too, with a time of sqrt(d/g), for
            // all but the last 5,000 steps, and the bed is taken once it
            // is at rest without that damping (the pile found is a pile
            // of the model: at rest, the damping has no speed to act on)
            const bool soft = model != "impulse";
            const long damped = soft ? std::max(0L, warmup - 5000) : 0;
            const double damp = std::exp(-h/std::sqrt(s.diameter/g));
            // (at rest: below 0.01 sqrt(g d) at three checks in a row, 50
            // steps apart; one check caught the 3D box between two of its
            // shifts, which went on for hundreds of steps after it)
            int quiet = 0;
            while (settleSteps < warmup)
            {
                advance(*sys);
                ++settleSteps;
                if (settleSteps < damped)
                {
                    for (Chain& c : sys->chains()) c.setSpeeds(damp*c.speeds());
                    sys->markDirty();
                    continue;
                }
                if (settleSteps >= 100 && settleSteps % 50 == 0)
                {
                    quiet = (rmsSpeed(*sys) < 0.01*vScale) ? quiet + 1 : 0;
                    if (quiet == 3) { settled = true; break; }
                }
            }
            sys->setSolver(p.maxIterations, p.tolerance);
            if (bed)
            {
                for (const Chain& c : sys->chains()) c.pack(packed);
                std::ofstream f(bed, std::ios::binary);
                const long n = long(packed.size());
                f.write(reinterpret_cast<const char*>(&nBase), sizeof nBase);
                f.write(reinterpret_cast<const char*>(&n), sizeof n);
                f.write(reinterpret_cast<const char*>(packed.data()), n*sizeof(double));
                memory = sys->contactMemory();
                for (auto* l : lists(memory))
                {
                    const long nl = long(l->size());
                    f.write(reinterpret_cast<const char*>(&nl), sizeof nl);
                    for (const auto& e : *l)
                    {
                        const double v[3] = {e.second(0), e.second(1), e.second(2)};
                        f.write(reinterpret_cast<const char*>(&e.first), sizeof e.first);
                        f.write(reinterpret_cast<const char*>(v), sizeof v);
                    }
                }
            }
        }
        // copies of the bed side by side, the period their whole width
        auto tiled = [&](const long copies)
        {
            ChainSystem* big = new ChainSystem(p);
            walls(*big, copies);
            for (long k = 0; k < copies; ++k)
            {
                for (const Chain& c0 : sys->chains())
                {
                    Chain c = c0;
                    translate(c, Vec3(k*W, 0, 0));
                    big->addChain(c);
                }
            }
            // and each copy the bed's contact memory (warm-start impulses,
            // tangential springs): a pair across the bed's period joins two
            // neighbouring copies (across the wide period: the last and the
            // first)
            const uint64_t nB = uint64_t(sys->nSegments());
            const uint64_t nBig = uint64_t(big->nSegments());
            const ChainSystem::ContactMemory m0 = sys->contactMemory();
            ChainSystem::ContactMemory m;
            auto tile = [&](const std::vector<std::pair<uint64_t, Vec3>>& in, std::vector<std::pair<uint64_t, Vec3>>& out)
            {
                for (const auto& e : in)
                {
                    uint64_t a, b;
                    int f, code;
                    if (!sys->decodeContactKey(e.first, a, b, f, code)) continue;
                    for (long k = 0; k < copies; ++k)
                    {
                        uint64_t a1 = a + k*nB, b1;
                        int c1 = 0;
                        if (b >= nB)
                        {
                            b1 = nBig + (b - nB);
                            c1 = code;
                        }
                        else
                        {
                            long kb = k + code;
                            if (kb == copies) { kb = 0; c1 = 1; }
                            if (kb < 0) { kb = copies - 1; c1 = -1; }
                            b1 = b + kb*nB;
                            if (b1 < a1) { std::swap(a1, b1); c1 = -c1; }
                        }
                        out.emplace_back(ChainSystem::contactKey(a1, b1, f, c1), e.second);
                    }
                }
            };
            tile(m0.speculative, m.speculative);
            tile(m0.impact, m.impact);
            tile(m0.history, m.history);
            big->setContactMemory(m);
            return big;
        };
        if (flatness)
        {
            const int rc = timeSizesInTurn
            (
                *sys, tiled, W, nBase, nChains, h, model, int(dim),
                std::max(1L, nSteps), (argc > 7) ? std::max(1L, std::atol(argv[7])) : 300000L,
                fromFile, wrapIn
            );
            delete sys;     // (the base bed; the tilings are deleted there)
            return rc;
        }
        if (copies > 1)
        {
            ChainSystem* big = tiled(copies);
            delete sys;
            sys = big;
            period = copies*W;
        }
    }
    // first contacts and warm-start caches (the tiled bed's)
    const long firstSteps = (kind == "dense") ? 20 : warmup;
    for (long k = 0; k < firstSteps; ++k) advance(*sys);
    // The timed steps run as `repeats` consecutive stretches of nSteps each
    // (the pile and the cloud are statistically steady), and the fastest
    // stretch counts: this 2-core machine is a virtual one whose speed
    // varies by up to 50 % from second to second (other guests), which
    // only ever slows a stretch down. Every stretch's time is printed.
    const long repeats = (argc > 7) ? std::max(1L, std::atol(argv[7])) : 3;
    const double speedBefore = rmsSpeed(*sys)/vScale;
    long iterations = 0, contacts = 0, impacts = 0, relaxations = 0;
    std::vector<double> stretch;
    for (long r = 0; r < repeats; ++r)
    {
        const auto t0 = std::chrono::steady_clock::now();
        for (long k = 0; k < nSteps; ++k)
        {
            advance(*sys);
            iterations += sys->statistics().iterations;
            contacts += sys->statistics().nContacts;
            impacts += sys->statistics().nImpacts;
            relaxations += sys->statistics().contactSweeps;
        }
        stretch.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    const double wall = *std::min_element(stretch.begin(), stretch.end());
    std::string stretches;
    for (const double t : stretch)
    {
        char b[32];
        std::snprintf(b, sizeof b, "%s%.4f", stretches.empty() ? "" : ", ", t);
        stretches += b;
    }
    const double segSteps = double(sys->nSegments())*nSteps;
    std::printf
    (
        "{\"case\": \"%s\", \"model\": \"%s\", \"h\": %.3e, \"dim\": %d, \"chains\": %ld, \"segments\": %d, \"steps\": %ld, "
        "\"seconds\": %.4f, \"segmentStepsPerSecond\": %.4e, \"nsPerSegmentStep\": %.2f, "
        "\"meanContacts\": %.1f, \"meanIterations\": %.2f, \"relaxationsPerContact\": %.2f, \"meanImpacts\": %.2f, \"kineticEnergy\": %s, "
        "\"maxOverlap\": %.3e, \"peakMemoryKB\": %ld, \"stretchSeconds\": [%s], "
        "\"settleSteps\": %ld, \"settled\": %s, \"bedFromFile\": %s, \"copies\": %ld, \"rmsSpeedBefore\": %.3e, \"rmsSpeedAfter\": %.3e}\n",
        kind.c_str(), model.c_str(), h, int(dim), long(sys->chains().size()), sys->nSegments(), nSteps,
        wall, segSteps/wall, 1e9*wall/segSteps, double(contacts)/(nSteps*repeats),
        double(iterations)/(nSteps*repeats), contacts > 0 ? double(relaxations)/contacts : 0.0,
        double(impacts)/(nSteps*repeats), finiteOrNull(sys->kineticEnergy()).c_str(),
        sys->statistics().maxOverlap, peakMemoryKB(), stretches.c_str(),
        settleSteps, settled ? "true" : "false", fromFile ? "true" : "false", copies, speedBefore, rmsSpeed(*sys)/vScale
    );
    delete sys;
    return 0;
}
