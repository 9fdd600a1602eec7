// What one step leaves for the next: the chains' speeds and displacements
// (the next step's contact detection reads them instead of scanning the
// chains again) must follow any change made to the chains between steps;
// and the solver's work per segment (the weights of a work-weighted
// decomposition) must follow the islands' sweeps

#include "TestHelpers.H"
#include <random>

using namespace testing_chain;

namespace
{

// A vertical chain at x = 0 and a horizontal one at (-gap, 0) side by side,
// no gravity, impulse contacts without exact impact timing (the default);
// motionFraction 4: steps of up to 4 diameters of travel are caught
ChainSystem crossing(double gap)
{
    SystemParameters p;
    p.dim = Dimension::two;
    p.gravity.setZero();
    p.motionFraction = 4;
    p.contact.restitution = 0;
    p.contact.friction = 0;
    ChainSystem sys(p);
    const SegmentProperties s = rod(0.01, 5e-4);
    Chain wall = Chain::uniform(Dimension::two, 3, s);
    wall.setStraight(Vec3(0, -0.015, 0), Vec3::UnitY());
    sys.addChain(wall);
    Chain bullet = Chain::uniform(Dimension::two, 1, s);
    bullet.setStraight(Vec3(-gap - 0.01, 0, 0), Vec3::UnitX());
    sys.addChain(bullet);
    return sys;
}

} // namespace


TEST(StepCache, SpeedSetBetweenStepsIsSeenByTheDetection)
{
    // The bullet's tip is 1.2 mm from the other chain, both at rest for a
    // few steps (so the contact list and the speeds are those of rest);
    // then it is set to 15 m/s through chains(): 1.5 mm per 1e-4 s step,
    // three diameters (within motionFraction), which only a detection at
    // its new speed catches. A stale speed of 0 would let it through
    ChainSystem sys = crossing(1.2e-3);
    const double h = 1e-4;
    for (int k = 0; k < 3; ++k) sys.step(h);
    VecX u = sys.chains()[1].speeds();
    u.setZero();
    u(0) = 15;
    sys.chains()[1].setSpeeds(u);
    const double P0 = sys.linearMomentum().x();
    for (int k = 0; k < 5; ++k) sys.step(h);
    // stopped at contact (e = 0), the two then move on together: the
    // bullet's tip stays on its side of the other chain's axis, less the
    // two radii (tunnelled: beyond the axis)
    const Chain& a = sys.chains()[0];
    const Chain& b = sys.chains()[1];
    const double rr = 0.5*(a.segment(1).diameter + b.segment(0).diameter);
    EXPECT_LT(b.end().x() - a.centre(1).x(), -0.5*rr)
        << "the fast chain tunnelled: tip " << b.end().x() - a.centre(1).x()
        << " m from the other's axis";
    EXPECT_GT(a.speeds()(0), 1) << "the other chain took no impulse";
    EXPECT_NEAR(sys.linearMomentum().x(), P0, 1e-12*std::abs(P0));
}


TEST(StepCache, SpeedSetBySetChainIsSeenByTheDetection)
{
    ChainSystem sys = crossing(1.2e-3);
    const double h = 1e-4;
    for (int k = 0; k < 3; ++k) sys.step(h);
    Chain b = sys.chains()[1];
    VecX u = b.speeds();
    u.setZero();
    u(0) = 15;
    b.setSpeeds(u);
    sys.setChain(1, b);
    for (int k = 0; k < 5; ++k) sys.step(h);
    const Chain& a = sys.chains()[0];
    const double rr = 0.5*(a.segment(1).diameter + sys.chains()[1].segment(0).diameter);
    EXPECT_LT(sys.chains()[1].end().x() - a.centre(1).x(), -0.5*rr)
        << "the fast chain tunnelled";
}


