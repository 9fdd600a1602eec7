// VALIDATION.md case 5: joint separation stays below 1e-9 x segment length
// over 1e6 steps of a tumbling, colliding chain (3D, in a closed box)

#include "TestHelpers.H"

using namespace testing_chain;

TEST(Joints, HoldOverOneMillionStepsOfTumblingAndColliding)
{
    SystemParameters p;
    p.dim = Dimension::three;
    p.gravity = Vec3(0, -9.81, 0);
    p.contact.restitution = 0.9;
    p.contact.friction = 0.3;
    p.maxStep = 2e-5;
    p.maxIterations = 20;
    ChainSystem sys(p);
    const double B = 0.02;      // box half-width
    for (int k = 0; k < 3; ++k)
    {
        Vec3 n = Vec3::Zero();
        n(k) = 1;
        sys.addWall(Wall::plane(-B*n, n));
        sys.addWall(Wall::plane(B*n, -n));
    }
    const SegmentProperties s = rod(0.008, 5e-4);
    for (int k = 0; k < 2; ++k)
    {
        Chain c = Chain::uniform(Dimension::three, 3, s);
        c.setAxes
        (
            Vec3(-0.012, -0.01 + 0.012*k, 0.003*k),
            {Vec3(1, 0.2, 0.1), Vec3(0.5, 1, -0.3), Vec3(1, -0.4, 0.8)}
        );
        VecX u = VecX::Zero(c.nDofs());
        u.head<3>() = Vec3(1.5, 0.8 - 1.6*k, 0.6);
        for (int j = 0; j < 3; ++j) u.segment<3>(3 + 3*j) = Vec3(40*(j + 1), -30, 60*(k + 1));
        c.setSpeeds(u);
        sys.addChain(c);
    }

    double worst = 0, worstQuat = 0;
    long impactsBefore = 0;
    for (long k = 0; k < 1000000; ++k)
    {
        sys.step(p.maxStep);
        if (k % 1000 == 0)
        {
            worst = std::max(worst, sys.maxJointError());
            for (const Chain& c : sys.chains())
                for (int i = 0; i < c.nSegments(); ++i)
                    worstQuat = std::max(worstQuat, std::abs(c.orientation(i).norm() - 1));
        }
        if (k == 1000) impactsBefore = sys.statistics().totalImpacts;
    }
    worst = std::max(worst, sys.maxJointError());
    EXPECT_LT(worst, 1e-9);
    EXPECT_LT(worstQuat, 1e-12);
    EXPECT_TRUE(allFinite(sys));
    EXPECT_GT(sys.statistics().totalImpacts, impactsBefore) << "the chains must keep colliding";
    // inside the box
    for (const Chain& c : sys.chains())
        for (int i = 0; i < c.nSegments(); ++i)
            EXPECT_LT(c.centre(i).cwiseAbs().maxCoeff(), B);
}


TEST(Joints, DampedJointsStayStableIn3D)
{
    // Joint damping acts on bending only: the twist mode has the tiny axial
    // inertia m d^2/8 and would make an explicit damper unstable at this
    // step. A spinning, flexing fibre must stay finite and lose energy.
    SystemParameters p;
    p.dim = Dimension::three;
    p.gravity.setZero();
    p.maxStep = 1e-4;
    ChainSystem sys(p);
    SegmentProperties s = rod(5e-3, 3.4e-4);
    Chain c = Chain::uniform(Dimension::three, 3, s);
    c.setAxes(Vec3::Zero(), {Vec3(1, 0, 0), Vec3(1, 0.3, 0.1), Vec3(1, 0.5, -0.2)});
    c.setAllJoints({2e-6, 1e-9});
    VecX u = VecX::Zero(c.nDofs());
    for (int j = 0; j < 3; ++j) u.segment<3>(3 + 3*j) = Vec3(300*(j - 1), 40, -30*j);
    c.setSpeeds(u);
    sys.addChain(c);
    sys.update();
    const double E0 = sys.kineticEnergy() + sys.potentialEnergy();
    for (int k = 0; k < 100000; ++k) sys.step(p.maxStep);
    EXPECT_TRUE(allFinite(sys));
    EXPECT_LT(sys.kineticEnergy() + sys.potentialEnergy(), E0);
}
