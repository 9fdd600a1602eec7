// chainCore::KeyCache (the contact memory): finds what a std::map holding
// the same entries finds, for one sorted run, two runs (pairs, then walls),
// a run with stray keys among it and any order, looked up by bisection and
// from a hint; the first of equal keys wins, as in the hash map it replaced
#include "KeyCache.H"
#include <gtest/gtest.h>
#include <map>
#include <random>

using namespace chainCore;

namespace
{
void check(const std::vector<uint64_t>& keys, uint64_t stray = uint64_t(-1))
{
    KeyCache c;
    std::map<uint64_t, Vec3> ref;
    for (size_t k = 0; k < keys.size(); ++k)
    {
        const Vec3 v(double(k), 2.0*k, -1.0*k);
        c.insert(keys[k], v);
        ref.emplace(keys[k], v);        // keeps the first
    }
    c.finish(stray);
    ASSERT_EQ(c.size(), ref.size());
    for (const auto& kv : ref)
    {
        const Vec3* f = c.find(kv.first);
        ASSERT_NE(f, nullptr);
        EXPECT_EQ(*f, kv.second);
    }
    EXPECT_EQ(c.find(uint64_t(-1)), nullptr);
    // found from a hint: in ascending order, and in the order inserted
    // (each key and one absent beside it)
    size_t hint = 0;
    for (const auto& kv : ref)
    {
        const Vec3* f = c.find(kv.first, hint);
        ASSERT_NE(f, nullptr);
        EXPECT_EQ(*f, kv.second);
        if (!ref.count(kv.first + 1))
        {
            EXPECT_EQ(c.find(kv.first + 1, hint), nullptr);
        }
    }
    hint = 0;
    for (uint64_t key : keys)
    {
        const Vec3* f = c.find(key, hint);
        ASSERT_NE(f, nullptr);
        EXPECT_EQ(*f, ref.at(key));
    }
    hint = 12345;
    EXPECT_EQ(c.find(uint64_t(-1), hint), nullptr);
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
    check({5, 3, 5});               // the first 5 set aside, yet kept
    // a sorted run with stray large keys among it, alone and in runs of
    // up to six (periodic pairs' hashed keys), and a second run after it
    std::vector<uint64_t> stray;
    for (uint64_t k = 0; k < 400; ++k)
    {
        stray.push_back(10*k);
        if (k % 37 == 5) stray.push_back(1000000 + k);
        if (k % 53 == 7) for (uint64_t j = 0; j < 6; ++j) stray.push_back(2000000 + 10*k + j);
        if (k % 41 == 3) stray.push_back(10*k);      // a repeat, the first kept
    }
    for (uint64_t k = 0; k < 50; ++k) stray.push_back(7*k + 3);
    check(stray);
    check(stray, 1000000);          // the strays named
    check(any, 350);
}
