// The mass matrix and the generalized forces against the segments
// themselves: the chain's kinetic energy 1/2 u^T M u equals the sum over
// its segments of 1/2 m v_c^2 + 1/2 w^T I w (the centre velocities from the
// point-velocity levers, a separate code path from the mass assembly), and
// a free chain in free flight (no gravity, no springs) keeps its linear
// momentum, its angular momentum and its energy (the centripetal and
// gyroscopic terms of the generalized forces do no work and exert no net
// torque). Any number of segments, 2D and 3D, every root condition and the
// rigid limit. All segments' velocities at once match the point velocities.

#include "TestHelpers.H"
#include <random>

using namespace testing_chain;

namespace
{

// a chain of N segments of random lengths and diameters, bent at random,
// with random generalized speeds
Chain randomChain(Dimension dim, int N, RootCondition root, bool rigid, std::mt19937& rng)
{
    std::uniform_real_distribution<double> U(-1, 1);
    std::vector<SegmentProperties> segs;
    for (int i = 0; i < N; ++i) segs.push_back(rod(0.005*(1.5 + U(rng)), 4e-4*(1.5 + U(rng)), 1000));
    Chain c(dim, segs, root);
    c.setRigid(rigid);
    std::vector<Vec3> axes;
    for (int i = 0; i < N; ++i)
    {
        Vec3 a(1 + 0.5*U(rng), U(rng), (dim == Dimension::three) ? U(rng) : 0.0);
        axes.push_back(a.normalized());
    }
    c.setAxes(Vec3(U(rng), U(rng), 0)*0.01, axes);
    VecX u(c.nDofs());
    for (int k = 0; k < u.size(); ++k) u(k) = (k < c.nTranslationDofs()) ? U(rng) : 100*U(rng);
    c.setSpeeds(u);
    c.updateMass();
    return c;
}

double segmentsKineticEnergy(const Chain& c)
{
    double E = 0;
    for (int i = 0; i < c.nSegments(); ++i)
    {
        const SegmentProperties& s = c.segment(i);
        const Vec3 v = c.velocity(i), w = c.omega(i), t = c.axis(i);
        const double wa = w.dot(t);
        E += 0.5*s.mass()*v.squaredNorm()
           + 0.5*(s.inertiaAxial()*wa*wa + s.inertiaTransverse()*(w.squaredNorm() - wa*wa));
    }
    return E;
}

} // namespace


TEST(MassMatrix, KineticEnergyIsTheSumOverSegments)
{
    std::mt19937 rng(7);
    int n = 0;
    for (const Dimension dim : {Dimension::two, Dimension::three})
    for (const int N : {1, 2, 3, 5, 9, 12})
    for (const RootCondition root : {RootCondition::free, RootCondition::pinned, RootCondition::clamped})
    for (const bool rigid : {false, true})
    {
        const Chain c = randomChain(dim, N, root, rigid, rng);
        const double E = segmentsKineticEnergy(c);
        ASSERT_GT(E, 0);
        EXPECT_NEAR(c.kineticEnergy(), E, 1e-12*E)
            << "dim " << int(dim) << ", N " << N << ", root " << int(root) << ", rigid " << rigid;
        // the fastest point: |v_centre| + |w| L/2 over the segments
        double vMax = 0;
        for (int i = 0; i < c.nSegments(); ++i)
        {
            vMax = std::max(vMax, c.velocity(i).norm() + c.omega(i).norm()*0.5*c.segment(i).length);
        }
        EXPECT_NEAR(c.maxPointSpeed(), vMax, 1e-12*vMax);
        ++n;
    }
    EXPECT_EQ(n, 72);
}