TEST(StepCache, SpeedSetThroughChangedIsSeenByTheDetection)
{
    // The same through changeChains() (a parallel run's
    // ghosts set to their owners' state), which rescan only the chains
    // named: the fastest chain (the stable step's and the detection's
    // speed) is the changed one at its new speed, and it is caught as
    // through chains()
    ChainSystem sys = crossing(1.2e-3);
    const ChainSystem& cs = sys;        // (const access: the scan kept)
    const double h = 1e-4;
    for (int k = 0; k < 3; ++k) sys.step(h);
    int fastest;
    bool finite;
    EXPECT_LT(cs.fastestChain(fastest, finite), 1e-3) << "at rest";
    sys.changeChains
    (
        [](std::vector<Chain>& chains)
        {
            VecX u = chains[1].speeds();
            u.setZero();
            u(0) = 15;
            chains[1].setSpeeds(u);
            return std::vector<int>{1};
        }
    );
    const double v = cs.chains()[1].maxPointSpeed();
    EXPECT_NEAR(v, 15, 1e-12);
    EXPECT_EQ(cs.fastestChain(fastest, finite), v);
    EXPECT_EQ(fastest, 1);
    EXPECT_TRUE(finite);
    EXPECT_THROW(sys.changeChains([](std::vector<Chain>&) { return std::vector<int>{2}; }), std::out_of_range);
    for (int k = 0; k < 5; ++k) sys.step(h);
    const Chain& a = cs.chains()[0];
    const double rr = 0.5*(a.segment(1).diameter + cs.chains()[1].segment(0).diameter);
    EXPECT_LT(cs.chains()[1].end().x() - a.centre(1).x(), -0.5*rr)
        << "the fast chain tunnelled";
}


TEST(StepCache, FastestChainFromTheScanIsEachChainsOwn)
{
    // Between steps the fastest chain comes from the speeds the last step's
    // end scanned: the same number, to the bit, as each chain's own
    // maxPointSpeed now, and the same chain
    ChainSystem sys = crossing(1.2e-3);
    VecX u = sys.chains()[1].speeds();
    u(0) = 3;
    u(u.size() - 1) = 40;       // spinning
    sys.chains()[1].setSpeeds(u);
    for (int k = 0; k < 4; ++k)
    {
        sys.step(1e-5);
        int fastest;
        bool finite;
        const double v = static_cast<const ChainSystem&>(sys).fastestChain(fastest, finite);
        double vMax = 0;
        int kMax = -1;
        for (size_t c = 0; c < sys.chains().size(); ++c)
        {
            const double vc = static_cast<const ChainSystem&>(sys).chains()[c].maxPointSpeed();
            if (vc > vMax || kMax < 0) { vMax = vc; kMax = int(c); }
        }
        EXPECT_EQ(v, vMax) << "step " << k;
        EXPECT_EQ(fastest, kMax) << "step " << k;
        EXPECT_GT(v, 3);
    }
}


TEST(StepCache, ContactWorkIsEachContactsSweeps)
{
    // A column of 12 chains on a floor (one island that sweeps many times)
    // and a lone chain on the floor beside it (an island of one contact
    // that converges at once). Each segment's work is the sweeps of its
    // contacts: summed over all segments it is the solver's contact updates,
    // pairs counted once per segment, and a segment of the column's foot
    // costs more than the lone chain's
    SystemParameters p;
    p.dim = Dimension::two;
    p.contact.restitution = 0.4;
    p.contact.friction = 0.5;
    p.maxIterations = 100;
    p.tolerance = 1e-8;
    ChainSystem sys(p);
    sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    const SegmentProperties s = rod(0.005, 3.4e-4);
    const int nCol = 12;
    for (int k = 0; k < nCol; ++k)
    {
        Chain c = Chain::uniform(Dimension::two, 3, s);
        c.setStraight(Vec3(0, s.radius() + k*s.diameter, 0), Vec3::UnitX());
        sys.addChain(c);
    }
    Chain lone = Chain::uniform(Dimension::two, 3, s);
    lone.setStraight(Vec3(0.1, s.radius(), 0), Vec3::UnitX());
    sys.addChain(lone);

    sys.step(1e-4);
    sys.resetContactWork();
    long updates = 0;
    for (int k = 0; k < 5; ++k)
    {
        sys.step(1e-4);
        updates += sys.statistics().contactSweeps;
    }
    const auto w = sys.contactWork();
    ASSERT_EQ(w.size(), size_t(nCol + 1));
    double total = 0, wallWork = 0;
    for (const auto& c : w) for (const double x : c) total += x;
    // a pair's update is counted on both its segments, a wall contact's on
    // one: total = 2 updates - wall updates, so updates <= total <= 2 updates
    for (int i = 0; i < 3; ++i) wallWork += w[0][i];
    EXPECT_GT(updates, 0);
    EXPECT_LE(total, 2.0*double(updates) + 1e-9);
    EXPECT_GE(total, double(updates) - 1e-9);
    EXPECT_GT(wallWork, 0);
    double loneWork = 0;
    for (const double x : w[nCol]) loneWork += x;
    EXPECT_GT(loneWork, 0) << "the lone chain touches the floor";
    EXPECT_GT(wallWork, 2*loneWork)
        << "the column's foot sweeps with its island, the lone chain by itself";

    sys.resetContactWork();
    for (const auto& c : sys.contactWork()) for (const double x : c) EXPECT_EQ(x, 0);
}


