/*---------------------------------------------------------------------------*\
  chainCore: BroadPhase
\*---------------------------------------------------------------------------*/

#include "BroadPhase.H"
#include <algorithm>
#include <array>
#include <cmath>

namespace chainCore
{

static size_t tableSize(size_t n)
{
    size_t s = 64;
    while (s < 2*n) s <<= 1;
    return s;
}


void BroadPhase::build(const std::vector<Vec3>& x, double h, Dimension dim)
{
    if (!(h > 0)) throw InputError("broad phase: cell size must be > 0");
    dim_ = dim;
    inv_ = 1/h;
    const size_t n = x.size();
    const size_t nb = tableSize(n);
    mask_ = nb - 1;
    start_.assign(nb + 1, 0);
    item_.resize(n);
    itemBucket_.resize(n);
    itemCell_.resize(n);

    for (size_t i = 0; i < n; ++i)
    {
        const Cell c = cellOf(x[i]);
        itemCell_[i] = c;
        const size_t b = bucket(c.ix, c.iy, c.iz, mask_);
        itemBucket_[i] = uint32_t(b);
        ++start_[b + 1];
    }
    for (size_t b = 0; b < nb; ++b) start_[b + 1] += start_[b];
    std::vector<uint32_t> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < n; ++i) item_[fill[itemBucket_[i]]++] = uint32_t(i);
    // each slot's cell, read in slot order by the queries
    slotCell_.resize(n);
    for (size_t s = 0; s < n; ++s) slotCell_[s] = itemCell_[item_[s]];

}


void BroadPhase::build
(
    const std::vector<Vec3>& x, double h, Dimension dim,
    const std::vector<double>& reach, const std::vector<uint32_t>& tag
)
{
    if (reach.size() != x.size() || tag.size() != x.size())
    {
        throw InputError("broad phase: one reach and one tag per item needed");
    }
    build(x, h, dim);
    const size_t n = x.size();
    slotX_.resize(n);
    slotReach_.resize(n);
    slotTag_.resize(n);
    for (size_t s = 0; s < n; ++s)
    {
        const uint32_t i = item_[s];
        slotX_[s] = x[i];
        slotReach_[s] = reach[i];
        slotTag_[s] = tag[i];
    }
}


void BroadPhase::buildFaces
(
    const std::vector<Vec3>& lo, const std::vector<Vec3>& hi
)
{
    const double h = 1/inv_;
    std::vector<std::pair<uint32_t, uint32_t>> entries;   // (bucket, face)
    size_t count = 0;
    std::vector<std::array<long, 6>> ranges(lo.size());
    std::vector<bool> big(lo.size(), false);
    fbig_.clear();
    for (size_t f = 0; f < lo.size(); ++f)
    {
        const Cell a = cellOf(lo[f] - Vec3::Constant(h));
        const Cell b = cellOf(hi[f] + Vec3::Constant(h));
        ranges[f] = {a.ix, a.iy, a.iz, b.ix, b.iy, b.iz};
        const double cells =
            double(b.ix - a.ix + 1)*double(b.iy - a.iy + 1)*double(b.iz - a.iz + 1);
        if (cells > double(maxFaceCells))
        {
            big[f] = true;
            fbig_.push_back(uint32_t(f));
            continue;
        }
        count += size_t(cells);
    }
    const size_t nb = tableSize(count);
    fmask_ = nb - 1;
    entries.reserve(count);
    for (size_t f = 0; f < lo.size(); ++f)
    {
        if (big[f]) continue;
        const auto& r = ranges[f];
        for (long iz = r[2]; iz <= r[5]; ++iz)
        for (long iy = r[1]; iy <= r[4]; ++iy)
        for (long ix = r[0]; ix <= r[3]; ++ix)
        {
            entries.emplace_back(uint32_t(bucket(ix, iy, iz, fmask_)), uint32_t(f));
        }
    }
    std::sort(entries.begin(), entries.end());
    entries.erase(std::unique(entries.begin(), entries.end()), entries.end());
    fstart_.assign(nb + 1, 0);
    for (const auto& e : entries) ++fstart_[e.first + 1];
    for (size_t b = 0; b < nb; ++b) fstart_[b + 1] += fstart_[b];
    fitem_.resize(entries.size());
    for (size_t k = 0; k < entries.size(); ++k) fitem_[k] = entries[k].second;
}

} // namespace chainCore
