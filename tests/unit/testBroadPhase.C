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


TEST(BroadPhase, NearPairsMatchBruteForce)
{
    // forEachNear: the pairs within r_i + r_j + gap, each once (i < j), with
    // the tags of its two items, whatever the order of the items
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> U(0, 1);
    for (Dimension dim : {Dimension::two, Dimension::three})
    {
        const size_t n = 3000;
        std::vector<Vec3> x(n);
        std::vector<double> r(n);
        std::vector<uint32_t> tag(n);
        for (size_t i = 0; i < n; ++i)
        {
            x[i] = Vec3(U(rng), U(rng), dim == Dimension::two ? 0.0 : U(rng))*0.5 - Vec3::Constant(0.1);
            r[i] = 0.002 + 0.006*U(rng);
            tag[i] = uint32_t(1000 + 7*i);
        }
        const double gap = 0.003;
        const double h = 2*0.008 + gap;     // the largest reach of a pair
        BroadPhase bp;
        bp.build(x, h, dim, r, tag);
        std::set<std::pair<uint32_t, uint32_t>> found, expected;
        bool tagsRight = true, ordered = true;
        bp.forEachNear(gap, [&](uint32_t i, uint32_t j, uint32_t ti, uint32_t tj)
        {
            ordered = ordered && i < j;
            tagsRight = tagsRight && ti == tag[i] && tj == tag[j];
            EXPECT_TRUE(found.emplace(i, j).second) << "pair found twice";
        });
        for (uint32_t i = 0; i < n; ++i)
            for (uint32_t j = i + 1; j < n; ++j)
                if ((x[i] - x[j]).norm() <= r[i] + r[j] + gap) expected.emplace(i, j);
        EXPECT_TRUE(ordered);
        EXPECT_TRUE(tagsRight);
        EXPECT_EQ(found, expected);
        EXPECT_GT(expected.size(), 100u);
    }
}