TEST(StepCache, ReusedContactsAreThoseASearchFinds)
{
    // A sub-step takes the contacts the last one found at its end, within
    // wider gaps, instead of searching again at the same configuration; a
    // system that searches anew every sub-step (chains() taken for a
    // change) must move exactly alike. In a turning polygonal drum of
    // one-sided faces, chains flung into the shell near its vertices lie
    // behind the line of the next face, beyond its end, where
    // Wall::contacts finds them by their distance from the face but gives
    // them the depth along its normal, so that a wider search holds more
    // of them: the reuse and the end of sub-step's impacts must leave
    // those out (ChainSystem::wallFoundWithin). Without that, both drums
    // here parted from their twins that search anew (by 288 and 17 in
    // speed and place after 3000 steps)
    for (const double omega : {10.0, 14.0})
    {
        SystemParameters p;
        p.dim = Dimension::two;
        p.contact.restitution = 0.4;
        p.contact.friction = 0.5;
        p.maxIterations = 20;
        p.tolerance = 1e-5;
        p.maxStep = 2e-4;
        p.motionFraction = 1;
        const int nf = 24, nChains = 28;
        const double R = 0.02;
        auto drum = [&]()
        {
            ChainSystem sys(p);
            for (int k = 0; k < nf; ++k)
            {
                const double t0 = 2*M_PI*k/nf, t1 = 2*M_PI*(k + 1)/nf;
                const Vec3 v0(R*std::cos(t0), R*std::sin(t0), 0);
                const Vec3 v1(R*std::cos(t1), R*std::sin(t1), 0);
                Wall w = Wall::face({v0, v1}, -0.5*(v0 + v1));
                w.setMotion(Vec3::Zero(), Vec3(0, 0, omega), Vec3::Zero(), false);
                sys.addWall(w);
            }
            const SegmentProperties s = rod(3e-3, 6e-4, 1200);
            std::mt19937 rng(3);
            std::uniform_real_distribution<double> U(-1, 1);
            int placed = 0;
            for (int tries = 0; placed < nChains && tries < 10000; ++tries)
            {
                const Vec3 c(0.013*U(rng), -0.009 + 0.008*U(rng), 0);
                const double ang = M_PI*U(rng);
                const Vec3 t(std::cos(ang), std::sin(ang), 0);
                Chain ch = Chain::uniform(Dimension::two, 3, s);
                ch.setStraight(c - 4.5e-3*t, t);
                bool ok = ch.start().norm() < R - 1e-3 && ch.end().norm() < R - 1e-3;
                for (const Chain& o : sys.chains())
                {
                    for (int i = 0; i < 3 && ok; ++i)
                    {
                        for (int j = 0; j < 3 && ok; ++j)
                        {
                            ok = closestPoints
                            (
                                ch.segmentStart(i), ch.segmentEnd(i), o.segmentStart(j), o.segmentEnd(j)
                            ).distance > 7e-4;
                        }
                    }
                }
                if (!ok) continue;
                sys.addChain(ch);
                ++placed;
            }
            EXPECT_EQ(placed, nChains);
            return sys;
        };
        ChainSystem a = drum();
        ChainSystem b = drum();
        for (int k = 0; k < 3000; ++k)
        {
            a.step(2e-4);
            b.chains();     // (the last sub-step's scan taken as stale: a search anew)
            b.step(2e-4);
        }
        double worst = 0;
        for (size_t k = 0; k < a.chains().size(); ++k)
        {
            worst = std::max(worst, (a.chains()[k].massCentre() - b.chains()[k].massCentre()).norm());
            worst = std::max(worst, (a.chains()[k].speeds() - b.chains()[k].speeds()).norm());
        }
        EXPECT_EQ(worst, 0) << "omega " << omega << " rad/s: the system that reuses its contacts moved otherwise";
        EXPECT_GT(a.kineticEnergy(), 1e-9) << "the drum's chains are at rest";
    }
}


