/*---------------------------------------------------------------------------*\
  chainCore

Class
    chainCore::KeyCache

Description
    The contact memory of one kind (warm-start impulses, tangential springs)
    keyed by contact: a vector of (key, value) kept sorted by key. It is
    rebuilt once per step from the contacts, which come out of the narrow
    phase nearly in key order, and looked up by bisection: no allocation
    per entry and no hashing, unlike a hash map rebuilt every step.
    A key inserted twice keeps its first value.

\*---------------------------------------------------------------------------*/
#ifndef chainCore_KeyCache_H
#define chainCore_KeyCache_H

#include "Types.H"
#include <algorithm>
#include <utility>
#include <vector>

namespace chainCore
{

class KeyCache
{
public:

    using Entry = std::pair<uint64_t, Vec3>;

    KeyCache() = default;

    //- From entries in any order
    template<class It>
    KeyCache(It first, It last) : v_(first, last), sorted_(false), run_(0) { finish(); }

    void clear() { v_.clear(); sorted_ = true; run_ = 0; }
    void reserve(size_t n) { v_.reserve(n); }
    size_t size() const { return v_.size(); }
    bool empty() const { return v_.empty(); }

    //- Append; call finish() before the next find
    void insert(uint64_t key, const Vec3& value)
    {
        if (!v_.empty() && key <= v_.back().first)
        {
            // a second sorted run (the wall contacts after the pairs')
            // is merged; anything else is sorted
            if (sorted_) { sorted_ = false; run_ = v_.size(); }
            else if (run_ && key <= v_.back().first) run_ = 0;
        }
        v_.emplace_back(key, value);
    }

    //- Sort by key, the first of equal keys kept. Into a second array kept
    //  with its capacity, as is the sort's permutation: std::stable_sort's
    //  and std::inplace_merge's buffers were allocated anew by every call,
    //  which at a million contacts the allocator hands back to the kernel
    //  and faults in again
    void finish()
    {
        if (sorted_) return;
        const size_t n = v_.size();
        tmp_.clear();
        tmp_.reserve(n);
        if (run_)
        {
            // two sorted runs merged, the first run's entry first of equals
            size_t i = 0, j = run_;
            while (i < run_ && j < n)
            {
                tmp_.push_back(v_[j].first < v_[i].first ? v_[j++] : v_[i++]);
            }
            while (i < run_) tmp_.push_back(v_[i++]);
            while (j < n) tmp_.push_back(v_[j++]);
        }
        else
        {
            // by key, then by place: a stable order
            perm_.resize(n);
            for (size_t k = 0; k < n; ++k) perm_[k] = {v_[k].first, k};
            std::sort(perm_.begin(), perm_.end());
            for (const auto& e : perm_) tmp_.push_back(v_[e.second]);
        }
        v_.swap(tmp_);
        v_.erase
        (
            std::unique
            (
                v_.begin(), v_.end(),
                [](const Entry& a, const Entry& b) { return a.first == b.first; }
            ),
            v_.end()
        );
        sorted_ = true;
    }

    //- The value of key, or nullptr
    const Vec3* find(uint64_t key) const
    {
        const auto it = std::lower_bound
        (
            v_.begin(), v_.end(), key,
            [](const Entry& a, uint64_t k) { return a.first < k; }
        );
        return (it != v_.end() && it->first == key) ? &it->second : nullptr;
    }

    std::vector<Entry>::const_iterator begin() const { return v_.begin(); }
    std::vector<Entry>::const_iterator end() const { return v_.end(); }

    void swap(KeyCache& o)
    {
        v_.swap(o.v_); std::swap(sorted_, o.sorted_); std::swap(run_, o.run_);
    }

private:

    std::vector<Entry> v_;
    std::vector<Entry> tmp_;                        // finish()'s scratch
    std::vector<std::pair<uint64_t, size_t>> perm_; // finish()'s scratch
    bool sorted_ = true;
    size_t run_ = 0;        // start of a second sorted run, 0: none
};

} // namespace chainCore

#endif