TEST(MassMatrix, FreeFlightKeepsMomentumAndEnergy)
{
    // a bent chain tumbling in free flight over 2000 steps of 1e-5 s (a few
    // turns of its fastest segment); the integrator's energy error is
    // O(h^2) per unit time, momenta are kept to rounding
    std::mt19937 rng(11);
    for (const Dimension dim : {Dimension::two, Dimension::three})
    for (const int N : {3, 9})
    {
        SystemParameters p;
        p.dim = dim;
        p.gravity = Vec3::Zero();
        p.maxStep = 1e-5;
        ChainSystem sys(p);
        Chain c = randomChain(dim, N, RootCondition::free, false, rng);
        VecX u = c.speeds();
        u *= 0.2;       // fastest segment at some 20 rad/s
        c.setSpeeds(u);
        sys.addChain(c);
        sys.update();
        const Chain& s = sys.chains()[0];
        const Vec3 P0 = s.linearMomentum();
        const Vec3 L0 = s.angularMomentum(s.massCentre());
        const double E0 = s.kineticEnergy();
        for (int k = 0; k < 2000; ++k) sys.step(p.maxStep);
        const Chain& e = sys.chains()[0];
        const double scaleL = L0.norm();
        EXPECT_LT((e.linearMomentum() - P0).norm(), 1e-12*std::max(P0.norm(), 1e-30))
            << "dim " << int(dim) << ", N " << N;
        EXPECT_LT((e.angularMomentum(e.massCentre()) - L0).norm(), 1e-6*scaleL)
            << "dim " << int(dim) << ", N " << N;
        EXPECT_NEAR(e.kineticEnergy(), E0, 1e-5*E0) << "dim " << int(dim) << ", N " << N;
        EXPECT_LT(sys.maxJointError(), 1e-9);
    }
}


TEST(MassMatrix, SegmentVelocitiesAreThePointVelocities)
{
    // all segments' velocities at once (what the soft contacts read) give
    // at the ends and the centre of every segment the point velocity of
    // the lever sums over the chain (pointVelocity), to rounding
    std::mt19937 rng(5);
    int n = 0;
    for (const Dimension dim : {Dimension::two, Dimension::three})
    for (const int N : {1, 2, 3, 5, 9})
    for (const RootCondition root : {RootCondition::free, RootCondition::pinned, RootCondition::clamped})
    for (const bool rigid : {false, true})
    {
        const Chain c = randomChain(dim, N, root, rigid, rng);
        std::vector<Vec3> v(static_cast<size_t>(N)), w(static_cast<size_t>(N));
        c.segmentVelocities(v.data(), w.data());
        const double scale = c.maxPointSpeed();
        for (int i = 0; i < N; ++i)
        {
            EXPECT_LT((w[size_t(i)] - c.omega(i)).norm(), 1e-14*(1 + c.omega(i).norm()));
            for (const Vec3& p : {c.segmentStart(i), c.centre(i), c.segmentEnd(i)})
            {
                const Vec3 vp = v[size_t(i)] + w[size_t(i)].cross(p - c.centre(i));
                EXPECT_LT((vp - c.pointVelocity(i, p)).norm(), 1e-12*scale)
                    << "dim " << int(dim) << ", N " << N << ", root " << int(root)
                    << ", rigid " << rigid << ", segment " << i;
            }
        }
        ++n;
    }
    EXPECT_EQ(n, 60);
}