TEST(StepCache, WidenedSearchMarginFindsTheSameContacts)
{
    // A dilute cloud of fast chains in a box (1 % of its area): its
    // candidate lists last a sub-step or two, so the search widens its
    // margin (SystemParameters::searchMarginMax) and searches less often;
    // the contacts are those of the narrow phase's own gaps, whatever the
    // margin, so the cloud must move to the bit as its twin whose margin
    // stays at the base, with impulse and with Hertz-Mindlin contacts
    for (const std::string model : {"impulse", "hertzMindlin"})
    {
        auto cloud = [&](const double marginMax)
        {
            SystemParameters p;
            p.dim = Dimension::two;
            p.gravity.setZero();
            p.contactModel = model;
            p.contact.restitution = 0.5;
            p.contact.friction = 0.3;
            p.maxStep = 1e-4;
            p.motionFraction = 1;
            p.searchMarginMax = marginMax;
            ChainSystem sys(p);
            const double L = 0.1;
            sys.addWall(Wall::plane(Vec3(0, 0, 0), Vec3(1, 0, 0)));
            sys.addWall(Wall::plane(Vec3(L, 0, 0), Vec3(-1, 0, 0)));
            sys.addWall(Wall::plane(Vec3(0, 0, 0), Vec3(0, 1, 0)));
            sys.addWall(Wall::plane(Vec3(0, L, 0), Vec3(0, -1, 0)));
            const SegmentProperties s = rod(2e-3, 3e-4, 1000);
            std::mt19937 rng(7);
            std::uniform_real_distribution<double> U(0, 1);
            for (int k = 0; k < 300; ++k)
            {
                const Vec3 c(0.01 + 0.08*U(rng), 0.01 + 0.08*U(rng), 0);
                const double a = 2*M_PI*U(rng);
                const Vec3 t(std::cos(a), std::sin(a), 0);
                Chain ch = Chain::uniform(Dimension::two, 3, s);
                ch.setStraight(c - 3e-3*t, t);
                VecX u = VecX::Zero(ch.nDofs());
                u(0) = 2*(U(rng) - 0.5);
                u(1) = 2*(U(rng) - 0.5);
                for (int j = 2; j < ch.nDofs(); ++j) u(j) = 200*(U(rng) - 0.5);
                ch.setSpeeds(u);
                sys.addChain(ch);
            }
            return sys;
        };
        ChainSystem a = cloud(3);
        ChainSystem b = cloud(1);
        // (each at its stable step: Hertz-Mindlin's is a few microseconds,
        // its lists serve many of them, and it searches only somewhat less)
        const bool soft = (model != "impulse");
        for (int k = 0; k < (soft ? 20 : 400); ++k)
        {
            a.advance(1e-4);
            b.advance(1e-4);
        }
        double worst = 0;
        for (size_t k = 0; k < a.chains().size(); ++k)
        {
            worst = std::max(worst, (a.chains()[k].massCentre() - b.chains()[k].massCentre()).norm());
            worst = std::max(worst, (a.chains()[k].speeds() - b.chains()[k].speeds()).norm());
        }
        ASSERT_TRUE(std::isfinite(a.kineticEnergy())) << model;
        EXPECT_EQ(worst, 0) << model << ": the cloud searched with a wider margin moved otherwise";
        const long na = a.statistics().totalSearches, nb = b.statistics().totalSearches;
        EXPECT_LT(double(na), (soft ? 1.0 : 0.7)*double(nb)) << model << ": " << na << " searches against " << nb;
        if (model == "impulse") EXPECT_GT(a.statistics().totalImpacts, 0) << "no chain met another or a wall";
        else EXPECT_GT(a.kineticEnergy(), 0);
    }
}
