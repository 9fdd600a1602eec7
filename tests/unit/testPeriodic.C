// Periodic pairs: a chain that sticks out of the domain across a periodic
// plane collides, through its image, with a chain near the opposite plane
// that is too far from that plane to have an image of its own (the pair is
// found from one side only and must not be dropped as a duplicate)

#include "TestHelpers.H"

using namespace testing_chain;

namespace
{

// Chain A: 5 segments of 5 mm along x, its first segment wholly beyond the
// low plane x = 0 (centre -9.5 mm, image at 90.5 mm); chain B: one segment
// above A's image, 9.5 mm from the high plane x = 0.1 (more than the
// broad-phase cell), falling onto it at 1 m/s
void run(bool aFirst, double& vB, double& dyMin, Vec3& dP)
{
    SystemParameters p;
    p.dim = Dimension::two;
    p.gravity.setZero();
    p.contact.restitution = 0.5;
    p.contact.friction = 0;
    p.maxStep = 1e-5;
    ChainSystem sys(p);
    sys.addPeriodic(Vec3(0.1, 0, 0), Vec3::Zero());
    const SegmentProperties s = rod(5e-3, 5e-4);
    Chain A = Chain::uniform(Dimension::two, 5, s);
    A.setStraight(Vec3(-0.012, 0, 0), Vec3::UnitX());
    Chain B = Chain::uniform(Dimension::two, 1, s);
    B.setStraight(Vec3(0.088, 0.0015, 0), Vec3::UnitX());
    B.setRigidVelocity(Vec3(0, -1, 0), Vec3::Zero());
    if (aFirst) { sys.addChain(A); sys.addChain(B); }
    else { sys.addChain(B); sys.addChain(A); }
    const int b = aFirst ? 1 : 0;
    const Vec3 P0 = sys.linearMomentum();
    dyMin = 1;
    for (int k = 0; k < 300; ++k)
    {
        sys.step(1e-5);
        dyMin = std::min(dyMin, sys.chains()[b].centre(0).y() - sys.chains()[1 - b].centre(0).y());
    }
    vB = sys.chains()[b].velocity(0).y();
    dP = sys.linearMomentum() - P0;
}

} // namespace


TEST(Periodic, ContactThroughAnImageFoundFromOneSide)
{
    for (bool aFirst : {true, false})
    {
        double vB, dyMin;
        Vec3 dP;
        run(aFirst, vB, dyMin, dP);
        // B hit the end of A's image and gave it most of its momentum
        // (the end of a jointed chain is light); it never came closer than
        // the sum of the radii (less a small recovery overlap)
        EXPECT_GT(vB, -0.5) << "chain order " << aFirst;
        EXPECT_GT(dyMin, 0.9*5e-4) << "chain order " << aFirst;
        EXPECT_LT(dP.norm(), 1e-12) << "chain order " << aFirst;
    }
}


// A chain lying on a floor across the periodic plane x = 0: the floor runs
// along the period, so a segment's image meets it where the segment does;
// its contacts are the segment's alone (before, each segment near the plane
// had its image's too: twice the support, and with a soft model twice the
// force, which lifts that end). Each segment keeps the floor contacts it
// has away from the plane, under the impulse and a soft model.
TEST(Periodic, PlaneAlongThePeriodIsMetOnce)
{
    for (const char* model : {"impulse", "hertzMindlin"})
    {
        SystemParameters p;
        p.dim = Dimension::two;
        p.contactModel = model;
        p.contact.restitution = 0.3;
        p.contact.friction = 0.5;
        p.contact.youngsModulus = 5e6;
        p.maxStep = 1e-5;
        ChainSystem sys(p);
        sys.addPeriodic(Vec3(0.1, 0, 0), Vec3::Zero());
        sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
        const SegmentProperties s = rod(5e-3, 5e-4);
        Chain A = Chain::uniform(Dimension::two, 5, s);
        // segment 0 astride the plane (centre -1.5 mm), segment 4 at 18.5 mm
        A.setStraight(Vec3(-0.004, s.radius(), 0), Vec3::UnitX());
        A.setAllJoints({1e-4, 1e-7});
        sys.addChain(A);
        const double h = std::min(1e-5, sys.stableTimeStep());
        for (int k = 0; k < int(0.05/h); ++k) sys.step(h);
        const auto counts = sys.contactCounts();
        const Chain& c = sys.chains()[0];
        // (segment 0 also rests on its free end: the others' start points
        // are joints, taken with the segment before)
        EXPECT_EQ(counts[0][0], counts[0][4] + 1) << model;
        for (int i = 1; i < 5; ++i)
        {
            EXPECT_EQ(counts[0][i], counts[0][4]) << model << ": segment " << i;
        }
        // and it lies still
        EXPECT_LT(c.velocity(2).norm(), 1e-3) << model;

        // the contact memory's keys decode to its segments and the floor
        const ChainSystem::ContactMemory m = sys.contactMemory();
        int n = 0;
        for (const auto* list : {&m.speculative, &m.impact, &m.history})
        {
            for (const auto& e : *list)
            {
                uint64_t a, b;
                int f, shift;
                ASSERT_TRUE(sys.decodeContactKey(e.first, a, b, f, shift)) << model;
                EXPECT_LT(a, 5u);
                EXPECT_EQ(b, 5u) << model;      // the floor, wall 0
                EXPECT_EQ(shift, 0) << model;
                EXPECT_EQ(ChainSystem::contactKey(a, b, f, shift), e.first) << model;
                ++n;
            }
        }
        EXPECT_GT(n, 0) << model;
    }
}
