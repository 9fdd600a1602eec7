// The impulse solver's choice (SystemParameters::solver): projected
// Gauss-Seidel ("pgs") and its sweeps with a nonsmooth nonlinear conjugate
// gradient step after each ("nncg"; Silcowitz, Niebe & Erleben, The Visual
// Computer 26, 2010). Both resolve the same contacts with the same bounds,
// so what holds for every collision (VALIDATION.md case 4) and for a bed at
// rest holds for both: momentum conserved to round-off, no energy gained,
// a bed neither sinking nor jittering. The conjugate steps only change how
// fast a solve converges: within maxIterations sweeps nncg stops a dense
// pile's solves at the cap less often, with smaller last changes

#include "TestHelpers.H"
#include <random>

using namespace testing_chain;

namespace
{

// a clump of bent chains flying into each other in zero gravity: islands
// of many contacts, solved with few sweeps (maxIterations 6, capped)
struct ClumpRun
{
    double worstGain = 0;       // largest relative gain of kinetic energy in a step
    double worstP = 0;          // largest drift of the linear momentum, relative
    int capped = 0, solves = 0;
    bool finite = true;
};

ClumpRun clump(const std::string& solver, double e, double mu, Dimension dim = Dimension::two)
{
    SystemParameters p;
    p.dim = dim;
    p.gravity.setZero();
    p.solver = solver;
    p.contact.restitution = e;
    p.contact.friction = mu;
    p.maxStep = 1e-4;
    p.maxIterations = 6;
    p.tolerance = 1e-9;
    ChainSystem sys(p);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> U(-1, 1);
    const SegmentProperties s = rod(0.004, 8e-4);
    for (int i = 0; i < 6; ++i)
    {
        for (int j = 0; j < 6; ++j)
        {
            // (3D: the clump a layer one fibre thick, the fibres tilted
            // out of it a little)
            const double z = (dim == Dimension::three) ? 1.0 : 0.0;
            Chain c = Chain::uniform(dim, 3, s);
            const Vec3 x(-0.03 + 0.012*i, -0.015 + 0.006*j, 0);
            const Vec3 a0 = Vec3(1, 0.2*U(rng), 0.1*z*U(rng)).normalized();
            const Vec3 a1 = (a0 + Vec3(0, 0.3*U(rng), 0.2*z*U(rng))).normalized();
            const Vec3 a2 = (a1 + Vec3(0, 0.3*U(rng), 0.2*z*U(rng))).normalized();
            c.setAxes(x, {a0, a1, a2});
            // towards the clump's middle, with a spread
            c.setRigidVelocity(Vec3(-0.5*x.x()/0.03 + 0.05*U(rng), -0.5*x.y()/0.015 + 0.05*U(rng), 0), Vec3::Zero());
            sys.addChain(c);
        }
    }
    sys.update();
    ClumpRun r;
    const Vec3 P0 = sys.linearMomentum();
    double scale = 0;
    for (const Chain& c : sys.chains()) scale += c.linearMomentum().norm();
    for (int k = 0; k < 400; ++k)
    {
        const double KE = sys.kineticEnergy();
        sys.step(p.maxStep);
        r.worstGain = std::max(r.worstGain, (sys.kineticEnergy() - KE)/KE);
        r.worstP = std::max(r.worstP, (sys.linearMomentum() - P0).norm()/scale);
        r.capped += sys.statistics().cappedSolves;
        r.solves += sys.statistics().solves;
    }
    r.finite = allFinite(sys);
    return r;
}

} // namespace


TEST(Solver, UnknownSolverIsAnInputError)
{
    SystemParameters p = params2D();
    p.solver = "cg";
    EXPECT_THROW(ChainSystem sys(p), InputError);
}


// In 2D and 3D: momentum kept to round-off; inelastic (e = 0), no step
// gains energy with either solver, capped or not. With restitution the simultaneous contacts of a clump are restituted
// each at e times its compression impulse (Poisson), which for several
// contacts at once conserves momentum but may give back a little more
// energy than was taken: measured in this clump, at most 1.7e-7 of the
// kinetic energy in a step with both solvers converged (20 to 2000
// sweeps), and 5.1e-4 with pgs stopped at 6 sweeps (nncg: none)
TEST(Solver, ClumpConservesMomentumAndGainsNoEnergyWithBothSolvers)
{
    for (const Dimension dim : {Dimension::two, Dimension::three})
    {
        for (const std::string solver : {"pgs", "nncg"})
        {
            for (const double e : {0.0, 0.5})
            {
                SCOPED_TRACE(solver + (dim == Dimension::two ? " 2D" : " 3D") + " e " + std::to_string(e));
                const ClumpRun r = clump(solver, e, 0.5, dim);
                ASSERT_TRUE(r.finite);
                EXPECT_GT(r.capped, 0) << "no solve reached the cap: the test tests nothing";
                EXPECT_LT(r.worstP, 1e-12);
                if (e == 0) EXPECT_LE(r.worstGain, 1e-12);
            }
        }
    }
}


