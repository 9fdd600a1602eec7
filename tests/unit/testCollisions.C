// VALIDATION.md case 4: every collision conserves linear and angular
// momentum to round-off; with e = 1 and mu = 0 it conserves kinetic energy;
// no collision ever gains energy

#include "TestHelpers.H"
#include <random>

using namespace testing_chain;

namespace
{

struct Outcome
{
    double KE0 = 0, KE1 = 0;
    Vec3 P0, P1, L0, L1;
    bool hit = false;
    bool finite = true;
};

Vec3 angularMomentum(const ChainSystem& sys)
{
    Vec3 L = Vec3::Zero();
    for (const Chain& c : sys.chains()) L += c.angularMomentum(Vec3::Zero());
    return L;
}

// Two randomly bent chains (or a chain and a wall) approach without
// rotating, so the free flight before the first impact is exact; the
// sub-step that ends at that impact is measured across
Outcome firstImpact(Dimension dim, double e, double mu, unsigned seed, bool wall)
{
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    SystemParameters p;
    p.exactImpactTiming = true;
    p.dim = dim;
    p.gravity.setZero();
    p.contact.restitution = e;
    p.contact.friction = mu;
    p.contact.restitutionThreshold = 0;
    p.maxStep = 2e-5;
    p.tolerance = 1e-15;
    p.maxIterations = 5000;
    ChainSystem sys(p);
    if (wall) sys.addWall(Wall::plane(Vec3(0.01, 0, 0), -Vec3::UnitX()));

    const SegmentProperties s = rod(0.01, 1e-3);
    auto randomAxis = [&]()
    {
        Vec3 a(U(rng), U(rng), dim == Dimension::two ? 0 : U(rng));
        return Vec3(a.normalized());
    };
    for (int k = 0; k < (wall ? 1 : 2); ++k)
    {
        Chain c = Chain::uniform(dim, 3, s);
        const Vec3 centre
        (
            k == 0 ? -0.02 : 0.02, 0.004*U(rng), dim == Dimension::two ? 0 : 0.004*U(rng)
        );
        // bent, never folded back on itself
        const Vec3 a0 = randomAxis();
        const Vec3 a1 = (a0 + 0.6*randomAxis()).normalized();
        const Vec3 a2 = (a1 + 0.6*randomAxis()).normalized();
        c.setAxes(Vec3::Zero(), {a0, a1, a2});
        c.setAxes(centre - c.massCentre(), {a0, a1, a2});
        c.setRigidVelocity(Vec3(k == 0 ? 1.0 : -1.0, 0.2*U(rng), 0.2*U(rng)), Vec3::Zero());
        sys.addChain(c);
    }
    sys.update();
    Outcome o;
    for (int k = 0; k < 100000 && sys.time() < 0.05; ++k)
    {
        const double KE = sys.kineticEnergy();
        const Vec3 P = sys.linearMomentum();
        const Vec3 L = angularMomentum(sys);
        sys.stepToImpact(p.maxStep);
        if (sys.statistics().nImpacts > 0)
        {
            o.hit = true;
            o.KE0 = KE; o.P0 = P; o.L0 = L;
            o.KE1 = sys.kineticEnergy();
            o.P1 = sys.linearMomentum();
            o.L1 = angularMomentum(sys);
            break;
        }
    }
    o.finite = allFinite(sys);
    return o;
}

} // namespace


TEST(Collisions, ElasticFrictionlessConservesEverything)
{
    int hits = 0;
    for (Dimension dim : {Dimension::two, Dimension::three})
    {
        for (unsigned seed = 1; seed <= 30; ++seed)
        {
            const Outcome o = firstImpact(dim, 1.0, 0.0, seed, false);
            ASSERT_TRUE(o.finite);
            if (!o.hit) continue;
            ++hits;
            EXPECT_LT((o.P1 - o.P0).norm()/o.P0.cwiseAbs().maxCoeff(), 1e-12) << "seed " << seed;
            EXPECT_LT((o.L1 - o.L0).norm()/(o.L0.norm() + 1e-7), 1e-11) << "seed " << seed;
            EXPECT_NEAR(o.KE1/o.KE0, 1.0, 1e-12) << "seed " << seed;
        }
    }
    EXPECT_GE(hits, 20) << "too few of the random pairs collided";
}


TEST(Collisions, NeverGainEnergyAndConserveMomentum)
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0, 1);
    int hits = 0;
    for (Dimension dim : {Dimension::two, Dimension::three})
    {
        for (unsigned seed = 100; seed < 160; ++seed)
        {
            const double e = U(rng), mu = U(rng);
            const Outcome o = firstImpact(dim, e, mu, seed, false);
            ASSERT_TRUE(o.finite);
            if (!o.hit) continue;
            ++hits;
            EXPECT_LE(o.KE1, o.KE0*(1 + 1e-12)) << "e " << e << " mu " << mu;
            EXPECT_LT((o.P1 - o.P0).norm()/o.P0.cwiseAbs().maxCoeff(), 1e-12);
            EXPECT_LT((o.L1 - o.L0).norm()/(o.L0.norm() + 1e-7), 1e-11);
        }
    }
    EXPECT_GE(hits, 40);
}


TEST(Collisions, WallImpactsNeverGainEnergy)
{
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> U(0, 1);
    int hits = 0;
    for (Dimension dim : {Dimension::two, Dimension::three})
    {
        for (unsigned seed = 200; seed < 240; ++seed)
        {
            const double e = U(rng), mu = U(rng);
            const Outcome o = firstImpact(dim, e, mu, seed, true);
            ASSERT_TRUE(o.finite);
            if (!o.hit) continue;
            ++hits;
            EXPECT_LE(o.KE1, o.KE0*(1 + 1e-12)) << "e " << e << " mu " << mu;
            if (e == 1 && mu == 0) EXPECT_NEAR(o.KE1/o.KE0, 1, 1e-12);
        }
        const Outcome el = firstImpact(dim, 1.0, 0.0, 999, true);
        ASSERT_TRUE(el.hit);
        EXPECT_NEAR(el.KE1/el.KE0, 1.0, 1e-12) << "elastic frictionless wall impact";
    }
    EXPECT_GE(hits, 60);
}
