// Chains exchanged between processors: a packed chain comes back bit for
// bit (a ghost copy steps exactly as its original), and replacing the
// chains of a system (chains leaving, arriving, reordered) keeps the
// contact memory of the pairs that stay, so a resting bed continues as if
// nothing had happened

#include "TestHelpers.H"
#include <random>

using namespace testing_chain;

namespace
{
    Chain movingChain(Dimension dim, int n, unsigned seed)
    {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<double> U(-1, 1);
        Chain c = Chain::uniform(dim, n, rod(0.004, 8e-4));
        std::vector<Vec3> axes;
        for (int i = 0; i < n; ++i)
        {
            axes.push_back(Vec3(1, 0.3*U(rng), dim == Dimension::three ? 0.3*U(rng) : 0));
        }
        c.setAxes(Vec3(0.01*U(rng), 0.02, 0), axes);
        c.setAllJoints({1e-6, 1e-9});
        VecX u(c.nDofs());
        for (int k = 0; k < u.size(); ++k) u(k) = U(rng);
        c.setSpeeds(u);
        for (auto& f : c.externalForce()) f = Vec3(U(rng), U(rng), 0)*1e-4;
        return c;
    }

    bool sameState(const Chain& a, const Chain& b)
    {
        std::vector<double> pa, pb;
        a.pack(pa);
        b.pack(pb);
        return pa == pb;
    }
}


TEST(Exchange, PackedChainComesBackBitForBit)
{
    for (const Dimension dim : {Dimension::two, Dimension::three})
    {
        Chain c = movingChain(dim, 4, 3);
        c.computeAcceleration(Vec3(0, -9.81, 0));
        std::vector<double> buf;
        c.pack(buf);
        const double* p = buf.data();
        const Chain d = Chain::unpack(p);
        EXPECT_EQ(p, buf.data() + buf.size()) << "unpack reads what pack wrote";
        EXPECT_TRUE(sameState(c, d));
        for (int i = 0; i < c.nSegments(); ++i)
        {
            EXPECT_EQ(c.centre(i), d.centre(i));
            EXPECT_EQ(c.velocity(i), d.velocity(i));
        }
        EXPECT_EQ(c.acceleration(), d.acceleration());
        EXPECT_EQ(c.inverseMass(), d.inverseMass());
    }
}


TEST(Exchange, ChainRemadeInPlaceIsANewChain)
{
    // a chain made anew in another chain's storage (Chain::remake: a
    // cloud setting its chains from their parcels) is the chain the
    // constructor makes, to the bit, whatever the old one was: another
    // dimension, number of segments, root, rigid limit, loads, speeds, a
    // formed M^-1, or one of the same structure after some motion
    const Vec3 g(0, -9.81, 0);
    for (const Dimension dim : {Dimension::two, Dimension::three})
    for (const int n : {3, 4})
    for (const int from : {0, 1, 2})
    {
        Chain old = movingChain(dim, n, 11);
        if (from == 0)
        {
            // another structure altogether
            const Dimension other = (dim == Dimension::two) ? Dimension::three : Dimension::two;
            old = Chain(other, std::vector<SegmentProperties>(n + 2, rod(0.006, 5e-4)), RootCondition::clamped);
            old.setRootSpring({1e-3, 1e-6}, Vec3(0, 1, 0));
            old.setRigid(true);
        }
        else if (from == 1)
        {
            // the same structure, moved and loaded
            old.computeAcceleration(g);
            old.drift(1e-3);
            for (auto& t : old.externalTorque()) t = Vec3(0, 0, 2e-7);
        }
        old.computeAcceleration(g);
        (void)old.inverseMass();

        std::vector<SegmentProperties> segs(size_t(n), rod(0.004, 8e-4));
        segs[1].density = 1300;
        const Chain made = movingChain(dim, n, 5);
        std::vector<Quat> q;
        for (int i = 0; i < n; ++i) q.push_back(made.orientation(i));
        auto set = [&](Chain& c)
        {
            c.setAllJoints({1e-6, 1e-9});
            c.setJoint(0, {2e-6, 0});
            c.setConfiguration(made.start(), q);
            c.setSpeeds(made.speeds());
        };
        Chain fresh(dim, segs);
        set(fresh);
        old.remake(dim, segs.data(), n);
        set(old);
        SCOPED_TRACE(testing::Message() << "dim " << int(dim) << " n " << n << " from " << from);
        EXPECT_TRUE(sameState(old, fresh));
        EXPECT_EQ(old.rigid(), fresh.rigid());
        EXPECT_EQ(old.nDofs(), fresh.nDofs());
        for (int i = 0; i < n; ++i)
        {
            EXPECT_EQ(old.centre(i), fresh.centre(i));
            EXPECT_EQ(old.velocity(i), fresh.velocity(i));
        }
        old.computeAcceleration(g);
        fresh.computeAcceleration(g);
        EXPECT_EQ(old.acceleration(), fresh.acceleration());
        EXPECT_EQ(old.inverseMass(), fresh.inverseMass());
    }
}


