// chainCore benchmark: segment-steps per second on one core for
//   dilute  a cloud of chains in flight (volume fraction ~1 %), no gravity
//   dense   a settled pile under gravity (a brick stack of chains at rest)
// at several sizes. Prints one JSON object per case on stdout.
//
//   chainCoreBenchmark <dilute|dense> <nChains> <steps> [2d|3d] [warmup] [model] [repeats]
// model: impulse (default, h = 1e-4 s) or a soft model (hertzMindlin,
// linearSpringDashpot: E = 5e6 Pa as the LIGGGHTS and Yade inputs of
// tests/benchmarks/others, h = the documented stable step); repeats: the
// timed steps run this many times in a row (default 3), the fastest counts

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

static std::string finiteOrNull(double x)
{
    if (!std::isfinite(x)) return "null";
    char b[32];
    std::snprintf(b, sizeof b, "%.4e", x);
    return b;
}

int main(int argc, char** argv)
{
    if (argc < 4)
    {
        std::fprintf(stderr, "usage: %s <dilute|dense> <nChains> <steps> [2d|3d] [warmup] [model] [repeats]\n", argv[0]);
        return 2;
    }
    const std::string kind = argv[1];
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
        // straight chains stacked in brick layers, each resting on the
        // layer below: a dense bed at rest from the first step
        const long perLayer = threeD ? long(std::ceil(std::sqrt(nChains/10.0)))
                                     : long(std::ceil(std::sqrt(nChains/4.0)));
        const double W = (perLayer + 0.5)*L*1.02;
        const double depth = threeD ? perLayer*s.diameter*1.0 : 0;
        sys->addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
        sys->addWall(Wall::plane(Vec3(-0.01*L, 0, 0), Vec3::UnitX()));
        sys->addWall(Wall::plane(Vec3(W + 0.01*L, 0, 0), -Vec3::UnitX()));
        if (threeD)
        {
            sys->addWall(Wall::plane(Vec3(0, 0, -0.5*s.diameter), Vec3::UnitZ()));
            sys->addWall(Wall::plane(Vec3(0, 0, depth), -Vec3::UnitZ()));
        }
        const long rows = threeD ? long(std::ceil(double(perLayer))) : 1;
        long n = 0;
        for (long layer = 0; n < nChains; ++layer)
        {
            const double y = s.radius() + layer*s.diameter;
            const double shift = (layer % 2) ? 0.5*L*1.02 : 0.0;
            for (long r = 0; r < rows && n < nChains; ++r)
            {
                const double z = threeD ? r*s.diameter : 0;
                for (long i = 0; i < perLayer && n < nChains; ++i, ++n)
                {
                    const double x0 = shift + i*L*1.02 + 0.01*L;
                    Chain c = Chain::uniform(dim, 3, s);
                    c.setStraight(Vec3(x0, y, z), Vec3::UnitX());
                    c.setAllJoints({2e-6, 1e-9});
                    sys->addChain(c);
                }
            }
        }
    }
    else
    {
        std::fprintf(stderr, "unknown case %s (valid: dilute dense)\n", kind.c_str());
        return 2;
    }

    // warm-up (first contacts, warm-start caches), then timed steps
    // A dense pile settles first with a converged solver (200 sweeps), so
    // that the timed steps see a bed at rest; the timed steps use the
    // default limit of 20 sweeps per pass
    const long warmup = (argc > 5) ? std::atol(argv[5]) : 20;
    double h = p.maxStep;
    if (model != "impulse") h = std::min(h, sys->stableTimeStep());
    if (kind == "dense") sys->setSolver(200, p.tolerance);
    for (long k = 0; k < warmup; ++k) sys->step(h);
    sys->setSolver(p.maxIterations, p.tolerance);
    // The timed steps run as `repeats` consecutive stretches of nSteps each
    // (the pile and the cloud are statistically steady), and the fastest
    // stretch counts: this 2-core machine is a virtual one whose speed
    // varies by up to 50 % from second to second (other guests), which
    // only ever slows a stretch down. Every stretch's time is printed.
    const long repeats = (argc > 7) ? std::max(1L, std::atol(argv[7])) : 3;
    long iterations = 0, contacts = 0, impacts = 0;
    std::vector<double> stretch;
    for (long r = 0; r < repeats; ++r)
    {
        const auto t0 = std::chrono::steady_clock::now();
        for (long k = 0; k < nSteps; ++k)
        {
            sys->step(h);
            iterations += sys->statistics().iterations;
            contacts += sys->statistics().nContacts;
            impacts += sys->statistics().nImpacts;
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
        "\"meanContacts\": %.1f, \"meanIterations\": %.2f, \"meanImpacts\": %.2f, \"kineticEnergy\": %s, "
        "\"maxOverlap\": %.3e, \"peakMemoryKB\": %ld, \"stretchSeconds\": [%s]}\n",
        kind.c_str(), model.c_str(), h, int(dim), long(sys->chains().size()), sys->nSegments(), nSteps,
        wall, segSteps/wall, 1e9*wall/segSteps, double(contacts)/(nSteps*repeats),
        double(iterations)/(nSteps*repeats), double(impacts)/(nSteps*repeats), finiteOrNull(sys->kineticEnergy()).c_str(),
        sys->statistics().maxOverlap, peakMemoryKB(), stretches.c_str()
    );
    delete sys;
    return 0;
}
