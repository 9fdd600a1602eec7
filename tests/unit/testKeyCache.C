// chainCore::KeyCache (the contact memory): finds what a std::map holding
// the same entries finds, for one sorted run, two runs (pairs, then walls)
// and any order; the first of equal keys wins, as in the hash map it
// replaced
#include "KeyCache.H"
#include <gtest/gtest.h>
#include <map>
#include <random>

using namespace chainCore;

namespace
{
void check(const std::vector<uint64_t>& keys)
{
    KeyCache c;
    std::map<uint64_t, Vec3> ref;
    for (size_t k = 0; k < keys.size(); ++k)
    {
        const Vec3 v(double(k), 2.0*k, -1.0*k);
        c.insert(keys[k], v);
        ref.emplace(keys[k], v);        // keeps the first
    }
    c.finish();
    ASSERT_EQ(c.size(), ref.size());
    for (const auto& kv : ref)
    {
        const Vec3* f = c.find(kv.first);
        ASSERT_NE(f, nullptr);
        EXPECT_EQ(*f, kv.second);
    }
    EXPECT_EQ(c.find(uint64_t(-1)), nullptr);
    uint64_t prev = 0;
    bool first = true;
    for (const auto& e : c)
    {
        if (!first) EXPECT_LT(prev, e.first);
        prev = e.first;
        first = false;
    }
}
}

TEST(KeyCache, FindsWhatAMapFindsInAnyInsertionOrder)
{
    std::vector<uint64_t> sorted, twoRuns, any;
    for (uint64_t k = 0; k < 500; ++k) sorted.push_back(3*k + 1);
    twoRuns = sorted;
    for (uint64_t k = 0; k < 200; ++k) twoRuns.push_back(5*k);   // second run, overlapping keys
    std::mt19937_64 rng(7);
    for (int k = 0; k < 2000; ++k) any.push_back(rng() % 700);
    check(sorted);
    check(twoRuns);
    check(any);
    check({});
    check({4, 4, 4});
}