// The contact rows of a plane chain formed from its levers
// (Chain::planeContactRows, which the impulse solver's rows take instead of
// the point Jacobian) are the rows (n, z x n) of the point Jacobian G, to
// the bit, and applied to the speeds give the point's velocity along n and
// the tangent (Chain::pointVelocity, the levers' own sum: to round-off);
// for 2D chains of any root that are not rigid, none else.
TEST(MassMatrix, ContactRowsWithoutTheJacobianAreItsRows)
{
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(-1, 1);
    int planeChecked = 0;
    for (const Dimension dim : {Dimension::two, Dimension::three})
    {
        for (const RootCondition root : {RootCondition::free, RootCondition::pinned, RootCondition::clamped})
        {
            for (const bool rigid : {false, true})
            {
                for (int N = 1; N <= 5; ++N)
                {
                    const Chain c = randomChain(dim, N, root, rigid, rng);
                    const int n = c.nDofs();
                    for (int i = 0; i < N; ++i)
                    {
                        const double s = 0.5*(1 + U(rng));
                        const Vec3 p = c.segmentStart(i) + s*(c.segmentEnd(i) - c.segmentStart(i));
                        const double a = M_PI*U(rng);
                        const Vec3 nrm(std::cos(a), std::sin(a), 0);
                        std::vector<double> J(2*n, -7.0);
                        const bool plane = c.planeContactRows(i, p, nrm, J.data());
                        ASSERT_EQ(plane, dim == Dimension::two && !rigid) << "root " << int(root);
                        if (!plane)
                        {
                            for (const double x : J) EXPECT_EQ(x, -7.0);   // untouched
                            continue;
                        }
                        Mat3X G;
                        c.pointJacobian(i, p, G);
                        const double Rt[2][3] = {{nrm.x(), nrm.y(), 0}, {-nrm.y(), nrm.x(), 0}};
                        for (int j = 0; j < n; ++j)
                        {
                            for (int k = 0; k < 2; ++k)
                            {
                                const double viaG = Rt[k][0]*G(0, j) + Rt[k][1]*G(1, j) + Rt[k][2]*G(2, j);
                                EXPECT_EQ(J[k + 2*j], viaG) << "N " << N << " segment " << i << " column " << j;
                            }
                        }
                        const Vec3 v = c.pointVelocity(i, p);
                        const Vec3 t(-nrm.y(), nrm.x(), 0);
                        double vn = 0, vt = 0;
                        for (int j = 0; j < n; ++j)
                        {
                            vn += J[2*j]*c.speeds()(j);
                            vt += J[1 + 2*j]*c.speeds()(j);
                        }
                        EXPECT_NEAR(vn, v.dot(nrm), 1e-12*(1 + v.norm()));
                        EXPECT_NEAR(vt, v.dot(t), 1e-12*(1 + v.norm()));
                        ++planeChecked;
                    }
                }
            }
        }
    }
    EXPECT_GT(planeChecked, 30);
}


TEST(MassMatrix, ExtentIsTheFarthestEndFromTheMassCentre)
{
    // A straight chain of three equal segments: the mass centre at the
    // middle, both ends 1.5 L from it. Folded into a U (the first and the
    // last segment turned up at right angles to the middle one, all of
    // equal mass): the mass centre L/3 above the middle of the base, the
    // free ends sqrt((L/2)^2 + (2L/3)^2) = 5L/6 from it, the base's corners
    // sqrt((L/2)^2 + (L/3)^2) from it
    const double L = 0.01;
    Chain c = Chain::uniform(Dimension::two, 3, rod(L));
    c.setStraight(Vec3(0, 0, 0), Vec3::UnitX());
    EXPECT_NEAR(c.extent(), 1.5*L, 1e-15);
    EXPECT_EQ(c.extent(), c.extent(c.massCentre()));
    const double a = 0.5*M_PI;
    std::vector<Quat> q =
    {
        Quat(Eigen::AngleAxisd(-a, Vec3::UnitZ())),     // down from the free end to the base
        Quat::Identity(),
        Quat(Eigen::AngleAxisd(a, Vec3::UnitZ()))       // up from the base
    };
    c.setConfiguration(Vec3(0, 0, 0), q);
    EXPECT_NEAR(c.extent(), 5.0*L/6.0, 1e-15);
    const Vec3 xm = c.massCentre();
    EXPECT_NEAR((c.segmentStart(0) - xm).norm(), 5.0*L/6.0, 1e-15);
    EXPECT_NEAR((c.segmentEnd(0) - xm).norm(), std::sqrt(0.25 + 1.0/9.0)*L, 1e-15);
}