TEST(Exchange, ChainSetInPlaceStepsAsAChainSetByCopy)
{
    // setChainWith (the chain remade in the system's storage) and setChain
    // (a copy of a chain made apart) give the same system: a pile of
    // chains on a floor, one of them set anew halfway, steps alike to the
    // last bit, contact memory and all
    SystemParameters p = params2D();
    ChainSystem a(p), b(p);
    for (ChainSystem* s : {&a, &b})
    {
        s->addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
        for (int k = 0; k < 4; ++k)
        {
            Chain c = Chain::uniform(Dimension::two, 3, rod(0.004, 8e-4));
            c.setStraight(Vec3(-0.006 + 0.001*k, 0.0005 + 0.0009*k, 0), Vec3(1, 0.05*k, 0));
            s->addChain(c);
        }
    }
    for (int k = 0; k < 300; ++k) { a.step(1e-4); b.step(1e-4); }
    const Chain next = movingChain(Dimension::two, 3, 9);
    std::vector<Quat> q;
    for (int i = 0; i < 3; ++i) q.push_back(next.orientation(i));
    const std::vector<SegmentProperties> segs(3, rod(0.004, 8e-4));
    Chain made(Dimension::two, segs);
    made.setAllJoints({1e-6, 1e-9});
    made.setConfiguration(a.chains()[2].start(), q);
    made.setSpeeds(0.1*next.speeds());
    a.setChain(2, made);
    b.setChainWith
    (
        2,
        [&](Chain& c)
        {
            c.remake(Dimension::two, segs.data(), 3);
            c.setAllJoints({1e-6, 1e-9});
            c.setConfiguration(made.start(), q);
            c.setSpeeds(made.speeds());
        }
    );
    for (int k = 0; k < 300; ++k) { a.step(1e-4); b.step(1e-4); }
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(sameState(a.chains()[k], b.chains()[k])) << "chain " << k;
    EXPECT_GT(a.statistics().nContacts, 0) << "the chains must rest on each other";
    EXPECT_EQ(a.statistics().nContacts, b.statistics().nContacts);
}


TEST(Exchange, GhostRefreshedFromItsStateStepsLikeTheOriginal)
{
    // two systems step one falling chain; in the second the chain is
    // replaced before every step by the state packed from the first, as a
    // processor refreshes a ghost: both stay identical to the last bit
    SystemParameters p = params2D();
    ChainSystem a(p), b(p);
    a.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    b.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    a.addChain(movingChain(Dimension::two, 3, 7));
    b.addChain(movingChain(Dimension::two, 3, 7));
    a.update();
    b.update();
    for (int k = 0; k < 400; ++k)
    {
        std::vector<double> s;
        a.chains()[0].packState(s);
        const double* q = s.data();
        b.chains()[0].unpackState(q);
        a.step(1e-4);
        b.step(1e-4);
    }
    EXPECT_GT(a.statistics().totalImpacts, 0) << "the chain reached the floor";
    EXPECT_TRUE(sameState(a.chains()[0], b.chains()[0]));
}


