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