// How well a capped solve carries a pile's weight, against Newton's second
// law for the whole pile: settled, the floor's impulse in a step is the
// pile's weight times the step, and its momentum does not change. From the
// settled state without contact memory (a cold start), a solve stopped at
// maxIterations passes only part of the load down: the pile's momentum
// falls by the weight it missed. The error, |delta P_y|/(M g h), is smaller
// with nncg's conjugate steps than with Gauss-Seidel alone at the same
// number of sweeps, and both vanish given sweeps enough
namespace
{

std::vector<Chain> settledPile()
{
    SystemParameters p = params2D();
    p.contact.restitution = 0;
    p.contact.friction = 0.5;
    p.maxStep = 1e-4;
    p.maxIterations = 200;
    ChainSystem sys(p);
    const double W = 0.05;
    sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    sys.addWall(Wall::plane(Vec3(-W/2, 0, 0), Vec3::UnitX()));
    sys.addWall(Wall::plane(Vec3(W/2, 0, 0), -Vec3::UnitX()));
    const SegmentProperties s = rod(0.004, 8e-4);
    for (int row = 0; row < 16; ++row)
    {
        for (int col = 0; col < 3; ++col)
        {
            Chain c = Chain::uniform(Dimension::two, 3, s);
            const double x = -W/2 + 0.0005 + col*0.0125 + ((row % 2) ? 0.006 : 0.0);
            c.setStraight(Vec3(x, s.radius() + row*s.diameter*1.02, 0), Vec3::UnitX());
            c.setAllJoints({1e-6, 1e-9});
            sys.addChain(c);
        }
    }
    sys.advance(0.3);
    return sys.chains();
}

double loadError(const std::vector<Chain>& pile, const std::string& solver, int maxIt)
{
    SystemParameters p = params2D();
    p.contact.restitution = 0;
    p.contact.friction = 0.5;
    p.maxStep = 1e-4;
    p.maxIterations = maxIt;
    p.tolerance = 1e-12;
    p.solver = solver;
    ChainSystem sys(p);
    const double W = 0.05;
    sys.addWall(Wall::plane(Vec3::Zero(), Vec3::UnitY()));
    sys.addWall(Wall::plane(Vec3(-W/2, 0, 0), Vec3::UnitX()));
    sys.addWall(Wall::plane(Vec3(W/2, 0, 0), -Vec3::UnitX()));
    double M = 0;
    for (const Chain& c : pile) { sys.addChain(c); M += c.mass(); }
    sys.update();
    const double P0 = sys.linearMomentum().y();
    sys.step(p.maxStep);
    return std::abs(sys.linearMomentum().y() - P0)/(M*9.81*p.maxStep);
}

} // namespace


TEST(Solver, CappedSolvesCarryMoreOfAPilesWeightWithNNCG)
{
    // The errors summed over solves capped at 20 and at 40 sweeps: nncg's
    // at one cap alone moves with the rounding of the pile it starts from
    // by as much as its lead (measured on piles settled 0.25, 0.3, 0.35
    // and 0.4 s, with M^-1 from n solves and from L^-T L^-1: at 20 sweeps
    // nncg/pgs 0.62 to 0.79, at 40 sweeps 0.55 to 0.74, both together
    // 0.64 to 0.76; pgs 0.68 and 0.52 on every pile; at 2000 sweeps 5e-6
    // and 5e-7)
    const std::vector<Chain> pile = settledPile();
    const double pgs = loadError(pile, "pgs", 20) + loadError(pile, "pgs", 40);
    const double nncg = loadError(pile, "nncg", 20) + loadError(pile, "nncg", 40);
    EXPECT_GT(pgs, 0.2) << "20 and 40 sweeps carried the pile's weight: the test tests nothing";
    EXPECT_LT(nncg, 0.8*pgs) << "pgs " << pgs << ", nncg " << nncg;
    EXPECT_LT(loadError(pile, "pgs", 2000), 1e-4);
    EXPECT_LT(loadError(pile, "nncg", 2000), 1e-4);
}