TEST(Exchange, GhostRefreshedFromItsMotionStepsLikeTheOriginal)
{
    // as above with only the motion (positions, orientations, speeds,
    // accelerations) sent before each step, as a processor refreshes its
    // ghosts before each sub-step: the loads stay as they came with the
    // whole chain, and the contact forces of a spring-dashpot model are
    // found anew in the step, so the copy, started elsewhere, steps as
    // its original to the last bit, with the impulse model and with
    // Hertz-Mindlin contacts on the floor, in 2D and in 3D
    for (const Dimension dim : {Dimension::two, Dimension::three})
    for (const std::string model : {"impulse", "hertzMindlin"})
    {
        SystemParameters p = params2D(model);
        p.dim = dim;
        ChainSystem a(p), b(p);
        a.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
        b.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
        // the original tumbles down onto the floor, pushed sideways by
        // its loads (movingChain's random loads could lift it in 3D)
        Chain original = movingChain(dim, 3, 7);
        VecX u = original.speeds();
        u(1) = -0.5;
        original.setSpeeds(u);
        for (Vec3& f : original.externalForce()) f = Vec3(2e-6, 0, 0);
        a.addChain(original);
        // the copy elsewhere, at rest, straight up: only the refreshes
        // make it follow (its loads are its original's)
        Chain ghost = original;
        ghost.setAxes(Vec3(0.02, 0.05, 0), std::vector<Vec3>(3, Vec3::UnitY()));
        ghost.setSpeeds(VecX::Zero(ghost.nDofs()));
        b.addChain(ghost);
        a.update();
        b.update();
        EXPECT_FALSE(sameState(a.chains()[0], b.chains()[0]));
        const double h = std::min(1e-4, a.stableTimeStep());
        const int steps = int(0.04/h);
        long touching = 0;
        int differ = 0;
        for (int k = 0; k < steps; ++k)
        {
            std::vector<double> s;
            a.chains()[0].packMotion(s);
            ASSERT_EQ(int(s.size()), b.chains()[0].motionSize());
            const double* q = s.data();
            b.chains()[0].unpackMotion(q);
            ASSERT_EQ(q, s.data() + s.size()) << "unpackMotion reads what packMotion wrote";
            a.step(h);
            b.step(h);
            touching += a.statistics().nContacts + a.statistics().nImpacts;
            // every step from a refresh as the original's (the first from
            // the copy's own accelerations, had they not come)
            if (!sameState(a.chains()[0], b.chains()[0])) ++differ;
        }
        const std::string what = model + (dim == Dimension::two ? ", 2D" : ", 3D");
        EXPECT_GT(touching, 0) << what << ": the chain reached the floor";
        EXPECT_EQ(differ, 0) << what << ": steps of " << steps << " that differ";
        std::vector<double> motion, state;
        a.chains()[0].packMotion(motion);
        a.chains()[0].packState(state);
        EXPECT_LT(motion.size(), state.size()) << "the motion is a part of the state";
    }
}


TEST(Exchange, ReplacedChainsKeepTheirContactMemory)
{
    // A rod sticks on an incline (tan 15 deg < mu = 0.5), held by the
    // tangential spring of the soft contact. The chains are then replaced:
    // a new chain comes first, so every segment and wall number shifts.
    // With its history kept the rod stays put; started afresh (clearChains)
    // its tangential spring is rebuilt from zero and it creeps by about the
    // spring's stretch m g sin(th)/k_t before it sticks again.
    const double th = 15*pi/180;
    const Vec3 n(-std::sin(th), std::cos(th), 0);
    const Vec3 down(-std::cos(th), -std::sin(th), 0);
    auto incline = [&](ChainSystem& sys)
    {
        sys.addWall(Wall::plane(Vec3::Zero(), n));
        const SegmentProperties s = rod(0.01, 5e-4);
        Chain c = Chain::uniform(Dimension::two, 2, s);
        c.setStraight(s.radius()*n + 0.01*down, -down);
        sys.addChain(c);
        sys.advance(0.1);                       // settle and stick
    };
    SystemParameters p = params2D("linearSpringDashpot");
    p.contact.friction = 0.5;
    p.contact.restitution = 0.3;
    p.contact.stiffness = 50;
    ChainSystem kept(p), lost(p);
    incline(kept);
    incline(lost);
    Chain other = Chain::uniform(Dimension::two, 3, rod(0.004, 8e-4));
    other.setStraight(Vec3(0.5, 0.5, 0), Vec3::UnitX());    // far away, falling
    const Chain rodK = kept.chains()[0], rodL = lost.chains()[0];
    kept.replaceChains({other, rodK}, {-1, 0});
    lost.clearChains();
    lost.addChain(other);
    lost.addChain(rodL);
    const Vec3 x0 = rodK.centre(0);
    kept.advance(0.05);
    lost.advance(0.05);
    const double dK = (kept.chains()[1].centre(0) - x0).dot(down);
    const double dL = (lost.chains()[1].centre(0) - x0).dot(down);
    // spring stretch that holds the rod: m g sin(th) shared by its two
    // contacts (one per segment), each with k_t = (2/7) k_n
    const double m = rodK.mass();
    const double stretch = m*9.81*std::sin(th)/(2*p.contact.tangentialStiffnessRatio*p.contact.stiffness);
    EXPECT_GT(dL, 0.3*stretch) << "afresh the rod creeps (" << dL << " m)";
    EXPECT_LT(std::abs(dK), 0.01*stretch) << "kept, it stays (" << dK << " m)";
}
