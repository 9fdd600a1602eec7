// A restarted run must repeat the continuous one to the bit. Its clock is
// rounded differently: OpenFOAM's time after 498 steps of 5e-4 s is
// 0.249000000000000193, read back from a written time 0.249000000000000055.
// The chain core takes its sub-steps from what is left of a step, never
// from clock differences ((t + h) - t is not h in its last bits, and how
// far off depends on t), so two systems in the same state whose clocks
// differ only so step identically.

#include "TestHelpers.H"

using namespace testing_chain;

namespace
{

SystemParameters clockParams()
{
    SystemParameters p = params2D();
    p.exactImpactTiming = false;
    p.contact.restitution = 0.5;
    p.contact.friction = 0.4;
    p.maxStep = 1.3e-4;             // several sub-steps per step of 5e-4 s
    return p;
}

void fallingChains(ChainSystem& sys, double t0)
{
    sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    const SegmentProperties s = rod(0.005, 5e-4);
    for (int k = 0; k < 6; ++k)
    {
        Chain c = Chain::uniform(Dimension::two, 3, s);
        c.setAxes
        (
            Vec3(0.004*k, 0.002 + 0.003*k, 0),
            {Vec3(1, 0.3*k - 0.5, 0), Vec3(1, 0.2, 0), Vec3(1, -0.1*k, 0)}
        );
        c.setRigidVelocity(Vec3(0.05*(k % 3) - 0.05, -0.2, 0), Vec3(0, 0, 3.0*(k - 2)));
        sys.addChain(c);
    }
    sys.setTime(t0);
}

} // namespace


TEST(Clock, SubStepsDoNotDependOnTheTimeValue)
{
    ChainSystem a(clockParams()), b(clockParams());
    fallingChains(a, 0.249000000000000193);
    fallingChains(b, 0.249000000000000055);
    long impacts = 0;
    for (int k = 0; k < 200; ++k)
    {
        a.advance(5e-4);
        b.advance(5e-4);
        impacts += a.statistics().nImpacts;
    }
    ASSERT_GT(impacts, 0) << "the chains must collide";
    for (size_t k = 0; k < a.chains().size(); ++k)
    {
        const Chain& ca = a.chains()[k];
        const Chain& cb = b.chains()[k];
        for (int j = 0; j < ca.nDofs(); ++j)
        {
            EXPECT_EQ(ca.speeds()(j), cb.speeds()(j)) << "chain " << k << ", speed " << j;
        }
        for (int i = 0; i < ca.nSegments(); ++i)
        {
            EXPECT_EQ(ca.centre(i), cb.centre(i)) << "chain " << k << ", segment " << i;
        }
    }
}
