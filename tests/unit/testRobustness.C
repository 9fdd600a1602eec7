// Robustness (issue 8, items 3 and 7): degenerate starts give finite
// results, and a chain whose state is not finite has no stable step, so
// the cloud's guard (maxSubSteps) stops the run naming it.
//   - chains overlapping at the start (coincident, crossing, collinear and
//     telescoped into each other) are pushed apart by every contact model
//     without a NaN; the impulse model's split impulse removes overlaps at
//     no more than recoverySpeed and adds no kinetic energy (theory: the
//     pseudo-velocities are forgotten after the drift);
//   - two fibres whose axes cross in the plane leave by the shorter way
//     out (across one axis or the other) at recoverySpeed;
//   - parallel and collinear segments colliding head on conserve linear
//     momentum to round-off;
//   - a NaN in one chain's speeds gives a stable step of 0 naming that
//     chain, whatever the others do.

#include "TestHelpers.H"

using namespace testing_chain;

namespace
{

double minGap(const ChainSystem& s)
{
    // smallest surface gap between segments of different chains
    double g = 1e300;
    const auto& cs = s.chains();
    for (size_t a = 0; a < cs.size(); ++a)
        for (size_t b = a + 1; b < cs.size(); ++b)
            for (int i = 0; i < cs[a].nSegments(); ++i)
                for (int j = 0; j < cs[b].nSegments(); ++j)
                {
                    const ClosestPoints cp = closestPoints
                    (
                        cs[a].segmentStart(i), cs[a].segmentEnd(i),
                        cs[b].segmentStart(j), cs[b].segmentEnd(j)
                    );
                    g = std::min
                    (
                        g,
                        cp.distance - cs[a].segment(i).radius() - cs[b].segment(j).radius()
                    );
                }
    return g;
}

// Two 3-segment chains (L 10 mm, d 1 mm) placed into each other
ChainSystem overlapping(const std::string& model, const std::string& how, Dimension dim)
{
    SystemParameters p = params2D(model);
    p.dim = dim;
    p.gravity.setZero();
    p.exactImpactTiming = false;
    p.contact.restitution = 0.5;
    p.contact.friction = 0.3;
    p.contact.recoverySpeed = 0.05;
    p.contact.youngsModulus = 1e6;
    p.contact.stiffness = 100;
    p.maxStep = 1e-4;
    p.maxIterations = 100;
    ChainSystem s(p);
    Chain a = Chain::uniform(dim, 3, rod(0.01, 1e-3));
    Chain b = a;
    const Vec3 x(1, 0, 0), y(0, 1, 0);
    a.setStraight(Vec3(0, 0, 0), x);
    if (how == "coincident") b.setStraight(Vec3(0, 0, 0), x);
    else if (how == "crossing") b.setStraight(Vec3(0.015, -0.0285, 0), y);   // its end 1.5 mm across a
    else if (how == "telescoped") b.setStraight(Vec3(0.005, 0, 0), x);   // collinear, half inside
    else b.setStraight(Vec3(0, 2e-4, 0), x);                            // parallel, 80 % overlap
    s.addChain(a);
    s.addChain(b);
    return s;
}

} // namespace


TEST(Robustness, OverlappingChainsAtTheStartSeparateFinite)
{
    for (const std::string model : {"impulse", "linearSpringDashpot", "hertzMindlin"})
    {
        for (const std::string how : {"coincident", "crossing", "telescoped", "parallel"})
        {
            for (const Dimension dim : {Dimension::two, Dimension::three})
            {
                SCOPED_TRACE(model + " " + how + (dim == Dimension::two ? " 2D" : " 3D"));
                ChainSystem s = overlapping(model, how, dim);
                const double g0 = minGap(s);
                ASSERT_LT(g0, -0.1e-3);
                s.update();
                const double KE0 = s.kineticEnergy();
                s.advance(0.2);
                ASSERT_TRUE(allFinite(s));
                EXPECT_LT(s.maxJointError(), 1e-9);
                // apart (to within the impulse model's slop of 1e-3 d)
                EXPECT_GT(minGap(s), -2e-6);
                if (model == "impulse")
                {
                    // the split impulse moves positions only: no energy
                    s.update();
                    EXPECT_LE(s.kineticEnergy(), KE0 + 1e-15);
                }
            }
        }
    }
}


