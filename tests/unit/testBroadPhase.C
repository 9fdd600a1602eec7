// Broad phase: finds exactly the pairs a brute-force search finds

#include "TestHelpers.H"
#include <random>
#include <set>

using namespace testing_chain;

TEST(BroadPhase, MatchesBruteForce)
{
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> U(0, 1);
    for (Dimension dim : {Dimension::two, Dimension::three})
    {
        std::vector<Vec3> x(3000);
        for (auto& p : x) p = Vec3(U(rng), U(rng), dim == Dimension::two ? 0.0 : U(rng))*0.5 - Vec3::Constant(0.1);
        const double h = 0.02;
        BroadPhase bp;
        bp.build(x, h, dim);
        std::set<std::pair<uint32_t, uint32_t>> found, expected;
        bp.forEachPair([&](uint32_t i, uint32_t j)
        {
            if ((x[i] - x[j]).norm() <= h) found.emplace(i, j);
        });
        for (uint32_t i = 0; i < x.size(); ++i)
            for (uint32_t j = i + 1; j < x.size(); ++j)
                if ((x[i] - x[j]).norm() <= h) expected.emplace(i, j);
        EXPECT_EQ(found, expected);
        EXPECT_GT(expected.size(), 100u);
    }
}
