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
    KeyCache(It first, It last) : v_(first, last), sorted_(false) { finish(); }

    void clear() { v_.clear(); sorted_ = true; }
    void reserve(size_t n) { v_.reserve(n); }
    size_t size() const { return v_.size(); }
    bool empty() const { return v_.empty(); }

    //- Append; call finish() before the next find
    void insert(uint64_t key, const Vec3& value)
    {
        if (!v_.empty() && key <= v_.back().first) sorted_ = false;
        v_.emplace_back(key, value);
    }

    //- Sort by key, the first of equal keys kept. The entries that extend
    //  the increasing run so far stay where they are; the others (the wall
    //  contacts after the pairs', the periodic pairs' hashed keys) are set
    //  aside, sorted and merged back: O(n + s log s) for s set aside,
    //  where a sort of the whole (O(n log n)) made the cost per contact
    //  grow with the number of contacts. The scratch arrays are kept with
    //  their capacity (buffers allocated anew by every call were, at a
    //  million contacts, handed back to the kernel and faulted in again).
    //  Keys at or above stray are set aside whatever their place: the
    //  caller knows them out of order (the periodic pairs' hashed keys
    //  come in runs that would end the increasing run for all after them)
    void finish(uint64_t stray = uint64_t(-1))
    {
        if (sorted_) return;
        const size_t n = v_.size();
        side_.clear();
        perm_.clear();
        place_.clear();
        size_t m = 0;
        for (size_t k = 0; k < n; ++k)
        {
            const uint64_t key = v_[k].first;
            // an entry joins the run if it is above the run's last and not
            // above the next few (strays aside): a stray large key would
            // otherwise end the run for all after it
            bool in = key < stray && (m == 0 || key > v_[m - 1].first);
            for (size_t j = k + 1; in && j < std::min(k + 1 + lookAhead, n); ++j)
            {
                in = key <= v_[j].first || v_[j].first >= stray;
            }
            if (in)
            {
                v_[m++] = v_[k];
                place_.push_back(k);
            }
            else
            {
                perm_.push_back({key, side_.size()});
                side_.push_back(v_[k]);
                sidePlace_.push_back(k);
            }
        }
        v_.resize(m);
        // the set-aside entries by key, then by place: a stable order
        if (!std::is_sorted(perm_.begin(), perm_.end()))
        {
            std::sort(perm_.begin(), perm_.end());
        }
        // merged, the earlier first of equal keys
        tmp_.clear();
        tmp_.reserve(m + side_.size());
        size_t i = 0, j = 0;
        while (i < m && j < perm_.size())
        {
            const size_t s = perm_[j].second;
            const bool sideFirst =
                perm_[j].first < v_[i].first
             || (perm_[j].first == v_[i].first && sidePlace_[s] < place_[i]);
            if (sideFirst) { tmp_.push_back(side_[s]); ++j; }
            else tmp_.push_back(v_[i++]);
        }
        while (i < m) tmp_.push_back(v_[i++]);
        while (j < perm_.size()) tmp_.push_back(side_[perm_[j++].second]);
        sidePlace_.clear();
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

    //- The value of key, or nullptr, searched from hint (start at 0), which
    //  is left past the key's place: keys looked up in ascending order (the
    //  contacts of a step against the last step's memory) are found by a
    //  walk through memory in order, each step of it short, rather than
    //  by bisections of the whole that miss the cache at each level
    const Vec3* find(uint64_t key, size_t& hint) const
    {
        const size_t n = v_.size();
        const size_t h = std::min(hint, n);
        auto less = [](const Entry& a, uint64_t k) { return a.first < k; };
        std::vector<Entry>::const_iterator it;
        if (h < n && v_[h].first == key)
        {
            it = v_.begin() + h;
        }
        else if (h < n && v_[h].first < key)
        {
            // galloping: v_[h + b/2] < key <= v_[h + b], or the end
            size_t b = 1;
            while (h + b < n && v_[h + b].first < key) b *= 2;
            it = std::lower_bound
            (
                v_.begin() + (h + b/2 + 1), v_.begin() + std::min(h + b + 1, n), key, less
            );
        }
        else
        {
            it = std::lower_bound(v_.begin(), v_.begin() + h, key, less);
        }
        hint = size_t(it - v_.begin());
        if (it != v_.end() && it->first == key)
        {
            ++hint;
            return &it->second;
        }
        return nullptr;
    }

    std::vector<Entry>::const_iterator begin() const { return v_.begin(); }
    std::vector<Entry>::const_iterator end() const { return v_.end(); }

    void swap(KeyCache& o)
    {
        v_.swap(o.v_); std::swap(sorted_, o.sorted_);
    }

private:

    std::vector<Entry> v_;
    std::vector<Entry> tmp_;                        // finish()'s scratch
    std::vector<Entry> side_;                       // finish()'s scratch
    std::vector<size_t> place_, sidePlace_;         // finish()'s scratch
    static constexpr size_t lookAhead = 4;
    std::vector<std::pair<uint64_t, size_t>> perm_; // finish()'s scratch
    bool sorted_ = true;
};

} // namespace chainCore

#endif