TEST(Robustness, CrossedFibresLeaveByTheShorterWay)
{
    // 2D: chain a's end pokes 1.5 mm across the middle of chain b (L 10 mm
    // segments, d 1 mm), their axes crossing. The way out across b's axis
    // is 1.5 mm + d = 2.5 mm; across a's it is the length of b beyond the
    // crossing, 15 mm + d (b slides along itself off a). The split impulse
    // separates at recoverySpeed v_r: apart after 2.5 mm / v_r = 0.05 s,
    // not before (the cap), whichever chain is the first of the pair;
    // the long way would take 0.32 s
    for (const bool aFirst : {true, false})
    {
        SCOPED_TRACE(aFirst ? "a first" : "b first");
        SystemParameters p = params2D("impulse");
        p.gravity.setZero();
        p.contact.friction = 0.3;
        p.contact.recoverySpeed = 0.05;
        p.maxStep = 1e-4;
        p.maxIterations = 100;
        ChainSystem s(p);
        Chain a = Chain::uniform(Dimension::two, 3, rod(0.01, 1e-3));
        Chain b = a;
        b.setStraight(Vec3(0, 0, 0), Vec3(1, 0, 0));
        a.setStraight(Vec3(0.015, -0.0285, 0), Vec3(0, 1, 0));
        s.addChain(aFirst ? a : b);
        s.addChain(aFirst ? b : a);
        ASSERT_LT(minGap(s), -0.9e-3);
        s.update();
        const double KE0 = s.kineticEnergy();
        const double out = 1.5e-3 + 1e-3;
        s.advance(0.8*out/p.contact.recoverySpeed);
        EXPECT_LT(minGap(s), -0.1e-3) << "faster than recoverySpeed";
        s.advance(0.8*out/p.contact.recoverySpeed);
        EXPECT_GT(minGap(s), -2e-6) << "not apart by the shorter way";
        ASSERT_TRUE(allFinite(s));
        s.update();
        EXPECT_LE(s.kineticEnergy(), KE0 + 1e-15);
    }
}


TEST(Robustness, ParallelAndCollinearHeadOnConserveMomentum)
{
    for (const bool collinear : {true, false})
    {
        SCOPED_TRACE(collinear ? "collinear" : "parallel");
        SystemParameters p = params2D("impulse");
        p.gravity.setZero();
        p.contact.restitution = 0.8;
        p.contact.friction = 0.5;
        p.maxStep = 1e-4;
        p.tolerance = 1e-14;
        p.maxIterations = 2000;
        ChainSystem s(p);
        Chain a = Chain::uniform(Dimension::two, 3, rod(0.01, 1e-3));
        Chain b = a;
        a.setStraight(Vec3(-0.0315, 0, 0), Vec3(1, 0, 0));
        if (collinear) b.setStraight(Vec3(0.0005, 0, 0), Vec3(1, 0, 0));   // 1 mm apart
        else b.setStraight(Vec3(-0.0315, 2e-3, 0), Vec3(1, 0, 0));   // side by side, 1 mm apart
        a.setRigidVelocity(Vec3(collinear ? 0.5 : 0.0, collinear ? 0.0 : 0.5, 0), Vec3::Zero());
        b.setRigidVelocity(Vec3(collinear ? -0.2 : 0.0, collinear ? 0.0 : -0.2, 0), Vec3::Zero());
        s.addChain(a);
        s.addChain(b);
        s.update();
        const Vec3 P0 = s.linearMomentum();
        const double KE0 = s.kineticEnergy();
        s.advance(0.01);
        ASSERT_TRUE(allFinite(s));
        s.update();
        EXPECT_LT((s.linearMomentum() - P0).norm(), 1e-12*P0.norm() + 1e-18);
        EXPECT_LE(s.kineticEnergy(), KE0*(1 + 1e-12));
        EXPECT_GT(s.statistics().totalImpacts, 0);
    }
}


TEST(Robustness, NonFiniteChainHasNoStableStepAndIsNamed)
{
    SystemParameters p = params2D("impulse");
    ChainSystem s(p);
    for (int k = 0; k < 3; ++k)
    {
        Chain c = Chain::uniform(Dimension::two, 3, rod());
        c.setStraight(Vec3(0.05*k, 0, 0), Vec3(1, 0, 0));
        c.setRigidVelocity(Vec3(10.0*k, 0, 0), Vec3::Zero());
        s.addChain(c);
    }
    ChainSystem::StepLimit l = s.stableTimeStepLimit();
    EXPECT_GT(l.h, 0);
    EXPECT_EQ(l.kind, ChainSystem::StepLimit::Kind::motion);
    EXPECT_EQ(l.chain, 2);                  // the fastest sets the step
    Chain bad = s.chains()[1];
    VecX u = bad.speeds();
    u(0) = std::numeric_limits<double>::quiet_NaN();
    bad.setSpeeds(u);
    s.setChain(1, bad);
    l = s.stableTimeStepLimit();
    EXPECT_EQ(l.h, 0);
    EXPECT_EQ(l.chain, 1);
    EXPECT_EQ(s.stableTimeStep(), 0);
}
